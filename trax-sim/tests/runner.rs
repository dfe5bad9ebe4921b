//! The runner: same bytes at any host thread count; faults stop the run with a clear error.

mod common;

use common::noisy_kernel;

use glam::Vec3;
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::runner::hardware_thread;

fn cornell(width: u32, height: u32) -> Machine {
    let scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap();
    Machine::load(&scene, &Settings { width, height, num_samples: 4, ..Settings::default() }).unwrap()
}

#[test]
fn same_bytes_at_1_2_and_8_host_threads() {
    let mut images = Vec::new();
    let mut reports = Vec::new();
    for threads in [1, 2, 8] {
        let m = cornell(48, 40);
        let r = run(&m, &noisy_kernel, &RunOptions { seed: 11, threads: Some(threads) }, None).unwrap();
        assert_eq!(r.host_threads, threads);
        images.push(m.framebuffer_words());
        reports.push(r.stats);
    }
    assert_eq!(images[0], images[1]);
    assert_eq!(images[0], images[2]);
    assert_eq!(reports[0], reports[1]);
    assert_eq!(reports[0], reports[2]);
    // and the image is not trivially constant, nor the same under another seed
    assert!(images[0].iter().any(|&w| w != images[0][0]));
    let m = cornell(48, 40);
    run(&m, &noisy_kernel, &RunOptions { seed: 12, threads: Some(2) }, None).unwrap();
    assert_ne!(m.framebuffer_words(), images[0]);
}

/// A pass's sample count reaches the kernel through header word 17; the settings keep what the
/// machine was laid out with.
#[test]
fn set_pass_samples_is_what_the_next_run_takes() {
    let mut m = cornell(4, 2);
    assert_eq!((m.pass_samples(), m.settings().num_samples), (4, 4));
    let taken = |m: &Machine| {
        let seen = std::sync::atomic::AtomicI32::new(0);
        let kernel = |ctx: &mut ThreadContext, _: Pixel| {
            seen.store(ctx.num_samples(), std::sync::atomic::Ordering::Relaxed);
        };
        run(m, &kernel, &RunOptions { seed: 0, threads: Some(1) }, None).unwrap();
        seen.into_inner()
    };
    assert_eq!(taken(&m), 4);
    m.set_pass_samples(3);
    assert_eq!((m.pass_samples(), m.settings().num_samples), (3, 4));
    assert_eq!(taken(&m), 3);
    assert_eq!(m.memory().get(trax_sim::layout::header::NUM_SAMPLES as i64), Some(3));
}

#[test]
#[should_panic(expected = "a pass of 5 samples a pixel on a machine laid out for 1 to 4")]
fn a_pass_larger_than_the_layout_is_refused() {
    cornell(4, 2).set_pass_samples(5);
}

#[test]
fn statistics_count_what_the_kernel_did() {
    let m = cornell(16, 8);
    let r = run(&m, &noisy_kernel, &RunOptions { seed: 1, threads: Some(2) }, None).unwrap();
    let s = &r.stats;
    assert_eq!(s.pixels, 128);
    assert_eq!(s.samples, 128 * 4);
    assert_eq!(s.rays.camera, 128 * 4);
    // one shadow and one secondary ray for each camera ray that hit, and 3 random numbers
    let m2 = cornell(16, 8);
    let hits = std::sync::atomic::AtomicU64::new(0);
    let count = |ctx: &mut ThreadContext, px: Pixel| {
        let (w, h) = (ctx.width() as f32, ctx.height() as f32);
        for _ in 0..ctx.num_samples() {
            let x = 2.0 * (px.j as f32 + ctx.trax_rand() - w / 2.0) / w;
            let y = 2.0 * (px.i as f32 + ctx.trax_rand() - h / 2.0) / h;
            let ray = ctx.camera().make_ray(x, y);
            if ctx.bvh().intersect(&ray).is_some() {
                hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                for _ in 0..3 {
                    ctx.trax_rand();
                }
            }
        }
    };
    run(&m2, &count, &RunOptions { seed: 1, threads: Some(2) }, None).unwrap();
    let hits = hits.into_inner();
    assert!(hits > 0 && hits < 128 * 4, "some camera rays leave through the open front: {hits}");
    assert_eq!(s.rays.shadow, hits);
    assert_eq!(s.rays.secondary, hits);
    assert_eq!(s.trax_rand_calls, 128 * 4 * 2 + 3 * hits);
    assert_eq!(s.stores.get(trax_sim::memory::RegionKind::Framebuffer), 128 * 3);
    assert!(s.bvh_nodes_visited >= s.rays.total());
    assert!(s.triangle_tests > 0);
    assert_eq!(s.loads.get(trax_sim::memory::RegionKind::BvhNodes), 8 * s.bvh_nodes_visited);
    assert_eq!(s.loads.get(trax_sim::memory::RegionKind::Triangles), 11 * s.triangle_tests);
    let report = s.report();
    assert!(report.contains("rays traced"), "{report}");
}

