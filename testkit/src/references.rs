//! The reference images the steps ship, and the settings of each, written once: the step's
//! image check renders the kernel under test with these settings and compares it with the
//! reference made with them, so the two cannot disagree.
//!
//! # How the references were made
//!
//! Each reference is the reference solution's kernel (named in [`ReferenceImage::kernel`])
//! rendered [`ReferenceImage::reference`]`.replicates` times, `samples` samples a pixel each,
//! with the seeds `seed`, `seed + 1`, ... on [`ReferenceImage::model`] at `size x size` pixels
//! and paths of at most `depth` segments; the mean and standard error of each pixel
//! ([`Estimate::render`]) are saved as `steps/STEP/references/NAME.mean.exr` and
//! `NAME.se.exr`. The catalogue's generator re-makes them, byte for byte the same (renders are
//! deterministic):
//!
//! ```sh
//! cargo run --release -p trax-catalogue --bin make-references             # all of them
//! cargo run --release -p trax-catalogue --bin make-references -- --only step05-cornell
//! ```
//!
//! A reference holds at least 16 times the samples of the render a check compares with it, so
//! its own noise adds at most 3 % to the standard error of a difference (`√(1 + 1/16)`).
//!
//! # What each check can see
//!
//! [`ReferenceImage::detects`] is the relative shift of a block's mean that the check detects
//! with probability 1/2 at least, the median over the blocks and channels that are not black
//! ([`Comparison::detectable`]); the catalogue's tests compute it from the shipped reference's
//! standard errors at the step's level ([`ReferenceImage::predicted`]) and assert it.

use std::path::PathBuf;

use trax_sim::prelude::*;
use trax_sim::scene::Scene;

use crate::image_check::{Comparison, Estimate, ImageCheckError, compare, workspace_root};
use crate::render::RenderSpec;

/// How many samples a render takes: `replicates` renders of `samples` samples a pixel, with the
/// seeds `seed`, `seed + 1`, ...
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Run {
    pub samples: u32,
    pub replicates: u32,
    pub seed: u64,
}

impl Run {
    /// The samples each pixel's mean averages.
    pub fn total(&self) -> u64 {
        self.samples as u64 * self.replicates as u64
    }
}

/// One reference image and the check that compares with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceImage {
    /// The files' name: `NAME.mean.exr`, `NAME.se.exr`.
    pub name: &'static str,
    /// The step's folder under `steps/`, where the files live in `references/`.
    pub step: &'static str,
    /// The scene, relative to the workspace, and its light file (`None`: the model's own).
    pub model: &'static str,
    pub light: Option<&'static str>,
    /// The reference solution's kernel that made it, and that a check's kernel stands for.
    pub kernel: &'static str,
    /// A square image of `size` pixels, paths of at most `depth` segments.
    pub size: u32,
    pub depth: u32,
    /// The side of the blocks the check compares.
    pub block: u32,
    /// The check's render of the kernel under test.
    pub student: Run,
    /// The reference's render.
    pub reference: Run,
    /// The median smallest detectable relative shift of a block's mean the check promises (see
    /// the module's documentation).
    pub detects: f64,
}

const CORNELL: &str = "scenes/cornell/cornell.obj";

