//! What a render will do, settled before its first pixel: the kernel, the scene laid out in the
//! machine's memory, the timing model of a timed render, the files it writes, and the sum it
//! starts from (empty, or the saved render `--resume` continues).
//!
//! Everything that can fail before the render fails here, so that a bad flag, file or output
//! path costs no rendering.

use std::path::Path;

use step06_pure_path_tracing::tonemap::ToneMapKind;
use trax_sim::layout::{LayoutError, Settings};
use trax_sim::prelude::*;
use trax_sim::scene::Scene;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::model::TimingModel;

use super::RenderArgs;
use super::args::Checked;
use super::outputs::{self, Files};
use crate::accumulate::{self, Accumulation, Identity};
use crate::error::{Error, Result};
use crate::kernels::Entry;

/// A render ready to run.
pub(super) struct Plan<'a> {
    pub args: &'a RenderArgs,
    pub entry: Entry,
    pub kernel: Box<dyn Kernel + Sync>,
    /// The operator the PNG is tone mapped with, its numbers still to be found from the image.
    pub tonemap: ToneMapKind,
    pub scene: Scene,
    /// Laid out for the largest pass this run takes ([`largest_pass`]: its settings'
    /// `num_samples`, header word 17 before the first pass), with the heap the kernel asks for at
    /// that many samples. Each pass sets its own count ([`Machine::set_pass_samples`]).
    pub machine: Machine,
    /// The machine and its model, for a timed render.
    pub timing: Option<(MachineConfig, TimingModel)>,
    pub files: Files,
    /// The sum the render starts from: empty, or the saved render it continues.
    pub acc: Accumulation,
    /// The render's total: the samples a pixel the sums are to hold when it is done
    /// (`--num-samples`, or the length of `--sample-range`).
    pub total_samples: u32,
}

/// A hash of the bytes of the files the scene was read from ([`accumulate::hash_files`]): the
/// OBJ, the MTL libraries its `mtllib` lines name, the view and the light file.
fn scene_files_hash(scene: &Scene) -> std::result::Result<u64, String> {
    let read = |path: &Path| crate::read_scene_file(path).map_err(|e| format!("cannot read {}: {e}", path.display()));
    let obj = read(&scene.model_path)?;
    let mut files = vec![("obj".to_string(), obj.clone())];
    let dir = scene.model_path.parent().unwrap_or(Path::new(""));
    for line in String::from_utf8_lossy(&obj).lines() {
        let line = line.trim();
        let Some(rest) = line.strip_prefix("mtllib").filter(|r| r.starts_with(char::is_whitespace)) else {
            continue;
        };
        let rest = rest.trim();
        // as the OBJ reader does: one name with spaces if that file exists, else several
        let whole = dir.join(rest);
        let names: Vec<&str> =
            if crate::read_scene_file(&whole).is_ok() { vec![rest] } else { rest.split_whitespace().collect() };
        for name in names {
            // a library the reader could not read would have failed the load
            if let Ok(bytes) = crate::read_scene_file(&dir.join(name)) {
                files.push(("mtl".to_string(), bytes));
            }
        }
    }
    for (role, path) in [("view", &scene.view_path), ("light", &scene.light_path)] {
        if let Some(path) = path {
            files.push((role.to_string(), read(path)?));
        }
    }
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(r, b)| (r.as_str(), b.as_ref())).collect();
    Ok(accumulate::hash_files(&refs))
}

/// Validates `settings` and gives them the heap `kernel` asks for at `settings.num_samples`
/// samples a pixel (one run's: the largest pass of a render in passes).
pub fn with_heap(mut settings: Settings, kernel: &dyn Kernel) -> Result<Settings> {
    settings.validate()?;
    let words = kernel.heap_words(&settings);
    settings.heap_words = u32::try_from(words).ok().filter(|&w| w < i32::MAX as u32).ok_or_else(|| {
        Error::failed(format!(
            "the kernel needs a heap of {words} words at these settings: more than TRaX addresses reach; lower the resolution or the sample count"
        ))
    })?;
    Ok(settings)
}

/// The most samples a pixel that any pass of this run takes: the pass stopped part way in
/// `saved`, if there is one, and then passes of `pass_samples`, but never more than the
/// `total_samples` the render asks for in all (at least 1, so that the settings are valid even
/// when nothing is left to render). The machine's memory, the kernel's heap above all, is sized
/// for this, not for `--pass-samples`: a render of 1 sample a pixel needs the heap of 1 sample.
pub(super) fn largest_pass(pass_samples: u32, total_samples: u32, saved: Option<&Accumulation>) -> u32 {
    let (finished, partial) =
        saved.map_or((0, 0), |s| (s.samples, if s.has_partial() { s.partial_samples } else { 0 }));
    let next = pass_samples.min(total_samples.saturating_sub(finished + partial));
    partial.max(next).max(1)
}

