//! Figures that are plots: warps and bases drawn, error against samples, energy by path length,
//! and the timing model's figures.
//!
//! Every number a plot prints is measured in the run that draws it: the bases and directions
//! are the steps' own functions evaluated on seeded input, the errors are renders compared with
//! the steps' reference images, the cycles come from the timing model. Nothing here iterates a
//! hash map or reads a clock, and the renders are seeded, so a figure is the same bytes on every
//! run and at any thread count.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use step01_pixel_sampling::pixel_centre;
use step03_orthonormal_basis::{Onb, smallest_axis};
use step04_hemisphere_sampling::{
    AmbientOcclusion, AoSettings, COSINE, UNIFORM, sample_cosine_hemisphere, sample_hemicube_rejection,
};
use step06_pure_path_tracing::PathCounters;
use step06_pure_path_tracing::tonemap::luminance;
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;
use trax_sim::scene::Scene;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::report::TimingReport;
use trax_sim::timing::{CacheStats, UnitClass};

use super::canvas::FONT;
use super::shoot::{Shot, kernel, machine, reference, reference_scene, relative_rmse, render, rmse};
use super::{Canvas, Context, Figure};
use crate::kernels::PathOptions;

/// What a plot is drawn on.
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
/// What drawing on it may fail with.
type Drawn = Result<(), Box<dyn std::error::Error>>;

// ---- Looks shared by the plots -------------------------------------------------------------------

const INK: RGBColor = RGBColor(30, 30, 30);
const FAINT: RGBColor = RGBColor(200, 200, 200);
const RED: RGBColor = RGBColor(214, 39, 40);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);

/// The figure's title, at the top left.
const TITLE_SIZE: f64 = 20.0;
/// Text under a plot.
const NOTE_SIZE: f64 = 14.0;
/// Height of a line of notes.
const NOTE_LINE: i32 = 19;
/// Margin around the figure.
const MARGIN: i32 = 14;

/// DejaVu Sans (the canvas's [`FONT`]) at `size` pixels, in `INK`.
fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&INK)
}

/// Where the charts start: under the title.
const PLOTS_TOP: i32 = MARGIN + 34;

/// A figure's canvas, `width` wide: the title, then charts down to `notes_y`, then `notes`
/// lines of notes and the margin.
fn canvas_for(width: u32, notes_y: i32, notes: usize) -> Canvas {
    Canvas::new(width, (notes_y + notes as i32 * NOTE_LINE + MARGIN) as u32)
}

/// Writes `lines` at `(x, y)`, one under the other.
fn notes(root: &Area<'_>, lines: &[String], x: i32, y: i32) -> Drawn {
    for (k, line) in lines.iter().enumerate() {
        root.draw_text(line, &font(NOTE_SIZE), (x, y + k as i32 * NOTE_LINE))?;
    }
    Ok(())
}

/// A whole number with its thousands separated: `13,028,568`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A vector as `(x, y, z)`, its components rounded to `digits` decimals, with a true minus
/// sign and no `-0`.
fn vector(v: Vec3, digits: usize) -> String {
    let c = |x: f32| {
        let s = format!("{:.*}", digits, x);
        let s = if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { s.replace('-', "") } else { s };
        s.replace('-', "\u{2212}")
    };
    format!("({}, {}, {})", c(v.x), c(v.y), c(v.z))
}

// ---- onb: the lecture's basis for many normals ---------------------------------------------------

/// `count` unit normals spread evenly over the sphere (a Fibonacci lattice: equal-area bands in
/// z, each point turned by the golden angle from the last), followed by the six signed axes.
fn sphere_normals(count: u32) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut normals: Vec<Vec3> = (0..count)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / count as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
        })
        .collect();
    normals.extend([Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z]);
    normals
}

