//! Word-addressed global memory, shared by every simulated thread.
//!
//! TRaX global memory is an array of 32-bit words, each seen as an int, a uint or a float
//! (simtrax's `FourByte` union), reached only through `loadi`/`loadf`/`storei`/`storef`.
//! Here each word is an [`AtomicU32`] accessed with relaxed ordering: loads are plain
//! machine loads (no locks on the load path) and concurrent stores from different pixels
//! are well defined, as on the hardware.

use std::fmt;
use std::sync::atomic::{AtomicU32, Ordering};

use serde::Serialize;

/// The regions of the TRaX memory image, in the order the loader lays them out.
/// Loads and stores are counted per region.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionKind {
    Header,
    Framebuffer,
    ZBuffer,
    Materials,
    Emission,
    BvhNodes,
    Triangles,
    TexCoords,
    VertexNormals,
    Costs,
    SubtreeSizes,
    RotatedFlags,
    Camera,
    Background,
    Light,
    Permutation,
    Hammersley,
    /// Ours: the emissive triangles, for kernels that sample area lights.
    Emitters,
    Queue,
    /// Free memory after the image, for kernels that keep data between passes (TRaX's
    /// `traxMalloc` heap lies there too).
    Heap,
    /// Words inside memory that belong to no region (alignment padding, the word after END).
    Unassigned,
}

impl RegionKind {
    pub const COUNT: usize = 21;
    pub const ALL: [RegionKind; Self::COUNT] = [
        RegionKind::Header,
        RegionKind::Framebuffer,
        RegionKind::ZBuffer,
        RegionKind::Materials,
        RegionKind::Emission,
        RegionKind::BvhNodes,
        RegionKind::Triangles,
        RegionKind::TexCoords,
        RegionKind::VertexNormals,
        RegionKind::Costs,
        RegionKind::SubtreeSizes,
        RegionKind::RotatedFlags,
        RegionKind::Camera,
        RegionKind::Background,
        RegionKind::Light,
        RegionKind::Permutation,
        RegionKind::Hammersley,
        RegionKind::Emitters,
        RegionKind::Queue,
        RegionKind::Heap,
        RegionKind::Unassigned,
    ];

