//! The tone-mapping operators against their formulas, written out again here in f64, and the
//! properties the lecture relies on: monotone, bounded, white where they promise white, and
//! robust to the NaN and infinite radiance a renderer can produce.

use glam::Vec3;
use trax_tonemap::{
    DEFAULT_KEY, LOG_DELTA, MIN_WHITE, ToneMap, ToneMapKind, auto_exposure, log_average_luminance, luminance, resolve,
    srgb_encode,
};

/// The special inputs every operator is checked on.
const NAN: f32 = f32::NAN;
const INF: f32 = f32::INFINITY;

fn grey(v: f32) -> Vec3 {
    Vec3::splat(v)
}

fn assert_close(actual: f32, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (f64::from(actual) - expected).abs() <= tolerance,
        "{what}: got {actual}, expected {expected} (tolerance {tolerance})"
    );
}

fn assert_vec_close(actual: Vec3, expected: [f64; 3], tolerance: f64, what: &str) {
    for k in 0..3 {
        assert_close(actual[k], expected[k], tolerance, &format!("{what}, channel {k}"));
    }
}

/// Hable's Uncharted 2 curve, from his published constants.
fn hable(x: f64) -> f64 {
    let (a, b, c, d, e, f) = (0.15, 0.50, 0.10, 0.20, 0.02, 0.30);
    ((x * (a * x + c * b) + d * e) / (x * (a * x + b) + d * f)) - e / f
}

/// The filmic operator on one exposed channel: bias 2, white point 11.2, clipped at 1.
fn filmic_reference(x: f64) -> f64 {
    (hable(2.0 * x) / hable(11.2)).min(1.0)
}

/// Reinhard's operator with a white point on a luminance.
fn reinhard_reference(l: f64, white: f64) -> f64 {
    l * (1.0 + l / (white * white)) / (1.0 + l)
}

// ---- Tables of inputs ---------------------------------------------------------------------------

/// Input, expected output, for each operator on a grey pixel `(v, v, v)`.
fn check_table(op: ToneMap, table: &[(f32, f64)]) {
    for &(input, expected) in table {
        let out = op.apply(grey(input));
        assert_vec_close(out, [expected; 3], 1e-6, &format!("{op:?} on grey {input}"));
    }
}

#[test]
fn clamp_table() {
    check_table(
        ToneMap::Clamp,
        &[
            (0.0, 0.0),
            (0.18, 0.18),
            (1.0, 1.0),
            (1e6, 1.0),
            (1e30, 1.0),
            (-1.0, 0.0),
            (NAN, 0.0),
            (INF, 1.0),
            (-INF, 0.0),
        ],
    );
}

#[test]
fn exposure_table() {
    check_table(
        ToneMap::Exposure { exposure: 2.0 },
        &[
            (0.0, 0.0),
            (0.18, 0.36),
            (0.25, 0.5),
            (0.5, 1.0),
            (1.0, 1.0),
            (1e6, 1.0),
            (1e30, 1.0),
            (-1.0, 0.0),
            (NAN, 0.0),
            (INF, 1.0),
            (-INF, 0.0),
        ],
    );
    check_table(ToneMap::Exposure { exposure: 0.5 }, &[(0.18, 0.09), (1.0, 0.5), (2.0, 1.0), (1e30, 1.0)]);
    // exposure 1e-30 brings 1e30 down to 1, without overflowing on the way
    check_table(ToneMap::Exposure { exposure: 1e-30 }, &[(1e30, 1.0), (1e29, 0.1), (1.0, 0.0)]);
}

