//! BVH traversal against brute force: every ray's closest hit (t, triangle, barycentrics)
//! and occlusion answer must be identical. Random rays, axis-parallel rays, and rays that run
//! along triangle edges or aim at vertices and edge points, over several meshes.

mod common;

use std::sync::Mutex;

use common::TestRng;
use glam::Vec3;
use trax_sim::bvh::{self, intersect_triangle};
use trax_sim::layout::{Settings, header};
use trax_sim::machine::Machine;
use trax_sim::prelude::*;

/// The closest hit by testing every triangle in memory, with the same tie rule as the BVH
/// (lower triangle index wins at equal t).
fn brute_force(ctx: &mut ThreadContext, ray: &Ray) -> Option<(f32, u32, f32, f32)> {
    let start = ctx.loadi(0, header::START_TRIANGLES);
    let n = ctx.loadi(0, header::NUM_TRIANGLES);
    let mut best: Option<(f32, u32, f32, f32)> = None;
    for k in 0..n {
        let at = start + 11 * k;
        let p0 = ctx.load_vec3(at, 0);
        let p1 = ctx.load_vec3(at, 3);
        let p2 = ctx.load_vec3(at, 6);
        if let Some((t, b1, b2)) = intersect_triangle(ray, p0, p1, p2, ray.t_max)
            && best.is_none_or(|b| t < b.0)
        {
            best = Some((t, k as u32, b1, b2));
        }
    }
    best
}

fn brute_occluded(ctx: &mut ThreadContext, ray: &Ray) -> bool {
    let start = ctx.loadi(0, header::START_TRIANGLES);
    let n = ctx.loadi(0, header::NUM_TRIANGLES);
    (0..n).any(|k| {
        let at = start + 11 * k;
        let (p0, p1, p2) = (ctx.load_vec3(at, 0), ctx.load_vec3(at, 3), ctx.load_vec3(at, 6));
        intersect_triangle(ray, p0, p1, p2, ray.t_max).is_some()
    })
}

/// Rays of every kind for the mesh `tris`, from the generator `rng`.
fn rays(tris: &[[Vec3; 3]], rng: &mut TestRng, n: usize) -> Vec<Ray> {
    let (lo, hi) = tris.iter().flatten().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), &p| (l.min(p), h.max(p)));
    let pad = (hi - lo).max(Vec3::ONE) * 0.25;
    let (lo, hi) = (lo - pad, hi + pad);
    let point_in_box =
        |rng: &mut TestRng| Vec3::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y), rng.range(lo.z, hi.z));
    let axes = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::NEG_X, Vec3::NEG_Y, Vec3::NEG_Z];
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let tri = tris[(rng.next_u64() % tris.len() as u64) as usize];
        let (a, b) = {
            let e = (rng.next_u64() % 3) as usize;
            (tri[e], tri[(e + 1) % 3])
        };
        let ray = match out.len() % 6 {
            // random origin and direction
            0 => Ray::new(point_in_box(rng), (rng.vec3(-1.0, 1.0)).normalize_or(Vec3::X), RayKind::Secondary),
            // axis-parallel, aimed so the ray passes through a vertex's coordinates
            1 => {
                let d = axes[(rng.next_u64() % 6) as usize];
                let mut o = a - d * (hi - lo).max_element();
                if rng.f32() < 0.5 {
                    o += (rng.vec3(-1.0, 1.0)) * (1.0 - d.abs()) * 0.1;
                }
                Ray::new(o, d, RayKind::Secondary)
            }
            // along an edge: starts before a, runs through a and b
            2 => Ray::new(a - (b - a), b - a, RayKind::Secondary),
            // from a random point at a vertex
            3 => {
                let o = point_in_box(rng);
                Ray::new(o, a - o, RayKind::Secondary)
            }
            // from a random point at an edge point
            4 => {
                let o = point_in_box(rng);
                let p = a + (b - a) * rng.f32();
                Ray::new(o, p - o, RayKind::Secondary)
            }
            // a bounded segment (shadow-ray style) between two random points
            _ => Ray { t_min: 1e-3, ..Ray::shadow_to(point_in_box(rng), point_in_box(rng), 1e-3) },
        };
        out.push(ray);
    }
    out
}

/// Traces every ray both ways inside a one-pixel kernel; returns (rays, hits, mismatches).
fn compare(tris: &[[Vec3; 3]], seed: u64, n: usize) -> (usize, usize, Vec<String>) {
    let scene = common::scene(tris);
    let machine = Machine::load(&scene, &Settings { width: 1, height: 1, ..Settings::default() }).unwrap();
    let rays = rays(tris, &mut TestRng(seed), n);
    let found = Mutex::new((0usize, Vec::new()));
    let kernel = |ctx: &mut ThreadContext, _px: Pixel| {
        let mut hits = 0;
        let mut bad = Vec::new();
        for (k, ray) in rays.iter().enumerate() {
            let expect = brute_force(ctx, ray);
            let got = ctx.bvh().intersect(ray).map(|h| (h.t, h.triangle, h.b1, h.b2));
            hits += expect.is_some() as usize;
            if expect.map(|e| (e.0.to_bits(), e.1, e.2.to_bits(), e.3.to_bits()))
                != got.map(|g| (g.0.to_bits(), g.1, g.2.to_bits(), g.3.to_bits()))
            {
                bad.push(format!("ray {k} {ray:?}: brute force {expect:?}, BVH {got:?}"));
            }
            if brute_occluded(ctx, ray) != ctx.bvh().occluded(ray) {
                bad.push(format!("ray {k} {ray:?}: occlusion differs"));
            }
        }
        *found.lock().unwrap() = (hits, bad);
    };
    run(&machine, &kernel, &RunOptions::default(), None).unwrap();
    let (hits, bad) = found.into_inner().unwrap();
    (rays.len(), hits, bad)
}

