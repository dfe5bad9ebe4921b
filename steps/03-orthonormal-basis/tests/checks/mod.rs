//! Step 03's checks: functions that take the implementation under test as a parameter and
//! panic, naming the function, the input, what was expected and what came, when it falls short
//! of what the lesson asks. The step's test files call them with the reference solution; the
//! catalogue (`catalogue/tests/step03.rs`) includes this module by path and calls them with
//! planted mistakes and with other correct constructions.
//!
//! They judge properties, not one way to get them: a frame passes if `z` is the normal, the
//! three vectors are orthonormal and right-handed, for every unit normal; only
//! [`smallest_axis_picks_the_smallest_component_in_size`] checks a construction, because
//! `smallest_axis`'s contract is that construction. Every input is fixed or drawn from a seeded
//! stream: a run checks the same vectors every time. Nothing here is statistical.

#![allow(dead_code)]

use std::f64::consts::PI;
use std::path::PathBuf;

use glam::DVec3;
use step03_orthonormal_basis::Onb;
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;

/// A construction of the frame around a unit normal.
pub type Basis = fn(Vec3) -> Onb;
/// `Onb::to_world` or `Onb::to_local`.
pub type Change = fn(&Onb, Vec3) -> Vec3;

/// The bound on Duff et al.'s orthonormality error (the mean of the squared deviations, below).
/// f32 rounding gives about 1e-14; 1e-10 allows deviations of about 1e-5.
pub const MAX_ERROR: f64 = 1e-10;
/// How far `z` may be from `n`, in each component: a few float steps, so that a frame that
/// renormalises `n` passes and one built around another vector does not.
pub const Z_TOLERANCE: f32 = 1e-6;
/// How far `x × y` may be from `z`, in each component.
pub const HANDEDNESS_TOLERANCE: f32 = 1e-5;

// ---- The normals every check runs on -------------------------------------------------------

fn unit(v: DVec3) -> Vec3 {
    v.normalize().as_vec3()
}

/// `count` points uniform on the unit sphere (z uniform in [-1, 1], azimuth uniform), one
/// seeded stream a point.
pub fn random_normals(seed: u64, count: u64) -> Vec<Vec3> {
    (0..count)
        .map(|k| {
            let mut rng = TraxRng::for_pixel(seed, k);
            let z = 1.0 - 2.0 * rng.next_f32() as f64;
            let phi = 2.0 * PI * rng.next_f32() as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            unit(DVec3::new(r * phi.cos(), r * phi.sin(), z))
        })
        .collect()
}

/// The six coordinate axes, both signs.
pub fn signed_axes() -> Vec<Vec3> {
    vec![Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z]
}

/// ±1 in one component and ±0.0 in the other two: every combination (24 normals).
pub fn signed_zeros() -> Vec<Vec3> {
    let mut normals = Vec::new();
    for axis in 0..3 {
        let (s, t) = ((axis + 1) % 3, (axis + 2) % 3);
        for one in [1.0f32, -1.0] {
            for (a, b) in [(0.0f32, 0.0f32), (0.0, -0.0), (-0.0, 0.0), (-0.0, -0.0)] {
                let mut v = [0.0f32; 3];
                v[axis] = one;
                v[s] = a;
                v[t] = b;
                normals.push(Vec3::from_array(v));
            }
        }
    }
    normals
}

/// Normals a hair away from each of the six signed axes, where constructions that divide by
/// `1 + n.z` (or the like) lose their accuracy (Duff et al.'s hard cases, turned to every axis):
/// the axis component `±(1 - ε)` for ε from 1e-7 to 1e-3 in geometric steps at 16 azimuths, and
/// tiny values in the two other components.
pub fn near_the_axes() -> Vec<Vec3> {
    let mut near_plus_z = Vec::new();
    for k in 0..=40 {
        let eps = 1e-7 * 10f64.powf(k as f64 / 10.0);
        let z = 1.0 - eps;
        let r = (1.0 - z * z).sqrt();
        for a in 0..16 {
            let phi = 2.0 * PI * (a as f64 + 0.25) / 16.0;
            near_plus_z.push(DVec3::new(r * phi.cos(), r * phi.sin(), z));
        }
    }
    let tiny: [f64; 11] = [0.0, 1e-9, -1e-8, 3e-8, -1e-7, 2e-7, 1e-6, -5e-6, 1e-5, -1e-4, 3e-4];
    for &x in &tiny {
        for &y in &tiny {
            near_plus_z.push(DVec3::new(x, y, (1.0 - x * x - y * y).sqrt()));
        }
    }
    let mut normals = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            for v in &near_plus_z {
                // v.z goes to component `axis` with the sign; x, y to the next two components
                let mut c = [0.0f64; 3];
                c[axis] = sign * v.z;
                c[(axis + 1) % 3] = v.x;
                c[(axis + 2) % 3] = v.y;
                normals.push(Vec3::from_array(c.map(|t| t as f32)));
            }
        }
    }
    normals
}

