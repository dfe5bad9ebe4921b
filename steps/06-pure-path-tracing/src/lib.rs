//! Step 06: pure path tracing and tone mapping (slides 16 and 39-42).

pub mod tonemap;
