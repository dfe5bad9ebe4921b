//! The simulated machine, read from a simtrax config file.
//!
//! A config file describes one Thread Multiprocessor (TM): its functional units, its L1 data cache, the L2 it
//! shares with the other TMs of its group, and DRAM. It has one line a part:
//!
//! ```text
//! # comment
//! FPADD 2 2                 # NAME latency count [area_mm2 energy_nJ]
//! L1 1 8192 4 4             # L1|L2 latency size_words banks log2_line_words [area_mm2 energy_nJ]
//! MEMORY 100 536870912      # MEMORY latency size_words [bandwidth_bytes_per_cycle]
//! ```
//!
//! The rules, as this reader applies them:
//! - `#` starts a comment, on a line of its own or after the fields. Blank lines are ignored. Fields are separated
//!   by any whitespace. The lines may come in any order (simtrax wants `MEMORY` before `L2`; we do not).
//! - Names are case-sensitive and upper case, exactly as simtrax compares them: `FPADD`, `FPMIN`, `FPCMP`,
//!   `INTADD`, `FPMUL`, `INTMUL`, `FPINV` (simtrax also accepts `FPINVSQRT`, and so do we), `CONV`, `BLT`,
//!   `BITWISE`, `DEBUG`, `L1`, `L2`, `MEMORY`. Any other name is an error.
//! - There is no `FPDIV` line: simtrax builds the divider alongside `FPINV`, as a copy of FPINV
//!   (latency, count, area and energy).
//! - Every unit, `L1`, `L2` and `MEMORY` must be given exactly once, except `DEBUG`, which defaults to `1 100`
//!   (it only times `printf`). A file that leaves something out is an error naming what is missing: a silently
//!   defaulted adder would make a student's experiment measure the wrong machine.
//! - Latencies of units and caches are at least 1 (a pipelined result is ready the next cycle at the earliest);
//!   the `MEMORY` latency may be 0 (an ideal DRAM). Counts, banks, memory size and bandwidth are at least 1.
//! - A cache's line (`2^log2_line_words` words) must fit in it, its size must be a whole number of lines,
//!   and L1 and L2 must have the same line size (simtrax's sample files say "L1 and L2 line sizes must match").
//! - Area and energy are optional and taken as mm² and nJ (the units of REFERENCE.md's default table); when they
//!   are absent, simtrax's default for the class applies. Energy can only be given after an area. Note that
//!   simtrax's own reader scales a file's area by 1e-6 (it expects µm²), so a simtrax file that gives areas
//!   needs them divided by 10^6 here.
//!
//! Every error names the file and, where there is one, the line. No input makes the reader panic.

use std::path::Path;

use serde::Serialize;

use super::{CacheConfig, UnitClass};

/// One functional-unit class of a TM (a config file's `NAME latency count [area energy]` line).
///
/// Units are fully pipelined: each of the `count` copies accepts a new operation every cycle. So `count` is the
/// number of operations of this class the TM can issue per cycle, summed over all its threads, and `latency`
/// only decides when the result register becomes ready.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UnitConfig {
    /// Cycles from issue until the result can be read: an instruction issued at cycle `c` that needs the result
    /// can issue at cycle `c + latency` at the earliest.
    pub latency: u32,
    /// Units per TM, which is the issues per cycle per TM. A thread whose instruction finds all of them taken
    /// this cycle stalls (a "resource conflict").
    pub count: u32,
    /// Area of one unit in mm², if the file gives it (else simtrax's default for the class applies).
    pub area_mm2: Option<f64>,
    /// Energy of one operation in nJ, if the file gives it (only possible after an area).
    pub energy_nj: Option<f64>,
}

impl UnitConfig {
    /// A unit with the given latency and count and no area or energy of its own.
    pub const fn new(latency: u32, count: u32) -> Self {
        UnitConfig { latency, count, area_mm2: None, energy_nj: None }
    }
}

/// DRAM (a config file's `MEMORY latency size_words [bandwidth]` line).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct MemoryConfig {
    /// Cycles an L2 miss adds to a load, on top of the L1 and L2 latencies (simtrax uses it with
    /// `--disable-usimm`; we have no USIMM, so it is always used).
    pub latency: u32,
    /// Global memory in 32-bit words (at most 2^32, the word address space).
    pub size_words: u64,
    /// Bytes per cycle DRAM can deliver, shared by the L2s (simtrax's default 256).
    pub bandwidth_bytes_per_cycle: u32,
}

impl MemoryConfig {
    /// The bandwidth when a `MEMORY` line gives none.
    pub const DEFAULT_BANDWIDTH: u32 = 256;
    /// The most words a 32-bit word address can reach.
    pub const MAX_SIZE_WORDS: u64 = 1 << 32;
}

/// The machine a timed run simulates: everything a simtrax config file says.
///
/// The caches ([`CacheConfig`]) are direct-mapped (one line per index) and their banks are word-interleaved:
/// word `addr` lives in bank `addr % banks`, and each bank serves one access per cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MachineConfig {
    /// One entry per [`UnitClass`], indexed by [`UnitClass::index`]. `FpDiv` is a copy of `FpInv` when read
    /// from a file (simtrax's divider has the inverse square root's latency, width and area).
    pub units: [UnitConfig; UnitClass::COUNT],
    /// The L1 data cache of each TM.
    pub l1: CacheConfig,
    /// The L1's area in mm², if the file gives it.
    pub l1_area_mm2: Option<f64>,
    /// The L1's energy per access in nJ, if the file gives it.
    pub l1_energy_nj: Option<f64>,
    /// The L2 cache each group of TMs shares.
    pub l2: CacheConfig,
    /// The L2's area in mm², if the file gives it.
    pub l2_area_mm2: Option<f64>,
    /// The L2's energy per access in nJ, if the file gives it.
    pub l2_energy_nj: Option<f64>,
    /// DRAM.
    pub memory: MemoryConfig,
    /// Where this came from: [`MachineConfig::BUILT_IN`] or the path of the file.
    pub source: String,
}

