//! Figures made of renders: panels of images side by side, with what was measured on each.
//!
//! Every number a panel prints comes from the renders of the same run: samples a pixel and
//! rays traced from the run's [`Stats`], cycles from the timing model's report, errors from the
//! render and the step's shipped reference ([`shoot::reference`]). A figure that measures an
//! error renders at its reference's size, scene and depth, in a quick run too; only its sample
//! counts shrink.
//!
//! Errors are relative RMS errors ([`shoot::relative_rmse`]): the root-mean-square difference
//! from the reference's mean over every pixel and channel, over the reference's own RMS value.

use glam::Vec3;
use step06_pure_path_tracing::tonemap::{self, ToneMap, ToneMapKind};
use trax_sim::prelude::Stats;
use trax_sim::scene::Scene;
use trax_testkit::image_check::Estimate;
use trax_testkit::references::ReferenceImage;

use crate::kernels::{self, Entry, PathOptions, Source};

use plotters::style::IntoFont;

use super::canvas::{self, FONT, Panel, Picture, panels};
use super::shoot::{self, Rendered, Shot};
use super::{Canvas, Context, Figure};

/// 1 sample a pixel against 16 with the box filter: the whole images, and the same corner of
/// each enlarged (`settings.crop = [x, y, side]`, in pixels of the full-size image from its top
/// left, shown `settings.zoom` times larger), where a block's edge is jagged at 1 sample and
/// smooth at 16.
pub fn spp(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let name = figure.kernel()?;
    let entry = entry(figure, name)?;
    let scene = load_scene(figure, ctx)?;
    let size = ctx.size(figure);
    let crop = crop(figure, ctx)?;
    let zoom = zoom(figure)?;
    let scale = scale(figure, 1)?;
    let mut shown = Vec::new();
    for &samples in &figure.samples {
        let shot = Shot::new(size, ctx.samples(samples), figure.seed);
        let rendered = shoot::render_named(&scene, name, shot, None).map_err(|e| figure.error(e))?;
        let map = tonemap::resolve(entry.tonemap, &rendered.pixels, None, None);
        let label = vec![spp_label(&rendered.stats), format!("{} rays", grouped(rendered.stats.rays.total()))];
        shown.push((picture(&rendered.pixels, size, &map, 1), label));
    }
    let title = format!("{}, {size}x{size}: the framed part enlarged {zoom}x below", entry.name);
    whole_and_enlarged(&title, shown, crop, zoom, scale)
}

/// Random against jittered positions in the pixel at equal samples, at each count of
/// `samples`, each with its error against `settings.reference`, and that reference.
pub fn pixel_sampling(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let reference = Reference::named(figure, ctx)?;
    let scale = scale(figure, 6)?;
    let entries = figure.kernels.iter().map(|k| entry(figure, k)).collect::<Result<Vec<_>, _>>()?;
    if entries.is_empty() {
        return Err(figure.error("needs a `kernel`: the samplers to compare"));
    }
    let labels = labels(figure)?;
    let mut shown = Vec::new();
    for &samples in &figure.samples {
        let mut taken = None;
        for (entry, name) in entries.iter().zip(&labels) {
            let rendered = reference.render(figure, entry, ctx.samples(samples), &PathOptions::default(), None)?;
            let spp = rendered.stats.samples;
            match taken {
                None => taken = Some((entry.name, spp)),
                Some((first, n)) if n != spp => {
                    return Err(figure.error(format!(
                        "at samples = {samples}, `{}` took {} and `{first}` {}: not equal samples \
                         (jittered sampling takes the largest square count up to N: give square counts)",
                        entry.name,
                        spp_label(&rendered.stats),
                        per_pixel(n, rendered.stats.pixels),
                    )));
                }
                Some(_) => {}
            }
            let map = tonemap::resolve(entry.tonemap, &reference.estimate.mean, None, None);
            let label =
                vec![name.clone(), spp_label(&rendered.stats), format!("rel. RMSE {:.4}", reference.error(&rendered))];
            shown.push(Panel { picture: reference.picture(&rendered.pixels, &map, scale), label });
        }
    }
    let map = tonemap::resolve(entries[0].tonemap, &reference.estimate.mean, None, None);
    shown.push(reference.panel(&map, scale));
    let title = format!("Sample positions in the pixel, {0}x{0}: errors against the reference", reference.image.size);
    layout(&title, &shown, shown.len())
}

