//! `trax merge`: the ranges of samples of one render, rendered apart (`trax render
//! --sample-range A..B`, on several machines or at several times), combined into the render of
//! them all.
//!
//! Each file holds integer sums ([`crate::accumulate`]), so the merge is exact and does not
//! depend on the order the files are given in: merging `0..16`, `16..32` and `32..48` gives the
//! bytes (accumulation file and EXR) of `trax render --sample-range 0..48`, and of `trax render
//! --num-samples 48`, at any `--threads`. Before adding anything the merge checks that
//!
//! - every file reads whole (the checksum, the sizes, the version that wrote it);
//! - every file was rendered with the same settings ([`crate::accumulate::Identity`]): the
//!   error names the two files and the setting that differs;
//! - every file holds whole passes, none stopped part way (finish it with `trax render
//!   --resume`);
//! - no two ranges overlap, and together they leave no gap (the merged file is one range again,
//!   which can be merged further or continued with `--resume`);
//! - with `--num-samples N`, that they cover `0..N` exactly.
//!
//! It writes `PREFIX.accum` (the merged sums), `PREFIX.exr` (the mean), `PREFIX.se.exr` (the
//! standard error of each pixel's mean, from the spread of its passes, when there are at least
//! two) and `PREFIX.png` (tone mapped as `trax render` does), each whole or not at all.

use std::path::{Path, PathBuf};

use clap::Args;
use trax_sim::output;

use crate::accumulate::Accumulation;
use crate::error::{Error, Result};
use crate::kernels;
use crate::tonemap_cmd::{ToneMapFlags, describe};

/// Flags of `trax merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// Accumulation files: PREFIX.accum of `trax render --sample-range A..B` (or of any render
    /// in whole passes, or of an earlier merge), in any order
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Write PREFIX.accum (the merged sums), PREFIX.exr (the mean), PREFIX.se.exr (its standard
    /// error, with two passes or more) and PREFIX.png
    #[arg(long, default_value = "merged", value_name = "PREFIX")]
    pub output_prefix: PathBuf,
    /// Require the files to cover samples 0..N exactly, and say which samples are missing
    #[arg(long, value_name = "N")]
    pub num_samples: Option<u32>,
    #[command(flatten)]
    pub tone: ToneMapFlags,
}

/// What a merge wrote.
#[derive(Debug)]
pub struct Merged {
    pub acc: Accumulation,
    pub accum: PathBuf,
    pub exr: PathBuf,
    /// The standard-error EXR, if there were two passes or more.
    pub se_exr: Option<PathBuf>,
    pub png: PathBuf,
    /// The PNG's tone mapping, described.
    pub tonemap: String,
}

