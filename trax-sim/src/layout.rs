//! The TRaX memory image: where the loader puts each part of the scene.
//!
//! Header words 0-41 keep the meanings simtrax's default loader (`LoadMemory.cc`) gives them
//! (see [`header`]). After the header come, in this order:
//!
//! framebuffer @ 42 (3·W·H floats, pixel `p = i·W + j` at `42 + 3p`, row 0 at the bottom)
//! → z-buffer (W·H floats, 1e6) → materials @ `42 + 4·W·H` (25 words each, the default grey
//! appended) → **emission table** (ours, in the slot TRaX uses for textures: 3 floats of MTL
//! `Ke` per material id, address in header word 20) → one word, then up to the next multiple
//! of 8 strictly above → BVH nodes (8 words each) → triangles (11 words each, BVH order) →
//! texture coordinates (9 floats a triangle) → vertex normals (9 floats a triangle) → node
//! costs → subtree sizes → rotated flags (one word a node each) → camera at end + 1 (34 words)
//! → background at camera + 35 (3 floats, [`Settings::background`], TRaX's white by default) → light (3 floats of position, then, ours,
//! 3 floats of intensity, the emitter list's address and its length) → permutation table
//! (512 ints) → Hammersley points (512 floats) → **emitter list** (ours: 2 words for each
//! triangle whose material emits, in BVH order: the triangle's address, and the running sum of
//! the emitters' areas up to and including it, so a kernel can pick one by area) →
//! END (word 14), followed by the two queue words `mem[END] = mem[END+1] = END + 2`, and the
//! heap a kernel asked for (`Settings::heap_words`, zeroed).
//!
//! Memory holds exactly the image and the heap (TRaX allocates its configured `MEMORY` size, 2 GB by
//! default); word 15 is the last valid address.

use std::fmt;

use glam::Vec3;

use crate::bvh::{self, FlatBvh, NODE_WORDS, TRIANGLE_WORDS};
use crate::camera::{CAMERA_WORDS, camera_block};
use crate::memory::{Memory, Region, RegionKind, RegionMap};
use crate::scene::{Material, Scene};

pub const MATERIAL_WORDS: usize = 25;
pub const HEADER_WORDS: u32 = 42;
pub const FRAMEBUFFER: u32 = 42;
pub const LIGHT_WORDS: usize = 8;
/// Words of an emitter list entry: triangle address, cumulative area.
pub const EMITTER_WORDS: usize = 2;
pub const PERMUTATION_WORDS: usize = 512;
pub const HAMMERSLEY_POINTS: usize = 64;
pub const HAMMERSLEY_DIMS: usize = 8;

/// Header word indices, with TRaX's names (`trax.hpp`).
pub mod header {
    pub const XRES: i32 = 1;
    pub const INV_XRES: i32 = 2;
    pub const F_XRES: i32 = 3;
    pub const YRES: i32 = 4;
    pub const INV_YRES: i32 = 5;
    pub const F_YRES: i32 = 6;
    pub const START_FB: i32 = 7;
    pub const START_SCENE: i32 = 8;
    pub const START_MATLS: i32 = 9;
    pub const START_CAMERA: i32 = 10;
    pub const START_BG: i32 = 11;
    pub const START_LIGHT: i32 = 12;
    pub const START_PERMUTE: i32 = 13;
    pub const END_MEMORY: i32 = 14;
    pub const MEM_SIZE: i32 = 15;
    pub const RAY_DEPTH: i32 = 16;
    pub const NUM_SAMPLES: i32 = 17;
    pub const EPSILON: i32 = 18;
    pub const START_HAMMERSLEY: i32 = 19;
    /// Unused by TRaX (formerly the atominc address); ours: the emission table.
    pub const START_EMISSION: i32 = 20;
    pub const NUM_NODES: i32 = 21;
    pub const START_COSTS: i32 = 22;
    pub const LOG2_THREADS: i32 = 23;
    pub const START_ALT_BVH: i32 = 24;
    pub const THREADS: i32 = 25;
    pub const START_SUBTREE_SIZES: i32 = 26;
    pub const START_ROTATED_FLAGS: i32 = 27;
    pub const START_TRIANGLES: i32 = 28;
    pub const NUM_TRIANGLES: i32 = 29;
    pub const START_TEX_COORDS: i32 = 30;
    pub const START_ZBUFFER: i32 = 31;
    pub const START_PARENT_POINTERS: i32 = 32;
    pub const START_SUBTREE_IDS: i32 = 33;
    pub const NUM_SUBTREES: i32 = 34;
    pub const NUM_TMS: i32 = 35;
    pub const START_VERTEX_NORMALS: i32 = 36;
    pub const NUM_INTERIOR_SUBTREES: i32 = 37;
    pub const PACK_SPLIT_AXIS: i32 = 38;
    pub const NUM_MATLS: i32 = 39;
    pub const QUEUE_PIXELS: i32 = 40;
    pub const QUEUE_ZERO: i32 = 41;
}