/// Box, tent and Gaussian filters (the figure's kernels) at equal samples: the whole images, and
/// the same corner of each enlarged (`settings.crop`, `settings.zoom`, as [`spp`] reads them).
pub fn filters(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    if figure.kernels.is_empty() {
        return Err(figure.error("needs a `kernel`: the filters to compare"));
    }
    let scene = load_scene(figure, ctx)?;
    let size = ctx.size(figure);
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let crop = crop(figure, ctx)?;
    let zoom = zoom(figure)?;
    let scale = scale(figure, 1)?;
    let labels = labels(figure)?;
    let mut shown = Vec::new();
    for (name, label) in figure.kernels.iter().zip(labels) {
        let entry = entry(figure, name)?;
        let rendered = shoot::render_named(&scene, name, Shot::new(size, samples, figure.seed), None)
            .map_err(|e| figure.error(e))?;
        let map = tonemap::resolve(entry.tonemap, &rendered.pixels, None, None);
        shown.push((picture(&rendered.pixels, size, &map, 1), vec![label, spp_label(&rendered.stats)]));
    }
    let title = format!("Pixel filters, {size}x{size}: the framed part enlarged {zoom}x below");
    whole_and_enlarged(&title, shown, crop, zoom, scale)
}

/// Uniform against cosine-weighted ambient occlusion (the figure's kernels) at equal samples,
/// hence equal rays: each image with the rays it traced and its noise, the typical pixel's
/// spread over `settings.seeds` renders with seeds `seed, seed + 1, ...` ([`median_spread`]),
/// and its variance against the least noisy one's. The first render is the one shown, and with
/// `settings.crop` (and `settings.zoom`) the part it frames is enlarged under each.
pub fn ambient_occlusion(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    if figure.kernels.is_empty() {
        return Err(figure.error("needs a `kernel`: the ambient occlusion samplers to compare"));
    }
    let seeds = figure.setting_u32("seeds", 4)?;
    if seeds < 2 {
        return Err(figure.error(format!("settings.seeds = {seeds}: the spread of a pixel needs 2 seeds or more")));
    }
    let scene = load_scene(figure, ctx)?;
    let size = ctx.size(figure);
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let scale = scale(figure, 1)?;
    let mut measured = Vec::new();
    for (name, label) in figure.kernels.iter().zip(labels(figure)?) {
        let entry = entry(figure, name)?;
        let mut images = Vec::new();
        let mut first = None;
        for k in 0..seeds as u64 {
            let shot = Shot::new(size, samples, figure.seed + k);
            let rendered = shoot::render_named(&scene, name, shot, None).map_err(|e| figure.error(e))?;
            images.push(rendered.pixels.clone());
            first.get_or_insert(rendered);
        }
        let first = first.expect("two seeds at least");
        measured.push((entry, label, median_spread(&images), first));
    }
    let lowest = measured.iter().map(|(_, _, noise, _)| *noise).fold(f64::INFINITY, f64::min);
    let shown: Vec<(Picture, Vec<String>)> = measured
        .iter()
        .map(|(entry, name, noise, rendered)| {
            let map = tonemap::resolve(entry.tonemap, &rendered.pixels, None, None);
            let label = vec![
                name.clone(),
                format!("{}, {} rays", spp_label(&rendered.stats), grouped(rendered.stats.rays.total())),
                format!("noise {noise:.4}, variance {:.2}x", (noise / lowest).powi(2)),
            ];
            (picture(&rendered.pixels, size, &map, 1), label)
        })
        .collect();
    let title = format!("Ambient occlusion, {size}x{size}: noise over {seeds} seeds (median pixel)");
    if figure.settings.contains_key("crop") {
        whole_and_enlarged(&title, shown, crop(figure, ctx)?, zoom(figure)?, scale)
    } else {
        let columns = shown.len();
        let cells: Vec<Panel> =
            shown.into_iter().map(|(picture, label)| Panel { picture: picture.enlarged(scale), label }).collect();
        layout(&title, &cells, columns)
    }
}

/// Kajiya path tracing's two ways to spend rays: `settings.gi_rays = N` GI rays at the first hit
/// and 1 sample a pixel, against 1 GI ray and as many samples a pixel as trace as many rays
/// ([`equal_ray_samples`], from a 1-sample render), each with the rays its run traced and its
/// error against `settings.reference`.
pub fn gi_rays(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let reference = Reference::named(figure, ctx)?;
    let scale = scale(figure, 6)?;
    let entry = entry(figure, figure.kernel()?)?;
    let gi = figure.setting_u32("gi_rays", 16)?;
    // the figure's own count is checked, also in a quick run, where it may shrink to 1
    let asked = PathOptions { gi_rays: gi, ..PathOptions::default() };
    asked
        .validate()
        .and_then(|()| asked.check_for(&entry))
        .map_err(|e| figure.error(format!("settings.gi_rays: {e}")))?;
    let gi = ctx.samples(gi);
    let branched = PathOptions { gi_rays: gi, ..PathOptions::default() };
    let options = PathOptions::default();
    let many_gi = reference.render(figure, &entry, 1, &branched, None)?;
    let one = reference.render(figure, &entry, 1, &options, None)?;
    let samples = equal_ray_samples(many_gi.stats.rays.total(), one.stats.rays.total());
    let many_spp = reference.render(figure, &entry, samples, &options, None)?;
    let map = tonemap::resolve(entry.tonemap, &reference.estimate.mean, None, None);
    let panel = |rendered: &Rendered, how: String| Panel {
        picture: reference.picture(&rendered.pixels, &map, scale),
        label: vec![
            how,
            format!("{} rays", grouped(rendered.stats.rays.total())),
            format!("rel. RMSE {:.4}", reference.error(rendered)),
        ],
    };
    let shown = [
        panel(&many_gi, format!("{}, {gi} GI rays", spp_label(&many_gi.stats))),
        panel(&many_spp, format!("{}, 1 GI ray", spp_label(&many_spp.stats))),
        reference.panel(&map, scale),
    ];
    let title = format!("{}, {1}x{1}: equal rays, errors against the reference", entry.name, reference.image.size);
    layout(&title, &shown, shown.len())
}

