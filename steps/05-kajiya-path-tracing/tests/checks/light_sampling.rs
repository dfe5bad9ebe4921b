//! The pieces of the direct light estimate and of path termination, one at a time: the uniform
//! point on a triangle, its pdf, one-sided emission, the choice of a light, the choice of an
//! emitter by area, and the termination rules.

use glam::Vec3;
use step05_kajiya_path_tracing::{KajiyaSettings, LightChoice, Termination};
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::{Grid, chi_square_test};

use super::{level, render};

const SEED: u64 = 0x5EED_0005;

/// A uniform source that counts its draws: what `termination` is given.
pub struct Draws {
    rng: TraxRng,
    pub count: u32,
}

impl Draws {
    pub fn new(stream: u64) -> Draws {
        Draws { rng: TraxRng::for_pixel(SEED, stream), count: 0 }
    }
}

impl Uniform for Draws {
    fn uniform(&mut self) -> f32 {
        self.count += 1;
        self.rng.next_f32()
    }
}

/// `sample_triangle`'s points are uniform on the reference triangle `b1, b2 >= 0,
/// b1 + b2 <= 1`: a million points binned in a 20 x 20 grid of the unit square, Pearson's
/// chi-square at [`level`]. The triangle covers the cells with `i + j <= 18` whole, cuts those
/// with `i + j = 19` exactly in half along their diagonal and misses the rest; its density is 2,
/// so a whole cell expects `N · 2 / 400` points. Catches: the square root left out (points
/// crowd at `p0`), both weights from the same number, points outside the triangle.
pub fn sample_triangle_is_uniform(sample_triangle: fn(f32, f32) -> (f32, f32)) {
    const N: usize = 1_000_000;
    const K: usize = 20;
    let mut rng = TraxRng::for_pixel(SEED, 0);
    let mut points = Vec::with_capacity(N);
    for _ in 0..N {
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        let weights = sample_triangle(u1, u2);
        let (w1, w2) = weights;
        assert!(
            w1 >= 0.0 && w2 >= 0.0 && w1 + w2 <= 1.0,
            "sample_triangle({u1}, {u2}): expected weights b1, b2 >= 0 with b1 + b2 <= 1, got {weights:?}"
        );
        points.push((w1 as f64, w2 as f64));
    }
    let grid = Grid::unit_square(K);
    let whole = N as f64 * 2.0 / (K * K) as f64;
    let expected: Vec<f64> = (0..K * K)
        .map(|c| match (c / K + c % K).cmp(&(K - 1)) {
            std::cmp::Ordering::Less => whole,
            std::cmp::Ordering::Equal => whole / 2.0,
            std::cmp::Ordering::Greater => 0.0,
        })
        .collect();
    let r = grid.test(&grid.histogram(points), &expected, level());
    println!("sample_triangle, {N} points: {r}");
    assert!(
        r.passed(),
        "sample_triangle on {N} pairs of uniform numbers: expected uniform points (b1, b2) on the triangle (u = b1, v = b2), got: {r}"
    );
}

/// The area of a triangle from the lengths of its sides (Heron's formula, in f64): an answer
/// that shares no step with the cross product.
fn heron_area(p0: Vec3, p1: Vec3, p2: Vec3) -> f64 {
    let (a, b, c) = (p0.distance(p1) as f64, p1.distance(p2) as f64, p2.distance(p0) as f64);
    let s = (a + b + c) / 2.0;
    (s * (s - a) * (s - b) * (s - c)).sqrt()
}

/// `triangle_pdf` is one over the area, in any plane and for either winding (the tilted
/// triangle's area from Heron's formula). Catches: the area returned instead of its inverse, a
/// pdf of the unit triangle (2) whatever the triangle.
pub fn triangle_pdf_is_one_over_the_area(triangle_pdf: fn(Vec3, Vec3, Vec3) -> f32) {
    let tilted = [Vec3::new(-0.5, 1.0, -0.3), Vec3::new(0.1, 0.9, 0.9), Vec3::new(0.8, 1.2, 0.1)];
    let cases = [
        (Vec3::new(1.0, 1.0, 1.0), Vec3::new(3.0, 1.0, 1.0), Vec3::new(1.0, 1.0, 4.0), 1.0 / 3.0),
        (Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 2.0), 1.0 / 2f32.sqrt()),
        (Vec3::ZERO, Vec3::new(0.0, 2.0, 2.0), Vec3::new(1.0, 0.0, 0.0), 1.0 / 2f32.sqrt()),
        (tilted[0], tilted[1], tilted[2], (1.0 / heron_area(tilted[0], tilted[1], tilted[2])) as f32),
    ];
    for (p0, p1, p2, expected) in cases {
        let got = triangle_pdf(p0, p1, p2);
        assert!(
            (got - expected).abs() <= 1e-5 * expected,
            "triangle_pdf({p0}, {p1}, {p2}): expected 1 / area = {expected}, got {got}"
        );
    }
}