impl MachineConfig {
    /// The [`source`](Self::source) of [`MachineConfig::default`].
    pub const BUILT_IN: &'static str = "built-in default.config";

    /// The unit of one class.
    pub fn unit(&self, class: UnitClass) -> &UnitConfig {
        &self.units[class.index()]
    }

    /// The unit of one class, to change it. Changing `FpInv` does not change `FpDiv`.
    pub fn unit_mut(&mut self, class: UnitClass) -> &mut UnitConfig {
        &mut self.units[class.index()]
    }

    /// Reads a config file. I/O and encoding errors name the file.
    pub fn from_file(path: &Path) -> Result<MachineConfig, ConfigError> {
        MachineConfig::parse(&crate::error::read_text(path)?, path)
    }

    /// Parses the text of a config file; `path` names it in errors and becomes the [`source`](Self::source).
    /// See the [module documentation](self) for the rules.
    pub fn parse(text: &str, path: &Path) -> Result<MachineConfig, ConfigError> {
        Parser::new(path).parse(text)
    }

    /// The machine in config-file syntax, with a comment header naming the source: what a timed run prints
    /// before it starts. Parsing it gives this config back (with the new path as its source).
    pub fn describe(&self) -> String {
        let mut out = String::new();
        let source: String = self.source.chars().map(|c| if c.is_control() { '?' } else { c }).collect();
        out.push_str(&format!("# Machine simulated (from {source})\n"));
        out.push_str("# NAME latency count [area_mm2 energy_nJ]: count = issues per cycle per TM,\n");
        out.push_str("# latency = cycles until the result is ready\n");
        for class in UnitClass::ALL {
            if class == UnitClass::FpDiv {
                continue;
            }
            let u = self.unit(class);
            out.push_str(&format!(
                "{} {} {}{}\n",
                class.config_name(),
                u.latency,
                u.count,
                cost(u.area_mm2, u.energy_nj)
            ));
        }
        let inv = self.unit(UnitClass::FpInv);
        let div = self.unit(UnitClass::FpDiv);
        if div == inv {
            out.push_str("# FPDIV (divide, reciprocal) is a copy of FPINV\n");
        } else {
            out.push_str(&format!(
                "# FPDIV here is {} {}, unlike FPINV: a config file cannot say this\n",
                div.latency, div.count
            ));
        }
        out.push_str("# L1|L2 latency size_words banks log2_line_words [area_mm2 energy_nJ]:\n");
        out.push_str("# direct-mapped, banks word-interleaved (bank = address % banks)\n");
        for (name, c, area, energy) in [
            ("L1", &self.l1, self.l1_area_mm2, self.l1_energy_nj),
            ("L2", &self.l2, self.l2_area_mm2, self.l2_energy_nj),
        ] {
            out.push_str(&format!(
                "{name} {} {} {} {}{}\n",
                c.latency,
                c.size_words,
                c.banks,
                c.log2_line_words,
                cost(area, energy)
            ));
        }
        out.push_str("# MEMORY latency size_words bandwidth_bytes_per_cycle\n");
        let m = &self.memory;
        out.push_str(&format!("MEMORY {} {} {}\n", m.latency, m.size_words, m.bandwidth_bytes_per_cycle));
        out
    }
}

/// The optional ` area energy` fields of a line. `{}` prints the shortest text that parses back to the same f64.
fn cost(area: Option<f64>, energy: Option<f64>) -> String {
    match (area, energy) {
        (Some(a), Some(e)) => format!(" {a} {e}"),
        (Some(a), None) => format!(" {a}"),
        // An energy without an area cannot be written; parsed configs never have one.
        (None, _) => String::new(),
    }
}

impl Default for MachineConfig {
    /// simtrax's `samples/configs/default.config` (also shipped as `configs/default.config`).
    fn default() -> Self {
        let mut units = [UnitConfig::new(1, 1); UnitClass::COUNT];
        for (class, latency, count) in [
            (UnitClass::FpAdd, 2, 2),
            (UnitClass::FpMin, 1, 1),
            (UnitClass::FpCmp, 1, 1),
            (UnitClass::IntAdd, 1, 1),
            (UnitClass::FpMul, 2, 1),
            (UnitClass::IntMul, 1, 1),
            (UnitClass::FpInv, 16, 1),
            (UnitClass::FpDiv, 16, 1),
            (UnitClass::Conv, 1, 1),
            (UnitClass::Blt, 1, 1),
            (UnitClass::Bitwise, 1, 1),
            (UnitClass::Debug, DEFAULT_DEBUG.latency, DEFAULT_DEBUG.count),
        ] {
            units[class.index()] = UnitConfig::new(latency, count);
        }
        MachineConfig {
            units,
            l1: CacheConfig { latency: 1, size_words: 8192, banks: 4, log2_line_words: 4 },
            l1_area_mm2: None,
            l1_energy_nj: None,
            l2: CacheConfig { latency: 3, size_words: 131072, banks: 8, log2_line_words: 4 },
            l2_area_mm2: None,
            l2_energy_nj: None,
            memory: MemoryConfig {
                latency: 100,
                size_words: 536870912,
                bandwidth_bytes_per_cycle: MemoryConfig::DEFAULT_BANDWIDTH,
            },
            source: MachineConfig::BUILT_IN.to_string(),
        }
    }
}

/// What a file that leaves out `DEBUG` gets.
const DEFAULT_DEBUG: UnitConfig = UnitConfig::new(1, 100);

/// A config file that could not be read, with where and why (the type every input file's
/// reader reports, [`FileError`](crate::error::FileError)).
pub type ConfigError = crate::error::FileError;

