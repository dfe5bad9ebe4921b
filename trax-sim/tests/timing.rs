//! The timing model end to end: cycles worked out by hand, the same report at any host thread
//! count, a timed run that changes nothing functional, caches switched off, faults, passes.

mod common;

use std::sync::atomic::AtomicBool;

use common::noisy_kernel;

use glam::Vec3;
use trax_sim::layout::{Hardware, Settings, header};
use trax_sim::machine::Machine;
use trax_sim::memory::RegionKind;
use trax_sim::prelude::*;
use trax_sim::runner::{RunError, run_timed};
use trax_sim::timing::UnitClass;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::model::TimingModel;
use trax_sim::timing::report::TimingReport;

fn cornell(settings: Settings) -> Machine {
    let scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap();
    Machine::load(&scene, &settings).unwrap()
}

fn one_thread() -> Hardware {
    Hardware { num_l2s: 1, num_tms: 1, thread_procs: 1, threads_per_proc: 1 }
}

fn model_for(machine: &Machine, config: &MachineConfig, l1: bool, l2: bool) -> TimingModel {
    TimingModel::new(config, machine.settings().hardware, l1, l2, config.memory.size_words)
}

fn timed(
    machine: &Machine,
    kernel: &dyn Kernel,
    threads: usize,
    config: &MachineConfig,
    l1: bool,
    l2: bool,
) -> (RunResult, TimingReport) {
    let mut model = model_for(machine, config, l1, l2);
    let options = RunOptions { seed: 3, threads: Some(threads) };
    let result = run_timed(machine, kernel, &options, &mut model, None, &AtomicBool::new(false)).unwrap();
    (result, model.report())
}

/// Header words 1, 2, 17, 33 and 1 again: three lines of 16 words (0-15, 16-31, 32-47), so
/// three misses and two L1 hits; three `trax_rand` calls in between.
fn hand_kernel(ctx: &mut ThreadContext, _px: Pixel) {
    let mut sink = 0;
    sink += ctx.loadi(0, header::XRES);
    sink += ctx.loadi(0, 2);
    sink += ctx.loadi(0, header::NUM_SAMPLES);
    for _ in 0..3 {
        sink += (ctx.trax_rand() * 10.0) as i32;
    }
    sink += ctx.loadi(0, 33);
    sink += ctx.loadi(0, header::XRES);
    ctx.count(0, sink as u64);
}

#[test]
fn one_thread_cycles_worked_out_by_hand() {
    let settings = Settings { width: 1, height: 1, hardware: one_thread(), ..Settings::default() };
    // Latencies unlike the defaults, so that each one shows in the answer.
    let mut config = MachineConfig::default();
    config.l1.latency = 2;
    config.l2.latency = 5;
    config.memory.latency = 30;
    for config in [MachineConfig::default(), config] {
        let machine = cornell(settings);
        let (result, r) = timed(&machine, &hand_kernel, 1, &config, true, true);
        let (l1, l2, dram) = (config.l1.latency as u64, config.l2.latency as u64, config.memory.latency as u64);
        let (loads, misses, hits, rands) = (5, 3, 2, 3);
        // One instruction a cycle: the pixel's atomicinc(0), 5 loads, 3 trax_rand, the last
        // atomicinc(0). A load used at once stalls for its latency beyond one cycle: an L1 hit
        // for l1 - 1, a miss (L1, L2 and DRAM) for l1 + l2 + dram - 1.
        let stalls = misses * (l1 + l2 + dram - 1) + hits * (l1 - 1);
        let expected = 2 + loads + rands + stalls;
        assert_eq!(r.cycles, expected, "{}", r.simtrax_text());
        assert_eq!(r.tm_cycles, vec![expected]);
        assert_eq!(r.issue.issued, 2 + loads + rands);
        assert_eq!(r.data_dependence_stalls.loads, stalls);
        assert_eq!(r.issue.halted, 0);
        assert_eq!(r.instruction_mix.loads, loads);
        assert_eq!(r.instruction_mix.units[UnitClass::FpAdd], rands);
        assert_eq!(r.instruction_mix.atomics, 2);
        assert_eq!((r.l1.accesses, r.l1.hits, r.l1.misses), (loads, hits, misses));
        assert_eq!((r.l2[0].accesses, r.l2[0].misses), (misses, misses));
        assert_eq!(r.dram_line_reads, misses);
        assert_eq!(r.bound_by, if stalls > 2 + loads + rands { "load latency" } else { "thread issue" });
        assert_eq!(result.stats.loads.total(), loads);
    }
}

fn small() -> Settings {
    Settings { width: 40, height: 24, num_samples: 2, ..Settings::default() }
}

