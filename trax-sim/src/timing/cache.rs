//! The data caches: one [`Cache`] per L1 (one a TM) and per L2 (one an L2 group), composed into a
//! [`Hierarchy`] with DRAM behind them at a fixed latency.
//!
//! # What the hardware does
//!
//! A **cache** keeps copies of recently used memory close to the threads, so a load that finds
//! its word there (a *hit*) takes a few cycles instead of the hundred that DRAM takes. Memory
//! moves in **lines** of `2^log2_line_words` consecutive words (16 words, 64 bytes, in
//! `default.config`): a miss brings the whole line, so the next 15 words of a sequential walk hit.
//!
//! A **direct-mapped** cache has exactly one place for each line: line number `addr >> log2_line`
//! goes to slot (*index*) `line % lines`, and the slot remembers which line it holds (the *tag*).
//! Two lines with the same index evict each other even when the rest of the cache is empty; that
//! is a *conflict miss*. TRaX's L1 and L2 are both direct-mapped.
//!
//! A cache is split into **banks**, word-interleaved: word `addr` lives in bank `addr % banks`.
//! Each bank serves **one access per cycle**, so four threads reading four consecutive words in
//! the same cycle are served together by a 4-bank cache, while two threads reading words 0 and 4
//! collide in bank 0 and one of them waits a cycle: a *bank conflict*.
//!
//! **Hit under miss**: after a miss, the line takes a while to arrive. A load of the same line
//! (any word of it) during that time does not send a second request: it waits for the line
//! already on its way and is ready when that fill is, the job of an MSHR (miss status holding
//! register) in a real design. simtrax counts these loads as misses and also as "Hit under miss".
//!
//! **Stores are write-around, no-allocate**: a store goes past the cache to the next level and
//! on to memory, and does not bring its line in. simtrax counts each one as an access, a miss and
//! a store at the L1, and again at the L2. A store to a line the cache already holds leaves the
//! line there (the data are functional: the value is written at issue).
//!
//! # Latencies
//!
//! With `L1 1 …`, `L2 3 …` and `MEMORY 100`: an L1 hit is ready 1 cycle after the load, an L2
//! hit after 1 + 3, a DRAM access after 1 + 3 + 100. In general a cache serves a hit `latency`
//! cycles after its bank takes the access, and a miss `latency` cycles after the next level
//! delivers the line; the next level is asked in the cycle the bank took the access. A cache
//! that is switched off adds nothing: with the L1 off a load pays 3 (+ 100), with the L2 off an
//! L1 miss pays 1 + 100, with both off every load pays 100.
//!
//! # Accesses fed out of time order
//!
//! The timing model replays each simulated thread's accesses stamped with that thread's own
//! clock, a pixel at a time, so a cache sees cycle 5000 of thread A before cycle 200 of thread B.
//! The model stays O(1) per access and allocation-free, and handles this as follows.
//!
//! - **Contents**: a slot holds the line of the last access *fed* to it, whatever its cycle.
//!   Each thread's own stream arrives in order, so its own locality is modelled exactly;
//!   sharing between threads (the top of the BVH, the camera) shows as hits or hits under miss.
//!   What is lost: if B's earlier-clock access evicts a line A brought in, A's later accesses to
//!   it miss, although in true time B came first and A's line would have stayed.
//! - **Fills**: each slot records the cycle its fill was requested and the cycle the line
//!   arrives. An access at cycle `c` with the right tag is a hit if `c` is at or after the
//!   arrival, a hit under miss if it falls between request and arrival, and a **miss** if `c` is
//!   before the request: at `c` nobody had asked for the line yet, so a thread whose clock is
//!   behind never waits for a fill started in its future. Its own fill is sent, and the slot
//!   keeps the earlier of the two arrivals.
//! - **Banks**: each bank keeps a ring of the last [`BANK_WINDOW`] cycles it was used in (slot
//!   `cycle % BANK_WINDOW` holds the cycle that last used it). An access at cycle `c` takes the
//!   first cycle `c, c+1, …` whose slot does not already hold that same cycle, and each access
//!   that could not take `c` itself counts one bank conflict. Only exact same-cycle collisions
//!   are conflicts, in either arrival order. What is missed: a collision with an access whose
//!   ring slot was since reused by another cycle `BANK_WINDOW` apart (a thread replayed that far
//!   ahead on the same bank); and the wait of an access is capped at [`MAX_BANK_DELAY`] cycles
//!   (a bank that saturated can only be bounded by its access count, see
//!   [`Cache::busiest_bank_accesses`]).
//!
//! # What this model simplifies (against simtrax's `L1Cache.cc`/`L2Cache.cc`)
//!
//! - DRAM is a fixed latency (`--disable-usimm`); there is no USIMM, no DRAM bank or row model,
//!   and no "L2 bandwidth limited stalls" (simtrax stalls the L2 past 256 outstanding words).
//! - A bank conflict delays the access by a cycle and counts once; simtrax retries the issue each
//!   cycle and counts every failed retry.
//! - A hit under miss at the L1 is ready when the fill is; simtrax adds one more L1 latency.
//! - A switched-off L2 adds no latency; simtrax's `L2Cache` constructor zeroes the latency of an
//!   L2 that is off and then sets it again, so there an L1 miss still pays the L2's 3 cycles.
//! - An L2 access that finds its line in flight counts as a miss and a hit under miss; simtrax
//!   counts it as a miss when the line is still on its way and as a hit when it lands that cycle.
//! - A store is accepted when both levels' banks take it; a store has no latency of its own.
//! - No L1 snooping (`--cache-snoop`), no same-word read copies (`--l1-read-copy`), no atomics
//!   through the caches, no L1 memory-fault abort (a fault is counted at the L2 and the run goes
//!   on; the functional simulator already reports it as an error).

