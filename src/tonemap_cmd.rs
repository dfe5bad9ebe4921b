//! Tone mapping on the command line: the flags `trax render` and `trax tonemap` share, and
//! `trax tonemap`, which tone maps a linear EXR (a render's `PREFIX.exr`) into a PNG without
//! rendering again; with `--before`, also the plain clamped PNG of the same data, for the
//! lecture's "before and after" figure pair (slides 40-41).

use std::path::PathBuf;

use clap::Args;
use glam::Vec3;
use step06_pure_path_tracing::tonemap::{self, ToneMap, ToneMapKind};
use trax_sim::output;

use crate::error::{Error, Result};

/// How a PNG is tone mapped.
#[derive(Args, Debug, Clone, Default, PartialEq)]
pub struct ToneMapFlags {
    /// Tone mapping of the PNG: clamp, exposure, reinhard or filmic [default for `render`:
    /// reinhard for pure path tracing, clamp for the other kernels; for `tonemap`: reinhard].
    /// The EXR is always the linear image
    #[arg(long, value_name = "OPERATOR")]
    pub tonemap: Option<String>,
    /// Exposure (a multiplier) before tone mapping [default: automatic, mapping the image's
    /// log-average luminance to 0.18]; not used by clamp
    #[arg(long, value_name = "X")]
    pub exposure: Option<f32>,
    /// Reinhard's white point: the exposed luminance that maps to white [default: the image's
    /// brightest pixel]
    #[arg(long, value_name = "L")]
    pub white: Option<f32>,
}

impl ToneMapFlags {
    /// The operator asked for (`default` if none), after checking every flag: the error names
    /// the flag at fault.
    pub fn kind(&self, default: ToneMapKind) -> Result<ToneMapKind> {
        if let Some(x) = self.exposure
            && !(x.is_finite() && x > 0.0)
        {
            return Err(Error::usage(format!("--exposure {x}: give a positive number")));
        }
        if let Some(w) = self.white
            && !(w.is_finite() && w > 0.0)
        {
            return Err(Error::usage(format!("--white {w}: give a positive number")));
        }
        match &self.tonemap {
            None => Ok(default),
            Some(name) => ToneMapKind::parse(name).ok_or_else(|| {
                let names: Vec<&str> = ToneMapKind::ALL.iter().map(|k| k.name()).collect();
                Error::usage(format!("--tonemap {name}: no such operator; choose one of {}", names.join(", ")))
            }),
        }
    }

    /// The operator for `image`, its automatic numbers filled in.
    pub fn resolve(&self, kind: ToneMapKind, image: &[Vec3]) -> ToneMap {
        tonemap::resolve(kind, image, self.exposure, self.white)
    }
}

/// An operator with its numbers, for the report.
pub fn describe(t: &ToneMap) -> String {
    match *t {
        ToneMap::Clamp => "clamp (values above 1 are white)".into(),
        ToneMap::Exposure { exposure } => format!("exposure {exposure:.4}"),
        ToneMap::Reinhard { exposure, white } => format!("reinhard, exposure {exposure:.4}, white {white:.4}"),
        ToneMap::Filmic { exposure } => format!("filmic, exposure {exposure:.4}"),
    }
}

#[derive(Args, Debug, Clone)]
pub struct ToneMapArgs {
    /// A linear OpenEXR image, such as the PREFIX.exr `trax render` writes
    pub input: PathBuf,
    /// The PNG to write
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
    /// Also write the same data clamped, without tone mapping, to this PNG
    #[arg(long, value_name = "FILE")]
    pub before: Option<PathBuf>,
    #[command(flatten)]
    pub tone: ToneMapFlags,
}

/// Reads, tone maps and writes; returns the operator used, for the report.
pub fn tonemap_exr(args: &ToneMapArgs) -> Result<ToneMap> {
    let kind = args.tone.kind(ToneMapKind::Reinhard)?;
    let (w, h, pixels) = output::read_exr(&args.input).map_err(Error::input)?;
    let op = args.tone.resolve(kind, &pixels);
    let write = |op: &ToneMap, path: &PathBuf| {
        output::write_png_pixels(w, h, &op.apply_image(&pixels), path).map_err(|e| Error::cannot_write(path, e))
    };
    if let Some(before) = &args.before {
        write(&ToneMap::Clamp, before)?;
    }
    write(&op, &args.output)?;
    Ok(op)
}
