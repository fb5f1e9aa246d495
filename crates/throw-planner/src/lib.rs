//! Target → feasible robot throw: the paper's planning method (§4-6) behind one typed API.
//!
//! A [`Planner`] is built from a robot chain (`kinematics::Model`, tool frame at the ball), a
//! forward-model configuration (`ballistic_fwd`), a source throw configuration and a
//! [`PlannerConfig`]. [`Planner::plan`] takes a target on the bin's plane and returns a
//! [`ThrowPlan`]: the configuration, where the forward model says it lands (`g`), where the
//! learned correction says it lands (`n(g)`), the release state, exact margins to every joint
//! limit, and the trajectory sampled at the control rate, ready to export as CSV or JSON.
//!
//! - **Planning (§4, Eq. 8-10).** CMA-ES (`cmaes`) minimises `|n(g(c)) − d|² + penalty(c)` over
//!   the flat encoding of the source configuration's family (`ballistic_fwd::Encoding`), from the
//!   nearest template or the source, until the landing is within the tolerance (1 mm by default)
//!   and the throw is feasible.
//! - **Throws that forgive the hand (beyond the paper; the default).** Among the throws that
//!   hit, the plan is the one whose landing the hand's opening-time jitter moves least
//!   ([`RobustConfig`]; `PlannerConfig::robust = None` for the paper's first hit).
//! - **Learned correction (§5, Eq. 11-12).** A [`ThrowLog`] records real throws as JSON Lines
//!   (`docs/throw-log.md`); [`Correction::train`] fits the paper's 2-5-2 tanh network by RPROP on
//!   them (`rprop_mlp`) and reports training and leave-one-out RMS in metres; a planner
//!   [`with_correction`](Planner::with_correction) solves `n(g(c)) = d`.
//! - **A first throw (beyond the paper).** [`first_throw`] finds a new robot's source throw
//!   from its chain's limits alone, and the [`Region`] of the floor it can reach, which
//!   [`PlannerConfig::region`] makes the operating range.
//! - **Keep-out geometry (beyond the paper).** A mounted arm keeps clear of its table over the
//!   whole throw, and of any further planes ([`KeepOutConfig`]): a constraint of the search
//!   (Eq. 10's penalty), checked at every control tick of the plan ([`Feasibility::clearance`]).
//! - **Templates (§6).** A [`TemplateLibrary`] of earlier throws, searched by landing point,
//!   persisted as JSON and grown from logs.
//!
//! ```no_run
//! use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
//! use kinematics::{Pose, Urdf};
//! use throw_planner::{Planner, PlannerConfig};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let model = Urdf::from_file("robots/throwbot.urdf")?
//!     .chain("base_link", "ball")?;
//! let source = ThrowConfiguration::from_file("robots/throwbot_source.json")?;
//! let planner = Planner::new(model, ForwardModelConfig::default(), source, PlannerConfig::default())?;
//! let plan = planner.plan([1.8, 0.4])?;
//! println!("lands {:.4} m from the target", plan.landing_error());
//! plan.write_trajectory_csv(std::fs::File::create("throw.csv")?)?;
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! - `rayon`: [`SearchConfig::parallel`] evaluates each generation's candidates on rayon's
//!   thread pool; plans are bit-identical to serial ones.

mod cell;
mod config;
mod correction;
mod error;
mod files;
mod first_throw;
mod keep_out;
mod log;
mod plan;
mod planner;
mod region;
mod residual;
mod templates;

pub use cell::{CELL_VERSION, RobotSetup, ThrowCell};
pub use config::{
    DEFAULT_POSITION_MARGIN, DEFAULT_VELOCITY_SCALE, MAX_CONTROL_RATE_HZ, MAX_PLAN_EVALUATIONS,
    MAX_POPULATION, MAX_RESTARTS, OperatingRange, PlannerConfig, ReleaseBounds, RobustConfig,
    SearchConfig,
};
pub use correction::{
    CORRECTION_VERSION, Correction, CorrectionConfig, CorrectionReport, EarlyStopping, MAX_EPOCHS,
    MAX_HIDDEN,
};
pub use error::{DataError, PlanError};
pub use first_throw::{FirstThrow, FirstThrowConfig, Reach, first_throw};
pub use keep_out::{
    Clearance, KeepOutConfig, KeepOutPlane, MAX_KEEP_OUT_PLANES, MAX_KEEP_OUT_SAMPLES,
};
pub use log::{EncoderTrace, LOG_VERSION, LogEntry, ReleaseObservation, ThrowLog};
pub use plan::{Feasibility, JointMargins, LimitKind, OPEN_HAND, Start, ThrowPlan};
#[allow(deprecated)]
pub use planner::Scratch;
pub use planner::{Planner, PlannerData, Score};
pub use region::{MAX_REGION_EXTENT, REGION_VERSION, Region};
pub use residual::{
    FEATURE_NAMES, FEATURES, MAX_PENALTIES, RESIDUAL_VERSION, ResidualCandidate, ResidualConfig,
    ResidualCorrection, ResidualForm, ResidualReport, features,
};
pub use templates::{LIBRARY_VERSION, Template, TemplateLibrary};
/// The crates whose types this one's API exposes (the robot model, the forward model and its
/// configurations, the optimiser's and the network's errors), re-exported so that users name
/// them at matching versions: `throw_planner::kinematics::Model`.
pub use {ballistic_fwd, bezier_traj, cmaes, kinematics, rprop_mlp};
