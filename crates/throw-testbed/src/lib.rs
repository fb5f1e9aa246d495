//! The lab's testbed of robot throwing: a virtual robot whose truth is known, to throw with.
//!
//! A [`VirtualRobot`] is the forward model (`ballistic_fwd`) with a hidden [`Truth`]: catalogue
//! effects (`ballistic_fwd::Effect`: lags, offsets, delays, drag, a biased camera), effects
//! deliberately outside the catalogue ([`HiddenEffect`]: a crosswind, a swaying base) and seeded
//! noise ([`NoiseModel`]: the hand's opening-time jitter, release repeatability, measurement
//! noise). It executes a throw configuration or a `throw_planner::ThrowPlan` as a real robot
//! would and returns the measured landing, with what an instrumented lab would also record (the
//! encoders' trace, an observation of the release). [`Preset`]s name the truths the tests and
//! examples use; [`run_campaign`] plans and throws a list of targets into a `ThrowLog`;
//! [`run_paper_experiment`] reproduces the paper's experiment (§7.3-7.4, Table 1) on it, with
//! the noise ceiling beside the success rate; [`learning_curve`] measures learning from every
//! throw (`sim2real::OnlineLearner`) against the paper's method; [`study_case`] checks the
//! diagnosis (`sim2real::diagnose`) on logs whose truth it was not told.
//!
//! It does not simulate rigid-body dynamics: the robot's "reality" is the forward model with
//! effects, which is what makes its truth known — and why a diagnosis that names its effects
//! has recovered its own formulas, not shown that it holds on a real arm.
//!
//! ```
//! use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
//! use kinematics::{Model, Pose};
//! use rand::SeedableRng;
//! use throw_testbed::{Preset, VirtualRobot};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let urdf = r#"<robot name="catapult"><link name="base"/><link name="arm"/>
//!   <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
//!     <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
//!     <limit lower="-3" upper="3" velocity="10" effort="10"/></joint></robot>"#;
//! let model = Model::from_urdf_str(urdf, "base", "arm")?
//!     .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -0.5], [0.0; 3]))?;
//! let throw = ThrowConfiguration::from_json(r#"{"joints": [{"name": "swing", "active":
//!     {"start": 0.5, "end": -1.5, "t1": 0.2, "t2": 0.4, "p2": 0.2, "t3": 0.6, "p3": -1.2,
//!      "t4": 0.8, "duration": 0.8}}]}"#)?;
//! let preset = Preset::named("release_delay", &throw)?;
//! let robot = VirtualRobot::new(model, ForwardModelConfig::default(), preset.truth)?;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
//! let mut data = robot.make_data();
//! let t = robot.throw(&mut data, &throw, &mut rng)?;
//! // The hand opened 25 ms late, give or take this throw's jitter.
//! assert!((t.true_release.leave_time - t.planned_release_time - 0.025 - t.opening_error).abs() < 1e-12);
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! - `progress` (default): a progress bar for campaigns that take longer than a second.
//! - `plots`: SVG plots (the `plots` module) with plotters.
//! - `rayon`: parallel evaluation in the planner; the diagnosis fits its candidates in parallel.
//!
//! # References
//! - `[Paper]` the throwing paper this workspace implements, §7 (the experiment, the hand's
//!   14 ms jitter, the 0.08 m repeatability, Table 1).

mod campaign;
mod curve;
mod error;
mod experiment;
mod explore;
mod hidden;
mod noise;
#[cfg(feature = "plots")]
pub mod plots;
mod preset;
mod robot;
mod study;

pub use campaign::{CampaignConfig, CampaignTarget, run_campaign, throw_configurations};
pub use curve::{CurveConfig, CurvePoint, LearningCurve, learning_curve};
pub use error::{Error, MAX_COUNT};
pub use experiment::{
    CorrectionMethod, ExperimentConfig, ExperimentReport, TargetResult, hit_fraction,
    noise_ceiling, run_paper_experiment,
};
pub use explore::{ExplorationLogs, exploration_logs, explore};
pub use hidden::{BaseSway, HIDDEN_NAMES, HiddenEffect, Wind};
pub use noise::NoiseModel;
pub use preset::{PRESET_NAMES, Preset};
pub use robot::{Robot, Truth, VirtualRobot, VirtualThrow};
pub use study::{StudyCase, StudySetup, study_case, study_truth};
/// The crates whose types this one's API exposes, re-exported so that users name them at
/// matching versions: `throw_testbed::sim2real::diagnose`.
pub use {ballistic_fwd, bezier_traj, kinematics, sim2real, throw_planner};

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn types_cross_threads() {
        assert_send_sync::<VirtualRobot>();
        assert_send_sync::<Truth>();
        assert_send_sync::<Error>();
    }
}