/// Slide 21's choice of axis as the slide prints it: the axis of the smallest *signed*
/// component of `n`, which step 03 replaces by the smallest in size ([`smallest_axis`]). It is
/// the axis most opposite to `n` when a component is near -1, so `n × axis` vanishes there.
fn slide_axis(n: Vec3) -> Vec3 {
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    let pick = if n.x < n.y && n.x < n.z {
        0
    } else if n.y < n.z {
        1
    } else {
        2
    };
    axes[pick]
}

/// An orthographic view of the unit sphere: seen from `eye` (a unit vector), drawn at `centre`
/// with `radius` pixels.
struct View {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    centre: (i32, i32),
    radius: f32,
}

impl View {
    /// Seen from `eye`, the world's +y pointing as far up the picture as it can.
    fn new(eye: Vec3, centre: (i32, i32), radius: f32) -> View {
        let eye = eye.normalize();
        let right = (-eye).cross(Vec3::Y).normalize();
        let up = right.cross(-eye);
        View { eye, right, up, centre, radius }
    }

    /// Where the point `p` is drawn, in pixels.
    fn at(&self, p: Vec3) -> (i32, i32) {
        let x = self.centre.0 as f32 + self.radius * p.dot(self.right);
        let y = self.centre.1 as f32 - self.radius * p.dot(self.up);
        (x.round() as i32, y.round() as i32)
    }

    /// Whether `p` on the sphere faces the viewer.
    fn faces(&self, p: Vec3) -> bool {
        p.dot(self.eye) > 0.0
    }

    /// The sphere's outline and its three great circles through the axes (their front halves).
    fn draw_sphere(&self, root: &Area<'_>) -> Drawn {
        let r = self.radius.round() as i32;
        root.draw(&Circle::new(self.centre, r, ShapeStyle::from(&INK).stroke_width(1)))?;
        for (a, b) in [(Vec3::X, Vec3::Y), (Vec3::Y, Vec3::Z), (Vec3::Z, Vec3::X)] {
            let points: Vec<Vec3> = (0..=360)
                .map(|k| {
                    let t = (k as f32).to_radians();
                    a * t.cos() + b * t.sin()
                })
                .collect();
            for pair in points.windows(2) {
                if self.faces(pair[0]) && self.faces(pair[1]) {
                    root.draw(&PathElement::new(vec![self.at(pair[0]), self.at(pair[1])], FAINT))?;
                }
            }
        }
        Ok(())
    }

    /// The world's axes as seen, drawn from `at` (pixels), `length` pixels long where they lie
    /// in the picture's plane.
    fn draw_axes(&self, root: &Area<'_>, at: (i32, i32), length: f32) -> Drawn {
        for (axis, name) in [(Vec3::X, "x"), (Vec3::Y, "y"), (Vec3::Z, "z")] {
            let (dx, dy) = (length * axis.dot(self.right), -length * axis.dot(self.up));
            let end = (at.0 + dx.round() as i32, at.1 + dy.round() as i32);
            root.draw(&PathElement::new(vec![at, end], ShapeStyle::from(&INK).stroke_width(1)))?;
            let label = (at.0 + (1.35 * dx).round() as i32, at.1 + (1.35 * dy).round() as i32);
            root.draw_text(name, &font(13.0).pos(Pos::new(HPos::Center, VPos::Center)), label)?;
        }
        Ok(())
    }

    /// An arrow from `from` along `dir` (world lengths: the sphere's radius is 1).
    fn arrow(&self, root: &Area<'_>, from: Vec3, dir: Vec3, colour: &RGBColor) -> Drawn {
        let (a, b) = (self.at(from), self.at(from + dir));
        root.draw(&PathElement::new(vec![a, b], ShapeStyle::from(colour).stroke_width(2)))?;
        root.draw(&Circle::new(b, 2, colour.filled()))?;
        Ok(())
    }
}