impl<'a> Plan<'a> {
    /// Checks the flags, reads the files, lays the scene out and prepares the outputs. Warnings
    /// about the scene go to stderr.
    pub fn new(args: &'a RenderArgs) -> Result<Plan<'a>> {
        let Checked { entry, pass_samples, first_pass, samples: total_samples, tonemap } = args.check()?;
        let machine_config = if args.timed() { Some(args.machine_config()?) } else { None };
        let files = Files::of(args);
        // The saved render comes first: how far it got decides how large the passes still to
        // run are, and so the memory to lay out.
        let saved = match args.resume {
            true => Some(Accumulation::load(&files.state).map_err(Error::input)?),
            false => None,
        };
        let kernel = entry.kernel(&args.path);
        // Each pass sets its own count in word 17; the fingerprint of a saved render leaves out
        // that word and the heap, so a continuation may lay out another pass size.
        let heap_pass = largest_pass(pass_samples, total_samples, saved.as_ref());
        let settings = with_heap(Settings { num_samples: heap_pass, ..args.settings() }, kernel.as_ref())?;
        let paths = args.scene_paths();
        let scene = crate::load_scene(&paths)?;
        for w in scene.warnings.iter().chain(&entry.scene_warnings(&scene)) {
            eprintln!("warning: {w}");
        }
        let machine = Machine::load(&scene, &settings).map_err(|e| layout_error(e, &paths.model))?;
        let timing = match machine_config {
            Some(config) => {
                let words = machine.memory().len() as u64;
                if words > config.memory.size_words {
                    return Err(Error::failed(format!(
                        "the scene and image need {words} words of memory, more than the {} of the simulated machine's MEMORY line ({})",
                        config.memory.size_words, config.source
                    )));
                }
                let model =
                    TimingModel::new(&config, settings.hardware, !args.l1_off, !args.l2_off, config.memory.size_words);
                Some((config, model))
            }
            None => None,
        };
        // Before the render, so a bad output path does not waste it.
        outputs::prepare_directory(&files.png)?;
        if let Some(json) = &files.json {
            outputs::prepare_directory(json)?;
        }
        let scene_files = scene_files_hash(&scene).map_err(Error::input)?;
        let hardware = settings.hardware;
        let rest = Identity::default()
            .with("kernel", entry.name)
            .with("path-options", format!("{:?}", args.path))
            .with("ray-depth", args.ray_depth)
            .with("epsilon", args.epsilon)
            .with("far", args.far_value)
            .with("background", format!("{:?}", args.background_colour()))
            .with(
                "hardware",
                format!(
                    "{} L2s, {} TMs, {} thread processors of {} threads",
                    hardware.num_l2s, hardware.num_tms, hardware.thread_procs, hardware.threads_per_proc
                ),
            )
            .with("scene-files", format!("{scene_files:016x}"))
            .with("memory", format!("{:016x}", accumulate::memory_fingerprint(&machine)));
        let identity = Accumulation::identity_for(args.width, args.height, args.seed, pass_samples, rest);
        let fresh = Accumulation::new(identity, first_pass).map_err(Error::failed)?;
        let acc = match saved {
            Some(saved) => {
                let cannot = |e: String| Error::input(format!("cannot resume from {}: {e}", files.state.display()));
                saved.matches(&fresh).map_err(cannot)?;
                if saved.first_pass != first_pass {
                    let (a, b) = saved.sample_range();
                    return Err(cannot(format!(
                        "it holds samples {a}..{b}, this render starts at sample {} (--sample-range)",
                        first_pass as u64 * pass_samples as u64
                    )));
                }
                if saved.samples >= total_samples {
                    eprintln!(
                        "{} already holds {} samples a pixel (of the {total_samples} asked for): writing the images again",
                        files.state.display(),
                        saved.samples,
                    );
                }
                saved
            }
            None => fresh,
        };
        Ok(Plan { args, entry, kernel, tonemap, scene, machine, timing, files, acc, total_samples })
    }
}

/// A scene the machine cannot hold: the model's fault if it is empty or too deep, the
/// settings' if the image is too large.
pub(super) fn layout_error(e: LayoutError, model: &Path) -> Error {
    match e {
        LayoutError::EmptyScene | LayoutError::TooDeep { .. } => Error::input(format!("{}: {e}", model.display())),
        _ => e.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pass_never_takes_more_samples_than_the_render_asks_for() {
        assert_eq!(largest_pass(16, 1, None), 1);
        assert_eq!(largest_pass(16, 4, None), 4);
        assert_eq!(largest_pass(16, 16, None), 16);
        assert_eq!(largest_pass(16, 100, None), 16);
        let id = |w, h| Accumulation::identity_for(w, h, 0, 16, Identity::default());
        let mut saved = Accumulation::new(id(8, 8), 0).unwrap();
        saved.add_blocks(&[glam::Vec3::ZERO; 64], 16, &[true]);
        // 16 done: a continuation to 20 runs one pass of 4, to 64 passes of 16
        assert_eq!(largest_pass(16, 20, Some(&saved)), 4);
        assert_eq!(largest_pass(16, 64, Some(&saved)), 16);
        // nothing left to render: still a valid sample count
        assert_eq!(largest_pass(16, 16, Some(&saved)), 1);
        // a pass stopped part way (10 x 10 pixels: two blocks, one finished) is finished first
        let mut partial = Accumulation::new(id(10, 10), 0).unwrap();
        partial.add_blocks(&[glam::Vec3::ZERO; 100], 12, &[true, false]);
        assert!(partial.has_partial());
        assert_eq!(largest_pass(16, 12, Some(&partial)), 12);
        assert_eq!(largest_pass(16, 14, Some(&partial)), 12);
        assert_eq!(largest_pass(16, 40, Some(&partial)), 16);
    }
}
