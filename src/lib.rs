//! throwkit: target-directed robot throwing.
//!
//! The facade over the workspace crates: it re-exports them under one name and hosts the
//! examples, benches and integration tests. Depend on the individual crates in library code.

pub use ballistic_fwd;
pub use bezier_traj;
pub use cmaes;
pub use kinematics;
pub use rprop_mlp;
pub use sim2real;
pub use throw_planner;