/// The simulated chip: how many hardware threads there are and how they are grouped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Hardware {
    pub num_l2s: u32,
    /// TMs per L2 (`--num-TMs`).
    pub num_tms: u32,
    /// Thread processors per TM (`--num-thread-procs`).
    pub thread_procs: u32,
    /// Hardware threads per thread processor (`--threads-per-proc`).
    pub threads_per_proc: u32,
}

impl Default for Hardware {
    /// simtrax's example run (`samples/scripts/single_run.sh`): 4 TMs of 32 threads, one L2.
    fn default() -> Self {
        Hardware { num_l2s: 1, num_tms: 4, thread_procs: 32, threads_per_proc: 1 }
    }
}

impl Hardware {
    /// Hardware threads in one TM (saturating; [`Settings::validate`] bounds the total).
    pub fn threads_per_tm(&self) -> u32 {
        self.thread_procs.saturating_mul(self.threads_per_proc)
    }
    /// Hardware threads on the chip (saturating; [`Settings::validate`] bounds it).
    pub fn total_threads(&self) -> u32 {
        self.num_l2s.saturating_mul(self.num_tms).saturating_mul(self.threads_per_tm())
    }
}

/// Render settings that the loader writes into the header.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    /// Header word 17 as the machine is laid out ([`header::NUM_SAMPLES`], TRaX's
    /// `num_samples`, what a kernel reads with
    /// [`ThreadContext::num_samples`](crate::context::ThreadContext::num_samples)): the samples
    /// a pixel the kernel takes in one run, and what [`heap_words`](Self::heap_words) is sized
    /// for. A render in passes lays the machine out for its largest pass and gives each pass its
    /// own count with [`Machine::set_pass_samples`](crate::machine::Machine::set_pass_samples),
    /// never more than this.
    pub num_samples: u32,
    pub ray_depth: u32,
    pub epsilon: f32,
    /// The camera's far distance (`--far-value`).
    pub far: f32,
    pub hardware: Hardware,
    /// The background colour, linear RGB, written at header word 11's address: what a camera
    /// ray that hits nothing shows. TRaX's loader writes white; simtrax's `--background`.
    pub background: [f32; 3],
    /// Words of free memory after the image (region "heap", from `END + 2` to word 15),
    /// for kernels that keep data between passes. TRaX's memory is all free past END.
    pub heap_words: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            width: 128,
            height: 128,
            num_samples: 1,
            ray_depth: 1,
            epsilon: 1e-4,
            far: 1000.0,
            hardware: Hardware::default(),
            background: [1.0; 3],
            heap_words: 0,
        }
    }
}

/// Largest image side we accept.
pub const MAX_RESOLUTION: u32 = 1 << 15;
/// Largest `--num-samples` and `--ray-depth` we accept.
pub const MAX_SAMPLES: u32 = 1 << 20;
pub const MAX_RAY_DEPTH: u32 = 1 << 16;

