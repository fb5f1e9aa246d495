//! Throw configurations (§2, §4): active joints' curve parameters, held joints' angles, and the
//! release rule; JSON load and save.

use std::path::Path;

use bezier_traj::{JointCurve, JointMotion, Trajectory};
use serde::{Deserialize, Serialize};

use crate::error::{Error, check_finite};

/// One active joint's degree-5 Bézier curve (Eq. 2) in the paper's parameters (§4).
///
/// The six control points are `(tᵢ·T, pᵢ)` with normalised times `t₀ = 0 < t₁ ≤ … ≤ t₅ = 1`,
/// the duration `T` (the paper's per-joint time-scaling factor, §4) and positions
/// `p₀ = p₁ = start`, `p₄ = p₅ = end` (zero velocity at both ends, Eq. 3-4). The free inner
/// coordinates are `t₁`, `(t₂, p₂)`, `(t₃, p₃)` and `t₄`. Every active joint starts moving at
/// `t = 0` and rests at `end` after `T`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActiveCurve {
    /// Start position `p₀ = p₁` [rad or m].
    pub start: f64,
    /// End position `p₄ = p₅` [rad or m].
    pub end: f64,
    /// Normalised time of `p₁`, in `(0, 1)`.
    pub t1: f64,
    /// Normalised time of `p₂`, in `(0, 1)`.
    pub t2: f64,
    /// Position of the inner control point `p₂` [rad or m].
    pub p2: f64,
    /// Normalised time of `p₃`, in `(0, 1)`.
    pub t3: f64,
    /// Position of the inner control point `p₃` [rad or m].
    pub p3: f64,
    /// Normalised time of `p₄`, in `(0, 1)`.
    pub t4: f64,
    /// Duration `T` of the joint's motion (its time-scaling factor) \[s\], > 0.
    pub duration: f64,
}

impl ActiveCurve {
    /// The joint curve: control times `[0, t₁, t₂, t₃, t₄, 1]` scaled by the duration,
    /// positions `[start, start, p₂, p₃, end, end]`.
    pub fn curve(&self) -> Result<JointCurve, bezier_traj::Error> {
        JointCurve::new(
            [0.0, self.t1, self.t2, self.t3, self.t4, 1.0],
            [self.start, self.start, self.p2, self.p3, self.end, self.end],
        )?
        .with_time_scale(self.duration)
    }

    /// The parameters in encoding order: start, end, t₁, t₂, p₂, t₃, p₃, t₄, duration.
    pub(crate) fn to_array(self) -> [f64; 9] {
        [
            self.start,
            self.end,
            self.t1,
            self.t2,
            self.p2,
            self.t3,
            self.p3,
            self.t4,
            self.duration,
        ]
    }

    /// Inverse of [`Self::to_array`].
    pub(crate) fn from_slice(x: &[f64]) -> ActiveCurve {
        ActiveCurve {
            start: x[0],
            end: x[1],
            t1: x[2],
            t2: x[3],
            p2: x[4],
            t3: x[5],
            p3: x[6],
            t4: x[7],
            duration: x[8],
        }
    }
}

/// What a joint does during the throw (§2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointRole {
    /// An active joint: moves along a Bézier curve.
    Active(ActiveCurve),
    /// An inactive joint held at an angle [rad or m] that the planner may change to aim (§2:
    /// "joints that keep their position during the throw but are still used for aiming").
    Aiming(f64),
    /// An inactive joint held at an angle [rad or m] that stays as it is.
    Fixed(f64),
}

impl JointRole {
    /// `"active"`, `"aiming"` or `"fixed"`.
    pub fn label(&self) -> &'static str {
        match self {
            JointRole::Active(_) => "active",
            JointRole::Aiming(_) => "aiming",
            JointRole::Fixed(_) => "fixed",
        }
    }

    /// The joint's motion: a curve, or a constant angle.
    pub fn motion(&self) -> Result<JointMotion, bezier_traj::Error> {
        Ok(match self {
            JointRole::Active(c) => JointMotion::Curve(c.curve()?),
            JointRole::Aiming(q) | JointRole::Fixed(q) => JointMotion::Constant(*q),
        })
    }
}

