//! The effect catalogue: what a real throw does that the paper's model leaves out, as plain
//! serde data with named SI parameters, and [`Effects`], a validated set of them with one flat
//! parameter vector for fitters.
//!
//! Each [`Effect`] belongs to one stage of the pipeline ([`Stage`]) and has a stable name
//! ([`Effect::name`]), the identifier a diagnosis reports. Any number of effects can be active at
//! once, at most one of each name and one tracking model (`tracking_lag` or `servo`).

use std::collections::BTreeMap;

use kinematics::Model;
use kinematics::nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::camera::Camera;
use crate::error::{Error, check_finite};
use crate::flight::Aerodynamics;

/// The stages of the forward model's pipeline (§3, Fig. 4), in the order a throw passes them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// How the joints follow the commanded trajectory.
    Tracking,
    /// The robot's geometry: joint angles → hand pose.
    Kinematics,
    /// How and when the ball leaves the hand.
    Release,
    /// The ball's flight to the bin height.
    Flight,
    /// How the landing point is measured (the camera of §7.2).
    Measuring,
}

impl Stage {
    /// The stage's name: `"tracking"`, `"kinematics"`, `"release"`, `"flight"`, `"measuring"`.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Tracking => "tracking",
            Stage::Kinematics => "kinematics",
            Stage::Release => "release",
            Stage::Flight => "flight",
            Stage::Measuring => "measuring",
        }
    }
}

/// `tracking_lag`: every joint follows its command through a first-order lag after a pure
/// delay, `τ ẏ(t) + y(t) = q_cmd(t − d)`, starting at rest.
///
/// The joints lag the command: the speed peak comes later and lower, and the ball, released at
/// the commanded peak, leaves slower.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingLag {
    /// Time constant `τ` of every joint not named in `joints` \[s\], in `[0, 0.5]`. 0: no lag.
    pub tau: f64,
    /// Per-joint time constants that replace `tau` for the named joints \[s\]. Default: none.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub joints: BTreeMap<String, f64>,
    /// Pure delay `d` of every joint's response \[s\], in `[0, 0.2]`. Default: 0.
    #[serde(default)]
    pub delay: f64,
}

/// `servo`: every joint is a PD-controlled second-order system with velocity feed-forward,
/// `ÿ = ω_n² (q_cmd − y) + 2 ζ ω_n (k_ff q̇_cmd − ẏ)`, starting at rest.
///
/// With `k_ff = 1` a ramp is followed without steady error; with `k_ff < 1` the joint lags by
/// `2ζ(1 − k_ff)/ω_n` seconds of motion; with `ζ < 1` it overshoots. The paper's exact tracking
/// is the limit `ω_n → ∞` (there is no finite "zero size").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// Natural frequency `ω_n` \[rad/s\], in `[1, 2000]`.
    pub omega_n: f64,
    /// Damping ratio `ζ` \[-\], in `[0.05, 5]`.
    pub zeta: f64,
    /// Velocity feed-forward gain `k_ff` \[-\], in `[0, 2]`. Default: 1.
    #[serde(default = "one")]
    pub feed_forward: f64,
}

fn one() -> f64 {
    1.0
}

/// `joint_offset`: the real joint angle is the encoder's plus an offset (a zero-position
/// calibration error), `q_real = q + δ`, for the named joints.
///
/// The controller tracks the encoder angles, so the commanded motion is unchanged; the hand is
/// where the real angles put it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointOffset {
    /// Offsets `δ` by joint name [rad or m], each in `[−0.3, 0.3]`.
    pub offsets: BTreeMap<String, f64>,
}

/// `release_delay`: the hand opens `delay` seconds after the planned release instant (early
/// when negative), e.g. because the hand's opening time differs from the one the open command
/// was timed with. The ball leaves from wherever the executed motion is then.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReleaseDelay {
    /// `Δt` of the real opening against the planned instant \[s\], in `[−0.3, 0.3]`
    /// (positive: late).
    pub delay: f64,
}

/// `ball_offset`: the ball's centre sits `offset` away from the assumed one (the tool frame's
/// origin), in tool coordinates. It leaves from the shifted point with that point's velocity
/// `v + ω × r`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallOffset {
    /// Offset `r` in the tool frame \[m\], each component in `[−0.1, 0.1]`.
    pub offset: [f64; 3],
}

/// `finger_slip`: the fingers add or take speed, deflect the ball and spin it.
///
/// The ball's velocity by the release rule, `v_b`, becomes `(1 + speed_change) · R(tilt) v_b`,
/// where `R(tilt)` rotates about the tool frame's axes by the rotation vector `tilt`; the ball's
/// spin is the hand's angular velocity plus `spin` (tool frame). Spin acts only through the
/// Magnus force of [`Drag`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerSlip {
    /// Relative change of the release speed \[-\], in `[−0.5, 0.5]`. Default: 0.
    #[serde(default)]
    pub speed_change: f64,
    /// Rotation vector of the release direction in the tool frame \[rad\], each in
    /// `[−0.5, 0.5]`. Default: 0.
    #[serde(default)]
    pub tilt: [f64; 3],
    /// Extra spin in the tool frame \[rad/s\], each in `[−300, 300]`. Default: 0.
    #[serde(default)]
    pub spin: [f64; 3],
}

