//! Closing the sim-to-real gap of a throwing robot from its throw log.
//!
//! A roboticist with a real arm logs its throws (`throw_planner::ThrowLog`: the planned throw
//! and where the ball landed) and asks this crate what makes the robot miss. [`diagnose`]
//! tells where along the chain (tracking, release, flight, measuring) and where in the
//! workspace the model and the robot disagree, which effect of the catalogue
//! (`ballistic_fwd::Effect`) explains it, how much of the gap it explains on held-out throws,
//! and what to do ([`Diagnosis::recommended_effects`], [`report_text`]). [`refit_effects`]
//! refits chosen effects to a log; [`OnlineLearner`] learns from every throw (the diagnosed
//! effects refitted, the residual and the templates updated, the next throw planned with them).
//! The `plots` feature draws a diagnosis, a correction, a throw's joint curves and the
//! reachable region as SVG.
//!
//! It depends on no testbed: the virtual robots that test it (hidden truths, presets,
//! campaigns, the paper's experiment) are the crate `throw-testbed`, built on this one.
//!
//! ```
//! use ballistic_fwd::{Effect, ForwardModel, ForwardModelConfig, ReleaseDelay, ThrowConfiguration};
//! use kinematics::{Model, Pose};
//! use sim2real::{DiagnosisConfig, Verdict, diagnose};
//! use throw_planner::{LogEntry, ThrowLog};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let urdf = r#"<robot name="catapult"><link name="base"/><link name="arm"/>
//!   <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
//!     <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
//!     <limit lower="-3" upper="3" velocity="10" effort="10"/></joint></robot>"#;
//! let model = Model::from_urdf_str(urdf, "base", "arm")?
//!     .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -0.5], [0.0; 3]))?;
//! let fm = ForwardModel::new(model.clone(), ForwardModelConfig::default())?;
//! // The "real" robot of this example: its hand opens 30 ms late.
//! let late = Effect::ReleaseDelay(ReleaseDelay { delay: 0.03 });
//! let real = ForwardModel::new(model, ForwardModelConfig { effects: vec![late], ..Default::default() })?;
//! let mut log = ThrowLog::new();
//! for k in 0..16 {
//!     let (p3, duration) = (-0.6 - 0.08 * k as f64, 0.7 + 0.01 * (k % 5) as f64);
//!     let throw = ThrowConfiguration::from_json(&format!(r#"{{"joints": [{{"name": "swing",
//!         "active": {{"start": 0.5, "end": -1.5, "t1": 0.2, "t2": 0.4, "p2": 0.2, "t3": 0.55,
//!          "p3": {p3}, "t4": {duration}, "duration": {duration}}}}}]}}"#))?;
//!     let predicted = fm.predict(&throw)?.landing;
//!     let measured = real.predict(&throw)?.landing; // where it really landed
//!     log.push(LogEntry::new(measured, throw, predicted, measured));
//! }
//! let d = diagnose(&log, None, &fm, &DiagnosisConfig::default())?;
//! println!("{}", sim2real::report_text(&d)); // the gap, where it lies, which effect, what to do
//! assert_eq!(d.verdict, Verdict::Identified);
//! assert_eq!(d.recommended_effects()[0].name(), "release_delay");
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! - `plots`: SVG plots (the `plots` module) with plotters.
//! - `rayon`: the diagnosis fits its candidates in parallel; parallel evaluation in the planner.
//!
//! # References
//! - `[Paper]` the throwing paper this workspace implements, §7 (the hand's 14 ms jitter, the
//!   0.08 m repeatability).

mod diagnosis;
mod error;
mod online;
#[cfg(feature = "plots")]
pub mod plots;
pub mod progress;

pub use diagnosis::{
    BallConfig, CandidateResult, ChainGap, DECISION_RULES, DECISION_RULES_HEADER, DecisionRule,
    Diagnosis, DiagnosisConfig, DiagnosisCorrection, FeatureDependence, Figure, Gap, GapShare,
    HeldBack, IdenticalRecord, JITTER_FACTOR, JITTER_REJECTED, JitterCheck, MAX_FITTED_THROWS,
    MAX_LANDING, MAX_PAIRS_OF_BEST, MIN_THROWS, NoiseFloor, NoiseParameters, NoisePrior,
    NoiseSource, ReleaseGap, ResidualPoint, Structure, Thinned, TrackingGap, Undetermined, Verdict,
    diagnose, refit_effects, report_text,
};
pub use error::Error;
pub use online::{MAX_REFIT_ITERATIONS, OnlineConfig, OnlineLearner, OnlineUpdate};
pub use throw_planner::{EncoderTrace, ReleaseObservation};
/// The crates whose types this one's API exposes, re-exported so that users name them at
/// matching versions: `sim2real::throw_planner::ThrowLog`.
pub use {ballistic_fwd, bezier_traj, kinematics, throw_planner};

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn types_cross_threads() {
        assert_send_sync::<Diagnosis>();
        assert_send_sync::<OnlineLearner>();
        assert_send_sync::<Error>();
    }
}