use serde::Serialize;

use super::{CacheConfig, CacheStats};

/// How many recent cycles each bank remembers, to find same-cycle collisions among accesses
/// that arrive out of time order (a power of two).
pub const BANK_WINDOW: usize = 256;

/// The most cycles an access waits for its bank; past that it is served anyway.
pub const MAX_BANK_DELAY: u64 = 64;

/// A bank slot that no cycle has used yet.
const UNUSED: u64 = u64::MAX;

impl CacheStats {
    /// `hits / accesses`, as simtrax prints it; 0 when there were no accesses (simtrax prints
    /// `nan` there).
    pub fn hit_rate(&self) -> f64 {
        if self.accesses == 0 { 0.0 } else { self.hits as f64 / self.accesses as f64 }
    }

    /// Loads that reached this cache: accesses that were not stores.
    pub fn loads(&self) -> u64 {
        self.accesses.saturating_sub(self.stores)
    }

    /// Adds another cache's counters to these (for the system-wide sums).
    pub fn add(&mut self, other: &CacheStats) {
        self.accesses += other.accesses;
        self.hits += other.hits;
        self.misses += other.misses;
        self.bank_conflicts += other.bank_conflicts;
        self.stores += other.stores;
        self.hit_under_miss += other.hit_under_miss;
        self.bus_transfers += other.bus_transfers;
        self.memory_faults += other.memory_faults;
    }
}

/// How a cache served a load.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Outcome {
    /// The line was there.
    Hit,
    /// The line was on its way (requested earlier, not arrived yet): the load waits for it.
    HitUnderMiss,
    /// The line was not there: it was requested from the next level.
    Miss,
}

/// What [`Cache::load`] did with one load.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Served {
    pub outcome: Outcome,
    /// The cycle the bank took the access (the load's cycle, later after a bank conflict).
    pub granted: u64,
    /// The cycle the data is ready for whoever asked this cache.
    pub ready: u64,
}

/// One slot of a direct-mapped cache.
#[derive(Clone, Copy, Debug)]
struct Slot {
    /// The line number (`addr >> log2_line`) held; it determines the index, so it is the tag.
    line: u32,
    valid: bool,
    /// The cycle the fill of this line was requested from the next level.
    requested: u64,
    /// The cycle the line arrives in this cache (a load at or after it is a hit).
    arrives: u64,
}

const EMPTY: Slot = Slot { line: 0, valid: false, requested: 0, arrives: 0 };

/// One direct-mapped, banked cache (an L1 or an L2), with its counters.
///
/// Geometry comes from a [`CacheConfig`]; any values are accepted (never a panic): zero banks
/// count as one, a line size past 2^31 words is cut to 2^31, a cache smaller than a line has one
/// slot, and a size that is not a power of two still indexes by `line % lines`.
#[derive(Clone, Debug)]
pub struct Cache {
    config: CacheConfig,
    log2_line: u32,
    lines: u32,
    banks: u32,
    /// `lines - 1` and `banks - 1` when they are powers of two (an index or a bank is then a
    /// mask, not a division), `u32::MAX` otherwise.
    line_mask: u32,
    bank_mask: u32,
    slots: Vec<Slot>,
    /// `banks × BANK_WINDOW` cycles: bank `b`'s ring is `bank_cycles[b * BANK_WINDOW..]`.
    bank_cycles: Vec<u64>,
    bank_accesses: Vec<u64>,
    stats: CacheStats,
}

impl Cache {
    pub fn new(config: CacheConfig) -> Cache {
        let log2_line = config.log2_line_words.min(31);
        let lines = (config.size_words >> log2_line).max(1);
        let banks = config.banks.max(1);
        Cache {
            config,
            log2_line,
            lines,
            banks,
            line_mask: mask(lines),
            bank_mask: mask(banks),
            slots: vec![EMPTY; lines as usize],
            bank_cycles: vec![UNUSED; banks as usize * BANK_WINDOW],
            bank_accesses: vec![0; banks as usize],
            stats: CacheStats::default(),
        }
    }

    /// The geometry this cache was built from (as given, before the clamping of [`Cache::new`]).
    pub fn config(&self) -> &CacheConfig {
        &self.config
    }

    /// Words in a line.
    pub fn line_words(&self) -> u32 {
        1 << self.log2_line
    }

    /// Slots (lines the cache holds).
    pub fn lines(&self) -> u32 {
        self.lines
    }

    /// Banks.
    pub fn banks(&self) -> u32 {
        self.banks
    }

    /// The slot a word's line goes to: `(addr >> log2_line) % lines`.
    pub fn index(&self, addr: u32) -> usize {
        modulo(addr >> self.log2_line, self.lines, self.line_mask) as usize
    }

    /// The bank a word lives in: `addr % banks`.
    pub fn bank(&self, addr: u32) -> usize {
        modulo(addr, self.banks, self.bank_mask) as usize
    }

