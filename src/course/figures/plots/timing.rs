//! The timing model's figures: kinds `timing-steps` (the steps' kernels side by side),
//! `timing-spp` (cycles and hit rates against samples a pixel) and `timing-ao` (step 04's two
//! samplers at equal noise), drawn as bar charts.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use step01_pixel_sampling::pixel_centre;
use step04_hemisphere_sampling::{AmbientOcclusion, AoSettings, COSINE, UNIFORM};
use trax_sim::prelude::*;
use trax_sim::scene::Scene;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::report::TimingReport;
use trax_sim::timing::{CacheStats, UnitClass};

use super::{
    Area, BLUE, Drawn, GREEN, Look, MARGIN, ORANGE, PLOTS_TOP, RED, chart, font, mesh, plotted, sample_counts,
    thousands,
};
use crate::course::figures::shoot::{self, Shot, kernel, machine, render};
use crate::course::figures::{Canvas, Context, Figure};
use crate::kernels::PathOptions;

// ---- bar charts ----------------------------------------------------------------------------------

/// How a bar chart is set up.
const LOOK: Look =
    Look { margin: 8, x_labels: 44, y_labels: 72, desc_size: 13.0, fine: WHITE, bold: RGBColor(230, 230, 230) };

/// One bar of a bar chart: its label under the axis, its height, the text over it.
struct Bar {
    label: String,
    value: f64,
    text: String,
    colour: RGBColor,
}

/// Bars side by side, named under their labels.
struct Group {
    name: String,
    bars: Vec<Bar>,
}

/// Draws `groups` of bars on `area` over the range `y` (bars rise from `y.start`), each bar's
/// text over it, its label and its group's name under the axis.
fn bar_chart(
    area: &Area<'_>,
    caption: &str,
    y_desc: &str,
    groups: &[Group],
    y: std::ops::Range<f64>,
    y_format: &dyn Fn(&f64) -> String,
) -> Drawn {
    let mut chart = chart(area, &LOOK, Some(caption), 0f64..groups.len() as f64, y.clone())?;
    mesh(&mut chart, &LOOK).disable_x_mesh().x_labels(0).y_desc(y_desc).y_label_formatter(y_format).draw()?;
    // where the labels go, in the area's pixels: under the axis at each bar's and group's centre
    let base = area.get_base_pixel();
    let under = |x: f64| {
        let (px, py) = chart.backend_coord(&(x, y.start));
        (px - base.0, py - base.1)
    };
    let mut labels = Vec::new();
    for (g, group) in groups.iter().enumerate() {
        let width = 0.8 / group.bars.len().max(1) as f64;
        let below = if group.bars.iter().all(|b| b.label.is_empty()) { 6 } else { 23 };
        for (i, bar) in group.bars.iter().enumerate() {
            let at = under(g as f64 + 0.1 + (i as f64 + 0.5) * width);
            labels.push((bar.label.as_str(), 12.0, (at.0, at.1 + 5)));
        }
        let at = under(g as f64 + 0.5);
        labels.push((group.name.as_str(), 13.0, (at.0, at.1 + below)));
    }
    for (g, group) in groups.iter().enumerate() {
        let width = 0.8 / group.bars.len().max(1) as f64;
        for (i, bar) in group.bars.iter().enumerate() {
            let x0 = g as f64 + 0.1 + i as f64 * width;
            let (lo, hi) = (x0 + 0.08 * width, x0 + 0.92 * width);
            let top = bar.value.clamp(y.start, y.end);
            chart.draw_series(std::iter::once(Rectangle::new([(lo, y.start), (hi, top)], bar.colour.filled())))?;
            let centre = Pos::new(HPos::Center, VPos::Bottom);
            chart.draw_series(std::iter::once(
                EmptyElement::at((x0 + width / 2.0, top))
                    + Text::new(bar.text.clone(), (0, -3), font(12.0).pos(centre)),
            ))?;
        }
    }
    for (text, size, at) in labels {
        area.draw_text(text, &font(size).pos(Pos::new(HPos::Center, VPos::Top)), at)?;
    }
    Ok(())
}