/// `drag`: quadratic air drag and, optionally, the Magnus force of a spinning ball,
/// `m a = m g − ½ ρ C_d A |v| v + ½ ρ C_M A r (ω × v)`, integrated to the descending crossing
/// of the bin height.
///
/// `A = π d²/4`, `r = d/2`; `C_M` is the slope of the lift coefficient in the spin parameter
/// `r|ω|/|v|` (about 1 for a smooth ball at low spin). The spin `ω` is the hand's angular
/// velocity at release plus any [`FingerSlip`] spin. The fitted parameters are `C_d` and `C_M`;
/// the ball and the air are settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Ball diameter `d` \[m\], in `(0, 1]`.
    pub diameter: f64,
    /// Ball mass `m` \[kg\], in `(0, 10]`.
    pub mass: f64,
    /// Drag coefficient `C_d` \[-\], in `[0, 10]` (a smooth sphere: about 0.47; above 2 only
    /// as an effective coefficient of a ball lighter or larger than the one given).
    pub drag_coefficient: f64,
    /// Air density `ρ` \[kg/m³\], in `(0, 2]`. Default: 1.2 (sea level, 20 °C).
    #[serde(default = "air_density")]
    pub air_density: f64,
    /// Magnus coefficient `C_M` \[-\], in `[−2, 2]`. Default: 0 (no Magnus force).
    #[serde(default)]
    pub magnus_coefficient: f64,
}

fn air_density() -> f64 {
    1.2
}

/// `vision_bias`: the landing is reported where a miscalibrated vision system puts it.
///
/// Two parts, both optional: a miscalibrated camera (the landing is seen by the real camera,
/// whose pose differs from the calibrated one by `pose_error`, and reprojected onto the bin's
/// plane with the calibrated one), then a planar similarity of the ground-plane calibration about
/// the world origin, `m = (1 + scale_change) R(rotation) p + offset`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionBias {
    /// Offset of the reported landing \[m\], each in `[−0.5, 0.5]`. Default: 0.
    pub offset: [f64; 2],
    /// Rotation about the vertical through the world origin \[rad\], in `[−0.3, 0.3]`.
    /// Default: 0.
    pub rotation: f64,
    /// Relative scale error about the world origin \[-\], in `[−0.3, 0.3]`. Default: 0.
    pub scale_change: f64,
    /// A miscalibrated camera. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraBias>,
}

/// The camera part of [`VisionBias`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraBias {
    /// The camera as calibrated.
    pub calibrated: Camera,
    /// The real camera's pose in the calibrated camera's frame: `[x, y, z]` \[m\] each in
    /// `[−0.2, 0.2]` and `[roll, pitch, yaw]` \[rad\] each in `[−0.2, 0.2]`
    /// (`world_from_real = world_from_calibrated · calibrated_from_real`).
    pub pose_error: [f64; 6],
}

/// One unmodelled effect of a real throw, a variant per catalogue entry; in JSON
/// `{"<name>": {<parameters>}}`, e.g. `{"release_delay": {"delay": 0.012}}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Effect {
    /// Tracking stage: first-order lag and pure delay.
    TrackingLag(TrackingLag),
    /// Tracking stage: second-order PD servo with velocity feed-forward.
    Servo(Servo),
    /// Kinematics stage: joint zero offsets.
    JointOffset(JointOffset),
    /// Release stage: the hand opens late or early.
    ReleaseDelay(ReleaseDelay),
    /// Release stage: the ball's centre is not where it was assumed.
    BallOffset(BallOffset),
    /// Release stage: the fingers change the ball's speed, direction and spin.
    FingerSlip(FingerSlip),
    /// Flight stage: air drag and the Magnus force.
    Drag(Drag),
    /// Measuring stage: a miscalibrated vision system.
    VisionBias(VisionBias),
}

/// Every catalogue effect's stable name, in pipeline order.
pub const EFFECT_NAMES: [&str; 8] = [
    "tracking_lag",
    "servo",
    "joint_offset",
    "release_delay",
    "ball_offset",
    "finger_slip",
    "drag",
    "vision_bias",
];

