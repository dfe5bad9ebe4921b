//! `trax figures`: every picture of the lecture (`slides/`), made by the code it shows.
//!
//! The manifest, `slides/figures.toml`, lists the figures as `[[figure]]` tables: `name` (the
//! PNG is `OUT/NAME.png`), `kind` (how it is drawn: one of [`KINDS`]), `caption`, and what it
//! renders: `kernel` (one name of `trax steps`, or a list), `scene` (`cornell`, `caustics`, or
//! an OBJ path relative to the workspace), `size` (a square image, in pixels), `samples` (one
//! count, or a list), `seed`, and a `[figure.settings]` table of what the kind reads besides.
//!
//! Every figure is deterministic: renders are seeded and give the same pixels at any thread
//! count, plots are drawn with a font built into the binary (DejaVu Sans), and PNGs are
//! encoded the same way every time, so `trax figures` gives the same bytes on every run. The
//! numbers a figure prints (errors, noise, cycles) are measured by the run that draws it.
//!
//! Errors are measured against a converged reference of the same scene: the reference images
//! the steps ship (`steps/NN/references/`, [`trax_testkit::references`]), at their size and
//! settings; a figure that measures an error names its reference in `settings.reference`.
//!
//! `--quick` draws every figure small and fast (CI checks that each one can be made): sizes
//! are divided by 4 (at least 16 pixels, and never below or away from a reference's size)
//! and sample counts by 16 (at least 1).

pub mod canvas;
mod images;
mod plots;
pub mod shoot;

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde::Deserialize;
use toml::Spanned;

use crate::course::grade::rubric::line_of;
use crate::error::{Error, Result};
pub use canvas::Canvas;

/// `trax figures`.
#[derive(Args, Debug, Clone)]
pub struct FiguresArgs {
    /// Where the PNGs go (created if missing); the default is the workspace's
    /// slides/src/figures, where the book looks for them
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Small, fast figures (sizes / 4, samples / 16): to check that every figure can be made
    #[arg(long)]
    pub quick: bool,
    /// Only the figure with this name (repeatable)
    #[arg(long, value_name = "NAME")]
    pub only: Vec<String>,
    /// The manifest (default: the workspace's slides/figures.toml)
    #[arg(long, value_name = "FILE")]
    pub manifest: Option<PathBuf>,
    /// The course's workspace (default: the one the current directory is in)
    #[arg(long, value_name = "DIR")]
    pub workspace: Option<PathBuf>,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
}

/// How a kind draws a figure.
pub type Draw = fn(&Figure, &Context) -> std::result::Result<Canvas, String>;

/// Every kind of figure, by the name a manifest gives in `kind`.
pub const KINDS: &[(&str, Draw)] = &[
    ("spp", images::spp),
    ("pixel-sampling", images::pixel_sampling),
    ("filters", images::filters),
    ("ambient-occlusion", images::ambient_occlusion),
    ("gi-rays", images::gi_rays),
    ("depth-strip", images::depth_strip),
    ("roulette", images::roulette),
    ("kajiya-vs-pure", images::kajiya_vs_pure),
    ("tone-mapping", images::tone_mapping),
    ("scene", images::scene),
    ("onb", plots::onb),
    ("directions", plots::directions),
    ("convergence", plots::convergence),
    ("energy", plots::energy),
    ("timing-steps", plots::timing_steps),
    ("timing-spp", plots::timing_spp),
    ("timing-ao", plots::timing_ao),
];

/// One `[[figure]]` of the manifest, read and checked.
#[derive(Debug, Clone)]
pub struct Figure {
    pub name: String,
    pub kind: String,
    pub caption: String,
    /// `kernel`: one or several names `trax steps` lists (may be empty).
    pub kernels: Vec<String>,
    /// `scene`: `cornell`, `caustics` or a path relative to the workspace (default `cornell`).
    pub scene: String,
    /// `size`: the side of a square image (default 128).
    pub size: u32,
    /// `samples`: one count or several (default `[16]`).
    pub samples: Vec<u32>,
    /// `seed` (default 1).
    pub seed: u64,
    /// `[figure.settings]`: what the kind reads besides.
    pub settings: toml::Table,
    /// Where the figure is in the manifest, for messages: `FILE:LINE`.
    pub place: String,
}

impl Figure {
    /// A message about this figure: `slides/figures.toml:12: figure `caustics`: ...`.
    pub fn error(&self, message: impl std::fmt::Display) -> String {
        format!("{}: figure `{}`: {message}", self.place, self.name)
    }