/// A count of cycles, short: `831 k`, `13.0 M`, `1.21 G`.
fn short(v: f64) -> String {
    let (scaled, unit) = match v.abs() {
        a if a >= 1e9 => (v / 1e9, " G"),
        a if a >= 1e6 => (v / 1e6, " M"),
        a if a >= 1e3 => (v / 1e3, " k"),
        _ => (v, ""),
    };
    let digits = if scaled.abs() >= 100.0 || unit.is_empty() {
        0
    } else if scaled.abs() >= 10.0 {
        1
    } else {
        2
    };
    format!("{scaled:.digits$}{unit}")
}

/// [`short`] for an axis: trailing zeros dropped (`80 k`, `2.5 M`).
fn axis_short(v: f64) -> String {
    let s = short(v);
    let (number, unit) = s.split_at(s.find(' ').unwrap_or(s.len()));
    let number = if number.contains('.') { number.trim_end_matches('0').trim_end_matches('.') } else { number };
    format!("{number}{unit}")
}

/// A range from 0 to a little over the largest of `values`.
fn up_to(values: impl IntoIterator<Item = f64>) -> std::ops::Range<f64> {
    let top = values.into_iter().fold(0.0f64, f64::max);
    0.0..if top > 0.0 { top * 1.18 } else { 1.0 }
}

/// A range for hit rates near 1: from a round number below the lowest of `rates` (so that
/// their differences show; the axis says where it starts) to 1.
fn rate_range(rates: impl IntoIterator<Item = f64>) -> std::ops::Range<f64> {
    let lowest = rates.into_iter().fold(1.0f64, f64::min).clamp(0.0, 1.0);
    let gap = (1.0 - lowest) * 1.8;
    if gap <= 0.0 {
        return 0.9..1.0005;
    }
    let step = 10f64.powf(gap.log10().ceil());
    let lo = ((1.0 - gap) / step * 2.0).floor() * step / 2.0;
    lo.max(0.0)..1.0 + (1.0 - lo.max(0.0)) * 0.12
}

/// A share as a percentage with `digits` decimals.
fn percent(v: f64, digits: usize) -> String {
    format!("{:.*} %", digits, 100.0 * v)
}

// ---- the figures ---------------------------------------------------------------------------------

/// The machine a timing figure runs on: `settings.config` (a config file relative to the
/// workspace, or `default`: simtrax's `default.config`).
fn machine_of(figure: &Figure, ctx: &Context, config: &str) -> Result<MachineConfig, String> {
    machine(ctx, (config != "default").then_some(config)).map_err(|e| figure.error(e))
}

/// A machine in a few words: `default.config: 4 TMs of 32 threads, 1 FPMIN unit a TM, ...`.
fn describe_machine(name: &str, config: &MachineConfig, report: &TimingReport) -> String {
    let kb = |words: u32| words as u64 * 4 / 1024;
    format!(
        "{name}{}: {} TMs of {} threads, {} FPMIN unit(s) a TM, L1 {} KB, {} L2 of {} KB",
        if name == "default" { ".config" } else { "" },
        report.num_tms,
        report.threads_per_tm,
        report.unit_widths[UnitClass::FpMin],
        kb(config.l1.size_words),
        report.num_l2s,
        kb(config.l2.size_words)
    )
}

/// The hit rate of all the L2s together.
fn l2_hit_rate(report: &TimingReport) -> f64 {
    let mut all = CacheStats::default();
    for l2 in &report.l2 {
        all.add(l2);
    }
    all.hit_rate()
}

/// A render on the timing model, its report.
fn timed(
    figure: &Figure,
    scene: &Scene,
    kernel: &dyn Kernel,
    shot: Shot,
    config: &MachineConfig,
) -> Result<TimingReport, String> {
    let rendered = render(scene, kernel, shot, Some(config)).map_err(|e| figure.error(e))?;
    rendered.timing.ok_or_else(|| figure.error("a timed render gave no timing report"))
}

/// `NN name` of a kernel of `trax steps`: its step number, if it has one, then its name.
fn step_name(name: &str) -> String {
    match crate::kernels::find(name).ok().and_then(|e| e.number) {
        Some(n) => format!("{n:02} {name}"),
        None => name.to_string(),
    }
}

