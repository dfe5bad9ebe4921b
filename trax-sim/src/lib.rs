//! The TRaX machine, functionally simulated.
pub mod scene;
