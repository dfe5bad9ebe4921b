//! `trax tonemap`: tone map a linear EXR (a render's `PREFIX.exr`) into a PNG, without
//! rendering again; with `--before`, also the plain clamped PNG of the same data, for the
//! lecture's "before and after" figure pair (slides 40-41).

use std::path::PathBuf;

use clap::Args;
use step06_pure_path_tracing::tonemap::{self, ToneMap, ToneMapKind};
use trax_sim::output;

#[derive(Args, Debug, Clone)]
pub struct ToneMapArgs {
    /// A linear OpenEXR image, such as the PREFIX.exr `trax render` writes
    pub input: PathBuf,
    /// The PNG to write
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
    /// The operator: clamp, exposure, reinhard or filmic
    #[arg(long, default_value = "reinhard", value_name = "OPERATOR")]
    pub tonemap: String,
    /// Exposure (a multiplier) [default: automatic, the log-average luminance to 0.18]
    #[arg(long, value_name = "X")]
    pub exposure: Option<f32>,
    /// Reinhard's white point [default: the brightest exposed pixel]
    #[arg(long, value_name = "L")]
    pub white: Option<f32>,
    /// Also write the same data clamped, without tone mapping, to this PNG
    #[arg(long, value_name = "FILE")]
    pub before: Option<PathBuf>,
}

/// Reads, tone maps and writes; returns the operator used, for the report.
pub fn tonemap_exr(args: &ToneMapArgs) -> Result<ToneMap, String> {
    let kind = crate::render::parse_tonemap(&args.tonemap)?;
    crate::render::check_tonemap_numbers(args.exposure, args.white)?;
    let (w, h, pixels) = output::read_exr(&args.input)?;
    let op = tonemap::resolve(kind, &pixels, args.exposure, args.white);
    let write = |op: &ToneMap, path: &PathBuf| {
        output::write_png_pixels(w, h, &op.apply_image(&pixels), path)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    if let Some(before) = &args.before {
        write(&tonemap::resolve(ToneMapKind::Clamp, &pixels, None, None), before)?;
    }
    write(&op, &args.output)?;
    Ok(op)
}