/// Kind `timing-steps`: each `kernel` on the timing model (`settings.config`, default simtrax's
/// `default.config`) rendering `scene` at `size` pixels and `samples` samples a pixel: the
/// cycles of the frame and the L1 hit rate, a bar a kernel, and what bounds each frame.
pub fn timing_steps(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    if figure.kernels.is_empty() {
        return Err(figure.error("needs a `kernel` list"));
    }
    let config_name = figure.setting_str("config", "default")?;
    let config = machine_of(figure, ctx, config_name)?;
    let (size, samples) = (ctx.size(figure), ctx.samples(figure.samples[0]));
    let scene = shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(e))?;
    let mut reports = Vec::new();
    for name in &figure.kernels {
        let kernel = kernel(name, &PathOptions::default()).map_err(|e| figure.error(e))?;
        reports.push(timed(figure, &scene, kernel.as_ref(), Shot::new(size, samples, figure.seed), &config)?);
    }
    let mut lines = vec![
        format!(
            "{} at {size}x{size}, {samples} sample(s) a pixel, seed {}; the model counts memory and trax-sim's routines, \
             not the kernel's own arithmetic.",
            figure.scene, figure.seed
        ),
        describe_machine(config_name, &config, &reports[0]),
    ];
    for (name, r) in figure.kernels.iter().zip(&reports) {
        lines.push(format!(
            "{}: {} cycles, bound by {}; L1 hit rate {}, L2 {}",
            step_name(name),
            thousands(r.cycles),
            r.bound_by,
            percent(r.l1.hit_rate(), 2),
            percent(l2_hit_rate(r), 1)
        ));
    }
    let cycles: Vec<Group> = figure
        .kernels
        .iter()
        .zip(&reports)
        .map(|(name, r)| Group {
            name: step_name(name),
            bars: vec![Bar {
                label: String::new(),
                value: r.cycles as f64,
                text: short(r.cycles as f64),
                colour: BLUE,
            }],
        })
        .collect();
    let hits: Vec<Group> = figure
        .kernels
        .iter()
        .zip(&reports)
        .map(|(name, r)| Group {
            name: step_name(name),
            bars: vec![Bar {
                label: String::new(),
                value: r.l1.hit_rate(),
                text: percent(r.l1.hit_rate(), 2),
                colour: GREEN,
            }],
        })
        .collect();
    let (width, chart_h) = (1100u32, 330i32);
    let notes_y = PLOTS_TOP + 2 * chart_h + 8;
    plotted(figure, width, notes_y, &lines, |root| {
        let inner = width - 2 * MARGIN as u32;
        let top = root.clone().shrink((MARGIN, PLOTS_TOP), (inner, chart_h as u32));
        let y = up_to(cycles.iter().map(|g| g.bars[0].value));
        bar_chart(&top, "Cycles of the frame", "cycles", &cycles, y, &|v| axis_short(*v))?;
        let bottom = root.clone().shrink((MARGIN, PLOTS_TOP + chart_h), (inner, chart_h as u32));
        let y = rate_range(hits.iter().map(|g| g.bars[0].value));
        bar_chart(&bottom, "L1 hit rate (the axis starts above 0)", "L1 hit rate", &hits, y, &|v| percent(*v, 1))?;
        Ok(())
    })
}

/// What a chart of `timing-spp` shows of a report of a render at so many samples a pixel.
type Metric = fn(&TimingReport, u32) -> f64;

