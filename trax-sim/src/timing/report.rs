//! The report of a timed run, printed the way simtrax prints its own.
//!
//! The timing model fills a [`TimingReport`] with plain counts; this module turns them into
//! the text a simtrax user knows ([`TimingReport::simtrax_text`]) and into JSON (its
//! `Serialize` gives the counts and, under `"derived"`, every figure the text computes from
//! them, so the two always agree).
//!
//! The text follows simtrax's end-of-run report (`main.cc`, `IssueUnit::print`,
//! `L1Cache/L2Cache::PrintStats`): the same section headers, the same order and the same
//! `printf` formats, tabs included. What it leaves out, and why:
//! - the `profile data:` table and the setup/frame time lines: there is no `PROF` instruction
//!   and the host's time says nothing about the chip;
//! - chip area, energy and the USIMM `DRAM stats` block: not modelled.
//!
//! What it adds: a banner saying that the cycles come from a first-order model, the machine's
//! shape, a ` --thread*cycles issuing:` line (so that the five kinds of thread-cycle add up to
//! 100%), the spread of the TMs' cycle counts and what bounded the time.
//!
//! # How to read it
//!
//! Every cycle, each hardware thread of each TM is in exactly one of these states, and the
//! report counts them in *thread-cycles* (one thread for one cycle):
//! - **issuing** an instruction;
//! - waiting on a **data dependence**: its next instruction reads a register whose value is
//!   not ready yet, because the instruction producing it has not finished (a load that missed
//!   in the L1 and waits on the L2 or DRAM, a 16-cycle inverse square root, ...). The report
//!   charges the wait to the *producing* operation, so `LOAD` at the top of that table means
//!   "threads mostly wait on memory";
//! - blocked by a **resource conflict**: its instruction is ready but every unit of that
//!   class in the TM has already been taken this cycle (two FPADDs per cycle with
//!   `default.config`, or an L1 bank already busy for a `LOAD`);
//! - **halted**: it has finished and waits for the rest of the chip;
//! - **NOP/other**: cycles spent on no-ops and similar.

use std::fmt::Write as _;
use std::ops::{Index, IndexMut};

use serde::Serialize;
use serde::ser::{SerializeMap, SerializeStruct, Serializer};

use super::{CacheStats, UnitClass};

/// Bytes in one word of global memory (the bandwidth formulas count words).
pub const WORD_BYTES: u64 = 4;

/// The clock simtrax assumes for its bandwidth and FPS figures.
pub const DEFAULT_CLOCK_MHZ: u32 = 1000;

/// One value per functional-unit class. Serialized as a map from the config-file name
/// (`"FPADD"`, `"FPMUL"`, ...) to the value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerUnit<T>(pub [T; UnitClass::COUNT]);

impl<T: Default + Copy> Default for PerUnit<T> {
    fn default() -> Self {
        PerUnit([T::default(); UnitClass::COUNT])
    }
}

impl<T> Index<UnitClass> for PerUnit<T> {
    type Output = T;
    fn index(&self, unit: UnitClass) -> &T {
        &self.0[unit.index()]
    }
}

impl<T> IndexMut<UnitClass> for PerUnit<T> {
    fn index_mut(&mut self, unit: UnitClass) -> &mut T {
        &mut self.0[unit.index()]
    }
}

impl<T: Serialize> Serialize for PerUnit<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(UnitClass::COUNT))?;
        for unit in UnitClass::ALL {
            map.serialize_entry(unit.config_name(), &self[unit])?;
        }
        map.end()
    }
}

impl PerUnit<u32> {
    /// The unit counts (issues per cycle per TM) of simtrax's `default.config`: FPADD 2 and
    /// one of everything else, DEBUG 100; FPDIV follows FPINV.
    pub fn default_config() -> Self {
        let mut w = PerUnit([1; UnitClass::COUNT]);
        w[UnitClass::FpAdd] = 2;
        w[UnitClass::Debug] = 100;
        w
    }
}

/// A row of the instruction tables: a functional-unit class, or one of the operations that do
/// not run on a functional unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpClass {
    /// An operation on a functional unit; its row is named as in a config file (`FPADD`,
    /// `FPMUL`, `BLT`, ...).
    Unit(UnitClass),
    /// A global-memory load through the L1 (simtrax's `LOAD`).
    Load,
    /// A global-memory store, written around the L1 (simtrax's `STORE`).
    Store,
    /// An operation on the global register file (simtrax's `ATOMIC_INC`, the commonest of
    /// them; `atomicdec` and global register reads and sets count here too).
    Atomic,
    /// Anything else: register moves, immediates, the thread-local stack (simtrax's `MOV`,
    /// `LOADIMM`, local-store ops, ...). The row is named `OTHER`.
    Other,
}