/// The figure's kernel at each maximum path depth of `settings.depths` (1 to 8 by default), as
/// a strip; each image is labelled with the rays its render traced. One tone map for all,
/// resolved on the deepest image, so that they compare.
pub fn depth_strip(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let name = figure.kernel()?;
    let entry = entry(figure, name)?;
    let depths = figure.setting_u32s("depths", &[1, 2, 3, 4, 5, 6, 7, 8])?;
    if depths.is_empty() || depths.contains(&0) {
        return Err(figure.error(format!("settings.depths = {depths:?}: expected depths of 1 segment or more")));
    }
    let scene = load_scene(figure, ctx)?;
    let size = ctx.size(figure);
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let scale = scale(figure, 1)?;
    let mut renders = Vec::new();
    for &depth in &depths {
        let shot = Shot::new(size, samples, figure.seed).depth(depth);
        renders.push(shoot::render_named(&scene, name, shot, None).map_err(|e| figure.error(e))?);
    }
    let deepest = depths.iter().enumerate().max_by_key(|(_, d)| **d).map(|(k, _)| k).expect("a depth at least");
    let converged = exposure_image(figure, ctx)?;
    let map = tonemap::resolve(entry.tonemap, converged.as_deref().unwrap_or(&renders[deepest].pixels), None, None);
    let shown: Vec<Panel> = renders
        .iter()
        .zip(&depths)
        .map(|(rendered, depth)| Panel {
            picture: picture(&rendered.pixels, size, &map, scale),
            label: vec![format!("depth {depth}"), format!("{} rays", short(rendered.stats.rays.total()))],
        })
        .collect();
    let title = format!(
        "{}, {size}x{size}, {}: the maximum path depth, and the rays it took",
        entry.name,
        spp_label(&renders[0].stats)
    );
    layout(&title, &shown, shown.len())
}

/// Russian roulette (from `settings.roulette_from` segments, 5 by default) against none, on
/// the timing model (`settings.config`, a machine config relative to the workspace; simtrax's
/// default machine without it): the simulated cycles of each run, the rays it traced, and its
/// error against `settings.reference`.
pub fn roulette(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let reference = Reference::named(figure, ctx)?;
    let scale = scale(figure, 6)?;
    let entry = entry(figure, figure.kernel()?)?;
    if !matches!(entry.source, Source::Configured(_)) {
        return Err(figure.error(format!(
            "kernel `{}` does not end paths by Russian roulette: give a path tracer (kajiya-path-tracing, pure-path-tracing)",
            entry.name
        )));
    }
    let from = figure.setting_u32("roulette_from", 5)?;
    let config = figure.settings.get("config").map(|_| figure.setting_str("config", "")).transpose()?;
    let machine = shoot::machine(ctx, config).map_err(|e| figure.error(e))?;
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let map = tonemap::resolve(entry.tonemap, &reference.estimate.mean, None, None);
    let mut shown = Vec::new();
    for (how, options) in [
        (format!("roulette from segment {from}"), PathOptions { roulette_from: from, ..PathOptions::default() }),
        (
            format!("no roulette, depth {}", reference.image.depth),
            PathOptions { no_roulette: true, ..PathOptions::default() },
        ),
    ] {
        let rendered = reference.render(figure, &entry, samples, &options, Some(&machine))?;
        let cycles = rendered.timing.as_ref().map(|t| t.cycles).expect("a timed render has a timing report");
        let label = vec![
            how,
            format!("{} cycles", grouped(cycles)),
            format!("{} rays", grouped(rendered.stats.rays.total())),
            format!("rel. RMSE {:.4}", reference.error(&rendered)),
        ];
        shown.push(Panel { picture: reference.picture(&rendered.pixels, &map, scale), label });
    }
    shown.push(reference.panel(&map, scale));
    let title = format!(
        "{}, {1}x{1}, {2}: simulated cycles and error",
        entry.name,
        reference.image.size,
        per_pixel(samples as u64, 1)
    );
    layout(&title, &shown, shown.len())
}