impl Effect {
    /// The stable identifier: `tracking_lag`, `servo`, `joint_offset`, `release_delay`,
    /// `ball_offset`, `finger_slip`, `drag`, `vision_bias`.
    pub fn name(&self) -> &'static str {
        match self {
            Effect::TrackingLag(_) => "tracking_lag",
            Effect::Servo(_) => "servo",
            Effect::JointOffset(_) => "joint_offset",
            Effect::ReleaseDelay(_) => "release_delay",
            Effect::BallOffset(_) => "ball_offset",
            Effect::FingerSlip(_) => "finger_slip",
            Effect::Drag(_) => "drag",
            Effect::VisionBias(_) => "vision_bias",
        }
    }

    /// The stage it belongs to.
    pub fn stage(&self) -> Stage {
        match self {
            Effect::TrackingLag(_) | Effect::Servo(_) => Stage::Tracking,
            Effect::JointOffset(_) => Stage::Kinematics,
            Effect::ReleaseDelay(_) | Effect::BallOffset(_) | Effect::FingerSlip(_) => {
                Stage::Release
            }
            Effect::Drag(_) => Stage::Flight,
            Effect::VisionBias(_) => Stage::Measuring,
        }
    }

    /// A plausible instance for a human-scale robot, for examples and tests; `joints` names the
    /// joints that per-joint effects (`joint_offset`) apply to. `None` for an unknown name.
    pub fn typical(name: &str, joints: &[&str]) -> Option<Effect> {
        Some(match name {
            "tracking_lag" => Effect::TrackingLag(TrackingLag {
                tau: 0.03,
                joints: BTreeMap::new(),
                delay: 0.0,
            }),
            "servo" => Effect::Servo(Servo {
                omega_n: 40.0,
                zeta: 0.7,
                feed_forward: 0.8,
            }),
            "joint_offset" => Effect::JointOffset(JointOffset {
                offsets: joints
                    .iter()
                    .enumerate()
                    .map(|(i, j)| (j.to_string(), if i % 2 == 0 { 0.03 } else { -0.02 }))
                    .collect(),
            }),
            "release_delay" => Effect::ReleaseDelay(ReleaseDelay { delay: 0.02 }),
            "ball_offset" => Effect::BallOffset(BallOffset {
                offset: [0.0, 0.0, 0.03],
            }),
            "finger_slip" => Effect::FingerSlip(FingerSlip {
                speed_change: -0.06,
                tilt: [0.0, 0.05, 0.0],
                spin: [0.0; 3],
            }),
            "drag" => Effect::Drag(Drag {
                diameter: 0.067,
                mass: 0.057,
                drag_coefficient: 0.55,
                air_density: 1.2,
                magnus_coefficient: 0.0,
            }),
            "vision_bias" => Effect::VisionBias(VisionBias {
                offset: [0.05, -0.03],
                rotation: 0.02,
                scale_change: 0.03,
                camera: None,
            }),
            _ => return None,
        })
    }

    /// Calls `f` for every fittable parameter, in a fixed order, with its description, the joint
    /// it belongs to (per-joint parameters) and the value to read or write.
    fn visit(&mut self, f: &mut dyn FnMut(&Spec, Option<&str>, &mut f64)) {
        match self {
            Effect::TrackingLag(e) => {
                f(&TAU, None, &mut e.tau);
                for (joint, tau) in &mut e.joints {
                    f(&TAU, Some(joint), tau);
                }
                f(&LAG_DELAY, None, &mut e.delay);
            }
            Effect::Servo(e) => {
                f(&OMEGA_N, None, &mut e.omega_n);
                f(&ZETA, None, &mut e.zeta);
                f(&FEED_FORWARD, None, &mut e.feed_forward);
            }
            Effect::JointOffset(e) => {
                for (joint, offset) in &mut e.offsets {
                    f(&OFFSET, Some(joint), offset);
                }
            }
            Effect::ReleaseDelay(e) => f(&RELEASE_DELAY, None, &mut e.delay),
            Effect::BallOffset(e) => {
                for (spec, v) in BALL.iter().zip(&mut e.offset) {
                    f(spec, None, v);
                }
            }
            Effect::FingerSlip(e) => {
                f(&SPEED_CHANGE, None, &mut e.speed_change);
                for (spec, v) in TILT.iter().zip(&mut e.tilt) {
                    f(spec, None, v);
                }
                for (spec, v) in SPIN.iter().zip(&mut e.spin) {
                    f(spec, None, v);
                }
            }
            Effect::Drag(e) => {
                f(&DRAG_COEFFICIENT, None, &mut e.drag_coefficient);
                f(&MAGNUS_COEFFICIENT, None, &mut e.magnus_coefficient);
            }
            Effect::VisionBias(e) => {
                f(&VISION_OFFSET[0], None, &mut e.offset[0]);
                f(&VISION_OFFSET[1], None, &mut e.offset[1]);
                f(&VISION_ROTATION, None, &mut e.rotation);
                f(&VISION_SCALE, None, &mut e.scale_change);
                if let Some(c) = &mut e.camera {
                    for (spec, v) in CAMERA_POSE.iter().zip(&mut c.pose_error) {
                        f(spec, None, v);
                    }
                }
            }
        }
    }

    /// Checks the settings that are not fitted parameters (the ball and air of `drag`, the
    /// calibrated camera).
    fn check_settings(&self) -> Result<(), Error> {
        match self {
            Effect::Drag(d) => {
                check_range("drag.diameter", d.diameter, (1e-4, 1.0))?;
                check_range("drag.mass", d.mass, (1e-4, 10.0))?;
                check_range("drag.air_density", d.air_density, (1e-4, 2.0))
            }
            Effect::VisionBias(VisionBias {
                camera: Some(c), ..
            }) => c.calibrated.validate(),
            _ => Ok(()),
        }
    }
}