/// Every reference image, in step order.
pub const REFERENCES: &[ReferenceImage] = &[
    ReferenceImage {
        name: "step01-cornell",
        step: "01-pixel-sampling",
        model: CORNELL,
        light: None,
        kernel: "step 01's PixelSampling (one uniform random sample a pixel, the pre-GI shading)",
        size: 32,
        depth: 1,
        block: 8,
        student: Run { samples: 1, replicates: 512, seed: 0x1_0000 },
        reference: Run { samples: 1, replicates: 8192, seed: 0x1_1000 },
        detects: 0.025,
    },
    ReferenceImage {
        name: "step02-cornell-box",
        step: "02-box-filter",
        model: CORNELL,
        light: None,
        kernel: "step 02's box filter of the direct shading (kernel)",
        size: 32,
        depth: 1,
        block: 8,
        student: Run { samples: 48, replicates: 8, seed: 0x2_0000 },
        reference: Run { samples: 768, replicates: 8, seed: 0x2_1000 },
        detects: 0.025,
    },
    ReferenceImage {
        name: "step02-cornell-tent",
        step: "02-box-filter",
        model: CORNELL,
        light: None,
        kernel: "step 02's tent filter of radius 1 pixel, splatted (TENT)",
        size: 32,
        depth: 1,
        block: 8,
        student: Run { samples: 32, replicates: 8, seed: 0x2_2000 },
        reference: Run { samples: 512, replicates: 8, seed: 0x2_3000 },
        detects: 0.025,
    },
    ReferenceImage {
        name: "step04-cornell-cosine",
        step: "04-hemisphere-sampling",
        model: CORNELL,
        light: None,
        kernel: "step 04's ambient occlusion with cosine-weighted directions (COSINE)",
        size: 32,
        depth: 1,
        block: 8,
        student: Run { samples: 56, replicates: 8, seed: 0x4_0000 },
        reference: Run { samples: 896, replicates: 8, seed: 0x4_1000 },
        detects: 0.025,
    },
    ReferenceImage {
        name: "step05-cornell",
        step: "05-kajiya-path-tracing",
        model: CORNELL,
        light: None,
        kernel: "step 05's Kajiya path tracer, Russian roulette from 5 segments (KAJIYA)",
        size: 32,
        depth: 8,
        block: 8,
        student: Run { samples: 96, replicates: 8, seed: 0x5_0000 },
        reference: Run { samples: 1536, replicates: 8, seed: 0x5_1000 },
        detects: 0.025,
    },
    ReferenceImage {
        name: "step06-cornell",
        step: "06-pure-path-tracing",
        model: CORNELL,
        light: None,
        kernel: "step 06's pure path tracer, Russian roulette from 5 segments (PURE_PATH_TRACER)",
        size: 32,
        depth: 8,
        block: 16,
        student: Run { samples: 128, replicates: 8, seed: 0x6_0000 },
        reference: Run { samples: 2048, replicates: 8, seed: 0x6_1000 },
        detects: 0.03,
    },
    ReferenceImage {
        name: "step06-caustics",
        step: "06-pure-path-tracing",
        model: "scenes/caustics/caustics.obj",
        light: None,
        kernel: "step 06's pure path tracer, Russian roulette from 5 segments (PURE_PATH_TRACER)",
        size: 32,
        depth: 8,
        block: 16,
        student: Run { samples: 128, replicates: 8, seed: 0x6_2000 },
        reference: Run { samples: 2048, replicates: 8, seed: 0x6_3000 },
        detects: 0.03,
    },
];

/// The reference called `name`; panics if there is none (a check naming a reference that the
/// manifest lacks is a broken check).
pub fn reference_image(name: &str) -> &'static ReferenceImage {
    REFERENCES.iter().find(|r| r.name == name).unwrap_or_else(|| {
        panic!(
            "no reference image {name} in trax_testkit::references::REFERENCES (there are {})",
            REFERENCES.iter().map(|r| r.name).collect::<Vec<_>>().join(", ")
        )
    })
}

impl ReferenceImage {
    /// `WORKSPACE/steps/STEP/references/`. Panics outside the workspace.
    pub fn dir(&self) -> PathBuf {
        root().join("steps").join(self.step).join("references")
    }

    /// The scene, loaded from the workspace. Panics with the loader's error.
    pub fn scene(&self) -> Scene {
        let root = root();
        let paths = ScenePaths { model: root.join(self.model), view: None, light: self.light.map(|l| root.join(l)) };
        load_scene(&paths).unwrap_or_else(|e| panic!("the scene of the reference image {}: {e}", self.name))
    }

    /// The render settings of `run`: `size x size`, `run.samples` samples, `depth`, `run.seed`.
    pub fn spec(&self, run: &Run) -> RenderSpec {
        RenderSpec::square(self.size).samples(run.samples).depth(self.depth).seed(run.seed)
    }

    /// `kernel` rendered as `run` says ([`Estimate::render`]).
    pub fn render(&self, run: &Run, kernel: &dyn Kernel) -> Estimate {
        Estimate::render(&self.scene(), &self.spec(run), run.replicates, kernel)
    }

    /// The shipped reference, checked against the manifest's size.
    pub fn load(&self) -> Result<Estimate, ImageCheckError> {
        let dir = self.dir();
        let reference = Estimate::load(&dir, self.name)?;
        if (reference.width, reference.height) != (self.size, self.size) {
            return Err(ImageCheckError {
                path: Estimate::mean_path(&dir, self.name),
                what: format!(
                    "{}x{} pixels, but the manifest (trax_testkit::references) says {}x{}",
                    reference.width, reference.height, self.size, self.size
                ),
            });
        }
        Ok(reference)
    }