    /// The first kernel.
    pub fn kernel(&self) -> std::result::Result<&str, String> {
        self.kernels.first().map(String::as_str).ok_or_else(|| self.error("needs a `kernel`"))
    }

    fn setting(&self, key: &str) -> Option<&toml::Value> {
        self.settings.get(key)
    }

    /// `settings.KEY` as a whole number, or `default` when it is not given.
    pub fn setting_u32(&self, key: &str, default: u32) -> std::result::Result<u32, String> {
        match self.setting(key) {
            None => Ok(default),
            Some(v) => v
                .as_integer()
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(|| self.error(format!("settings.{key} = {v}: expected a whole number, 0 or more"))),
        }
    }

    /// `settings.KEY` as a number, or `default`.
    pub fn setting_f64(&self, key: &str, default: f64) -> std::result::Result<f64, String> {
        match self.setting(key) {
            None => Ok(default),
            Some(v) => v
                .as_float()
                .or_else(|| v.as_integer().map(|n| n as f64))
                .filter(|x| x.is_finite())
                .ok_or_else(|| self.error(format!("settings.{key} = {v}: expected a number"))),
        }
    }

    /// `settings.KEY` as text, or `default`.
    pub fn setting_str<'a>(&'a self, key: &str, default: &'a str) -> std::result::Result<&'a str, String> {
        match self.setting(key) {
            None => Ok(default),
            Some(v) => v.as_str().ok_or_else(|| self.error(format!("settings.{key} = {v}: expected a string"))),
        }
    }

    /// `settings.KEY` as a list of whole numbers, or `default`.
    pub fn setting_u32s(&self, key: &str, default: &[u32]) -> std::result::Result<Vec<u32>, String> {
        match self.setting(key) {
            None => Ok(default.to_vec()),
            Some(v) => v
                .as_array()
                .and_then(|a| a.iter().map(|x| x.as_integer().and_then(|n| u32::try_from(n).ok())).collect())
                .ok_or_else(|| self.error(format!("settings.{key} = {v}: expected a list of whole numbers"))),
        }
    }

    /// `settings.KEY` as a list of strings, or `default`.
    pub fn setting_strs(&self, key: &str, default: &[&str]) -> std::result::Result<Vec<String>, String> {
        match self.setting(key) {
            None => Ok(default.iter().map(|s| s.to_string()).collect()),
            Some(v) => v
                .as_array()
                .and_then(|a| a.iter().map(|x| x.as_str().map(str::to_string)).collect())
                .ok_or_else(|| self.error(format!("settings.{key} = {v}: expected a list of strings"))),
        }
    }
}

/// What every figure is drawn in: the workspace, and whether the run is `--quick`.
#[derive(Debug, Clone)]
pub struct Context {
    pub workspace: PathBuf,
    pub quick: bool,
}

impl Context {
    /// The image size to render `figure` at: its `size`, or in a quick run a quarter of it (at
    /// least 16 pixels).
    pub fn size(&self, figure: &Figure) -> u32 {
        if self.quick { (figure.size / 4).max(16).min(figure.size) } else { figure.size }
    }

    /// `samples` samples a pixel, or in a quick run a sixteenth of them (at least 1).
    pub fn samples(&self, samples: u32) -> u32 {
        if self.quick { (samples / 16).max(1) } else { samples }
    }

