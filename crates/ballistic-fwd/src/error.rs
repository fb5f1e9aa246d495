//! The crate's error type.

use crate::prediction::ReleaseState;

/// Everything that can go wrong when building a configuration or forward model, or predicting a
/// throw.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The robot model refused an input (e.g. a joint vector of the wrong length).
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
    /// A joint curve could not be built (e.g. its time coordinates do not increase).
    #[error("joint {joint:?}: {source}")]
    Curve {
        /// The joint's name.
        joint: String,
        /// Why the curve was refused.
        source: bezier_traj::Error,
    },
    /// Building or exporting a trajectory failed.
    #[error(transparent)]
    Trajectory(#[from] bezier_traj::Error),
    /// A number that must be finite is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A setting outside its valid range.
    #[error("{what} = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// A configuration that does not list the robot's chain joints in chain order.
    #[error(
        "configuration joint {index} is {got:?}, but the chain's joint {index} is {expected:?}"
    )]
    JointMismatch {
        /// Position in the chain.
        index: usize,
        /// The chain's joint name there.
        expected: String,
        /// The configuration's joint name there.
        got: String,
    },
    /// A configuration with a different number of joints than the chain.
    #[error("configuration has {got} joints, the chain has {expected}")]
    JointCount {
        /// The chain's joint count.
        expected: usize,
        /// The configuration's joint count.
        got: usize,
    },
    /// A joint entry in a configuration file that is not exactly one of `active`, `aiming`,
    /// `fixed`.
    #[error(
        "joint {joint:?}: give exactly one of \"active\", \"aiming\" or \"fixed\" ({found} given)"
    )]
    JointRole {
        /// The joint's name.
        joint: String,
        /// How many roles were given.
        found: usize,
    },
    /// A configuration without active joints: nothing would move.
    #[error("a throw configuration needs at least one active joint")]
    NoActiveJoint,
    /// A configuration whose joint roles differ from the ones an encoding was built for.
    #[error("joint {joint:?} is {got} in this configuration but {expected} in the encoding")]
    RoleMismatch {
        /// The joint's name.
        joint: String,
        /// Its role in the encoding.
        expected: &'static str,
        /// Its role in the configuration.
        got: &'static str,
    },
    /// A buffer or vector of the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which buffer.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// The hand never moves forward along its aperture axis, so there is no release instant.
    #[error(
        "the hand never moves along its aperture axis (peak speed {peak_speed} m/s): no release"
    )]
    NoRelease {
        /// The largest speed along the aperture axis found \[m/s\] (≤ 0).
        peak_speed: f64,
    },
    /// The released ball never comes down through the bin height `h` (Eq. 6 has no
    /// descending root ahead in time).
    #[error("the ball never comes down through z = {bin_height} m (highest point {apex_height} m)")]
    NoLanding {
        /// The release state, for diagnosis.
        release: Box<ReleaseState>,
        /// The highest point of the flight \[m\].
        apex_height: f64,
        /// The bin height \[m\].
        bin_height: f64,
    },
    /// An effect parameter (or setting) that is not finite or outside its documented range.
    #[error("effect parameter {name} = {value} is outside [{lower}, {upper}]")]
    EffectParameter {
        /// `"<effect>.<parameter>"`.
        name: String,
        /// The offending value.
        value: f64,
        /// Smallest valid value.
        lower: f64,
        /// Largest valid value.
        upper: f64,
    },
    /// An effect names a joint that the chain does not have.
    #[error("effect {effect}: the chain has no joint {joint:?}")]
    UnknownJoint {
        /// The effect's name.
        effect: &'static str,
        /// The joint name given.
        joint: String,
    },
    /// The same effect given twice.
    #[error("effect {name} is given twice")]
    DuplicateEffect {
        /// The effect's name.
        name: &'static str,
    },
    /// Two effects that model the same thing in different ways (two tracking models).
    #[error("effects {first} and {second} both model the tracking stage: give one")]
    ConflictingEffects {
        /// The first one given.
        first: &'static str,
        /// The second one.
        second: &'static str,
    },
    /// A camera that cannot be built.
    #[error("invalid camera: {reason}")]
    InvalidCamera {
        /// What is wrong.
        reason: &'static str,
    },
    /// A point on or behind the camera's image plane has no pixel.
    #[error("the point is not in front of the camera (depth {depth} m)")]
    BehindCamera {
        /// Its depth along the optical axis \[m\].
        depth: f64,
    },
    /// A viewing ray that does not meet the plane in front of the camera.
    #[error("the camera does not see the plane z = {height} m along this ray")]
    PlaneNotVisible {
        /// The plane's height \[m\].
        height: f64,
    },
    /// An effects file or string is not valid JSON for a list of effects.
    #[error("parsing effects: {0}")]
    EffectsJson(serde_json::Error),
    /// A forward model's settings are not valid JSON for them
    /// ([`crate::ForwardModelConfig::from_json`]).
    #[error("parsing a forward model configuration: {0}")]
    ModelConfigJson(serde_json::Error),
    /// Reading a configuration file failed.
    #[error("reading {path}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A configuration file or string is not valid JSON for its type.
    #[error("parsing a throw configuration: {0}")]
    Json(#[from] serde_json::Error),
}

impl Error {
    /// Whether the error is about the throw itself rather than about an input or a setting: a
    /// throw the model cannot follow to the bin height (the hand never moves forward, the ball
    /// never comes down, a curve that cannot be built, numbers that overflow, a landing the
    /// camera cannot see). A planner scores such a candidate as a failed throw and searches on;
    /// every other error is the caller's to fix and stops it.
    ///
    /// The match below is exhaustive on purpose: a new variant must be classified here.
    pub fn is_failed_throw(&self) -> bool {
        match self {
            Error::Curve { .. }
            | Error::Trajectory(_)
            | Error::NonFinite { .. }
            | Error::NoRelease { .. }
            | Error::NoLanding { .. }
            | Error::BehindCamera { .. }
            | Error::PlaneNotVisible { .. } => true,
            Error::Kinematics(_)
            | Error::InvalidSetting { .. }
            | Error::JointMismatch { .. }
            | Error::JointCount { .. }
            | Error::JointRole { .. }
            | Error::NoActiveJoint
            | Error::RoleMismatch { .. }
            | Error::DimensionMismatch { .. }
            | Error::EffectParameter { .. }
            | Error::UnknownJoint { .. }
            | Error::DuplicateEffect { .. }
            | Error::ConflictingEffects { .. }
            | Error::InvalidCamera { .. }
            | Error::EffectsJson(_)
            | Error::ModelConfigJson(_)
            | Error::Io { .. }
            | Error::Json(_) => false,
        }
    }
}

pub(crate) fn check_finite(what: &'static str, value: f64) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite { what, value })
    }
}