/// One joint of a throw configuration, by its URDF name.
///
/// In JSON: `{"name": "r_elbow", "active": {…}}`, `{"name": "torso_yaw", "aiming": 0.1}` or
/// `{"name": "r_wrist_roll", "fixed": 0.0}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "JointSpec", into = "JointSpec")]
pub struct JointConfig {
    /// The URDF joint name.
    pub name: String,
    /// What it does during the throw.
    pub role: JointRole,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointSpec {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    active: Option<ActiveCurve>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    aiming: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fixed: Option<f64>,
}

impl TryFrom<JointSpec> for JointConfig {
    type Error = Error;
    fn try_from(s: JointSpec) -> Result<Self, Error> {
        let found = usize::from(s.active.is_some())
            + usize::from(s.aiming.is_some())
            + usize::from(s.fixed.is_some());
        let role = match (s.active, s.aiming, s.fixed) {
            (Some(c), None, None) => JointRole::Active(c),
            (None, Some(q), None) => JointRole::Aiming(q),
            (None, None, Some(q)) => JointRole::Fixed(q),
            _ => {
                return Err(Error::JointRole {
                    joint: s.name,
                    found,
                });
            }
        };
        Ok(JointConfig { name: s.name, role })
    }
}

impl From<JointConfig> for JointSpec {
    fn from(j: JointConfig) -> Self {
        let mut s = JointSpec {
            name: j.name,
            active: None,
            aiming: None,
            fixed: None,
        };
        match j.role {
            JointRole::Active(c) => s.active = Some(c),
            JointRole::Aiming(q) => s.aiming = Some(q),
            JointRole::Fixed(q) => s.fixed = Some(q),
        }
        s
    }
}

/// Which velocity the ball takes at release (§3: "the velocity of the end-effector in direction
/// of hand aperture").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReleaseVelocity {
    /// The paper's reading, the default: the component of the hand's velocity along the
    /// aperture axis, `(v·a) a`, where `v = J(q) q'` is the velocity of the ball's centre
    /// carried by the hand and `a` the unit aperture axis. Sideways motion of the palm is taken
    /// to be lost to the fingers.
    #[default]
    AlongAperture,
    /// The other reading: the full hand velocity `v` at the same instant.
    HandVelocity,
}

/// When and how the ball leaves the hand.
///
/// The release instant is where the speed along the aperture axis `s(t) = v(t)·a(t)` peaks
/// (§3: "we look for the point in the end-effector trajectory that has the highest velocity
/// … the velocity along this vector is considered"); `velocity` says what the ball takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReleaseRule {
    /// The ball's velocity at release. Default: [`ReleaseVelocity::AlongAperture`].
    pub velocity: ReleaseVelocity,
}