/// One entry of an effect set's flat parameter vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EffectParameter {
    /// The effect's stable name, e.g. `"tracking_lag"`.
    pub effect: String,
    /// The stage the effect belongs to.
    pub stage: Stage,
    /// `"<effect>.<parameter>"`, with the joint in brackets for per-joint parameters:
    /// `"tracking_lag.tau"`, `"tracking_lag.tau[r_elbow]"`, `"joint_offset.offset[r_elbow]"`.
    pub name: String,
    /// SI unit, e.g. `"s"`, `"rad"`, `"m"`, `"-"`.
    pub unit: String,
    /// Smallest valid value.
    pub lower: f64,
    /// Largest valid value.
    pub upper: f64,
    /// A plausible size on a human-scale robot (a step or prior scale for fitters).
    pub typical: f64,
    /// The value at which the parameter has no effect (`None`: the paper's model is a limit,
    /// as for `servo.omega_n → ∞`).
    pub neutral: Option<f64>,
}

/// The description of one parameter kind.
#[derive(Debug)]
struct Spec {
    key: &'static str,
    unit: &'static str,
    lower: f64,
    upper: f64,
    typical: f64,
    neutral: Option<f64>,
}

const fn spec(key: &'static str, unit: &'static str, range: (f64, f64), typical: f64) -> Spec {
    Spec {
        key,
        unit,
        lower: range.0,
        upper: range.1,
        typical,
        neutral: Some(0.0),
    }
}

const TAU: Spec = spec("tau", "s", (0.0, 0.5), 0.02);
const LAG_DELAY: Spec = spec("delay", "s", (0.0, 0.2), 0.005);
const OMEGA_N: Spec = Spec {
    neutral: None,
    ..spec("omega_n", "rad/s", (1.0, 2000.0), 40.0)
};
const ZETA: Spec = Spec {
    neutral: None,
    ..spec("zeta", "-", (0.05, 5.0), 0.7)
};
const FEED_FORWARD: Spec = Spec {
    neutral: Some(1.0),
    ..spec("feed_forward", "-", (0.0, 2.0), 0.2)
};
const OFFSET: Spec = spec("offset", "rad", (-0.3, 0.3), 0.01);
const RELEASE_DELAY: Spec = spec("delay", "s", (-0.3, 0.3), 0.01);
const BALL: [Spec; 3] = [
    spec("x", "m", (-0.1, 0.1), 0.01),
    spec("y", "m", (-0.1, 0.1), 0.01),
    spec("z", "m", (-0.1, 0.1), 0.01),
];
const SPEED_CHANGE: Spec = spec("speed_change", "-", (-0.5, 0.5), 0.03);
const TILT: [Spec; 3] = [
    spec("tilt_x", "rad", (-0.5, 0.5), 0.03),
    spec("tilt_y", "rad", (-0.5, 0.5), 0.03),
    spec("tilt_z", "rad", (-0.5, 0.5), 0.03),
];
const SPIN: [Spec; 3] = [
    spec("spin_x", "rad/s", (-300.0, 300.0), 10.0),
    spec("spin_y", "rad/s", (-300.0, 300.0), 10.0),
    spec("spin_z", "rad/s", (-300.0, 300.0), 10.0),
];
/// Up to 10: only `ρ C_d A / 2m` moves a flight, so a coefficient fitted with the wrong ball (a
/// foam ball's drag with a tennis ball's mass and size) is an effective one, beyond a real
/// sphere's ~0.5 (a 20 g ball with C_d 1 flies as a 57 g tennis ball with C_d 3.1).
const DRAG_COEFFICIENT: Spec = spec("drag_coefficient", "-", (0.0, 10.0), 0.5);
const MAGNUS_COEFFICIENT: Spec = spec("magnus_coefficient", "-", (-2.0, 2.0), 1.0);
const VISION_OFFSET: [Spec; 2] = [
    spec("offset_x", "m", (-0.5, 0.5), 0.02),
    spec("offset_y", "m", (-0.5, 0.5), 0.02),
];
const VISION_ROTATION: Spec = spec("rotation", "rad", (-0.3, 0.3), 0.01);
const VISION_SCALE: Spec = spec("scale_change", "-", (-0.3, 0.3), 0.02);
const CAMERA_POSE: [Spec; 6] = [
    spec("camera_x", "m", (-0.2, 0.2), 0.005),
    spec("camera_y", "m", (-0.2, 0.2), 0.005),
    spec("camera_z", "m", (-0.2, 0.2), 0.005),
    spec("camera_roll", "rad", (-0.2, 0.2), 0.005),
    spec("camera_pitch", "rad", (-0.2, 0.2), 0.005),
    spec("camera_yaw", "rad", (-0.2, 0.2), 0.005),
];

