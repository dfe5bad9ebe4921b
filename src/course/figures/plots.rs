//! Figures that are plots: warps and bases drawn, error against samples, energy by path length,
//! and the timing model's figures.

use super::{Canvas, Context, Figure};

/// Not drawn yet.
pub fn onb(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `onb` is not drawn yet"))
}

/// Not drawn yet.
pub fn directions(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `directions` is not drawn yet"))
}

/// Not drawn yet.
pub fn convergence(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `convergence` is not drawn yet"))
}

/// Not drawn yet.
pub fn energy(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `energy` is not drawn yet"))
}

/// Not drawn yet.
pub fn timing_steps(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `timing-steps` is not drawn yet"))
}

/// Not drawn yet.
pub fn timing_spp(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `timing-spp` is not drawn yet"))
}

/// Not drawn yet.
pub fn timing_ao(figure: &Figure, _ctx: &Context) -> Result<Canvas, String> {
    Err(figure.error("kind `timing-ao` is not drawn yet"))
}