/// Kind `timing-spp`: `kernel` at each of its two or more `samples` counts on the timing model,
/// on each of `settings.scenes` (default: `scene`) and each machine of `settings.configs`
/// (default `["default"]`: simtrax's `default.config`; others are config files relative to the
/// workspace): cycles a sample, L1 and L2 hit rates, a row of charts a machine, and in the
/// notes the cycles of each frame and what bounds it.
pub fn timing_spp(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let name = figure.kernel()?;
    let scenes = figure.setting_strs("scenes", &[figure.scene.as_str()])?;
    let configs = figure.setting_strs("configs", &["default"])?;
    if scenes.is_empty() || configs.is_empty() {
        return Err(figure.error("settings.scenes and settings.configs may not be empty"));
    }
    let counts = sample_counts(figure, ctx);
    let size = ctx.size(figure);
    let kernel = kernel(name, &PathOptions::default()).map_err(|e| figure.error(e))?;
    let loaded: Vec<Scene> =
        scenes.iter().map(|s| shoot::scene(ctx, s).map_err(|e| figure.error(e))).collect::<Result<_, _>>()?;
    // reports[config][scene][count]
    let mut reports = Vec::new();
    let mut machines = Vec::new();
    for config_name in &configs {
        let config = machine_of(figure, ctx, config_name)?;
        let mut by_scene = Vec::new();
        for scene in &loaded {
            let mut by_count = Vec::new();
            for &n in &counts {
                by_count.push(timed(figure, scene, kernel.as_ref(), Shot::new(size, n, figure.seed), &config)?);
            }
            by_scene.push(by_count);
        }
        reports.push(by_scene);
        machines.push(describe_machine(config_name, &config, &reports[reports.len() - 1][0][0]));
    }
    let colours = [BLUE, ORANGE, GREEN, RED];
    let spp = |n: u32| format!("{n} spp");
    let mut lines = vec![format!(
        "{} at {size}x{size}, seed {}; cycles a sample = the frame's cycles / samples a pixel.",
        step_name(name),
        figure.seed
    )];
    for (config_name, by_scene) in configs.iter().zip(&reports) {
        for (scene, by_count) in scenes.iter().zip(by_scene) {
            let each: Vec<String> = counts
                .iter()
                .zip(by_count)
                .map(|(&n, r)| format!("{}: {} cycles, bound by {}", spp(n), thousands(r.cycles), r.bound_by))
                .collect();
            lines.push(format!("{config_name}, {scene}: {}", each.join("; ")));
        }
    }
    let (width, chart_w, chart_h) = (1200u32, 390i32, 300i32);
    let row_h = chart_h + 30;
    let notes_y = PLOTS_TOP + configs.len() as i32 * row_h + 4;
    plotted(figure, width, notes_y, &lines, |root| {
        for (c, (machine, by_scene)) in machines.iter().zip(&reports).enumerate() {
            let top = PLOTS_TOP + c as i32 * row_h;
            root.draw_text(machine, &font(15.0), (MARGIN, top))?;
            let metrics: [(&str, &str, Metric); 3] = [
                ("Cycles a sample", "cycles / samples a pixel", |r, n| r.cycles as f64 / n as f64),
                ("L1 hit rate", "L1 hit rate", |r, _| r.l1.hit_rate()),
                ("L2 hit rate", "L2 hit rate", |r, _| l2_hit_rate(r)),
            ];
            for (m, (caption, y_desc, value)) in metrics.iter().enumerate() {
                let groups: Vec<Group> = scenes
                    .iter()
                    .zip(by_scene)
                    .map(|(scene, by_count)| Group {
                        name: scene.clone(),
                        bars: counts
                            .iter()
                            .zip(by_count)
                            .enumerate()
                            .map(|(k, (&n, r))| {
                                let v = value(r, n);
                                let text = if m == 0 { short(v) } else { percent(v, if m == 1 { 2 } else { 1 }) };
                                Bar { label: spp(n), value: v, text, colour: colours[k % colours.len()] }
                            })
                            .collect(),
                    })
                    .collect();
                let values = groups.iter().flat_map(|g| g.bars.iter().map(|b| b.value));
                let y = match m {
                    0 => up_to(values),
                    1 => rate_range(values),
                    _ => 0.0..1.12,
                };
                let area =
                    root.clone().shrink((MARGIN + m as i32 * chart_w, top + 22), (chart_w as u32, chart_h as u32));
                let digits = if m == 1 { 1 } else { 0 };
                let format = move |v: &f64| if m == 0 { axis_short(*v) } else { percent(*v, digits) };
                let caption = if m == 1 { format!("{caption} (the axis starts above 0)") } else { caption.to_string() };
                bar_chart(&area, &caption, y_desc, &groups, y, &format)?;
            }
        }
        Ok(())
    })
}