/// Why a memory image could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum LayoutError {
    /// A setting out of its range: (setting name, value, what is allowed).
    Setting { name: &'static str, value: String, allowed: String },
    /// The image would not fit TRaX's 32-bit signed word addresses.
    TooLarge { words: u64 },
    /// The image would need more memory than the machine has free.
    OutOfMemory { bytes: u64, available: u64 },
    /// The scene has no triangles.
    EmptyScene,
    /// The BVH is deeper than the traversal stack.
    TooDeep { depth: usize },
}

impl fmt::Display for LayoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LayoutError::Setting { name, value, allowed } => {
                write!(f, "{name} = {value} is out of range: {allowed}")
            }
            LayoutError::TooLarge { words } => write!(
                f,
                "the memory image would need {words} words, more than TRaX's 32-bit signed addresses reach ({}); lower the resolution",
                i32::MAX
            ),
            LayoutError::OutOfMemory { bytes, available } => write!(
                f,
                "the memory image would need {:.1} GiB, but only {:.1} GiB of memory is available; lower the resolution",
                *bytes as f64 / (1u64 << 30) as f64,
                *available as f64 / (1u64 << 30) as f64
            ),
            LayoutError::EmptyScene => write!(f, "the scene has no triangles"),
            LayoutError::TooDeep { depth } => {
                write!(f, "the BVH is {depth} levels deep, more than the traversal stack holds ({})", bvh::MAX_DEPTH)
            }
        }
    }
}

impl std::error::Error for LayoutError {}

impl Settings {
    /// Checks every setting's range (before anything is allocated).
    pub fn validate(&self) -> Result<(), LayoutError> {
        let range = |name: &'static str, v: u32, max: u32| {
            if v == 0 || v > max {
                Err(LayoutError::Setting { name, value: v.to_string(), allowed: format!("1 to {max}") })
            } else {
                Ok(())
            }
        };
        range("width", self.width, MAX_RESOLUTION)?;
        range("height", self.height, MAX_RESOLUTION)?;
        range("num-samples", self.num_samples, MAX_SAMPLES)?;
        range("ray-depth", self.ray_depth, MAX_RAY_DEPTH)?;
        let hw = self.hardware;
        range("num-l2s", hw.num_l2s, 1024)?;
        range("num-TMs", hw.num_tms, 1 << 16)?;
        range("num-thread-procs", hw.thread_procs, 1 << 16)?;
        range("threads-per-proc", hw.threads_per_proc, 1 << 10)?;
        let total = hw.num_l2s as u64 * hw.num_tms as u64 * hw.thread_procs as u64 * hw.threads_per_proc as u64;
        if total > 1 << 24 {
            return Err(LayoutError::Setting {
                name: "hardware threads",
                value: format!("{total} (L2s x TMs x thread processors x threads per processor)"),
                allowed: format!("at most {}", 1 << 24),
            });
        }
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return Err(LayoutError::Setting {
                name: "epsilon",
                value: self.epsilon.to_string(),
                allowed: "a finite number >= 0".into(),
            });
        }
        if !self.background.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(LayoutError::Setting {
                name: "background",
                value: format!("{:?}", self.background),
                allowed: "three finite numbers >= 0".into(),
            });
        }
        if !(self.far.is_finite() && self.far > 0.0) {
            return Err(LayoutError::Setting {
                name: "far-value",
                value: self.far.to_string(),
                allowed: "a finite number > 0".into(),
            });
        }
        Ok(())
    }
}

/// Addresses of every region of one memory image.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Layout {
    pub framebuffer: u32,
    pub zbuffer: u32,
    pub materials: u32,
    pub num_materials: u32,
    pub emission: u32,
    pub nodes: u32,
    pub num_nodes: u32,
    pub triangles: u32,
    pub num_triangles: u32,
    pub tex_coords: u32,
    pub vertex_normals: u32,
    pub costs: u32,
    pub subtree_sizes: u32,
    pub rotated_flags: u32,
    pub camera: u32,
    pub background: u32,
    pub light: u32,
    pub permutation: u32,
    pub hammersley: u32,
    pub emitters: u32,
    pub num_emitters: u32,
    /// Word 14: the first word after the image (the queue head).
    pub end: u32,
    /// Start of the heap (`END + 2`) and its size.
    pub heap: u32,
    pub heap_words: u32,
    /// Words of memory in all (`END + 2 + heap_words`).
    pub memory_words: u32,
}