    /// The OBJ of a figure's scene: `cornell` and `caustics` are `scenes/NAME/NAME.obj`.
    pub fn scene_path(&self, scene: &str) -> PathBuf {
        match scene {
            "cornell" | "caustics" => self.workspace.join("scenes").join(scene).join(format!("{scene}.obj")),
            path => self.workspace.join(path),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    #[serde(default)]
    figure: Vec<Spanned<RawFigure>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFigure {
    name: Spanned<String>,
    kind: Spanned<String>,
    caption: String,
    kernel: Option<Spanned<toml::Value>>,
    scene: Option<String>,
    size: Option<Spanned<i64>>,
    samples: Option<Spanned<toml::Value>>,
    seed: Option<u64>,
    #[serde(default)]
    settings: toml::Table,
}

/// Reads the manifest at `path`.
pub fn read_manifest(path: &Path) -> Result<Vec<Figure>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    parse_manifest(&text, path)
}

/// Parses a manifest's text; `path` names it in messages.
pub fn parse_manifest(text: &str, path: &Path) -> Result<Vec<Figure>> {
    let at = |offset: usize, message: String| {
        Error::input(format!("{}:{}: {message}", path.display(), line_of(text, offset)))
    };
    let raw: RawManifest = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        at(offset, e.message().trim().to_string())
    })?;
    if raw.figure.is_empty() {
        return Err(Error::input(format!("{}: no [[figure]]", path.display())));
    }
    let mut figures: Vec<Figure> = Vec::new();
    for f in raw.figure {
        let place = format!("{}:{}", path.display(), line_of(text, f.span().start));
        let f = f.into_inner();
        let name = f.name.get_ref().clone();
        let valid = !name.is_empty() && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        if !valid {
            return Err(at(
                f.name.span().start,
                format!("name = {name:?}: expected lower-case letters, digits and '-'"),
            ));
        }
        if figures.iter().any(|g| g.name == name) {
            return Err(at(f.name.span().start, format!("figure `{name}` is listed twice")));
        }
        let kind = f.kind.get_ref().clone();
        if !KINDS.iter().any(|(k, _)| *k == kind) {
            let known: Vec<&str> = KINDS.iter().map(|(k, _)| *k).collect();
            return Err(at(
                f.kind.span().start,
                format!("kind = {kind:?} is not a kind of figure: {}", known.join(", ")),
            ));
        }
        let kernels = match &f.kernel {
            None => Vec::new(),
            Some(v) => strings(v.get_ref())
                .ok_or_else(|| at(v.span().start, "kernel: expected a kernel's name or a list of them".to_string()))?,
        };
        for k in &kernels {
            crate::kernels::find(k).map_err(|e| at(f.kernel.as_ref().map_or(0, |v| v.span().start), e.to_string()))?;
        }
        let size = match &f.size {
            None => 128,
            Some(s) => u32::try_from(*s.get_ref())
                .ok()
                .filter(|n| (1..=4096).contains(n))
                .ok_or_else(|| at(s.span().start, format!("size = {}: expected 1 to 4096 pixels", s.get_ref())))?,
        };
        let samples = match &f.samples {
            None => vec![16],
            Some(v) => counts(v.get_ref()).filter(|c| !c.is_empty() && c.iter().all(|&n| n > 0)).ok_or_else(|| {
                at(v.span().start, "samples: expected a count above 0, or a list of them".to_string())
            })?,
        };
        figures.push(Figure {
            name,
            kind,
            caption: f.caption,
            kernels,
            scene: f.scene.unwrap_or_else(|| "cornell".to_string()),
            size,
            samples,
            seed: f.seed.unwrap_or(1),
            settings: f.settings,
            place,
        });
    }
    Ok(figures)
}

/// A string or a list of strings.
fn strings(v: &toml::Value) -> Option<Vec<String>> {
    match v {
        toml::Value::String(s) => Some(vec![s.clone()]),
        toml::Value::Array(a) => a.iter().map(|x| x.as_str().map(str::to_string)).collect(),
        _ => None,
    }
}

/// A whole number or a list of them.
fn counts(v: &toml::Value) -> Option<Vec<u32>> {
    let one = |x: &toml::Value| x.as_integer().and_then(|n| u32::try_from(n).ok());
    match v {
        toml::Value::Array(a) => a.iter().map(one).collect(),
        x => one(x).map(|n| vec![n]),
    }
}

/// Draws `figure`.
pub fn draw(figure: &Figure, ctx: &Context) -> std::result::Result<Canvas, String> {
    let (_, draw) = KINDS.iter().find(|(k, _)| *k == figure.kind).expect("kinds are checked when the manifest is read");
    draw(figure, ctx)
}

