//! A loaded machine: the memory image, the global registers and the settings.

use std::sync::atomic::{AtomicI32, Ordering};

use glam::Vec3;

use crate::layout::{self, Image, Layout, LayoutError, Settings, header};
use crate::memory::{Memory, RegionMap};
use crate::scene::Scene;

/// Number of global registers (`--num-globals`, simtrax's default).
pub const NUM_GLOBALS: usize = 8;

/// The global register file shared by all threads (backs `atomicinc` and friends).
/// An index outside the file reads as 0 and ignores writes.
#[derive(Debug)]
pub struct GlobalRegisters {
    regs: [AtomicI32; NUM_GLOBALS],
}

impl GlobalRegisters {
    fn new() -> Self {
        GlobalRegisters { regs: std::array::from_fn(|_| AtomicI32::new(0)) }
    }
    fn reg(&self, g: i32) -> Option<&AtomicI32> {
        usize::try_from(g).ok().and_then(|g| self.regs.get(g))
    }
    pub fn inc(&self, g: i32) -> i32 {
        self.reg(g).map_or(0, |r| r.fetch_add(1, Ordering::SeqCst))
    }
    pub fn dec(&self, g: i32) -> i32 {
        self.reg(g).map_or(0, |r| r.fetch_sub(1, Ordering::SeqCst))
    }
    pub fn read(&self, g: i32) -> i32 {
        self.reg(g).map_or(0, |r| r.load(Ordering::SeqCst))
    }
    pub fn set(&self, g: i32, v: i32) {
        if let Some(r) = self.reg(g) {
            r.store(v, Ordering::SeqCst)
        }
    }
}

/// Everything a run needs.
#[derive(Debug)]
pub struct Machine {
    image: Image,
    globals: GlobalRegisters,
    settings: Settings,
}

impl Machine {
    /// Lays out `scene` with `settings` (see [`crate::layout`]).
    pub fn load(scene: &Scene, settings: &Settings) -> Result<Machine, LayoutError> {
        let image = layout::build(scene, settings)?;
        Ok(Machine { image, globals: GlobalRegisters::new(), settings: *settings })
    }

    pub fn memory(&self) -> &Memory {
        &self.image.memory
    }
    pub fn regions(&self) -> &RegionMap {
        &self.image.regions
    }
    pub fn layout(&self) -> &Layout {
        &self.image.layout
    }
    pub fn globals(&self) -> &GlobalRegisters {
        &self.globals
    }
    /// The settings the machine was laid out with: the header as it was before any run.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The samples a pixel the next run's kernel takes: header word 17
    /// ([`header::NUM_SAMPLES`], what [`ThreadContext::num_samples`] reads). The settings'
    /// [`num_samples`](Settings::num_samples) until [`set_pass_samples`](Self::set_pass_samples)
    /// changes it.
    ///
    /// [`ThreadContext::num_samples`]: crate::context::ThreadContext::num_samples
    pub fn pass_samples(&self) -> u32 {
        self.memory().get(header::NUM_SAMPLES as i64).expect("the header is in memory")
    }

    /// Sets header word 17 to `samples`, the samples a pixel the kernel takes in the runs that
    /// follow (a pass of a render in passes). The only writer of that word after
    /// [`layout::build`]; `&mut self`, so never while a run reads the header.
    ///
    /// Panics if `samples` is 0 or more than the settings' `num_samples`, which the kernel's
    /// heap is sized for.
    pub fn set_pass_samples(&mut self, samples: u32) {
        assert!(
            (1..=self.settings.num_samples).contains(&samples),
            "a pass of {samples} samples a pixel on a machine laid out for 1 to {}",
            self.settings.num_samples
        );
        self.memory().set(header::NUM_SAMPLES as i64, samples);
    }
    pub fn bvh_depth(&self) -> usize {
        self.image.bvh_depth
    }
    pub fn width(&self) -> u32 {
        self.settings.width
    }
    pub fn height(&self) -> u32 {
        self.settings.height
    }

    /// The framebuffer's colours, row 0 (the bottom of the image) first.
    pub fn framebuffer(&self) -> Vec<Vec3> {
        let n = self.width() as usize * self.height() as usize;
        let words = self.memory().snapshot(self.layout().framebuffer as usize, 3 * n);
        words
            .chunks_exact(3)
            .map(|c| Vec3::new(f32::from_bits(c[0]), f32::from_bits(c[1]), f32::from_bits(c[2])))
            .collect()
    }

    /// The framebuffer's raw words (for bit-exact comparisons).
    pub fn framebuffer_words(&self) -> Vec<u32> {
        let n = self.width() as usize * self.height() as usize;
        self.memory().snapshot(self.layout().framebuffer as usize, 3 * n)
    }
}
