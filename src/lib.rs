//! throwkit: target-directed robot throwing — the one dependency.
//!
//! Add `throwkit` to `Cargo.toml` and every crate of the workspace is here, at matching
//! versions: [`kinematics`] (URDF → serial chain, FK, Jacobians), [`bezier_traj`] (degree-5
//! Bézier joint trajectories, Eq. 1-4), [`ballistic_fwd`] (the forward model `g(c)`, Eq. 5-7,
//! and the catalogue of real-throw effects), [`cmaes`] (CMA-ES), [`rprop_mlp`] (the RPROP
//! network of the learned correction, Eq. 11-12), [`throw_planner`] (target → throw, Eq. 8-10;
//! logs, corrections, templates, a new robot's first throw), [`sim2real`] (the diagnosis of a
//! real arm's sim-to-real gap from its throw log, and learning from every throw) and
//! [`throw_testbed`] (the lab's virtual robots, campaigns and the paper's experiment), and with
//! the feature `physics` `throw_physics` (a robot made of rigid-body physics to check them
//! against). [`prelude`] holds the types a throwing program names.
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
//! # Random numbers
//!
//! Every random choice takes the caller's RNG (`R: rand::Rng`): [`rand`] and [`rand_chacha`]
//! are re-exported at the versions throwkit is built with (rand 0.9), so no other dependency is
//! needed — `cargo add rand` alone picks a newer rand whose `Rng` is another trait. Every entry
//! point that takes an RNG, with `throwkit` as the only dependency:
//!
//! ```
//! use throwkit::prelude::*;
//! use throwkit::rand::SeedableRng;
//! use throwkit::rand_chacha::ChaCha8Rng;
//! use throwkit::throw_testbed::{CampaignConfig, Truth, VirtualRobot, exploration_logs, run_campaign};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let robots = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");
//! let model = Urdf::from_file(format!("{robots}/throwbot.urdf"))?.chain("base_link", "ball")?;
//! let source = ThrowConfiguration::from_file(format!("{robots}/throwbot_source.json"))?;
//! let planner = Planner::new(model.clone(), ForwardModelConfig::default(), source, PlannerConfig::default())?;
//! let mut rng = ChaCha8Rng::seed_from_u64(7);
//!
//! let plan = planner.plan_with_rng([1.8, 0.4], &mut rng)?;
//! let robot = VirtualRobot::new(model, ForwardModelConfig::default(), Truth::default())?;
//! let throw = robot.throw(&mut robot.make_data(), &plan.configuration, &mut rng)?;
//! assert!(throw.measured_landing[0].is_finite());
//! let mut log = ThrowLog::new();
//! let campaign = CampaignConfig::default();
//! run_campaign(&planner, &robot, &[[1.6, 0.0]], &campaign, &mut log, &mut rng)?;
//! assert_eq!(log.len(), 1);
//! let logs = exploration_logs(&planner, &robot, (4, 2), &campaign, &mut rng)?;
//! assert_eq!(logs.train.len(), 4);
//! let sphere = throwkit::cmaes::minimize(
//!     &throwkit::cmaes::CmaesConfig::default(),
//!     &[1.0, -2.0],
//!     0.5,
//!     &mut rng,
//!     |x| x.iter().map(|v| v * v).sum(),
//! )?;
//! assert!(sphere.best_f < 1e-6);
//! # Ok(())
//! # }
//! ```
//!
//! For a robot of your own, `first_throw` finds the source throw and the reachable region from
//! the URDF alone (`docs/your-robot.md` in the repository, and the example `first_throw`).
//!
//! # Features
//! - `rayon`: parallel CMA-ES generations in the planner and parallel diagnosis candidates.
//! - `plots`: SVG plots of diagnoses (`sim2real::plots`) and experiments (`throw_testbed::plots`).

pub use ballistic_fwd;
pub use bezier_traj;
pub use cmaes;
pub use kinematics;
pub use rprop_mlp;
pub use sim2real;
/// The physics robot (feature `physics`).
#[cfg(feature = "physics")]
pub use throw_physics;
pub use throw_planner;
pub use throw_testbed;
/// The random-number crates whose `Rng` every seeded entry point takes, at throwkit's versions.
pub use {rand, rand_chacha};

/// The types a throwing program names: the robot, the forward model, the planner, the logs and
/// corrections, the first throw, the diagnosis.
pub mod prelude {
    pub use ballistic_fwd::{
        Effect, Effects, ForwardModel, ForwardModelConfig, ThrowConfiguration,
    };
    pub use kinematics::{Model, Pose, Urdf};
    pub use rand::SeedableRng;
    pub use rand_chacha::ChaCha8Rng;
    pub use sim2real::{Diagnosis, DiagnosisConfig, diagnose};
    pub use throw_planner::{
        Correction, FirstThrow, FirstThrowConfig, LogEntry, PlanError, Planner, PlannerConfig,
        Region, ResidualCorrection, RobotSetup, TemplateLibrary, ThrowCell, ThrowLog, ThrowPlan,
        first_throw,
    };
}

/// The Rust snippets of the user guides, compiled as doc tests with `throwkit` as their only
/// dependency.
#[cfg(doctest)]
mod guides {
    #[doc = include_str!("../docs/your-robot.md")]
    struct YourRobot;
    #[doc = include_str!("../docs/throw-log.md")]
    struct ThrowLog;
}