/// Every family of normals the frame checks use, by name.
pub fn normal_families() -> Vec<(&'static str, Vec<Vec3>)> {
    vec![
        ("the signed axes", signed_axes()),
        ("±1 with signed zeros", signed_zeros()),
        ("normals next to the axes", near_the_axes()),
        ("random unit normals", random_normals(3, 10_000)),
    ]
}

/// Runs `property` (`None` when it holds, else what went wrong) on every normal of every
/// family, and panics with the count of failures and the first few.
fn on_every_normal(function: &str, what: &str, property: impl Fn(Vec3) -> Option<String>) {
    let mut report = Vec::new();
    for (family, normals) in normal_families() {
        let failures: Vec<String> = normals.iter().filter_map(|&n| property(n)).collect();
        if !failures.is_empty() {
            report.push(format!(
                "  {} of {} {family} fail, for example:\n    {}",
                failures.len(),
                normals.len(),
                failures.iter().take(3).cloned().collect::<Vec<_>>().join("\n    ")
            ));
        }
    }
    assert!(report.is_empty(), "{function}: {what}\n{}", report.join("\n"));
}

// ---- smallest_axis ---------------------------------------------------------------------------

/// `smallest_axis(n)` is one of `(1, 0, 0)`, `(0, 1, 0)`, `(0, 0, 1)`, the axis of the smallest
/// of `|n.x|`, `|n.y|`, `|n.z|`; on ties, any of the tied axes. Run on every family of normals
/// and on a few hand-picked ones.
///
/// Catches: slide 21's comparison of signed components (the axis of the most negative
/// component, parallel to `n` on the negative axes), the largest component instead of the
/// smallest, and results that are not a coordinate axis.
pub fn smallest_axis_picks_the_smallest_component_in_size(smallest_axis: fn(Vec3) -> Vec3) {
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    let property = |n: Vec3| {
        let a = smallest_axis(n);
        let sizes = n.abs();
        let smallest = sizes.min_element();
        let allowed: Vec<Vec3> = (0..3).filter(|&k| sizes[k] == smallest).map(|k| axes[k]).collect();
        if allowed.contains(&a) {
            None
        } else {
            Some(format!(
                "smallest_axis({n:?}) = {a:?}, expected {} (the sizes |n.x|, |n.y|, |n.z| are {sizes:?})",
                allowed.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(" or ")
            ))
        }
    };
    let hand_picked = [
        Vec3::new(-0.1, 0.7, -0.7),
        Vec3::new(0.9, 0.1, -0.4),
        Vec3::new(-0.6, -0.8, 0.0),
        Vec3::new(-0.6, 0.0, -0.8),
        Vec3::new(-0.99, 0.1, 0.1).normalize(),
        Vec3::splat(-1.0 / 3f32.sqrt()),
    ];
    let mut failures: Vec<String> = hand_picked.iter().filter_map(|&n| property(n)).collect();
    for (family, normals) in normal_families() {
        let bad: Vec<String> = normals.iter().filter_map(|&n| property(n)).collect();
        if !bad.is_empty() {
            failures.push(format!("{} of {} {family} fail, the first: {}", bad.len(), normals.len(), bad[0]));
        }
    }
    assert!(
        failures.is_empty(),
        "smallest_axis must return the coordinate axis along which n has its smallest component in \
         size, comparing |n.x|, |n.y|, |n.z| (not the signed components, as slide 21 does): this is \
         the lesson's construction, and the function's contract.\n  {}",
        failures.join("\n  ")
    );
}

// ---- The frame -------------------------------------------------------------------------------