impl OpClass {
    pub const COUNT: usize = UnitClass::COUNT + 4;

    /// Every row, in the order the tables print them: the units in config-file order, then
    /// `LOAD`, `STORE`, `ATOMIC_INC`, `OTHER`.
    pub const ALL: [OpClass; OpClass::COUNT] = {
        let mut all = [OpClass::Other; OpClass::COUNT];
        let mut i = 0;
        while i < UnitClass::COUNT {
            all[i] = OpClass::Unit(UnitClass::ALL[i]);
            i += 1;
        }
        all[UnitClass::COUNT] = OpClass::Load;
        all[UnitClass::COUNT + 1] = OpClass::Store;
        all[UnitClass::COUNT + 2] = OpClass::Atomic;
        all
    };

    /// The row's position in [`OpClass::ALL`].
    pub const fn index(self) -> usize {
        match self {
            OpClass::Unit(u) => u as usize,
            OpClass::Load => UnitClass::COUNT,
            OpClass::Store => UnitClass::COUNT + 1,
            OpClass::Atomic => UnitClass::COUNT + 2,
            OpClass::Other => UnitClass::COUNT + 3,
        }
    }

    /// The row's name, as a simtrax user knows it.
    pub fn name(self) -> &'static str {
        match self {
            OpClass::Unit(u) => u.config_name(),
            OpClass::Load => "LOAD",
            OpClass::Store => "STORE",
            OpClass::Atomic => "ATOMIC_INC",
            OpClass::Other => "OTHER",
        }
    }
}

/// A count per [`OpClass`]: used for the instruction mix, the data-dependence stalls and the
/// resource conflicts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct OpCounts {
    /// Operations on each functional-unit class.
    pub units: PerUnit<u64>,
    /// `LOAD`: global loads.
    pub loads: u64,
    /// `STORE`: global stores.
    pub stores: u64,
    /// `ATOMIC_INC`: global-register-file operations.
    pub atomics: u64,
    /// `OTHER`: everything else.
    pub other: u64,
}

impl OpCounts {
    pub fn get(&self, class: OpClass) -> u64 {
        match class {
            OpClass::Unit(u) => self.units[u],
            OpClass::Load => self.loads,
            OpClass::Store => self.stores,
            OpClass::Atomic => self.atomics,
            OpClass::Other => self.other,
        }
    }

    pub fn get_mut(&mut self, class: OpClass) -> &mut u64 {
        match class {
            OpClass::Unit(u) => &mut self.units[u],
            OpClass::Load => &mut self.loads,
            OpClass::Store => &mut self.stores,
            OpClass::Atomic => &mut self.atomics,
            OpClass::Other => &mut self.other,
        }
    }

    pub fn add(&mut self, class: OpClass, n: u64) {
        *self.get_mut(class) += n;
    }

    pub fn total(&self) -> u64 {
        OpClass::ALL.iter().map(|&c| self.get(c)).sum()
    }

    /// Adds every row of `other` into `self` (to sum the TMs).
    pub fn merge(&mut self, other: &OpCounts) {
        for c in OpClass::ALL {
            self.add(c, other.get(c));
        }
    }
}

/// The thread-cycles that are not charged to a row of the stall and conflict tables.
///
/// The chip has `threads_per_tm × num_tms × cycles` thread-cycles in all. Each is exactly one
/// of: `issued`, a resource conflict, a data dependence, `halted` or `nop_other`; the first
/// and the last three are counted here, the conflicts and dependences by class in
/// [`TimingReport::resource_conflicts`] and [`TimingReport::data_dependence_stalls`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct IssueStats {
    /// Thread-cycles in which a thread issued an instruction (one instruction a thread a
    /// cycle at most).
    pub issued: u64,
    /// Fetches refused because the instruction-cache bank had served its two fetches this
    /// cycle. The model has no instruction cache, so it leaves this at 0; the line is printed
    /// because simtrax prints it.
    pub icache_conflicts: u64,
    /// Thread-cycles of threads that have finished. A thread of a TM that finishes before
    /// the slowest TM counts as halted until the chip finishes.
    pub halted: u64,
    /// Thread-cycles spent on no-ops and the like, which simtrax does not count as issued.
    pub nop_other: u64,
}

