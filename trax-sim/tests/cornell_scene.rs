//! The Cornell box scene files in `scenes/cornell/` load and match the published box.

use std::path::PathBuf;

use approx::assert_abs_diff_eq;
use glam::Vec3;
use trax_sim::scene::{Scene, ScenePaths, SceneTriangle, load_scene};

fn cornell_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/cornell")
}

/// The box, with its view and light found next to the model.
fn cornell() -> Scene {
    let paths = ScenePaths { model: cornell_dir().join("cornell.obj"), ..Default::default() };
    load_scene(&paths).unwrap_or_else(|e| panic!("{e}"))
}

fn area(t: &SceneTriangle) -> f32 {
    0.5 * (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).length()
}

fn centroid(t: &SceneTriangle) -> Vec3 {
    (t.p[0] + t.p[1] + t.p[2]) / 3.0
}

/// A block: its top face (counter-clockwise seen from above) standing on the floor.
struct Block {
    top: [Vec3; 4],
}

impl Block {
    fn centroid(&self) -> Vec3 {
        let c = self.top.iter().sum::<Vec3>() / 4.0;
        Vec3::new(c.x, c.y / 2.0, c.z)
    }

    /// Whether every vertex of `t` is a corner of the block.
    fn owns(&self, t: &SceneTriangle) -> bool {
        t.p.iter().all(|p| self.top.iter().any(|c| c.x == p.x && c.z == p.z && (p.y == 0.0 || p.y == c.y)))
    }
}

fn short_block() -> Block {
    Block {
        top: [
            Vec3::new(130.0, 165.0, 65.0),
            Vec3::new(82.0, 165.0, 225.0),
            Vec3::new(240.0, 165.0, 272.0),
            Vec3::new(290.0, 165.0, 114.0),
        ],
    }
}

fn tall_block() -> Block {
    Block {
        top: [
            Vec3::new(423.0, 330.0, 247.0),
            Vec3::new(265.0, 330.0, 296.0),
            Vec3::new(314.0, 330.0, 456.0),
            Vec3::new(472.0, 330.0, 406.0),
        ],
    }
}

fn material_index(scene: &Scene, name: &str) -> u32 {
    scene.materials.iter().position(|m| m.name == name).unwrap_or_else(|| panic!("no {name}")) as u32
}

#[test]
fn loads_with_its_view_and_light() {
    let scene = cornell();
    assert_eq!(scene.triangles.len(), 32, "16 quads, 2 triangles each");
    assert_eq!(scene.degenerate_triangles, 0);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.view_path, Some(cornell_dir().join("cornell.view")));
    assert_eq!(scene.light_path, Some(cornell_dir().join("cornell.light")));
    let names: Vec<_> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["white", "red", "green", "light"]);
    // No triangle falls back to the default grey.
    assert!(scene.triangles.iter().all(|t| (t.material as usize) < scene.materials.len()));
    let count = |name: &str| {
        let id = material_index(&scene, name);
        scene.triangles.iter().filter(|t| t.material == id).count()
    };
    assert_eq!((count("white"), count("red"), count("green"), count("light")), (26, 2, 2, 2));
}

#[test]
fn material_colours() {
    let scene = cornell();
    let m = |name: &str| &scene.materials[material_index(&scene, name) as usize];
    assert_eq!(m("white").kd, Vec3::splat(0.73));
    assert_eq!(m("red").kd, Vec3::new(0.63, 0.065, 0.05));
    assert_eq!(m("green").kd, Vec3::new(0.14, 0.45, 0.091));
    assert_eq!(m("light").kd, Vec3::ZERO);
    assert_eq!(m("light").emission, Vec3::new(17.0, 12.0, 4.0));
    for name in ["white", "red", "green"] {
        assert_eq!(m(name).emission, Vec3::ZERO, "{name} must not emit");
        assert_eq!(m(name).ks, Vec3::ZERO, "{name} is Lambertian");
    }
}

#[test]
fn block_faces_point_out_of_their_blocks() {
    let scene = cornell();
    let white = material_index(&scene, "white");
    for block in [short_block(), tall_block()] {
        let faces: Vec<_> = scene.triangles.iter().filter(|t| block.owns(t)).collect();
        assert_eq!(faces.len(), 10, "a block has a top and four sides, 2 triangles each");
        let c = block.centroid();
        for t in faces {
            assert_eq!(t.material, white);
            let out = (centroid(t) - c).dot(t.geometric_normal());
            assert!(out > 0.0, "triangle {:?} faces into its block", t.p);
        }
    }
}

