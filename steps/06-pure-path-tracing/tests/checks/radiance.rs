//! Checks of `radiance(ctx, ray, settings)`, through renders: a furnace whose answer is a
//! geometric series, an emitter seen from both sides, the path statistics, step 05's Cornell box
//! and the caustic under a glass sphere.

use std::path::PathBuf;
use std::sync::OnceLock;

use glam::Vec3;
use step02_box_filter::box_filter;
use step03_orthonormal_basis::Onb;
use step04_hemisphere_sampling::{hemisphere_direction, sample_cosine_hemisphere};
use step05_kajiya_path_tracing::Kajiya;
use step06_pure_path_tracing::tonemap::luminance;
use step06_pure_path_tracing::{KajiyaSettings, PathCounters};
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::{RenderSpec, Summary, bonferroni, render, sidak, t_quantile, welch};

use super::{Cases, Radiance, check_level};

/// Step 06's kernel around the `radiance` under test, as `PurePathTracer` shades a pixel: the
/// box filter of step 02 over camera samples, one path a sample.
pub struct PathTracer {
    pub radiance: Radiance,
    pub settings: KajiyaSettings,
}

impl Kernel for PathTracer {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        let color = box_filter(ctx, pixel, |ctx, ray| (self.radiance)(ctx, ray, &self.settings));
        ctx.image().set(pixel.i, pixel.j, color);
    }
}

/// Paths end at `--ray-depth` only.
pub const NO_ROULETTE: KajiyaSettings = KajiyaSettings { min_attenuation: None, roulette_from: None, gi_rays: 1 };

/// The folder `scenes/NAME` of the workspace, looked for above the crate that runs the check
/// (step 06, or the catalogue that includes these checks).
pub fn scene_dir(name: &str) -> PathBuf {
    let start = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    start
        .ancestors()
        .map(|dir| dir.join("scenes").join(name))
        .find(|dir| dir.is_dir())
        .unwrap_or_else(|| panic!("no folder scenes/{name} above {}", start.display()))
}

fn load(name: &str, model: &str, light: Option<&str>) -> Scene {
    let dir = scene_dir(name);
    let paths = ScenePaths { model: dir.join(model), view: None, light: light.map(|l| dir.join(l)) };
    load_scene(&paths).unwrap_or_else(|e| panic!("loading scenes/{name}/{model}: {e}"))
}

// ---- The furnace -------------------------------------------------------------------------------

/// Image size and samples a pixel of the furnace renders: 32 x 32 pixels of 16 paths, 1,024
/// independent pixel estimates a render.
pub const FURNACE_SIZE: u32 = 32;
pub const FURNACE_SAMPLES: u32 = 16;

/// The cube [-1, 1]³ with its faces turned inward, every face glowing with radiance 1 and
/// reflecting `albedo` (Lambertian); the camera at the centre, looking along (0.3, 0.2, 1).
/// With `glass`, a cube of glass (index 1.5) of side 0.5 floats in front of the camera: glass
/// neither emits nor absorbs, so the furnace's answer stays the same.
pub fn glowing_box(albedo: f32, glass: bool) -> Scene {
    let mut triangles = cube(Vec3::ZERO, 1.0, true, 0);
    let wall = Material { kd: Vec3::splat(albedo), emission: Vec3::ONE, ..Material::default_grey() };
    let mut materials = vec![wall];
    if glass {
        triangles.extend(cube(Vec3::new(0.1, 0.05, 0.5), 0.25, false, 1));
        materials.push(Material {
            name: "glass".into(),
            illum: 4,
            ni: 1.5,
            ka: Vec3::ZERO,
            kd: Vec3::ZERO,
            ks: Vec3::ZERO,
            ..Material::default_grey()
        });
    }
    Scene::in_memory(
        triangles,
        materials,
        View::pinhole(Vec3::ZERO, Vec3::new(0.3, 0.2, 1.0), Vec3::Y, 1.0),
        PointLight { position: Vec3::ZERO, intensity: Vec3::ZERO },
    )
}

