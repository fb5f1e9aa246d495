//! The throwing paper's forward model `g(c)` (§3-4): from a throw configuration to where the ball
//! crosses the bin's height.
//!
//! A [`ThrowConfiguration`] says what every joint of the throwing chain does: active joints
//! follow degree-5 Bézier curves with zero end velocity (Eq. 1-4, via `bezier-traj`), inactive
//! joints are held (aiming joints may be changed by a planner, fixed ones may not). The
//! [`ForwardModel`] runs the configuration through a pipeline of stages, each with the paper's
//! model as the default and the effects of a real throw as [`Effect`]s
//! (`docs/effects.md`):
//!
//! 1. **tracking**: the joints follow the command (the paper: exactly; [`TrackingLag`],
//!    [`Servo`]);
//! 2. **kinematics**: the URDF chain (`kinematics`) with the tool frame at the ball's centre
//!    gives the hand's position, velocity `J(q) q'` and aperture axis ([`JointOffset`]);
//! 3. **release** ([`ReleaseRule`], [`PeakSearch`]): the release is planned where the commanded
//!    hand's speed along its aperture axis peaks (exact by default, the paper's sampling as an
//!    option); the ball leaves then with the velocity along that axis ([`ReleaseDelay`],
//!    [`BallOffset`], [`FingerSlip`]);
//! 4. **flight**: vacuum projectile to the descending crossing of `z = h` (Eq. 5-7; [`Drag`]
//!    with the Magnus force);
//! 5. **measuring**: the landing point as reported (the paper: exactly; [`VisionBias`] with a
//!    pinhole [`Camera`]).
//!
//! A [`Prediction`] carries every stage's output. [`Encoding`] maps configurations to the flat
//! vector an optimiser searches, with valid ranges from the robot's limits, the constraint set
//! of §4 and the penalty of Eq. 10. [`Effects`] is the same for a fitter of effects: one flat,
//! named, bounded parameter vector over every effect; [`ForwardModel::prepare`] and
//! [`ForwardModel::predict_prepared`] re-predict a throw under new effect parameters without
//! searching for its release again, and [`Sensitivities`] are the landing's derivatives.
//!
//! It does not plan (that is `throw-planner`), fit effects (that is `sim2real`) or simulate the
//! arm's rigid-body dynamics: the tracking effects are linear joint-level responses.
//!
//! ```
//! use ballistic_fwd::{ForwardModel, ForwardModelConfig, ThrowConfiguration};
//! use kinematics::{Model, Pose};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A one-joint "catapult": an arm of 0.5 m swinging about y at 1 m height.
//! let urdf = r#"<robot name="catapult"><link name="base"/><link name="arm"/>
//!   <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
//!     <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
//!     <limit lower="-3" upper="3" velocity="10" effort="10"/></joint></robot>"#;
//! // Ball 0.5 m down the arm; its aperture axis (tool x) points along the swing.
//! let model = Model::from_urdf_str(urdf, "base", "arm")?
//!     .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -0.5], [0.0; 3]))?;
//! let g = ForwardModel::new(model, ForwardModelConfig::default())?;
//! let cfg = ThrowConfiguration::from_json(r#"{"joints": [{"name": "swing", "active":
//!     {"start": 0.5, "end": -1.5, "t1": 0.2, "t2": 0.4, "p2": 0.2, "t3": 0.6, "p3": -1.2,
//!      "t4": 0.8, "duration": 0.8}}]}"#)?;
//! let p = g.predict(&cfg)?;
//! assert!(p.landing[0] > 0.0 && p.landing[1].abs() < 1e-12);
//!
//! // The same throw when the hand opens 20 ms late and the air drags a tennis ball.
//! let effects = ballistic_fwd::parse_effects(r#"[{"release_delay": {"delay": 0.02}},
//!     {"drag": {"diameter": 0.067, "mass": 0.057, "drag_coefficient": 0.55}}]"#)?;
//! let real = ForwardModel::new(g.model().clone(), ForwardModelConfig { effects, ..Default::default() })?;
//! let q = real.predict(&cfg)?;
//! assert_eq!(q.release.planned_time, p.release.leave_time);
//! assert!((q.release.leave_time - p.release.leave_time - 0.02).abs() < 1e-12);
//! assert!(q.landing[0] != p.landing[0]);
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! None; serde (JSON) support is always on.
//!
//! # References
//! - `[Paper]` *Realizing Target-Directed Throwing With a Real Robot Using Machine Learning Techniques*
//!   (the paper this workspace implements; equation numbers are its), §2-4, Eq. (1)-(10).
//! - `[Brent1973]` R. P. Brent, *Algorithms for Minimization without Derivatives*, ch. 4
//!   (the root finder of the release search).
//! - `[Hartley2004]` R. Hartley, A. Zisserman, *Multiple View Geometry in Computer Vision*, 2nd
//!   ed., ch. 6 (the pinhole camera).
//! - `[Nathan2008]` A. M. Nathan, *The effect of spin on the flight of a baseball*, Am. J. Phys.
//!   76 (2008) 119-124 (drag and the Magnus force, lift linear in the spin parameter).

mod camera;
mod effects;
mod encoding;
mod error;
mod flight;
mod model;
mod model_config;
mod peak;
mod prediction;
mod root;
mod sensitivity;
mod throw;
mod tracking;

pub use camera::{Camera, Intrinsics};
pub use effects::{
    BallOffset, CameraBias, Drag, EFFECT_NAMES, Effect, EffectParameter, Effects, FingerSlip,
    JointOffset, ReleaseDelay, Servo, Stage, TrackingLag, VisionBias, parse_effects, read_effects,
};
pub use encoding::{
    Constraint, ConstraintKind, Encoding, EncodingConfig, Parameter, ParameterKind, PenaltyWeights,
    Violation,
};
pub use error::Error;
pub use flight::{Aerodynamics, drag_flight, vacuum_flight};
pub use model::{ForwardData, ForwardModel, PreparedThrow};
pub use model_config::{Differentiation, ForwardModelConfig, PeakSearch};
pub use prediction::{FlightState, HandTrace, Prediction, ReleaseState};
pub use sensitivity::Sensitivities;
pub use throw::{
    ActiveCurve, JointConfig, JointRole, ReleaseRule, ReleaseVelocity, ThrowConfiguration,
};
/// The crates whose types this one's API exposes (`bezier_traj::Error` in configurations,
/// `kinematics::Model` in the forward model), re-exported so that users name them at matching
/// versions: `ballistic_fwd::kinematics::Model`.
pub use {bezier_traj, kinematics};

#[cfg(test)]
mod tests;
