//! Kind `directions`: step 04's two hemisphere samplers, their directions seen from above and
//! from the side.

use plotters::prelude::*;
use step04_hemisphere_sampling::{sample_cosine_hemisphere, sample_hemicube_rejection};
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;

use super::{BLUE, INK, Look, MARGIN, ORANGE, PLOTS_TOP, chart, mesh, plotted};
use crate::course::figures::{Canvas, Context, Figure};

/// How the charts are set up.
const LOOK: Look =
    Look { margin: 6, x_labels: 34, y_labels: 44, desc_size: 13.0, fine: WHITE, bold: RGBColor(235, 235, 235) };

/// A seeded stream of uniform numbers that counts how many it has given.
struct Counted {
    rng: TraxRng,
    drawn: u64,
}

impl Uniform for Counted {
    fn uniform(&mut self) -> f32 {
        self.drawn += 1;
        self.rng.next_f32()
    }
}

/// A hemisphere sampler of step 04, on a counted stream.
type Sampler = fn(&mut Counted) -> Vec3;

/// `count` directions of `sampler` from the stream `(seed, stream)`, and how many uniform
/// numbers they took.
fn directions_of(sampler: Sampler, seed: u64, stream: u64, count: u32) -> (Vec<Vec3>, u64) {
    let mut rng = Counted { rng: TraxRng::for_pixel(seed, stream), drawn: 0 };
    let directions = (0..count).map(|_| sampler(&mut rng)).collect();
    (directions, rng.drawn)
}

/// Kind `directions`: `samples` directions of each of step 04's samplers, drawn from seeded
/// uniform numbers (seed `seed`): the hemicube's ([`sample_hemicube_rejection`], uniform over
/// the hemisphere) and the disc's ([`sample_cosine_hemisphere`], cosine-weighted), each seen
/// from above (x, y: the disc's crowd the middle, the hemicube's the rim) and from the side
/// (x, z: the hemicube's reach the horizon as often as the pole). The notes give the mean cos θ
/// of each and the uniform numbers a direction took.
pub fn directions(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let count = ctx.samples(*figure.samples.first().unwrap_or(&2000));
    let samplers: [(&str, Sampler, RGBColor); 2] =
        [("Hemicube", sample_hemicube_rejection, BLUE), ("Disc", sample_cosine_hemisphere, ORANGE)];
    let functions = ["sample_hemicube_rejection (uniform)", "sample_cosine_hemisphere (cosine-weighted)"];
    let drawn: Vec<(Vec<Vec3>, u64)> =
        samplers.iter().enumerate().map(|(k, s)| directions_of(s.1, figure.seed, k as u64, count)).collect();
    let mut lines = Vec::new();
    for ((name, function), (dirs, numbers)) in samplers.iter().map(|s| s.0).zip(functions).zip(&drawn) {
        let mean_cos = dirs.iter().map(|d| d.z as f64).sum::<f64>() / dirs.len().max(1) as f64;
        let near_pole = dirs.iter().filter(|d| d.z > 0.5).count() as f64 / dirs.len().max(1) as f64;
        lines.push(format!(
            "{name}, {function}: mean cos \u{3b8} {mean_cos:.3}, {:.1} % within 60\u{b0} of the normal, \
             {:.2} uniform numbers a direction",
            100.0 * near_pole,
            *numbers as f64 / count as f64
        ));
    }
    lines.push(format!(
        "{count} directions each, seed {}; a uniform density has mean cos \u{3b8} 1/2, the cosine density 2/3.",
        figure.seed
    ));

    // plot areas of equal scale in x and in y: the top view square, the side view twice as
    // wide as high
    let plot = 270;
    let caption = 24;
    let (labels_x, labels_y, margin) = (LOOK.x_labels, LOOK.y_labels, LOOK.margin);
    let row = plot + caption + labels_x + 2 * margin;
    let (above_w, beside_w) = (plot + labels_y + 2 * margin, 2 * plot + labels_y + 2 * margin);
    let width = (MARGIN + above_w + 10 + beside_w + MARGIN) as u32;
    let notes_y = PLOTS_TOP + 2 * row + 10;
    plotted(figure, width, notes_y, &lines, |root| {
        for (k, ((name, _, colour), (dirs, _))) in samplers.iter().zip(&drawn).enumerate() {
            let top = PLOTS_TOP + k as i32 * row;
            let above = root.clone().shrink((MARGIN, top), (above_w as u32, row as u32));
            let beside = root.clone().shrink((MARGIN + above_w + 10, top), (beside_w as u32, row as u32));
            for (area, side) in [(&above, false), (&beside, true)] {
                let view = if side { "from the side (x, z)" } else { "from above (x, y)" };
                let z = if side { -0.0f64..1.05 } else { -1.05f64..1.05 };
                let mut chart = chart(area, &LOOK, Some(&format!("{name}, {view}")), -1.05f64..1.05, z)?;
                mesh(&mut chart, &LOOK)
                    .x_desc("x")
                    .y_desc(if side { "z = cos \u{3b8}" } else { "y" })
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .draw()?;
                let (turn, steps) = if side { (std::f64::consts::PI, 180) } else { (2.0 * std::f64::consts::PI, 360) };
                let rim = (0..=steps).map(|k| {
                    let t = turn * k as f64 / steps as f64;
                    (t.cos(), t.sin())
                });
                chart.draw_series(LineSeries::new(rim, &INK))?;
                let point = |d: &Vec3| (d.x as f64, if side { d.z } else { d.y } as f64);
                chart.draw_series(dirs.iter().map(|d| Circle::new(point(d), 1, colour.filled())))?;
            }
        }
        Ok(())
    })
}

/// An axis label: one decimal, and 0 without a sign.
fn tick(v: f64) -> String {
    let s = format!("{v:.1}");
    if s == "-0.0" { "0.0".to_string() } else { s }
}
