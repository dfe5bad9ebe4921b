//! Our memory image of the Cornell box against simtrax's own, word by word, region by region.
//!
//! `tests/simtrax/` holds two memory images simtrax wrote with `--write-mem-file` (its loader,
//! commit 2217360 of github.com/dkoptacs/simtrax) and the inputs it wrote them from; its README
//! gives the command lines. Each test loads the same inputs with the same settings, takes our
//! image ([`memfile::image_words`]) and compares the two: each region is found in each image
//! through that image's own header, so a region that moved still meets its counterpart.
//!
//! Every difference the comparison allows is named below, with the reason: our departures from
//! TRaX (ARCHITECTURE.md, "Departures from TRaX"), and the words simtrax never writes (they
//! hold whatever its heap held). Anything else fails the test, naming the region, the word and
//! both values.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use trax_sim::bvh::{NODE_WORDS, TRIANGLE_WORDS};
use trax_sim::camera::CAMERA_WORDS;
use trax_sim::layout::{
    HAMMERSLEY_DIMS, HAMMERSLEY_POINTS, HEADER_WORDS, Hardware, LIGHT_WORDS, MATERIAL_WORDS, PERMUTATION_WORDS,
    Settings, header,
};
use trax_sim::machine::Machine;
use trax_sim::memfile;
use trax_sim::scene::{Scene, ScenePaths, load_scene};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/simtrax").join(name)
}

/// One of the fixture's dumps and how simtrax was run to write it.
struct Case {
    dump: &'static str,
    view: &'static str,
    settings: Settings,
}

/// `cornell-32x32.simtrax.mem`: the Cornell box's own camera.
fn square() -> Case {
    Case {
        dump: "cornell-32x32.simtrax.mem",
        view: "cornell.simtrax.view",
        settings: Settings {
            width: 32,
            height: 32,
            num_samples: 1,
            ray_depth: 1,
            epsilon: 1e-4,
            far: 1000.0,
            hardware: Hardware { num_l2s: 1, num_tms: 4, thread_procs: 32, threads_per_proc: 1 },
            // simtrax's loader writes white whatever --background says
            background: [1.0; 3],
            heap_words: 0,
        },
    }
}

/// `cornell-40x24.simtrax.mem`: a tilted camera with a lens, a wide window and odd settings.
fn tilted() -> Case {
    Case {
        dump: "cornell-40x24.simtrax.mem",
        view: "tilted.simtrax.view",
        settings: Settings {
            width: 40,
            height: 24,
            num_samples: 3,
            ray_depth: 5,
            epsilon: 0.001,
            far: 1000.0,
            hardware: Hardware { num_l2s: 1, num_tms: 3, thread_procs: 5, threads_per_proc: 1 },
            background: [1.0; 3],
            heap_words: 0,
        },
    }
}

/// A memory image, read through its own header.
struct Image {
    words: Vec<u32>,
}

impl Image {
    fn word(&self, at: u32) -> u32 {
        self.words[at as usize]
    }
    fn f(&self, at: u32) -> f32 {
        f32::from_bits(self.word(at))
    }
    fn i(&self, at: u32) -> i32 {
        self.word(at) as i32
    }
    fn h(&self, k: i32) -> u32 {
        self.word(k as u32)
    }
    fn pixels(&self) -> u32 {
        self.h(header::XRES) * self.h(header::YRES)
    }
    fn num_materials(&self) -> u32 {
        self.h(header::NUM_MATLS)
    }
    fn num_nodes(&self) -> u32 {
        self.h(header::NUM_NODES)
    }
    fn num_triangles(&self) -> u32 {
        self.h(header::NUM_TRIANGLES)
    }
    fn node(&self, k: u32) -> [u32; NODE_WORDS] {
        let at = self.h(header::START_SCENE) + NODE_WORDS as u32 * k;
        std::array::from_fn(|o| self.word(at + o as u32))
    }
    fn triangle(&self, slot: u32) -> [u32; TRIANGLE_WORDS] {
        let at = self.h(header::START_TRIANGLES) + TRIANGLE_WORDS as u32 * slot;
        std::array::from_fn(|o| self.word(at + o as u32))
    }
}

/// The differences found that no rule allows, one line each.
#[derive(Default)]
struct Findings(Vec<String>);