fn check_range(name: &str, value: f64, (lower, upper): (f64, f64)) -> Result<(), Error> {
    if value.is_finite() && value >= lower && value <= upper {
        Ok(())
    } else {
        Err(Error::EffectParameter {
            name: name.to_string(),
            value,
            lower,
            upper,
        })
    }
}

/// How the joints respond to their commands (the tracking stage), resolved for evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Response {
    /// Exactly, possibly delayed: `y(t) = q_cmd(t − delay)` for joints with `τ = 0`.
    Exact,
    /// First-order lag after a pure delay; the time constants are per joint.
    Lag {
        /// Pure delay \[s\].
        delay: f64,
    },
    /// Second-order servo.
    Servo {
        /// `ω_n` \[rad/s\].
        omega: f64,
        /// `ζ`.
        zeta: f64,
        /// `k_ff`.
        feed_forward: f64,
    },
}

/// A validated set of effects for one robot chain, with its flat parameter vector.
///
/// Built once ([`Effects::new`]: joint names resolved against the chain, every value checked);
/// [`Effects::set_values`] then moves the parameters in place without allocating, so a fitter can
/// evaluate thousands of candidate parameter vectors.
#[derive(Clone, Debug, PartialEq)]
pub struct Effects {
    list: Vec<Effect>,
    parameters: Vec<EffectParameter>,
    /// The current values, in `parameters` order.
    values: Vec<f64>,
    /// Chain-order joint index of every per-joint parameter, in visiting order (`usize::MAX` for
    /// shared parameters).
    joint_of: Vec<usize>,
    dof: usize,
    resolved: Resolved,
}

/// The effects as the pipeline evaluates them.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Resolved {
    pub(crate) response: Response,
    /// Lag time constant per chain joint \[s\].
    pub(crate) tau: Vec<f64>,
    /// Zero offset per chain joint.
    pub(crate) offsets: Vec<f64>,
    pub(crate) any_offset: bool,
    pub(crate) release_delay: f64,
    /// Ball centre in the tool frame \[m\].
    pub(crate) ball_offset: Vector3<f64>,
    /// Speed factor, tilt rotation (tool frame) and extra spin (tool frame); `None`: no slip.
    pub(crate) slip: Option<(f64, Matrix3<f64>, Vector3<f64>)>,
    /// Drag and Magnus coefficients per unit mass (still air); `None`: vacuum.
    pub(crate) drag: Option<Aerodynamics>,
    /// Planar part `(offset, rotation matrix entries (c, s) times the scale)`.
    pub(crate) planar: Option<([f64; 2], [f64; 2])>,
    /// Calibrated and real camera.
    pub(crate) camera: Option<(Camera, Camera)>,
}

impl Resolved {
    fn new(dof: usize) -> Resolved {
        Resolved {
            response: Response::Exact,
            tau: vec![0.0; dof],
            offsets: vec![0.0; dof],
            any_offset: false,
            release_delay: 0.0,
            ball_offset: Vector3::zeros(),
            slip: None,
            drag: None,
            planar: None,
            camera: None,
        }
    }

    /// See [`Effects::measure`].
    pub(crate) fn measure(&self, impact: [f64; 3], h: f64) -> Result<[f64; 2], Error> {
        let mut landing = [impact[0], impact[1]];
        if let Some((calibrated, real)) = &self.camera {
            let pixel = real.project(impact)?;
            let seen = calibrated.pixel_to_plane(pixel, h)?;
            landing = [seen[0], seen[1]];
        }
        if let Some((offset, [c, s])) = self.planar {
            landing = [
                c * landing[0] - s * landing[1] + offset[0],
                s * landing[0] + c * landing[1] + offset[1],
            ];
        }
        for v in landing {
            check_finite("landing", v)?;
        }
        Ok(landing)
    }

    /// True when the release state differs from the planned one (the executed motion, the
    /// hand's pose or the opening instant are changed).
    pub(crate) fn moves_release(&self) -> bool {
        self.response != Response::Exact
            || self.any_offset
            || self.release_delay != 0.0
            || self.ball_offset != Vector3::zeros()
    }
}

impl Effects {
    /// No effect: the paper's model.
    pub fn none(model: &Model) -> Effects {
        Effects {
            list: Vec::new(),
            parameters: Vec::new(),
            values: Vec::new(),
            joint_of: Vec::new(),
            dof: model.dof(),
            resolved: Resolved::new(model.dof()),
        }
    }