/// Kajiya path tracing against pure path tracing (the figure's kernels) at equal samples, each
/// beside its own reference (`settings.references`, one a kernel, in the same order) and with
/// its error against it.
pub fn kajiya_vs_pure(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let names = figure.setting_strs("references", &[])?;
    if names.len() != figure.kernels.len() || names.is_empty() {
        return Err(figure.error(format!(
            "settings.references names {} reference(s) for {} kernel(s): give one a kernel, in the same order",
            names.len(),
            figure.kernels.len()
        )));
    }
    let scale = scale(figure, 6)?;
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let mut shown = Vec::new();
    for ((name, reference), label) in figure.kernels.iter().zip(&names).zip(labels(figure)?) {
        let entry = entry(figure, name)?;
        let reference = Reference::load(figure, ctx, reference)?;
        let rendered = reference.render(figure, &entry, samples, &PathOptions::default(), None)?;
        let map = tonemap::resolve(entry.tonemap, &reference.estimate.mean, None, None);
        let label = vec![
            label,
            format!("{}, {} rays", spp_label(&rendered.stats), grouped(rendered.stats.rays.total())),
            format!("rel. RMSE {:.4}", reference.error(&rendered)),
        ];
        shown.push(Panel { picture: reference.picture(&rendered.pixels, &map, scale), label });
        shown.push(reference.panel(&map, scale));
    }
    layout("Each step at equal samples beside its reference, with its error", &shown, shown.len())
}

/// One render of the figure's kernel before tone mapping (clamped to [0, 1]) and after each
/// operator of [`ToneMapKind::ALL`], its exposure (and Reinhard's white point) resolved on the
/// image as `trax render` resolves them.
pub fn tone_mapping(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let name = figure.kernel()?;
    let scene = load_scene(figure, ctx)?;
    let size = ctx.size(figure);
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let rendered =
        shoot::render_named(&scene, name, Shot::new(size, samples, figure.seed), None).map_err(|e| figure.error(e))?;
    let pixels = &rendered.pixels;
    let scale = scale(figure, 1)?;
    let converged = exposure_image(figure, ctx)?;
    let shown: Vec<Panel> = ToneMapKind::ALL
        .iter()
        .map(|&kind| {
            let map = tonemap::resolve(kind, converged.as_deref().unwrap_or(pixels), None, None);
            Panel { picture: picture(pixels, size, &map, scale), label: operator_label(&map, pixels) }
        })
        .collect();
    let title = format!("{name}, {size}x{size}, {}: before and after tone mapping", spp_label(&rendered.stats));
    layout(&title, &shown, shown.len())
}

/// A scene rendered by the figure's kernel and tone mapped as `trax render` would (the kernel's
/// operator), with the rays it took; `settings.crop` and `settings.zoom`, if given, add an
/// enlarged part of it beside it.
pub fn scene(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let name = figure.kernel()?;
    let entry = entry(figure, name)?;
    let scene = load_scene(figure, ctx)?;
    let size = ctx.size(figure);
    let samples = ctx.samples(one(figure, &figure.samples, "samples")?);
    let rendered =
        shoot::render_named(&scene, name, Shot::new(size, samples, figure.seed), None).map_err(|e| figure.error(e))?;
    let converged = exposure_image(figure, ctx)?;
    let map = tonemap::resolve(entry.tonemap, converged.as_deref().unwrap_or(&rendered.pixels), None, None);
    let scale = scale(figure, 1)?;
    let whole = picture(&rendered.pixels, size, &map, 1);
    let label = vec![
        format!("{}, {}", spp_label(&rendered.stats), map.name()),
        format!("{} rays", grouped(rendered.stats.rays.total())),
    ];
    let title = format!("{}: {name}, {size}x{size}", figure.scene);
    if figure.settings.contains_key("crop") {
        let (x, y, side) = crop(figure, ctx)?;
        let zoom = zoom(figure)?;
        let mut marked = whole.enlarged(scale);
        outline(&mut marked, x * scale, y * scale, side * scale);
        let part = whole.crop(x, y, side, side).enlarged(zoom);
        let shown = [Panel { picture: marked, label }, Panel::new(part, &[&format!("enlarged {zoom}x")])];
        layout(&title, &shown, 2)
    } else {
        layout(&title, &[Panel { picture: whole.enlarged(scale), label }], 1)
    }
}

// ---- What the kinds share ------------------------------------------------------------------

/// A kernel of `trax steps` by name, its error naming the figure.
fn entry(figure: &Figure, name: &str) -> Result<Entry, String> {
    kernels::find(name).map_err(|e| figure.error(e))
}

/// The figure's scene, loaded.
fn load_scene(figure: &Figure, ctx: &Context) -> Result<Scene, String> {
    shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(format!("scene `{}`: {e}", figure.scene)))
}