/// Kind `onb`: step 03's frame for `settings.normals` normals spread over the sphere (and the
/// six axes), seen from (-1, -1, -1). On the left, slide 21 as printed: each normal with the
/// cross product `N × axis` of the slide's signed choice of axis, drawn at its true length, and
/// the normals where it vanishes (normalising it divides 0 by 0) circled. On the right, the
/// frame of step 03's [`Onb::from_normal`] (its axis is [`smallest_axis`], by size): `x`, `y`
/// and `N` at every normal, the failing ones included. The notes measure both: where the
/// slide's cross product is zero and how short it gets elsewhere, the shortest cross product
/// of step 03's axis, and how far its frames are from orthonormal.
pub fn onb(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    let count = figure.setting_u32("normals", 48)?;
    if !(1..=2000).contains(&count) {
        return Err(figure.error(format!("settings.normals = {count}: expected 1 to 2000")));
    }
    let normals = sphere_normals(count);
    let slide: Vec<(Vec3, Vec3)> = normals.iter().map(|&n| (n, n.cross(slide_axis(n)))).collect();
    let failing: Vec<Vec3> = slide.iter().filter(|(_, t)| t.normalize().is_nan()).map(|&(n, _)| n).collect();
    let shortest_slide =
        slide.iter().map(|(_, t)| t.length()).filter(|&l| l > 0.0).min_by(f32::total_cmp).unwrap_or(0.0);
    let frames: Vec<(Vec3, Onb)> = normals.iter().map(|&n| (n, Onb::from_normal(n))).collect();
    let shortest_fixed = normals.iter().map(|&n| n.cross(smallest_axis(n)).length()).min_by(f32::total_cmp);
    let deviation = frames
        .iter()
        .map(|(n, f)| {
            let errors = [
                f.x.dot(f.y),
                f.x.dot(f.z),
                f.y.dot(f.z),
                f.x.length() - 1.0,
                f.y.length() - 1.0,
                (f.z - *n).length(),
                (f.x.cross(f.y) - f.z).length(),
            ];
            errors.iter().map(|e| if e.is_nan() { f32::INFINITY } else { e.abs() }).fold(0.0, f32::max)
        })
        .fold(0.0, f32::max);
    let nan_frames = frames.iter().filter(|(_, f)| f.x.is_nan() || f.y.is_nan()).count();

    let (panel, radius) = (480, 185.0);
    let failing_list = failing.iter().map(|&n| vector(n, 0)).collect::<Vec<_>>().join(", ");
    let lines = vec![
        format!(
            "{} normals ({count} spread evenly and the six axes), seen from (\u{2212}1, \u{2212}1, \u{2212}1); the far half is not drawn.",
            normals.len()
        ),
        if failing.is_empty() {
            "Slide 21: N \u{d7} axis vanishes at none of these normals.".to_string()
        } else {
            format!(
                "Slide 21: N \u{d7} axis = 0 at {failing_list} (circled): normalising it divides 0 by 0, so x and y are NaN."
            )
        },
        format!(
            "Slide 21: the shortest N \u{d7} axis at the other normals is {shortest_slide:.3} long: x is as accurate as that."
        ),
        format!(
            "Step 03: the shortest N \u{d7} axis is {:.4} long (never below \u{221a}(2/3) = 0.8165); {nan_frames} NaN frames; \
             farthest from orthonormal and right-handed: {deviation:.1e}.",
            shortest_fixed.unwrap_or(0.0)
        ),
    ];
    let eye = Vec3::new(-1.0, -1.0, -1.0);
    let length = 0.24;
    let top = PLOTS_TOP;
    let centre_y = top + 46 + (radius * (1.0 + length)) as i32 + 6;
    let key_y = centre_y + (radius * (1.0 + length)) as i32 + 14;
    let notes_y = key_y + 26;
    let width = 2 * panel as u32 + 2 * MARGIN as u32;
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        let headings = [
            ("Slide 21 as printed", "N, and N \u{d7} axis with the axis of the smallest signed component"),
            ("Step 03: Onb::from_normal", "x, y and N, with the axis of the smallest |component| (smallest_axis)"),
        ];
        for (k, (heading, what)) in headings.iter().enumerate() {
            let left = MARGIN + k as i32 * panel;
            root.draw_text(heading, &font(16.0), (left, top))?;
            root.draw_text(what, &font(13.0), (left, top + 21))?;
            let view = View::new(eye, (left + panel / 2, centre_y), radius);
            view.draw_sphere(root)?;
            view.draw_axes(root, (left + panel - 40, centre_y + radius as i32 - 10), 26.0)?;
            // far to near, so that nearer arrows are drawn over farther ones
            let mut order: Vec<usize> = (0..normals.len()).filter(|&i| view.faces(normals[i])).collect();
            order.sort_by(|&a, &b| normals[a].dot(view.eye).total_cmp(&normals[b].dot(view.eye)).then(a.cmp(&b)));
            for &i in &order {
                let n = normals[i];
                if k == 0 {
                    view.arrow(root, n, n * length, &BLUE)?;
                    view.arrow(root, n, slide[i].1 * length, &RED)?;
                } else {
                    let f = frames[i].1;
                    view.arrow(root, n, f.z * length, &BLUE)?;
                    view.arrow(root, n, f.x * length, &RED)?;
                    view.arrow(root, n, f.y * length, &GREEN)?;
                }
                root.draw(&Circle::new(view.at(n), 2, INK.filled()))?;
            }
            for &n in failing.iter().filter(|&&n| view.faces(n)) {
                let at = view.at(n);
                root.draw(&Circle::new(at, 13, ShapeStyle::from(&RED).stroke_width(2)))?;
                let label = if k == 0 { format!("{}: NaN", vector(n, 0)) } else { vector(n, 0) };
                // beside the circle, away from the sphere's centre
                let dx = at.0 - view.centre.0;
                let (leftwards, place) = if dx < -20 {
                    (true, (at.0 - 17, at.1 - 12))
                } else if dx > 20 {
                    (false, (at.0 + 17, at.1 - 12))
                } else {
                    (false, (at.0 + 17, at.1 + 4))
                };
                let h_pos = if leftwards { HPos::Right } else { HPos::Left };
                let style = font(13.0).color(&RED).pos(Pos::new(h_pos, VPos::Center));
                let (w, h) = root.estimate_text_size(&label, &style)?;
                let x0 = if leftwards { place.0 - w as i32 } else { place.0 };
                let backing = [(x0 - 3, place.1 - h as i32 / 2 - 4), (x0 + w as i32 + 3, place.1 + h as i32 / 2 + 4)];
                root.draw(&Rectangle::new(backing, WHITE.filled()))?;
                root.draw_text(&label, &style, place)?;
            }
            let key: &[(&str, RGBColor)] = if k == 0 {
                &[("N", BLUE), ("N \u{d7} axis, not normalised", RED)]
            } else {
                &[("N = z", BLUE), ("x", RED), ("y", GREEN)]
            };
            let mut x = left;
            for (name, colour) in key {
                root.draw(&PathElement::new(
                    vec![(x, key_y), (x + 24, key_y)],
                    ShapeStyle::from(colour).stroke_width(3),
                ))?;
                root.draw_text(name, &font(13.0).pos(Pos::new(HPos::Left, VPos::Center)), (x + 30, key_y))?;
                x += 48 + root.estimate_text_size(name, &font(13.0))?.0 as i32;
            }
        }
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
}