/// A throw configuration `c` (§2, §4): what every joint of the throwing chain does, and the
/// release rule.
///
/// The joints are listed in chain order (base to hand), every chain joint exactly once. The
/// active joints' durations may differ; the throw lasts as long as the longest.
///
/// ```
/// use ballistic_fwd::{ActiveCurve, JointConfig, JointRole, ThrowConfiguration};
/// # fn main() -> Result<(), ballistic_fwd::Error> {
/// let swing = ActiveCurve {
///     start: 0.0, end: 1.5, t1: 0.2, t2: 0.4, p2: 0.3, t3: 0.6, p3: 1.2, t4: 0.8, duration: 0.6,
/// };
/// let cfg = ThrowConfiguration::new(vec![
///     JointConfig { name: "yaw".into(), role: JointRole::Aiming(0.1) },
///     JointConfig { name: "shoulder".into(), role: JointRole::Active(swing) },
/// ])?;
/// assert_eq!(cfg.duration(), 0.6);
/// let json = cfg.to_json()?;
/// assert_eq!(ThrowConfiguration::from_json(&json)?, cfg);
/// # Ok(())
/// # }
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ConfigSpec", into = "ConfigSpec")]
pub struct ThrowConfiguration {
    joints: Vec<JointConfig>,
    release: ReleaseRule,
    duration: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigSpec {
    joints: Vec<JointConfig>,
    #[serde(default)]
    release: ReleaseRule,
}

impl TryFrom<ConfigSpec> for ThrowConfiguration {
    type Error = Error;
    fn try_from(s: ConfigSpec) -> Result<Self, Error> {
        Ok(ThrowConfiguration::new(s.joints)?.with_release(s.release))
    }
}

impl From<ThrowConfiguration> for ConfigSpec {
    fn from(c: ThrowConfiguration) -> Self {
        ConfigSpec {
            joints: c.joints,
            release: c.release,
        }
    }
}

impl ThrowConfiguration {
    /// A configuration from its joints (chain order) with the default release rule.
    ///
    /// Checks that every number is finite, that there is an active joint, and that every active
    /// joint's curve can be built (its time coordinate `t(u)` strictly increases, its duration
    /// is positive). Joint limits are not checked here: they are the encoding's ranges and
    /// constraints (see [`crate::Encoding`]).
    pub fn new(joints: Vec<JointConfig>) -> Result<ThrowConfiguration, Error> {
        let mut duration = 0.0_f64;
        for j in &joints {
            match &j.role {
                JointRole::Active(c) => {
                    for v in c.to_array() {
                        check_finite("active joint parameter", v)?;
                    }
                    let curve = c.curve().map_err(|source| Error::Curve {
                        joint: j.name.clone(),
                        source,
                    })?;
                    duration = duration.max(curve.end_time());
                }
                JointRole::Aiming(q) | JointRole::Fixed(q) => {
                    check_finite("held joint angle", *q)?;
                }
            }
        }
        if duration == 0.0 {
            return Err(Error::NoActiveJoint);
        }
        Ok(ThrowConfiguration {
            joints,
            release: ReleaseRule::default(),
            duration,
        })
    }

    /// The same configuration with another release rule.
    pub fn with_release(mut self, release: ReleaseRule) -> ThrowConfiguration {
        self.release = release;
        self
    }

    /// Reads a configuration from a JSON file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<ThrowConfiguration, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        ThrowConfiguration::from_json(&text)
    }

    /// Parses a configuration from JSON text (validated as in [`Self::new`]).
    pub fn from_json(text: &str) -> Result<ThrowConfiguration, Error> {
        Ok(serde_json::from_str(text)?)
    }

    /// The configuration as pretty-printed JSON (reads back bit for bit).
    pub fn to_json(&self) -> Result<String, Error> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// The joints, in chain order.
    pub fn joints(&self) -> &[JointConfig] {
        &self.joints
    }

    /// The release rule.
    pub fn release(&self) -> &ReleaseRule {
        &self.release
    }

    /// How long the throw lasts: the longest active joint's duration \[s\].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The joint trajectory (active joints as curves, the others constant), with the joints'
    /// names, for sampling at a control rate and export (`bezier_traj::Samples::write_csv`).
    pub fn trajectory(&self) -> Result<Trajectory, Error> {
        let motions = self
            .joints
            .iter()
            .map(|j| j.role.motion())
            .collect::<Result<Vec<_>, _>>()?;
        let names = self.joints.iter().map(|j| j.name.clone()).collect();
        Ok(Trajectory::new(self.duration, motions)?.with_joint_names(names)?)
    }

    /// Checks that the joints are the chain's joints in chain order.
    pub fn check_chain(&self, model: &kinematics::Model) -> Result<(), Error> {
        check_names(model, self.joints.iter().map(|j| j.name.as_str()))
    }
}

/// Checks that `names` are the chain's joint names in chain order.
pub(crate) fn check_names<'a>(
    model: &kinematics::Model,
    names: impl ExactSizeIterator<Item = &'a str>,
) -> Result<(), Error> {
    check_order(model.joints().iter().map(|j| j.name()), names)
}

/// Checks that `got` lists the joint names `expected`, in order.
pub(crate) fn check_order<'a, 'b>(
    expected: impl ExactSizeIterator<Item = &'a str>,
    got: impl ExactSizeIterator<Item = &'b str>,
) -> Result<(), Error> {
    if got.len() != expected.len() {
        return Err(Error::JointCount {
            expected: expected.len(),
            got: got.len(),
        });
    }
    for (index, (e, g)) in expected.zip(got).enumerate() {
        if e != g {
            return Err(Error::JointMismatch {
                index,
                expected: e.to_string(),
                got: g.to_string(),
            });
        }
    }
    Ok(())
}