    /// Whether the line of `addr` is held or on its way (as left by the accesses fed so far).
    pub fn contains(&self, addr: u32) -> bool {
        let slot = &self.slots[self.index(addr)];
        slot.valid && slot.line == addr >> self.log2_line
    }

    pub fn stats(&self) -> &CacheStats {
        &self.stats
    }

    /// Accesses (loads and stores) each bank served.
    pub fn bank_accesses(&self) -> &[u64] {
        &self.bank_accesses
    }

    /// The accesses of the busiest bank: at one access a bank a cycle, the cache cannot have
    /// served its traffic in fewer cycles than this.
    pub fn busiest_bank_accesses(&self) -> u64 {
        self.bank_accesses.iter().copied().max().unwrap_or(0)
    }

    /// Counts a memory fault (a load or store outside memory). Only the L2 counts them.
    pub fn count_memory_fault(&mut self) {
        self.stats.memory_faults += 1;
    }

    /// A load of word `addr` at `cycle`. On a miss, `fetch(cycle)` is called with the cycle the
    /// bank took the access and must return the cycle the next level delivers the line (for an
    /// L1: the L2's answer; for an L2: that cycle plus the DRAM latency). It is called only on a
    /// miss, never for a hit or a hit under miss.
    pub fn load<F: FnOnce(u64) -> u64>(&mut self, addr: u32, cycle: u64, fetch: F) -> Served {
        let granted = self.take_bank(addr, cycle);
        let latency = u64::from(self.config.latency);
        let line = addr >> self.log2_line;
        let index = modulo(line, self.lines, self.line_mask) as usize;
        let slot = &mut self.slots[index];
        self.stats.accesses += 1;
        let outcome = if slot.valid && slot.line == line {
            if granted >= slot.arrives {
                Outcome::Hit
            } else if granted >= slot.requested {
                Outcome::HitUnderMiss
            } else {
                // The fill on record was requested later (in simulated time) than this access:
                // at `granted` nobody had asked for the line yet, so this access misses and
                // sends its own request; the line is there from the earlier arrival on.
                let arrives = fetch(granted);
                slot.requested = granted;
                slot.arrives = slot.arrives.min(arrives);
                self.stats.misses += 1;
                self.stats.bus_transfers += 1;
                return Served { outcome: Outcome::Miss, granted, ready: arrives.saturating_add(latency) };
            }
        } else {
            Outcome::Miss
        };
        let ready = match outcome {
            Outcome::Hit => {
                self.stats.hits += 1;
                granted.saturating_add(latency)
            }
            Outcome::HitUnderMiss => {
                self.stats.misses += 1;
                self.stats.hit_under_miss += 1;
                slot.arrives.saturating_add(latency)
            }
            Outcome::Miss => {
                let arrives = fetch(granted);
                *slot = Slot { line, valid: true, requested: granted, arrives };
                self.stats.misses += 1;
                self.stats.bus_transfers += 1;
                arrives.saturating_add(latency)
            }
        };
        Served { outcome, granted, ready }
    }

    /// A load of word `addr` at `cycle` whose line is known to be here, arrived by `cycle`:
    /// what [`Cache::load`] does for a hit, without looking at the slot.
    #[inline]
    fn hit(&mut self, addr: u32, cycle: u64) -> u64 {
        let granted = self.take_bank(addr, cycle);
        self.stats.accesses += 1;
        self.stats.hits += 1;
        granted.saturating_add(u64::from(self.config.latency))
    }

    /// A store of word `addr` at `cycle`: write-around, no allocation. It takes its bank and
    /// counts as an access, a miss and a store; the slots are left as they are. Returns the cycle
    /// the bank took it.
    pub fn store(&mut self, addr: u32, cycle: u64) -> u64 {
        let granted = self.take_bank(addr, cycle);
        self.stats.accesses += 1;
        self.stats.misses += 1;
        self.stats.stores += 1;
        granted
    }

    /// Takes `addr`'s bank for one cycle at `cycle` or the first free cycle after it (at most
    /// [`MAX_BANK_DELAY`] later), counting the access and, if it had to wait, a bank conflict.
    #[inline]
    fn take_bank(&mut self, addr: u32, cycle: u64) -> u64 {
        let bank = self.bank(addr);
        self.bank_accesses[bank] += 1;
        // Most accesses find their bank free.
        let used = &mut self.bank_cycles[bank * BANK_WINDOW + (cycle % BANK_WINDOW as u64) as usize];
        if *used != cycle {
            *used = cycle;
            return cycle;
        }
        self.take_bank_later(bank, cycle)
    }

    /// [`Cache::take_bank`] when `cycle` is taken: the first free cycle after it.
    #[cold]
    #[inline(never)]
    fn take_bank_later(&mut self, bank: usize, cycle: u64) -> u64 {
        let ring = &mut self.bank_cycles[bank * BANK_WINDOW..(bank + 1) * BANK_WINDOW];
        let mut granted = cycle;
        for _ in 0..MAX_BANK_DELAY {
            let used = &mut ring[(granted % BANK_WINDOW as u64) as usize];
            if *used != granted {
                *used = granted;
                break;
            }
            granted = granted.saturating_add(1);
        }
        if granted != cycle {
            self.stats.bank_conflicts += 1;
        }
        granted
    }
}