#[test]
fn out_of_memory_load_names_pixel_address_and_region() {
    let m = cornell(8, 8);
    let words = m.memory().len() as i32;
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| {
        if (px.i, px.j) == (5, 3) {
            let v = ctx.loadf(words, 7);
            ctx.image().set(px.i, px.j, Vec3::splat(v));
        }
    };
    let err = run(&m, &kernel, &RunOptions::default(), None).unwrap_err().to_string();
    assert!(err.contains("pixel (i=5, j=3)"), "{err}");
    assert!(err.contains(&format!("load from word {}", words + 7)), "{err}");
    assert!(err.contains("queue head/tail"), "{err}");
    let store = |ctx: &mut ThreadContext, _px: Pixel| ctx.storef(1.0, -4, 0);
    let err = run(&m, &store, &RunOptions::default(), None).unwrap_err().to_string();
    assert!(err.contains("pixel (i=0, j=0)") && err.contains("store to word -4") && err.contains("header"), "{err}");
}

/// The scene is read-only while a kernel runs (the traversal reads a copy decoded at the start
/// of the run): a store into it is an error naming the region, and the word keeps its value.
#[test]
fn store_to_scene_data_is_refused() {
    use trax_sim::layout::header;
    use trax_sim::memory::RegionKind;
    let m = cornell(8, 8);
    let nodes = m.memory().read_i32(header::START_SCENE as usize);
    let before = m.memory().read_f32(nodes as usize + 1);
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| {
        if (px.i, px.j) == (2, 6) {
            ctx.storef(-1e9, nodes, 1);
        }
    };
    let err = run(&m, &kernel, &RunOptions::default(), None).unwrap_err().to_string();
    assert!(err.contains("pixel (i=2, j=6)") && err.contains(&format!("store to word {}", nodes + 1)), "{err}");
    assert!(err.contains("BVH nodes region") && err.contains("read-only"), "{err}");
    assert_eq!(m.memory().read_f32(nodes as usize + 1), before);
    // a store to the first word of each region of the image: refused exactly for scene data
    let mut refused = Vec::new();
    for region in m.regions().regions().to_vec() {
        let at = region.start as i32;
        let store = move |ctx: &mut ThreadContext, px: Pixel| {
            if (px.i, px.j) == (0, 0) {
                ctx.storef(0.0, at, 0);
            }
        };
        let failed = run(&m, &store, &RunOptions::default(), None).is_err();
        assert_eq!(failed, region.kind.is_scene(), "{}", region.kind);
        if failed {
            refused.push(region.kind);
        }
    }
    for kind in [RegionKind::Header, RegionKind::Materials, RegionKind::BvhNodes, RegionKind::Triangles] {
        assert!(refused.contains(&kind), "{kind}: {refused:?}");
    }
    for kind in [RegionKind::Framebuffer, RegionKind::ZBuffer] {
        assert!(!kind.is_scene(), "{kind}");
    }
    let camera = m.memory().read_i32(header::START_CAMERA as usize);
    let store = move |ctx: &mut ThreadContext, _px: Pixel| ctx.storef(0.0, camera, 0);
    let err = run(&m, &store, &RunOptions::default(), None).unwrap_err().to_string();
    assert!(err.contains("camera region"), "{err}");
    let fb = |ctx: &mut ThreadContext, px: Pixel| ctx.image().set(px.i, px.j, Vec3::ONE);
    run(&m, &fb, &RunOptions::default(), None).unwrap();
}

