//! Scene description as read from files, before it is laid out in TRaX memory.
//!
//! [`load_scene`] reads an OBJ model (with its MTL libraries), a TRaX `.view` file and a
//! `.light` file. The result is plain host data; [`crate::layout`] turns it into the memory
//! image that kernels see. [`load_scene_with`] reads the files it finds in [`MemoryFiles`] from
//! memory instead, for a scene built into a program.

mod obj;
mod view;

pub use obj::load_obj;
pub use view::{parse_light, parse_view, read_light_file, read_view_file};

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::Vec3;

pub use crate::error::FileError;

/// A material as the MTL file gives it. The default grey material that TRaX appends is not
/// in [`Scene::materials`]; [`crate::layout`] appends it.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// MTL `illum`, stored as TRaX's material type (word 0).
    pub illum: i32,
    pub ka: Vec3,
    pub kd: Vec3,
    pub ks: Vec3,
    /// Emitted radiance, MTL `Ke`. TRaX drops it; we keep it in the emission table.
    pub emission: Vec3,
    /// MTL `Ni`, the index of refraction (TRaX stores it in word 16).
    pub ni: f32,
}

impl Material {
    /// The grey material TRaX appends after the MTL's materials (simtrax's `LoadMemory.cc`):
    /// illum 0, Ka = Kd = Ks = 0.78, no emission. simtrax leaves its `Ni` word unset; ours is 1.
    pub fn default_grey() -> Self {
        Material {
            name: "(default grey)".to_string(),
            illum: 0,
            ka: Vec3::splat(0.78),
            kd: Vec3::splat(0.78),
            ks: Vec3::splat(0.78),
            emission: Vec3::ZERO,
            ni: 1.0,
        }
    }
}

/// One triangle of the model, with the index of its material in [`Scene::materials`]
/// (an index equal to `materials.len()` means the appended default grey).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneTriangle {
    pub p: [Vec3; 3],
    /// Vertex normals from `vn` lines, if the face has them.
    pub n: Option<[Vec3; 3]>,
    /// Texture coordinates from `vt` lines (u, v, 0), if the face has them.
    pub uv: Option<[Vec3; 3]>,
    pub material: u32,
}

impl SceneTriangle {
    /// A triangle with neither vertex normals nor texture coordinates.
    pub fn new(p: [Vec3; 3], material: u32) -> Self {
        SceneTriangle { p, n: None, uv: None, material }
    }

    /// A horizontal square of side `2·half` centred on `centre`, facing up (+y), as two triangles.
    pub fn floor(centre: Vec3, half: f32, material: u32) -> [SceneTriangle; 2] {
        let at = |x: f32, z: f32| centre + Vec3::new(x, 0.0, z);
        SceneTriangle::quad(at(-half, -half), at(-half, half), at(half, half), at(half, -half), material)
    }

    /// The quad (a, b, c, d) as TRaX splits it: (a, b, c) and (a, c, d).
    pub fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3, material: u32) -> [SceneTriangle; 2] {
        [SceneTriangle::new([a, b, c], material), SceneTriangle::new([a, c, d], material)]
    }

    /// Geometric normal (p1 - p0) x (p2 - p0), normalised; zero for a degenerate triangle.
    pub fn geometric_normal(&self) -> Vec3 {
        (self.p[1] - self.p[0]).cross(self.p[2] - self.p[0]).normalize_or_zero()
    }
}

/// A TRaX `.view` file: a pinhole (or thin-lens) camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub eye: Vec3,
    /// Viewing direction (not a look-at point).
    pub gaze: Vec3,
    pub up: Vec3,
    pub aperture: f32,
    pub left: f32,
    pub right: f32,
    pub bottom: f32,
    pub top: f32,
    /// Distance from the eye to the image plane.
    pub distance: f32,
}

impl View {
    /// A pinhole camera whose image plane spans [-1, 1] in both directions at `distance`
    /// (a square field of view of `2·atan(1/distance)`).
    pub fn pinhole(eye: Vec3, gaze: Vec3, up: Vec3, distance: f32) -> Self {
        View { eye, gaze, up, aperture: 0.0, left: -1.0, right: 1.0, bottom: -1.0, top: 1.0, distance }
    }
}

/// The scene's point light. TRaX's `.light` file gives only the position; ours may add an
/// RGB intensity (radiant intensity, in the scene's units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    pub intensity: Vec3,
}

impl PointLight {
    /// simtrax's light when no file is given: (7.97, 1.4, -1.74), unit intensity.
    pub fn trax_default() -> Self {
        PointLight { position: Vec3::new(7.97, 1.4, -1.74), intensity: Vec3::ONE }
    }
}

/// A loaded scene.
#[derive(Clone, Debug)]
pub struct Scene {
    pub triangles: Vec<SceneTriangle>,
    pub materials: Vec<Material>,
    pub view: View,
    pub light: PointLight,
    /// Where each part came from, for messages and reports.
    pub model_path: PathBuf,
    pub view_path: Option<PathBuf>,
    pub light_path: Option<PathBuf>,
    /// Faces dropped because they have no area.
    pub degenerate_triangles: usize,
    /// Things the loader accepted but that a user should hear about.
    pub warnings: Vec<String>,
}

