//! The memory image of a hand-made scene, checked word by word against values worked out
//! by hand from the TRaX loader's rules.

mod common;

use glam::Vec3;
use trax_sim::layout::{Hardware, Layout, PERLIN_PERMUTATION, Settings, header};
use trax_sim::machine::Machine;
use trax_sim::memory::RegionKind;
use trax_sim::scene::{ScenePaths, load_scene};

/// One triangle, one MTL material, a 4x2 image.
fn machine() -> Machine {
    let mut scene = common::scene(&[[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]]);
    scene.materials[0].emission = Vec3::new(1.0, 2.0, 3.0);
    let settings = Settings {
        width: 4,
        height: 2,
        num_samples: 3,
        ray_depth: 5,
        epsilon: 0.25,
        far: 1000.0,
        hardware: Hardware { num_l2s: 1, num_tms: 2, thread_procs: 4, threads_per_proc: 1 },
        background: [1.0; 3],
        heap_words: 0,
    };
    Machine::load(&scene, &settings).unwrap()
}

#[test]
fn every_header_word() {
    let m = machine();
    let mem = m.memory();
    let i = |k: usize| mem.read_i32(k);
    let f = |k: usize| mem.read_f32(k);
    // W = 4, H = 2, W·H = 8.
    // framebuffer 42..66 (24 words), z-buffer 66..74 (8), materials at 42 + 4·8 = 74: 2 of 25
    // words (ours + default grey) = 74..124, emission 124..130 (3 per material),
    // then 130 + 1 = 131, up to the next multiple of 8 strictly above: 131 + 8 - 3 = 136.
    // 1 node: 136..144; 1 triangle: 144..155; tex coords 155..164; normals 164..173;
    // costs 173, subtree sizes 174, rotated flags 175, end of scene 176;
    // camera at 176 + 1 = 177 (34 words), background at 177 + 35 = 212, light 215..223,
    // permutation 223..735, Hammersley 735..1247, the one (emissive) triangle's emitter entry
    // 1247..1249, END = 1249, memory 1251 words.
    let expected_ints: [(usize, i32); 36] = [
        (0, 0),
        (1, 4),
        (4, 2),
        (7, 42),
        (8, 136),
        (9, 74),
        (10, 177),
        (11, 212),
        (12, 215),
        (13, 223),
        (14, 1249),
        (15, 1250),
        (16, 5),
        (17, 3),
        (19, 735),
        (20, 124),
        (21, 1),
        (22, 173),
        (23, 3), // log2(4 thread procs · 2 TMs)
        (24, -1),
        (25, 8),
        (26, 174),
        (27, 175),
        (28, 144),
        (29, 1),
        (30, 155),
        (31, 66),
        (32, 144), // parent pointers would follow the nodes
        (33, -1),
        (34, 0),
        (35, 2),
        (36, 164),
        (37, 0),
        (38, 0),
        (39, 2),
        (40, 8),
    ];
    for (k, v) in expected_ints {
        assert_eq!(i(k), v, "header word {k}");
    }
    assert_eq!(i(41), 0);
    assert_eq!(f(2), 0.25);
    assert_eq!(f(3), 4.0);
    assert_eq!(f(5), 0.5);
    assert_eq!(f(6), 2.0);
    assert_eq!(f(18), 0.25);
    assert_eq!(m.layout().memory_words, 1251);
    assert_eq!(mem.len(), 1251);
    // queue head and tail
    assert_eq!((i(1249), i(1250)), (1251, 1251));
}