/// `n - 1` if `n` is a power of two, else `u32::MAX` (see [`modulo`]).
fn mask(n: u32) -> u32 {
    if n.is_power_of_two() { n - 1 } else { u32::MAX }
}

/// `x % n` for `n > 0` with `mask` = [`mask`]`(n)`: no division when `n` is a power of two
/// (the usual geometry).
#[inline(always)]
fn modulo(x: u32, n: u32, mask: u32) -> u32 {
    if mask != u32::MAX { x & mask } else { x % n }
}

/// DRAM traffic of one L2 group.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct DramStats {
    /// Read requests: L2 line fills (L1 line fills with the L2 off, single words with both off).
    pub reads: u64,
    /// Words those reads moved.
    pub read_words: u64,
    /// Stores that reached memory (one word each).
    pub writes: u64,
}

impl DramStats {
    pub fn add(&mut self, other: &DramStats) {
        self.reads += other.reads;
        self.read_words += other.read_words;
        self.writes += other.writes;
    }
}

/// How a [`Hierarchy`] is built: the two cache geometries, DRAM, and the chip's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct HierarchyConfig {
    pub l1: CacheConfig,
    pub l2: CacheConfig,
    /// DRAM latency in cycles (the config's `MEMORY` latency).
    pub memory_latency: u32,
    /// Memory size in words: an access at or past it is a memory fault.
    pub memory_words: u64,
    /// TMs sharing each L2 (`--num-TMs`); 0 counts as 1.
    pub tms_per_l2: usize,
    /// L2 groups (`--num-l2s`); 0 counts as 1.
    pub num_l2s: usize,
    /// `false` for `--l1-off`.
    pub l1_enabled: bool,
    /// `false` for `--l2-off`.
    pub l2_enabled: bool,
}

/// The chip's data-memory system: an L1 per TM, an L2 per group of `tms_per_l2` TMs (TM `t` is
/// in group `t / tms_per_l2`), DRAM behind each L2 at a fixed latency.
///
/// A load checks its TM's L1; an L1 miss asks the group's L2; an L2 miss asks DRAM. A cache that
/// is switched off is skipped: it is not counted and adds no latency. A TM index past the last TM
/// wraps around (`tm % num_tms`), so no input panics.
#[derive(Clone, Debug)]
pub struct Hierarchy {
    config: HierarchyConfig,
    tms_per_l2: usize,
    l1s: Vec<Cache>,
    l2s: Vec<Cache>,
    dram: Vec<DramStats>,
    /// Words delivered to the L1s from below (to the registers directly with the L1 off).
    l2_to_l1_words: u64,
}

impl Hierarchy {
    pub fn new(config: HierarchyConfig) -> Hierarchy {
        let tms_per_l2 = config.tms_per_l2.max(1);
        let num_l2s = config.num_l2s.max(1);
        Hierarchy {
            config,
            tms_per_l2,
            l1s: vec![Cache::new(config.l1); tms_per_l2.saturating_mul(num_l2s)],
            l2s: vec![Cache::new(config.l2); num_l2s],
            dram: vec![DramStats::default(); num_l2s],
            l2_to_l1_words: 0,
        }
    }

    pub fn config(&self) -> &HierarchyConfig {
        &self.config
    }

    pub fn num_tms(&self) -> usize {
        self.l1s.len()
    }

    pub fn num_l2s(&self) -> usize {
        self.l2s.len()
    }

    /// The L2 group of a TM.
    pub fn group_of(&self, tm: usize) -> usize {
        (tm % self.l1s.len()) / self.tms_per_l2
    }

    /// A load by TM `tm` of word `addr` at `cycle`; returns the cycle its data is ready.
    ///
    /// A load outside memory counts a memory fault at its L2 and nothing else, and is ready after
    /// the latency of the levels that are on (as an L2 hit would be).
    pub fn load(&mut self, tm: usize, addr: u32, cycle: u64) -> u64 {
        let tm = tm % self.l1s.len();
        let group = tm / self.tms_per_l2;
        let c = &self.config;
        let (l1_on, l2_on) = (c.l1_enabled, c.l2_enabled);
        if u64::from(addr) >= c.memory_words {
            self.l2s[group].count_memory_fault();
            let mut latency = 0;
            if l1_on {
                latency += u64::from(c.l1.latency);
            }
            if l2_on {
                latency += u64::from(c.l2.latency);
            }
            return cycle.saturating_add(latency);
        }
        let memory_latency = u64::from(c.memory_latency);
        let l1 = &mut self.l1s[tm];
        // Words one request below the L1 moves: an L1 line, or the word itself with the L1 off.
        let l1_words = if l1_on { u64::from(l1.line_words()) } else { 1 };
        let l2 = &mut self.l2s[group];
        let dram = &mut self.dram[group];
        let l2_to_l1_words = &mut self.l2_to_l1_words;
        let mut below_l1 = |at: u64| {
            *l2_to_l1_words += l1_words;
            if l2_on {
                let l2_words = u64::from(l2.line_words());
                let served = l2.load(addr, at, |at| {
                    dram.reads += 1;
                    dram.read_words += l2_words;
                    at.saturating_add(memory_latency)
                });
                served.ready
            } else {
                dram.reads += 1;
                dram.read_words += l1_words;
                at.saturating_add(memory_latency)
            }
        };
        if l1_on { l1.load(addr, cycle, below_l1).ready } else { below_l1(cycle) }
    }