/// `emitted` gives `ke` to a ray that meets the light's front (against its normal) and black
/// to one that meets its back or grazes it. Catches: two-sided emission, the sign of the test
/// turned around.
pub fn emitted_is_one_sided(emitted: fn(Vec3, Vec3, Vec3) -> Vec3) {
    let (ke, n) = (Vec3::new(17.0, 12.0, 4.0), Vec3::NEG_Y);
    for (dir, expected, side) in [
        (Vec3::new(0.1, 1.0, 0.2).normalize(), ke, "a ray going up meets the front of a light facing down"),
        (Vec3::new(0.1, -1.0, 0.2).normalize(), Vec3::ZERO, "a ray going down meets the back of a light facing down"),
        (Vec3::X, Vec3::ZERO, "a ray grazing the light"),
    ] {
        let got = emitted(ke, n, dir);
        assert_eq!(got, expected, "emitted({ke}, {n}, {dir}) ({side}): expected {expected}, got {got}");
    }
}

/// `choose_light` takes the only kind of light there is with probability 1, nothing when there
/// is none, and with both kinds chooses each as often as the probability it reports (over an
/// even grid of 1,000 values of `u`, exactly), the two probabilities adding up to 1; the lesson
/// asks for 1/2 each, and any split in (0, 1) that the choice reports honestly is accepted.
/// Catches: a probability reported that is not the one the choice was made with, a kind never
/// chosen when both exist.
pub fn choose_light_reports_its_probability(choose_light: fn(bool, bool, f32) -> LightChoice) {
    let got = choose_light(false, false, 0.3);
    assert_eq!(got, LightChoice::Nothing, "choose_light(false, false, 0.3): expected Nothing, got {got:?}");
    for u in [0.0, 0.49, 0.5, 0.99] {
        let got = choose_light(true, false, u);
        let expected = LightChoice::Point { probability: 1.0 };
        assert_eq!(got, expected, "choose_light(true, false, {u}): expected {expected:?}, got {got:?}");
        let got = choose_light(false, true, u);
        let expected = LightChoice::Area { probability: 1.0 };
        assert_eq!(got, expected, "choose_light(false, true, {u}): expected {expected:?}, got {got:?}");
    }
    let n = 1000;
    let (mut points, mut point_p, mut area_p) = (0, None::<f32>, None::<f32>);
    for k in 0..n {
        let u = (k as f32 + 0.5) / n as f32;
        let same = |seen: &mut Option<f32>, p: f32| {
            let first = *seen.get_or_insert(p);
            assert_eq!(
                first, p,
                "choose_light(true, true, u): one kind chosen with two probabilities, {first} and {p}"
            );
        };
        match choose_light(true, true, u) {
            LightChoice::Point { probability } => {
                same(&mut point_p, probability);
                points += 1;
            }
            LightChoice::Area { probability } => same(&mut area_p, probability),
            LightChoice::Nothing => panic!("choose_light(true, true, {u}): expected a light, got Nothing"),
        }
    }
    let (Some(p), Some(a)) = (point_p, area_p) else {
        panic!(
            "choose_light(true, true, u) over {n} values of u in (0, 1): expected both kinds chosen, got the point light {points} times"
        );
    };
    assert!(
        (p + a - 1.0).abs() < 1e-6,
        "choose_light(true, true, u): expected probabilities adding up to 1, got point {p} + area {a}"
    );
    let share = points as f32 / n as f32;
    assert!(
        (share - p).abs() <= 1.0 / n as f32,
        "choose_light(true, true, u) over an even grid of {n} values of u: the point light reported with probability {p}, expected it chosen for that share of u, got {share}"
    );
}