    pub fn name(self) -> &'static str {
        match self {
            RegionKind::Header => "header",
            RegionKind::Framebuffer => "framebuffer",
            RegionKind::ZBuffer => "z-buffer",
            RegionKind::Materials => "materials",
            RegionKind::Emission => "emission",
            RegionKind::BvhNodes => "BVH nodes",
            RegionKind::Triangles => "triangles",
            RegionKind::TexCoords => "texture coordinates",
            RegionKind::VertexNormals => "vertex normals",
            RegionKind::Costs => "node costs",
            RegionKind::SubtreeSizes => "subtree sizes",
            RegionKind::RotatedFlags => "rotated flags",
            RegionKind::Camera => "camera",
            RegionKind::Background => "background",
            RegionKind::Light => "light",
            RegionKind::Permutation => "permutation table",
            RegionKind::Hammersley => "Hammersley points",
            RegionKind::Emitters => "emitters",
            RegionKind::Queue => "queue head/tail",
            RegionKind::Heap => "heap",
            RegionKind::Unassigned => "unassigned",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the region holds scene data the loader wrote (the header, the records read
    /// from the scene files, the BVH and the sample tables). While a kernel runs these words
    /// are read-only: a store to them is a fault. Kernels write the framebuffer, the z-buffer,
    /// the rotated flags, the queue and the heap.
    pub fn is_scene(self) -> bool {
        !matches!(
            self,
            RegionKind::Framebuffer
                | RegionKind::ZBuffer
                | RegionKind::RotatedFlags
                | RegionKind::Queue
                | RegionKind::Heap
                | RegionKind::Unassigned
        )
    }
}

impl fmt::Display for RegionKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A half-open range of word addresses `[start, end)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Region {
    pub kind: RegionKind,
    pub start: u32,
    pub end: u32,
}

impl Region {
    pub fn len(&self) -> u32 {
        self.end - self.start
    }
    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }
    pub fn contains(&self, addr: u32) -> bool {
        (self.start..self.end).contains(&addr)
    }
}

/// The regions of a memory image, sorted by address and not overlapping.
#[derive(Clone, Debug, Default)]
pub struct RegionMap {
    regions: Vec<Region>,
    by_kind: [Option<Region>; RegionKind::COUNT],
    /// Per page of `1 << PAGE_SHIFT` words, up to the end of the last region: the index of the
    /// first region that ends past the page's first word, where the search for an address of
    /// that page starts.
    pages: Vec<u16>,
    /// Per word up to the end of the last region, its region's [`RegionKind::index`]: the
    /// region of a load in one lookup.
    kinds: Box<[u8]>,
}

/// Words a page of [`RegionMap`]'s page table covers, as a power of two.
const PAGE_SHIFT: u32 = 5;

impl RegionMap {
    /// Builds the map; empty regions are dropped. Panics (a loader bug, never user input)
    /// if two regions overlap.
    pub fn new(mut regions: Vec<Region>) -> Self {
        regions.retain(|r| !r.is_empty());
        regions.sort_by_key(|r| r.start);
        for pair in regions.windows(2) {
            assert!(pair[0].end <= pair[1].start, "memory regions overlap: {:?} and {:?}", pair[0], pair[1]);
        }
        let mut by_kind = [None; RegionKind::COUNT];
        for r in &regions {
            by_kind[r.kind.index()] = Some(*r);
        }
        let end = regions.last().map_or(0, |r| r.end as u64);
        let pages = match u16::try_from(regions.len()) {
            Ok(_) => (0..end.div_ceil(1 << PAGE_SHIFT))
                .map(|page| regions.partition_point(|r| (r.end as u64) <= page << PAGE_SHIFT) as u16)
                .collect(),
            // too many regions for the table's entries: every lookup searches them all
            Err(_) => Vec::new(),
        };
        let mut kinds = vec![RegionKind::Unassigned.index() as u8; end as usize].into_boxed_slice();
        for r in &regions {
            kinds[r.start as usize..r.end as usize].fill(r.kind.index() as u8);
        }
        RegionMap { regions, by_kind, pages, kinds }
    }

    /// The [`RegionKind::index`] of the region holding `addr` ([`RegionKind::Unassigned`]'s for a gap).
    #[inline(always)]
    pub fn kind_index(&self, addr: u32) -> usize {
        self.kinds.get(addr as usize).map_or(RegionKind::Unassigned.index(), |&k| k as usize)
    }

    /// The table behind [`RegionMap::kind_index`]: per word up to the end of the last region,
    /// its region's [`RegionKind::index`].
    pub fn kinds(&self) -> &[u8] {
        &self.kinds
    }

    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// The region of `kind` (each kind occurs once), in constant time.
    #[inline]
    pub fn get(&self, kind: RegionKind) -> Option<Region> {
        self.by_kind[kind.index()]
    }

    /// The region holding `addr`, or [`RegionKind::Unassigned`] for a gap.
    #[inline]
    pub fn classify(&self, addr: u32) -> RegionKind {
        self.region_at(addr).kind
    }

    /// The region holding `addr`; for a gap between regions (or past the last one), an
    /// [`RegionKind::Unassigned`] region spanning the gap.
    #[inline]
    pub fn region_at(&self, addr: u32) -> Region {
        let i = match self.pages.get((addr >> PAGE_SHIFT) as usize) {
            // the regions that end within the page before `addr` are few
            Some(&first) => {
                let mut i = first as usize;
                while self.regions.get(i).is_some_and(|r| r.end <= addr) {
                    i += 1;
                }
                i
            }
            None => self.regions.partition_point(|r| r.end <= addr),
        };
        match self.regions.get(i) {
            Some(r) if r.start <= addr => *r,
            next => Region {
                kind: RegionKind::Unassigned,
                start: if i == 0 { 0 } else { self.regions[i - 1].end },
                end: next.map_or(u32::MAX, |r| r.start),
            },
        }
    }

    /// The region whose words lie closest to `addr` (for error messages).
    pub fn nearest(&self, addr: i64) -> Option<Region> {
        self.regions.iter().copied().min_by_key(|r| {
            if addr < r.start as i64 {
                r.start as i64 - addr
            } else if addr >= r.end as i64 {
                addr - r.end as i64 + 1
            } else {
                0
            }
        })
    }
}

/// Global memory: `len` words, all zero at first.
pub struct Memory {
    words: Box<[AtomicU32]>,
}

impl fmt::Debug for Memory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Memory").field("words", &self.words.len()).finish()
    }
}

impl Memory {
    pub fn new(len: usize) -> Self {
        Memory { words: (0..len).map(|_| AtomicU32::new(0)).collect() }
    }

    pub fn len(&self) -> usize {
        self.words.len()
    }

    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// The word at `addr`, or `None` outside memory.
    #[inline]
    pub fn get(&self, addr: i64) -> Option<u32> {
        let i = usize::try_from(addr).ok()?;
        self.words.get(i).map(|w| w.load(Ordering::Relaxed))
    }

    /// Writes the word at `addr`; `false` outside memory.
    #[inline]
    pub fn set(&self, addr: i64, value: u32) -> bool {
        match usize::try_from(addr).ok().and_then(|i| self.words.get(i)) {
            Some(w) => {
                w.store(value, Ordering::Relaxed);
                true
            }
            None => false,
        }
    }

    /// `N` consecutive words from `addr`, or `None` if any lies outside memory.
    #[inline]
    pub fn get_n<const N: usize>(&self, addr: i64) -> Option<[u32; N]> {
        let start = usize::try_from(addr).ok()?;
        let slice = self.words.get(start..start.checked_add(N)?)?;
        Some(std::array::from_fn(|k| slice[k].load(Ordering::Relaxed)))
    }

    /// Every word, for the context's loads.
    #[inline]
    pub(crate) fn words(&self) -> &[AtomicU32] {
        &self.words
    }

    /// The words of `region` (empty if it does not lie inside memory), for readers that check
    /// a record against the region once and then read its words directly.
    #[inline]
    pub(crate) fn region_words(&self, region: Region) -> &[AtomicU32] {
        self.words.get(region.start as usize..region.end as usize).unwrap_or(&[])
    }

    /// Host-side copy of a range of words (for output and tests; not counted).
    pub fn snapshot(&self, start: usize, len: usize) -> Vec<u32> {
        self.words[start..start + len].iter().map(|w| w.load(Ordering::Relaxed)).collect()
    }

    /// Host-side write used by the loader (not counted).
    pub fn write_f32s(&self, start: usize, values: &[f32]) {
        for (k, v) in values.iter().enumerate() {
            self.words[start + k].store(v.to_bits(), Ordering::Relaxed);
        }
    }

    /// Host-side write used by the loader (not counted).
    pub fn write_i32s(&self, start: usize, values: &[i32]) {
        for (k, v) in values.iter().enumerate() {
            self.words[start + k].store(*v as u32, Ordering::Relaxed);
        }
    }

    pub fn read_f32(&self, addr: usize) -> f32 {
        f32::from_bits(self.words[addr].load(Ordering::Relaxed))
    }

    pub fn read_i32(&self, addr: usize) -> i32 {
        self.words[addr].load(Ordering::Relaxed) as i32
    }
}

/// Whether a faulting access was a load or a store.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AccessKind {
    Load,
    Store,
}

/// An access outside global memory (simtrax: `L1 MEMORY FAULT`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryFault {
    pub pixel: (u32, u32),
    pub access: AccessKind,
    pub address: i64,
    pub memory_words: usize,
    pub nearest: Option<Region>,
}

impl fmt::Display for MemoryFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.access {
            AccessKind::Load => "load from",
            AccessKind::Store => "store to",
        };
        write!(
            f,
            "memory fault at pixel (i={}, j={}): {} word {} is outside memory (words 0..{})",
            self.pixel.0, self.pixel.1, what, self.address, self.memory_words
        )?;
        if let Some(r) = self.nearest {
            let rel = if self.address < r.start as i64 {
                format!("{} words before", r.start as i64 - self.address)
            } else {
                format!("{} words past the end of", self.address - r.end as i64 + 1)
            };
            write!(f, "; it is {} the {} region (words {}..{})", rel, r.kind, r.start, r.end)?;
        }
        Ok(())
    }
}

impl std::error::Error for MemoryFault {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classify_and_nearest() {
        let map = RegionMap::new(vec![
            Region { kind: RegionKind::Header, start: 0, end: 42 },
            Region { kind: RegionKind::Framebuffer, start: 42, end: 54 },
            Region { kind: RegionKind::Materials, start: 60, end: 85 },
        ]);
        assert_eq!(map.classify(0), RegionKind::Header);
        assert_eq!(map.classify(41), RegionKind::Header);
        assert_eq!(map.classify(42), RegionKind::Framebuffer);
        assert_eq!(map.classify(55), RegionKind::Unassigned);
        assert_eq!(map.classify(84), RegionKind::Materials);
        assert_eq!(map.classify(85), RegionKind::Unassigned);
        assert_eq!(map.region_at(55), Region { kind: RegionKind::Unassigned, start: 54, end: 60 });
        assert_eq!(map.region_at(90), Region { kind: RegionKind::Unassigned, start: 85, end: u32::MAX });
        assert_eq!(map.region_at(43), Region { kind: RegionKind::Framebuffer, start: 42, end: 54 });
        assert_eq!(map.nearest(-3).unwrap().kind, RegionKind::Header);
        assert_eq!(map.nearest(90).unwrap().kind, RegionKind::Materials);
    }

    #[test]
    fn page_table_lookup_agrees_with_a_search() {
        // small regions, several to a page, gaps, and a region spanning many pages
        let map = RegionMap::new(vec![
            Region { kind: RegionKind::Header, start: 0, end: 42 },
            Region { kind: RegionKind::Camera, start: 42, end: 50 },
            Region { kind: RegionKind::Light, start: 50, end: 53 },
            Region { kind: RegionKind::Background, start: 53, end: 56 },
            Region { kind: RegionKind::Framebuffer, start: 61, end: 64 },
            Region { kind: RegionKind::Materials, start: 64, end: 65 },
            Region { kind: RegionKind::Triangles, start: 96, end: 400 },
            Region { kind: RegionKind::BvhNodes, start: 401, end: 431 },
        ]);
        let search = |addr: u32| {
            let before = map.regions.iter().rfind(|r| r.end <= addr);
            let next = map.regions.iter().find(|r| r.end > addr);
            match next {
                Some(r) if r.start <= addr => *r,
                _ => Region {
                    kind: RegionKind::Unassigned,
                    start: before.map_or(0, |r| r.end),
                    end: next.map_or(u32::MAX, |r| r.start),
                },
            }
        };
        for addr in (0..600).chain([u32::MAX - 1, u32::MAX]) {
            assert_eq!(map.region_at(addr), search(addr), "address {addr}");
        }
    }

    #[test]
    #[should_panic(expected = "overlap")]
    fn overlapping_regions_are_a_bug() {
        RegionMap::new(vec![
            Region { kind: RegionKind::Header, start: 0, end: 42 },
            Region { kind: RegionKind::Framebuffer, start: 41, end: 54 },
        ]);
    }

    #[test]
    fn out_of_range_access_is_none() {
        let m = Memory::new(4);
        assert!(m.set(3, 7));
        assert_eq!(m.get(3), Some(7));
        assert_eq!(m.get(4), None);
        assert_eq!(m.get(-1), None);
        assert!(!m.set(4, 1));
        assert_eq!(m.get_n::<2>(2), Some([0, 7]));
        assert_eq!(m.get_n::<2>(3), None);
    }

    #[test]
    fn fault_message_names_pixel_address_and_region() {
        let fault = MemoryFault {
            pixel: (3, 5),
            access: AccessKind::Load,
            address: 100,
            memory_words: 90,
            nearest: Some(Region { kind: RegionKind::Materials, start: 60, end: 85 }),
        };
        let msg = fault.to_string();
        assert!(msg.contains("pixel (i=3, j=5)"), "{msg}");
        assert!(msg.contains("word 100"), "{msg}");
        assert!(msg.contains("16 words past the end of the materials region"), "{msg}");
    }
}