impl Findings {
    /// Word `offset` of `region` differs: simtrax's word, then ours.
    fn word(&mut self, region: &str, offset: u32, theirs: u32, ours: u32) {
        self.0.push(format!(
            "{region} word {offset}: simtrax {theirs:#010x} (int {}, float {:?}), ours {ours:#010x} (int {}, float {:?})",
            theirs as i32,
            f32::from_bits(theirs),
            ours as i32,
            f32::from_bits(ours)
        ));
    }
    fn note(&mut self, line: String) {
        self.0.push(line);
    }
    /// Words `0 .. len` of a region that must be equal, bit for bit.
    fn same_words(&mut self, region: &str, theirs: &Image, t_at: u32, ours: &Image, o_at: u32, len: u32) {
        for k in 0..len {
            let (t, o) = (theirs.word(t_at + k), ours.word(o_at + k));
            if t != o {
                self.word(region, k, t, o);
            }
        }
    }
}

fn load(case: &Case) -> (Scene, Image, Image) {
    let scene = load_scene(&ScenePaths {
        model: fixture("cornell-no-final-newline.obj"),
        view: Some(fixture(case.view)),
        light: Some(fixture("cornell.simtrax.light")),
    })
    .unwrap();
    let machine = Machine::load(&scene, &case.settings).unwrap();
    let theirs = memfile::read(&fixture(case.dump)).unwrap();
    (scene, Image { words: theirs }, Image { words: memfile::image_words(&machine) })
}

/// Compares the two images region by region; returns what no rule allows.
fn compare(scene: &Scene, theirs: &Image, ours: &Image) -> Vec<String> {
    let mut found = Findings::default();
    for (name, image) in [("simtrax's", theirs), ("our", ours)] {
        assert_eq!(image.words.len() as u32, image.h(header::END_MEMORY), "{name} image is mem[0 .. END)");
    }
    header_words(theirs, ours, &mut found);
    let wh = theirs.pixels();
    if wh != ours.pixels() {
        return found.0; // the regions below would not line up
    }

    // Framebuffer and z-buffer: the same place, the same words.
    found.same_words("framebuffer", theirs, theirs.h(header::START_FB), ours, ours.h(header::START_FB), 3 * wh);
    let (tz, oz) = (theirs.h(header::START_ZBUFFER), ours.h(header::START_ZBUFFER));
    found.same_words("z-buffer", theirs, tz, ours, oz, wh);

    materials(scene, theirs, ours, &mut found);
    emission_table(scene, ours, &mut found);
    padding_before_the_bvh(theirs, ours, &mut found);
    bvh(theirs, ours, &mut found);
    triangles(theirs, ours, &mut found);
    after_the_nodes(theirs, ours, &mut found);

    let (tc, oc) = (theirs.h(header::START_CAMERA), ours.h(header::START_CAMERA));
    found.same_words("camera", theirs, tc, ours, oc, CAMERA_WORDS as u32);
    // The word between the camera and the background (the background is at camera + 35) is
    // never written: zero-initialised memory in both.
    unwritten_zeros("word after the camera", theirs, tc + CAMERA_WORDS as u32, 1, &mut found);
    unwritten_zeros("word after the camera", ours, oc + CAMERA_WORDS as u32, 1, &mut found);
    found.same_words("background", theirs, theirs.h(header::START_BG), ours, ours.h(header::START_BG), 3);

    // Light: TRaX's 3 words of position are the same. Departure (the 8-word light): ours go on
    // with the intensity, the emitter list's address and its length.
    let (tl, ol) = (theirs.h(header::START_LIGHT), ours.h(header::START_LIGHT));
    found.same_words("light", theirs, tl, ours, ol, 3);
    let intensity = scene.light.intensity.to_array().map(f32::to_bits);
    for (k, want) in intensity.into_iter().enumerate() {
        let k = k as u32 + 3;
        if ours.word(ol + k) != want {
            found.word("light (ours: intensity)", k, want, ours.word(ol + k));
        }
    }
    let emitters = (ours.i(ol + 6) as u32, ours.i(ol + 7) as u32);
    let expected_emitters = (
        ours.h(header::START_HAMMERSLEY) + (HAMMERSLEY_POINTS * HAMMERSLEY_DIMS) as u32,
        scene.triangles.iter().filter(|t| scene.materials[t.material as usize].emission != glam::Vec3::ZERO).count()
            as u32,
    );
    if emitters != expected_emitters {
        found.note(format!("light (ours: emitter list) words 6, 7: {emitters:?}, expected {expected_emitters:?}"));
    }

    let (tp, op) = (theirs.h(header::START_PERMUTE), ours.h(header::START_PERMUTE));
    found.same_words("permutation table", theirs, tp, ours, op, PERMUTATION_WORDS as u32);
    hammersley(theirs, ours, &mut found);
    // Departure (the emitter list): ours alone, between the Hammersley points and END; its
    // entries are checked by the layout tests. simtrax's image ends with the Hammersley points.
    let t_end = theirs.h(header::START_HAMMERSLEY) + (HAMMERSLEY_POINTS * HAMMERSLEY_DIMS) as u32;
    if t_end != theirs.h(header::END_MEMORY) {
        found.note(format!("simtrax's image goes on after its Hammersley points, to {}", theirs.h(header::END_MEMORY)));
    }
    found.0
}

