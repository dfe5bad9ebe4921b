//! Nothing to use: this crate exists for the features it turns on in shared dependencies (see its
//! Cargo.toml), so that building a single step reuses what a workspace build compiled.