impl Layout {
    /// Computes the addresses for an image of `width`·`height` pixels with `materials`
    /// materials (the default grey included), `nodes` BVH nodes, `triangles` triangles and a
    /// heap of `heap_words`. Fails, without allocating, if the image would not fit 32-bit
    /// signed addresses.
    pub fn compute(
        width: u32,
        height: u32,
        materials: u32,
        nodes: u32,
        triangles: u32,
        emitters: u32,
        heap_words: u32,
    ) -> Result<Layout, LayoutError> {
        let wh = width as u64 * height as u64;
        let (m, n, t) = (materials as u64, nodes as u64, triangles as u64);
        let framebuffer = FRAMEBUFFER as u64;
        let zbuffer = framebuffer + 3 * wh;
        let materials_at = framebuffer + 4 * wh;
        let emission = materials_at + MATERIAL_WORDS as u64 * m;
        let mut pos = emission + 3 * m + 1;
        pos += 8 - pos % 8;
        let nodes_at = pos;
        let triangles_at = nodes_at + NODE_WORDS as u64 * n;
        let tex_coords = triangles_at + TRIANGLE_WORDS as u64 * t;
        let vertex_normals = tex_coords + 9 * t;
        let costs = vertex_normals + 9 * t;
        let subtree_sizes = costs + n;
        let rotated_flags = subtree_sizes + n;
        let camera = rotated_flags + n + 1;
        let background = camera + 35;
        let light = background + 3;
        let permutation = light + LIGHT_WORDS as u64;
        let hammersley = permutation + PERMUTATION_WORDS as u64;
        let emitters_at = hammersley + (HAMMERSLEY_POINTS * HAMMERSLEY_DIMS) as u64;
        let end = emitters_at + EMITTER_WORDS as u64 * emitters as u64;
        let heap = end + 2;
        let memory_words = heap + heap_words as u64;
        if memory_words > i32::MAX as u64 {
            return Err(LayoutError::TooLarge { words: memory_words });
        }
        let w = |x: u64| x as u32;
        Ok(Layout {
            framebuffer: w(framebuffer),
            zbuffer: w(zbuffer),
            materials: w(materials_at),
            num_materials: materials,
            emission: w(emission),
            nodes: w(nodes_at),
            num_nodes: nodes,
            triangles: w(triangles_at),
            num_triangles: triangles,
            tex_coords: w(tex_coords),
            vertex_normals: w(vertex_normals),
            costs: w(costs),
            subtree_sizes: w(subtree_sizes),
            rotated_flags: w(rotated_flags),
            camera: w(camera),
            background: w(background),
            light: w(light),
            permutation: w(permutation),
            hammersley: w(hammersley),
            emitters: w(emitters_at),
            num_emitters: emitters,
            end: w(end),
            heap: w(heap),
            heap_words,
            memory_words: w(memory_words),
        })
    }