impl Scene {
    /// A scene built in code (for tests and figures), with no files behind it.
    pub fn in_memory(triangles: Vec<SceneTriangle>, materials: Vec<Material>, view: View, light: PointLight) -> Self {
        Scene {
            triangles,
            materials,
            view,
            light,
            model_path: PathBuf::from("(in memory)"),
            view_path: None,
            light_path: None,
            degenerate_triangles: 0,
            warnings: Vec::new(),
        }
    }
}

/// Which files make up a scene. A missing view or light file is looked for next to the
/// model (`<stem>.view`, `<stem>.light`).
#[derive(Clone, Debug, Default)]
pub struct ScenePaths {
    pub model: PathBuf,
    pub view: Option<PathBuf>,
    pub light: Option<PathBuf>,
}

/// An error in a scene file, naming the file and, where there is one, the line (the type
/// every input file's reader reports, [`FileError`]).
pub type SceneError = FileError;

/// Scene files held in memory, by path: a scene built into a program (with `include_bytes!`),
/// which then loads from any directory. [`load_scene_with`] reads a path held here from memory
/// and any other path from disk, so the files of a scene built in can be mixed with files on disk
/// (a view or light file of the user's).
#[derive(Clone, Debug, Default)]
pub struct MemoryFiles {
    files: HashMap<PathBuf, Cow<'static, [u8]>>,
}

impl MemoryFiles {
    /// No files: every path is read from disk.
    pub fn new() -> Self {
        MemoryFiles::default()
    }

    /// Holds `bytes` as the file at `path` (replacing what was there).
    pub fn insert(&mut self, path: impl Into<PathBuf>, bytes: impl Into<Cow<'static, [u8]>>) -> &mut Self {
        self.files.insert(path.into(), bytes.into());
        self
    }

    /// Whether `path` is held here.
    pub fn contains(&self, path: &Path) -> bool {
        self.files.contains_key(path)
    }

    /// Whether `path` is a file, held here or on disk.
    fn is_file(&self, path: &Path) -> bool {
        self.contains(path) || path.is_file()
    }

    /// The bytes of the file at `path`, from memory if it is held here, else from disk.
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        match self.files.get(path) {
            Some(bytes) => Ok(bytes.to_vec()),
            None => std::fs::read(path),
        }
    }

    /// The text of the file at `path` (see [`crate::error::read_text`] for the errors).
    fn read_text(&self, path: &Path) -> Result<String, SceneError> {
        let bytes = self.read(path).map_err(|e| FileError::new(path, None, format!("cannot read the file: {e}")))?;
        crate::error::decode_text(bytes, path)
    }
}

/// Loads a model with its view and light. See [`ScenePaths`] for how missing files are found.
pub fn load_scene(paths: &ScenePaths) -> Result<Scene, SceneError> {
    load_scene_with(paths, &MemoryFiles::new())
}

/// [`load_scene`], reading each file held in `files` from memory (the model, its MTL libraries,
/// the view and light files given or guessed beside the model) and every other from disk.
pub fn load_scene_with(paths: &ScenePaths, files: &MemoryFiles) -> Result<Scene, SceneError> {
    let model = obj::load_obj_in(&paths.model, files)?;
    let mut warnings = model.warnings;

    let view_path = match &paths.view {
        Some(p) => p.clone(),
        None => {
            let guess = paths.model.with_extension("view");
            if files.is_file(&guess) {
                guess
            } else {
                return Err(SceneError::new(
                    &paths.model,
                    None,
                    format!("no view file given and {} does not exist (use --view-file)", guess.display()),
                ));
            }
        }
    };
    let view = parse_view(&files.read_text(&view_path)?, &view_path)?;

    let (light, light_path) = match &paths.light {
        Some(p) => (parse_light(&files.read_text(p)?, p)?, Some(p.clone())),
        None => {
            let guess = paths.model.with_extension("light");
            if files.is_file(&guess) {
                (parse_light(&files.read_text(&guess)?, &guess)?, Some(guess))
            } else {
                warnings.push(format!(
                    "no light file given and {} does not exist: using TRaX's default point light at (7.97, 1.4, -1.74)",
                    guess.display()
                ));
                (PointLight::trax_default(), None)
            }
        }
    };

    Ok(Scene {
        triangles: model.triangles,
        materials: model.materials,
        view,
        light,
        model_path: paths.model.clone(),
        view_path: Some(view_path),
        light_path,
        degenerate_triangles: model.degenerate_triangles,
        warnings,
    })
}

/// What [`load_obj`] returns: the geometry and materials of one OBJ file.
#[derive(Clone, Debug, Default)]
pub struct ObjModel {
    pub triangles: Vec<SceneTriangle>,
    pub materials: Vec<Material>,
    pub degenerate_triangles: usize,
    pub warnings: Vec<String>,
}