/// `prefix` with `.ext` appended (`out` gives `out.png`; dots in the prefix stay).
fn with_extension(prefix: &Path, ext: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Reads, checks and adds the files; nothing is written if any check fails.
pub fn merge_files(files: &[PathBuf], num_samples: Option<u32>) -> Result<Accumulation> {
    let mut loaded = Vec::with_capacity(files.len());
    for path in files {
        let acc = Accumulation::load(path).map_err(Error::input)?;
        if acc.has_partial() {
            return Err(Error::input(format!(
                "{}: holds a pass stopped part way: finish it with `trax render --resume` (same flags) first",
                path.display()
            )));
        }
        if acc.passes == 0 {
            return Err(Error::input(format!("{}: holds no finished pass", path.display())));
        }
        if acc.samples as u64 != acc.passes as u64 * acc.pass_samples as u64 {
            let (a, b) = acc.sample_range();
            return Err(Error::input(format!(
                "{}: holds samples {a}..{b} in {} passes of up to {}: a short pass takes other samples than \
                 the same part of a whole one, so only ranges of whole passes merge (render with --sample-range)",
                path.display(),
                acc.passes,
                acc.pass_samples
            )));
        }
        loaded.push((path, acc));
    }
    let (first_path, first) = &loaded[0];
    for (path, acc) in &loaded[1..] {
        if let Some((key, flags, theirs, ours)) = first.identity.difference(&acc.identity) {
            return Err(Error::input(format!(
                "{} and {} are not of the same render: {key} is {theirs} in the first, {ours} in the second ({flags})",
                first_path.display(),
                path.display()
            )));
        }
    }
    loaded.sort_by_key(|(_, acc)| acc.sample_range());
    for pair in loaded.windows(2) {
        let ((pa, a), (pb, b)) = (&pair[0], &pair[1]);
        let ((a0, a1), (b0, b1)) = (a.sample_range(), b.sample_range());
        if b0 < a1 {
            return Err(Error::input(format!(
                "{} (samples {a0}..{a1}) and {} (samples {b0}..{b1}) overlap in samples {b0}..{}",
                pa.display(),
                pb.display(),
                a1.min(b1)
            )));
        }
        if b0 > a1 {
            return Err(Error::input(format!(
                "samples {a1}..{b0} are in none of the files: {} ends at {a1}, {} starts at {b0}",
                pa.display(),
                pb.display()
            )));
        }
    }
    let (start, end) = (loaded[0].1.sample_range().0, loaded[loaded.len() - 1].1.sample_range().1);
    if end > u32::MAX as u64 {
        return Err(Error::input(format!("the files hold samples {start}..{end}: more than 2^32 - 1 samples a pixel")));
    }
    if let Some(n) = num_samples {
        let n = n as u64;
        if start > 0 {
            return Err(Error::input(format!(
                "samples 0..{start} are missing: the first file, {}, starts at {start} (--num-samples {n})",
                loaded[0].0.display()
            )));
        }
        if end < n {
            return Err(Error::input(format!(
                "samples {end}..{n} are missing: the last file, {}, ends at {end} (--num-samples {n})",
                loaded[loaded.len() - 1].0.display()
            )));
        }
        if end > n {
            return Err(Error::input(format!(
                "the files hold samples up to {end}, past --num-samples {n} ({} ends at {end})",
                loaded[loaded.len() - 1].0.display()
            )));
        }
    }
    let mut files = loaded.into_iter();
    let (_, mut merged) = files.next().expect("at least one file");
    for (_, acc) in files {
        merged.absorb(&acc);
    }
    Ok(merged)
}

/// `trax merge`: merges the files and writes the outputs.
pub fn run(args: &MergeArgs) -> Result<Merged> {
    let acc = merge_files(&args.files, args.num_samples)?;
    let kernel = acc.identity.get("kernel").unwrap_or_default();
    let entry = kernels::find(kernel).map_err(|_| {
        Error::input(format!("{}: the kernel '{kernel}' is not one this trax has", args.files[0].display()))
    })?;
    let kind = args.tone.kind(entry.tonemap)?;
    let prefix = &args.output_prefix;
    let written = Merged {
        accum: with_extension(prefix, "accum"),
        exr: with_extension(prefix, "exr"),
        se_exr: None,
        png: with_extension(prefix, "png"),
        tonemap: String::new(),
        acc,
    };
    if let Some(dir) = prefix.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::cannot_create(dir, e))?;
    }
    let acc = &written.acc;
    let (w, h) = (acc.width, acc.height);
    let image = acc.mean();
    let tonemap = args.tone.resolve(kind, &image);
    acc.save(&written.accum).map_err(|e| Error::cannot_write(&written.accum, e))?;
    output::write_exr_pixels(w, h, &image, &written.exr).map_err(|e| Error::cannot_write(&written.exr, e))?;
    let se_exr = match acc.standard_error() {
        Some(se) => {
            let path = with_extension(prefix, "se.exr");
            output::write_exr_pixels(w, h, &se, &path).map_err(|e| Error::cannot_write(&path, e))?;
            Some(path)
        }
        None => None,
    };
    output::write_png_pixels(w, h, &tonemap.apply_image(&image), &written.png)
        .map_err(|e| Error::cannot_write(&written.png, e))?;
    Ok(Merged { se_exr, tonemap: describe(&tonemap), ..written })
}

/// What `trax merge` prints.
pub fn summary(m: &Merged, files: usize) -> String {
    let acc = &m.acc;
    let (a, b) = acc.sample_range();
    let mut text = format!(
        "Merged {files} file(s): samples {a}..{b} of every pixel ({} passes of {}), {}x{}, kernel '{}', seed {}, \
         fingerprint {:016x}\n",
        acc.passes,
        acc.pass_samples,
        acc.width,
        acc.height,
        acc.identity.get("kernel").unwrap_or_default(),
        acc.seed,
        acc.identity.fingerprint()
    );
    text += &format!("PNG tone mapped: {}\n", m.tonemap);
    text += &format!("Wrote {}, {}", m.accum.display(), m.exr.display());
    if let Some(se) = &m.se_exr {
        text += &format!(", {} (standard error)", se.display());
    }
    text += &format!(" and {}\n", m.png.display());
    text
}