#[test]
fn reinhard_table() {
    let white = 4.0;
    check_table(
        ToneMap::Reinhard { exposure: 1.0, white: 4.0 },
        &[
            (0.0, 0.0),
            // 0.18 (1 + 0.18 / 16) / 1.18 = 0.182025 / 1.18
            (0.18, 0.154_258_474_576),
            // 1 (1 + 1 / 16) / 2 = 1.0625 / 2
            (1.0, 0.531_25),
            (2.0, reinhard_reference(2.0, white)),
            (4.0, 1.0),
            (1e6, 1.0),
            (1e30, 1.0),
            (-1.0, 0.0),
            (NAN, 0.0),
            (INF, 1.0),
            (-INF, 0.0),
        ],
    );
    // the exposure comes first: 0.5 exposed by 2 is 1
    check_table(ToneMap::Reinhard { exposure: 2.0, white: 4.0 }, &[(0.5, 0.531_25), (2.0, 1.0)]);
    // white = inf leaves the plain L / (1 + L)
    check_table(
        ToneMap::Reinhard { exposure: 1.0, white: INF },
        &[(1.0, 0.5), (3.0, 0.75), (0.18, 0.18 / 1.18), (1e6, 1e6 / (1e6 + 1.0))],
    );
}

#[test]
fn filmic_table() {
    check_table(
        ToneMap::Filmic { exposure: 1.0 },
        &[
            (0.0, 0.0),
            // Hable: f(0.36) / f(11.2) = 0.093061 / 0.725129
            (0.18, 0.128_338),
            (0.18, filmic_reference(0.18)),
            // f(2) / f(11.2) = 0.357427 / 0.725129
            (1.0, 0.492_919),
            // 2 · 5.6 is the white point
            (5.6, 1.0),
            (1e6, 1.0),
            (1e30, 1.0),
            (-1.0, 0.0),
            (NAN, 0.0),
            (INF, 1.0),
            (-INF, 0.0),
        ],
    );
    check_table(ToneMap::Filmic { exposure: 0.5 }, &[(0.36, filmic_reference(0.18)), (11.2, 1.0)]);
}

#[test]
fn clamp_exposure_and_filmic_work_per_channel() {
    let c = Vec3::new(0.1, 0.6, 3.0);
    assert_vec_close(ToneMap::Clamp.apply(c), [0.1, 0.6, 1.0], 1e-6, "clamp");
    assert_vec_close(ToneMap::Exposure { exposure: 1.5 }.apply(c), [0.15, 0.9, 1.0], 1e-6, "exposure");
    let expected = [0.1, 0.6, 3.0].map(filmic_reference);
    assert_vec_close(ToneMap::Filmic { exposure: 1.0 }.apply(c), expected, 1e-6, "filmic");
    // one bad channel does not spoil the others
    let bad = Vec3::new(NAN, 0.5, -2.0);
    assert_vec_close(ToneMap::Exposure { exposure: 1.0 }.apply(bad), [0.0, 0.5, 0.0], 1e-6, "exposure, bad channels");
    assert_vec_close(ToneMap::Filmic { exposure: 1.0 }.apply(bad), [0.0, filmic_reference(0.5), 0.0], 1e-6, "filmic");
}

#[test]
fn reinhard_scales_the_colour_by_its_luminance() {
    let c = Vec3::new(0.8, 0.4, 0.1);
    let l = 0.2126 * 0.8 + 0.7152 * 0.4 + 0.0722 * 0.1; // 0.46802
    let scale = reinhard_reference(l, 2.0) / l;
    let out = ToneMap::Reinhard { exposure: 1.0, white: 2.0 }.apply(c);
    assert_vec_close(out, [0.8 * scale, 0.4 * scale, 0.1 * scale], 1e-6, "reinhard colour");
    // an infinite channel: the scale tends to 1 / white², the infinite channel is white
    let out = ToneMap::Reinhard { exposure: 1.0, white: 4.0 }.apply(Vec3::new(INF, 0.5, 0.0));
    assert_vec_close(out, [1.0, 0.5 / 16.0, 0.0], 1e-6, "reinhard with an infinite channel");
    // without a white point the scale tends to 0: the finite channels' share vanishes
    let out = ToneMap::Reinhard { exposure: 1.0, white: INF }.apply(Vec3::new(INF, 0.5, 0.0));
    assert_vec_close(out, [1.0, 0.0, 0.0], 1e-6, "plain reinhard with an infinite channel");
    // an infinite exposure: positive channels are white, black stays black
    for op in [
        ToneMap::Exposure { exposure: INF },
        ToneMap::Reinhard { exposure: INF, white: 4.0 },
        ToneMap::Filmic { exposure: INF },
    ] {
        assert_vec_close(op.apply(Vec3::new(0.5, 1e-20, 0.0)), [1.0, 1.0, 0.0], 0.0, &format!("{op:?}"));
    }
}

