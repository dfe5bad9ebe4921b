//! Kind `energy`: how much of the image paths of each length carry, counted by step 06's path
//! counters and measured as differences of image means.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use step06_pure_path_tracing::PathCounters;
use step06_pure_path_tracing::tonemap::luminance;
use trax_sim::prelude::*;

use super::{BLUE, Look, MARGIN, ORANGE, PLOTS_TOP, chart, font, legend, mesh, plotted, thousands};
use crate::course::figures::shoot::{self, Shot, kernel, render};
use crate::course::figures::{Canvas, Context, Figure};
use crate::kernels::PathOptions;

/// How the chart is set up.
const LOOK: Look =
    Look { margin: 8, x_labels: 44, y_labels: 70, desc_size: 14.0, fine: WHITE, bold: RGBColor(230, 230, 230) };

/// The mean luminance of an image's pixels.
fn mean_luminance(pixels: &[Vec3]) -> f64 {
    pixels.iter().map(|&p| luminance(p) as f64).sum::<f64>() / pixels.len().max(1) as f64
}

/// What paths of exactly `d` segments carry, `d = 1, 2, ...`, from the image means `means[d-1]`
/// of renders with paths of at most `d` segments: each mean less the one before (0 before the
/// first).
fn differences(means: &[f64]) -> Vec<f64> {
    means.iter().enumerate().map(|(k, &m)| if k == 0 { m } else { m - means[k - 1] }).collect()
}

/// Step 06's energy counters ([`PathCounters::ENERGY`]) of a render of `pixels` pixels and
/// `samples` samples a pixel as the mean luminance a pixel that each path length `1..=depth`
/// brought back.
fn counted_energy(stats: &Stats, pixels: usize, samples: u32, depth: u32) -> Vec<f64> {
    let per_pixel = PathCounters::ENERGY_UNIT / (pixels as f64 * samples as f64);
    (0..depth as usize).map(|k| stats.kernel.0[PathCounters::ENERGY + k] as f64 * per_pixel).collect()
}