/// The next multiple of 8 strictly above `x` (where the loader puts the BVH).
fn above8(x: u32) -> u32 {
    x + 8 - x % 8
}

/// The header: identical, except for the words that follow from our departures.
fn header_words(theirs: &Image, ours: &Image, found: &mut Findings) {
    let m = theirs.num_materials();
    let materials_end = theirs.h(header::START_MATLS) + MATERIAL_WORDS as u32 * m;
    // Our layout moves regions by these amounts; each follows from a named departure:
    // - the emission table (3 words a material after the materials) moves the BVH and what
    //   follows it, rounded by the alignment of the BVH to a multiple of 8;
    let theirs_scene = above8(materials_end + 1);
    let ours_scene = above8(materials_end + 3 * m + 1);
    if theirs.h(header::START_SCENE) != theirs_scene {
        found.note(format!("simtrax's BVH is at {}, not after its materials at {theirs_scene}", theirs.h(8)));
    }
    let d_scene = ours_scene as i64 - theirs_scene as i64;
    // - our BVH builder makes another number of nodes (8 words each, and one word each in the
    //   costs, subtree sizes and rotated flags that follow the triangles);
    let dn = ours.num_nodes() as i64 - theirs.num_nodes() as i64;
    // - the light is 8 words, not 3;
    let d_light = (LIGHT_WORDS - 3) as i64;
    // - the emitter list (2 words an emitter) comes before END.
    let d_emitters = 2 * ours.i(ours.h(header::START_LIGHT) + 7) as i64;

    let after_triangles = d_scene + 8 * dn;
    let after_flags = after_triangles + 3 * dn;
    let moved: BTreeMap<i32, (&str, i64)> = BTreeMap::from([
        (header::START_SCENE, ("the emission table", d_scene)),
        (header::START_TRIANGLES, ("the emission table and BVH size", after_triangles)),
        (header::START_PARENT_POINTERS, ("the emission table and BVH size", after_triangles)),
        (header::START_TEX_COORDS, ("the emission table and BVH size", after_triangles)),
        (header::START_VERTEX_NORMALS, ("the emission table and BVH size", after_triangles)),
        (header::START_COSTS, ("the emission table and BVH size", after_triangles)),
        (header::START_SUBTREE_SIZES, ("the emission table and BVH size", after_triangles + dn)),
        (header::START_ROTATED_FLAGS, ("the emission table and BVH size", after_triangles + 2 * dn)),
        (header::START_CAMERA, ("the emission table and BVH size", after_flags)),
        (header::START_BG, ("the emission table and BVH size", after_flags)),
        (header::START_LIGHT, ("the emission table and BVH size", after_flags)),
        (header::START_PERMUTE, ("the emission table, BVH size and 8-word light", after_flags + d_light)),
        (header::START_HAMMERSLEY, ("the emission table, BVH size and 8-word light", after_flags + d_light)),
        (
            header::END_MEMORY,
            ("the emission table, BVH size, 8-word light and emitter list", after_flags + d_light + d_emitters),
        ),
    ]);
    for k in 0..HEADER_WORDS as i32 {
        let (t, o) = (theirs.h(k), ours.h(k));
        let expected = match k {
            // Departure (BVH): our node count is our builder's.
            header::NUM_NODES => continue,
            // Departure (memory size): ours is exactly the image, the queue words and the heap
            // (END + 2 + heap words), so the last address is END + 1 here; simtrax's is its
            // config's MEMORY size less one (default.config: 536870912 words).
            header::MEM_SIZE => {
                if t != 536_870_911 {
                    found.word("header (simtrax: MEMORY - 1)", k as u32, t, 536_870_911);
                }
                ours.h(header::END_MEMORY) + 1
            }
            // Departure (emission): word 20, unused by TRaX (simtrax writes 0), holds the
            // emission table's address, right after the materials.
            header::START_EMISSION => {
                if t != 0 {
                    found.word("header (simtrax: unused word 20)", k as u32, t, 0);
                }
                materials_end
            }
            // Never written by simtrax (its word holds heap garbage); ours is 0.
            header::NUM_INTERIOR_SUBTREES => 0,
            _ => match moved.get(&k) {
                Some(&(_, delta)) => (t as i64 + delta) as u32,
                None => t,
            },
        };
        if o != expected {
            let why = moved.get(&k).map_or("header".to_string(), |(why, _)| format!("header (moved by {why})"));
            found.word(&why, k as u32, expected, o);
        }
    }
}

