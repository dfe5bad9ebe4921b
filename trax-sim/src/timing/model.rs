//! The timing model: the pixels' [traces](super::trace) replayed on the simulated chip.
//!
//! # The replay
//!
//! Pixels are handed out in pixel order, as the `atomicinc(0)` loop hands them out: the next
//! pixel goes to the hardware thread whose clock is earliest (ties to the lowest thread id), and
//! that thread replays the pixel's trace:
//! - the `atomicinc(0)` that fetched the pixel is one instruction;
//! - a thread issues one instruction a cycle; an access issues at
//!   `thread clock + 1 + instructions before it + stalls so far`, one word a cycle;
//! - a load goes through the [`Hierarchy`] (its TM's L1, its group's L2, DRAM), which answers
//!   the cycle its data is ready. A latency beyond 1 cycle stalls the thread: first-order, the
//!   value is used by the next instruction. The stall is a data-dependence stall charged to
//!   `LOAD`;
//! - a store is accepted when its L1 and L2 banks take it; a wait for a bank stalls the thread
//!   and counts as a resource conflict of `STORE`;
//! - the pixel takes its instructions plus its stalls; the thread's clock moves on by that.
//!
//! After the last pixel every thread makes one more `atomicinc(0)`, which finds the queue empty.
//! Between the passes of a kernel of several passes, every thread waits for the slowest
//! ([`TimingModel::barrier`]); the wait counts as "NOP/other", as simtrax counts `SYNC`.
//!
//! # Time
//!
//! Threads of a TM share its functional units, each class issuing at most its `count` a cycle
//! (units are pipelined), and its L1, whose banks take one access a cycle. So a TM cannot be
//! faster than any of:
//! - its slowest thread's clock (**thread issue**, or **load latency** when that thread stalled
//!   more cycles than it issued);
//! - for each unit class, its operations / count (**`FPADD` width**, ...);
//! - its busiest L1 bank's accesses (**L1 bank**).
//!
//! The chip's time is that of the slowest TM, bounded also by the busiest bank of each L2 (**L2
//! bank**), by each group's DRAM traffic (words read and written × 4 bytes) over its share of
//! the `MEMORY` bandwidth (bandwidth / `num_l2s` bytes a cycle: **DRAM bandwidth**), and by the
//! global register file's one operation a cycle for the whole chip (**global register
//! file**). The report's `bound_by` names the bound that set the time.
//!
//! # Thread-cycles
//!
//! Every thread-cycle of the run (threads × chip cycles) is counted once: issuing; a
//! data-dependence stall (the loads' stalls); a resource conflict (the stores' bank waits and,
//! first-order, the cycles by which a TM's unit or L1 bank bound exceeds its slowest thread,
//! times the TM's threads, charged to the class that set the bound; L1 bank to `LOAD`); a wait
//! at a barrier (NOP/other); or halted (a thread that has finished, until the chip's end). When
//! an L2 bank or DRAM sets the chip's time, the cycles beyond the slowest TM, times all
//! threads, count as data-dependence stalls of `LOAD` (the threads wait on memory); when the
//! global register file does, as resource conflicts of `ATOMIC_INC`.
//!
//! # What this simplifies
//!
//! - Threads interleave at pixel granularity, not cycle by cycle: a thread replays a whole pixel
//!   at once, so the caches see its accesses stamped with its own clock, out of time order with
//!   the other threads' (see [`super::cache`] for how the caches take that).
//! - The kernel's own arithmetic is not counted ([`super::trace`]); functional units' latencies
//!   never stall (a compiler schedules independent work behind them); only loads do, and each is
//!   used at once.
//! - Unit and bank contention is a throughput bound on the TM, not a cycle-by-cycle arbitration:
//!   it lengthens the TM, not the individual threads.
//! - No instruction cache, no local-store contention, DRAM at a fixed latency.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::UnitClass;
use super::cache::{Hierarchy, HierarchyConfig};
use super::config::MachineConfig;
use super::report::{IssueStats, OpClass, OpCounts, PerUnit, TimingReport, WORD_BYTES};
use super::trace::Trace;
use crate::layout::Hardware;

/// One simulated hardware thread.
#[derive(Clone, Copy, Debug, Default)]
struct SimThread {
    /// Cycles it has used so far (it is free from this cycle on).
    clock: u64,
    /// Instructions issued.
    issued: u64,
    /// Cycles waiting for loads.
    load_stalls: u64,
    /// Cycles waiting for a bank to take a store.
    store_waits: u64,
    /// Cycles waiting at barriers.
    barrier_waits: u64,
}

