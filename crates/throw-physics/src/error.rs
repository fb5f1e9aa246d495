//! The crate's error type.

/// Everything that can go wrong building the physics robot or throwing with it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF's chain could not be read.
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
    /// The throw configuration was refused by the forward model that decodes it.
    #[error(transparent)]
    Model(#[from] ballistic_fwd::Error),
    /// A link's `<inertial>` is not a physical one.
    #[error("link {link:?}: {reason}")]
    InvalidInertia {
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// The model's chain is not the URDF's (another file, or another chain's joints).
    #[error(
        "the chain {base:?} → {tip:?} of the model is not a chain of this URDF (give the URDF the model was built from)"
    )]
    ChainNotInUrdf {
        /// The model's base link.
        base: String,
        /// The model's tip link.
        tip: String,
    },
    /// The model's chain has no moving joint: nothing to throw with.
    #[error(
        "the chain {base:?} → {tip:?} has no moving joint: the physics robot has nothing to throw with"
    )]
    NoMovingJoint {
        /// The model's base link.
        base: String,
        /// The model's tip link.
        tip: String,
    },
    /// A setting that is not finite or outside its range.
    #[error("{what} = {value} is invalid: must be in [{low}, {high}]")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// A study case the crate does not know.
    #[error("unknown physics case {name:?} (the cases are: {known})")]
    UnknownCase {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// The testbed (exploration, campaigns) or the diagnosis refused.
    #[error(transparent)]
    Testbed(#[from] throw_testbed::Error),
    /// The diagnosis refused a log or a setting.
    #[error(transparent)]
    Diagnosis(#[from] sim2real::Error),
    /// The camera is not above the bin's plane.
    #[error(
        "the camera at height {camera_height} m must be at least 0.5 m above the bin's plane at {plane_height} m"
    )]
    CameraBelowPlane {
        /// The camera's height \[m\].
        camera_height: f64,
        /// The plane's height \[m\].
        plane_height: f64,
    },
    /// The throw went wrong physically: the simulation blew up, or the ball never came down
    /// through the bin's plane.
    #[error("the physics robot's throw failed: {reason}")]
    ThrowFailed {
        /// What happened.
        reason: String,
    },
}

/// `value` in `[low, high]` (and finite), else [`Error::InvalidSetting`].
pub(crate) fn check_range(
    what: &'static str,
    value: f64,
    (low, high): (f64, f64),
) -> Result<(), Error> {
    if value.is_finite() && value >= low && value <= high {
        Ok(())
    } else {
        Err(Error::InvalidSetting {
            what,
            value,
            low,
            high,
        })
    }
}