fn f64s(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// Duff et al.'s orthonormality error: the mean of the squared deviations of the three squared
/// lengths from 1 and of the three pairwise dot products from 0, in f64. NaN if any is.
pub fn ortho_error(b: &Onb) -> f64 {
    let (x, y, z) = (f64s(b.x), f64s(b.y), f64s(b.z));
    let sq = |t: f64| t * t;
    (sq(x.dot(x) - 1.0) + sq(y.dot(y) - 1.0) + sq(z.dot(z) - 1.0) + sq(x.dot(y)) + sq(y.dot(z)) + sq(z.dot(x))) / 6.0
}

/// The frame's `z` is the normal itself (to [`Z_TOLERANCE`]), for every unit normal.
///
/// Catches: the normal stored in `x` or `y` instead of `z`, a frame around `-n`, a frame whose
/// `z` is a cross product that is not `n`.
pub fn basis_keeps_the_normal_as_z(basis: Basis, name: &str) {
    on_every_normal(name, "the frame's z must be the normal n itself", |n| {
        let b = basis(n);
        let off = (b.z - n).abs().max_element();
        (off.is_nan() || off > Z_TOLERANCE).then(|| format!("{name}({n:?}) has z = {:?}, {off:e} away from n", b.z))
    });
}

/// `x`, `y`, `z` are unit vectors and mutually perpendicular, finite, with Duff et al.'s error
/// below [`MAX_ERROR`], for every unit normal: the signed axes, signed zeros, normals a hair
/// from each axis, random normals.
///
/// Catches: a tangent left unnormalised, a NaN frame on the negative axes (slide 21's axis
/// choice), a tangent that is not perpendicular to the normal, constructions that lose their
/// accuracy next to an axis (Frisvad's, next to `-z`).
pub fn basis_is_orthonormal(basis: Basis, name: &str) {
    on_every_normal(
        name,
        &format!(
            "x, y and z must be unit vectors and mutually perpendicular, finite (Duff et al.'s error, the \
             mean squared deviation of |x|², |y|², |z|² from 1 and of x·y, y·z, z·x from 0, below {MAX_ERROR:e})"
        ),
        |n| {
            let b = basis(n);
            let e = ortho_error(&b);
            (e.is_nan() || e >= MAX_ERROR).then(|| {
                let (x, y, z) = (f64s(b.x), f64s(b.y), f64s(b.z));
                format!(
                    "{name}({n:?}) = {b:?}: error {e:e}; |x|² - 1 = {:.2e}, |y|² - 1 = {:.2e}, x·y = {:.2e}, x·z = {:.2e}, y·z = {:.2e}",
                    x.dot(x) - 1.0,
                    y.dot(y) - 1.0,
                    x.dot(y),
                    x.dot(z),
                    y.dot(z)
                )
            })
        },
    );
}

/// `x × y = z` (to [`HANDEDNESS_TOLERANCE`]) for every unit normal: the frame is right-handed,
/// as the lecture's `y = n × x` makes it.
///
/// Catches: `y = x × n` (the cross product the other way round, a left-handed frame), a frame
/// with `x` and `y` swapped, and frames that are not orthonormal (then `x × y` is not unit).
pub fn basis_is_right_handed(basis: Basis, name: &str) {
    on_every_normal(name, "the frame must be right-handed: x × y = z", |n| {
        let b = basis(n);
        let xy = b.x.cross(b.y);
        let off = (xy - b.z).abs().max_element();
        (off.is_nan() || off > HANDEDNESS_TOLERANCE).then(|| format!("{name}({n:?}) = {b:?}: x × y = {xy:?}, not z"))
    });
}

// ---- Changing coordinates --------------------------------------------------------------------

/// Frames to change coordinates in, made here (not by the code under test): Gram-Schmidt on
/// random normals and a random second vector, in f64, plus the identity and a permutation of
/// the axes. Right-handed and orthonormal to f32 rounding.
pub fn oracle_frames() -> Vec<Onb> {
    let mut frames = vec![
        Onb { x: Vec3::X, y: Vec3::Y, z: Vec3::Z },
        Onb { x: Vec3::Y, y: Vec3::Z, z: Vec3::X },
        Onb { x: Vec3::NEG_Z, y: Vec3::Y, z: Vec3::X },
    ];
    for (k, n) in random_normals(5, 200).into_iter().enumerate() {
        let mut rng = TraxRng::for_pixel(13, k as u64);
        let z = f64s(n).normalize();
        let helper = DVec3::new(rng.next_f32() as f64 - 0.5, rng.next_f32() as f64 - 0.5, rng.next_f32() as f64 - 0.5);
        let x = helper - z * z.dot(helper);
        if x.length() < 0.1 {
            continue;
        }
        let x = x.normalize();
        let y = z.cross(x);
        frames.push(Onb { x: x.as_vec3(), y: y.as_vec3(), z: z.as_vec3() });
    }
    frames
}

/// Random vectors with coordinates in [-4, 4), from a seeded stream.
fn random_vectors(stream: u64, count: usize) -> Vec<Vec3> {
    let mut rng = TraxRng::for_pixel(17, stream);
    let mut draw = move || 8.0 * rng.next_f32() - 4.0;
    (0..count).map(|_| Vec3::new(draw(), draw(), draw())).collect()
}

/// `to_world` takes the local coordinates `v = (a, b, c)` to the world vector `a·x + b·y + c·z`
/// of the frame: the local axes go to `x`, `y`, `z`, and the world vector's projections on
/// `x`, `y`, `z` give `a`, `b`, `c` back (to 1e-5 of `|v|`), in frames this module builds.
///
/// Catches: `to_world` and `to_local` swapped (the transpose), a component taken along the
/// wrong frame vector, a dropped component.
pub fn to_world_combines_the_frame_vectors(to_world: Change, name: &str) {
    for b in oracle_frames() {
        for (local, expected) in [(Vec3::X, b.x), (Vec3::Y, b.y), (Vec3::Z, b.z)] {
            let got = to_world(&b, local);
            assert!(
                (got - expected).abs().max_element() <= 1e-6,
                "{name}: in the frame {b:?}, the local axis {local:?} must go to the frame's vector {expected:?}, got {got:?}"
            );
        }
        for v in random_vectors(1, 20) {
            let w = f64s(to_world(&b, v));
            let back = DVec3::new(w.dot(f64s(b.x)), w.dot(f64s(b.y)), w.dot(f64s(b.z)));
            let off = (back - f64s(v)).abs().max_element();
            assert!(
                off <= 1e-5 * f64s(v).length(),
                "{name}({b:?}, {v:?}) = {w:?}: its projections on x, y, z are {back:?}, expected the local \
                 coordinates {v:?} (a·x + b·y + c·z has them)"
            );
        }
    }
}

/// `to_local` takes a world vector to its coordinates in the frame: `x`, `y`, `z` go to the
/// local axes, and `a·x + b·y + c·z` (made here, in f64) to `(a, b, c)` (to 1e-5 of its size),
/// in frames this module builds.
///
/// Catches: `to_local` and `to_world` swapped, a coordinate taken along the wrong frame vector,
/// a dropped or sign-flipped coordinate.
pub fn to_local_finds_the_coordinates_in_the_frame(to_local: Change, name: &str) {
    for b in oracle_frames() {
        for (world, expected) in [(b.x, Vec3::X), (b.y, Vec3::Y), (b.z, Vec3::Z)] {
            let got = to_local(&b, world);
            assert!(
                (got - expected).abs().max_element() <= 1e-6,
                "{name}: in the frame {b:?}, the frame's vector {world:?} must have the coordinates {expected:?}, got {got:?}"
            );
        }
        for c in random_vectors(2, 20) {
            let world = (f64s(b.x) * c.x as f64 + f64s(b.y) * c.y as f64 + f64s(b.z) * c.z as f64).as_vec3();
            let got = to_local(&b, world);
            let off = (got - c).abs().max_element();
            assert!(
                off <= 1e-5 * c.length(),
                "{name}({b:?}, {world:?}) = {got:?}, expected the coordinates {c:?}: the vector is \
                 {}·x + {}·y + {}·z",
                c.x,
                c.y,
                c.z
            );
        }
    }
}

// ---- The kernel ------------------------------------------------------------------------------

/// The Cornell box: `scenes/cornell/cornell.obj`, found from the crate running the check
/// upwards (a step and the catalogue sit at different depths).
pub fn cornell_machine(size: u32, num_samples: u32) -> Machine {
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let model = loop {
        let candidate = dir.join("scenes/cornell/cornell.obj");
        if candidate.exists() {
            break candidate;
        }
        assert!(dir.pop(), "scenes/cornell/cornell.obj not found above {}", env!("CARGO_MANIFEST_DIR"));
    };
    let scene = load_scene(&ScenePaths { model, ..Default::default() }).unwrap_or_else(|e| panic!("{e}"));
    Machine::load(&scene, &Settings { width: size, height: size, num_samples, ..Settings::default() })
        .unwrap_or_else(|e| panic!("{e}"))
}

fn render(machine: &Machine, kernel: &dyn Kernel) -> (Vec<Vec3>, Stats) {
    let result = run(machine, kernel, &RunOptions::default(), None).unwrap_or_else(|e| panic!("{e}"));
    (machine.framebuffer(), result.stats)
}

/// The test's own reference: the geometric normal facing the ray through pixel (i, j)'s
/// centre, `x = (2j + 1)/W - 1`, `y = (2i + 1)/H - 1`; NaN where the ray misses.
fn reference_normals(ctx: &mut ThreadContext, px: Pixel) {
    let (w, h) = (ctx.width() as f32, ctx.height() as f32);
    let ray = ctx.camera().make_ray((2 * px.j + 1) as f32 / w - 1.0, (2 * px.i + 1) as f32 / h - 1.0);
    let n = match ctx.bvh().intersect(&ray) {
        Some(hit) => step01_pixel_sampling::facing_normal(&hit, &ray),
        None => Vec3::NAN,
    };
    ctx.image().set(px.i, px.j, n);
}

/// The size of the image the kernel checks render.
pub const KERNEL_SIZE: u32 = 16;

/// On a 16 x 16 Cornell box, one sample a pixel, the colours of `kernel_x` and `kernel_y`
/// decode (`2c - 1`) to tangents `x`, `y` that form with the facing normal `n` a right-handed
/// orthonormal frame (to 1e-5), colours lie in [0, 1], and a missed ray shows the background
/// (white). The view holds normals along negative axes, where slide 21's axis choice breaks.
///
/// Catches, through the kernel: every mistake of the frame checks above that shows on the box's
/// normals (NaN walls, unnormalised or left-handed frames, a frame around another vector).
pub fn kernel_colours_show_a_frame_around_the_normal(kernel_x: &dyn Kernel, kernel_y: &dyn Kernel, basis: &str) {
    let machine = cornell_machine(KERNEL_SIZE, 1);
    let (normals, _) = render(&machine, &reference_normals);
    let (xs, stats) = render(&machine, kernel_x);
    let (ys, _) = render(&machine, kernel_y);
    assert_eq!(stats.samples, (KERNEL_SIZE * KERNEL_SIZE) as u64, "the kernel made one sample a pixel");
    let decode = |c: Vec3| c * 2.0 - Vec3::ONE;
    let (mut hits, mut negative_axes) = (0, 0);
    for (p, ((&n, &cx), &cy)) in normals.iter().zip(&xs).zip(&ys).enumerate() {
        let (i, j) = (p as u32 / KERNEL_SIZE, p as u32 % KERNEL_SIZE);
        if n.is_nan() {
            assert_eq!(
                (cx, cy),
                (Vec3::ONE, Vec3::ONE),
                "the kernels with {basis}: pixel (row {i}, column {j}) sees nothing and must show the \
                 white background, shows {cx:?} and {cy:?}"
            );
            continue;
        }
        hits += 1;
        negative_axes += (n.min_element() < -0.99) as u32;
        let (x, y) = (decode(cx), decode(cy));
        let terms = [
            ("|x| - 1", x.length() - 1.0),
            ("|y| - 1", y.length() - 1.0),
            ("x·n", x.dot(n)),
            ("y·n", y.dot(n)),
            ("x·y", x.dot(y)),
        ];
        let handed = (x.cross(y) - n).abs().max_element();
        assert!(
            terms.iter().all(|(_, d)| d.abs() < 1e-5) && handed < 1e-5,
            "the kernels with {basis}: at pixel (row {i}, column {j}), facing normal {n:?}, the colours \
             {cx:?} and {cy:?} decode to x = {x:?}, y = {y:?}, x × y = {:?}; expected unit tangents \
             perpendicular to n and to each other with x × y = n; {}",
            x.cross(y),
            terms.iter().map(|(name, d)| format!("{name} = {d:.2e}")).collect::<Vec<_>>().join(", ")
        );
    }
    assert!(hits > 100, "only {hits} of 256 pixels hit the box: the check's view is broken");
    assert!(
        negative_axes > 10,
        "only {negative_axes} pixels see a normal along a negative axis: the check's view is broken"
    );
}

/// With 3 samples a pixel the kernel shows the mean of 3 rays through the pixel centre, the
/// same colour as with 1 (to 1e-6), and traces 3 camera rays a pixel.
///
/// Catches: a kernel that does not divide its sum by the sample count, or jitters its rays.
pub fn kernel_samples_repeat_the_centre_ray(kernel: &dyn Kernel) {
    let (single, _) = render(&cornell_machine(KERNEL_SIZE, 1), kernel);
    let (mean, stats) = render(&cornell_machine(KERNEL_SIZE, 3), kernel);
    let pixels = (KERNEL_SIZE * KERNEL_SIZE) as u64;
    assert_eq!(stats.samples, 3 * pixels, "3 samples a pixel over {pixels} pixels");
    assert_eq!(stats.rays.camera, 3 * pixels, "camera rays at 3 samples a pixel over {pixels} pixels");
    for (p, (a, b)) in single.iter().zip(&mean).enumerate() {
        assert!(
            (*a - *b).abs().max_element() < 1e-6,
            "pixel {p}: {a:?} with one sample, {b:?} with three: every sample is the same centre ray"
        );
    }
}