/// The twelve triangles of the cube of half-side `half` around `centre`, their normals pointing
/// in (`inward`) or out.
fn cube(centre: Vec3, half: f32, inward: bool, material: u32) -> Vec<SceneTriangle> {
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let corner = |u: f32, v: f32| {
                let mut p = [0.0; 3];
                p[axis] = sign * half;
                p[(axis + 1) % 3] = u * half;
                p[(axis + 2) % 3] = v * half;
                centre + Vec3::from_array(p)
            };
            let mut quad = SceneTriangle::quad(
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
                material,
            );
            // outward normals point along `sign` on `axis`
            let outward = quad[0].geometric_normal()[axis] * sign > 0.0;
            if outward == inward {
                for t in &mut quad {
                    t.p.swap(1, 2);
                }
            }
            triangles.extend(quad);
        }
    }
    for t in &triangles {
        let out = ((t.p[0] + t.p[1] + t.p[2]) / 3.0 - centre).dot(t.geometric_normal()) > 0.0;
        assert_eq!(out, !inward, "a face of the test's cube is turned the wrong way");
    }
    triangles
}

fn furnace(
    radiance: Radiance,
    albedo: f32,
    glass: bool,
    depth: u32,
    settings: KajiyaSettings,
    seed: u64,
) -> (Vec<Vec3>, Stats) {
    let spec = RenderSpec::square(FURNACE_SIZE).samples(FURNACE_SAMPLES).depth(depth).seed(seed);
    let (fb, stats) = render(&glowing_box(albedo, glass), &spec, &PathTracer { radiance, settings });
    assert_eq!(
        stats.rays.shadow, 0,
        "`radiance`: traced {} shadow rays in the furnace; pure path tracing traces none",
        stats.rays.shadow
    );
    (fb, stats)
}

/// Without Russian roulette every path in the furnace meets exactly `depth` glowing walls, so
/// every pixel must be `1 + a + ... + a^(depth-1)`, to 1e-5 relative: albedo 0.5 at depths 1,
/// 2 and 8, albedo 0.8 at depth 8. Deterministic.
///
/// Catches: emission not counted where the camera ray lands, or counted before the
/// attenuation is multiplied in; one segment too many or too few (`--ray-depth` off by one);
/// the attenuation not multiplied by the bounce's weight, or by the wrong one; the new ray
/// starting on the wrong side of the wall (it leaves the box).
pub fn furnace_without_roulette_sums_the_series(radiance: Radiance) {
    let mut cases = Cases::new(
        "radiance",
        format!(
            "in a closed box of walls glowing with 1 and reflecting the albedo a, without roulette, every pixel ({FURNACE_SIZE} x {FURNACE_SIZE}, {FURNACE_SAMPLES} paths each) must be 1 + a + ... + a^(depth - 1)"
        ),
        "albedo, --ray-depth  ->  expected every pixel  got (worst pixel, image mean)",
    );
    for (albedo, depth) in [(0.5f32, 1), (0.5, 2), (0.5, 8), (0.8, 8)] {
        let a = albedo as f64;
        let expected = (1.0 - a.powi(depth as i32)) / (1.0 - a);
        let (fb, _) = furnace(radiance, albedo, false, depth, NO_ROULETTE, 1);
        let worst = fb
            .iter()
            .flat_map(|c| c.to_array())
            .map(|v| v as f64)
            .max_by(|x, y| (x - expected).abs().total_cmp(&(y - expected).abs()))
            .unwrap_or(f64::NAN);
        let mean = trax_testkit::image::mean(&fb).element_sum() / 3.0;
        cases.row((worst - expected).abs() <= 1e-5 * expected, || {
            format!("{albedo}, {depth}  ->  {expected:.6}  {worst:.6}, {mean:.6}")
        });
    }
    cases.finish();
}

