//! The timing model on the course's kernels: a snapshot of the whole report, more TMs never
//! slower, the caches' traffic moving when the L1 is off, and a timed render that writes the
//! bytes an untimed one does.

use trax_course::render::{RenderArgs, Rendered, render};
use trax_sim::timing::report::TimingReport;

/// Renders `step` on the Cornell box at `size`², 1 sample a pixel, seed 1, into a fresh
/// directory, with `change` applied to the arguments.
fn small(step: &str, size: u32, tag: &str, change: impl FnOnce(&mut RenderArgs)) -> Rendered {
    let dir = std::env::temp_dir().join(format!("trax-timing-{}-{step}-{tag}", std::process::id()));
    let mut args = RenderArgs {
        width: size,
        height: size,
        num_samples: 1,
        seed: 1,
        step: Some(step.into()),
        threads: Some(2),
        quiet: true,
        output_prefix: dir.join("out"),
        ..RenderArgs::default()
    };
    change(&mut args);
    let r = render(&args).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    r
}

fn report(r: &Rendered) -> &TimingReport {
    &r.timing.as_ref().expect("a timed render").report
}

#[test]
fn report_of_a_small_ambient_occlusion_render() {
    let r = small("ambient-occlusion-uniform", 16, "snapshot", |a| a.timing = true);
    insta::assert_snapshot!(report(&r).simtrax_text());
}

#[test]
fn more_tms_never_make_a_frame_slower() {
    let mut last = u64::MAX;
    for tms in [1, 2, 4, 8] {
        let r = small("pixel-sampling", 32, &format!("tms{tms}"), |a| {
            a.timing = true;
            a.num_tms = tms;
        });
        let t = report(&r);
        assert_eq!(t.num_tms, tms);
        assert!(t.cycles <= last, "{tms} TMs: {} cycles, more than {last} with fewer", t.cycles);
        last = t.cycles;
    }
}

#[test]
fn the_l1_off_moves_its_traffic_to_the_l2() {
    let on = small("hemisphere-sampling", 16, "l1-on", |a| a.timing = true);
    let off = small("hemisphere-sampling", 16, "l1-off", |a| a.l1_off = true);
    let (on, off) = (report(&on), report(&off));
    assert!(on.l1.accesses > 0);
    assert_eq!(off.l1.accesses, 0);
    assert!(off.l2[0].accesses >= on.l1.accesses, "{} < {}", off.l2[0].accesses, on.l1.accesses);
}

#[test]
fn a_timed_render_writes_the_bytes_and_counts_of_an_untimed_one() {
    // tent-filter runs two passes over the image.
    for step in ["kajiya-path-tracing", "tent-filter"] {
        let plain = small(step, 16, "untimed", |a| a.num_samples = 2);
        let timed = small(step, 16, "timed", |a| {
            a.num_samples = 2;
            a.timing = true;
        });
        assert_eq!(timed.machine.framebuffer_words(), plain.machine.framebuffer_words(), "{step}");
        assert_eq!(timed.image, plain.image, "{step}");
        assert_eq!(timed.result.stats, plain.result.stats, "{step}");
        assert!(plain.timing.is_none());
        assert!(report(&timed).cycles > 0);
    }
}