    /// `words` loads by TM `tm` of the consecutive words from `addr`, each used at once: the
    /// first issues at `cycle`, each next one the cycle after the one before it, or when that
    /// one's data is ready if later. Returns the cycle after the last is ready (when the thread
    /// issues again). The numbers are those of `words` calls of [`Hierarchy::load`]; a word in
    /// the line the word before it brought to the L1 is a hit there, and is counted as one
    /// without a look at the slot.
    pub fn load_run(&mut self, tm: usize, addr: u32, words: u32, cycle: u64) -> u64 {
        let tm = tm % self.l1s.len();
        let memory_words = self.config.memory_words;
        let mut at = cycle;
        let mut k = 0;
        while k < words {
            let a = addr.wrapping_add(k);
            at = self.load(tm, a, at).max(at.saturating_add(1));
            k += 1;
            if !self.config.l1_enabled || u64::from(a) >= memory_words {
                continue;
            }
            // The rest of `a`'s line (inside memory) is in the L1 now, arrived by `at`.
            let l1 = &mut self.l1s[tm];
            let line_end = ((u64::from(a >> l1.log2_line) + 1) << l1.log2_line).min(memory_words);
            let end = k + (line_end - u64::from(a) - 1).min(u64::from(words - k)) as u32;
            while k < end {
                at = l1.hit(addr.wrapping_add(k), at).max(at.saturating_add(1));
                k += 1;
            }
        }
        at
    }

    /// A store by TM `tm` of word `addr` at `cycle`: write-around through the L1 and the L2
    /// (each counts an access, a miss and a store, and allocates nothing) to DRAM. Returns the
    /// cycle the store was accepted: `cycle`, later if a bank was busy. A store outside memory
    /// counts a memory fault at its L2 and nothing else.
    pub fn store(&mut self, tm: usize, addr: u32, cycle: u64) -> u64 {
        let tm = tm % self.l1s.len();
        let group = tm / self.tms_per_l2;
        if u64::from(addr) >= self.config.memory_words {
            self.l2s[group].count_memory_fault();
            return cycle;
        }
        let mut accepted = cycle;
        if self.config.l1_enabled {
            accepted = self.l1s[tm].store(addr, accepted);
        }
        if self.config.l2_enabled {
            accepted = self.l2s[group].store(addr, accepted);
        }
        self.dram[group].writes += 1;
        accepted
    }

    /// TM `tm`'s L1 (`None` past the last TM). Its counters stay 0 with the L1 off.
    pub fn l1(&self, tm: usize) -> Option<&Cache> {
        self.l1s.get(tm)
    }

    /// Group `group`'s L2 (`None` past the last group). With the L2 off only its memory faults
    /// count.
    pub fn l2(&self, group: usize) -> Option<&Cache> {
        self.l2s.get(group)
    }

    /// TM `tm`'s L1 counters (zeros past the last TM).
    pub fn l1_stats(&self, tm: usize) -> CacheStats {
        self.l1(tm).map(|c| *c.stats()).unwrap_or_default()
    }

    /// Group `group`'s L2 counters (zeros past the last group).
    pub fn l2_stats(&self, group: usize) -> CacheStats {
        self.l2(group).map(|c| *c.stats()).unwrap_or_default()
    }

    /// The sum over all L1s ("System-wide L1 stats (sum of all TMs)").
    pub fn l1_total(&self) -> CacheStats {
        let mut total = CacheStats::default();
        self.l1s.iter().for_each(|c| total.add(c.stats()));
        total
    }

    /// The sum over all L2s.
    pub fn l2_total(&self) -> CacheStats {
        let mut total = CacheStats::default();
        self.l2s.iter().for_each(|c| total.add(c.stats()));
        total
    }

    /// Group `group`'s DRAM traffic (zeros past the last group).
    pub fn dram(&self, group: usize) -> DramStats {
        self.dram.get(group).copied().unwrap_or_default()
    }

    /// The DRAM traffic of all groups.
    pub fn dram_total(&self) -> DramStats {
        let mut total = DramStats::default();
        self.dram.iter().for_each(|d| total.add(d));
        total
    }

    /// Bytes moved from the level below into the L1s: `L1 bus transfers × 4 × L1 line words`
    /// (with the L1 off, 4 bytes a load that reached below it). Divided by the cycles, the report's
    /// "L2 to L1 bandwidth" in GB/s at 1000 MHz.
    pub fn l2_to_l1_bytes(&self) -> u64 {
        self.l2_to_l1_words.saturating_mul(4)
    }