/// The names a config file may use, for error messages.
const KNOWN_NAMES: &str =
    "FPADD, FPMIN, FPCMP, INTADD, FPMUL, INTMUL, FPINV, CONV, BLT, BITWISE, DEBUG, L1, L2, MEMORY";

const UNIT_SYNTAX: &str = "latency count [area_mm2 energy_nJ]";
const CACHE_SYNTAX: &str = "latency size_words banks log2_line_words [area_mm2 energy_nJ]";
const MEMORY_SYNTAX: &str = "latency size_words [bandwidth_bytes_per_cycle]";

/// What a line's name refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Unit(UnitClass),
    L1,
    L2,
    Memory,
}

impl Part {
    fn from_name(name: &str) -> Option<Part> {
        match name {
            "L1" => Some(Part::L1),
            "L2" => Some(Part::L2),
            "MEMORY" => Some(Part::Memory),
            "FPINVSQRT" => Some(Part::Unit(UnitClass::FpInv)),
            _ => UnitClass::ALL.into_iter().find(|&c| c != UnitClass::FpDiv && c.config_name() == name).map(Part::Unit),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Part::Unit(c) => c.config_name(),
            Part::L1 => "L1",
            Part::L2 => "L2",
            Part::Memory => "MEMORY",
        }
    }
}

/// A token for an error message: quoted, and cut short if long.
fn quote(token: &str) -> String {
    const MAX: usize = 24;
    if token.chars().count() > MAX {
        format!("'{}…'", token.chars().take(MAX).collect::<String>())
    } else {
        format!("'{token}'")
    }
}

/// Parses a whole number in `min..=max`; the error says which field and what is wrong with it.
fn whole(token: &str, what: &str, min: u64, max: u64) -> Result<u64, String> {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if let Ok(v) = token.parse::<u64>() {
        if v < min {
            return Err(format!("{what} must be at least {min} (got {v})"));
        }
        if v > max {
            return Err(format!("{what} {v} is too large (at most {max})"));
        }
        return Ok(v);
    }
    let unsigned = token.strip_prefix('+').unwrap_or(token);
    if digits(unsigned) {
        return Err(format!("{what} {} is too large (at most {max})", quote(token)));
    }
    if let Some(rest) = token.strip_prefix('-')
        && rest.parse::<f64>().is_ok_and(f64::is_finite)
    {
        return Err(format!("{what} must not be negative (got {})", quote(token)));
    }
    if token.parse::<f64>().is_ok_and(f64::is_finite) {
        return Err(format!("{what} must be a whole number (got {})", quote(token)));
    }
    Err(format!("{what} must be a number (got {})", quote(token)))
}

/// Parses a finite, non-negative real number.
fn real(token: &str, what: &str) -> Result<f64, String> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        Ok(v) if v < 0.0 => Err(format!("{what} must not be negative (got {})", quote(token))),
        Ok(_) => Err(format!("{what} must be a finite number (got {})", quote(token))),
        Err(_) => Err(format!("{what} must be a number (got {})", quote(token))),
    }
}

/// Parses the optional `area energy` fields.
fn costs(fields: &[&str], name: &str) -> Result<(Option<f64>, Option<f64>), String> {
    let area = fields.first().map(|t| real(t, &format!("{name} area (mm²)"))).transpose()?;
    let energy = fields.get(1).map(|t| real(t, &format!("{name} energy (nJ)"))).transpose()?;
    Ok((area, energy))
}

/// The fields of a line, counted against what its kind takes.
fn check_count(fields: &[&str], name: &str, syntax: &str, min: usize, max: usize) -> Result<(), String> {
    let n = fields.len();
    let found = match n {
        0 => "no fields".to_string(),
        1 => "1 field".to_string(),
        _ => format!("{n} fields"),
    };
    if n < min {
        Err(format!("{name} is missing fields: found {found} after the name, expected {min} ({name} {syntax})"))
    } else if n > max {
        Err(format!("{name} has too many fields: found {found} after the name, at most {max} ({name} {syntax})"))
    } else {
        Ok(())
    }
}

fn unit_line(fields: &[&str], name: &str) -> Result<UnitConfig, String> {
    check_count(fields, name, UNIT_SYNTAX, 2, 4)?;
    let max = u64::from(u32::MAX);
    let latency = whole(fields[0], &format!("{name} latency"), 1, max)? as u32;
    let count = whole(fields[1], &format!("{name} count"), 1, max)? as u32;
    let (area_mm2, energy_nj) = costs(&fields[2..], name)?;
    Ok(UnitConfig { latency, count, area_mm2, energy_nj })
}

/// A parsed `L1` or `L2` line.
#[derive(Clone, Copy, Debug)]
struct CacheLine {
    cache: CacheConfig,
    area_mm2: Option<f64>,
    energy_nj: Option<f64>,
    /// Where it was given.
    line: usize,
}

fn cache_line(fields: &[&str], name: &str, line: usize) -> Result<CacheLine, String> {
    check_count(fields, name, CACHE_SYNTAX, 4, 6)?;
    let max = u64::from(u32::MAX);
    let latency = whole(fields[0], &format!("{name} latency"), 1, max)? as u32;
    let size_words = whole(fields[1], &format!("{name} size (words)"), 0, max)? as u32;
    let banks = whole(fields[2], &format!("{name} bank count"), 1, max)? as u32;
    let log2_line_words = whole(fields[3], &format!("{name} log2 line size"), 0, 31)? as u32;
    let line_words = 1u32 << log2_line_words;
    if line_words > size_words {
        return Err(format!(
            "{name} line of 2^{log2_line_words} = {line_words} words is larger than the cache ({size_words} words)"
        ));
    }
    if !size_words.is_multiple_of(line_words) {
        return Err(format!(
            "{name} size {size_words} words is not a multiple of its line size (2^{log2_line_words} = {line_words} words)"
        ));
    }
    let (area_mm2, energy_nj) = costs(&fields[4..], name)?;
    Ok(CacheLine { cache: CacheConfig { latency, size_words, banks, log2_line_words }, area_mm2, energy_nj, line })
}