/// What the panels call the figure's kernels: `settings.labels`, one a kernel, or their names.
fn labels(figure: &Figure) -> Result<Vec<String>, String> {
    let labels = figure.setting_strs("labels", &[])?;
    if labels.is_empty() {
        return Ok(figure.kernels.clone());
    }
    if labels.len() != figure.kernels.len() {
        return Err(figure.error(format!(
            "settings.labels gives {} label(s) for {} kernel(s): give one a kernel, in the same order",
            labels.len(),
            figure.kernels.len()
        )));
    }
    Ok(labels)
}

/// The one value of a list the figure gives (`samples`, ...), or an error naming it.
fn one(figure: &Figure, values: &[u32], what: &str) -> Result<u32, String> {
    match values {
        [n] => Ok(*n),
        _ => Err(figure.error(format!("{what} = {values:?}: this kind takes one count"))),
    }
}

/// `settings.zoom` (3 by default): how many times larger an enlarged part is shown.
fn zoom(figure: &Figure) -> Result<u32, String> {
    let zoom = figure.setting_u32("zoom", 3)?;
    if !(1..=16).contains(&zoom) {
        return Err(figure.error(format!("settings.zoom = {zoom}: expected 1 to 16")));
    }
    Ok(zoom)
}

/// `settings.scale` (`default` unless given): how many times larger a render is shown, its
/// pixels kept visible (a reference's size is small).
fn scale(figure: &Figure, default: u32) -> Result<u32, String> {
    let scale = figure.setting_u32("scale", default)?;
    if !(1..=16).contains(&scale) {
        return Err(figure.error(format!("settings.scale = {scale}: expected 1 to 16")));
    }
    Ok(scale)
}

/// `settings.crop = [x, y, side]`: a square part of the image, in pixels of the full-size image
/// from its top left (the middle quarter by default), scaled to the size this run renders at.
fn crop(figure: &Figure, ctx: &Context) -> Result<(u32, u32, u32), String> {
    let full = figure.size;
    let given = figure.setting_u32s("crop", &[full * 3 / 8, full * 3 / 8, (full / 4).max(1)])?;
    let [x, y, side] = given[..] else {
        return Err(figure.error(format!("settings.crop = {given:?}: expected [x, y, side]")));
    };
    if side == 0 || x + side > full || y + side > full {
        return Err(figure.error(format!(
            "settings.crop = [{x}, {y}, {side}]: expected a square of 1 pixel or more inside the {full}x{full} image"
        )));
    }
    Ok(scaled_crop((x, y, side), full, ctx.size(figure)))
}

/// A crop `(x, y, side)` of a `full`-pixel image moved to an image of `size` pixels: scaled,
/// at least 1 pixel, and still inside.
fn scaled_crop((x, y, side): (u32, u32, u32), full: u32, size: u32) -> (u32, u32, u32) {
    let scale = |v: u32| (u64::from(v) * u64::from(size) / u64::from(full)) as u32;
    let side = scale(side).clamp(1, size);
    (scale(x).min(size - side), scale(y).min(size - side), side)
}

/// Whole pictures in a row, shown `scale` times larger, each with its label and the crop marked
/// on it, and under each the same crop enlarged `zoom` times.
fn whole_and_enlarged(
    title: &str,
    shown: Vec<(Picture, Vec<String>)>,
    (x, y, side): (u32, u32, u32),
    zoom: u32,
    scale: u32,
) -> Result<Canvas, String> {
    let columns = shown.len();
    let mut cells: Vec<Panel> = Vec::with_capacity(2 * columns);
    let mut parts = Vec::with_capacity(columns);
    for (picture, label) in shown {
        parts.push(Panel::new(picture.crop(x, y, side, side).enlarged(zoom), &[]));
        let mut marked = picture.enlarged(scale);
        outline(&mut marked, x * scale, y * scale, side * scale);
        cells.push(Panel { picture: marked, label });
    }
    cells.extend(parts);
    layout(title, &cells, columns)
}

/// Margin of [`panels`] around its panels, and the height of its title's line, in pixels.
const GAP: u32 = 12;
const TITLE: u32 = 22;
/// Text sizes [`panels`] writes its title and its labels in.
const TITLE_TEXT: u32 = TITLE - 4;
const LABEL_TEXT: u32 = 14;

/// The width of `text` in pixels, in [`FONT`] at `size` pixels.
fn text_width(text: &str, size: u32) -> u32 {
    canvas::fonts();
    (FONT, f64::from(size)).into_font().box_size(text).map_or(0, |(w, _)| w)
}

