//! Holds the `generation` bench only (see `benches/generation.rs`).