/// The numbers of one timed run, filled by the timing model.
///
/// All counts are summed over the whole chip unless a field says otherwise. Build one with
/// `TimingReport { .., ..Default::default() }`; the text is [`TimingReport::simtrax_text`],
/// the JSON its `Serialize` (the fields, plus a `"derived"` object holding
/// [`TimingReport::derived`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TimingReport {
    // --- The machine ---
    /// Thread Multiprocessors on the whole chip (simtrax's `--num-TMs` × `--num-l2s`).
    pub num_tms: u32,
    /// Hardware threads in each TM (simtrax's `--num-thread-procs` × `--threads-per-proc`).
    pub threads_per_tm: u32,
    /// L2 caches; each serves `num_tms / num_l2s` TMs.
    pub num_l2s: u32,
    /// The clock the bandwidth and FPS figures assume, in MHz (simtrax: 1000).
    pub clock_mhz: u32,
    /// Units of each class in one TM: the `count` of a config line, which is also how many
    /// operations of that class a TM can issue per cycle (units are fully pipelined).
    pub unit_widths: PerUnit<u32>,
    /// Words in an L1 line (`2^log2_line_words` of the config's `L1` line).
    pub l1_line_words: u32,
    /// Words in an L2 line.
    pub l2_line_words: u32,

    // --- Time ---
    /// Cycles of the whole run: the chip is done when its slowest TM is, so this is the
    /// largest of [`TimingReport::tm_cycles`].
    pub cycles: u64,
    /// Cycles each TM took, TM 0 first.
    pub tm_cycles: Vec<u64>,
    /// What set the time of the slowest TM, in a few words: `"thread issue"` (threads issue
    /// one instruction a cycle and the work simply took that long), `"FPADD width"` (a unit
    /// class ran out of units), `"L1 bank"`, `"L2 bank"`, `"DRAM bandwidth"`, ...
    pub bound_by: String,

    // --- Instructions ---
    /// The dynamic instruction mix: operations executed, by class. An operation that takes a
    /// slot on two units (a fused multiply-add takes an FPMUL and an FPADD slot) counts on
    /// both, so this total can exceed [`IssueStats::issued`].
    pub instruction_mix: OpCounts,
    /// Data-dependence stall thread-cycles, by the class of the operation whose result was
    /// late.
    pub data_dependence_stalls: OpCounts,
    /// Resource-conflict thread-cycles, by the class of the operation that found no free
    /// unit. L1 bank conflicts count under `LOAD` (and `STORE`), as in simtrax.
    pub resource_conflicts: OpCounts,
    /// The other kinds of thread-cycle.
    pub issue: IssueStats,

    // --- Memory ---
    /// The L1 data caches' counters, summed over all TMs.
    pub l1: CacheStats,
    /// Each L2's counters, L2 0 first.
    pub l2: Vec<CacheStats>,
    /// Lines read from DRAM into the L2s (for the memory-to-L2 bandwidth).
    pub dram_line_reads: u64,
}

impl Default for TimingReport {
    fn default() -> Self {
        TimingReport {
            num_tms: 0,
            threads_per_tm: 0,
            num_l2s: 0,
            clock_mhz: DEFAULT_CLOCK_MHZ,
            unit_widths: PerUnit::default(),
            l1_line_words: 0,
            l2_line_words: 0,
            cycles: 0,
            tm_cycles: Vec::new(),
            bound_by: String::new(),
            instruction_mix: OpCounts::default(),
            data_dependence_stalls: OpCounts::default(),
            resource_conflicts: OpCounts::default(),
            issue: IssueStats::default(),
            l1: CacheStats::default(),
            l2: Vec::new(),
            dram_line_reads: 0,
        }
    }
}

/// Every figure the report computes from the counts, as the text prints it (JSON's
/// `"derived"`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DerivedFigures {
    /// Frames per second at the clock: `clock / cycles` (`1e9 / cycles` at 1000 MHz).
    pub fps: f64,
    /// All thread-cycles of the run: `threads_per_tm × num_tms × cycles`.
    pub thread_cycles: u64,
    /// Threads issuing in an average cycle, over the whole chip: `issued / cycles`. (simtrax
    /// adds up each TM's `issued / (its cycles + 1)`; the two agree when the TMs finish
    /// together, up to that one cycle.)
    pub avg_threads_issuing: f64,
    /// The share of the chip's threads issuing in an average cycle, in percent. (simtrax's
    /// source prints this line as a fraction, `%.2f`; this report prints the percentage, with
    /// a `%` sign.)
    pub issue_rate_percent: f64,
    /// The percentages of [`DerivedFigures::thread_cycles`] below add up to 100 when the
    /// model accounts for every thread-cycle.
    pub issuing_percent: f64,
    pub icache_conflicts_percent: f64,
    /// Total of [`TimingReport::resource_conflicts`].
    pub resource_conflicts: u64,
    pub resource_conflicts_percent: f64,
    /// Total of [`TimingReport::data_dependence_stalls`].
    pub data_dependence: u64,
    pub data_dependence_percent: f64,
    pub halted_percent: f64,
    pub nop_other_percent: f64,
    /// Per unit class, the percentage of its issue slots used: see [`utilization_percent`].
    pub utilization_percent: PerUnit<f64>,
    /// L1 hits / L1 accesses (stores count as accesses that miss).
    pub l1_hit_rate: f64,
    /// Each L2's hits / accesses.
    pub l2_hit_rates: Vec<f64>,
    /// GB/s from the L1s into registers: `L1 accesses × 4 bytes / cycles`.
    pub l1_to_register_gbs: f64,
    /// GB/s from the L2s into the L1s: `L1 bus transfers × 4 × L1 line words / cycles`.
    pub l2_to_l1_gbs: f64,
    /// GB/s from DRAM into the L2s: `DRAM line reads × 4 × L2 line words / cycles`.
    pub memory_to_l2_gbs: f64,
}

