//! Figures made of renders: panels of images side by side, with what was measured on each.

use super::{Canvas, Context, Figure};

/// Not drawn yet.
pub fn spp(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `spp` is not drawn yet"))
}

/// Not drawn yet.
pub fn pixel_sampling(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `pixel-sampling` is not drawn yet"))
}

/// Not drawn yet.
pub fn filters(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `filters` is not drawn yet"))
}

/// Not drawn yet.
pub fn ambient_occlusion(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `ambient-occlusion` is not drawn yet"))
}

/// Not drawn yet.
pub fn gi_rays(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `gi-rays` is not drawn yet"))
}

/// Not drawn yet.
pub fn depth_strip(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `depth-strip` is not drawn yet"))
}

/// Not drawn yet.
pub fn roulette(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `roulette` is not drawn yet"))
}

/// Not drawn yet.
pub fn kajiya_vs_pure(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `kajiya-vs-pure` is not drawn yet"))
}

/// Not drawn yet.
pub fn tone_mapping(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `tone-mapping` is not drawn yet"))
}

/// Not drawn yet.
pub fn scene(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `scene` is not drawn yet"))
}
