//! Kind `convergence`: error against samples, log-log, with the `c / √N` fitted to it.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use trax_sim::prelude::*;

use super::{
    BLUE, GREEN, Look, MARGIN, ORANGE, PLOTS_TOP, RED, chart, legend, mesh, plotted, sample_counts, thousands,
};
use crate::course::figures::shoot::{Shot, kernel, reference, reference_scene, relative_rmse, render, rmse};
use crate::course::figures::{Canvas, Context, Figure};
use crate::kernels::PathOptions;

/// How the chart is set up.
const LOOK: Look = Look {
    margin: 8,
    x_labels: 44,
    y_labels: 70,
    desc_size: 14.0,
    fine: RGBColor(242, 242, 242),
    bold: RGBColor(225, 225, 225),
};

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
    plotted(figure, width, notes_y, &lines, |root| {
        let area = root.clone().shrink((MARGIN, PLOTS_TOP), (width - 2 * MARGIN as u32, plot_h as u32));
        let mut chart = chart(&area, &LOOK, None, (n_lo..n_hi).log_scale(), (e_lo..e_hi).log_scale())?;
        mesh(&mut chart, &LOOK)
            .x_desc("samples a pixel, N")
            .y_desc("relative RMS error")
            .x_label_formatter(&|v| format!("{v}"))
            .y_label_formatter(&|v| format!("{v}"))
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
        legend(&mut chart)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