/// With Russian roulette from segment 2 and paths of up to 256 segments (the series then
/// misses a^256 of the light: nothing), the furnace's pixels are random with the mean
/// `1 / (1 - a)`: 2 at albedo 0.5, 5 at albedo 0.8, and 2 again with a glass cube in the box.
/// One-sample t-tests on the 1,024 pixel estimates of each render, three at Šidák's share of
/// [`check_level`]; the pixels must also vary (variance above 1e-3), or the test proves
/// nothing.
///
/// Catches: Russian roulette without dividing by the survival probability (dark), dividing
/// twice (bright), glass that loses light (a path that ends under total internal reflection,
/// a NaN direction) or makes it.
pub fn furnace_with_roulette_glows_with_one_over_one_minus_albedo(radiance: Radiance) {
    let level = sidak(check_level(), 3);
    let critical = t_quantile((FURNACE_SIZE * FURNACE_SIZE) as f64 - 1.0, level);
    let settings = KajiyaSettings { roulette_from: Some(2), ..NO_ROULETTE };
    let mut cases = Cases::new(
        "radiance",
        format!(
            "in a closed box of walls glowing with 1 and reflecting the albedo a, with Russian roulette from segment 2 and --ray-depth 256, the pixels' mean must be 1 / (1 - a) (t-test at level {level:.2e}, critical |t| {critical:.2}; the pixels must vary)"
        ),
        "albedo, scene  ->  expected mean  got (t, pixel variance)",
    );
    for (albedo, glass, seed) in [(0.5f32, false, 21), (0.8, false, 22), (0.5, true, 23)] {
        let expected = 1.0 / (1.0 - albedo as f64);
        let (fb, _) = furnace(radiance, albedo, glass, 256, settings, seed);
        let s = Summary::of(fb.iter().map(|c| luminance(*c) as f64));
        let t = s.t_against(expected);
        cases.row(t.abs() < critical && s.variance > 1e-3, || {
            format!(
                "{albedo}, {}  ->  {expected:.4}  {:.4} (t = {t:.2}, variance {:.2e})",
                if glass { "with a glass cube" } else { "walls only" },
                s.mean,
                s.variance
            )
        });
    }
    cases.finish();
}

/// The path statistics of a furnace render without roulette, where every path has exactly
/// `depth` = 5 segments, meets a glowing wall at each and never leaves the box: paths,
/// segments, paths that reached an emitter and that escaped, counted exactly; the energy found
/// at segment s halving from one segment to the next (albedo 0.5), none beyond `depth`; and the
/// report's lines. Deterministic.
///
/// Catches: a path or segment not counted, or counted twice; energy filed under the wrong path
/// length; a path counted as escaped when it was not.
pub fn counts_paths_segments_and_energy(radiance: Radiance) {
    let depth = 5u32;
    let (_, stats) = furnace(radiance, 0.5, false, depth, NO_ROULETTE, 3);
    use PathCounters as C;
    let k = &stats.kernel.0;
    let paths = (FURNACE_SIZE * FURNACE_SIZE * FURNACE_SAMPLES) as u64;
    let mut cases = Cases::new(
        "radiance",
        format!(
            "the path statistics of {paths} paths of exactly {depth} segments in the furnace (albedo 0.5, no roulette) are off"
        ),
        "counter  ->  expected  got",
    );
    for (name, slot, expected) in [
        ("PATHS", C::PATHS, paths),
        ("REACHED_EMITTER", C::REACHED_EMITTER, paths),
        ("ESCAPED", C::ESCAPED, 0),
        ("SEGMENTS", C::SEGMENTS, depth as u64 * paths),
    ] {
        cases.row(k[slot] == expected, || format!("{name}  ->  {expected}  {}", k[slot]));
    }
    let energy = &k[C::ENERGY..C::ENERGY + depth as usize];
    for s in 1..depth as usize {
        let ratio = energy[s] as f64 / energy[s - 1] as f64;
        cases.row((ratio - 0.5).abs() < 1e-4, || {
            format!("energy at segment {} / at segment {s}  ->  0.5  {ratio:.6}", s + 1)
        });
    }
    let beyond: u64 = k[C::ENERGY + depth as usize..].iter().sum();
    cases.row(beyond == 0, || format!("energy beyond segment {depth}  ->  0  {beyond}"));
    let report = C::report(&stats);
    for line in [format!("reached an emitter  {paths}  (100.00 %)"), "mean path length    5.000 segments".to_string()] {
        let found = report.contains(&line);
        cases.row(found, || {
            format!(
                "a line of the report  ->  {line:?}  {}",
                if found { "found".to_string() } else { format!("{report:?}") }
            )
        });
    }
    cases.finish();
}

