//! The throwing paper's forward model `g(c)` (§3-4): from a throw configuration to where the ball
//! crosses the bin's height.
//!
//! A [`ThrowConfiguration`] says what every joint of the throwing chain does: active joints
//! follow degree-5 Bézier curves with zero end velocity (Eq. 1-4, via `bezier-traj`), inactive
//! joints are held (aiming joints may be changed by a planner, fixed ones may not). The
//! [`ForwardModel`] runs the configuration through a pipeline of stages, each with the paper's
//! model as the default and room for the effects a sim-to-real diagnosis adds:
//!
//! 1. **tracking** ([`Tracking`]): the joints follow the command (default: exactly);
//! 2. **kinematics**: the URDF chain (`kinematics`) with the tool frame at the ball's centre
//!    gives the hand's position, velocity `J(q) q'` and aperture axis;
//! 3. **release** ([`Release`], [`ReleaseRule`]): the ball leaves where the hand's speed along
//!    its aperture axis peaks ([`PeakSearch`]: exact by default, the paper's sampling as an
//!    option), with the velocity along that axis;
//! 4. **flight** ([`Flight`]): vacuum projectile to the descending crossing of `z = h`
//!    (Eq. 5-7);
//! 5. **measuring** ([`Measuring`]): the landing point as reported (default: exactly).
//!
//! A [`Prediction`] carries every stage's output. [`Encoding`] maps configurations to the flat
//! vector an optimiser searches, with valid ranges from the robot's limits, the constraint set
//! of §4 and the penalty of Eq. 10.
//!
//! It does not plan (that is `throw-planner`), simulate dynamics, or model drag, spin or the
//! hand's fingers (the paper's model has none of them; later stages may).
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
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! None; serde (JSON) support is always on.
//!
//! # References
//! - `[Paper]` the throwing paper this workspace implements (`PAPER.md`), §2-4, Eq. (1)-(10).
//! - `[Brent1973]` R. P. Brent, *Algorithms for Minimization without Derivatives*, ch. 4
//!   (the root finder of the release search).

mod config;
mod encoding;
mod error;
mod model;
mod prediction;
mod search;
mod stages;

pub use config::{
    ActiveCurve, JointConfig, JointRole, ReleaseRule, ReleaseVelocity, ThrowConfiguration,
};
pub use encoding::{
    Constraint, ConstraintKind, Encoding, EncodingConfig, Parameter, ParameterKind, PenaltyWeights,
    Violation,
};
pub use error::Error;
pub use model::{Differentiation, ForwardData, ForwardModel, ForwardModelConfig, PeakSearch};
pub use prediction::{FlightState, HandTrace, Prediction, ReleaseState};
pub use stages::{Flight, Measuring, Release, Tracking, vacuum_flight};

#[cfg(test)]
mod tests;