/// [`panels`], made wide enough for its text: a label line wider than the pictures widens
/// every cell (white on the right of each picture), and a title wider than the panels widens
/// the canvas, with the panels centred under it.
fn layout(title: &str, cells: &[Panel], columns: usize) -> Result<Canvas, String> {
    let picture_w = cells.iter().map(|c| c.picture.width).max().unwrap_or(0);
    let label_w = cells.iter().flat_map(|c| &c.label).map(|l| text_width(l, LABEL_TEXT)).max().unwrap_or(0);
    let widened: Vec<Panel>;
    let cells = if label_w > picture_w {
        widened =
            cells.iter().map(|c| Panel { picture: padded(&c.picture, label_w), label: c.label.clone() }).collect();
        &widened
    } else {
        cells
    };
    let title_w = text_width(title, TITLE_TEXT) + 2 * GAP;
    let body = panels("", cells, columns)?;
    if title_w <= body.width {
        return panels(title, cells, columns);
    }
    let band = TITLE + GAP;
    let mut canvas = Canvas::new(title_w, body.height + band);
    let body_w = body.width;
    canvas.place(&Picture { width: body.width, height: body.height, rgb: body.rgb }, (title_w - body_w) / 2, band);
    canvas.text(title, GAP as i32, GAP as i32, TITLE_TEXT)?;
    Ok(canvas)
}

/// `picture` with white columns on its right up to `width` pixels.
fn padded(picture: &Picture, width: u32) -> Picture {
    let width = width.max(picture.width);
    let mut rgb = Vec::with_capacity(3 * width as usize * picture.height as usize);
    for row in picture.rgb.chunks(3 * picture.width as usize) {
        rgb.extend_from_slice(row);
        rgb.resize(rgb.len() + 3 * (width - picture.width) as usize, 255);
    }
    Picture { width, height: picture.height, rgb }
}

/// Marks the square `side` pixels wide at `(x, y)` on `picture` with a one-pixel frame just
/// outside it (inside it where the picture ends).
fn outline(picture: &mut Picture, x: u32, y: u32, side: u32) {
    const MARK: [u8; 3] = [255, 200, 0];
    let (w, h) = (picture.width as i64, picture.height as i64);
    let (x0, y0) = (i64::from(x) - 1, i64::from(y) - 1);
    let (x1, y1) = (i64::from(x + side), i64::from(y + side));
    let (x0, y0, x1, y1) = (x0.max(0), y0.max(0), x1.min(w - 1), y1.min(h - 1));
    let mut set = |px: i64, py: i64| {
        let at = 3 * (py * w + px) as usize;
        picture.rgb[at..at + 3].copy_from_slice(&MARK);
    };
    for px in x0..=x1 {
        set(px, y0);
        set(px, y1);
    }
    for py in y0..=y1 {
        set(x0, py);
        set(x1, py);
    }
}

/// The image a figure's tone map is resolved on, if not on its own render: the converged mean of
/// the step's reference image `settings.exposure_from` names (of the same scene). A noisy
/// render's log-average luminance is led down by its darkest pixels (a path tracer's pixels that
/// no path lit), so the exposure it gives is too bright for the image the render converges to.
fn exposure_image(figure: &Figure, ctx: &Context) -> Result<Option<Vec<Vec3>>, String> {
    if !figure.settings.contains_key("exposure_from") {
        return Ok(None);
    }
    let name = figure.setting_str("exposure_from", "")?;
    let (_, estimate) =
        shoot::reference(ctx, name).map_err(|e| figure.error(format!("settings.exposure_from: {e}")))?;
    Ok(Some(estimate.mean))
}

/// A linear image (framebuffer order) of `size x size` pixels through `map`, shown `scale`
/// times larger.
fn picture(pixels: &[Vec3], size: u32, map: &ToneMap, scale: u32) -> Picture {
    let picture = Picture::tone_mapped(size, size, pixels, map);
    if scale == 1 { picture } else { picture.enlarged(scale) }
}

/// A figure's reference image: its settings, its converged estimate, and its scene.
struct Reference {
    image: &'static ReferenceImage,
    estimate: Estimate,
    scene: Scene,
}

impl Reference {
    /// The reference `settings.reference` names.
    fn named(figure: &Figure, ctx: &Context) -> Result<Reference, String> {
        if !figure.settings.contains_key("reference") {
            return Err(figure.error("needs settings.reference: the step's reference image it measures errors against"));
        }
        Reference::load(figure, ctx, figure.setting_str("reference", "")?)
    }

    /// The reference image `name` of the steps, with its scene.
    fn load(figure: &Figure, ctx: &Context, name: &str) -> Result<Reference, String> {
        let (image, estimate) = shoot::reference(ctx, name).map_err(|e| figure.error(e))?;
        if (estimate.width, estimate.height) != (image.size, image.size) {
            return Err(figure.error(format!(
                "the reference image {name} is {}x{}, its settings say {}x{}",
                estimate.width, estimate.height, image.size, image.size
            )));
        }
        let scene = shoot::reference_scene(ctx, image).map_err(|e| figure.error(e))?;
        Ok(Reference { image, estimate, scene })
    }