// ---- Properties ---------------------------------------------------------------------------------

/// `n` values from `lo` to `hi`, evenly spaced in the logarithm.
fn log_grid(lo: f32, hi: f32, n: usize) -> Vec<f32> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n).map(|k| (a + (b - a) * k as f32 / (n - 1) as f32).exp()).collect()
}

fn operators() -> Vec<ToneMap> {
    vec![
        ToneMap::Clamp,
        ToneMap::Exposure { exposure: 1.0 },
        ToneMap::Exposure { exposure: 37.0 },
        ToneMap::Reinhard { exposure: 1.0, white: 4.0 },
        ToneMap::Reinhard { exposure: 0.01, white: 1e3 },
        ToneMap::Reinhard { exposure: 1.0, white: INF },
        ToneMap::Filmic { exposure: 1.0 },
        ToneMap::Filmic { exposure: 100.0 },
    ]
}

#[test]
fn every_operator_is_monotone_in_luminance() {
    let colours = [Vec3::ONE, Vec3::new(0.8, 0.4, 0.1), Vec3::new(0.05, 0.2, 0.9)];
    for op in operators() {
        for colour in colours {
            let outputs: Vec<f32> =
                log_grid(1e-6, 1e8, 400).into_iter().map(|t| luminance(op.apply(colour * t))).collect();
            // in exact arithmetic never down; the f32 rounding of `colour * t` may cost an ulp
            for (k, pair) in outputs.windows(2).enumerate() {
                assert!(
                    pair[1] >= pair[0] - 1e-6,
                    "{op:?} on {colour}: step {k} goes down, {} to {}",
                    pair[0],
                    pair[1]
                );
            }
            // not flat: dark maps dark and bright maps bright
            assert!(outputs[0] < 1e-3, "{op:?}: 1e-6 {colour} maps to {}", outputs[0]);
            assert!(outputs[399] > 0.5, "{op:?}: 1e8 {colour} maps to {}", outputs[399]);
        }
    }
}

#[test]
fn reinhard_and_filmic_are_strictly_increasing_below_white() {
    let grid = log_grid(1e-4, 3.99, 300);
    for op in [ToneMap::Reinhard { exposure: 1.0, white: 4.0 }, ToneMap::Filmic { exposure: 0.5 }] {
        let outputs: Vec<f32> = grid.iter().map(|&t| op.apply(grey(t)).x).collect();
        for pair in outputs.windows(2) {
            assert!(pair[1] > pair[0], "{op:?} is flat between {} and {}", pair[0], pair[1]);
        }
    }
}

#[test]
fn reinhard_maps_white_to_one_and_less_below() {
    for white in [0.5f32, 1.0, 4.0, 11.2, 1000.0] {
        for exposure in [1.0f32, 0.25, 8.0] {
            let op = ToneMap::Reinhard { exposure, white };
            let at_white = op.apply(grey(white / exposure));
            assert_vec_close(at_white, [1.0; 3], 1e-6, &format!("{op:?} at its white point"));
            for fraction in [0.999f32, 0.9, 0.5, 0.1] {
                let below = op.apply(grey(fraction * white / exposure));
                assert!(below.x < 1.0, "{op:?}: {fraction} of white maps to {}", below.x);
            }
        }
    }
}

#[test]
fn reinhard_keeps_the_hue() {
    let colour = Vec3::new(0.8, 0.4, 0.1);
    let op = ToneMap::Reinhard { exposure: 1.0, white: 100.0 };
    for t in log_grid(1e-3, 2.0, 50) {
        let out = op.apply(colour * t);
        assert!(out.max_element() < 1.0, "nothing clips in this range");
        assert!((out.x / out.y - 2.0).abs() < 1e-5, "red / green at {t}: {}", out.x / out.y);
        assert!((out.y / out.z - 4.0).abs() < 1e-5, "green / blue at {t}: {}", out.y / out.z);
    }
    // filmic, per channel, does not: bright colours bleach
    let out = ToneMap::Filmic { exposure: 1.0 }.apply(colour * 4.0);
    assert!(out.x / out.y < 1.5, "filmic red / green {}", out.x / out.y);
}