/// Three emissive right triangles of areas 1, 2 and 5 (legs 1 x 2, 2 x 2, 2 x 5) under a
/// ceiling that does not emit.
fn emitters_scene() -> Scene {
    let tri = |x: f32, a: f32, b: f32| {
        SceneTriangle::new([Vec3::new(x, 1.0, 0.0), Vec3::new(x + a, 1.0, 0.0), Vec3::new(x, 1.0, b)], 1)
    };
    let mut triangles = SceneTriangle::quad(
        Vec3::new(-10.0, 2.0, -10.0),
        Vec3::new(10.0, 2.0, -10.0),
        Vec3::new(10.0, 2.0, 10.0),
        Vec3::new(-10.0, 2.0, 10.0),
        0,
    )
    .to_vec();
    triangles.extend([tri(0.0, 1.0, 2.0), tri(3.0, 2.0, 2.0), tri(-6.0, 2.0, 5.0)]);
    let light = Material { kd: Vec3::ZERO, emission: Vec3::ONE, name: "light".into(), ..Material::default_grey() };
    Scene::in_memory(
        triangles,
        vec![Material::default_grey(), light],
        View::pinhole(Vec3::ZERO, Vec3::Y, Vec3::Z, 1.0),
        PointLight { position: Vec3::ZERO, intensity: Vec3::ZERO },
    )
}

/// The function under test for [`pick_emitter_picks_by_area`]: `pick_emitter(ctx, list, count, u)`.
pub type PickEmitter = fn(&mut ThreadContext, i32, i32, f32) -> i32;

/// `pick_emitter` picks the triangles of areas 1, 2 and 5 in proportion to their area: every
/// pixel of 64 x 64 picks 64 times (262,144 picks), the chosen triangle read back by its area
/// (so the check does not depend on the list's order), Pearson's chi-square at [`level`]; and
/// `u = 0` takes the first entry, the largest `u` below 1 the last. Catches: `u` not scaled by
/// the total area, a search that stops one entry early or late, an index out of the list,
/// triangles picked uniformly.
pub fn pick_emitter_picks_by_area(pick_emitter: PickEmitter) {
    const PICKS: u32 = 64;
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| {
        let (list, entries) = ctx.emitters();
        let mut counts = Vec3::ZERO;
        for _ in 0..PICKS {
            let u = ctx.uniform();
            let k = pick_emitter(ctx, list, entries, u);
            assert!(
                (0..entries).contains(&k),
                "pick_emitter(list, {entries}, {u}): expected an index in 0..{entries}, got {k}"
            );
            // the picked triangle's record, and its area from its vertices
            let record = ctx.loadi(list + 2 * k, 0);
            let vertex = |ctx: &mut ThreadContext, v: i32| ctx.load_vec3(record, 3 * v);
            let (a, b, c) = (vertex(ctx, 0), vertex(ctx, 1), vertex(ctx, 2));
            let area = heron_area(a, b, c);
            match area.round() as u32 {
                1 => counts.x += 1.0,
                2 => counts.y += 1.0,
                5 => counts.z += 1.0,
                _ => panic!("pick_emitter(list, {entries}, {u}) gave entry {k}: an emitter of area {area}"),
            }
        }
        ctx.image().set(px.i, px.j, counts);
    };
    let (fb, _) = render(&emitters_scene(), 64, 1, 1, SEED, &kernel);
    let total: Vec3 = fb.iter().sum();
    let n = total.element_sum() as f64;
    let observed = [total.x as f64, total.y as f64, total.z as f64];
    let expected = [n / 8.0, 2.0 * n / 8.0, 5.0 * n / 8.0];
    let r = chi_square_test(&observed, &expected, level());
    println!("pick_emitter: emitters of areas 1, 2, 5 picked {observed:?} times: {r}");
    assert!(
        r.passed(),
        "pick_emitter over 3 emitters of areas 1, 2, 5, {n} uniform u: expected {expected:?} picks, got {observed:?}: {r}"
    );

    let ends = move |ctx: &mut ThreadContext, px: Pixel| {
        let (list, entries) = ctx.emitters();
        let first = pick_emitter(ctx, list, entries, 0.0);
        let last = pick_emitter(ctx, list, entries, 1.0f32.next_down());
        ctx.image().set(px.i, px.j, Vec3::new(first as f32, last as f32, 0.0));
    };
    let (fb, _) = render(&emitters_scene(), 1, 1, 1, 0, &ends);
    assert_eq!(
        (fb[0].x, fb[0].y),
        (0.0, 2.0),
        "pick_emitter over 3 emitters at u = 0 and u = {}: expected entries (0, 2), got {:?}",
        1.0f32.next_down(),
        (fb[0].x, fb[0].y)
    );
}