    /// The regions, for statistics and error messages.
    pub fn regions(&self) -> RegionMap {
        let r = |kind, start: u32, len: u32| Region { kind, start, end: start + len };
        let wh = (self.zbuffer - self.framebuffer) / 3;
        RegionMap::new(vec![
            r(RegionKind::Header, 0, HEADER_WORDS),
            r(RegionKind::Framebuffer, self.framebuffer, 3 * wh),
            r(RegionKind::ZBuffer, self.zbuffer, wh),
            r(RegionKind::Materials, self.materials, MATERIAL_WORDS as u32 * self.num_materials),
            r(RegionKind::Emission, self.emission, 3 * self.num_materials),
            r(RegionKind::BvhNodes, self.nodes, NODE_WORDS as u32 * self.num_nodes),
            r(RegionKind::Triangles, self.triangles, TRIANGLE_WORDS as u32 * self.num_triangles),
            r(RegionKind::TexCoords, self.tex_coords, 9 * self.num_triangles),
            r(RegionKind::VertexNormals, self.vertex_normals, 9 * self.num_triangles),
            r(RegionKind::Costs, self.costs, self.num_nodes),
            r(RegionKind::SubtreeSizes, self.subtree_sizes, self.num_nodes),
            r(RegionKind::RotatedFlags, self.rotated_flags, self.num_nodes),
            r(RegionKind::Camera, self.camera, CAMERA_WORDS as u32),
            r(RegionKind::Background, self.background, 3),
            r(RegionKind::Light, self.light, LIGHT_WORDS as u32),
            r(RegionKind::Permutation, self.permutation, PERMUTATION_WORDS as u32),
            r(RegionKind::Hammersley, self.hammersley, (HAMMERSLEY_POINTS * HAMMERSLEY_DIMS) as u32),
            r(RegionKind::Emitters, self.emitters, EMITTER_WORDS as u32 * self.num_emitters),
            r(RegionKind::Queue, self.end, 2),
            r(RegionKind::Heap, self.heap, self.heap_words),
        ])
    }
}

/// Ken Perlin's reference permutation of 0..=255 (the table of "Improved Noise", 2002).
pub const PERLIN_PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69, 142, 8, 99, 37, 240,
    21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219, 203, 117, 35, 11, 32, 57, 177, 33, 88,
    237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83,
    111, 229, 122, 60, 211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216,
    80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173, 186,
    3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206, 59, 227, 47, 16, 58, 17,
    182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153, 101, 155, 167, 43, 172, 9, 129,
    22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238,
    210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184,
    84, 204, 176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141, 128, 195,
    78, 66, 215, 61, 156, 180,
];

/// Radical inverse of `k` in base `b`.
fn radical_inverse(mut k: u32, b: u32) -> f32 {
    let (mut inv, mut f) = (0.0f64, 1.0 / b as f64);
    while k > 0 {
        inv += (k % b) as f64 * f;
        k /= b;
        f /= b as f64;
    }
    inv as f32
}

/// 64 Hammersley points in 8 dimensions, point-major: point k is
/// `(k/64, φ2(k), φ3(k), φ5(k), φ7(k), φ11(k), φ13(k), φ17(k))`.
pub fn hammersley() -> Vec<f32> {
    const PRIMES: [u32; 7] = [2, 3, 5, 7, 11, 13, 17];
    let mut out = Vec::with_capacity(HAMMERSLEY_POINTS * HAMMERSLEY_DIMS);
    for k in 0..HAMMERSLEY_POINTS as u32 {
        out.push(k as f32 / HAMMERSLEY_POINTS as f32);
        out.extend(PRIMES.iter().map(|&b| radical_inverse(k, b)));
    }
    out
}

fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuses a layout whose memory (4 bytes a word) exceeds `available` bytes, if known.
pub fn check_memory(layout: &Layout, available: Option<u64>) -> Result<(), LayoutError> {
    let bytes = layout.memory_words as u64 * 4;
    match available {
        Some(available) if bytes > available => Err(LayoutError::OutOfMemory { bytes, available }),
        _ => Ok(()),
    }
}

/// A memory image ready to run.
#[derive(Debug)]
pub struct Image {
    pub memory: Memory,
    pub layout: Layout,
    pub regions: RegionMap,
    pub bvh_depth: usize,
}