// ---- One-sided emitters ------------------------------------------------------------------------

/// A square emitter (radiance 1, reflecting `kd`) filling the camera's view at distance 1,
/// turned toward the camera or away from it; nothing else.
pub fn emitter_wall(facing_camera: bool, kd: f32) -> Scene {
    let s = 10.0;
    let (a, b, c, d) = (Vec3::new(-s, -s, 1.0), Vec3::new(s, -s, 1.0), Vec3::new(s, s, 1.0), Vec3::new(-s, s, 1.0));
    let mut quad = SceneTriangle::quad(a, b, c, d, 0);
    let toward_camera = quad[0].geometric_normal().z < 0.0;
    if toward_camera != facing_camera {
        for t in &mut quad {
            t.p.swap(1, 2);
        }
    }
    let material = Material { kd: Vec3::splat(kd), emission: Vec3::ONE, ..Material::default_grey() };
    Scene::in_memory(
        quad.to_vec(),
        vec![material],
        View::pinhole(Vec3::ZERO, Vec3::Z, Vec3::Y, 1.0),
        PointLight { position: Vec3::ZERO, intensity: Vec3::ZERO },
    )
}

/// An emitter shines from its front only (step 05's `emitted`): a camera looking at the front of
/// an emitter of radiance 1 sees exactly 1 in every pixel; looking at its back, exactly 0, at
/// `--ray-depth` 1 and 3 (the path bounces off the back, kd = 0.5, and leaves the scene).
/// 8 x 8 pixels of 4 samples. Deterministic.
///
/// Catches: emission counted on both sides of an emitter (the material's `Ke` added without
/// asking which side the path met), the background added when a bounce leaves the scene.
pub fn emitters_shine_from_their_front_only(radiance: Radiance) {
    let mut cases = Cases::new(
        "radiance",
        "an emitter of radiance 1 filling the view must show 1 from the front and 0 from the back, in every pixel",
        "side seen, --ray-depth  ->  expected every pixel  got (the pixel farthest from it)",
    );
    for facing in [true, false] {
        for depth in [1, 3] {
            let spec = RenderSpec::square(8).samples(4).depth(depth).seed(5);
            let (fb, _) = render(&emitter_wall(facing, 0.5), &spec, &PathTracer { radiance, settings: NO_ROULETTE });
            let expected = if facing { Vec3::ONE } else { Vec3::ZERO };
            let worst = fb
                .iter()
                .copied()
                .max_by(|a, b| (*a - expected).abs().max_element().total_cmp(&(*b - expected).abs().max_element()))
                .unwrap_or(Vec3::NAN);
            cases.row(super::close(worst, expected, 1e-6), || {
                format!(
                    "{}, {depth}  ->  {}  {}",
                    if facing { "front" } else { "back" },
                    super::show(expected),
                    super::show(worst)
                )
            });
        }
    }
    cases.finish();
}

// ---- Step 05's Cornell box ---------------------------------------------------------------------

/// The Cornell box render the agreement check compares: 32 x 32 pixels in 16 blocks of 8 x 8,
/// paths of up to 8 segments with roulette from 5; step 06 at 512 samples a pixel, step 05
/// (the reference, next-event estimation, rendered once a process) at 512 too, where a pixel's
/// variance is a fifth of step 06's.
pub const CORNELL_SIZE: u32 = 32;
pub const CORNELL_BLOCK: u32 = 8;
pub const CORNELL_SAMPLES: u32 = 512;
pub const KAJIYA_SAMPLES: u32 = 512;

fn cornell_area_light() -> Scene {
    load("cornell", "cornell.obj", Some("area-only.light"))
}

/// Step 05's render of the Cornell box, made once a process.
fn kajiya_cornell() -> &'static [Vec3] {
    static IMAGE: OnceLock<Vec<Vec3>> = OnceLock::new();
    IMAGE.get_or_init(|| {
        let spec = RenderSpec::square(CORNELL_SIZE).samples(KAJIYA_SAMPLES).depth(8).seed(31);
        render(&cornell_area_light(), &spec, &Kajiya { settings: KajiyaSettings::DEFAULT }).0
    })
}