    /// The image check: renders `kernel` as [`ReferenceImage::student`] says, compares it
    /// with the shipped reference in blocks of [`ReferenceImage::block`] at the level `alpha`
    /// ([`compare`]) and panics, saying where and writing the pictures, if they differ beyond
    /// noise ([`Comparison::assert_agrees`]; `check` names the pictures' folder, `function` the
    /// function under test in the message). Panics naming the file if the reference cannot be
    /// read. Gives the comparison.
    pub fn check(&self, check: &str, function: &str, kernel: &dyn Kernel, alpha: f64) -> Comparison {
        let reference = self.load().unwrap_or_else(|e| panic!("{check}: the reference image: {e}"));
        let student = self.render(&self.student, kernel);
        let comparison = compare(&student, &reference, self.block, alpha);
        let what = format!(
            "{function}: {} ({}x{} pixels, depth {}, {} replicates of {} samples a pixel) against the reference image {} ({} samples a pixel)",
            self.model,
            self.size,
            self.size,
            self.depth,
            self.student.replicates,
            self.student.samples,
            self.name,
            self.reference.total()
        );
        comparison.assert_agrees(check, &what, &student, &reference);
        comparison
    }

    /// The comparison the check would make at the level `alpha` with a student's image that
    /// is the reference in the mean, with the noise the check's render has: each pixel's
    /// standard error the reference's times `√(reference samples / student samples)` (the same
    /// estimator with fewer samples). Its [`Comparison::detectable`] is what the check can see.
    pub fn predicted(&self, reference: &Estimate, alpha: f64) -> Comparison {
        let ratio = (self.reference.total() as f64 / self.student.total() as f64).sqrt() as f32;
        let student = Estimate { se: reference.se.iter().map(|&s| s * ratio).collect(), ..reference.clone() };
        compare(&student, reference, self.block, alpha)
    }
}

fn root() -> PathBuf {
    workspace_root().unwrap_or_else(|| panic!("the reference images: no folder holding scenes/ above the crate"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every reference the manifest lists is shipped: both files, the manifest's size, finite
    /// means, finite non-negative standard errors ([`Estimate::load`] checks the values), not
    /// black; and the reference holds at least 16 times the check's samples.
    #[test]
    fn every_reference_image_is_there_with_the_manifests_size() {
        let mut bytes = 0;
        for r in REFERENCES {
            let e = r.load().unwrap_or_else(|e| panic!("reference image {}: {e}", r.name));
            assert_eq!((e.width, e.height), (r.size, r.size));
            assert!(e.mean.iter().any(|c| c.max_element() > 0.0), "{}: a black reference", r.name);
            assert!(e.mean.iter().all(|c| c.min_element() >= 0.0), "{}: negative light in the reference", r.name);
            assert!(r.reference.total() >= 16 * r.student.total(), "{}: too few reference samples", r.name);
            assert!(r.student.replicates >= 2 && r.reference.replicates >= 2);
            for path in [Estimate::mean_path(&r.dir(), r.name), Estimate::se_path(&r.dir(), r.name)] {
                bytes += std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            }
        }
        println!("{} reference images, {bytes} bytes in all", REFERENCES.len());
        let names: std::collections::HashSet<_> = REFERENCES.iter().map(|r| r.name).collect();
        assert_eq!(names.len(), REFERENCES.len(), "two references of the same name");
    }

    /// The course manifest (`course.toml`) lists each reference image under the step whose
    /// folder holds it, and lists no other.
    #[test]
    fn the_course_manifest_lists_the_reference_images() {
        let path = workspace_root().expect("the workspace").join("course.toml");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let manifest: toml::Table = text.parse().unwrap();
        let mut listed = Vec::new();
        for step in manifest["step"].as_array().unwrap() {
            let dir = step["dir"].as_str().unwrap().trim_start_matches("steps/").to_string();
            for name in step.get("references").and_then(|r| r.as_array()).into_iter().flatten() {
                listed.push((dir.clone(), name.as_str().unwrap().to_string()));
            }
        }
        let mut shipped: Vec<(String, String)> =
            REFERENCES.iter().map(|r| (r.step.to_string(), r.name.to_string())).collect();
        listed.sort();
        shipped.sort();
        assert_eq!(listed, shipped, "course.toml's references (step folder, name) against REFERENCES");
    }
}