// ---- directions: the two hemisphere samplers -----------------------------------------------------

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
    let (caption, labels_x, labels_y, margin) = (24, 34, 44, 6);
    let row = plot + caption + labels_x + 2 * margin;
    let (above_w, beside_w) = (plot + labels_y + 2 * margin, 2 * plot + labels_y + 2 * margin);
    let width = (MARGIN + above_w + 10 + beside_w + MARGIN) as u32;
    let notes_y = PLOTS_TOP + 2 * row + 10;
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        for (k, ((name, _, colour), (dirs, _))) in samplers.iter().zip(&drawn).enumerate() {
            let top = PLOTS_TOP + k as i32 * row;
            let above = root.clone().shrink((MARGIN, top), (above_w as u32, row as u32));
            let beside = root.clone().shrink((MARGIN + above_w + 10, top), (beside_w as u32, row as u32));
            for (area, side) in [(&above, false), (&beside, true)] {
                let view = if side { "from the side (x, z)" } else { "from above (x, y)" };
                let z = if side { -0.0f64..1.05 } else { -1.05f64..1.05 };
                let mut chart = ChartBuilder::on(area)
                    .caption(format!("{name}, {view}"), font(15.0))
                    .margin(margin)
                    .x_label_area_size(labels_x)
                    .y_label_area_size(labels_y)
                    .build_cartesian_2d(-1.05f64..1.05, z)?;
                chart
                    .configure_mesh()
                    .x_desc("x")
                    .y_desc(if side { "z = cos \u{3b8}" } else { "y" })
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .label_style(font(12.0))
                    .axis_desc_style(font(13.0))
                    .light_line_style(WHITE)
                    .bold_line_style(RGBColor(235, 235, 235))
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
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
}

/// An axis label: one decimal, and 0 without a sign.
fn tick(v: f64) -> String {
    let s = format!("{v:.1}");
    if s == "-0.0" { "0.0".to_string() } else { s }
}

// ---- convergence: error against samples -----------------------------------------------------------

/// `c` of the line `error = c / √N` nearest to the points `(N, error)` in log-log (least squares
/// in `log error` with the slope held at -1/2): `log c` is the mean of `log error + ½ log N`.
/// Points whose error is not positive are left out; `None` if none is left.
fn inverse_sqrt_fit(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<f64> = points.iter().filter(|p| p.0 > 0.0 && p.1 > 0.0).map(|p| p.1.ln() + 0.5 * p.0.ln()).collect();
    (!logs.is_empty()).then(|| (logs.iter().sum::<f64>() / logs.len() as f64).exp())
}

/// The slope of the least-squares line through `(log N, log error)`: -1/2 for an estimator
/// whose error falls as `1 / √N`. `None` with fewer than two distinct sample counts.
fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> =
        points.iter().filter(|p| p.0 > 0.0 && p.1 > 0.0).map(|p| (p.0.ln(), p.1.ln())).collect();
    let n = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / n, logs.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (logs.len() >= 2 && sxx > 0.0).then(|| sxy / sxx)
}