/// `n / d`, or 0 when that is not a finite number (0 cycles, 0 accesses, ...), so the report
/// never prints NaN or inf.
fn ratio(n: f64, d: f64) -> f64 {
    let r = n / d;
    if r.is_finite() { r } else { 0.0 }
}

/// `100 · n / d`, or 0 when `d` is 0.
fn percent(n: u64, d: u64) -> f64 {
    ratio(100.0 * n as f64, d as f64)
}

/// The module utilization of one unit class: the percentage of its issue slots that were
/// used, `ops / (width × cycles × num_tms) · 100`. A class has `width` units in each of
/// `num_tms` TMs and each unit takes one operation a cycle, so 100 means every unit of the
/// class started an operation every cycle of the run. 0 when there are no slots.
///
/// The timing model should use this too, so that the utilization it reasons with is the one
/// the report prints.
pub fn utilization_percent(ops: u64, width: u32, cycles: u64, num_tms: u32) -> f64 {
    ratio(100.0 * ops as f64, width as f64 * cycles as f64 * num_tms as f64)
}

/// The name simtrax's `Module Utilization` table gives a unit class (`ReadConfig.cc`).
pub fn module_name(unit: UnitClass) -> &'static str {
    match unit {
        UnitClass::FpAdd => "FP AddSub",
        UnitClass::FpMin => "FP MinMax",
        UnitClass::FpCmp => "FP Compare",
        UnitClass::IntAdd => "Int AddSub",
        UnitClass::FpMul => "FP Mul",
        UnitClass::IntMul => "Int Mul",
        UnitClass::FpInv => "FP InvSqrt",
        UnitClass::FpDiv => "FP Div",
        UnitClass::Conv => "Conversion Unit",
        UnitClass::Blt => "Branch Unit",
        UnitClass::Bitwise => "Bitwise Ops",
        UnitClass::Debug => "Debug Unit",
    }
}

impl TimingReport {
    /// All thread-cycles of the run: every thread of every TM, for every cycle of the chip.
    pub fn thread_cycles(&self) -> u64 {
        (self.threads_per_tm as u64).saturating_mul(self.num_tms as u64).saturating_mul(self.cycles)
    }

    /// The module utilization of one unit class, in percent (see [`utilization_percent`]).
    pub fn utilization(&self, unit: UnitClass) -> f64 {
        utilization_percent(self.instruction_mix.units[unit], self.unit_widths[unit], self.cycles, self.num_tms)
    }

    /// Bytes a cycle to GB/s at the report's clock.
    fn gbs(&self, bytes: u64) -> f64 {
        ratio(bytes as f64, self.cycles as f64) * self.clock_mhz as f64 / 1000.0
    }

    /// Every figure the text prints that is not a plain count.
    pub fn derived(&self) -> DerivedFigures {
        let tc = self.thread_cycles();
        let resource_conflicts = self.resource_conflicts.total();
        let data_dependence = self.data_dependence_stalls.total();
        let avg_threads_issuing = ratio(self.issue.issued as f64, self.cycles as f64);
        let threads = self.threads_per_tm as f64 * self.num_tms as f64;
        let mut utilization = PerUnit::<f64>::default();
        for unit in UnitClass::ALL {
            utilization[unit] = self.utilization(unit);
        }
        DerivedFigures {
            fps: ratio(self.clock_mhz as f64 * 1e6, self.cycles as f64),
            thread_cycles: tc,
            avg_threads_issuing,
            issue_rate_percent: 100.0 * ratio(avg_threads_issuing, threads),
            issuing_percent: percent(self.issue.issued, tc),
            icache_conflicts_percent: percent(self.issue.icache_conflicts, tc),
            resource_conflicts,
            resource_conflicts_percent: percent(resource_conflicts, tc),
            data_dependence,
            data_dependence_percent: percent(data_dependence, tc),
            halted_percent: percent(self.issue.halted, tc),
            nop_other_percent: percent(self.issue.nop_other, tc),
            utilization_percent: utilization,
            l1_hit_rate: self.l1.hit_rate(),
            l2_hit_rates: self.l2.iter().map(CacheStats::hit_rate).collect(),
            l1_to_register_gbs: self.gbs(self.l1.accesses.saturating_mul(WORD_BYTES)),
            l2_to_l1_gbs: self
                .gbs(self.l1.bus_transfers.saturating_mul(WORD_BYTES).saturating_mul(self.l1_line_words as u64)),
            memory_to_l2_gbs: self
                .gbs(self.dram_line_reads.saturating_mul(WORD_BYTES).saturating_mul(self.l2_line_words as u64)),
        }
    }