    /// Bytes read from DRAM: `DRAM reads × 4 × L2 line words` (L1 line words with the L2 off, 1
    /// with both off). Divided by the cycles, the report's "memory to L2 bandwidth".
    pub fn memory_to_l2_bytes(&self) -> u64 {
        self.dram_total().read_words.saturating_mul(4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `default.config`: `L1 1 8192 4 4`, `L2 3 131072 8 4`, `MEMORY 100`.
    const L1: CacheConfig = CacheConfig { latency: 1, size_words: 8192, banks: 4, log2_line_words: 4 };
    const L2: CacheConfig = CacheConfig { latency: 3, size_words: 131072, banks: 8, log2_line_words: 4 };
    const MEMORY: u32 = 100;
    const MEMORY_WORDS: u64 = 1 << 20;
    /// Far enough apart that every fill has landed before the next access.
    const SPACING: u64 = 1000;

    fn hierarchy(tms_per_l2: usize, num_l2s: usize, l1_enabled: bool, l2_enabled: bool) -> Hierarchy {
        Hierarchy::new(HierarchyConfig {
            l1: L1,
            l2: L2,
            memory_latency: MEMORY,
            memory_words: MEMORY_WORDS,
            tms_per_l2,
            num_l2s,
            l1_enabled,
            l2_enabled,
        })
    }

    fn dram(at: u64) -> u64 {
        at + u64::from(MEMORY)
    }

    #[test]
    fn sequential_stream_hits_all_but_the_first_word_of_each_line() {
        let mut cache = Cache::new(L1);
        let line_words = 16u64;
        let n = 64 * line_words;
        for (i, addr) in (0..n as u32).enumerate() {
            cache.load(addr, i as u64 * SPACING, dram);
        }
        let s = cache.stats();
        assert_eq!(s.accesses, n);
        assert_eq!(s.misses, n / line_words);
        assert_eq!(s.hits, n - n / line_words);
        assert_eq!(s.bus_transfers, n / line_words);
        assert_eq!(s.hit_under_miss, 0);
        assert_eq!(s.bank_conflicts, 0);
        assert!((s.hit_rate() - (1.0 - 1.0 / line_words as f64)).abs() < 1e-12);
        // Through the whole hierarchy, the L2 sees one access a line and misses each.
        let mut h = hierarchy(1, 1, true, true);
        for (i, addr) in (0..n as u32).enumerate() {
            h.load(0, addr, i as u64 * SPACING);
        }
        assert_eq!(h.l1_stats(0).hits, n - n / line_words);
        let l2 = h.l2_stats(0);
        assert_eq!((l2.accesses, l2.misses, l2.hits), (n / line_words, n / line_words, 0));
        assert_eq!(h.dram(0).reads, n / line_words);
        assert_eq!(h.l2_to_l1_bytes(), n * 4);
        assert_eq!(h.memory_to_l2_bytes(), n * 4);
    }

    #[test]
    fn working_set_that_fits_hits_every_time_on_the_second_pass() {
        let mut cache = Cache::new(L1);
        let words = L1.size_words;
        let mut cycle = 0;
        for addr in 0..words {
            cache.load(addr, cycle, dram);
            cycle += SPACING;
        }
        let first = *cache.stats();
        assert_eq!(first.misses, u64::from(words / 16));
        for addr in 0..words {
            let served = cache.load(addr, cycle, dram);
            assert_eq!(served.outcome, Outcome::Hit, "word {addr}");
            cycle += SPACING;
        }
        assert_eq!(cache.stats().hits - first.hits, u64::from(words));
        assert_eq!(cache.stats().misses, first.misses);
    }

    #[test]
    fn two_lines_with_the_same_index_evict_each_other() {
        let mut cache = Cache::new(L1);
        let (a, b) = (40, 40 + L1.size_words);
        assert_eq!(cache.index(a), cache.index(b));
        for i in 0..100u64 {
            let addr = if i % 2 == 0 { a } else { b };
            assert_eq!(cache.load(addr, i * SPACING, dram).outcome, Outcome::Miss);
        }
        assert_eq!(cache.stats().hits, 0);
        assert_eq!(cache.stats().misses, 100);
    }

    #[test]
    fn same_bank_in_the_same_cycle_is_one_conflict() {
        let mut cache = Cache::new(L1);
        // Words 0 and 4 share bank 0 of 4 (and line 0, so the second is a hit under miss).
        let first = cache.load(0, 10, dram);
        let second = cache.load(4, 10, dram);
        assert_eq!(cache.stats().bank_conflicts, 1);
        assert_eq!((first.granted, second.granted), (10, 11));
        // Words 1, 2, 3 are in banks 1, 2, 3: no conflict.
        let mut other = Cache::new(L1);
        for addr in 0..4 {
            assert_eq!(other.load(addr, 10, dram).granted, 10);
        }
        assert_eq!(other.stats().bank_conflicts, 0);
        // The same bank in different cycles: no conflict.
        let mut apart = Cache::new(L1);
        apart.load(0, 10, dram);
        apart.load(4, 11, dram);
        assert_eq!(apart.stats().bank_conflicts, 0);
    }

    #[test]
    fn same_cycle_conflicts_are_found_in_either_arrival_order() {
        let mut cache = Cache::new(L1);
        cache.store(0, 500);
        cache.store(4, 20); // earlier clock, fed later: bank 0 is free at 20
        assert_eq!(cache.stats().bank_conflicts, 0);
        assert_eq!(cache.store(8, 500), 501); // collides with the first store
        assert_eq!(cache.store(12, 500), 502); // 500 and 501 are taken
        assert_eq!(cache.stats().bank_conflicts, 2);
        assert_eq!(cache.bank_accesses(), &[4, 0, 0, 0]);
        assert_eq!(cache.busiest_bank_accesses(), 4);
    }

    #[test]
    fn a_saturated_bank_caps_the_wait() {
        let mut cache = Cache::new(L1);
        let last = (0..MAX_BANK_DELAY + 10).map(|_| cache.store(0, 7)).max();
        assert_eq!(last, Some(7 + MAX_BANK_DELAY));
    }

    #[test]
    fn hit_under_miss_waits_for_the_fill_and_no_longer() {
        let mut h = hierarchy(1, 1, true, true);
        let fill = h.load(0, 32, 0);
        assert_eq!(fill, 104);
        // Word 33 is in the same line, in another bank; at cycle 1 the line is on its way.
        assert_eq!(h.load(0, 33, 1), fill);
        let l1 = h.l1_stats(0);
        assert_eq!((l1.accesses, l1.misses, l1.hit_under_miss, l1.hits), (2, 2, 1, 0));
        assert_eq!(l1.bus_transfers, 1);
        assert_eq!(h.l2_stats(0).accesses, 1, "a hit under miss does not ask the L2");
        assert_eq!(h.dram(0).reads, 1);
        // Once the line is in, it is a hit.
        assert_eq!(h.load(0, 34, fill), fill + 1);
        assert_eq!(h.l1_stats(0).hits, 1);
    }

    #[test]
    fn an_earlier_clock_does_not_wait_for_a_fill_requested_later() {
        let mut cache = Cache::new(L1);
        assert_eq!(cache.load(64, 5000, dram).ready, 5101);
        // Another thread, behind in time, reads the line at 200: nobody had asked for it yet.
        let behind = cache.load(65, 200, dram);
        assert_eq!((behind.outcome, behind.ready), (Outcome::Miss, 301));
        // From then on the line is there from 300 on.
        assert_eq!(cache.load(66, 400, dram).outcome, Outcome::Hit);
        assert_eq!(cache.load(67, 250, dram).outcome, Outcome::HitUnderMiss);
        assert_eq!(cache.stats().bus_transfers, 2);
    }

    #[test]
    fn latencies_of_an_l1_hit_an_l2_hit_and_dram() {
        let mut h = hierarchy(1, 1, true, true);
        let t = 1000;
        assert_eq!(h.load(0, 48, t) - t, 1 + 3 + 100);
        assert_eq!(h.load(0, 49, 2 * t) - 2 * t, 1);
        // Evict the line from the L1 (same L1 index, another L2 index), then read it again.
        let rival = 48 + L1.size_words;
        assert_eq!(h.load(0, rival, 3 * t) - 3 * t, 1 + 3 + 100);
        assert_eq!(h.load(0, 50, 4 * t) - 4 * t, 1 + 3);
        let (l1, l2) = (h.l1_stats(0), h.l2_stats(0));
        assert_eq!((l1.hits, l1.misses), (1, 3));
        assert_eq!((l2.hits, l2.misses), (1, 2));
    }

    #[test]
    fn a_run_of_loads_counts_what_single_loads_count() {
        for (l1, l2) in [(true, true), (false, true), (true, false), (false, false)] {
            let (mut run, mut single) = (hierarchy(2, 1, l1, l2), hierarchy(2, 1, l1, l2));
            let mut cycle = (0, 0);
            // Records across lines and banks, repeated, by two TMs, one ending past memory.
            for (k, &(tm, addr, words)) in
                [(0, 10, 16), (1, 10, 16), (0, 30, 11), (0, 30, 11), (1, 5000, 3), (0, MEMORY_WORDS as u32 - 2, 4)]
                    .iter()
                    .enumerate()
            {
                cycle.0 = run.load_run(tm, addr, words, cycle.0 + k as u64);
                let mut at = cycle.1 + k as u64;
                for w in 0..words {
                    at = single.load(tm, addr + w, at).max(at + 1);
                }
                cycle.1 = at;
                assert_eq!(cycle.0, cycle.1, "record {k}, L1 {l1}, L2 {l2}");
            }
            assert_eq!(run.l1_total(), single.l1_total());
            assert_eq!(run.l2_total(), single.l2_total());
            assert_eq!(run.dram_total(), single.dram_total());
            for tm in 0..2 {
                assert_eq!(run.l1(tm).unwrap().bank_accesses(), single.l1(tm).unwrap().bank_accesses());
            }
        }
    }

    #[test]
    fn stores_go_around_and_allocate_nothing() {
        let mut h = hierarchy(1, 1, true, true);
        assert_eq!(h.store(0, 100, 0), 0);
        assert_eq!(h.load(0, 100, SPACING) - SPACING, 104, "the store brought nothing in");
        let l1 = h.l1_stats(0);
        assert_eq!((l1.accesses, l1.misses, l1.stores, l1.hits), (2, 2, 1, 0));
        let l2 = h.l2_stats(0);
        assert_eq!((l2.accesses, l2.misses, l2.stores, l2.hits), (2, 2, 1, 0));
        assert_eq!(h.dram(0), DramStats { reads: 1, read_words: 16, writes: 1 });
        // A store to a line the L1 holds leaves it there.
        h.store(0, 101, 2 * SPACING);
        assert_eq!(h.load(0, 101, 3 * SPACING) - 3 * SPACING, 1);
    }

    #[test]
    fn l1_off_sends_every_load_to_the_l2() {
        let mut h = hierarchy(1, 1, false, true);
        let n = 64u64;
        for i in 0..n {
            let ready = h.load(0, i as u32, i * SPACING) - i * SPACING;
            assert_eq!(ready, if i % 16 == 0 { 103 } else { 3 });
        }
        assert_eq!(h.l1_stats(0), CacheStats::default());
        let l2 = h.l2_stats(0);
        assert_eq!((l2.accesses, l2.hits, l2.misses), (n, n - n / 16, n / 16));
        assert_eq!(h.l2_to_l1_bytes(), n * 4);
    }

    #[test]
    fn l2_off_sends_l1_misses_to_dram() {
        let mut h = hierarchy(1, 1, true, false);
        let n = 64u64;
        for i in 0..n {
            let ready = h.load(0, i as u32, i * SPACING) - i * SPACING;
            assert_eq!(ready, if i % 16 == 0 { 101 } else { 1 });
        }
        let l1 = h.l1_stats(0);
        assert_eq!((l1.hits, l1.misses), (n - n / 16, n / 16));
        assert_eq!(h.l2_stats(0), CacheStats::default());
        assert_eq!(h.dram(0), DramStats { reads: n / 16, read_words: n, writes: 0 });
        // Both off: every load pays DRAM.
        let mut none = hierarchy(1, 1, false, false);
        for i in 0..n {
            assert_eq!(none.load(0, i as u32, i * SPACING) - i * SPACING, 100);
        }
        assert_eq!(none.dram(0).reads, n);
        assert_eq!(none.l1_total(), CacheStats::default());
        assert_eq!(none.l2_total(), CacheStats::default());
    }

    #[test]
    fn tms_of_one_group_share_their_l2() {
        let mut h = hierarchy(2, 1, true, true);
        assert_eq!(h.load(0, 256, 0), 104);
        assert_eq!(h.load(1, 256, SPACING) - SPACING, 4, "TM 1 finds TM 0's line in the L2");
        assert_eq!((h.l2_stats(0).hits, h.l2_stats(0).misses), (1, 1));
        assert_eq!(h.l1_total().misses, 2);
        // In separate groups, TM 1 goes to DRAM again.
        let mut apart = hierarchy(1, 2, true, true);
        assert_eq!(apart.group_of(1), 1);
        apart.load(0, 256, 0);
        assert_eq!(apart.load(1, 256, SPACING) - SPACING, 104);
        assert_eq!(apart.dram_total().reads, 2);
    }

    #[test]
    fn loads_outside_memory_are_memory_faults_at_the_l2() {
        let mut h = hierarchy(2, 1, true, true);
        let outside = MEMORY_WORDS as u32;
        assert_eq!(h.load(1, outside, 10), 14);
        h.store(0, outside + 5, 20);
        assert_eq!(h.l2_stats(0).memory_faults, 2);
        assert_eq!(h.l2_stats(0).accesses, 0);
        assert_eq!(h.l1_total(), CacheStats::default());
        assert_eq!(h.dram_total(), DramStats::default());
    }

    /// A mixed stream from a fixed-seed generator, out of time order, over two TMs.
    fn replay(h: &mut Hierarchy) -> Vec<u64> {
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        (0..20_000)
            .map(|_| {
                let r = next();
                let addr = (r % 40_000) as u32;
                let cycle = (r >> 20) % 100_000;
                let tm = (r >> 40) as usize % 2;
                if r >> 60 == 0 { h.store(tm, addr, cycle) } else { h.load(tm, addr, cycle) }
            })
            .collect()
    }

    #[test]
    fn the_same_accesses_give_the_same_numbers() {
        let (mut a, mut b) = (hierarchy(2, 1, true, true), hierarchy(2, 1, true, true));
        assert_eq!(replay(&mut a), replay(&mut b));
        for tm in 0..2 {
            assert_eq!(a.l1_stats(tm), b.l1_stats(tm));
            assert_eq!(a.l1(tm).unwrap().bank_accesses(), b.l1(tm).unwrap().bank_accesses());
        }
        assert_eq!(a.l2_stats(0), b.l2_stats(0));
        assert_eq!(a.dram_total(), b.dram_total());
        // And the counters add up.
        let (l1, l2) = (a.l1_total(), a.l2_total());
        assert_eq!(l1.accesses, 20_000);
        assert_eq!(l1.hits + l1.misses, l1.accesses);
        assert_eq!(l2.accesses, l1.bus_transfers + l1.stores);
        assert_eq!(a.dram_total().reads, l2.bus_transfers);
        assert!(l1.bank_conflicts > 0 && l2.hit_under_miss > 0);
    }

    #[test]
    fn any_geometry_and_any_input_is_accepted() {
        let odd = CacheConfig { latency: u32::MAX, size_words: 0, banks: 0, log2_line_words: 99 };
        let mut h = Hierarchy::new(HierarchyConfig {
            l1: odd,
            l2: CacheConfig { size_words: 1000, banks: 3, ..L2 },
            memory_latency: u32::MAX,
            memory_words: u64::MAX,
            tms_per_l2: 0,
            num_l2s: 0,
            l1_enabled: true,
            l2_enabled: true,
        });
        for (i, addr) in [0, 1, u32::MAX, 1 << 31, 12345].into_iter().enumerate() {
            h.load(i * 7, addr, u64::MAX - i as u64);
            h.store(i, addr, u64::MAX);
            h.load(i, addr, 0);
        }
        assert_eq!(h.num_tms(), 1);
        assert_eq!(h.l1_stats(0).accesses, 15);
        assert_eq!(h.l1_stats(9), CacheStats::default());
    }
}