/// The sample counts a figure renders: its `samples`, in a quick run a sixteenth of each, in
/// increasing order, each once.
fn sample_counts(figure: &Figure, ctx: &Context) -> Vec<u32> {
    let mut counts: Vec<u32> = figure.samples.iter().map(|&n| ctx.samples(n)).collect();
    counts.sort_unstable();
    counts.dedup();
    counts
}

/// One curve of the convergence plot.
struct Curve {
    label: String,
    colour: RGBColor,
    /// `(samples a pixel, relative RMS error)`.
    points: Vec<(f64, f64)>,
    /// The reference's own relative RMS noise (its standard error).
    floor: f64,
}

/// Kind `convergence`: the relative RMS error ([`relative_rmse`]) of each `kernel` against its
/// step's reference image (`settings.references`, in the same order) at each sample count of
/// `samples`, log-log, with the line `c / √N` fitted to each and the reference's own noise as a
/// floor. Each point is the root mean square over `settings.replicates` renders (default 4,
/// seeds `seed`, `seed + 1`, ...), rendered as the reference was: its scene, size and depth.
/// The notes give each step's errors, the fitted `c` and the slope of a free fit (-1/2 for
/// Monte Carlo).
pub fn convergence(figure: &Figure, ctx: &Context) -> Result<Canvas, String> {
    let references = figure.setting_strs("references", &[])?;
    if figure.kernels.is_empty() || figure.kernels.len() != references.len() {
        return Err(figure.error(format!(
            "needs as many `settings.references` as kernels, one a kernel: {} kernel(s), {} reference(s)",
            figure.kernels.len(),
            references.len()
        )));
    }
    let replicates = figure.setting_u32("replicates", 4)?;
    if !(1..=64).contains(&replicates) {
        return Err(figure.error(format!("settings.replicates = {replicates}: expected 1 to 64")));
    }
    let counts = sample_counts(figure, ctx);
    let colours = [BLUE, ORANGE, GREEN, RED];
    let mut curves = Vec::new();
    let mut lines = Vec::new();
    for (k, (name, reference_name)) in figure.kernels.iter().zip(&references).enumerate() {
        let (image, reference) = reference(ctx, reference_name).map_err(|e| figure.error(e))?;
        if (reference.width, reference.height) != (image.size, image.size) {
            return Err(figure.error(format!(
                "the reference image {reference_name} is {}x{}, its settings say {}x{}",
                reference.width, reference.height, image.size, image.size
            )));
        }
        let scene = reference_scene(ctx, image).map_err(|e| figure.error(e))?;
        let kernel = kernel(name, &PathOptions::default()).map_err(|e| figure.error(e))?;
        let mut points = Vec::new();
        for &n in &counts {
            let mut squares = 0.0;
            for r in 0..replicates as u64 {
                let shot = Shot::new(image.size, n, figure.seed + r).depth(image.depth);
                let rendered = render(&scene, kernel.as_ref(), shot, None).map_err(|e| figure.error(e))?;
                squares += relative_rmse(&rendered.pixels, &reference.mean).powi(2);
            }
            points.push((n as f64, (squares / replicates as f64).sqrt()));
        }
        // the reference's noise, relative as the errors are: its standard error's RMS over its RMS
        let zero = vec![Vec3::ZERO; reference.mean.len()];
        let floor = rmse(&reference.se, &zero) / rmse(&reference.mean, &zero).max(f64::MIN_POSITIVE);
        let step =
            crate::kernels::find(name).ok().and_then(|e| e.number).map_or(String::new(), |n| format!("step {n:02}, "));
        let label = format!("{step}{name}");
        let c = inverse_sqrt_fit(&points);
        let slope = log_log_slope(&points);
        let (first, last) = (points[0], points[points.len() - 1]);
        lines.push(format!(
            "{label} against {reference_name} ({size}x{size} pixels, depth {depth}; the reference has {total} samples a pixel, \
             its own noise is {floor:.4}):",
            size = image.size,
            depth = image.depth,
            total = thousands(image.reference.total()),
        ));
        lines.push(format!(
            "      error {:.3} at {} sample(s) a pixel, {:.4} at {}; fitted {:.3}/\u{221a}N; a free fit's slope is {} (\u{2212}1/2: \
             the error falls as 1/\u{221a}N)",
            first.1,
            first.0,
            last.1,
            last.0,
            c.unwrap_or(f64::NAN),
            slope.map_or("\u{2014}".to_string(), |s| format!("{s:.3}").replace('-', "\u{2212}")),
        ));
        curves.push(Curve { label, colour: colours[k % colours.len()], points, floor });
    }
    lines.push(format!(
        "Relative RMS error over all pixels and channels; each point the root mean square over {replicates} render(s), seeds {} to {}.",
        figure.seed,
        figure.seed + replicates as u64 - 1
    ));

    let n_lo = counts[0] as f64 / 1.5;
    let n_hi = counts[counts.len() - 1] as f64 * 1.5;
    let errors = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1).chain([c.floor]));
    let (e_lo, e_hi) = errors.fold((f64::INFINITY, 0.0f64), |(lo, hi), e| (lo.min(e), hi.max(e)));
    let (e_lo, e_hi) = ((e_lo / 1.6).max(1e-6), (e_hi * 1.6).max(2e-6));
    let (width, plot_h) = (1000u32, 520i32);
    let notes_y = PLOTS_TOP + plot_h + 8;
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        let area = root.clone().shrink((MARGIN, PLOTS_TOP), (width - 2 * MARGIN as u32, plot_h as u32));
        let mut chart = ChartBuilder::on(&area)
            .margin(8)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d((n_lo..n_hi).log_scale(), (e_lo..e_hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("samples a pixel, N")
            .y_desc("relative RMS error")
            .x_label_formatter(&|v| format!("{v}"))
            .y_label_formatter(&|v| format!("{v}"))
            .label_style(font(12.0))
            .axis_desc_style(font(14.0))
            .light_line_style(RGBColor(242, 242, 242))
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()?;
        for curve in &curves {
            let colour = curve.colour;
            chart
                .draw_series(LineSeries::new(curve.points.iter().copied(), ShapeStyle::from(&colour).stroke_width(2)))?
                .label(curve.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], ShapeStyle::from(&colour).stroke_width(2))
                });
            chart.draw_series(curve.points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
            if let Some(c) = inverse_sqrt_fit(&curve.points) {
                let line = [n_lo, n_hi].map(|n| (n, c / n.sqrt()));
                chart
                    .draw_series(DashedLineSeries::new(line, 8, 6, ShapeStyle::from(&colour).stroke_width(1)))?
                    .label(format!("fitted {c:.3}/\u{221a}N"))
                    .legend(move |(x, y)| {
                        DashedPathElement::new(
                            vec![(x, y), (x + 24, y)],
                            5,
                            3,
                            ShapeStyle::from(&colour).stroke_width(1),
                        )
                    });
            }
            let floor = [(n_lo, curve.floor), (n_hi, curve.floor)];
            chart
                .draw_series(DashedLineSeries::new(floor, 2, 4, ShapeStyle::from(&colour).stroke_width(1)))?
                .label(format!("the reference's own noise, {:.4}", curve.floor))
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 24, y)], 2, 3, ShapeStyle::from(&colour).stroke_width(1))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(font(14.0))
            .background_style(WHITE.mix(0.9))
            .border_style(FAINT)
            .draw()?;
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
}

