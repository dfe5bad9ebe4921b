//! Figures that are plots: warps and bases drawn, error against samples, energy by path length,
//! and the timing model's figures.
//!
//! Every number a plot prints is measured in the run that draws it: the bases and directions
//! are the steps' own functions evaluated on seeded input, the errors are renders compared with
//! the steps' reference images, the cycles come from the timing model. Nothing here iterates a
//! hash map or reads a clock, and the renders are seeded, so a figure is the same bytes on every
//! run and at any thread count.
//!
//! A file a family, holding what it draws: `onb.rs` (bases), `directions.rs` (hemisphere
//! samplers), `convergence.rs` (error against samples), `energy.rs` (energy by path length),
//! `timing.rs` (the timing model's figures, and the bar charts they are drawn as). This file
//! holds what they share: the looks, a figure's canvas with its title and notes
//! ([`plotted`]), a chart's set-up ([`chart`], [`mesh`], [`legend`]) and the numbers they
//! print.

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::canvas::FONT;
use super::{Canvas, Context, Figure};

mod convergence;
mod directions;
mod energy;
mod onb;
mod timing;

pub use convergence::convergence;
pub use directions::directions;
pub use energy::energy;
pub use onb::onb;
pub use timing::{timing_ao, timing_spp, timing_steps};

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
/// A chart's caption, over it.
const CAPTION_SIZE: f64 = 15.0;
/// A chart's tick labels.
const LABEL_SIZE: f64 = 12.0;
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

// ---- A figure's canvas ---------------------------------------------------------------------------

/// A figure's canvas, `width` wide: the figure's caption as its title at the top left, what
/// `body` draws (the charts, from [`PLOTS_TOP`] down to `notes_y`), then `lines` of notes at
/// `notes_y`, one under the other, and the margin.
fn plotted(
    figure: &Figure,
    width: u32,
    notes_y: i32,
    lines: &[String],
    body: impl FnOnce(&Area<'_>) -> Drawn,
) -> Result<Canvas, String> {
    let mut canvas = Canvas::new(width, (notes_y + lines.len() as i32 * NOTE_LINE + MARGIN) as u32);
    canvas.draw(|root| {
        root.draw_text(&figure.caption, &font(TITLE_SIZE), (MARGIN, MARGIN))?;
        body(root)?;
        for (k, line) in lines.iter().enumerate() {
            root.draw_text(line, &font(NOTE_SIZE), (MARGIN, notes_y + k as i32 * NOTE_LINE))?;
        }
        Ok(())
    })?;
    Ok(canvas)
}

// ---- A chart's set-up ----------------------------------------------------------------------------

/// A chart of `X` against `Y` (their coordinates) on a plot's area.
type Chart<'a, 'b, X, Y> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>;

/// How a family's charts are set up: the margin around a chart, the room under it for the x
/// axis's tick labels and left of it for the y axis's, the size of the axes' descriptions, and
/// the colours of the grid's fine and bold lines.
struct Look {
    margin: i32,
    x_labels: i32,
    y_labels: i32,
    desc_size: f64,
    fine: RGBColor,
    bold: RGBColor,
}

/// A chart of `x` against `y` on `area`, set up as `look` says, `caption` (if any) over it.
fn chart<'a, 'b, X: AsRangedCoord, Y: AsRangedCoord>(
    area: &'a Area<'b>,
    look: &Look,
    caption: Option<&str>,
    x: X,
    y: Y,
) -> Result<Chart<'a, 'b, X::CoordDescType, Y::CoordDescType>, Box<dyn std::error::Error>> {
    let mut builder = ChartBuilder::on(area);
    if let Some(caption) = caption {
        builder.caption(caption, font(CAPTION_SIZE));
    }
    let chart = builder
        .margin(look.margin)
        .x_label_area_size(look.x_labels)
        .y_label_area_size(look.y_labels)
        .build_cartesian_2d(x, y)?;
    Ok(chart)
}

/// `chart`'s grid and axes styled as `look` says, their tick labels in [`LABEL_SIZE`]: what is
/// left to the caller is to describe the axes, choose the ticks and draw.
fn mesh<'a, 'b, 'c, X, Y, XT, YT>(
    chart: &'c mut Chart<'a, 'b, X, Y>,
    look: &Look,
) -> MeshStyle<'a, 'c, X, Y, BitMapBackend<'b>>
where
    X: Ranged<ValueType = XT> + ValueFormatter<XT>,
    Y: Ranged<ValueType = YT> + ValueFormatter<YT>,
{
    let mut mesh = chart.configure_mesh();
    mesh.label_style(font(LABEL_SIZE))
        .axis_desc_style(font(look.desc_size))
        .light_line_style(look.fine)
        .bold_line_style(look.bold);
    mesh
}

/// `chart`'s legend: its series' labels at the upper right, on white that lets the grid show
/// through.
fn legend<'a, 'b: 'a, X: Ranged, Y: Ranged>(chart: &mut Chart<'a, 'b, X, Y>) -> Drawn {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(font(14.0))
        .background_style(WHITE.mix(0.9))
        .border_style(FAINT)
        .draw()?;
    Ok(())
}

// ---- Numbers -------------------------------------------------------------------------------------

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

/// The sample counts a figure renders: its `samples`, in a quick run a sixteenth of each, in
/// increasing order, each once.
fn sample_counts(figure: &Figure, ctx: &Context) -> Vec<u32> {
    let mut counts: Vec<u32> = figure.samples.iter().map(|&n| ctx.samples(n)).collect();
    counts.sort_unstable();
    counts.dedup();
    counts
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
}