/// The timing model of one run: the chip's threads, TMs and caches, fed one pixel trace at a
/// time in pixel order ([`TimingModel::replay`]); [`TimingModel::report`] gives the numbers.
#[derive(Clone, Debug)]
pub struct TimingModel {
    config: MachineConfig,
    hardware: Hardware,
    l1_on: bool,
    l2_on: bool,
    hierarchy: Hierarchy,
    threads: Vec<SimThread>,
    /// `(clock, thread)` of every thread, earliest first.
    free: BinaryHeap<Reverse<(u64, u32)>>,
    /// Operations of each TM (all its threads' pixels).
    tm_ops: Vec<OpCounts>,
    pixels: u64,
}

impl TimingModel {
    /// A chip of `hardware`'s shape (at least one of everything) built from `config`, with its
    /// L1s and L2s on or off, and `memory_words` words of memory (an access past them is a
    /// memory fault at the L2).
    pub fn new(config: &MachineConfig, hardware: Hardware, l1_on: bool, l2_on: bool, memory_words: u64) -> Self {
        let hardware = Hardware {
            num_l2s: hardware.num_l2s.max(1),
            num_tms: hardware.num_tms.max(1),
            thread_procs: hardware.thread_procs.max(1),
            threads_per_proc: hardware.threads_per_proc.max(1),
        };
        let hierarchy = Hierarchy::new(HierarchyConfig {
            l1: config.l1,
            l2: config.l2,
            memory_latency: config.memory.latency,
            memory_words,
            tms_per_l2: hardware.num_tms as usize,
            num_l2s: hardware.num_l2s as usize,
            l1_enabled: l1_on,
            l2_enabled: l2_on,
        });
        let threads = hardware.total_threads() as usize;
        let tms = (hardware.num_l2s * hardware.num_tms) as usize;
        TimingModel {
            config: config.clone(),
            hardware,
            l1_on,
            l2_on,
            hierarchy,
            threads: vec![SimThread::default(); threads],
            free: (0..threads as u32).map(|t| Reverse((0, t))).collect(),
            tm_ops: vec![OpCounts::default(); tms],
            pixels: 0,
        }
    }

    pub fn config(&self) -> &MachineConfig {
        &self.config
    }

    /// The chip's shape (every count at least 1).
    pub fn hardware(&self) -> Hardware {
        self.hardware
    }

    /// The caches, as the accesses so far left them.
    pub fn hierarchy(&self) -> &Hierarchy {
        &self.hierarchy
    }

    /// Pixels replayed so far.
    pub fn pixels(&self) -> u64 {
        self.pixels
    }

    /// Each hardware thread's clock (the cycles it has used), thread 0 first; thread `t` is in
    /// TM `t / threads_per_tm`.
    pub fn thread_clocks(&self) -> Vec<u64> {
        self.threads.iter().map(|t| t.clock).collect()
    }

    fn threads_per_tm(&self) -> usize {
        self.hardware.threads_per_tm() as usize
    }

    /// The machine simulated, for the user: the config in its file syntax, then the chip's
    /// shape and the caches that are off.
    pub fn describe(&self) -> String {
        let h = self.hardware;
        let mut s = self.config.describe();
        let tms = h.num_l2s * h.num_tms;
        s += &format!(
            "# Chip: {} L2 group(s) x {} TM(s) (--num-l2s, --num-TMs) = {tms} TM(s); each TM {} thread processor(s) x {} \
             thread(s) (--num-thread-procs, --threads-per-proc) = {} thread(s); {} hardware threads in all\n",
            h.num_l2s,
            h.num_tms,
            h.thread_procs,
            h.threads_per_proc,
            h.threads_per_tm(),
            h.total_threads()
        );
        match (self.l1_on, self.l2_on) {
            (true, true) => {}
            (false, true) => s += "# L1 off (--l1-off): loads go straight to the L2\n",
            (true, false) => s += "# L2 off (--l2-off): L1 misses go straight to DRAM\n",
            (false, false) => s += "# L1 and L2 off (--l1-off --l2-off): every load goes to DRAM\n",
        }
        s
    }

