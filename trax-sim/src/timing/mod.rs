//! The timing model: a first-order estimate of how many cycles a TRaX chip would take.
//!
//! This is a model, not a cycle-accurate pipeline (see ARCHITECTURE.md). Its parts:
//! - [`config`]: the machine, read from a simtrax config file (`default.config` built in);
//! - [`cache`]: the L1 and L2 data caches (direct-mapped, word-interleaved banks, write-around
//!   stores, hit-under-miss) and DRAM at a fixed latency;
//! - [`trace`]: what a timed run records of each pixel (its accesses and operations);
//! - [`model`]: the replay of those traces on the simulated threads, TMs and caches;
//! - [`report`]: the simtrax-style report of the numbers.

pub mod cache;
pub mod config;
pub mod model;
pub mod report;
pub mod trace;

use serde::Serialize;

/// A functional-unit class of simtrax's config file (`NAME latency count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum UnitClass {
    /// Float add and subtract; also `trax_rand`.
    FpAdd,
    /// Float min and max.
    FpMin,
    /// Float compares and negation.
    FpCmp,
    /// Integer add, subtract, set-less-than.
    IntAdd,
    /// Float multiply.
    FpMul,
    /// Integer multiply.
    IntMul,
    /// Inverse square root and square root.
    FpInv,
    /// Float divide and reciprocal (simtrax makes one alongside FPINV, with its latency and count).
    FpDiv,
    /// Integer-float conversions.
    Conv,
    /// Branches and jumps.
    Blt,
    /// Logic and shifts.
    Bitwise,
    /// `printf` and other debug operations.
    Debug,
}

impl UnitClass {
    pub const COUNT: usize = 12;
    pub const ALL: [UnitClass; UnitClass::COUNT] = [
        UnitClass::FpAdd,
        UnitClass::FpMin,
        UnitClass::FpCmp,
        UnitClass::IntAdd,
        UnitClass::FpMul,
        UnitClass::IntMul,
        UnitClass::FpInv,
        UnitClass::FpDiv,
        UnitClass::Conv,
        UnitClass::Blt,
        UnitClass::Bitwise,
        UnitClass::Debug,
    ];

    /// The name in a config file (`FPDIV` has none: it follows `FPINV`).
    pub fn config_name(self) -> &'static str {
        match self {
            UnitClass::FpAdd => "FPADD",
            UnitClass::FpMin => "FPMIN",
            UnitClass::FpCmp => "FPCMP",
            UnitClass::IntAdd => "INTADD",
            UnitClass::FpMul => "FPMUL",
            UnitClass::IntMul => "INTMUL",
            UnitClass::FpInv => "FPINV",
            UnitClass::FpDiv => "FPDIV",
            UnitClass::Conv => "CONV",
            UnitClass::Blt => "BLT",
            UnitClass::Bitwise => "BITWISE",
            UnitClass::Debug => "DEBUG",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

/// One cache level's geometry (a config file's `L1` or `L2` line).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct CacheConfig {
    /// Hit latency in cycles.
    pub latency: u32,
    /// Capacity in 32-bit words.
    pub size_words: u32,
    /// Word-interleaved banks (`addr % banks`), one access per bank per cycle.
    pub banks: u32,
    /// Log2 of the line size in words.
    pub log2_line_words: u32,
}

/// One cache's counters, as simtrax's `L1Cache/L2Cache::PrintStats` prints them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct CacheStats {
    /// Loads and stores that reached this cache.
    pub accesses: u64,
    pub hits: u64,
    pub misses: u64,
    /// Accesses that waited because another access used their bank in the same cycle.
    pub bank_conflicts: u64,
    /// Stores (write-around: each is also counted as an access and a miss).
    pub stores: u64,
    /// Loads of a line already on its way from the next level.
    pub hit_under_miss: u64,
    /// Lines brought in from the next level.
    pub bus_transfers: u64,
    /// Loads outside memory (L2 only).
    pub memory_faults: u64,
}
