//! throwkit: target-directed robot throwing — the one dependency.
//!
//! Add `throwkit` to `Cargo.toml` and every crate of the workspace is here, at matching
//! versions: [`kinematics`] (URDF → serial chain, FK, Jacobians), [`bezier_traj`] (degree-5
//! Bézier joint trajectories, Eq. 1-4), [`ballistic_fwd`] (the forward model `g(c)`, Eq. 5-7,
//! and the catalogue of real-throw effects), [`cmaes`] (CMA-ES), [`rprop_mlp`] (the RPROP
//! network of the learned correction, Eq. 11-12), [`throw_planner`] (target → throw, Eq. 8-10;
//! logs, corrections, templates, a new robot's first throw) and [`sim2real`] (the virtual robot
//! and the diagnosis of the sim-to-real gap). [`prelude`] holds the types a throwing program
//! names.
//!
//! A throw of the shipped robot into a bin 1.8 m ahead and 0.4 m to the left:
//!
//! ```
//! use throwkit::prelude::*;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let robots = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");
//! let model = Urdf::from_file(format!("{robots}/throwbot.urdf"))?
//!     .chain("base_link", "ball")?; // the ball
//! let source = ThrowConfiguration::from_file(format!("{robots}/throwbot_source.json"))?;
//! let planner = Planner::new(model, ForwardModelConfig::default(), source, PlannerConfig::default())?;
//! let plan = planner.plan([1.8, 0.4])?;
//! assert!(plan.landing_error() <= 1e-3);
//! let mut csv = Vec::new();
//! plan.write_trajectory_csv(&mut csv)?; // t, q, q', q'' per joint at 500 Hz, and open_hand
//! # Ok(())
//! # }
//! ```
//!
//! For a robot of your own, `first_throw` finds the source throw and the reachable region from
//! the URDF alone (`docs/your-robot.md` in the repository, and the example `first_throw`).
//!
//! # Features
//! - `rayon`: parallel CMA-ES generations in the planner and parallel diagnosis candidates.
//! - `plots`: SVG plots of experiments and diagnoses (`sim2real::plots`).

pub use ballistic_fwd;
pub use bezier_traj;
pub use cmaes;
pub use kinematics;
pub use rprop_mlp;
pub use sim2real;
pub use throw_planner;

/// The types a throwing program names: the robot, the forward model, the planner, the logs and
/// corrections, the first throw, the diagnosis.
pub mod prelude {
    pub use ballistic_fwd::{
        Effect, Effects, ForwardModel, ForwardModelConfig, ThrowConfiguration,
    };
    pub use kinematics::{Model, Pose, Urdf};
    pub use sim2real::{Diagnosis, DiagnosisConfig, diagnose};
    pub use throw_planner::{
        Correction, FirstThrow, FirstThrowConfig, LogEntry, PlanError, Planner, PlannerConfig,
        Region, ResidualCorrection, TemplateLibrary, ThrowLog, ThrowPlan, first_throw,
    };
}
