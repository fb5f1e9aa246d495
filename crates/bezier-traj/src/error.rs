//! The crate's error type.

/// Everything that can go wrong when building, evaluating or exporting a trajectory.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A control point, time, rate or factor is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A control time or position beyond [`crate::MAX_CONTROL_VALUE`] in size: no robot moves
    /// that far or that long, and the curve's polynomials would overflow.
    #[error("{what} {value:e} is beyond ±{limit:e} (s, rad or m)")]
    TooLarge {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// [`crate::MAX_CONTROL_VALUE`].
        limit: f64,
    },
    /// `p0 != p1` or `p4 != p5`: the curve would not start or end at rest (Eq. 3-4).
    #[error(
        "nonzero {end} velocity: control points p{a} = {pa} and p{b} = {pb} differ (Eq. 3-4 need them equal)"
    )]
    NonZeroEndVelocity {
        /// `"start"` or `"end"`.
        end: &'static str,
        /// Index of the first control point of the pair.
        a: usize,
        /// Index of the second control point of the pair.
        b: usize,
        /// Value of control point `a`.
        pa: f64,
        /// Value of control point `b`.
        pb: f64,
    },
    /// The time coordinate `t(u)` is not strictly increasing on `[0, 1]`, so time cannot be
    /// inverted to a unique curve parameter.
    #[error("time t(u) is not strictly increasing: dt/du = {slope} at u = {u}")]
    NonMonotoneTime {
        /// Curve parameter at which the slope is smallest.
        u: f64,
        /// `dt/du` there (≤ 0) \[s\].
        slope: f64,
    },
    /// A time-scaling factor that is not strictly positive.
    #[error("time scale must be > 0, got {0}")]
    InvalidTimeScale(f64),
    /// A control rate that is not strictly positive.
    #[error("control rate must be > 0 Hz, got {0}")]
    InvalidRate(f64),
    /// Sampling that would take more samples than [`crate::MAX_SAMPLES`] (a rate or a
    /// duration far beyond any robot's).
    #[error(
        "sampling would take {samples:e} samples, more than the limit of {limit}: lower the rate or the oversampling"
    )]
    TooManySamples {
        /// The samples asked for.
        samples: f64,
        /// [`crate::MAX_SAMPLES`].
        limit: usize,
    },
    /// A trajectory duration that is not strictly positive.
    #[error("trajectory duration must be > 0 s, got {0}")]
    InvalidDuration(f64),
    /// A joint's curve starts before time zero or ends after the trajectory's duration.
    #[error(
        "joint {joint}: curve spans [{start}, {end}] s, outside the trajectory's [0, {duration}] s"
    )]
    CurveOutsideDuration {
        /// Joint index.
        joint: usize,
        /// Curve start time \[s\].
        start: f64,
        /// Curve end time \[s\].
        end: f64,
        /// Trajectory duration \[s\].
        duration: f64,
    },
    /// A trajectory with no joints.
    #[error("a trajectory needs at least one joint")]
    NoJoints,
    /// A buffer or name list whose length does not match.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which buffer.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// Writing an export failed.
    #[error("writing the export failed")]
    Io(#[from] std::io::Error),
    /// Serialising JSON failed.
    #[error("JSON serialisation failed")]
    Json(#[from] serde_json::Error),
}

/// `value` finite and at most [`crate::MAX_CONTROL_VALUE`] in size.
pub(crate) fn check_control(what: &'static str, value: f64) -> Result<f64, Error> {
    check_finite(what, value)?;
    if value.abs() > crate::MAX_CONTROL_VALUE {
        return Err(Error::TooLarge {
            what,
            value,
            limit: crate::MAX_CONTROL_VALUE,
        });
    }
    Ok(value)
}

pub(crate) fn check_finite(what: &'static str, value: f64) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite { what, value })
    }
}