// ---- energy: how much each path length carries ------------------------------------------------------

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
    let scene = super::shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(e))?;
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
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        let area = root.clone().shrink((MARGIN, PLOTS_TOP), (width - 2 * MARGIN as u32, plot_h as u32));
        let mut chart = ChartBuilder::on(&area)
            .margin(8)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0.4f64..depth as f64 + 0.6, bottom..top.max(1e-9))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(depth as usize + 2)
            .x_label_formatter(&|v| if v.fract() == 0.0 && *v >= 1.0 { format!("{v}") } else { String::new() })
            .x_desc("path length d: segments from the camera to the emitter (1 = the emitter seen directly)")
            .y_desc("mean luminance a pixel")
            .label_style(font(12.0))
            .axis_desc_style(font(14.0))
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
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
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(font(14.0))
            .background_style(WHITE.mix(0.9))
            .border_style(FAINT)
            .draw()?;
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
}

// ---- bar charts ----------------------------------------------------------------------------------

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
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(15.0))
        .margin(8)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(0f64..groups.len() as f64, y.clone())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_desc)
        .y_label_formatter(y_format)
        .label_style(font(12.0))
        .axis_desc_style(font(13.0))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(230, 230, 230))
        .draw()?;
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

// ---- the timing model's figures --------------------------------------------------------------------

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
    let scene = super::shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(e))?;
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
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        let inner = width - 2 * MARGIN as u32;
        let top = root.clone().shrink((MARGIN, PLOTS_TOP), (inner, chart_h as u32));
        let y = up_to(cycles.iter().map(|g| g.bars[0].value));
        bar_chart(&top, "Cycles of the frame", "cycles", &cycles, y, &|v| axis_short(*v))?;
        let bottom = root.clone().shrink((MARGIN, PLOTS_TOP + chart_h), (inner, chart_h as u32));
        let y = rate_range(hits.iter().map(|g| g.bars[0].value));
        bar_chart(&bottom, "L1 hit rate (the axis starts above 0)", "L1 hit rate", &hits, y, &|v| percent(*v, 1))?;
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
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
        scenes.iter().map(|s| super::shoot::scene(ctx, s).map_err(|e| figure.error(e))).collect::<Result<_, _>>()?;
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
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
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
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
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
    let scene = super::shoot::scene(ctx, &figure.scene).map_err(|e| figure.error(e))?;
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
    let mut canvas = canvas_for(width, notes_y, lines.len());
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        for (k, (caption, y_desc, groups)) in charts.iter().enumerate() {
            let area = root.clone().shrink((MARGIN + k as i32 * chart_w, PLOTS_TOP), (chart_w as u32, chart_h as u32));
            let y = up_to(groups.iter().map(|g| g.bars[0].value));
            let format = move |v: &f64| if k == 0 { format!("{v:.4}") } else { axis_short(*v) };
            bar_chart(&area, caption, y_desc, groups, y, &format)?;
        }
        notes(root, &lines, MARGIN, notes_y)
    })?;
    Ok(canvas)
}