    /// Validates `list` against the chain `model`: joint names must be the chain's, every value
    /// within its documented range, each effect at most once, and at most one tracking model.
    pub fn new(model: &Model, list: Vec<Effect>) -> Result<Effects, Error> {
        let mut effects = Effects::none(model);
        let mut tracking: Option<&'static str> = None;
        for (i, e) in list.iter().enumerate() {
            if list[..i].iter().any(|o| o.name() == e.name()) {
                return Err(Error::DuplicateEffect { name: e.name() });
            }
            if e.stage() == Stage::Tracking {
                if let Some(first) = tracking {
                    return Err(Error::ConflictingEffects {
                        first,
                        second: e.name(),
                    });
                }
                tracking = Some(e.name());
            }
            e.check_settings()?;
        }
        effects.list = list;
        let (mut params, mut joint_of, mut values) = (Vec::new(), Vec::new(), Vec::new());
        let mut failure = None;
        for e in &mut effects.list {
            let (name, stage) = (e.name(), e.stage());
            e.visit(&mut |spec, joint, value| {
                let full = match joint {
                    Some(j) => format!("{name}.{}[{j}]", spec.key),
                    None => format!("{name}.{}", spec.key),
                };
                let index = match joint {
                    Some(j) => match model.joint_index(j) {
                        Some(k) => k,
                        None => {
                            failure.get_or_insert(Error::UnknownJoint {
                                effect: name,
                                joint: j.to_string(),
                            });
                            usize::MAX
                        }
                    },
                    None => usize::MAX,
                };
                if let Err(err) = check_range(&full, *value, (spec.lower, spec.upper)) {
                    failure.get_or_insert(err);
                }
                joint_of.push(index);
                values.push(*value);
                params.push(EffectParameter {
                    effect: name.to_string(),
                    stage,
                    name: full,
                    unit: spec.unit.to_string(),
                    lower: spec.lower,
                    upper: spec.upper,
                    typical: spec.typical,
                    neutral: spec.neutral,
                });
            });
        }
        if let Some(err) = failure {
            return Err(err);
        }
        effects.parameters = params;
        effects.values = values;
        effects.joint_of = joint_of;
        effects.resolve();
        Ok(effects)
    }

    /// The effects in their serde form, with the current parameter values.
    pub fn effects(&self) -> &[Effect] {
        &self.list
    }

    /// True when there is no effect (the paper's model).
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The flat parameter vector's entries: names, units, ranges, typical sizes.
    pub fn parameters(&self) -> &[EffectParameter] {
        &self.parameters
    }

    /// The chain's degrees of freedom this set was built for.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The current parameter values, in [`Self::parameters`] order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Sets every parameter from `values` (in [`Self::parameters`] order), each checked against
    /// its range; on error nothing changes. No allocation.
    pub fn set_values(&mut self, values: &[f64]) -> Result<(), Error> {
        if values.len() != self.parameters.len() {
            return Err(Error::DimensionMismatch {
                what: "effect parameters",
                expected: self.parameters.len(),
                got: values.len(),
            });
        }
        for (p, &v) in self.parameters.iter().zip(values) {
            check_range(&p.name, v, (p.lower, p.upper))?;
        }
        let mut k = 0;
        for e in &mut self.list {
            e.visit(&mut |_, _, v| {
                *v = values[k];
                k += 1;
            });
        }
        self.values.copy_from_slice(values);
        self.resolve();
        Ok(())
    }

    /// Sets the parameter at `index` (in [`Self::parameters`] order) to `value`, checked against
    /// its range; on error nothing changes. No allocation.
    pub fn set_value(&mut self, index: usize, value: f64) -> Result<(), Error> {
        let p = self.parameters.get(index).ok_or(Error::DimensionMismatch {
            what: "effect parameter index",
            expected: self.parameters.len(),
            got: index,
        })?;
        check_range(&p.name, value, (p.lower, p.upper))?;
        let mut k = 0;
        for e in &mut self.list {
            e.visit(&mut |_, _, v| {
                if k == index {
                    *v = value;
                }
                k += 1;
            });
        }
        self.values[index] = value;
        self.resolve();
        Ok(())
    }

    /// The current value of the parameter called `name`, if there is one.
    pub fn value(&self, name: &str) -> Option<f64> {
        let k = self.parameters.iter().position(|p| p.name == name)?;
        self.values.get(k).copied()
    }

    pub(crate) fn resolved(&self) -> &Resolved {
        &self.resolved
    }

    /// The flight stage's air (`None`: the paper's vacuum flight): `drag`'s coefficients per
    /// unit mass, in still air.
    pub fn aerodynamics(&self) -> Option<Aerodynamics> {
        self.resolved.drag
    }

    /// The measuring stage: where the vision system reports a ball that crosses the bin's plane
    /// `z = bin_height` at `impact` \[m\] (`vision_bias`; exactly `impact` without it). An error
    /// when the real camera cannot see the impact or the calibrated one cannot reproject it.
    pub fn measure(&self, impact: [f64; 3], bin_height: f64) -> Result<[f64; 2], Error> {
        self.resolved.measure(impact, bin_height)
    }