/// Lays `scene` out in memory with `settings`, as simtrax's loader does.
pub fn build(scene: &Scene, settings: &Settings) -> Result<Image, LayoutError> {
    settings.validate()?;
    if scene.triangles.is_empty() {
        return Err(LayoutError::EmptyScene);
    }
    let mut materials = scene.materials.clone();
    materials.push(Material::default_grey());
    let default_id = (materials.len() - 1) as u32;

    let positions: Vec<[Vec3; 3]> = scene.triangles.iter().map(|t| t.p).collect();
    let flat: FlatBvh = bvh::build(&positions);
    // whether the triangle in each BVH slot emits light
    let emissive: Vec<bool> = flat
        .order
        .iter()
        .map(|&src| {
            let m = scene.triangles[src as usize].material as usize;
            materials.get(m).is_some_and(|m| m.emission.max_element() > 0.0)
        })
        .collect();
    if flat.depth > bvh::MAX_DEPTH {
        return Err(LayoutError::TooDeep { depth: flat.depth });
    }
    let layout = Layout::compute(
        settings.width,
        settings.height,
        materials.len() as u32,
        flat.nodes.len() as u32,
        flat.order.len() as u32,
        emissive.iter().filter(|&&e| e).count() as u32,
        settings.heap_words,
    )?;
    check_memory(&layout, available_memory_bytes())?;

    let memory = Memory::new(layout.memory_words as usize);
    let hw = settings.hardware;
    let (w, h) = (settings.width, settings.height);
    let wh = w as usize * h as usize;
    let threads = hw.thread_procs * hw.num_tms; // both validated, product below 2^24
    let words: [(i32, u32); 41] = [
        (header::XRES, w),
        (header::INV_XRES, (1.0 / w as f32).to_bits()),
        (header::F_XRES, (w as f32).to_bits()),
        (header::YRES, h),
        (header::INV_YRES, (1.0 / h as f32).to_bits()),
        (header::F_YRES, (h as f32).to_bits()),
        (header::START_FB, layout.framebuffer),
        (header::START_SCENE, layout.nodes),
        (header::START_MATLS, layout.materials),
        (header::START_CAMERA, layout.camera),
        (header::START_BG, layout.background),
        (header::START_LIGHT, layout.light),
        (header::START_PERMUTE, layout.permutation),
        (header::END_MEMORY, layout.end),
        (header::MEM_SIZE, layout.memory_words - 1),
        (header::RAY_DEPTH, settings.ray_depth),
        (header::NUM_SAMPLES, settings.num_samples),
        (header::EPSILON, settings.epsilon.to_bits()),
        (header::START_HAMMERSLEY, layout.hammersley),
        (header::START_EMISSION, layout.emission),
        (header::NUM_NODES, layout.num_nodes),
        (header::START_COSTS, layout.costs),
        (header::LOG2_THREADS, threads.ilog2()),
        (header::START_ALT_BVH, -1i32 as u32),
        (header::THREADS, threads),
        (header::START_SUBTREE_SIZES, layout.subtree_sizes),
        (header::START_ROTATED_FLAGS, layout.rotated_flags),
        (header::START_TRIANGLES, layout.triangles),
        (header::NUM_TRIANGLES, layout.num_triangles),
        (header::START_TEX_COORDS, layout.tex_coords),
        (header::START_ZBUFFER, layout.zbuffer),
        (header::START_PARENT_POINTERS, layout.nodes + NODE_WORDS as u32 * layout.num_nodes),
        (header::START_SUBTREE_IDS, -1i32 as u32),
        (header::NUM_SUBTREES, 0),
        (header::NUM_TMS, hw.num_tms),
        (header::START_VERTEX_NORMALS, layout.vertex_normals),
        (header::NUM_INTERIOR_SUBTREES, 0),
        (header::PACK_SPLIT_AXIS, 0),
        (header::NUM_MATLS, layout.num_materials),
        (header::QUEUE_PIXELS, wh as u32),
        (header::QUEUE_ZERO, 0),
    ];
    for (k, v) in words {
        memory.set(k as i64, v);
    }

    memory.write_f32s(layout.zbuffer as usize, &vec![1e6; wh]);

    for (id, m) in materials.iter().enumerate() {
        let base = layout.materials as usize + MATERIAL_WORDS * id;
        let mut rec = [0.0f32; MATERIAL_WORDS];
        rec[1..4].copy_from_slice(&m.ka.to_array());
        rec[4..7].copy_from_slice(&m.kd.to_array());
        rec[7..10].copy_from_slice(&m.ks.to_array());
        rec[16] = m.ni;
        memory.write_f32s(base, &rec);
        memory.write_i32s(base, &[m.illum]);
        for tex in [10, 15, 20] {
            memory.write_i32s(base + tex, &[-1]);
        }
        memory.write_f32s(layout.emission as usize + 3 * id, &m.emission.to_array());
    }

    for k in 0..flat.nodes.len() {
        let at = layout.nodes as i64 + (NODE_WORDS * k) as i64;
        for (o, word) in flat.node_words(k, layout.triangles).into_iter().enumerate() {
            memory.set(at + o as i64, word);
        }
    }
    for (slot, &src) in flat.order.iter().enumerate() {
        let t = &scene.triangles[src as usize];
        let material = if t.material < default_id { t.material } else { default_id };
        let at = layout.triangles as usize + TRIANGLE_WORDS * slot;
        let p: Vec<f32> = t.p.iter().flat_map(|v| v.to_array()).collect();
        memory.write_f32s(at, &p);
        memory.write_i32s(at + 9, &[slot as i32, material as i32]);
        let uv: Vec<f32> = t.uv.unwrap_or([Vec3::ZERO; 3]).iter().flat_map(|v| v.to_array()).collect();
        memory.write_f32s(layout.tex_coords as usize + 9 * slot, &uv);
        let n = t.n.unwrap_or([t.geometric_normal(); 3]);
        let n: Vec<f32> = n.iter().flat_map(|v| v.to_array()).collect();
        memory.write_f32s(layout.vertex_normals as usize + 9 * slot, &n);
    }
    let sizes = flat.subtree_sizes();
    for (k, node) in flat.nodes.iter().enumerate() {
        let cost = match node.kind {
            bvh::NodeKind::Leaf { count, .. } => count as f32,
            bvh::NodeKind::Interior { .. } => 0.0,
        };
        memory.write_f32s(layout.costs as usize + k, &[cost]);
        memory.write_i32s(layout.subtree_sizes as usize + k, &[sizes[k] as i32]);
    }

    memory.write_f32s(layout.camera as usize, &camera_block(&scene.view, settings.far));
    memory.write_f32s(layout.background as usize, &settings.background);
    memory.write_f32s(layout.light as usize, &scene.light.position.to_array());
    memory.write_f32s(layout.light as usize + 3, &scene.light.intensity.to_array());
    memory.write_i32s(layout.light as usize + 6, &[layout.emitters as i32, layout.num_emitters as i32]);
    let mut area_sum = 0.0f64;
    let mut at = layout.emitters as usize;
    for (slot, _) in emissive.iter().enumerate().filter(|(_, e)| **e) {
        let p = scene.triangles[flat.order[slot] as usize].p;
        area_sum += 0.5 * (p[1] - p[0]).as_dvec3().cross((p[2] - p[0]).as_dvec3()).length();
        memory.write_i32s(at, &[(layout.triangles as usize + TRIANGLE_WORDS * slot) as i32]);
        memory.write_f32s(at + 1, &[area_sum as f32]);
        at += EMITTER_WORDS;
    }
    let perm: Vec<i32> = PERLIN_PERMUTATION.iter().chain(PERLIN_PERMUTATION.iter()).map(|&x| x as i32).collect();
    memory.write_i32s(layout.permutation as usize, &perm);
    memory.write_f32s(layout.hammersley as usize, &hammersley());
    memory.write_i32s(layout.end as usize, &[layout.end as i32 + 2, layout.end as i32 + 2]);

    let regions = layout.regions();
    Ok(Image { memory, layout, regions, bvh_depth: flat.depth })
}