/// Materials: TRaX's 25 words each, compared except for the words simtrax never writes.
fn materials(scene: &Scene, theirs: &Image, ours: &Image, found: &mut Findings) {
    let m = theirs.num_materials();
    if m != ours.num_materials() {
        return; // reported with the header
    }
    let (tm, om) = (theirs.h(header::START_MATLS), ours.h(header::START_MATLS));
    for id in 0..m {
        let region = format!("material {id}");
        for k in 0..MATERIAL_WORDS as u32 {
            let (t, o) = (theirs.word(tm + 25 * id + k), ours.word(om + 25 * id + k));
            match k {
                // Texture scale and offset words: simtrax copies them from fields it never
                // sets when there is no texture (heap garbage); ours are 0.
                11..=14 | 17..=19 | 21..=24 => {
                    if o != 0 {
                        found.word(&format!("{region} (ours: unused texture word)"), k, 0, o);
                    }
                }
                // Departure (Ni): word 16 holds MTL `Ni`. When the MTL gives none, simtrax
                // leaves the word unset (garbage); ours is 1.0. The Cornell box's MTL has no Ni.
                16 => {
                    if o != 1.0f32.to_bits() {
                        found.word(&format!("{region} (ours: Ni absent = 1.0)"), k, 1.0f32.to_bits(), o);
                    }
                }
                _ => {
                    if t != o {
                        found.word(&region, k, t, o);
                    }
                }
            }
        }
    }
    assert!(scene.materials.len() as u32 + 1 == m, "the MTL's materials and the appended grey");
}

/// Departure (emission): ours alone, MTL `Ke` per material id (0 for the appended grey).
fn emission_table(scene: &Scene, ours: &Image, found: &mut Findings) {
    let at = ours.h(header::START_EMISSION);
    for id in 0..ours.num_materials() {
        let ke = scene.materials.get(id as usize).map_or(glam::Vec3::ZERO, |m| m.emission);
        for (c, want) in ke.to_array().into_iter().enumerate() {
            let o = ours.word(at + 3 * id + c as u32);
            if o != want.to_bits() {
                found.word("emission table (ours)", 3 * id + c as u32, want.to_bits(), o);
            }
        }
    }
}

/// Words of a region nobody writes: zero-initialised memory.
fn unwritten_zeros(region: &str, image: &Image, at: u32, len: u32, found: &mut Findings) {
    for k in 0..len {
        if image.word(at + k) != 0 {
            found.note(format!("{region} word {k}: {:#010x}, expected 0 (never written)", image.word(at + k)));
        }
    }
}

/// From the end of the materials (ours: of the emission table) to the BVH: one word, then up
/// to the next multiple of 8. Never written in either image.
fn padding_before_the_bvh(theirs: &Image, ours: &Image, found: &mut Findings) {
    let t_from = theirs.h(header::START_MATLS) + MATERIAL_WORDS as u32 * theirs.num_materials();
    let o_from = ours.h(header::START_EMISSION) + 3 * ours.num_materials();
    unwritten_zeros("padding before the BVH (simtrax)", theirs, t_from, theirs.h(header::START_SCENE) - t_from, found);
    unwritten_zeros("padding before the BVH (ours)", ours, o_from, ours.h(header::START_SCENE) - o_from, found);
}

/// A triangle's corners, from its record.
fn corners(image: &Image, slot: u32) -> [[f32; 3]; 3] {
    let t = image.triangle(slot);
    std::array::from_fn(|v| std::array::from_fn(|c| f32::from_bits(t[3 * v + c])))
}