/// Step 04's shading ([`AmbientOcclusion::shade_ray`]) of `--num-samples` camera rays through
/// each pixel's centre, averaged: the kernel without its box filter's pixel jitter, whose noise
/// at the edges (the light's rim above all) would swamp that of the ambient term, so that the
/// only noise left is the ambient-occlusion estimate's (as in step 04's own noise test).
struct AtCentres(&'static AmbientOcclusion);

impl Kernel for AtCentres {
    fn shade(&self, ctx: &mut ThreadContext<'_>, px: trax_sim::prelude::Pixel) {
        let ao = AoSettings::for_scene(ctx);
        let (w, h) = (ctx.width() as u32, ctx.height() as u32);
        let (x, y) = pixel_centre(px.i, px.j, w, h);
        let n = ctx.num_samples();
        let mut sum = Vec3::ZERO;
        for _ in 0..n {
            let ray = ctx.camera().make_ray(x, y);
            sum += self.0.shade_ray(ctx, &ray, &ao);
        }
        ctx.image().set(px.i, px.j, sum / n as f32);
    }
}

/// The RMS noise of a render: the square root of each pixel's variance over `images` (renders
/// that differ only in their seed), averaged over the pixels and the three channels.
fn noise_of(images: &[Vec<Vec3>]) -> f64 {
    let (count, pixels) = (images.len() as f64, images.first().map_or(0, Vec::len));
    if count < 2.0 || pixels == 0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for p in 0..pixels {
        let mean = images.iter().map(|im| im[p].as_dvec3()).sum::<glam::DVec3>() / count;
        sum += images.iter().map(|im| (im[p].as_dvec3() - mean).length_squared()).sum::<f64>() / (count - 1.0) / 3.0;
    }
    (sum / pixels as f64).sqrt()
}

/// Kind `timing-ao`: step 04's two samplers at equal noise, on the timing model. `kernel` names
/// them: `ambient-occlusion-uniform` (the hemicube) and `hemisphere-sampling` (the disc). The
/// noise is the ambient-occlusion estimate's alone ([`AtCentres`]), the RMS over the pixels of
/// each pixel's standard deviation over `settings.seeds` renders (default 6, seeds `seed`,
/// `seed + 1`, ...). It falls as `1 / √samples`, so the uniform sampler needs
/// `(noise_uniform / noise_cosine)²` times the cosine sampler's `samples` for the same noise;
/// the figure renders it at that count to check, and times both kernels at their equal-noise
/// counts on simtrax's default machine.
pub fn timing_ao(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let expected = ["ambient-occlusion-uniform", "hemisphere-sampling"];
    if figure.kernels != expected {
        return Err(figure.error(format!(
            "kind `timing-ao` compares step 04's two samplers: kernel = [\"{}\", \"{}\"]",
            expected[0], expected[1]
        )));
    }
    let seeds = figure.setting_u32("seeds", 6)?;
    if !(2..=64).contains(&seeds) {
        return Err(figure.error(format!("settings.seeds = {seeds}: expected 2 to 64")));
    }
    let config_name = figure.setting_str("config", "default")?;
    let config = machine_of(figure, ctx, config_name)?;
    let (size, base) = (ctx.size(figure), ctx.samples(figure.samples[0]));
    let scene = shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(e))?;
    let noise = |sampler: &'static AmbientOcclusion, samples: u32| -> Result<f64, String> {
        let images = (0..seeds as u64)
            .map(|k| {
                let shot = Shot::new(size, samples, figure.seed + k);
                render(&scene, &AtCentres(sampler), shot, None).map(|r| r.pixels).map_err(|e| figure.error(e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(noise_of(&images))
    };
    let (uniform, cosine) = (noise(&UNIFORM, base)?, noise(&COSINE, base)?);
    let ratio = if cosine > 0.0 { (uniform / cosine).powi(2) } else { 1.0 };
    let equal = (base as f64 * ratio).round().clamp(1.0, 1e6) as u32;
    let uniform_equal = noise(&UNIFORM, equal)?;
    let time = |name: &str, samples: u32| -> Result<TimingReport, String> {
        let kernel = kernel(name, &PathOptions::default()).map_err(|e| figure.error(e))?;
        timed(figure, &scene, kernel.as_ref(), Shot::new(size, samples, figure.seed), &config)
    };
    let (u, c) = (time(expected[0], equal)?, time(expected[1], base)?);
    let cycle_ratio = u.cycles as f64 / c.cycles.max(1) as f64;
    let lines = vec![
        format!(
            "{} at {size}x{size}; noise: RMS over the pixels of the standard deviation over {seeds} seeds of the ambient-occlusion \
             estimate at pixel centres.",
            figure.scene
        ),
        format!(
            "At {base} spp: uniform {uniform:.5}, cosine {cosine:.5}: the uniform sampler needs ({uniform:.5}/{cosine:.5})\u{b2} = \
             {ratio:.2} times the samples."
        ),
        format!("Uniform at {equal} spp: noise {uniform_equal:.5} (cosine at {base} spp: {cosine:.5})."),
        format!(
            "At equal noise: uniform {} cycles ({equal} spp, bound by {}), cosine {} cycles ({base} spp, bound by {}): \
             {cycle_ratio:.2} times as many.",
            thousands(u.cycles),
            u.bound_by,
            thousands(c.cycles),
            c.bound_by
        ),
        describe_machine(config_name, &config, &c),
    ];
    let pair = |values: [f64; 2], labels: [String; 2], texts: [String; 2]| -> Vec<Group> {
        let names = ["uniform (hemicube)", "cosine (disc)"];
        (0..2)
            .map(|k| Group {
                name: names[k].to_string(),
                bars: vec![Bar {
                    label: labels[k].clone(),
                    value: values[k],
                    text: texts[k].clone(),
                    colour: [BLUE, ORANGE][k],
                }],
            })
            .collect()
    };
    let charts = [
        (
            format!("Noise at {base} spp"),
            "RMS noise",
            pair(
                [uniform, cosine],
                [spp_label(base), spp_label(base)],
                [format!("{uniform:.5}"), format!("{cosine:.5}")],
            ),
        ),
        (
            "Samples a pixel for equal noise".to_string(),
            "samples a pixel",
            pair(
                [equal as f64, base as f64],
                [format!("noise {uniform_equal:.5}"), format!("noise {cosine:.5}")],
                [format!("{equal}"), format!("{base}")],
            ),
        ),
        (
            "Cycles at equal noise".to_string(),
            "cycles",
            pair(
                [u.cycles as f64, c.cycles as f64],
                [spp_label(equal), spp_label(base)],
                [short(u.cycles as f64), short(c.cycles as f64)],
            ),
        ),
    ];
    let (width, chart_w, chart_h) = (1140u32, 370i32, 340i32);
    let notes_y = PLOTS_TOP + chart_h + 8;
    plotted(figure, width, notes_y, &lines, |root| {
        for (k, (caption, y_desc, groups)) in charts.iter().enumerate() {
            let area = root.clone().shrink((MARGIN + k as i32 * chart_w, PLOTS_TOP), (chart_w as u32, chart_h as u32));
            let y = up_to(groups.iter().map(|g| g.bars[0].value));
            let format = move |v: &f64| if k == 0 { format!("{v:.4}") } else { axis_short(*v) };
            bar_chart(&area, caption, y_desc, groups, y, &format)?;
        }
        Ok(())
    })
}

/// `N spp`.
fn spp_label(n: u32) -> String {
    format!("{n} spp")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_counts_keep_three_figures() {
        assert_eq!(short(0.0), "0");
        assert_eq!(short(950.0), "950");
        assert_eq!(short(831_192.0), "831 k");
        assert_eq!(short(13_028_568.0), "13.0 M");
        assert_eq!(short(4_720_140.0), "4.72 M");
        assert_eq!(short(1.21e9), "1.21 G");
        assert_eq!(axis_short(80_000.0), "80 k");
        assert_eq!(axis_short(2_500_000.0), "2.5 M");
        assert_eq!(axis_short(900_000.0), "900 k");
        assert_eq!(axis_short(0.0), "0");
    }

    #[test]
    fn noise_is_the_pixels_spread_over_renders() {
        // two renders of two pixels: one pixel the same in both, the other 0 and 2 in every
        // channel (variance 2 with n - 1 = 1): mean variance 1, noise 1
        let images = [vec![Vec3::ONE, Vec3::ZERO], vec![Vec3::ONE, Vec3::splat(2.0)]];
        assert!((noise_of(&images) - 1.0).abs() < 1e-12);
        assert_eq!(noise_of(&images[..1]), 0.0);
    }

    #[test]
    fn hit_rate_axes_start_below_the_lowest_rate() {
        for rates in [[0.9965, 0.9998], [0.9878, 0.9993], [0.5, 0.9], [1.0, 1.0]] {
            let r = rate_range(rates);
            assert!(r.start < rates[0].min(rates[1]) && r.start >= 0.0 && r.end > 1.0, "{rates:?}: {r:?}");
        }
        assert_eq!(up_to([2.0, 5.0]), 0.0..5.0 * 1.18);
        assert_eq!(up_to([0.0]), 0.0..1.0);
    }
}
