//! The report `trax render` prints after a render: what was rendered, the functional
//! statistics, the kernel's own counters, the timing model's report, the host's time, and the
//! files written.

use super::{Ending, Rendered};
use crate::tonemap_cmd::describe;

/// The banner and report printed after a render.
pub fn summary(r: &Rendered) -> String {
    let s = r.machine.settings();
    let secs = r.result.elapsed.as_secs_f64().max(1e-9);
    let mut text = format!(
        "trax-sim: kernel '{}' on {} ({} triangles, {} BVH nodes), {}x{}, {} sample(s) per pixel",
        r.kernel,
        r.scene.model_path.display(),
        r.scene.triangles.len(),
        r.machine.layout().num_nodes,
        s.width,
        s.height,
        r.samples
    );
    if let Some(range) = r.sample_range {
        text +=
            &format!(" (samples {}..{}, --sample-range {range})", r.first_sample, r.first_sample + r.samples as u64);
    }
    if r.passes > 1 {
        text += &format!(" in {} passes", r.passes);
        if r.passes_this_run != r.passes {
            text += &format!(" ({} in this run; the statistics count these)", r.passes_this_run);
        }
    }
    text.push('\n');
    if r.scene.degenerate_triangles > 0 {
        text += &format!("   skipped {} degenerate triangle(s)\n", r.scene.degenerate_triangles);
    }
    text += &r.result.stats.report();
    if let Some(extra) = &r.report {
        text += extra;
    }
    if let Some(t) = &r.timing {
        text += &t.report.simtrax_text();
    }
    text += &format!(
        "Host time: {:.3} s on {} thread(s), {:.2} M rays/s\n",
        secs,
        r.result.host_threads,
        r.result.stats.rays.total() as f64 / secs / 1e6
    );
    text += &format!("PNG tone mapped: {}\n", describe(&r.tonemap));
    text += &format!("Wrote {} and {}", r.png.display(), r.exr.display());
    match (&r.state, r.sample_range) {
        (Some(state), Some(_)) => text += &format!(" (the range's sums, for `trax merge`: {})", state.display()),
        (Some(state), None) => text += &format!(" (the sum so far: {})", state.display()),
        (None, _) => {}
    }
    text.push('\n');
    if r.ending == Ending::Stopped {
        let samples = if r.samples_max > r.samples {
            format!("{} samples a pixel ({} in the blocks the last pass finished)", r.samples, r.samples_max)
        } else {
            format!("{} samples a pixel", r.samples)
        };
        text += &format!("Stopped after {samples}; `trax render --resume` with the same flags continues\n");
    }
    text
}