/// One image's BVH, checked against TRaX's node format on its own (the two builders make
/// different trees: departure). Returns, for each node, its subtree's node count and, for a
/// leaf, its triangle count.
fn check_tree(name: &str, image: &Image, found: &mut Findings) -> Vec<(u32, Option<u32>)> {
    let n = image.num_nodes();
    let (tri_at, tris) = (image.h(header::START_TRIANGLES), image.num_triangles());
    let mut info = vec![(0u32, None); n as usize];
    let mut covered = vec![0u32; tris as usize];
    // Children come after their parents (pairs in pre-order), so a reverse sweep sees every
    // child before its parent.
    let mut bounds = vec![([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]); n as usize];
    for k in (0..n).rev() {
        let w = image.node(k);
        let (count, link) = (w[6] as i32, w[7]);
        let region = format!("{name} BVH node {k}");
        if count == -1 {
            if link <= k || link + 1 >= n {
                found.note(format!("{region}: interior node's left child index {link} is not a pair after it"));
                continue;
            }
            let (a, b) = (link as usize, link as usize + 1);
            info[k as usize] = (1 + info[a].0 + info[b].0, None);
            for c in 0..3 {
                bounds[k as usize].0[c] = bounds[a].0[c].min(bounds[b].0[c]);
                bounds[k as usize].1[c] = bounds[a].1[c].max(bounds[b].1[c]);
            }
        } else {
            let offset = link.wrapping_sub(tri_at);
            let first = offset / TRIANGLE_WORDS as u32;
            if count < 1
                || link < tri_at
                || !offset.is_multiple_of(TRIANGLE_WORDS as u32)
                || first + count as u32 > tris
            {
                found.note(format!("{region}: leaf of {count} triangles at {link} is not in the triangles"));
                continue;
            }
            info[k as usize] = (1, Some(count as u32));
            for slot in first..first + count as u32 {
                covered[slot as usize] += 1;
                let (lo, hi) = &mut bounds[k as usize];
                for p in corners(image, slot) {
                    for (c, x) in p.into_iter().enumerate() {
                        lo[c] = lo[c].min(x);
                        hi[c] = hi[c].max(x);
                    }
                }
            }
        }
        // The box: the exact bounds of the node's triangles, with TRaX's 0.001 on the max.
        let (lo, hi) = bounds[k as usize];
        let want: Vec<u32> = lo.iter().chain(hi.map(|x| x + 0.001).iter()).map(|x| x.to_bits()).collect();
        for c in 0..6 {
            if w[c] != want[c] {
                found.note(format!(
                    "{region} word {c}: {} is not the bound of its triangles {}",
                    f32::from_bits(w[c]),
                    f32::from_bits(want[c])
                ));
            }
        }
    }
    if info[0].0 != n {
        found.note(format!("{name} BVH: the root's tree holds {} of the {n} nodes", info[0].0));
    }
    if let Some(slot) = covered.iter().position(|&c| c != 1) {
        found.note(format!("{name} BVH: triangle {slot} is in {} leaves, not 1", covered[slot]));
    }
    info
}

/// The BVH: different trees (departure: `obvhs`, not simtrax's SAH sweep), the same format.
/// Each tree is checked on its own; the root's box, the bounds of the whole scene, is the same.
fn bvh(theirs: &Image, ours: &Image, found: &mut Findings) {
    check_tree("simtrax's", theirs, found);
    check_tree("our", ours, found);
    let (t, o) = (theirs.node(0), ours.node(0));
    for c in 0..6 {
        if t[c] != o[c] {
            found.word("BVH root box", c as u32, t[c], o[c]);
        }
    }
}