    /// `entry`'s kernel with `options` on the reference's scene, at its size and depth.
    fn render(
        &self,
        figure: &Figure,
        entry: &Entry,
        samples: u32,
        options: &PathOptions,
        timing: Option<&trax_sim::timing::config::MachineConfig>,
    ) -> Result<Rendered, String> {
        let kernel = shoot::kernel(entry.name, options).map_err(|e| figure.error(e))?;
        let shot = Shot::new(self.image.size, samples, figure.seed).depth(self.image.depth);
        shoot::render(&self.scene, kernel.as_ref(), shot, timing).map_err(|e| figure.error(e))
    }

    /// The relative RMS error of a render against the reference's mean.
    fn error(&self, rendered: &Rendered) -> f64 {
        shoot::relative_rmse(&rendered.pixels, &self.estimate.mean)
    }

    /// A render at the reference's size as a picture, enlarged `scale` times.
    fn picture(&self, pixels: &[Vec3], map: &ToneMap, scale: u32) -> Picture {
        picture(pixels, self.image.size, map, scale)
    }

    /// The reference itself, with the samples it averages.
    fn panel(&self, map: &ToneMap, scale: u32) -> Panel {
        let label = vec![
            "reference".to_string(),
            format!("{} spp", grouped(self.image.reference.total())),
            self.image.name.to_string(),
        ];
        Panel { picture: self.picture(&self.estimate.mean, map, scale), label }
    }
}

/// "16 spp": the camera samples a pixel the run took.
fn spp_label(stats: &Stats) -> String {
    per_pixel(stats.samples, stats.pixels)
}

/// "16 spp" for `samples` over `pixels` pixels, with a decimal when they do not divide.
fn per_pixel(samples: u64, pixels: u64) -> String {
    let pixels = pixels.max(1);
    if samples.is_multiple_of(pixels) {
        format!("{} spp", grouped(samples / pixels))
    } else {
        format!("{:.2} spp", samples as f64 / pixels as f64)
    }
}

/// `n` with its digits in groups of three: 1,234,567.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A count in three figures: 980, 1.23 k, 45.6 M.
fn short(n: u64) -> String {
    let x = n as f64;
    let (value, unit) = match n {
        0..1_000 => return n.to_string(),
        1_000..1_000_000 => (x / 1e3, "k"),
        1_000_000..1_000_000_000 => (x / 1e6, "M"),
        _ => (x / 1e9, "G"),
    };
    let decimals = if value < 10.0 {
        2
    } else if value < 100.0 {
        1
    } else {
        0
    };
    format!("{value:.decimals$} {unit}")
}

/// The samples a pixel with one GI ray that trace about as many rays as `target`, given that
/// one sample a pixel traced `one_sample` rays: the nearest whole count, at least 1.
fn equal_ray_samples(target: u64, one_sample: u64) -> u32 {
    let one_sample = one_sample.max(1);
    let nearest = (target + one_sample / 2) / one_sample;
    u32::try_from(nearest).unwrap_or(u32::MAX).max(1)
}

/// The noise of the typical pixel, from renders of the same image with different seeds: the
/// median over the pixels of the sample standard deviation of a pixel's luminance over the
/// renders (`n - 1` in the denominator), over the mean luminance of the renders' mean image.
/// The median, unlike a mean, is not led by the few pixels on an edge, whose spread comes from
/// where the samples fall in the pixel. 0 for fewer than two renders or a black mean.
fn median_spread(images: &[Vec<Vec3>]) -> f64 {
    let n = images.len();
    let Some(first) = images.first() else { return 0.0 };
    if n < 2 || first.is_empty() {
        return 0.0;
    }
    let mut spreads = Vec::with_capacity(first.len());
    let mut total = 0.0;
    for p in 0..first.len() {
        let values: Vec<f64> = images.iter().map(|image| f64::from(tonemap::luminance(image[p]))).collect();
        let mean = values.iter().sum::<f64>() / n as f64;
        let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
        spreads.push(variance.sqrt());
        total += mean;
    }
    let mean = total / first.len() as f64;
    spreads.sort_by(f64::total_cmp);
    let k = spreads.len();
    let median = if k % 2 == 1 { spreads[k / 2] } else { (spreads[k / 2 - 1] + spreads[k / 2]) / 2.0 };
    if mean > 0.0 { median / mean } else { 0.0 }
}