#[test]
fn room_faces_point_into_the_room() {
    let scene = cornell();
    let light = material_index(&scene, "light");
    let (short, tall) = (short_block(), tall_block());
    let room: Vec<_> =
        scene.triangles.iter().filter(|t| t.material != light && !short.owns(t) && !tall.owns(t)).collect();
    assert_eq!(room.len(), 10, "floor, ceiling, back wall and two side walls");
    let centre = Vec3::new(278.0, 274.4, 279.6);
    for t in room {
        let inward = (centre - centroid(t)).dot(t.geometric_normal());
        assert!(inward > 0.0, "triangle {:?} faces out of the room", t.p);
    }
    // The red wall is the one at x = 556 (on the left seen from the camera), green at x = 0.
    let red = material_index(&scene, "red");
    let green = material_index(&scene, "green");
    for t in &scene.triangles {
        if t.material == red {
            assert!(t.p.iter().all(|p| p.x > 549.0), "{:?}", t.p);
        }
        if t.material == green {
            assert!(t.p.iter().all(|p| p.x == 0.0), "{:?}", t.p);
        }
    }
}

#[test]
fn area_light_faces_down() {
    let scene = cornell();
    let light = material_index(&scene, "light");
    let lights: Vec<_> = scene.triangles.iter().filter(|t| t.material == light).collect();
    assert_eq!(lights.len(), 2);
    for t in &lights {
        assert_eq!(t.geometric_normal(), Vec3::NEG_Y);
        assert!(t.p.iter().all(|p| p.y == 548.3), "{:?}", t.p);
        assert!(t.p.iter().all(|p| (213.0..=343.0).contains(&p.x)));
        assert!(t.p.iter().all(|p| (227.0..=332.0).contains(&p.z)));
    }
    let total: f32 = lights.iter().map(|t| area(t)).sum();
    assert_abs_diff_eq!(total, 130.0 * 105.0, epsilon = 1e-2);
    assert_abs_diff_eq!(total, 13650.0, epsilon = 1e-2);
}

#[test]
fn camera() {
    let view = cornell().view;
    assert_eq!(view.eye, Vec3::new(278.0, 273.0, -800.0));
    assert_eq!(view.gaze, Vec3::Z);
    assert_eq!(view.up, Vec3::Y);
    assert_eq!(view.aperture, 0.0);
    assert_eq!((view.left, view.right, view.bottom, view.top), (-1.0, 1.0, -1.0, 1.0));
    // The camera maps y in [bottom, top] to a ray with tangent y / distance.
    let fov = ((view.top / view.distance).atan() - (view.bottom / view.distance).atan()).to_degrees();
    assert_abs_diff_eq!(fov, 39.3077, epsilon = 1e-3);
    let published = 2.0 * (12.5f64 / 35.0).atan().to_degrees();
    assert_abs_diff_eq!(f64::from(fov), published, epsilon = 1e-4);
}

#[test]
fn point_light_matches_the_area_light() {
    let scene = cornell();
    let light = material_index(&scene, "light");
    let lights: Vec<_> = scene.triangles.iter().filter(|t| t.material == light).collect();
    let light_area: f32 = lights.iter().map(|t| area(t)).sum();
    let centre = lights.iter().map(|t| centroid(t) * area(t)).sum::<Vec3>() / light_area;
    let ke = scene.materials[light as usize].emission;

    assert_eq!(scene.light.intensity, Vec3::new(232050.0, 163800.0, 54600.0));
    let expected = ke * light_area;
    assert!(
        (scene.light.intensity - expected).abs().max_element() <= 1e-5 * expected.max_element(),
        "{} != Ke {ke} * area {light_area}",
        scene.light.intensity
    );
    // Below the centre of the area light.
    assert_eq!(scene.light.position, Vec3::new(278.0, 500.0, 279.5));
    assert_abs_diff_eq!(scene.light.position.x, centre.x, epsilon = 1e-3);
    assert_abs_diff_eq!(scene.light.position.z, centre.z, epsilon = 1e-3);
    assert!(scene.light.position.y < centre.y);
}