/// A BVH whose child index points outside memory (only host code can write one) is read from
/// memory rather than from the decoded copy, and becomes a fault naming the word, not a panic.
#[test]
fn corrupt_bvh_child_is_a_memory_fault() {
    use trax_sim::layout::header;
    let m = cornell(4, 4);
    let nodes = m.memory().read_i32(header::START_SCENE as usize);
    let words = m.memory().len() as i32;
    let child = (words - nodes) / 8 + 10; // node index well past the end of memory
    m.memory().write_i32s(nodes as usize + 7, &[child]);
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let ray = ctx.camera().make_ray(0.0, 0.0);
        let c = if ctx.bvh().intersect(&ray).is_some() { Vec3::ONE } else { Vec3::ZERO };
        ctx.image().set(px.i, px.j, c);
    };
    let err = run(&m, &kernel, &RunOptions::default(), None).unwrap_err().to_string();
    assert!(err.contains(&format!("load from word {}", nodes + 8 * child)) && err.contains("outside memory"), "{err}");
}

#[test]
fn pixels_go_to_hardware_threads_round_robin() {
    let m = cornell(8, 8); // default chip: 4 TMs x 32 threads
    let t = hardware_thread(&m, 0);
    assert_eq!((t.thread, t.core, t.l2), (0, 0, 0));
    let t = hardware_thread(&m, 33);
    assert_eq!((t.thread, t.core), (1, 1));
    let t = hardware_thread(&m, 128 + 5);
    assert_eq!((t.thread, t.core), (5, 0));
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let id = ctx.trax_getid(2) * 100 + ctx.trax_getid(1);
        trax_printf!(ctx, "id {}", id);
        ctx.image().set(px.i, px.j, Vec3::splat(id as f32));
    };
    let r = run(&m, &kernel, &RunOptions { seed: 0, threads: Some(3) }, None).unwrap();
    let fb = m.framebuffer();
    assert_eq!(fb[33].x, 101.0);
    assert_eq!(r.output.lines().count(), 64);
    assert!(r.output.lines().nth(33).unwrap().ends_with("id 101"), "{}", r.output);
    // each hardware thread's final atomicinc(0) returned W·H or more
    assert_eq!(m.globals().read(0), 64 + 128);
}

/// Pass 0 stores a random number per pixel in the heap; pass 1 reads its right neighbour's.
struct TwoPass;

impl Kernel for TwoPass {
    fn shade(&self, _ctx: &mut ThreadContext, _px: Pixel) {
        unreachable!("the runner calls shade_pass")
    }
    fn passes(&self) -> usize {
        2
    }
    fn shade_pass(&self, ctx: &mut ThreadContext, px: Pixel, pass: usize) {
        let heap = ctx.loadi(0, trax_sim::layout::header::END_MEMORY) + 2;
        let w = ctx.width();
        let p = px.i as i32 * w + px.j as i32;
        let r = ctx.trax_rand();
        if pass == 0 {
            ctx.storef(r, heap, p);
        } else {
            let right = px.i as i32 * w + (px.j as i32 + 1) % w;
            let neighbour = ctx.loadf(heap, right);
            let own = ctx.loadf(heap, p);
            ctx.image().set(px.i, px.j, Vec3::new(neighbour, own, r));
        }
    }
    fn heap_words(&self, s: &Settings) -> u64 {
        s.width as u64 * s.height as u64
    }
}