    /// Rebuilds the evaluation form from the list (no allocation).
    fn resolve(&mut self) {
        let r = &mut self.resolved;
        r.response = Response::Exact;
        r.tau.fill(0.0);
        r.offsets.fill(0.0);
        r.any_offset = false;
        r.release_delay = 0.0;
        r.ball_offset = Vector3::zeros();
        r.slip = None;
        r.drag = None;
        r.planar = None;
        r.camera = None;
        let mut k = 0;
        for e in &self.list {
            match e {
                Effect::TrackingLag(l) => {
                    r.tau.fill(l.tau);
                    for tau in l.joints.values() {
                        // The per-joint entries follow the shared τ in visiting order.
                        let joint = self.joint_of[k + 1];
                        r.tau[joint] = *tau;
                        k += 1;
                    }
                    k += 2;
                    if l.delay != 0.0 || r.tau.iter().any(|&t| t != 0.0) {
                        r.response = Response::Lag { delay: l.delay };
                    }
                }
                Effect::Servo(s) => {
                    r.response = Response::Servo {
                        omega: s.omega_n,
                        zeta: s.zeta,
                        feed_forward: s.feed_forward,
                    };
                    k += 3;
                }
                Effect::JointOffset(o) => {
                    for offset in o.offsets.values() {
                        r.offsets[self.joint_of[k]] += *offset;
                        r.any_offset |= *offset != 0.0;
                        k += 1;
                    }
                }
                Effect::ReleaseDelay(d) => {
                    r.release_delay = d.delay;
                    k += 1;
                }
                Effect::BallOffset(b) => {
                    r.ball_offset = Vector3::from(b.offset);
                    k += 3;
                }
                Effect::FingerSlip(s) => {
                    if s.speed_change != 0.0 || s.tilt != [0.0; 3] || s.spin != [0.0; 3] {
                        let tilt = Rotation3::from_scaled_axis(Vector3::from(s.tilt));
                        r.slip = Some((1.0 + s.speed_change, *tilt.matrix(), s.spin.into()));
                    }
                    k += 7;
                }
                Effect::Drag(d) => {
                    let area = std::f64::consts::PI * d.diameter * d.diameter / 4.0;
                    let per_mass = 0.5 * d.air_density * area / d.mass;
                    let k_d = per_mass * d.drag_coefficient;
                    let k_m = per_mass * d.magnus_coefficient * 0.5 * d.diameter;
                    if k_d != 0.0 || k_m != 0.0 {
                        r.drag = Some(Aerodynamics {
                            drag: k_d,
                            magnus: k_m,
                            wind: [0.0; 3],
                        });
                    }
                    k += 2;
                }
                Effect::VisionBias(v) => {
                    if v.offset != [0.0; 2] || v.rotation != 0.0 || v.scale_change != 0.0 {
                        let s = 1.0 + v.scale_change;
                        let (sin, cos) = v.rotation.sin_cos();
                        r.planar = Some((v.offset, [s * cos, s * sin]));
                    }
                    k += 4;
                    if let Some(c) = &v.camera {
                        if c.pose_error != [0.0; 6] {
                            let real = c.calibrated.with_pose_error(c.pose_error);
                            r.camera = Some((c.calibrated.clone(), real));
                        }
                        k += 6;
                    }
                }
            }
        }
        debug_assert_eq!(k, self.parameters.len());
    }
}

/// Parses a list of effects from JSON: `[{"release_delay": {"delay": 0.02}}, {"drag": {…}}]`
/// (the form of [`ForwardModelConfig::effects`](crate::ForwardModelConfig::effects)).
pub fn parse_effects(text: &str) -> Result<Vec<Effect>, Error> {
    serde_json::from_str(text).map_err(Error::EffectsJson)
}