#[test]
fn records_hold_their_trax_meaning() {
    let m = machine();
    let mem = m.memory();
    let i = |k: usize| mem.read_i32(k);
    let f = |k: usize| mem.read_f32(k);
    // material 0 (ours) and 1 (the appended grey)
    assert_eq!(i(74), 2);
    assert_eq!([f(78), f(79), f(80)], [0.5; 3]);
    assert_eq!((i(84), i(89), i(94)), (-1, -1, -1));
    assert_eq!(f(90), 1.5, "Ni in word 16");
    // the appended grey, as simtrax writes it: illum 0, Ka = Kd = Ks = 0.78
    assert_eq!(i(99), 0);
    assert_eq!((1..10).map(|k| f(99 + k)).collect::<Vec<_>>(), [0.78; 9]);
    // emission table
    assert_eq!([f(124), f(125), f(126)], [1.0, 2.0, 3.0]);
    assert_eq!([f(127), f(128), f(129)], [0.0; 3]);
    // the root is a leaf of one triangle: box min, max + 0.001, count, triangle address
    assert_eq!([f(136), f(137), f(138)], [0.0, 0.0, -2.0]);
    assert_eq!([f(139), f(140), f(141)], [1.001, 1.001, -2.0 + 0.001]);
    assert_eq!((i(142), i(143)), (1, 144));
    // the triangle: p0 p1 p2, object id, material
    assert_eq!((0..9).map(|k| f(144 + k)).collect::<Vec<_>>(), [0.0, 0.0, -2.0, 1.0, 0.0, -2.0, 0.0, 1.0, -2.0]);
    assert_eq!((i(153), i(154)), (0, 0));
    // vertex normals default to the geometric normal, +z here
    assert_eq!([f(164), f(165), f(166)], [0.0, 0.0, 1.0]);
    // cost of the leaf, subtree size, rotated flag
    assert_eq!((f(173), i(174), i(175)), (1.0, 1, 0));
    // the z-buffer starts at 1e6
    assert!((66..74).all(|k| f(k) == 1e6));
    // camera eye and unit gaze
    assert_eq!([f(177), f(178), f(179)], [0.0; 3]);
    assert_eq!([f(189), f(190), f(191)], [0.0, 0.0, -1.0]);
    // white background, the light with its intensity
    assert_eq!([f(212), f(213), f(214)], [1.0; 3]);
    assert_eq!((0..6).map(|k| f(215 + k)).collect::<Vec<_>>(), [0.0, 5.0, 0.0, 10.0, 10.0, 10.0]);
    // the emitter list's address and length, and its one entry: the triangle at 144, area 1/2
    assert_eq!((i(221), i(222)), (1247, 1));
    assert_eq!((i(1247), f(1248)), (144, 0.5));
    // the permutation table, twice
    assert_eq!(i(223), PERLIN_PERMUTATION[0] as i32);
    assert_eq!(i(223 + 256), PERLIN_PERMUTATION[0] as i32);
    assert_eq!(i(223 + 511), PERLIN_PERMUTATION[255] as i32);
    // Hammersley point 1: (1/64, 1/2, 1/3, 1/5, ...)
    assert_eq!([f(743), f(744), f(745), f(746)], [1.0 / 64.0, 0.5, 1.0 / 3.0, 0.2]);
}