/// Runs `trax figures`: returns what it prints.
pub fn run(args: &FiguresArgs) -> Result<String> {
    let workspace = crate::course::workspace::given_or_current(args.workspace.as_deref())?;
    let manifest = args.manifest.clone().unwrap_or_else(|| workspace.join("slides").join("figures.toml"));
    if args.manifest.is_none() && !manifest.is_file() {
        return Err(Error::input(format!(
            "{} is not there: the figures' manifest is the lecturer's, and a student release leaves it out (its book has the figures themselves)",
            manifest.display()
        )));
    }
    let figures = read_manifest(&manifest)?;
    for only in &args.only {
        if !figures.iter().any(|f| &f.name == only) {
            let names: Vec<&str> = figures.iter().map(|f| f.name.as_str()).collect();
            return Err(Error::usage(format!(
                "--only {only}: {} has no such figure; it lists {}",
                manifest.display(),
                names.join(", ")
            )));
        }
    }
    let chosen: Vec<&Figure> = figures.iter().filter(|f| args.only.is_empty() || args.only.contains(&f.name)).collect();
    let out = args.out.clone().unwrap_or_else(|| workspace.join("slides").join("src").join("figures"));
    std::fs::create_dir_all(&out).map_err(|e| Error::input(format!("{}: {e}", out.display())))?;
    let ctx = Context { workspace, quick: args.quick };
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let bar = indicatif::ProgressBar::new(chosen.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} figures, {elapsed}: {msg}")
                .expect("a valid template"),
        );
        bar
    };
    let mut report = String::new();
    let start = Instant::now();
    for figure in chosen.iter() {
        bar.set_message(figure.name.clone());
        let began = Instant::now();
        let canvas = draw(figure, &ctx).map_err(Error::failed)?;
        let path = out.join(format!("{}.png", figure.name));
        canvas.save(&path).map_err(|e| Error::failed(format!("{}: {e}", path.display())))?;
        report += &format!(
            "{:<24} {}x{} px  {:.1} s  {}\n",
            figure.name,
            canvas.width,
            canvas.height,
            began.elapsed().as_secs_f64(),
            path.display()
        );
        bar.inc(1);
    }
    bar.finish_and_clear();
    report += &format!(
        "{} figure(s){} in {:.1} s\n",
        chosen.len(),
        if args.quick { " (--quick)" } else { "" },
        start.elapsed().as_secs_f64()
    );
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> std::result::Result<Vec<Figure>, String> {
        parse_manifest(text, Path::new("figures.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn a_manifest_reads_with_its_defaults_and_settings() {
        let figures = parse(
            "[[figure]]\nname = \"a\"\nkind = \"filters\"\ncaption = \"c\"\nkernel = [\"box-filter\", \"tent-filter\"]\n\
             samples = [1, 16]\n[figure.settings]\nscale = 3\n\n[[figure]]\nname = \"b\"\nkind = \"onb\"\ncaption = \"d\"\n",
        )
        .unwrap();
        assert_eq!(figures.len(), 2);
        assert_eq!(figures[0].kernels, ["box-filter", "tent-filter"]);
        assert_eq!(figures[0].samples, [1, 16]);
        assert_eq!(figures[0].setting_u32("scale", 1), Ok(3));
        assert_eq!(figures[0].setting_u32("missing", 7), Ok(7));
        assert_eq!((figures[1].size, figures[1].seed, figures[1].scene.as_str()), (128, 1, "cornell"));
        assert_eq!(figures[1].samples, [16]);
        assert_eq!(figures[1].place, "figures.toml:10");
        assert!(figures[1].kernel().unwrap_err().contains("figures.toml:10: figure `b`: needs a `kernel`"));
    }

    #[test]
    fn bad_manifests_name_the_line_and_what_is_wrong() {
        let head = "[[figure]]\nname = \"a\"\ncaption = \"c\"\n";
        for (text, line, says) in [
            (format!("{head}kind = \"pie\"\n"), 4, "is not a kind of figure"),
            (format!("{head}kind = \"onb\"\nkernel = \"warp-drive\"\n"), 5, "no kernel 'warp-drive'"),
            (format!("{head}kind = \"onb\"\nsize = 0\n"), 5, "expected 1 to 4096"),
            (format!("{head}kind = \"onb\"\nsamples = [4, 0]\n"), 5, "a count above 0"),
            (format!("{head}kind = \"onb\"\ncolour = 1\n"), 5, "unknown field `colour`"),
            (format!("{head}kind = \"onb\"\n{head}kind = \"onb\"\n"), 6, "listed twice"),
            ("[[figure]]\nname = \"A b\"\nkind = \"onb\"\ncaption = \"\"\n".to_string(), 2, "lower-case"),
            ("figure = [\n".to_string(), 1, "unclosed array"),
        ] {
            let e = parse(&text).unwrap_err();
            assert!(e.starts_with(&format!("figures.toml:{line}: ")) && e.contains(says), "{text:?}: {e}");
        }
        assert!(parse("").unwrap_err().contains("no [[figure]]"));
    }
}