/// Reads a list of effects from a JSON file (see [`parse_effects`]).
pub fn read_effects(path: impl AsRef<std::path::Path>) -> Result<Vec<Effect>, Error> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_effects(&text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain() -> Model {
        let urdf = r#"<robot name="two"><link name="base"/><link name="a"/><link name="b"/>
          <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
            <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="5" effort="1"/></joint>
          <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
            <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
            <limit lower="-3" upper="3" velocity="5" effort="1"/></joint></robot>"#;
        Model::from_urdf_str(urdf, "base", "b").unwrap()
    }

    fn every_effect() -> Vec<Effect> {
        EFFECT_NAMES
            .iter()
            .filter(|n| **n != "servo")
            .map(|n| Effect::typical(n, &["j2"]).unwrap())
            .collect()
    }

    #[test]
    fn names_stages_and_json_form_are_stable() {
        let e = Effect::typical("release_delay", &[]).unwrap();
        assert_eq!(
            serde_json::to_string(&e).unwrap(),
            r#"{"release_delay":{"delay":0.02}}"#
        );
        for name in EFFECT_NAMES {
            let e = Effect::typical(name, &["j1"]).unwrap();
            assert_eq!(e.name(), name);
            let back: Effect = serde_json::from_str(&serde_json::to_string(&e).unwrap()).unwrap();
            assert_eq!(back, e);
        }
        assert_eq!(
            Effect::typical("servo", &[]).unwrap().stage(),
            Stage::Tracking
        );
        assert_eq!(
            Effect::typical("vision_bias", &[]).unwrap().stage(),
            Stage::Measuring
        );
        assert!(Effect::typical("wind", &[]).is_none());
        // Unknown fields are refused.
        assert!(serde_json::from_str::<Effect>(r#"{"release_delay":{"dt":0.1}}"#).is_err());
    }

    #[test]
    fn the_flat_vector_round_trips_and_names_every_parameter() {
        let model = chain();
        let mut list = every_effect();
        if let Effect::TrackingLag(l) = &mut list[0] {
            l.joints.insert("j1".into(), 0.05);
        }
        let mut fx = Effects::new(&model, list).unwrap();
        let names: Vec<&str> = fx.parameters().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            &names[..4],
            &[
                "tracking_lag.tau",
                "tracking_lag.tau[j1]",
                "tracking_lag.delay",
                "joint_offset.offset[j2]"
            ]
        );
        assert!(names.contains(&"drag.drag_coefficient"));
        assert!(names.contains(&"vision_bias.scale_change"));
        assert_eq!(fx.resolved().tau, vec![0.05, 0.03]);
        assert_eq!(fx.resolved().offsets, vec![0.0, 0.03]);
        let mut v = fx.values().to_vec();
        for (x, p) in v.iter_mut().zip(fx.parameters()) {
            *x = 0.5 * (p.lower + p.upper) + 0.1 * p.typical;
        }
        fx.set_values(&v).unwrap();
        assert_eq!(fx.values(), v);
        assert_eq!(fx.value("release_delay.delay"), Some(0.001));
        // The serde form follows the values.
        let Effect::ReleaseDelay(d) = &fx.effects()[2] else {
            panic!("order")
        };
        assert_eq!(d.delay, 0.001);
    }

    #[test]
    fn bad_effect_sets_are_typed_errors() {
        let model = chain();
        let out = Effects::new(
            &model,
            vec![Effect::ReleaseDelay(ReleaseDelay { delay: 0.5 })],
        );
        assert!(
            matches!(out, Err(Error::EffectParameter { ref name, .. }) if name == "release_delay.delay")
        );
        let nan = Effects::new(
            &model,
            vec![Effect::ReleaseDelay(ReleaseDelay { delay: f64::NAN })],
        );
        assert!(matches!(nan, Err(Error::EffectParameter { .. })));
        let joint = Effects::new(
            &model,
            vec![Effect::typical("joint_offset", &["elbow"]).unwrap()],
        );
        assert!(
            matches!(joint, Err(Error::UnknownJoint { effect: "joint_offset", ref joint }) if joint == "elbow")
        );
        let twice = Effects::new(
            &model,
            vec![
                Effect::typical("drag", &[]).unwrap(),
                Effect::typical("drag", &[]).unwrap(),
            ],
        );
        assert!(matches!(
            twice,
            Err(Error::DuplicateEffect { name: "drag" })
        ));
        let both = Effects::new(
            &model,
            vec![
                Effect::typical("tracking_lag", &[]).unwrap(),
                Effect::typical("servo", &[]).unwrap(),
            ],
        );
        assert!(matches!(
            both,
            Err(Error::ConflictingEffects {
                first: "tracking_lag",
                second: "servo"
            })
        ));
        let Effect::Drag(mut d) = Effect::typical("drag", &[]).unwrap() else {
            panic!("drag")
        };
        d.mass = 0.0;
        assert!(matches!(
            Effects::new(&model, vec![Effect::Drag(d)]),
            Err(Error::EffectParameter { ref name, .. }) if name == "drag.mass"
        ));
        // set_values checks too, and leaves the set unchanged on error.
        let mut fx =
            Effects::new(&model, vec![Effect::typical("release_delay", &[]).unwrap()]).unwrap();
        assert!(fx.set_values(&[1.0]).is_err());
        assert!(fx.set_values(&[0.1, 0.2]).is_err());
        assert_eq!(fx.values(), &[0.02]);
    }

    #[test]
    fn zero_sizes_resolve_to_the_paper_model() {
        let model = chain();
        let mut fx = Effects::new(&model, every_effect()).unwrap();
        let zeros: Vec<f64> = fx
            .parameters()
            .iter()
            .map(|p| p.neutral.unwrap_or(p.typical))
            .collect();
        fx.set_values(&zeros).unwrap();
        let r = fx.resolved();
        assert_eq!(r.response, Response::Exact);
        assert!(!r.moves_release());
        assert!(r.slip.is_none() && r.drag.is_none() && r.planar.is_none() && r.camera.is_none());
    }
}