/// `N spp`.
fn spp_label(n: u32) -> String {
    format!("{n} spp")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_are_separated() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(13_028_568), "13,028,568");
    }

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
    fn the_slide_axis_fails_exactly_at_the_negative_axes() {
        let normals = sphere_normals(200);
        assert_eq!(normals.len(), 206);
        assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6));
        let failing: Vec<Vec3> =
            normals.iter().copied().filter(|&n| n.cross(slide_axis(n)).length_squared() == 0.0).collect();
        assert_eq!(failing, [Vec3::NEG_X, Vec3::NEG_Y, Vec3::NEG_Z]);
    }

    #[test]
    fn the_inverse_square_root_fit_finds_c_and_the_slope() {
        // exact c / √N: both fits are exact
        let exact: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0, 128.0].iter().map(|&n: &f64| (n, 0.7 / n.sqrt())).collect();
        assert!((inverse_sqrt_fit(&exact).unwrap() - 0.7).abs() < 1e-12);
        assert!((log_log_slope(&exact).unwrap() + 0.5).abs() < 1e-12);
        // errors a factor 1.1 over and under the line in turn: c is their geometric mean, the
        // slope of four points alternating about the line is not -1/2
        let wobbly: Vec<(f64, f64)> = exact
            .iter()
            .take(4)
            .enumerate()
            .map(|(k, &(n, e))| (n, if k % 2 == 0 { e * 1.1 } else { e / 1.1 }))
            .collect();
        assert!((inverse_sqrt_fit(&wobbly).unwrap() - 0.7).abs() < 1e-12);
        let slope = log_log_slope(&wobbly).unwrap();
        assert!(slope < -0.5 && slope > -0.7, "{slope}");
        // an error falling as 1/N has slope -1, and c/√N fitted through its middle
        let linear: Vec<(f64, f64)> = [1.0, 4.0, 16.0].iter().map(|&n: &f64| (n, 1.0 / n)).collect();
        assert!((log_log_slope(&linear).unwrap() + 1.0).abs() < 1e-12);
        assert!((inverse_sqrt_fit(&linear).unwrap() - 0.5).abs() < 1e-12);
        // too little to fit; points that are not positive are left out
        assert_eq!(log_log_slope(&exact[..1]), None);
        assert_eq!(log_log_slope(&[(4.0, 0.1), (4.0, 0.2)]), None);
        assert_eq!(inverse_sqrt_fit(&[(4.0, 0.0)]), None);
        assert!((inverse_sqrt_fit(&[(4.0, 0.0), (4.0, 0.5)]).unwrap() - 1.0).abs() < 1e-12);
    }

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

    #[test]
    fn vectors_print_with_true_minus_signs_and_no_negative_zero() {
        assert_eq!(vector(Vec3::NEG_X, 0), "(\u{2212}1, 0, 0)");
        assert_eq!(vector(Vec3::new(-0.0, 0.25, -0.001), 2), "(0.00, 0.25, 0.00)");
    }
}