    /// The next pixel, in pixel order: the thread whose clock is earliest replays `trace`.
    pub fn replay(&mut self, trace: &Trace) {
        let Some(Reverse((clock, id))) = self.free.pop() else {
            unreachable!("the model has at least one thread");
        };
        let tm = id as usize / self.threads_per_tm();
        // The atomicinc(0) that handed out the pixel is the first instruction.
        let start = clock + 1;
        let (mut load_stalls, mut store_waits) = (0u64, 0u64);
        for a in trace.accesses() {
            let at = start + a.before + load_stalls + store_waits;
            if a.store {
                let mut next = at;
                for k in 0..a.words {
                    let accepted = self.hierarchy.store(tm, a.addr.wrapping_add(k), next);
                    store_waits += accepted - next;
                    next = accepted + 1;
                }
            } else {
                let next = self.hierarchy.load_run(tm, a.addr, a.words, at);
                load_stalls += next - at - u64::from(a.words);
            }
        }
        let issued = 1 + trace.instructions();
        let t = &mut self.threads[id as usize];
        t.clock = clock + issued + load_stalls + store_waits;
        t.issued += issued;
        t.load_stalls += load_stalls;
        t.store_waits += store_waits;
        let ops = &mut self.tm_ops[tm];
        ops.merge(&trace.op_counts());
        ops.atomics += 1;
        self.free.push(Reverse((t.clock, id)));
        self.pixels += 1;
    }

    /// A whole-chip barrier (between the passes of a kernel): every thread waits until the
    /// slowest has finished.
    pub fn barrier(&mut self) {
        let end = self.threads.iter().map(|t| t.clock).max().unwrap_or(0);
        for t in &mut self.threads {
            t.barrier_waits += end - t.clock;
            t.clock = end;
        }
        self.free = (0..self.threads.len() as u32).map(|t| Reverse((end, t))).collect();
    }

    /// The numbers of the run so far, each thread having made its last, failing `atomicinc(0)`.
    pub fn report(&self) -> TimingReport {
        let h = &self.hierarchy;
        let per_tm = self.threads_per_tm();
        let num_tms = self.tm_ops.len();
        let num_l2s = self.hardware.num_l2s as usize;
        // The last atomicinc(0) of each thread: one more instruction and cycle.
        let clock = |t: &SimThread| t.clock + 1;

        let mut mix = OpCounts::default();
        let mut stalls = OpCounts::default();
        let mut conflicts = OpCounts::default();
        let mut tm_cycles = Vec::with_capacity(num_tms);
        // What bounded each TM.
        let mut tm_bounds = Vec::with_capacity(num_tms);
        let mut tm_extra = 0;
        for (tm, ops) in self.tm_ops.iter().enumerate() {
            let threads = &self.threads[tm * per_tm..(tm + 1) * per_tm];
            let slowest = threads.iter().max_by_key(|t| clock(t)).expect("a TM has threads");
            let thread_bound = clock(slowest);
            let label = if slowest.load_stalls > slowest.issued { "load latency" } else { "thread issue" };
            let mut bound = (thread_bound, Bound::Threads(label));
            for unit in UnitClass::ALL {
                let width = u64::from(self.config.unit(unit).count.max(1));
                let cycles = ops.units[unit].div_ceil(width);
                if cycles > bound.0 {
                    bound = (cycles, Bound::Unit(unit));
                }
            }
            if self.l1_on {
                let busiest = h.l1(tm).map_or(0, |c| c.busiest_bank_accesses());
                if busiest > bound.0 {
                    bound = (busiest, Bound::L1Bank);
                }
            }
            let extra = (bound.0 - thread_bound) * per_tm as u64;
            tm_extra += extra;
            match bound.1 {
                Bound::Unit(unit) => conflicts.units[unit] += extra,
                Bound::L1Bank => conflicts.loads += extra,
                _ => {}
            }
            mix.merge(ops);
            tm_cycles.push(bound.0);
            tm_bounds.push(bound.1);
        }
        let all_threads = self.threads.len() as u64;
        mix.atomics += all_threads;

        let (slowest_tm, &max_tm) =
            tm_cycles.iter().enumerate().max_by_key(|&(k, c)| (*c, Reverse(k))).expect("at least one TM");
        let mut chip = (max_tm, tm_bounds[slowest_tm]);
        for group in 0..num_l2s {
            if self.l2_on {
                let busiest = h.l2(group).map_or(0, |c| c.busiest_bank_accesses());
                if busiest > chip.0 {
                    chip = (busiest, Bound::L2Bank);
                }
            }
            let dram = h.dram(group);
            let bytes = (dram.read_words + dram.writes) * WORD_BYTES;
            let per_group = f64::from(self.config.memory.bandwidth_bytes_per_cycle.max(1)) / num_l2s as f64;
            let cycles = (bytes as f64 / per_group).ceil() as u64;
            if cycles > chip.0 {
                chip = (cycles, Bound::Dram);
            }
        }
        if mix.atomics > chip.0 {
            chip = (mix.atomics, Bound::GlobalRegisters);
        }
        let cycles = chip.0;
        let beyond = (cycles - max_tm) * all_threads;
        match chip.1 {
            Bound::GlobalRegisters => conflicts.atomics += beyond,
            _ => stalls.loads += beyond,
        }

        let mut issue = IssueStats::default();
        for t in &self.threads {
            issue.issued += t.issued + 1;
            issue.nop_other += t.barrier_waits;
            issue.halted += cycles - clock(t);
            stalls.loads += t.load_stalls;
            conflicts.stores += t.store_waits;
        }
        // The cycles a TM's units or L1 banks, or the chip's memory, added past the threads'
        // own are not halted ones: they were counted as conflicts or stalls above.
        issue.halted -= tm_extra + beyond;

        let mut unit_widths = PerUnit::<u32>::default();
        for unit in UnitClass::ALL {
            unit_widths[unit] = self.config.unit(unit).count;
        }
        let l2_line_words = 1u32 << self.config.l2.log2_line_words.min(31);
        TimingReport {
            num_tms: num_tms as u32,
            threads_per_tm: per_tm as u32,
            num_l2s: num_l2s as u32,
            unit_widths,
            l1_line_words: 1 << self.config.l1.log2_line_words.min(31),
            l2_line_words,
            cycles,
            tm_cycles,
            bound_by: chip.1.name(),
            instruction_mix: mix,
            data_dependence_stalls: stalls,
            resource_conflicts: conflicts,
            issue,
            l1: h.l1_total(),
            l2: (0..num_l2s).map(|g| h.l2_stats(g)).collect(),
            dram_line_reads: h.dram_total().read_words.div_ceil(u64::from(l2_line_words)),
            ..TimingReport::default()
        }
    }
}