#[test]
fn the_heap_follows_the_queue_words() {
    let scene = common::scene(&[[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    let m = Machine::load(&scene, &Settings { width: 4, height: 2, heap_words: 100, ..Settings::default() }).unwrap();
    let l = m.layout();
    assert_eq!(l.heap, l.end + 2);
    assert_eq!(l.memory_words, l.heap + 100);
    assert_eq!(m.memory().read_i32(15) as u32, l.memory_words - 1);
    assert_eq!(m.regions().classify(l.heap + 99), RegionKind::Heap);
}

#[test]
fn permutation_is_a_permutation() {
    let mut seen = [false; 256];
    for &p in &PERLIN_PERMUTATION {
        assert!(!seen[p as usize], "{p} twice");
        seen[p as usize] = true;
    }
}

#[test]
fn regions_do_not_overlap_and_cover_the_image() {
    for (w, h, mats, nodes, tris, heap) in
        [(4, 2, 2, 1, 1, 0), (1, 1, 1, 1, 1, 0), (640, 480, 9, 301, 150, 0), (3, 7, 1, 5, 3, 100)]
    {
        let layout = Layout::compute(w, h, mats, nodes, tris, 1, heap).unwrap();
        let map = layout.regions();
        let regions = map.regions();
        for pair in regions.windows(2) {
            assert!(pair[0].end <= pair[1].start, "{:?} overlaps {:?}", pair[0], pair[1]);
        }
        assert_eq!(regions[0].start, 0);
        assert_eq!(regions.last().unwrap().end, layout.memory_words);
        assert_eq!(layout.nodes % 8, 0);
        assert!(layout.nodes > layout.emission + 3 * mats);
        let total: u32 = regions.iter().map(|r| r.len()).sum();
        // the only gaps: alignment before the nodes, the word before the camera, and the
        // word between the camera (34) and the background (camera + 35)
        let gaps = layout.memory_words - total;
        assert_eq!(gaps, (layout.nodes - (layout.emission + 3 * mats)) + 1 + 1);
        assert_eq!(map.classify(layout.camera + 34), RegionKind::Unassigned);
    }
}

#[test]
fn settings_are_checked_before_allocating() {
    let scene = common::scene(&[[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    for s in [
        Settings { width: 0, ..Settings::default() },
        Settings { height: 0, ..Settings::default() },
        Settings { num_samples: 0, ..Settings::default() },
        Settings { width: 1 << 20, ..Settings::default() },
        Settings { num_samples: 1 << 30, ..Settings::default() },
        Settings { ray_depth: u32::MAX, ..Settings::default() },
        Settings { epsilon: f32::NAN, ..Settings::default() },
    ] {
        let err = Machine::load(&scene, &s).unwrap_err().to_string();
        assert!(err.contains("out of range"), "{err}");
    }
    // 32768 x 32768 is within each side's range but needs 4·2^30 words: more than TRaX addresses
    let err = Machine::load(&scene, &Settings { width: 32768, height: 32768, ..Settings::default() })
        .unwrap_err()
        .to_string();
    assert!(err.contains("32-bit signed addresses"), "{err}");
    let empty = common::scene(&[]);
    assert_eq!(Machine::load(&empty, &Settings::default()).unwrap_err().to_string(), "the scene has no triangles");
}

#[test]
fn an_image_larger_than_free_memory_is_refused() {
    // 8192 x 8192 needs 4·2^26 words = 1 GiB: refused with 512 MiB free, accepted with 2 GiB
    let layout = Layout::compute(8192, 8192, 2, 1, 1, 0, 0).unwrap();
    let err = trax_sim::layout::check_memory(&layout, Some(512 << 20)).unwrap_err().to_string();
    assert!(err.contains("1.0 GiB") && err.contains("0.5 GiB"), "{err}");
    assert!(trax_sim::layout::check_memory(&layout, Some(2 << 30)).is_ok());
    assert!(trax_sim::layout::check_memory(&layout, None).is_ok());
}

#[test]
fn header_constants_match_trax_names() {
    assert_eq!(header::START_FB, 7);
    assert_eq!(header::INV_XRES, 2);
    assert_eq!(header::INV_YRES, 5);
    assert_eq!(header::NUM_MATLS, 39);
}

#[test]
fn the_cornell_box_lists_its_light_as_two_emitters() {
    let scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap();
    let m = Machine::load(&scene, &Settings { width: 2, height: 2, ..Settings::default() }).unwrap();
    let (mem, l) = (m.memory(), m.layout());
    let light = mem.read_i32(12) as usize;
    let (list, count) = (mem.read_i32(light + 6) as usize, mem.read_i32(light + 7));
    assert_eq!((list as u32, count), (l.emitters, 2));
    let mut previous = 0.0;
    for k in 0..2 {
        let tri = mem.read_i32(list + 2 * k) as usize;
        assert!((l.triangles as usize..(l.triangles + 11 * l.num_triangles) as usize).contains(&tri));
        assert_eq!((tri - l.triangles as usize) % 11, 0, "an emitter entry points at a triangle record");
        let material = mem.read_i32(tri + 10) as usize;
        let ke = (0..3).map(|c| mem.read_f32(l.emission as usize + 3 * material + c)).collect::<Vec<_>>();
        assert_eq!(ke, [17.0, 12.0, 4.0]);
        let cumulative = mem.read_f32(list + 2 * k + 1);
        assert!(cumulative > previous);
        previous = cumulative;
    }
    // the light is 130 x 105 mm
    assert_eq!(previous, 13650.0);
    assert_eq!(m.regions().classify(l.emitters), RegionKind::Emitters);
}