/// Step 05 (next-event estimation) and step 06 (pure path tracing) estimate the same radiance
/// in the Cornell box lit by its area light alone (its surfaces are all Lambertian), with paths
/// of the same maximum length: the two images may differ by noise only. In each of the 16
/// blocks of 8 x 8 pixels, the 64 differences of the pixels' luminance are independent
/// estimates of 0, and so are the 1,024 of the whole image: one-sample t-tests, seventeen at
/// Bonferroni's share of [`check_level`] (the whole image and its blocks are not independent).
///
/// Catches: next-event estimation added to the pure path tracer (the direct light counted
/// twice), the background added for bounces that leave the box, a Lambertian bounce weighted
/// by anything but `kd`, light lost or made at a vertex. The smallest shift of the mean it
/// detects (half the time) is about 2 % over the whole image, and 4 % to 25 % in a block (the
/// dark blocks, lit by few paths, are the noisiest); the table says which.
pub fn agrees_with_step_05_on_the_cornell_box(radiance: Radiance) {
    let blocks = CORNELL_SIZE / CORNELL_BLOCK;
    let level = bonferroni(check_level(), (blocks * blocks) as usize + 1);
    let kajiya = kajiya_cornell();
    let spec = RenderSpec::square(CORNELL_SIZE).samples(CORNELL_SAMPLES).depth(8).seed(32);
    let (pure, _) = render(&cornell_area_light(), &spec, &PathTracer { radiance, settings: KajiyaSettings::DEFAULT });
    let mut cases = Cases::new(
        "radiance",
        format!(
            "the Cornell box (area light only) differs from step 05's render of it beyond noise (t-tests of the luminance differences at level {level:.2e} each, over blocks of {CORNELL_BLOCK} x {CORNELL_BLOCK} pixels and the whole image)"
        ),
        "pixels (blocks by row from the bottom, column)  ->  step 05's mean  step 06's mean (t, critical |t|; the shift of the mean it detects)",
    );
    let mut judge = |label: String, pixels: &mut dyn Iterator<Item = usize>| {
        let (mut a, mut b, mut differences) = (0.0, 0.0, Vec::new());
        for p in pixels {
            let (x, y) = (luminance(kajiya[p]) as f64, luminance(pure[p]) as f64);
            differences.push(y - x);
            a += x;
            b += y;
        }
        let n = differences.len() as f64;
        let s = Summary::of(differences);
        let t = s.mean / s.se();
        let critical = t_quantile(n - 1.0, level);
        // the smallest shift of the mean the test would see half the time
        let detectable = critical * s.se() / (a / n);
        cases.row(t.abs() < critical, || {
            format!("{label}  ->  {:.4}  {:.4} (t = {t:.2}, {critical:.2}; {:.1} %)", a / n, b / n, 100.0 * detectable)
        });
    };
    judge("the whole image".into(), &mut (0..(CORNELL_SIZE * CORNELL_SIZE) as usize));
    for bi in 0..blocks {
        for bj in 0..blocks {
            let rows = bi * CORNELL_BLOCK..(bi + 1) * CORNELL_BLOCK;
            let mut pixels = rows.flat_map(|i| {
                (bj * CORNELL_BLOCK..(bj + 1) * CORNELL_BLOCK).map(move |j| (i * CORNELL_SIZE + j) as usize)
            });
            judge(format!("block ({bi}, {bj})"), &mut pixels);
        }
    }
    cases.finish();
}

// ---- The caustic -------------------------------------------------------------------------------

/// The light on the caustics scene's floor point under the glass sphere: 16 x 16 pixels, each
/// averaging 128 cosine-weighted paths from the point.
pub const CAUSTIC_SIZE: u32 = 16;
pub const CAUSTIC_PATHS: u32 = 128;

fn caustics_scene() -> Scene {
    load("caustics", "caustics.obj", None)
}

/// The scene without the triangles of material `name`.
fn without(mut scene: Scene, name: &str) -> Scene {
    let id = material_id(&scene, name);
    scene.triangles.retain(|t| t.material != id);
    scene
}