/// The function under test for [`termination_rules`], with the check's counting source:
/// `termination(settings, attenuation, segments, rng)`.
pub type TerminationFn<'a> = &'a dyn Fn(&KajiyaSettings, Vec3, u32, &mut Draws) -> Termination;

/// The termination rules: a black attenuation is absorbed; the minimum attenuation compares
/// the largest channel; no roulette (and no uniform number drawn) before `roulette_from`
/// segments or when the largest channel is 1 or more; from then on the path survives with
/// probability `q` = the largest channel (0.3 here), reporting `q` as its survival, one uniform
/// number a roulette. Over 200,000 roulettes the survivors are tested against the binomial
/// (chi-square on survived / ended at [`level`]). Catches: the roulette played too early, with
/// the survival and death swapped (probability `1 - q`), the survival not reported, a minimum
/// attenuation on the smallest channel.
pub fn termination_rules(termination: TerminationFn) {
    let mut rng = Draws::new(1);
    let plain = KajiyaSettings { min_attenuation: None, roulette_from: None, gi_rays: 1 };
    let min = KajiyaSettings { min_attenuation: Some(0.2), ..plain };
    let roulette = KajiyaSettings { roulette_from: Some(3), ..plain };
    let dim = Vec3::new(0.3, 0.1, 0.2);
    let cases = [
        (plain, Vec3::ZERO, 1, Termination::Absorbed, "a black attenuation"),
        (min, Vec3::new(0.1, 0.15, 0.05), 1, Termination::MinAttenuation, "every channel below the minimum"),
        (min, Vec3::new(0.1, 0.25, 0.0), 1, Termination::Continue { survival: 1.0 }, "a channel above the minimum"),
        (roulette, dim, 2, Termination::Continue { survival: 1.0 }, "before roulette_from segments"),
        (roulette, Vec3::new(1.2, 0.1, 0.1), 3, Termination::Continue { survival: 1.0 }, "a channel of 1 or more"),
    ];
    for (settings, attenuation, segments, expected, why) in cases {
        let got = termination(&settings, attenuation, segments, &mut rng);
        assert_eq!(
            got, expected,
            "termination({settings:?}, {attenuation}, {segments}) ({why}): expected {expected:?}, got {got:?}"
        );
    }
    assert_eq!(
        rng.count, 0,
        "termination: expected no uniform number drawn where no roulette is played, got {}",
        rng.count
    );

    const N: u32 = 100_000;
    let mut survived = 0u32;
    for segments in [3, 10] {
        for _ in 0..N {
            match termination(&roulette, dim, segments, &mut rng) {
                Termination::Continue { survival } => {
                    assert_eq!(
                        survival, 0.3,
                        "termination({roulette:?}, {dim}, {segments}): expected a survivor to report the survival probability 0.3, got {survival}"
                    );
                    survived += 1;
                }
                Termination::Roulette => {}
                other => {
                    panic!("termination({roulette:?}, {dim}, {segments}): expected Continue or Roulette, got {other:?}")
                }
            }
        }
    }
    let n = 2.0 * N as f64;
    let r = chi_square_test(&[survived as f64, n - survived as f64], &[0.3 * n, 0.7 * n], level());
    println!("termination with q = 0.3: {survived} of {n} survived: {r}");
    assert!(
        r.passed(),
        "termination({roulette:?}, {dim}, 3 and 10 segments), {n} times: expected about {} survivors (probability 0.3), got {survived}: {r}",
        0.3 * n
    );
    assert_eq!(
        rng.count,
        2 * N,
        "termination: expected one uniform number a roulette ({} roulettes), got {}",
        2 * N,
        rng.count
    );
}