/// Kind `energy`: how much of the image paths of each length carry, for step 06's pure path
/// tracer (`kernel` must be `pure-path-tracing`) at `size` pixels and `samples` samples a pixel,
/// paths of 1 to `settings.depths` segments (default 8). Measured twice: the bars are the
/// kernel's own counters ([`PathCounters`]: the luminance each path brought back from the
/// emitters it met at segment `d`) in a render with paths of at most `depths` segments; the
/// dots are differences of image means, the render with paths of at most `d` segments less the
/// one with `d - 1`. Both on a black background (the counters do not see the background),
/// in mean luminance a pixel.
pub fn energy(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let name = figure.kernel()?;
    if name != "pure-path-tracing" {
        return Err(figure.error(format!(
            "kernel = {name:?}: kind `energy` reads step 06's path counters, so its kernel is pure-path-tracing"
        )));
    }
    let depth = figure.setting_u32("depths", 8)?;
    let most = PathCounters::ENERGY_SLOTS as u32 - 1;
    if !(1..=most).contains(&depth) {
        return Err(figure.error(format!("settings.depths = {depth}: expected 1 to {most}")));
    }
    let (size, samples) = (ctx.size(figure), ctx.samples(figure.samples[0]));
    let scene = shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(e))?;
    let kernel = kernel(name, &PathOptions::default()).map_err(|e| figure.error(e))?;
    let mut means = Vec::new();
    let mut last = None;
    for d in 1..=depth {
        // on black: a camera ray that misses brings back nothing, as in the kernel's path
        // counters, which count only the emitters met
        let shot = Shot::new(size, samples, figure.seed).depth(d).background([0.0; 3]);
        let rendered = render(&scene, kernel.as_ref(), shot, None).map_err(|e| figure.error(e))?;
        means.push(mean_luminance(&rendered.pixels));
        last = Some((rendered.pixels.len(), rendered.stats));
    }
    let (pixels, stats) = last.expect("at least one depth");
    let counted = counted_energy(&stats, pixels, samples, depth);
    let measured = differences(&means);
    let total: f64 = counted.iter().sum();
    let k = &stats.kernel.0;
    let share = |n: u64| 100.0 * n as f64 / k[PathCounters::PATHS].max(1) as f64;
    let mut lines = vec![
        format!(
            "{} at {size}x{size} pixels, {samples} samples a pixel, seed {}, Russian roulette from 5 segments, black background.",
            figure.scene, figure.seed
        ),
        format!(
            "At depth {depth}: {} paths, {:.1} % met an emitter, {:.1} % left the scene, {:.2} segments on average.",
            thousands(k[PathCounters::PATHS]),
            share(k[PathCounters::REACHED_EMITTER]),
            share(k[PathCounters::ESCAPED]),
            k[PathCounters::SEGMENTS] as f64 / k[PathCounters::PATHS].max(1) as f64
        ),
        format!(
            "Mean luminance a pixel in all: {total:.5} counted, {:.5} in the image (the dots add up to it).",
            means[means.len() - 1]
        ),
    ];
    let dots: Vec<String> = measured.iter().enumerate().map(|(d, e)| format!("{}: {e:.4}", d + 1)).collect();
    lines.push(format!("The dots (each a difference of two renders, noisy as they are): {}", dots.join(", ")));

    let top = counted.iter().chain(&measured).fold(0.0f64, |a, &b| a.max(b)) * 1.15;
    let bottom = measured.iter().fold(0.0f64, |a, &b| a.min(b)) * 1.15;
    let (width, plot_h) = (1000u32, 500i32);
    let notes_y = PLOTS_TOP + plot_h + 8;
    plotted(figure, width, notes_y, &lines, |root| {
        let area = root.clone().shrink((MARGIN, PLOTS_TOP), (width - 2 * MARGIN as u32, plot_h as u32));
        let mut chart = chart(&area, &LOOK, None, 0.4f64..depth as f64 + 0.6, bottom..top.max(1e-9))?;
        mesh(&mut chart, &LOOK)
            .disable_x_mesh()
            .x_labels(depth as usize + 2)
            .x_label_formatter(&|v| if v.fract() == 0.0 && *v >= 1.0 { format!("{v}") } else { String::new() })
            .x_desc("path length d: segments from the camera to the emitter (1 = the emitter seen directly)")
            .y_desc("mean luminance a pixel")
            .draw()?;
        chart
            .draw_series(counted.iter().enumerate().map(|(d, &e)| {
                let x = d as f64 + 1.0;
                Rectangle::new([(x - 0.35, 0.0), (x + 0.35, e)], BLUE.mix(0.75).filled())
            }))?
            .label(format!("step 06's path counters, one render with paths of at most {depth} segments"))
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], BLUE.mix(0.75).filled()));
        chart.draw_series(counted.iter().zip(&measured).enumerate().map(|(d, (&e, &m))| {
            let text = format!("{:.1} %", 100.0 * e / total.max(f64::MIN_POSITIVE));
            let style = font(12.0).pos(Pos::new(HPos::Center, VPos::Bottom));
            EmptyElement::at((d as f64 + 1.0, e.max(m))) + Text::new(text, (0, -8), style)
        }))?;
        chart
            .draw_series(
                measured.iter().enumerate().map(|(d, &e)| Circle::new((d as f64 + 1.0, e), 5, ORANGE.filled())),
            )?
            .label("image mean at depth d less that at depth d \u{2212} 1")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, ORANGE.filled()));
        legend(&mut chart)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_by_path_length_is_the_difference_of_successive_means() {
        assert_eq!(differences(&[]), Vec::<f64>::new());
        assert_eq!(differences(&[0.5, 0.75, 0.875, 0.875]), [0.5, 0.25, 0.125, 0.0]);
        // they add back up to the last mean
        let means = [0.073, 0.104, 0.119, 0.127, 0.131];
        let sum: f64 = differences(&means).iter().sum();
        assert!((sum - means[4]).abs() < 1e-15);
    }

    #[test]
    fn counted_energy_is_a_mean_a_pixel() {
        let mut stats = Stats::default();
        // 4 pixels, 2 samples: a luminance of 8 brought back at segment 1 and 4 at segment 3
        stats.kernel.0[PathCounters::ENERGY] = (8.0 / PathCounters::ENERGY_UNIT) as u64;
        stats.kernel.0[PathCounters::ENERGY + 2] = (4.0 / PathCounters::ENERGY_UNIT) as u64;
        assert_eq!(counted_energy(&stats, 4, 2, 3), [1.0, 0.0, 0.5]);
        assert_eq!(counted_energy(&stats, 4, 2, 1), [1.0]);
    }
}