/// What set a TM's or the chip's time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Bound {
    Threads(&'static str),
    Unit(UnitClass),
    L1Bank,
    L2Bank,
    Dram,
    GlobalRegisters,
}

impl Bound {
    fn name(self) -> String {
        match self {
            Bound::Threads(label) => label.to_string(),
            Bound::Unit(unit) => format!("{} width", OpClass::Unit(unit).name()),
            Bound::L1Bank => "L1 bank".into(),
            Bound::L2Bank => "L2 bank".into(),
            Bound::Dram => "DRAM bandwidth".into(),
            Bound::GlobalRegisters => "global register file".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::trace::Routine;

    fn shape(num_tms: u32, threads: u32) -> Hardware {
        Hardware { num_l2s: 1, num_tms, thread_procs: threads, threads_per_proc: 1 }
    }

    fn model(num_tms: u32, threads: u32) -> TimingModel {
        TimingModel::new(&MachineConfig::default(), shape(num_tms, threads), true, true, 1 << 20)
    }

    /// A trace of `n` operations of one class.
    fn ops(class: OpClass, n: u64) -> Trace {
        let mut t = Trace::new();
        t.op(class, n);
        t
    }

    fn assert_thread_cycles_add_up(r: &TimingReport) {
        let d = r.derived();
        let sum = r.issue.issued + d.resource_conflicts + d.data_dependence + r.issue.halted + r.issue.nop_other;
        assert_eq!(sum, r.thread_cycles(), "{r:?}");
    }

    #[test]
    fn loads_stall_by_their_latency_beyond_one_cycle() {
        let mut m = model(1, 1);
        let mut t = Trace::new();
        t.load(0, 4); // one line: a DRAM miss, then three L1 hits
        t.op(OpClass::Unit(UnitClass::FpAdd), 5);
        t.load(1000, 1); // another line: a miss
        t.store(2000, 1);
        m.replay(&t);
        // atomicinc + 4 + 5 + 1 + 1 instructions, two misses of 1 + 3 + 100 cycles.
        assert_eq!(m.thread_clocks(), vec![1 + 11 + 2 * 103]);
        let r = m.report();
        assert_eq!(r.cycles, 1 + 11 + 2 * 103 + 1);
        assert_eq!(r.data_dependence_stalls.loads, 2 * 103);
        assert_eq!(r.issue.issued, 13);
        assert_eq!((r.l1.accesses, r.l1.hits, r.l1.misses, r.l1.stores), (6, 3, 3, 1));
        assert_eq!(r.instruction_mix.atomics, 2);
        assert_eq!(r.bound_by, "load latency");
        assert_thread_cycles_add_up(&r);
    }

    #[test]
    fn the_earliest_thread_takes_the_next_pixel() {
        let mut m = model(1, 2);
        m.replay(&ops(OpClass::Other, 99)); // thread 0 busy until 100
        m.replay(&ops(OpClass::Other, 9)); // thread 1 until 10
        m.replay(&ops(OpClass::Other, 9)); // thread 1 again, until 20
        assert_eq!(m.thread_clocks(), vec![100, 20]);
        m.replay(&ops(OpClass::Other, 79)); // thread 1: tie at 100 after this
        m.replay(&ops(OpClass::Other, 0)); // tie: the lower id, thread 0
        assert_eq!(m.thread_clocks(), vec![101, 100]);
        let r = m.report();
        assert_eq!((r.cycles, r.issue.halted), (102, 1));
        assert_thread_cycles_add_up(&r);
    }

    #[test]
    fn a_unit_class_bounds_its_tm_and_the_excess_is_a_resource_conflict() {
        let mut m = model(1, 8);
        for _ in 0..8 {
            m.replay(&ops(OpClass::Unit(UnitClass::FpAdd), 1000));
        }
        let r = m.report();
        // 8000 FPADDs on 2 adders: 4000 cycles; each thread alone takes 1002.
        assert_eq!(r.cycles, 4000);
        assert_eq!(r.bound_by, "FPADD width");
        assert_eq!(r.resource_conflicts.units[UnitClass::FpAdd], (4000 - 1002) * 8);
        assert_eq!(r.issue.halted, 0);
        assert!((r.utilization(UnitClass::FpAdd) - 100.0).abs() < 1e-9);
        assert_thread_cycles_add_up(&r);
    }

    #[test]
    fn the_slowest_tm_sets_the_time_and_finished_threads_halt() {
        let mut m = model(2, 1);
        m.replay(&ops(OpClass::Other, 499)); // TM 0
        m.replay(&ops(OpClass::Other, 99)); // TM 1
        let r = m.report();
        assert_eq!(r.tm_cycles, vec![501, 101]);
        assert_eq!(r.cycles, 501);
        assert_eq!(r.issue.halted, 400);
        assert_eq!(r.bound_by, "thread issue");
        assert_thread_cycles_add_up(&r);
    }

    #[test]
    fn a_barrier_waits_for_the_slowest_thread() {
        let mut m = model(1, 2);
        m.replay(&ops(OpClass::Other, 49));
        m.replay(&ops(OpClass::Other, 9));
        m.barrier();
        assert_eq!(m.thread_clocks(), vec![50, 50]);
        m.replay(&ops(OpClass::Other, 9));
        let r = m.report();
        assert_eq!(r.issue.nop_other, 40);
        assert_eq!(r.cycles, 61);
        assert_thread_cycles_add_up(&r);
    }

    #[test]
    fn memory_bounds_the_chip_past_its_tms() {
        // A DRAM of 1 byte a cycle: 8 threads read 64 lines of 16 words each, 32768 bytes
        // that take 32768 cycles; each thread alone takes 64 · 104 + 2.
        let mut config = MachineConfig::default();
        config.memory.bandwidth_bytes_per_cycle = 1;
        let mut m = TimingModel::new(&config, shape(1, 8), true, true, 1 << 20);
        for thread in 0..8 {
            let mut t = Trace::new();
            for line in 0..64 {
                t.load((thread * 64 + line) * 16, 1);
            }
            m.replay(&t);
        }
        let r = m.report();
        assert_eq!(r.tm_cycles, vec![64 * 104 + 2]);
        assert_eq!(r.cycles, 8 * 64 * 16 * 4);
        assert_eq!(r.bound_by, "DRAM bandwidth");
        assert_eq!(r.dram_line_reads, 8 * 64);
        assert_eq!(r.data_dependence_stalls.loads, 8 * 64 * 103 + (r.cycles - r.tm_cycles[0]) * 8);
        assert_thread_cycles_add_up(&r);
    }

    #[test]
    fn routines_count_their_mix() {
        let mut m = model(1, 1);
        let mut t = Trace::new();
        t.routine(Routine::TriangleTest);
        m.replay(&t);
        let r = m.report();
        assert_eq!(r.instruction_mix.units[UnitClass::FpMul], 27);
        assert_eq!(r.issue.issued, 2 + 69);
        assert_eq!(r.cycles, 2 + 69);
    }

    #[test]
    fn describe_names_the_shape_and_the_caches_off() {
        let m = TimingModel::new(&MachineConfig::default(), shape(4, 32), false, true, 1 << 20);
        let text = m.describe();
        assert!(text.starts_with("# Machine simulated (from built-in default.config)"), "{text}");
        assert!(text.contains("= 4 TM(s)") && text.contains("= 32 thread(s); 128 hardware threads"), "{text}");
        assert!(text.contains("L1 off (--l1-off)"), "{text}");
    }
}
