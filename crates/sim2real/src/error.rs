//! The crate's error type.

/// Everything that can go wrong diagnosing a throw log, refitting effects, learning online or
/// drawing a diagnosis.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The forward model refused an input.
    #[error(transparent)]
    Model(#[from] ballistic_fwd::Error),
    /// Planning a throw failed.
    #[error(transparent)]
    Plan(#[from] throw_planner::PlanError),
    /// A throw log, correction or template library could not be read, written or trained.
    #[error(transparent)]
    Data(#[from] throw_planner::DataError),
    /// A diagnosis or learner setting that is not finite or outside its range.
    #[error("{what} = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// A list that must not be empty is (the candidates a diagnosis scores).
    #[error("{what}: none given")]
    Empty {
        /// Which list.
        what: &'static str,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A JSON document is not valid for its type.
    #[error("parsing JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A diagnosis was given too few throws.
    #[error(
        "a diagnosis needs at least {need} throws, the log has {got}: log more throws, spread over the operating range"
    )]
    TooFewThrows {
        /// Throws given.
        got: usize,
        /// Throws needed.
        need: usize,
    },
    /// A log entry's configuration does not fit the robot (or cannot be predicted).
    #[error("{log}, entry {entry}: {source}")]
    LogEntry {
        /// Which log.
        log: &'static str,
        /// The entry, 1-based (the line of a log without blank lines).
        entry: usize,
        /// Why.
        source: ballistic_fwd::Error,
    },
    /// A log entry whose measured landing is farther than [`crate::MAX_LANDING`] from the robot
    /// along an axis: no throw lands there.
    #[error(
        "{log}, entry {entry}: the measured landing ({:.3}, {:.3}) m is more than {} m from the robot: \
         no throw lands there — a landing in other units (mm?) or a vision glitch; fix or remove \
         the entry",
        landing[0], landing[1], crate::MAX_LANDING
    )]
    LandingOutOfRange {
        /// Which log.
        log: &'static str,
        /// The entry, 1-based (the line of a log without blank lines).
        entry: usize,
        /// Its measured landing \[m\].
        landing: [f64; 2],
    },
    /// A name that is not a catalogue effect.
    #[error("unknown effect {name:?} (the catalogue: {})", ballistic_fwd::EFFECT_NAMES.join(", "))]
    UnknownEffect {
        /// The name given.
        name: String,
    },
    /// A candidate effect named twice in a diagnosis's settings.
    #[error("candidates: {name:?} is given twice (each effect is fitted once, in every form)")]
    DuplicateCandidate {
        /// The name given twice.
        name: String,
    },
    /// Drawing a plot failed.
    #[error("plotting {what}: {reason}")]
    Plot {
        /// Which plot.
        what: &'static str,
        /// The backend's message.
        reason: String,
    },
}

pub(crate) fn check_range(
    what: &'static str,
    value: f64,
    (lower, upper): (f64, f64),
    reason: &'static str,
) -> Result<(), Error> {
    if value.is_finite() && value >= lower && value <= upper {
        Ok(())
    } else {
        Err(Error::InvalidSetting {
            what,
            value,
            reason,
        })
    }
}