fn soup(rng: &mut TestRng, n: usize, size: f32) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let c = rng.vec3(-size, size);
            [c + rng.vec3(-1.0, 1.0), c + rng.vec3(-1.0, 1.0), c + rng.vec3(-1.0, 1.0)]
        })
        .collect()
}

/// A z = 0 grid of unit quads, two triangles each: axis-aligned, every edge shared.
fn grid(n: usize) -> Vec<[Vec3; 3]> {
    let mut out = Vec::new();
    for a in 0..n {
        for b in 0..n {
            let p = |x: usize, y: usize| Vec3::new(x as f32, y as f32, 0.0);
            out.push([p(a, b), p(a + 1, b), p(a + 1, b + 1)]);
            out.push([p(a, b), p(a + 1, b + 1), p(a, b + 1)]);
        }
    }
    out
}

/// A closed box of 12 triangles (axis-aligned faces, shared edges), scaled.
fn cube(lo: Vec3, hi: Vec3) -> Vec<[Vec3; 3]> {
    let c = |i: usize| Vec3::new([lo.x, hi.x][i & 1], [lo.y, hi.y][(i >> 1) & 1], [lo.z, hi.z][i >> 2]);
    let faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    faces.iter().flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]]).collect()
}

/// A UV sphere: many thin triangles meeting at the poles.
fn sphere(rings: usize, segments: usize) -> Vec<[Vec3; 3]> {
    let p = |r: usize, s: usize| {
        let th = std::f32::consts::PI * r as f32 / rings as f32;
        let ph = std::f32::consts::TAU * s as f32 / segments as f32;
        Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()) * 3.0
    };
    let mut out = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let (a, b, c, d) = (p(r, s), p(r + 1, s), p(r + 1, s + 1), p(r, s + 1));
            if r > 0 {
                out.push([a, c, d]);
            }
            if r + 1 < rings {
                out.push([a, b, c]);
            }
        }
    }
    out
}

fn assert_agrees(name: &str, tris: &[[Vec3; 3]], seed: u64, n: usize) {
    let (rays, hits, bad) = compare(tris, seed, n);
    assert!(bad.is_empty(), "{name}: {} of {rays} rays differ, first: {}", bad.len(), bad[0]);
    // the test means something only if a fair share of rays hit
    assert!(hits * 10 > rays, "{name}: only {hits} of {rays} rays hit");
}

#[test]
fn random_soup() {
    let tris = soup(&mut TestRng(1), 500, 6.0);
    assert_agrees("soup", &tris, 2, 6000);
}

#[test]
fn axis_aligned_grid() {
    assert_agrees("grid", &grid(8), 3, 6000);
}

#[test]
fn cube_and_single_triangle() {
    assert_agrees("cube", &cube(Vec3::new(-1.0, -2.0, -3.0), Vec3::new(2.0, 1.0, 0.5)), 4, 3000);
    assert_agrees("one triangle", &[[Vec3::ZERO, Vec3::X, Vec3::Y]], 5, 2000);
}

#[test]
fn sphere_mesh() {
    assert_agrees("sphere", &sphere(16, 24), 6, 6000);
}

#[test]
fn cornell_box() {
    let scene = trax_sim::scene::load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap();
    let tris: Vec<_> = scene.triangles.iter().map(|t| t.p).collect();
    assert_agrees("cornell", &tris, 7, 6000);
}

#[test]
fn layout_is_reproducible_and_complete() {
    let tris = soup(&mut TestRng(9), 300, 4.0);
    let a = bvh::build(&tris);
    let b = bvh::build(&tris);
    assert_eq!(a, b, "two builds of the same triangles differ");
    let mut order = a.order.clone();
    order.sort();
    assert_eq!(order, (0..300).collect::<Vec<u32>>(), "every triangle in exactly one leaf");
    // children come in pairs after their parent, and every node lies inside its parent
    for (k, n) in a.nodes.iter().enumerate() {
        if let bvh::NodeKind::Interior { left } = n.kind {
            assert!(left as usize > k);
            for c in [left, left + 1] {
                let c = &a.nodes[c as usize];
                assert!(c.min.cmpge(n.min).all() && c.max.cmple(n.max).all());
            }
        }
    }
    assert_eq!(a.subtree_sizes()[0] as usize, a.nodes.len());
}