/// Triangles: the same records in another order (each BVH orders them its way), so compared
/// as a multiset of (corners, material); word 9 is the triangle's own slot in each image.
/// Their texture coordinates go with them. Vertex normals are not compared: simtrax never
/// writes them when the OBJ has no `vn` (the Cornell box has none).
fn triangles(theirs: &Image, ours: &Image, found: &mut Findings) {
    let key = |image: &Image, slot: u32| {
        let t = image.triangle(slot);
        let mut k = t[..9].to_vec();
        k.push(t[10]);
        k
    };
    let tex = |image: &Image, slot: u32| {
        let at = image.h(header::START_TEX_COORDS) + 9 * slot;
        (0..9).map(|k| image.word(at + k)).collect::<Vec<_>>()
    };
    let mut ours_by_key: BTreeMap<Vec<u32>, Vec<u32>> = BTreeMap::new();
    for (name, image) in [("simtrax's", theirs), ("our", ours)] {
        for slot in 0..image.num_triangles() {
            if image.triangle(slot)[9] != slot {
                found.note(format!("{name} triangle {slot}: word 9 (object id) is {}", image.triangle(slot)[9]));
            }
        }
    }
    for slot in 0..ours.num_triangles() {
        ours_by_key.entry(key(ours, slot)).or_default().push(slot);
    }
    for slot in 0..theirs.num_triangles() {
        let k = key(theirs, slot);
        match ours_by_key.get_mut(&k).and_then(|slots| slots.pop()) {
            Some(mine) => {
                let (t, o) = (tex(theirs, slot), tex(ours, mine));
                for c in 0..9 {
                    if t[c] != o[c] {
                        found.word(&format!("texture coordinates of simtrax's triangle {slot}"), c as u32, t[c], o[c]);
                    }
                }
            }
            None => found.note(format!("simtrax's triangle {slot} {:?} is not among ours", corners(theirs, slot))),
        }
    }
    for (k, slots) in ours_by_key {
        for slot in slots {
            found.note(format!("our triangle {slot} ({k:?}) is not among simtrax's"));
        }
    }
}

/// Node costs, subtree sizes and rotated flags: one word a node in each image's own tree
/// (departure: BVH size), each with the same meaning: a leaf's cost is its triangle count and
/// an interior node's 0, a subtree size counts the subtree's nodes, the rotated flags are 0.
/// Then the one word before the camera, never written.
fn after_the_nodes(theirs: &Image, ours: &Image, found: &mut Findings) {
    for (name, image) in [("simtrax's", theirs), ("our", ours)] {
        let info = check_tree(name, image, &mut Findings::default());
        let (costs, sizes, flags) =
            (image.h(header::START_COSTS), image.h(header::START_SUBTREE_SIZES), image.h(header::START_ROTATED_FLAGS));
        for (k, &(size, leaf)) in info.iter().enumerate() {
            let k = k as u32;
            let cost = leaf.unwrap_or(0) as f32;
            if image.f(costs + k) != cost {
                found.note(format!("{name} node cost {k}: {}, expected {cost}", image.f(costs + k)));
            }
            if image.word(sizes + k) != size {
                found.note(format!("{name} subtree size {k}: {}, expected {size}", image.i(sizes + k)));
            }
            if image.word(flags + k) != 0 {
                found.note(format!("{name} rotated flag {k}: {}, expected 0", image.i(flags + k)));
            }
        }
        let gap = flags + image.num_nodes();
        unwritten_zeros(
            &format!("{name} word before the camera"),
            image,
            gap,
            image.h(header::START_CAMERA) - gap,
            found,
        );
    }
}

/// Hammersley points, 64 points of 8 dimensions, point-major. Departure: ours are the plain
/// radical inverses; simtrax rounds each to 6 decimal digits and scrambles the digits of
/// dimensions 3 to 7. So dimensions 0 (`k/64`) and 1 (base 2, exact) are the same bits,
/// dimension 2 (base 3) is ours rounded to 6 digits, and dimensions 3 to 7 only lie in [0, 1).
fn hammersley(theirs: &Image, ours: &Image, found: &mut Findings) {
    let (th, oh) = (theirs.h(header::START_HAMMERSLEY), ours.h(header::START_HAMMERSLEY));
    for k in 0..(HAMMERSLEY_POINTS * HAMMERSLEY_DIMS) as u32 {
        let (t, o) = (theirs.f(th + k), ours.f(oh + k));
        let ok = match k as usize % HAMMERSLEY_DIMS {
            0 | 1 => t.to_bits() == o.to_bits(),
            // within half a unit of the 6th digit, and a float's rounding of it
            2 => (t - o).abs() <= 0.5e-6 + f32::EPSILON,
            _ => (0.0..1.0).contains(&t) && (0.0..1.0).contains(&o),
        };
        if !ok {
            found.word("Hammersley points", k, t.to_bits(), o.to_bits());
        }
    }
}

fn check(case: Case) {
    let (scene, theirs, ours) = load(&case);
    let found = compare(&scene, &theirs, &ours);
    assert!(
        found.is_empty(),
        "{}: {} unexpected differences from simtrax's image:\n{}",
        case.dump,
        found.len(),
        found.join("\n")
    );
}

#[test]
fn cornell_32x32_is_simtrax_image_but_for_the_named_departures() {
    check(square());
}

#[test]
fn cornell_40x24_tilted_is_simtrax_image_but_for_the_named_departures() {
    check(tilted());
}