    /// The report as simtrax prints it at the end of a run (see the module documentation for
    /// what it leaves out and adds). Every line ends in `\n`.
    pub fn simtrax_text(&self) -> String {
        let d = self.derived();
        let mut s = String::new();

        // Banner: what these numbers are.
        let _ = writeln!(
            s,
            "Timing: a first-order model of TRaX, not a cycle-accurate simulation. Cycles come from operation counts per"
        );
        let _ = writeln!(
            s,
            "unit class, loads through the L1/L2 cache model, and chip time = the slowest TM. No area, energy or DRAM stats."
        );
        let _ = writeln!(
            s,
            "Counted: the intrinsics, trax-sim's routines (camera rays, traversal steps, box and triangle tests) and every"
        );
        let _ = writeln!(
            s,
            "global load and store. Not counted: the kernel's own arithmetic (shading, sampling), which the model cannot see."
        );
        let _ = writeln!(
            s,
            "Machine: {} TMs x {} threads, {} L2{}, {}MHz clock",
            self.num_tms,
            self.threads_per_tm,
            self.num_l2s,
            if self.num_l2s == 1 { "" } else { "s" },
            self.clock_mhz
        );

        let _ = writeln!(s, "System-wide instruction stats (sum/average of all cores):");
        // Each table prints only its non-zero rows, each with its share of the table's total.
        let table = |s: &mut String, counts: &OpCounts| {
            let total = counts.total();
            for c in OpClass::ALL {
                let n = counts.get(c);
                if n != 0 {
                    let _ = writeln!(s, "   {:<12}\t{}\t({:.3} %)", c.name(), n, percent(n, total));
                }
            }
        };
        let _ = writeln!(s, "Data dependence stalls (caused by):");
        table(&mut s, &self.data_dependence_stalls);
        let _ = writeln!(s, "Number of thread-cycles resource conflicts found when issuing:");
        table(&mut s, &self.resource_conflicts);
        let _ = writeln!(s, "Dynamic Instruction Mix: ({} total)", self.instruction_mix.total());
        table(&mut s, &self.instruction_mix);

        let _ = writeln!(s, "Issue statistics:");
        let _ = writeln!(s, " --Average #threads Issuing each cycle: {:.4}", d.avg_threads_issuing);
        let _ = writeln!(s, " --Issue Rate: {:.2}%", d.issue_rate_percent);
        let _ =
            writeln!(s, " --iCache conflicts: {} ({:.6}%)", self.issue.icache_conflicts, d.icache_conflicts_percent);
        let _ = writeln!(s, " --thread*cycles issuing: {} ({:.6}%)", self.issue.issued, d.issuing_percent);
        let _ = writeln!(
            s,
            " --thread*cycles of resource conflicts: {} ({:.6}%)",
            d.resource_conflicts, d.resource_conflicts_percent
        );
        let _ = writeln!(
            s,
            " --thread*cycles of data dependence: {} ({:.6}%)",
            d.data_dependence, d.data_dependence_percent
        );
        let _ = writeln!(s, " --thread*cycles halted: {} ({:.6}%)", self.issue.halted, d.halted_percent);
        let _ =
            writeln!(s, " --thread*cycles of issue NOP/other: {} ({:.6}%)", self.issue.nop_other, d.nop_other_percent);

        // simtrax lists the modules that did something.
        let _ = writeln!(s, "Module Utilization");
        let _ = writeln!(s);
        for unit in UnitClass::ALL {
            let u = d.utilization_percent[unit];
            if u > 0.0 {
                let _ = writeln!(s, "\t{:>20}:  {:6.2}", module_name(unit), u);
            }
        }
        let _ = writeln!(s);

        let _ = writeln!(s, "System-wide L1 stats (sum of all TMs):");
        let _ = writeln!(s, "L1 accesses: \t{}", self.l1.accesses);
        let _ = writeln!(s, "L1 hits: \t{}", self.l1.hits);
        let _ = writeln!(s, "L1 misses: \t{}", self.l1.misses);
        let _ = writeln!(s, "L1 bank conflicts: \t{}", self.l1.bank_conflicts);
        let _ = writeln!(s, "L1 stores: \t{}", self.l1.stores);
        let _ = writeln!(s, "L1 hit rate: \t{:.6}", d.l1_hit_rate);
        let _ = writeln!(s, "Hit under miss: {}", self.l1.hit_under_miss);
        let _ = writeln!(s, "L2 -> L1 bus transfers: {}", self.l1.bus_transfers);
        let _ = writeln!(s);

        for (k, (l2, rate)) in self.l2.iter().zip(&d.l2_hit_rates).enumerate() {
            let _ = writeln!(s, " -= L2 #{k} =-");
            let _ = writeln!(s, "L2 accesses: \t{}", l2.accesses);
            let _ = writeln!(s, "L2 hits: \t{}", l2.hits);
            let _ = writeln!(s, "L2 misses: \t{}", l2.misses);
            let _ = writeln!(s, "L2 stores: \t{}", l2.stores);
            let _ = writeln!(s, "L2 bank conflicts: \t{}", l2.bank_conflicts);
            let _ = writeln!(s, "L2 hit rate: \t{rate:.6}");
            let _ = writeln!(s, "L2 memory faults: {}", l2.memory_faults);
            let _ = writeln!(s);
        }

        let _ = writeln!(s, "Bandwidth numbers for {}MHz clock (GB/s):", self.clock_mhz);
        let _ = writeln!(s, "   L1 to register bandwidth: \t {:.6}", d.l1_to_register_gbs);
        let _ = writeln!(s, "   L2 to L1 bandwidth: \t\t {:.6}", d.l2_to_l1_gbs);
        let _ = writeln!(s, "   memory to L2 bandwidth: \t {:.6}", d.memory_to_l2_gbs);
        let _ = writeln!(s);

        let _ = writeln!(s, "FPS Statistics:");
        let _ = writeln!(s, "   Total clock cycles: \t\t {}", self.cycles);
        let _ = writeln!(s, "   FPS assuming {}MHz clock: \t {:.4}", self.clock_mhz, d.fps);
        if let (Some(min), Some(max)) = (self.tm_cycles.iter().min(), self.tm_cycles.iter().max()) {
            let mean = ratio(self.tm_cycles.iter().sum::<u64>() as f64, self.tm_cycles.len() as f64);
            let _ = writeln!(s, "   TM cycles (fastest / mean / slowest): \t {min} / {mean:.1} / {max}");
        }
        let bound = if self.bound_by.is_empty() { "(not given)" } else { self.bound_by.as_str() };
        let _ = writeln!(s, "   Time bounded by: \t {bound}");
        s
    }
}

