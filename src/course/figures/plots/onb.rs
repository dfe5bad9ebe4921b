//! Kind `onb`: the lecture's basis for many normals, slide 21's as printed beside step 03's.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use step03_orthonormal_basis::{Onb, smallest_axis};
use trax_sim::prelude::*;

use super::{Area, BLUE, Drawn, FAINT, GREEN, INK, MARGIN, PLOTS_TOP, RED, font, plotted};
use crate::course::figures::{Canvas, Context, Figure};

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
    plotted(figure, width, notes_y, &lines, |root| {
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
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn vectors_print_with_true_minus_signs_and_no_negative_zero() {
        assert_eq!(vector(Vec3::NEG_X, 0), "(\u{2212}1, 0, 0)");
        assert_eq!(vector(Vec3::new(-0.0, 0.25, -0.001), 2), "(0.00, 0.25, 0.00)");
    }
}
