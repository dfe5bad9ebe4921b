//! The visualisation kernel on a small Cornell box render, checked pixel by pixel against the
//! normals a reference kernel finds along the same rays.

use step03_orthonormal_basis::{Onb, kernel, kernel_y, slide_axis};
use trax_sim::prelude::*;

fn cornell(num_samples: u32) -> Machine {
    let scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap();
    Machine::load(&scene, &Settings { width: 16, height: 16, num_samples, ..Settings::default() }).unwrap()
}

fn render(machine: &Machine, k: &dyn Kernel) -> (Vec<Vec3>, Stats) {
    let result = run(machine, k, &RunOptions::default(), None).unwrap();
    (machine.framebuffer(), result.stats)
}

/// Test reference: the geometric normal facing the ray through the pixel centre, NaN on a miss.
fn facing_normal(ctx: &mut ThreadContext, px: Pixel) {
    let (w, h) = (ctx.width() as f32, ctx.height() as f32);
    let x = 2.0 * (px.j as f32 - w / 2.0 + 0.5) / w;
    let y = 2.0 * (px.i as f32 - h / 2.0 + 0.5) / h;
    let ray = ctx.camera().make_ray(x, y);
    let n = match ctx.bvh().intersect(&ray) {
        Some(hit) if hit.normal.dot(ray.dir) > 0.0 => -hit.normal,
        Some(hit) => hit.normal,
        None => Vec3::NAN,
    };
    ctx.image().set(px.i, px.j, n);
}

fn from_colour(c: Vec3) -> Vec3 {
    c * 2.0 - Vec3::ONE
}

#[test]
fn tangent_colours_on_the_cornell_box() {
    let machine = cornell(1);
    let (normals, _) = render(&machine, &facing_normal);
    let (xs, stats) = render(&machine, &kernel);
    let (ys, _) = render(&machine, &kernel_y);
    assert_eq!(stats.samples, 16 * 16);

    let (mut hits, mut horizontal) = (0, 0);
    for (p, ((&n, &cx), &cy)) in normals.iter().zip(&xs).zip(&ys).enumerate() {
        for c in [cx, cy] {
            assert!(c.is_finite() && c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all(), "pixel {p}: {c:?}");
        }
        if n.is_nan() {
            // TRaX's background is white.
            assert_eq!((cx, cy), (Vec3::ONE, Vec3::ONE), "pixel {p} misses");
            continue;
        }
        hits += 1;
        // One sample: the colour is exactly the mapped tangent of the facing normal.
        let b = Onb::from_normal(n);
        assert_eq!(cx, b.x * 0.5 + Vec3::splat(0.5), "pixel {p}, normal {n:?}");
        assert_eq!(cy, b.y * 0.5 + Vec3::splat(0.5), "pixel {p}, normal {n:?}");
        // And what the colours say holds on its own: unit tangents, perpendicular to the
        // normal and to each other, right-handed.
        let (x, y) = (from_colour(cx), from_colour(cy));
        for (name, d) in [
            ("|x| - 1", x.length() - 1.0),
            ("|y| - 1", y.length() - 1.0),
            ("x·n", x.dot(n)),
            ("y·n", y.dot(n)),
            ("x·y", x.dot(y)),
        ] {
            assert!(d.abs() < 1e-5, "pixel {p}, normal {n:?}: {name} = {d}");
        }
        assert!((x.cross(y) - n).abs().max_element() < 1e-5, "pixel {p}: x × y = {:?}, n = {n:?}", x.cross(y));
        // Floor, ceiling and block tops: x lies in the horizontal plane, green is exactly 0.5.
        if n.y.abs() == 1.0 {
            horizontal += 1;
            assert_eq!(cx.y, 0.5, "pixel {p}, normal {n:?}");
        }
    }
    assert!(hits > 100, "only {hits} of 256 pixels hit the box");
    assert!(horizontal > 10, "only {horizontal} pixels see a floor, ceiling or block top");
    // The view holds normals along a negative axis (the ceiling's is -y), where the slide's
    // comparison of signed components would have produced a NaN basis.
    let slide_nan = normals.iter().filter(|n| !n.is_nan() && n.cross(slide_axis(**n)).normalize().is_nan()).count();
    println!("{hits} hits, {horizontal} on horizontal faces, {slide_nan} where the slide's axis fails");
    assert!(slide_nan > 10, "only {slide_nan} pixels would break the slide's axis choice");
}

#[test]
fn samples_repeat_the_centre_ray() {
    let one = cornell(1);
    let (single, _) = render(&one, &kernel);
    let three = cornell(3);
    let (mean, stats) = render(&three, &kernel);
    assert_eq!(stats.samples, 3 * 16 * 16);
    assert_eq!(stats.rays.camera, 3 * 16 * 16);
    for (p, (a, b)) in single.iter().zip(&mean).enumerate() {
        assert!((*a - *b).abs().max_element() < 1e-6, "pixel {p}: {a:?} with one sample, {b:?} with three");
    }
}