/// The fields by their Rust names, then `"derived"`: [`TimingReport::derived`], so that the
/// JSON carries the same hit rates, percentages and bandwidths as the text.
impl Serialize for TimingReport {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        // No `..`: a field added to the struct and forgotten here does not compile.
        let TimingReport {
            num_tms,
            threads_per_tm,
            num_l2s,
            clock_mhz,
            unit_widths,
            l1_line_words,
            l2_line_words,
            cycles,
            tm_cycles,
            bound_by,
            instruction_mix,
            data_dependence_stalls,
            resource_conflicts,
            issue,
            l1,
            l2,
            dram_line_reads,
        } = self;
        let mut st = s.serialize_struct("TimingReport", 18)?;
        st.serialize_field("num_tms", num_tms)?;
        st.serialize_field("threads_per_tm", threads_per_tm)?;
        st.serialize_field("num_l2s", num_l2s)?;
        st.serialize_field("clock_mhz", clock_mhz)?;
        st.serialize_field("unit_widths", unit_widths)?;
        st.serialize_field("l1_line_words", l1_line_words)?;
        st.serialize_field("l2_line_words", l2_line_words)?;
        st.serialize_field("cycles", cycles)?;
        st.serialize_field("tm_cycles", tm_cycles)?;
        st.serialize_field("bound_by", bound_by)?;
        st.serialize_field("instruction_mix", instruction_mix)?;
        st.serialize_field("data_dependence_stalls", data_dependence_stalls)?;
        st.serialize_field("resource_conflicts", resource_conflicts)?;
        st.serialize_field("issue", issue)?;
        st.serialize_field("l1", l1)?;
        st.serialize_field("l2", l2)?;
        st.serialize_field("dram_line_reads", dram_line_reads)?;
        st.serialize_field("derived", &self.derived())?;
        st.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small run whose figures are easy to work out by hand: 2 TMs of 4 threads, 1250
    /// cycles, so 10 000 thread-cycles.
    fn hand_made() -> TimingReport {
        let units = |pairs: &[(UnitClass, u64)]| {
            let mut u = PerUnit::default();
            for &(unit, n) in pairs {
                u[unit] = n;
            }
            u
        };
        use UnitClass::*;
        let mix = OpCounts {
            units: units(&[(FpAdd, 1200), (FpMul, 700), (IntAdd, 500), (Blt, 300), (FpInv, 40)]),
            loads: 400,
            stores: 10,
            atomics: 20,
            other: 130,
        };
        let stalls = OpCounts { units: units(&[(FpAdd, 300), (FpInv, 200)]), loads: 1500, ..OpCounts::default() };
        let conflicts = OpCounts { units: units(&[(FpAdd, 400)]), loads: 100, atomics: 20, ..OpCounts::default() };

        TimingReport {
            num_tms: 2,
            threads_per_tm: 4,
            num_l2s: 1,
            clock_mhz: 1000,
            unit_widths: PerUnit::default_config(),
            l1_line_words: 16,
            l2_line_words: 16,
            cycles: 1250,
            tm_cycles: vec![1250, 1000],
            bound_by: "L1 bank".into(),
            instruction_mix: mix,
            data_dependence_stalls: stalls,
            resource_conflicts: conflicts,
            issue: IssueStats { issued: 3000, icache_conflicts: 0, halted: 4000, nop_other: 480 },
            l1: CacheStats {
                accesses: 410,
                hits: 300,
                misses: 110,
                bank_conflicts: 100,
                stores: 10,
                hit_under_miss: 40,
                bus_transfers: 60,
                memory_faults: 0,
            },
            l2: vec![CacheStats {
                accesses: 70,
                hits: 45,
                misses: 25,
                bank_conflicts: 3,
                stores: 10,
                hit_under_miss: 0,
                bus_transfers: 15,
                memory_faults: 0,
            }],
            dram_line_reads: 15,
        }
    }