#[test]
fn a_second_pass_sees_all_of_the_first() {
    let scene = common::scene(&[[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    let mut images = Vec::new();
    for threads in [1, 2, 8] {
        let mut settings = Settings { width: 40, height: 30, ..Settings::default() };
        settings.heap_words = TwoPass.heap_words(&settings) as u32;
        let m = Machine::load(&scene, &settings).unwrap();
        let r = run(&m, &TwoPass, &RunOptions { seed: 5, threads: Some(threads) }, None).unwrap();
        assert_eq!(r.stats.pixels, 1200);
        assert_eq!(r.stats.trax_rand_calls, 2400);
        let fb = m.framebuffer();
        for i in 0..30 {
            for j in 0..40 {
                let c = fb[i * 40 + j];
                assert_eq!(c.x, fb[i * 40 + (j + 1) % 40].y, "pixel ({i}, {j}) read its neighbour's pass-0 value");
                assert_ne!(c.y, c.z, "pass 1 draws other numbers than pass 0");
            }
        }
        images.push(m.framebuffer_words());
    }
    assert_eq!(images[0], images[1]);
    assert_eq!(images[0], images[2]);
}

#[test]
fn a_raised_cancel_flag_stops_the_run() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let m = cornell(64, 64);
    let options = RunOptions { seed: 1, threads: Some(1) };
    // raised after the first block of 64 pixels: the other 63 blocks are skipped
    let cancel = AtomicBool::new(false);
    let raise = |_: trax_sim::runner::Progress| cancel.store(true, Ordering::Relaxed);
    let r = run_cancellable(&m, &noisy_kernel, &options, Some(&raise), &cancel);
    assert!(matches!(r, Err(trax_sim::runner::RunError::Cancelled)), "{r:?}");
    // never raised: the run completes as `run` does
    let cancel = AtomicBool::new(false);
    let r = run_cancellable(&m, &noisy_kernel, &options, None, &cancel).unwrap();
    assert_eq!(r.stats.pixels, 64 * 64);
}

/// Counts a kernel keeps itself: slot 0 once a pixel, slot 3 the pixel's column.
fn counting_kernel(ctx: &mut ThreadContext, px: Pixel) {
    ctx.count(0, 1);
    ctx.count(3, px.j as u64);
    ctx.count(usize::MAX, 7); // outside the slots: ignored
}

#[test]
fn kernel_counters_are_summed_over_pixels_at_any_thread_count() {
    let m = cornell(16, 8);
    for threads in [1, 2, 8] {
        let r = run(&m, &counting_kernel, &RunOptions { seed: 1, threads: Some(threads) }, None).unwrap();
        assert_eq!(r.stats.kernel.0[0], 16 * 8);
        assert_eq!(r.stats.kernel.0[3], 8 * (0..16).sum::<u64>());
        assert_eq!(r.stats.kernel.0.iter().sum::<u64>(), 16 * 8 + 8 * 120);
    }
}

#[test]
fn blocks_run_apart_make_the_run_of_all() {
    use std::sync::atomic::AtomicBool;
    use trax_sim::runner::{blocks, run_blocks};
    let options = RunOptions { seed: 4, threads: Some(2) };
    let never = AtomicBool::new(false);
    let whole = cornell(40, 30);
    run(&whole, &noisy_kernel, &options, None).unwrap();
    // 1,200 pixels: 19 blocks of 64, the last of 48; the even ones first, then the odd ones
    let n = blocks(40, 30);
    assert_eq!(n, 19);
    let parts = cornell(40, 30);
    let even: Vec<bool> = (0..n).map(|b| b % 2 == 0).collect();
    let first = run_blocks(&parts, &noisy_kernel, &options, None, &never, Some(&even)).unwrap();
    assert_eq!(first.done, even);
    assert_eq!(first.result.stats.pixels, 9 * 64 + 48);
    let odd: Vec<bool> = even.iter().map(|e| !e).collect();
    let second = run_blocks(&parts, &noisy_kernel, &options, None, &never, Some(&odd)).unwrap();
    assert_eq!(second.done, odd);
    assert_eq!(parts.framebuffer_words(), whole.framebuffer_words());
    // raised before the start: nothing is shaded, and that is said, not an error
    let raised = AtomicBool::new(true);
    let none = run_blocks(&parts, &noisy_kernel, &options, None, &raised, None).unwrap();
    assert!(none.done.iter().all(|d| !d));
}

/// A kernel that panics (here an index out of range at some pixels) ends the run with a fault
/// naming the first such pixel in pixel order, the message and the source line, at any host
/// thread count, and the host's threads survive it.
#[test]
fn a_panic_in_the_kernel_is_a_fault_naming_the_first_pixel() {
    let table = [0.5f32; 4];
    let line = line!() + 4;
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        // pixels from (3, 5) on, in raster order, read past the table
        let k = if px.i * 8 + px.j >= 3 * 8 + 5 { 9 } else { px.j as usize % 4 };
        let v = table[k];
        ctx.image().set(px.i, px.j, Vec3::splat(v));
    };
    for threads in [1, 2, 8] {
        let m = cornell(8, 8);
        let err = run(&m, &kernel, &RunOptions { seed: 1, threads: Some(threads) }, None).unwrap_err().to_string();
        assert!(err.starts_with("pixel (i=3, j=5): the kernel panicked at "), "{threads} threads: {err}");
        assert!(err.contains(&format!("runner.rs:{line}:")), "{threads} threads: the line, in {err}");
        assert!(err.ends_with("index out of bounds: the len is 4 but the index is 9"), "{threads} threads: {err}");
    }
    // and the next run on the same threads works
    let m = cornell(8, 8);
    run(&m, &|ctx: &mut ThreadContext, px: Pixel| ctx.image().set(px.i, px.j, Vec3::ONE), &RunOptions::default(), None)
        .unwrap();
}
