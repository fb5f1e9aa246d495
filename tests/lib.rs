//! Cross-crate integration tests (one binary; see `tests/no_alloc.rs` for the allocation guard).

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

mod ballistic;
mod diagnosis;
mod effects;
mod fann_reference;
mod first_throw;
mod fk_reference;
mod keep_out;
mod kinematics_props;
mod online;
mod planner;
mod plots;
mod residual;
mod robots;
mod robust;
mod rprop_torch;
mod shipped_motion;
mod urdf_corpus;
mod virtual_robot;

/// Path of a file in the repository, independent of the working directory.
pub(crate) fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}