fn material_id(scene: &Scene, name: &str) -> u32 {
    scene
        .materials
        .iter()
        .position(|m| m.name == name)
        .unwrap_or_else(|| panic!("the test scene has no material {name}")) as u32
}

/// The centre of the triangles of material `name` (their vertices' mean).
fn centre_of(scene: &Scene, name: &str) -> Vec3 {
    let id = material_id(scene, name);
    let points: Vec<Vec3> = scene.triangles.iter().filter(|t| t.material == id).flat_map(|t| t.p).collect();
    points.iter().sum::<Vec3>() / points.len() as f32
}

/// Per pixel, the mean luminance of [`CAUSTIC_PATHS`] paths leaving `point` upward,
/// cosine-weighted (their mean is the point's irradiance over π).
fn light_at(radiance: Radiance, scene: &Scene, point: Vec3, seed: u64) -> Summary {
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let onb = Onb::from_normal(Vec3::Y);
        let mut sum = Vec3::ZERO;
        for _ in 0..CAUSTIC_PATHS {
            let dir = hemisphere_direction(&onb, sample_cosine_hemisphere(ctx));
            let ray = Ray::new(point + 0.01 * Vec3::Y, dir, RayKind::Secondary);
            sum += radiance(ctx, &ray, &KajiyaSettings::DEFAULT);
        }
        ctx.image().set(px.i, px.j, sum / CAUSTIC_PATHS as f32);
    };
    let (fb, _) = render(scene, &RenderSpec::square(CAUSTIC_SIZE).depth(8).seed(seed), &kernel);
    Summary::of(fb.iter().map(|&c| luminance(c) as f64))
}

/// Free caustics (slide 39): in `scenes/caustics/` a glass sphere focuses the area light onto
/// the floor under it, at the foot of the line from the light's centre through the sphere's
/// centre. From that point, paths into the hemisphere above (cosine-weighted, through the
/// `radiance` under test) bring back more light with the sphere than without it: Welch's
/// one-sided t-test over the 256 pixel estimates of each, at [`check_level`], and at least 1.5
/// times as much (the reference solution finds 2.5 times as much).
///
/// Catches: glass that only reflects or only refracts where it should do both, refracted rays
/// that start on the wrong side of the glass, the index of refraction ignored or inverted,
/// `illum` not consulted (the glass taken for a diffuse surface), a path that ends at the first
/// glass surface.
pub fn finds_the_caustic_under_the_glass_sphere(radiance: Radiance) {
    let scene = caustics_scene();
    let light = centre_of(&scene, "light");
    let sphere = centre_of(&scene, "glass");
    // the floor is y = 0: follow the line light -> sphere centre down to it
    let axis = sphere - light;
    let point = light + axis * (light.y / -axis.y);
    assert!(point.y.abs() < 1e-3, "the caustics scene's floor is not at y = 0");
    let with_glass = light_at(radiance, &scene, point, 41);
    let no_glass = light_at(radiance, &without(scene, "glass"), point, 42);
    // one-sided at check_level: the two-sided critical value at twice the level
    let (t, critical) = welch(&with_glass, &no_glass, 2.0 * check_level());
    let ratio = with_glass.mean / no_glass.mean;
    println!(
        "`radiance`: at the floor point {point} under the glass sphere, E/π with the sphere {:.4} ± {:.4}, without {:.4} ± {:.4}; ratio {ratio:.3}; Welch t = {t:.2}, one-sided critical {critical:.2}",
        with_glass.mean,
        with_glass.se(),
        no_glass.mean,
        no_glass.se()
    );
    assert!(
        t > critical && ratio > 1.5,
        "`radiance`: under the glass sphere of scenes/caustics, at the floor point {point}, the light must be at least 1.5 times that without the sphere, by Welch's one-sided t-test at level {:.2e} ({CAUSTIC_SIZE} x {CAUSTIC_SIZE} estimates of {CAUSTIC_PATHS} paths each)\n   expected: E/π with the sphere > 1.5 x without, t > {critical:.2}\n   got: with {:.4} ± {:.4}, without {:.4} ± {:.4}; ratio {ratio:.3}, t = {t:.2}",
        check_level(),
        with_glass.mean,
        with_glass.se(),
        no_glass.mean,
        no_glass.se()
    );
}