#[test]
fn filmic_stays_in_the_unit_interval() {
    let op = ToneMap::Filmic { exposure: 1.0 };
    for t in log_grid(1e-8, 1e30, 500) {
        for c in [grey(t), Vec3::new(t, 0.5 * t, 0.01 * t)] {
            let out = op.apply(c);
            assert!(out.min_element() >= 0.0 && out.max_element() <= 1.0, "{c} maps to {out}");
        }
    }
    // the raw curve climbs above 1 past the white point: the operator clips it
    assert!(hable(1e6) / hable(11.2) > 1.28);
}

#[test]
fn no_input_makes_nan_or_leaves_the_unit_interval() {
    let specials = [0.0, 0.18, 1.0, 1e6, 1e30, f32::MAX, -1.0, NAN, INF, -INF];
    let mut ops = operators();
    // and operators with parameters out of their range
    for e in [0.0, -1.0, NAN, INF] {
        ops.extend([ToneMap::Exposure { exposure: e }, ToneMap::Filmic { exposure: e }]);
        ops.push(ToneMap::Reinhard { exposure: e, white: 2.0 });
    }
    for w in [0.0, -1.0, NAN, 1e-30] {
        ops.push(ToneMap::Reinhard { exposure: 1.0, white: w });
    }
    for op in ops {
        for r in specials {
            for g in specials {
                for b in specials {
                    let out = op.apply(Vec3::new(r, g, b));
                    for (k, input) in [r, g, b].into_iter().enumerate() {
                        let v = out[k];
                        assert!((0.0..=1.0).contains(&v), "{op:?} on ({r}, {g}, {b}): {out}");
                        if input == INF {
                            assert_eq!(v, 1.0, "{op:?}: +inf must be white");
                        }
                        if input.is_nan() || input <= 0.0 {
                            assert_eq!(v, 0.0, "{op:?} on ({r}, {g}, {b}): channel {k} should be black");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn apply_image_applies_to_every_pixel() {
    let pixels = [grey(0.5), Vec3::new(2.0, 0.1, NAN), grey(1e9)];
    for op in operators() {
        let out = op.apply_image(&pixels);
        assert_eq!(out.len(), 3);
        for (o, p) in out.iter().zip(pixels) {
            assert_eq!(*o, op.apply(p));
        }
    }
    assert!(ToneMap::Clamp.apply_image(&[]).is_empty());
}

// ---- The sRGB curve -----------------------------------------------------------------------------

#[test]
fn srgb_curve() {
    assert_eq!(srgb_encode(0.0), 0.0);
    // linear part: 12.92 x
    assert_close(srgb_encode(0.001), 0.01292, 1e-7, "linear part");
    assert_close(srgb_encode(0.002), 0.02584, 1e-7, "linear part");
    // 1.055 x^(1/2.4) - 0.055 above the knee
    assert_close(srgb_encode(1.0), 1.0, 1e-6, "1");
    assert_close(srgb_encode(0.5), 0.735_357, 1e-5, "0.5");
    assert_close(srgb_encode(0.18), 0.461_356, 1e-5, "middle grey");
    // continuous at the knee 0.0031308, where both pieces give 0.0404499
    let knee = 0.003_130_8f32;
    assert_close(srgb_encode(knee), 0.040_449_936, 1e-7, "at the knee");
    assert_close(srgb_encode(knee * (1.0 + 1e-5)), 0.040_449_936, 2e-6, "just above the knee");
    // increasing throughout
    let grid = log_grid(1e-6, 1.0, 300);
    for pair in grid.windows(2) {
        assert!(srgb_encode(pair[1]) > srgb_encode(pair[0]), "sRGB not increasing at {}", pair[0]);
    }
}

// ---- Image statistics ---------------------------------------------------------------------------

#[test]
fn luminance_weights() {
    assert_close(luminance(Vec3::X), 0.2126, 1e-7, "red");
    assert_close(luminance(Vec3::Y), 0.7152, 1e-7, "green");
    assert_close(luminance(Vec3::Z), 0.0722, 1e-7, "blue");
    assert_close(luminance(grey(0.3)), 0.3, 1e-7, "grey");
}

#[test]
fn log_average_of_a_constant_image_is_the_constant() {
    let delta = f64::from(LOG_DELTA);
    for c in [0.01f32, 0.5, 3.0, 1000.0] {
        let image = vec![grey(c); 1000];
        let average = log_average_luminance(&image);
        // exp(ln(δ + c)) = δ + c: the constant, within δ
        assert_close(average, f64::from(c) + delta, 1e-6 * f64::from(c), &format!("constant {c}"));
    }
    // a coloured constant image: its luminance, 0.2126 · 0.9 + 0.7152 · 0.3 + 0.0722 · 0.1
    let average = log_average_luminance(&vec![Vec3::new(0.9, 0.3, 0.1); 64]);
    assert_close(average, 0.413_12 + delta, 1e-6, "coloured constant");
    // black: δ
    assert_close(log_average_luminance(&[Vec3::ZERO; 10]), delta, 1e-9, "black");
}

#[test]
fn log_average_of_two_values_is_their_geometric_mean() {
    let delta = f64::from(LOG_DELTA);
    let (a, b) = (0.02f32, 2.0f32);
    let mut image = vec![grey(a); 500];
    image.extend(vec![grey(b); 500]);
    let expected = ((f64::from(a) + delta) * (f64::from(b) + delta)).sqrt();
    let average = log_average_luminance(&image);
    assert_close(average, expected, 1e-6, "geometric mean");
    // √(0.02 · 2) = 0.2, far from the arithmetic mean 1.01
    assert_close(average, 0.2, 1e-3, "geometric mean");
    // a quarter a, three quarters b: a^(1/4) b^(3/4)
    let mut image = vec![grey(a); 250];
    image.extend(vec![grey(b); 750]);
    let expected = (f64::from(a) + delta).powf(0.25) * (f64::from(b) + delta).powf(0.75);
    assert_close(log_average_luminance(&image), expected, 1e-6, "weighted geometric mean");
}

#[test]
fn log_average_skips_unusable_pixels() {
    let delta = f64::from(LOG_DELTA);
    let mut image = vec![grey(0.5); 100];
    image.extend([grey(NAN), grey(INF), grey(-1.0), Vec3::new(0.5, -0.1, 0.5), Vec3::new(0.5, NAN, 0.5)]);
    image.extend([Vec3::new(INF, 0.0, 0.0), grey(-INF)]);
    assert_close(log_average_luminance(&image), 0.5 + delta, 1e-6, "skipped pixels");
    assert_eq!(log_average_luminance(&[]), 0.0);
    assert_eq!(log_average_luminance(&[grey(NAN), grey(INF), grey(-1.0)]), 0.0);
    // a huge but finite pixel counts, and does not overflow the sum
    let image = [grey(1e30), grey(1e-30)];
    let expected = ((1e30f64 + delta) * (1e-30 + delta)).sqrt();
    assert_close(log_average_luminance(&image), expected, expected * 1e-5, "huge pixel");
}

#[test]
fn auto_exposure_maps_a_constant_image_to_middle_grey() {
    for c in [0.003f32, 0.5, 3.0, 250.0] {
        let image = vec![grey(c); 100];
        let exposure = auto_exposure(&image, DEFAULT_KEY);
        // key / (c + δ): c maps to 0.18 · c / (c + δ)
        assert_close(exposure * c, 0.18 * f64::from(c) / (f64::from(c) + 1e-4), 1e-5, &format!("constant {c}"));
        let out = ToneMap::Exposure { exposure }.apply(grey(c));
        assert_close(out.x, 0.18, 0.18 * 1e-4 / f64::from(c) + 1e-5, &format!("constant {c} through the operator"));
        // a brighter key, a brighter image
        assert_close(auto_exposure(&image, 0.36), 2.0 * f64::from(exposure), 1e-5 * f64::from(exposure), "key 0.36");
    }
    assert_eq!(auto_exposure(&[], DEFAULT_KEY), 1.0);
    assert_eq!(auto_exposure(&[grey(NAN)], DEFAULT_KEY), 1.0);
}

// ---- Resolving the command line's choice --------------------------------------------------------

#[test]
fn kinds_parse_and_name() {
    let names: Vec<&str> = ToneMapKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(names, ["clamp", "exposure", "reinhard", "filmic"]);
    for kind in ToneMapKind::ALL {
        assert_eq!(ToneMapKind::parse(kind.name()), Some(kind));
    }
    assert_eq!(ToneMapKind::parse("Reinhard"), Some(ToneMapKind::Reinhard));
    assert_eq!(ToneMapKind::parse("aces"), None);
    assert_eq!(ToneMapKind::parse(""), None);
    assert_eq!(ToneMap::Clamp.name(), "clamp");
    assert_eq!(ToneMap::Exposure { exposure: 1.0 }.name(), "exposure");
    assert_eq!(ToneMap::Reinhard { exposure: 1.0, white: 1.0 }.name(), "reinhard");
    assert_eq!(ToneMap::Filmic { exposure: 1.0 }.name(), "filmic");
}

#[test]
fn resolve_fills_in_exposure_and_white() {
    let mut image = vec![grey(0.01), Vec3::new(0.1, 0.2, 0.05), grey(4.0), Vec3::new(0.3, 0.1, 0.2)];
    image.extend([grey(NAN), grey(INF), grey(-1e30)]);
    let usable = &image[..4];
    let auto = auto_exposure(&image, DEFAULT_KEY);
    assert_close(auto, f64::from(auto_exposure(usable, DEFAULT_KEY)), 0.0, "bad pixels play no part");

    assert_eq!(resolve(ToneMapKind::Clamp, &image, None, None), ToneMap::Clamp);
    assert_eq!(resolve(ToneMapKind::Clamp, &image, Some(3.0), Some(2.0)), ToneMap::Clamp);
    assert_eq!(resolve(ToneMapKind::Exposure, &image, None, None), ToneMap::Exposure { exposure: auto });
    assert_eq!(resolve(ToneMapKind::Exposure, &image, Some(3.0), None), ToneMap::Exposure { exposure: 3.0 });
    assert_eq!(resolve(ToneMapKind::Filmic, &image, None, None), ToneMap::Filmic { exposure: auto });
    assert_eq!(resolve(ToneMapKind::Filmic, &image, Some(0.5), Some(9.0)), ToneMap::Filmic { exposure: 0.5 });
    assert_eq!(
        resolve(ToneMapKind::Reinhard, &image, Some(2.0), Some(7.0)),
        ToneMap::Reinhard { exposure: 2.0, white: 7.0 }
    );

    // white: the brightest exposed luminance, 2 · 4
    let op = resolve(ToneMapKind::Reinhard, &image, Some(2.0), None);
    let ToneMap::Reinhard { exposure, white } = op else { panic!("{op:?}") };
    assert_eq!(exposure, 2.0);
    assert_close(white, 8.0, 1e-5, "white");
    // so the brightest pixel has luminance 1, the others less
    assert_close(luminance(op.apply(image[2])), 1.0, 1e-5, "brightest pixel");
    assert!(luminance(op.apply(image[3])) < 0.5);

    // with auto exposure too
    let ToneMap::Reinhard { exposure, white } = resolve(ToneMapKind::Reinhard, &image, None, None) else { panic!() };
    assert_eq!(exposure, auto);
    assert_close(white, f64::from(auto) * 4.0, 1e-4 * f64::from(white), "white under auto exposure");

    // a black or empty image still gets a white point
    for pixels in [&[][..], &[Vec3::ZERO; 4][..]] {
        let ToneMap::Reinhard { white, .. } = resolve(ToneMapKind::Reinhard, pixels, None, None) else { panic!() };
        assert_eq!(white, MIN_WHITE);
    }
    // a huge pixel does not make the white point infinite
    let ToneMap::Reinhard { white, .. } = resolve(ToneMapKind::Reinhard, &[grey(3e38)], Some(1e10), None) else {
        panic!()
    };
    assert_eq!(white, f32::MAX);
}