    /// The line of `text` that starts with `prefix`.
    fn line<'a>(text: &'a str, prefix: &str) -> &'a str {
        text.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no line starts with {prefix:?}"))
    }

    #[test]
    fn op_class_rows_are_in_table_order_with_simtrax_names() {
        let names: Vec<_> = OpClass::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names[0], "FPADD");
        assert_eq!(names[UnitClass::COUNT - 1], "DEBUG");
        assert_eq!(&names[UnitClass::COUNT..], ["LOAD", "STORE", "ATOMIC_INC", "OTHER"]);
        let mut c = OpCounts::default();
        for (k, class) in OpClass::ALL.into_iter().enumerate() {
            assert_eq!(class.index(), k);
            c.add(class, k as u64 + 1);
            assert_eq!(c.get(class), k as u64 + 1);
        }
        assert_eq!(c.total(), (1..=OpClass::COUNT as u64).sum::<u64>());
    }

    #[test]
    fn utilization_is_ops_over_slots() {
        // 1200 FPADDs, 2 adders a TM, 2 TMs, 1250 cycles: 1200 / 5000 = 24 %.
        assert_eq!(utilization_percent(1200, 2, 1250, 2), 24.0);
        assert_eq!(utilization_percent(5, 0, 1250, 2), 0.0);
        assert_eq!(utilization_percent(5, 1, 0, 2), 0.0);
        let text = hand_made().simtrax_text();
        assert_eq!(line(text.split("Module Utilization").nth(1).unwrap(), "\t"), "\t           FP AddSub:   24.00");
        assert!(text.contains("\t              FP Mul:   28.00\n")); // 700 / 2500
        assert!(text.contains("\t          Int AddSub:   20.00\n")); // 500 / 2500
        assert!(text.contains("\t         Branch Unit:   12.00\n")); // 300 / 2500
        assert!(text.contains("\t          FP InvSqrt:    1.60\n")); // 40 / 2500
        assert!(!text.contains("FP MinMax"), "unused modules are not listed");
    }

    #[test]
    fn hit_rates_fps_and_bandwidth() {
        let text = hand_made().simtrax_text();
        // 300 / 410 = 0.7317073...; 45 / 70 = 0.6428571...
        assert_eq!(line(&text, "L1 hit rate:"), "L1 hit rate: \t0.731707");
        assert_eq!(line(&text, "L2 hit rate:"), "L2 hit rate: \t0.642857");
        // 1e9 / 1250 cycles.
        assert_eq!(line(&text, "   FPS assuming"), "   FPS assuming 1000MHz clock: \t 800000.0000");
        // 410 accesses · 4 B / 1250 cycles; 60 lines · 4 B · 16 words / 1250; 15 · 4 · 16 / 1250.
        assert_eq!(line(&text, "   L1 to register"), "   L1 to register bandwidth: \t 1.312000");
        assert_eq!(line(&text, "   L2 to L1"), "   L2 to L1 bandwidth: \t\t 3.072000");
        assert_eq!(line(&text, "   memory to L2"), "   memory to L2 bandwidth: \t 0.768000");

        // %.4lf with digits to round.
        let r = TimingReport { cycles: 7, ..TimingReport::default() };
        assert_eq!(line(&r.simtrax_text(), "   FPS assuming"), "   FPS assuming 1000MHz clock: \t 142857142.8571");
    }

    #[test]
    fn issue_statistics() {
        let text = hand_made().simtrax_text();
        // 3000 instructions over 1250 cycles; 2.4 of 8 threads.
        assert_eq!(line(&text, " --Average"), " --Average #threads Issuing each cycle: 2.4000");
        assert_eq!(line(&text, " --Issue Rate"), " --Issue Rate: 30.00%");
        // Shares of 10 000 thread-cycles; the conflict and stall totals are the tables' sums.
        assert_eq!(line(&text, " --thread*cycles issuing"), " --thread*cycles issuing: 3000 (30.000000%)");
        assert_eq!(
            line(&text, " --thread*cycles of resource"),
            " --thread*cycles of resource conflicts: 520 (5.200000%)"
        );
        assert_eq!(line(&text, " --thread*cycles of data"), " --thread*cycles of data dependence: 2000 (20.000000%)");
        assert_eq!(line(&text, " --thread*cycles halted"), " --thread*cycles halted: 4000 (40.000000%)");
        assert_eq!(line(&text, " --thread*cycles of issue"), " --thread*cycles of issue NOP/other: 480 (4.800000%)");
        let d = hand_made().derived();
        let sum = d.issuing_percent
            + d.icache_conflicts_percent
            + d.resource_conflicts_percent
            + d.data_dependence_percent
            + d.halted_percent
            + d.nop_other_percent;
        assert!((sum - 100.0).abs() < 1e-9);
    }

    #[test]
    fn tables_list_non_zero_rows_with_their_share() {
        let text = hand_made().simtrax_text();
        assert!(text.contains("Data dependence stalls (caused by):\n   FPADD       \t300\t(15.000 %)\n   FPINV       \t200\t(10.000 %)\n   LOAD        \t1500\t(75.000 %)\nNumber of"));
        assert!(text.contains("Dynamic Instruction Mix: (3300 total)\n   FPADD       \t1200\t(36.364 %)\n"));
        assert!(text.contains("   ATOMIC_INC  \t20\t(3.846 %)\n")); // 20 of 520 conflicts
        assert!(!text.contains("FPMIN"));
    }

    #[test]
    fn a_zero_report_prints_no_nan_or_inf() {
        for r in [
            TimingReport::default(),
            TimingReport {
                num_tms: 1,
                threads_per_tm: 1,
                num_l2s: 1,
                unit_widths: PerUnit::default_config(),
                tm_cycles: vec![0],
                l2: vec![CacheStats::default()],
                ..TimingReport::default()
            },
        ] {
            let text = r.simtrax_text();
            assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
            assert!(text.contains("FPS assuming 1000MHz clock: \t 0.0000\n"));
            let json = serde_json::to_string(&r).unwrap();
            assert!(!json.contains("null"), "{json}");
        }
    }

    #[test]
    fn json_carries_the_numbers_of_the_text() {
        let r = hand_made();
        let text = r.simtrax_text();
        let json: serde_json::Value = serde_json::to_value(&r).unwrap();
        let number = |l: &str| l.rsplit(['\t', ' ']).next().unwrap().parse::<f64>().unwrap();

        assert_eq!(json["cycles"].as_u64().unwrap() as f64, number(line(&text, "   Total clock cycles:")));
        let l1 = json["derived"]["l1_hit_rate"].as_f64().unwrap();
        assert!((l1 - number(line(&text, "L1 hit rate:"))).abs() < 1e-6);
        assert_eq!(l1, json["l1"]["hits"].as_f64().unwrap() / json["l1"]["accesses"].as_f64().unwrap());
        let l2 = json["derived"]["l2_hit_rates"][0].as_f64().unwrap();
        assert!((l2 - number(line(&text, "L2 hit rate:"))).abs() < 1e-6);
        let fps = json["derived"]["fps"].as_f64().unwrap();
        assert!((fps - number(line(&text, "   FPS assuming"))).abs() < 1e-4);
        assert_eq!(json["unit_widths"]["FPADD"], 2);
        assert_eq!(json["instruction_mix"]["units"]["FPMUL"], 700);
        assert_eq!(json["instruction_mix"]["loads"], 400);
        assert_eq!(json["derived"]["utilization_percent"]["FPADD"], 24.0);
        assert_eq!(json["bound_by"], "L1 bank");
    }

    #[test]
    fn simtrax_text_snapshot() {
        insta::assert_snapshot!(hand_made().simtrax_text());
    }
}