fn memory_line(fields: &[&str]) -> Result<MemoryConfig, String> {
    check_count(fields, "MEMORY", MEMORY_SYNTAX, 2, 3)?;
    let max = u64::from(u32::MAX);
    let latency = whole(fields[0], "MEMORY latency", 0, max)? as u32;
    let size_words = whole(fields[1], "MEMORY size (words)", 1, MemoryConfig::MAX_SIZE_WORDS)?;
    let bandwidth_bytes_per_cycle = match fields.get(2) {
        Some(t) => whole(t, "MEMORY bandwidth (bytes per cycle)", 1, max)? as u32,
        None => MemoryConfig::DEFAULT_BANDWIDTH,
    };
    Ok(MemoryConfig { latency, size_words, bandwidth_bytes_per_cycle })
}

/// What has been read so far, with the line each part came from.
struct Parser<'a> {
    path: &'a Path,
    units: [Option<(UnitConfig, usize)>; UnitClass::COUNT],
    l1: Option<CacheLine>,
    l2: Option<CacheLine>,
    memory: Option<(MemoryConfig, usize)>,
}

impl<'a> Parser<'a> {
    fn new(path: &'a Path) -> Self {
        Parser { path, units: [None; UnitClass::COUNT], l1: None, l2: None, memory: None }
    }

    fn error(&self, line: Option<usize>, message: impl Into<String>) -> ConfigError {
        ConfigError::new(self.path, line, message)
    }

    /// The line an already given part came from.
    fn given_on(&self, part: Part) -> Option<usize> {
        match part {
            Part::Unit(c) => self.units[c.index()].map(|(_, l)| l),
            Part::L1 => self.l1.map(|c| c.line),
            Part::L2 => self.l2.map(|c| c.line),
            Part::Memory => self.memory.map(|(_, l)| l),
        }
    }

    fn parse(mut self, text: &str) -> Result<MachineConfig, ConfigError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let content = raw.split('#').next().unwrap_or("");
            let mut tokens = content.split_whitespace();
            let Some(name) = tokens.next() else { continue };
            let fields: Vec<&str> = tokens.collect();
            let Some(part) = Part::from_name(name) else {
                return Err(self.error(Some(line), unknown_name(name)));
            };
            if let Some(first) = self.given_on(part) {
                let also =
                    if part == Part::Unit(UnitClass::FpInv) { " (FPINVSQRT and FPINV are the same unit)" } else { "" };
                return Err(self.error(Some(line), format!("{} given twice: first on line {first}{also}", part.name())));
            }
            let path = self.path;
            let at = |m: String| ConfigError::new(path, Some(line), m);
            match part {
                Part::Unit(class) => {
                    let unit = unit_line(&fields, name).map_err(at)?;
                    self.units[class.index()] = Some((unit, line));
                }
                Part::L1 => self.l1 = Some(cache_line(&fields, "L1", line).map_err(at)?),
                Part::L2 => self.l2 = Some(cache_line(&fields, "L2", line).map_err(at)?),
                Part::Memory => self.memory = Some((memory_line(&fields).map_err(at)?, line)),
            }
        }
        self.finish()
    }

    fn finish(mut self) -> Result<MachineConfig, ConfigError> {
        if self.units[UnitClass::Debug.index()].is_none() {
            self.units[UnitClass::Debug.index()] = Some((DEFAULT_DEBUG, 0));
        }
        let inv = self.units[UnitClass::FpInv.index()];
        if let Some((inv, line)) = inv {
            // simtrax's placeholder divider: a copy of FPINV (latency, width and area).
            self.units[UnitClass::FpDiv.index()] = Some((inv, line));
        }

        let mut missing: Vec<&str> = UnitClass::ALL
            .into_iter()
            .filter(|&c| c != UnitClass::FpDiv && self.units[c.index()].is_none())
            .map(UnitClass::config_name)
            .collect();
        for (part, given) in
            [(Part::L1, self.l1.is_some()), (Part::L2, self.l2.is_some()), (Part::Memory, self.memory.is_some())]
        {
            if !given {
                missing.push(part.name());
            }
        }
        if !missing.is_empty() {
            return Err(self.error(
                None,
                format!(
                    "no line for {}: a config file gives every one of {KNOWN_NAMES} (only DEBUG may be left out; it defaults to 1 100)",
                    missing.join(", ")
                ),
            ));
        }

        let (Some(l1), Some(l2), Some((memory, _))) = (self.l1, self.l2, self.memory) else {
            return Err(self.error(None, "L1, L2 or MEMORY missing"));
        };
        if l1.cache.log2_line_words != l2.cache.log2_line_words {
            return Err(self.error(
                Some(l1.line.max(l2.line)),
                format!(
                    "L1 lines are 2^{} words but L2 lines are 2^{}: the line sizes must match (L1 on line {}, L2 on line {})",
                    l1.cache.log2_line_words, l2.cache.log2_line_words, l1.line, l2.line
                ),
            ));
        }

        let mut units = [DEFAULT_DEBUG; UnitClass::COUNT];
        for (slot, given) in units.iter_mut().zip(self.units) {
            match given {
                Some((unit, _)) => *slot = unit,
                None => return Err(self.error(None, "a unit is missing")),
            }
        }
        Ok(MachineConfig {
            units,
            l1: l1.cache,
            l1_area_mm2: l1.area_mm2,
            l1_energy_nj: l1.energy_nj,
            l2: l2.cache,
            l2_area_mm2: l2.area_mm2,
            l2_energy_nj: l2.energy_nj,
            memory,
            source: self.path.display().to_string(),
        })
    }
}