#[test]
fn same_report_at_1_2_and_8_host_threads() {
    let config = MachineConfig::default();
    let runs: Vec<_> = [1, 2, 8]
        .into_iter()
        .map(|threads| {
            let m = cornell(small());
            let (result, report) = timed(&m, &noisy_kernel, threads, &config, true, true);
            assert_eq!(result.host_threads, threads);
            (m.framebuffer_words(), result.stats, report)
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);
    let r = &runs[0].2;
    assert!(r.cycles > 0 && r.l1.hits > 0 && r.l1.misses > 0 && r.issue.halted > 0, "{}", r.simtrax_text());
    assert_eq!(r.instruction_mix.stores, 3 * 40 * 24);
}

#[test]
fn many_samples_replay_in_small_chunks_to_the_same_numbers() {
    // 1024 samples a pixel: chunks of 8 pixels, 8 of them.
    assert_eq!(trax_sim::runner::timed_chunk(1024), 8);
    let settings = Settings { width: 8, height: 8, num_samples: 1024, ..Settings::default() };
    let runs: Vec<_> = [1, 2]
        .into_iter()
        .map(|threads| {
            let m = cornell(settings);
            let (result, report) = timed(&m, &noisy_kernel, threads, &MachineConfig::default(), true, true);
            (m.framebuffer_words(), result.stats, report)
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    let untimed = cornell(settings);
    let plain = run(&untimed, &noisy_kernel, &RunOptions { seed: 3, threads: Some(2) }, None).unwrap();
    assert_eq!(runs[0].0, untimed.framebuffer_words());
    assert_eq!(runs[0].1, plain.stats);
}

#[test]
fn a_timed_run_gives_the_bytes_and_counts_of_an_untimed_one() {
    let untimed = cornell(small());
    let plain = run(&untimed, &noisy_kernel, &RunOptions { seed: 3, threads: Some(2) }, None).unwrap();
    let machine = cornell(small());
    let (result, report) = timed(&machine, &noisy_kernel, 2, &MachineConfig::default(), true, true);
    assert_eq!(machine.framebuffer_words(), untimed.framebuffer_words());
    assert_eq!(result.stats, plain.stats);
    assert_eq!(machine.globals().read(0), untimed.globals().read(0));
    // The model saw every word the functional run counted.
    assert_eq!(report.instruction_mix.loads, plain.stats.loads.total());
    assert_eq!(report.instruction_mix.stores, plain.stats.stores.total());
    assert_eq!(report.l1.accesses, plain.stats.loads.total() + plain.stats.stores.total());
    assert!(report.instruction_mix.units[UnitClass::FpAdd] >= plain.stats.trax_rand_calls);
}

#[test]
fn thread_cycles_add_up_to_threads_times_cycles() {
    let machine = cornell(small());
    let (_, r) = timed(&machine, &noisy_kernel, 2, &MachineConfig::default(), true, true);
    let d = r.derived();
    let sum = r.issue.issued + d.resource_conflicts + d.data_dependence + r.issue.halted + r.issue.nop_other;
    assert_eq!(sum, r.thread_cycles());
    assert_eq!(r.num_tms * r.threads_per_tm, machine.settings().hardware.total_threads());
}

#[test]
fn the_l1_off_sends_its_traffic_to_the_l2() {
    let config = MachineConfig::default();
    let (_, on) = timed(&cornell(small()), &noisy_kernel, 2, &config, true, true);
    let (_, off) = timed(&cornell(small()), &noisy_kernel, 2, &config, false, true);
    assert_eq!(off.l1.accesses, 0);
    assert!(off.l2[0].accesses >= on.l1.accesses, "{} < {}", off.l2[0].accesses, on.l1.accesses);
    assert_eq!(off.l2[0].accesses, on.l1.accesses, "every access the L1 took goes to the L2");
    // Loads wait longer: 3 cycles for what the L1 served in 1. (The cycles need not grow: here
    // the FPMIN unit bounds every TM.)
    let stalls = |r: &TimingReport| r.data_dependence_stalls.loads;
    assert!(stalls(&off) > stalls(&on), "{} <= {}", stalls(&off), stalls(&on));
    // And with the L2 off too, every load goes to DRAM.
    let (_, none) = timed(&cornell(small()), &noisy_kernel, 2, &config, false, false);
    assert_eq!(none.l2[0].accesses, 0);
    assert!(stalls(&none) > stalls(&off));
}

#[test]
fn faults_stop_a_timed_run_with_the_first_in_pixel_order() {
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        if px.i >= 5 {
            ctx.loadi(i32::MAX - 3, px.j as i32);
        }
    };
    let machine = cornell(Settings { width: 30, height: 30, ..Settings::default() });
    let mut model = model_for(&machine, &MachineConfig::default(), true, true);
    let err = run_timed(&machine, &kernel, &RunOptions::default(), &mut model, None, &AtomicBool::new(false))
        .unwrap_err()
        .to_string();
    let untimed = run(&machine, &kernel, &RunOptions::default(), None).unwrap_err().to_string();
    assert_eq!(err, untimed);
    assert!(err.contains("(i=5, j=0)"), "{err}");
}

#[test]
fn a_raised_cancel_flag_stops_a_timed_run() {
    let machine = cornell(small());
    let mut model = model_for(&machine, &MachineConfig::default(), true, true);
    let r = run_timed(&machine, &noisy_kernel, &RunOptions::default(), &mut model, None, &AtomicBool::new(true));
    assert!(matches!(r, Err(RunError::Cancelled)));
}

/// Two passes: pass 0 stores a value a pixel in the heap, pass 1 reads its neighbour's.
struct TwoPass;

impl Kernel for TwoPass {
    fn shade(&self, ctx: &mut ThreadContext<'_>, px: Pixel) {
        let heap = ctx.loadi(0, header::END_MEMORY) + 2;
        let w = ctx.width();
        let v = ctx.trax_rand();
        ctx.storef(v, heap, px.i as i32 * w + px.j as i32);
    }
    fn passes(&self) -> usize {
        2
    }
    fn shade_pass(&self, ctx: &mut ThreadContext<'_>, px: Pixel, pass: usize) {
        if pass == 0 {
            return self.shade(ctx, px);
        }
        let heap = ctx.loadi(0, header::END_MEMORY) + 2;
        let w = ctx.width();
        let next = (px.j as i32 + 1) % w;
        let v = ctx.loadf(heap, px.i as i32 * w + next);
        ctx.image().set(px.i, px.j, Vec3::splat(v));
    }
    fn heap_words(&self, s: &Settings) -> u64 {
        s.width as u64 * s.height as u64
    }
}

#[test]
fn passes_replay_one_after_the_other_behind_a_barrier() {
    let settings = Settings { width: 20, height: 20, heap_words: 400, ..Settings::default() };
    let untimed = cornell(settings);
    let plain = run(&untimed, &TwoPass, &RunOptions { seed: 3, threads: Some(2) }, None).unwrap();
    let machine = cornell(settings);
    let (result, r) = timed(&machine, &TwoPass, 2, &MachineConfig::default(), true, true);
    assert_eq!(machine.framebuffer_words(), untimed.framebuffer_words());
    assert_eq!(result.stats, plain.stats);
    // 400 pixels twice, and each thread's last atomicinc.
    let threads = settings.hardware.total_threads() as u64;
    assert_eq!(r.instruction_mix.atomics, 800 + threads);
    assert!(r.issue.nop_other > 0, "threads waited at the barrier");
    assert_eq!(r.instruction_mix.stores, 400 + 3 * 400);
}

/// Every load is counted in the region of its word, and the same way in an untimed run (header
/// words from the run's copy, other words through the region table) and a timed one (every
/// load traced): a word and a three-word record at each end of every region, and a record that
/// runs from a region's last word into whatever follows it.
#[test]
fn loads_count_in_the_region_of_every_word() {
    let machine = cornell(Settings { width: 4, height: 4, num_samples: 1, ..Settings::default() });
    let (regions, len) = (machine.regions().regions().to_vec(), machine.memory().len() as u32);
    let mut reads = Vec::new();
    for r in &regions {
        reads.extend([(r.start, 1), (r.end - 1, 1), (r.end - 1, 3)]);
        if r.len() >= 3 {
            reads.extend([(r.start, 3), (r.end - 3, 3)]);
        }
    }
    reads.retain(|&(at, n)| at + n <= len);
    let mut expected = [0u64; RegionKind::COUNT];
    for &(at, n) in &reads {
        for a in at..at + n {
            expected[machine.regions().classify(a).index()] += 1;
        }
    }
    let words = machine.memory().snapshot(0, len as usize);
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        if (px.i, px.j) != (0, 0) {
            return;
        }
        for &(at, n) in &reads {
            let got = if n == 1 {
                vec![ctx.loadi(at as i32, 0) as u32]
            } else {
                ctx.load_vec3(at as i32, 0).to_array().map(f32::to_bits).to_vec()
            };
            assert_eq!(got, words[at as usize..(at + n) as usize], "the words at {at}");
        }
    };
    let untimed = run(&machine, &kernel, &RunOptions::default(), None).unwrap();
    for kind in RegionKind::ALL {
        assert_eq!(untimed.stats.loads.get(kind), expected[kind.index()], "{kind}");
    }
    assert!(expected[RegionKind::Header.index()] > 0 && expected[RegionKind::Framebuffer.index()] > 0);
    let (timed_result, report) = timed(&machine, &kernel, 1, &MachineConfig::default(), true, true);
    assert_eq!(timed_result.stats.loads, untimed.stats.loads);
    assert_eq!(report.instruction_mix.loads, untimed.stats.loads.total());
}