/// What a tone map panel says: the operator, its parameters, and for the clamped image the
/// share of pixels that clip.
fn operator_label(map: &ToneMap, pixels: &[Vec3]) -> Vec<String> {
    match *map {
        ToneMap::Clamp => {
            let clipped = pixels.iter().filter(|c| c.max_element() > 1.0).count();
            vec![
                "clamp (before)".to_string(),
                format!("{:.1} % clip", 100.0 * clipped as f64 / pixels.len().max(1) as f64),
            ]
        }
        ToneMap::Exposure { exposure } => vec!["exposure".to_string(), format!("x {exposure:.3}")],
        ToneMap::Reinhard { exposure, white } => {
            vec!["reinhard".to_string(), format!("x {exposure:.3}"), format!("white {white:.3}")]
        }
        ToneMap::Filmic { exposure } => vec!["filmic".to_string(), format!("x {exposure:.3}")],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_grouped_by_thousands() {
        for (n, text) in [(0, "0"), (999, "999"), (1000, "1,000"), (123456, "123,456"), (1234567, "1,234,567")] {
            assert_eq!(grouped(n), text);
        }
        assert_eq!(per_pixel(16 * 1024, 1024), "16 spp");
        for (n, text) in
            [(980, "980"), (1234, "1.23 k"), (45_600_000, "45.6 M"), (999_400, "999 k"), (7_000_000_000, "7.00 G")]
        {
            assert_eq!(short(n), text);
        }
        assert_eq!(per_pixel(1500, 1000), "1.50 spp");
    }

    #[test]
    fn equal_rays_take_the_nearest_sample_count() {
        // 16 GI rays traced 13,000 rays where 1 sample traced 1,000: 13 samples trace as many
        assert_eq!(equal_ray_samples(13_000, 1_000), 13);
        assert_eq!(equal_ray_samples(13_499, 1_000), 13);
        assert_eq!(equal_ray_samples(13_500, 1_000), 14);
        // never 0 samples, even for a target below one sample's rays or a run of no rays
        assert_eq!(equal_ray_samples(100, 1_000), 1);
        assert_eq!(equal_ray_samples(5, 0), 5);
    }

    #[test]
    fn the_noise_is_the_median_pixel_spread_over_the_mean() {
        // three pixels over two seeds: spreads of 0, √2 and 2√2 in luminance (grey, so luminance
        // is the value), the median √2; the mean image's mean luminance is (1 + 2 + 3) / 3 = 2
        let images = [
            vec![Vec3::splat(1.0), Vec3::splat(1.0), Vec3::splat(1.0)],
            vec![Vec3::splat(1.0), Vec3::splat(3.0), Vec3::splat(5.0)],
        ];
        assert!((median_spread(&images) - 2f64.sqrt() / 2.0).abs() < 1e-9, "{}", median_spread(&images));
        // a wild pixel (one of five) does not move the median spread, only the mean it is over
        let calm = [vec![Vec3::ONE; 5], vec![Vec3::splat(1.5); 5]];
        let mut wild = calm.clone();
        wild[1][0] = Vec3::splat(1000.0);
        let absolute = |images: &[Vec<Vec3>]| median_spread(images) * mean_luminance(&mean_of(images));
        assert!((absolute(&calm) - 0.5 / 2f64.sqrt()).abs() < 1e-6, "{}", absolute(&calm));
        assert!((absolute(&wild) - absolute(&calm)).abs() < 1e-6, "{} against {}", absolute(&wild), absolute(&calm));
        // the same render twice has no spread; fewer than two renders have none to measure
        assert_eq!(median_spread(&[vec![Vec3::ONE; 4], vec![Vec3::ONE; 4]]), 0.0);
        assert_eq!(median_spread(&[vec![Vec3::ONE; 4]]), 0.0);
    }

    fn mean_luminance(pixels: &[Vec3]) -> f64 {
        pixels.iter().map(|&c| f64::from(tonemap::luminance(c))).sum::<f64>() / pixels.len() as f64
    }

    fn mean_of(images: &[Vec<Vec3>]) -> Vec<Vec3> {
        (0..images[0].len()).map(|p| images.iter().map(|i| i[p]).sum::<Vec3>() / images.len() as f32).collect()
    }

    #[test]
    fn crops_move_to_a_smaller_image_and_stay_inside() {
        assert_eq!(scaled_crop((48, 64, 32), 128, 128), (48, 64, 32));
        assert_eq!(scaled_crop((48, 64, 32), 128, 32), (12, 16, 8));
        // a crop at the far corner of a tiny image is still inside it, at least a pixel wide
        assert_eq!(scaled_crop((127, 127, 1), 128, 16), (15, 15, 1));
        assert_eq!(scaled_crop((0, 0, 128), 128, 16), (0, 0, 16));
    }

    #[test]
    fn an_outline_frames_the_crop_and_leaves_the_inside() {
        let mut p = Picture::clamped(8, 8, &[Vec3::ZERO; 64]);
        outline(&mut p, 2, 2, 3);
        let at = |x: u32, y: u32| p.rgb[3 * (y * 8 + x) as usize];
        assert_eq!((at(1, 1), at(5, 5), at(1, 3), at(3, 5)), (255, 255, 255, 255));
        assert_eq!((at(2, 2), at(4, 4), at(0, 0), at(6, 6)), (0, 0, 0, 0));
        // at the picture's edge the frame is drawn on the last pixels inside it
        let mut q = Picture::clamped(4, 4, &[Vec3::ZERO; 16]);
        outline(&mut q, 0, 0, 4);
        assert_eq!((q.rgb[0], q.rgb[3 * 15]), (255, 255));
    }
}