/// The message for a name that is not a part of the machine, with a hint where one helps.
fn unknown_name(name: &str) -> String {
    let upper = name.to_uppercase();
    let hint = if name == "FPDIV" {
        " (there is no FPDIV line: the divider is a copy of FPINV)".to_string()
    } else if upper != name && (Part::from_name(&upper).is_some() || upper == "FPDIV") {
        format!(" (names are upper case: {upper})")
    } else {
        String::new()
    };
    format!("unknown name {}{hint}; the known names are {KNOWN_NAMES}", quote(name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn configs_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs")
    }

    fn parse(text: &str) -> Result<MachineConfig, ConfigError> {
        MachineConfig::parse(text, Path::new("test.config"))
    }

    /// The default machine, written out, with `replace` swapped in for the line starting with the same name
    /// (or appended when no line has that name).
    fn default_text_with(replace: &str) -> String {
        let name = replace.split_whitespace().next().unwrap();
        let mut replaced = false;
        let mut lines: Vec<String> = MachineConfig::default()
            .describe()
            .lines()
            .map(|l| {
                if l.split_whitespace().next() == Some(name) {
                    replaced = true;
                    replace.to_string()
                } else {
                    l.to_string()
                }
            })
            .collect();
        if !replaced {
            lines.push(replace.to_string());
        }
        lines.join("\n")
    }

    /// The line number of the line of `text` that starts with `name`.
    fn line_of(text: &str, name: &str) -> usize {
        1 + text.lines().position(|l| l.split_whitespace().next() == Some(name)).unwrap()
    }

    /// Parses the default text with one line replaced and expects an error on that line containing `needle`.
    fn expect_line_error(replace: &str, needle: &str) {
        let text = default_text_with(replace);
        let name = replace.split_whitespace().next().unwrap();
        let err = parse(&text).expect_err(replace);
        assert_eq!(err.line, Some(line_of(&text, name)), "{replace}: {err}");
        assert!(err.message.contains(needle), "{replace}: {err} does not contain {needle:?}");
        assert_eq!(err.path, Path::new("test.config"));
    }

    const DEFAULT_FILE: &str = "\
FPADD 2 2
FPMIN 1 1
FPCMP 1 1
INTADD 1 1
FPMUL 2 1
INTMUL 1 1
FPINV 16 1
CONV 1 1
BLT 1 1
BITWISE 1 1
DEBUG 1 100
L1 1 8192 4 4
MEMORY 100 536870912
L2 3 131072 8 4
";

    #[test]
    fn default_has_the_values_of_default_config() {
        let d = MachineConfig::default();
        assert_eq!(*d.unit(UnitClass::FpAdd), UnitConfig::new(2, 2));
        assert_eq!(*d.unit(UnitClass::FpMul), UnitConfig::new(2, 1));
        assert_eq!(*d.unit(UnitClass::FpInv), UnitConfig::new(16, 1));
        assert_eq!(*d.unit(UnitClass::FpDiv), UnitConfig::new(16, 1));
        assert_eq!(*d.unit(UnitClass::Debug), UnitConfig::new(1, 100));
        for class in [UnitClass::FpMin, UnitClass::FpCmp, UnitClass::IntAdd, UnitClass::IntMul] {
            assert_eq!(*d.unit(class), UnitConfig::new(1, 1), "{class:?}");
        }
        for class in [UnitClass::Conv, UnitClass::Blt, UnitClass::Bitwise] {
            assert_eq!(*d.unit(class), UnitConfig::new(1, 1), "{class:?}");
        }
        assert_eq!(d.l1, CacheConfig { latency: 1, size_words: 8192, banks: 4, log2_line_words: 4 });
        assert_eq!(d.l2, CacheConfig { latency: 3, size_words: 131072, banks: 8, log2_line_words: 4 });
        assert_eq!(d.memory, MemoryConfig { latency: 100, size_words: 536870912, bandwidth_bytes_per_cycle: 256 });
        assert_eq!(d.source, "built-in default.config");
    }

    #[test]
    fn simtrax_default_text_parses_to_default() {
        let parsed = parse(DEFAULT_FILE).unwrap();
        assert_eq!(parsed.source, "test.config");
        assert_eq!(MachineConfig { source: MachineConfig::BUILT_IN.into(), ..parsed }, MachineConfig::default());
    }

    #[test]
    fn shipped_default_config_equals_default() {
        let path = configs_dir().join("default.config");
        let parsed = MachineConfig::from_file(&path).unwrap();
        assert_eq!(parsed.source, path.display().to_string());
        assert_eq!(MachineConfig { source: MachineConfig::BUILT_IN.into(), ..parsed }, MachineConfig::default());
    }

    #[test]
    fn shipped_tiny_config() {
        let c = MachineConfig::from_file(&configs_dir().join("tiny.config")).unwrap();
        let mut expected = MachineConfig::default();
        expected.unit_mut(UnitClass::FpAdd).count = 1;
        expected.memory.latency = 50;
        assert_eq!(*c.unit(UnitClass::FpAdd), UnitConfig::new(2, 1));
        assert_eq!(c.memory.latency, 50);
        assert_eq!(MachineConfig { source: expected.source.clone(), ..c }, expected);
    }

    #[test]
    fn shipped_bigcache_config() {
        let c = MachineConfig::from_file(&configs_dir().join("bigcache.config")).unwrap();
        assert_eq!(*c.unit(UnitClass::FpAdd), UnitConfig::new(2, 8));
        assert_eq!(*c.unit(UnitClass::FpMul), UnitConfig::new(2, 8));
        assert_eq!(*c.unit(UnitClass::IntMul), UnitConfig::new(1, 2));
        for class in [UnitClass::FpMin, UnitClass::FpCmp, UnitClass::IntAdd, UnitClass::Conv, UnitClass::Blt] {
            assert_eq!(*c.unit(class), UnitConfig::new(1, 16), "{class:?}");
        }
        assert_eq!(*c.unit(UnitClass::Bitwise), UnitConfig::new(1, 16));
        assert_eq!(*c.unit(UnitClass::FpInv), UnitConfig::new(16, 1));
        assert_eq!(*c.unit(UnitClass::FpDiv), UnitConfig::new(16, 1));
        assert_eq!(*c.unit(UnitClass::Debug), UnitConfig::new(1, 100));
        assert_eq!(c.l1, CacheConfig { latency: 1, size_words: 32768, banks: 16, log2_line_words: 4 });
        assert_eq!(c.l2, CacheConfig { latency: 3, size_words: 131072, banks: 16, log2_line_words: 4 });
        assert_eq!(c.memory, MemoryConfig { latency: 100, size_words: 1073741824, bandwidth_bytes_per_cycle: 256 });
    }

    #[test]
    fn describe_round_trips() {
        let mut rich = MachineConfig::default();
        *rich.unit_mut(UnitClass::FpAdd) =
            UnitConfig { latency: 3, count: 7, area_mm2: Some(0.003), energy_nj: Some(0.0074) };
        rich.unit_mut(UnitClass::Conv).area_mm2 = Some(1e-7);
        rich.l1_area_mm2 = Some(0.1 + 0.2);
        rich.l1_energy_nj = Some(123456.789);
        rich.l2_area_mm2 = Some(2.0);
        rich.memory.bandwidth_bytes_per_cycle = 64;
        rich.memory.size_words = MemoryConfig::MAX_SIZE_WORDS;
        let mut configs = vec![MachineConfig::default(), rich];
        for name in ["default.config", "tiny.config", "bigcache.config"] {
            configs.push(MachineConfig::from_file(&configs_dir().join(name)).unwrap());
        }
        for c in configs {
            let text = c.describe();
            let back = MachineConfig::parse(&text, Path::new("described")).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(back.source, "described");
            assert_eq!(MachineConfig { source: c.source.clone(), ..back }, c, "{text}");
        }
    }

    #[test]
    fn describe_names_the_source_and_every_part() {
        let text = MachineConfig::default().describe();
        assert!(text.starts_with("# Machine simulated (from built-in default.config)\n"), "{text}");
        for line in
            ["FPADD 2 2", "FPINV 16 1", "DEBUG 1 100", "L1 1 8192 4 4", "L2 3 131072 8 4", "MEMORY 100 536870912 256"]
        {
            assert!(text.lines().any(|l| l == line), "{line} not in\n{text}");
        }
        assert!(!text.lines().any(|l| l.starts_with("FPDIV")), "{text}");
        let odd = MachineConfig { source: "a\nFPADD 9 9".into(), ..MachineConfig::default() };
        assert_eq!(MachineConfig::parse(&odd.describe(), Path::new("x")).unwrap().unit(UnitClass::FpAdd).count, 2);
    }

    #[test]
    fn fpinv_makes_the_divider_and_fpinvsqrt_is_an_alias() {
        let c = parse(&default_text_with("FPINV 9 3 0.5 0.25")).unwrap();
        assert_eq!(
            *c.unit(UnitClass::FpInv),
            UnitConfig { latency: 9, count: 3, area_mm2: Some(0.5), energy_nj: Some(0.25) }
        );
        assert_eq!(c.unit(UnitClass::FpDiv), c.unit(UnitClass::FpInv));
        let alias = parse(&default_text_with("FPINV 9 3").replace("FPINV 9 3", "FPINVSQRT 5 2")).unwrap();
        assert_eq!(*alias.unit(UnitClass::FpDiv), UnitConfig::new(5, 2));
        let both = format!("{DEFAULT_FILE}FPINVSQRT 5 2\n");
        let err = parse(&both).unwrap_err();
        assert_eq!(err.line, Some(15));
        assert!(err.message.contains("FPINV given twice: first on line 7"), "{err}");
    }

    #[test]
    fn comments_whitespace_order_and_optional_fields() {
        let text = "\u{feff}# header\n\n   \t\n\
            MEMORY\t50  1024 128 # trailing comment\r\n\
            L2 3 2048 2 3 0.5\n\
            L1 1 64 1 3 0.25 0.125#no space\n\
            FPADD 2 2 0.003 0.0074\nFPMIN 1 1\nFPCMP 1 1\nINTADD 1 1\nFPMUL 2 1\nINTMUL 1 1\n\
            FPINV 16 1\nCONV 1 1\nBLT 1 1\nBITWISE\u{3000}1 1\n";
        let c = parse(text).unwrap();
        assert_eq!(c.memory, MemoryConfig { latency: 50, size_words: 1024, bandwidth_bytes_per_cycle: 128 });
        assert_eq!(c.l1, CacheConfig { latency: 1, size_words: 64, banks: 1, log2_line_words: 3 });
        assert_eq!((c.l1_area_mm2, c.l1_energy_nj), (Some(0.25), Some(0.125)));
        assert_eq!((c.l2_area_mm2, c.l2_energy_nj), (Some(0.5), None));
        assert_eq!(c.unit(UnitClass::FpAdd).area_mm2, Some(0.003));
        assert_eq!(c.unit(UnitClass::FpAdd).energy_nj, Some(0.0074));
        // DEBUG was left out.
        assert_eq!(*c.unit(UnitClass::Debug), UnitConfig::new(1, 100));
        assert_eq!(*c.unit(UnitClass::Bitwise), UnitConfig::new(1, 1));
        // Zero DRAM latency is allowed (an ideal memory); `+` signs are tolerated.
        let ideal = parse(&default_text_with("MEMORY 0 +64")).unwrap();
        assert_eq!(ideal.memory, MemoryConfig { latency: 0, size_words: 64, bandwidth_bytes_per_cycle: 256 });
    }

    #[test]
    fn empty_and_comment_only_files_name_everything_missing() {
        for text in ["", "\n\n", "# only a comment\n   # another\n", "\u{feff}", "#"] {
            let err = parse(text).unwrap_err();
            assert_eq!(err.line, None);
            assert!(err.message.starts_with("no line for FPADD, FPMIN,"), "{err}");
            assert!(err.message.contains("BITWISE, L1, L2, MEMORY:"), "{err}");
            let missing = err.message.split(':').next().unwrap();
            assert!(!missing.contains("DEBUG"), "DEBUG is not required: {err}");
            assert_eq!(err.to_string(), format!("test.config: {}", err.message));
        }
    }

    #[test]
    fn missing_parts_are_named() {
        let text: String = DEFAULT_FILE
            .lines()
            .filter(|l| !l.starts_with("FPMUL") && !l.starts_with("L2"))
            .map(|l| format!("{l}\n"))
            .collect();
        let err = parse(&text).unwrap_err();
        assert_eq!(err.line, None);
        assert!(err.message.starts_with("no line for FPMUL, L2:"), "{err}");
    }

    #[test]
    fn unknown_names() {
        let err = parse(&format!("{DEFAULT_FILE}STREAM 1 2\n")).unwrap_err();
        assert_eq!(err.line, Some(15));
        assert!(err.message.contains("unknown name 'STREAM'"), "{err}");
        assert!(err.message.contains(KNOWN_NAMES), "{err}");
        assert_eq!(err.to_string(), format!("test.config:15: {}", err.message));

        let err = parse(&format!("fpadd 2 2\n{DEFAULT_FILE}")).unwrap_err();
        assert_eq!(err.line, Some(1));
        assert!(err.message.contains("(names are upper case: FPADD)"), "{err}");

        let err = parse(&format!("{DEFAULT_FILE}\nFPDIV 16 1\n")).unwrap_err();
        assert_eq!(err.line, Some(16));
        assert!(err.message.contains("there is no FPDIV line"), "{err}");

        let err = parse("  ÄÖÜ→🦀 1 2\n").unwrap_err();
        assert_eq!(err.line, Some(1));
        assert!(err.message.contains("unknown name 'ÄÖÜ→🦀'"), "{err}");

        let long = "X".repeat(1000);
        let err = parse(&long).unwrap_err();
        assert!(err.message.len() < 300, "{err}");
    }

    #[test]
    fn duplicates_name_the_first_line() {
        let err = parse(&format!("{DEFAULT_FILE}\n# again\nL1 1 8192 4 4\n")).unwrap_err();
        assert_eq!(err.line, Some(17));
        assert!(err.message.contains("L1 given twice: first on line 12"), "{err}");
        let err = parse(&format!("DEBUG 1 1\n{DEFAULT_FILE}")).unwrap_err();
        assert_eq!(err.line, Some(12));
        assert!(err.message.contains("DEBUG given twice: first on line 1"), "{err}");
        let err = parse(&format!("{DEFAULT_FILE}MEMORY 1 1\n")).unwrap_err();
        assert_eq!(err.line, Some(15));
        assert!(err.message.contains("MEMORY given twice: first on line 13"), "{err}");
    }

    #[test]
    fn field_counts() {
        expect_line_error("FPADD", "FPADD is missing fields: found no fields after the name, expected 2");
        expect_line_error("FPADD 2", "FPADD is missing fields: found 1 field");
        expect_line_error("FPADD 2 2 1 1 1", "FPADD has too many fields: found 5 fields after the name, at most 4");
        expect_line_error("L1 1 8192 4", "L1 is missing fields: found 3 fields after the name, expected 4");
        expect_line_error("L2 3 131072 8 4 1 1 1", "L2 has too many fields: found 7 fields");
        expect_line_error("MEMORY 100", "MEMORY is missing fields: found 1 field after the name, expected 2");
        expect_line_error(
            "MEMORY 100 10 256 1",
            "MEMORY has too many fields: found 4 fields after the name, at most 3",
        );
        // The comment does not count as fields.
        assert!(parse(&default_text_with("FPADD 2 2 # 1 1 1")).is_ok());
    }

    #[test]
    fn bad_numbers() {
        expect_line_error("FPADD two 2", "FPADD latency must be a number (got 'two')");
        expect_line_error("FPADD 2 2.5", "FPADD count must be a whole number (got '2.5')");
        expect_line_error("FPADD -2 2", "FPADD latency must not be negative (got '-2')");
        expect_line_error("FPMUL 2 -1.5", "FPMUL count must not be negative");
        expect_line_error("FPADD 2 2 -0.1", "FPADD area (mm²) must not be negative");
        expect_line_error("FPADD 2 2 0.1 x", "FPADD energy (nJ) must be a number (got 'x')");
        expect_line_error("FPADD 2 2 inf", "FPADD area (mm²) must be a finite number");
        expect_line_error("FPADD 2 2 NaN", "FPADD area (mm²) must be a finite number");
        expect_line_error("FPADD 2 2 0.1 -1", "FPADD energy (nJ) must not be negative");
        expect_line_error("L1 1 -8192 4 4", "L1 size (words) must not be negative");
        expect_line_error("L2 3 131072 8 4 0.1 -2", "L2 energy (nJ) must not be negative");
        expect_line_error("MEMORY 100 lots", "MEMORY size (words) must be a number (got 'lots')");
        expect_line_error("MEMORY 100 10 -256", "MEMORY bandwidth (bytes per cycle) must not be negative");
        expect_line_error("FPADD 2 ２", "FPADD count must be a number (got '２')");
        expect_line_error("FPADD 0x2 2", "FPADD latency must be a number (got '0x2')");
    }

    #[test]
    fn huge_numbers() {
        expect_line_error("FPADD 4294967296 2", "FPADD latency 4294967296 is too large (at most 4294967295)");
        expect_line_error("FPADD 2 99999999999999999999999999", "is too large (at most 4294967295)");
        expect_line_error("FPADD 2 99999999999999999999999999", "FPADD count '999");
        expect_line_error("L1 1 4294967296 4 4", "L1 size (words) 4294967296 is too large");
        expect_line_error("MEMORY 100 4294967297", "MEMORY size (words) 4294967297 is too large (at most 4294967296)");
        expect_line_error("MEMORY 4294967296 10", "MEMORY latency 4294967296 is too large");
        expect_line_error("MEMORY 1 10 1e3", "MEMORY bandwidth (bytes per cycle) must be a whole number");
        let c = parse(&default_text_with("FPADD 4294967295 4294967295")).unwrap();
        assert_eq!(*c.unit(UnitClass::FpAdd), UnitConfig::new(u32::MAX, u32::MAX));
        assert_eq!(
            parse(&default_text_with("FPADD 2 2 1e300 1e-300")).unwrap().unit(UnitClass::FpAdd).area_mm2,
            Some(1e300)
        );
    }

    #[test]
    fn zero_where_one_is_needed() {
        expect_line_error("FPADD 2 0", "FPADD count must be at least 1 (got 0)");
        expect_line_error("DEBUG 1 0", "DEBUG count must be at least 1 (got 0)");
        expect_line_error("FPADD 0 2", "FPADD latency must be at least 1 (got 0)");
        expect_line_error("L1 0 8192 4 4", "L1 latency must be at least 1 (got 0)");
        expect_line_error("L1 1 8192 0 4", "L1 bank count must be at least 1 (got 0)");
        expect_line_error("L2 3 131072 0 4", "L2 bank count must be at least 1 (got 0)");
        expect_line_error("MEMORY 100 0", "MEMORY size (words) must be at least 1 (got 0)");
        expect_line_error("MEMORY 100 10 0", "MEMORY bandwidth (bytes per cycle) must be at least 1 (got 0)");
    }

    #[test]
    fn cache_geometry() {
        expect_line_error("L1 1 8 4 4", "L1 line of 2^4 = 16 words is larger than the cache (8 words)");
        expect_line_error("L1 1 0 4 4", "L1 line of 2^4 = 16 words is larger than the cache (0 words)");
        expect_line_error("L2 3 100 8 4", "L2 size 100 words is not a multiple of its line size (2^4 = 16 words)");
        expect_line_error("L1 1 8192 4 32", "L1 log2 line size 32 is too large (at most 31)");
        expect_line_error("L1 1 8192 4 4294967296", "L1 log2 line size 4294967296 is too large (at most 31)");
        expect_line_error("L2 3 1073741824 8 31", "L2 line of 2^31 = 2147483648 words is larger than the cache");
        expect_line_error("L2 3 4294967295 8 31", "L2 size 4294967295 words is not a multiple of its line size");
        // A non-power-of-two cache of whole lines, one-word lines and many banks are fine.
        let text = default_text_with("L1 1 48 100 0").replace("L2 3 131072 8 4", "L2 3 3 1 0");
        let c = parse(&text).unwrap();
        assert_eq!(c.l1, CacheConfig { latency: 1, size_words: 48, banks: 100, log2_line_words: 0 });
        assert_eq!(c.l2.size_words, 3);
    }

    #[test]
    fn line_sizes_must_match() {
        let text = default_text_with("L2 3 131072 8 5");
        let err = parse(&text).unwrap_err();
        // L2 comes after L1 in describe()'s order, so the error is on the L2 line.
        assert_eq!(err.line, Some(line_of(&text, "L2")));
        assert!(err.message.contains("L1 lines are 2^4 words but L2 lines are 2^5"), "{err}");
        // In simtrax's order L1 comes first too; put L1 last and the error moves to it.
        let moved = format!(
            "{}\nL1 1 8192 4 3\n",
            text.lines().filter(|l| !l.starts_with("L1")).collect::<Vec<_>>().join("\n")
        );
        let err = parse(&moved).unwrap_err();
        assert_eq!(err.line, Some(line_of(&moved, "L1")));
        assert!(err.message.contains("L1 lines are 2^3 words but L2 lines are 2^5"), "{err}");
    }

    #[test]
    fn from_file_errors_name_the_file() {
        let missing = configs_dir().join("no-such.config");
        let err = MachineConfig::from_file(&missing).unwrap_err();
        assert_eq!(err.path, missing);
        assert_eq!(err.line, None);
        assert!(err.to_string().starts_with(&format!("{}: cannot read the file", missing.display())), "{err}");

        let dir = std::env::temp_dir().join(format!("trax-config-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("latin1.config");
        std::fs::write(&bad, b"# ok\nFPADD 2 2 # caf\xe9\n").unwrap();
        let err = MachineConfig::from_file(&bad).unwrap_err();
        assert_eq!(err.line, Some(2));
        assert!(err.message.contains("not valid UTF-8"), "{err}");
        let err = MachineConfig::from_file(&dir).unwrap_err();
        assert_eq!(err.path, dir);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn odd_inputs_never_panic() {
        let odd = [
            "\0",
            "FPADD\0 2 2",
            "L1",
            "L1 # 1 2 3 4",
            "MEMORY -",
            "MEMORY + +",
            "FPADD - -",
            "FPADD -inf 2",
            "FPADD 2 2 -",
            "L1 1 1 1 18446744073709551616",
            "\r\r\r",
            "#\n#\n# \u{2028} FPADD 2 2",
            "\u{85}FPADD 2 2",
            "FPADD 2 2 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1",
            "𝔽ℙ𝔸𝔻𝔻 2 2",
        ];
        for text in odd {
            let err = parse(text).unwrap_err();
            assert!(!err.message.is_empty());
            let _ = err.to_string();
        }
    }
}
