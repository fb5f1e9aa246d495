//! The crate's error type.

/// Everything that can go wrong building a virtual robot, throwing with it, running a campaign,
/// an experiment or a study.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The diagnosis or the online learner refused (a log, a setting).
    #[error(transparent)]
    Learning(#[from] sim2real::Error),
    /// The forward model (of the truth, or the user's) refused an input.
    #[error(transparent)]
    Model(#[from] ballistic_fwd::Error),
    /// Planning a throw failed.
    #[error(transparent)]
    Plan(#[from] throw_planner::PlanError),
    /// A throw log, correction or template library could not be read, written or trained.
    #[error(transparent)]
    Data(#[from] throw_planner::DataError),
    /// A preset name the testbed does not know.
    #[error("unknown preset {name:?} (the presets are: {known})")]
    UnknownPreset {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A robot of another crate (a [`crate::Robot`] such as the physics robot) failed to throw.
    #[error("the robot failed to throw: {0}")]
    Robot(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// A noise or hidden-effect setting that is not finite or outside its range.
    #[error("{what} = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// Exploration ([`crate::explore`]) found fewer feasible throws landing where the planner
    /// takes targets than asked for.
    #[error(
        "only {found} of the {wanted} exploration throws asked for were found in {draws} random \
         draws around {around}: the others broke a joint limit, went into a keep-out plane or \
         landed outside the {area}. Ask for fewer throws{hint}"
    )]
    TooFewExplorationThrows {
        /// Throws found.
        found: usize,
        /// Throws asked for.
        wanted: usize,
        /// Draws made.
        draws: usize,
        /// What the draws were made around (`"the source"`, `"the source and its 19 templates"`).
        around: String,
        /// `"reachable region"` or `"operating range"`.
        area: &'static str,
        /// What else to try, starting with `", "` (may be empty).
        hint: &'static str,
    },
    /// A campaign or experiment without targets.
    #[error("{what}: no targets given")]
    NoTargets {
        /// Which list.
        what: &'static str,
    },
    /// A preset needs joints the robot's source configuration does not have.
    #[error("preset {preset:?}: {reason}")]
    PresetDoesNotFit {
        /// The preset.
        preset: String,
        /// Why.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A truth file or string is not valid JSON for its type.
    #[error("parsing a virtual robot's truth: {0}")]
    Json(#[from] serde_json::Error),
    /// Drawing a plot failed.
    #[error("plotting {what}: {reason}")]
    Plot {
        /// Which plot.
        what: &'static str,
        /// The backend's message.
        reason: String,
    },
}

/// The most throws, targets, repeats or samples any testbed setting may ask for (each is a
/// planned or simulated throw: ~20 ms to plan, ~20 µs to throw).
pub const MAX_COUNT: usize = 100_000;

/// Refuses a count above [`MAX_COUNT`].
pub(crate) fn check_count(what: &'static str, count: usize) -> Result<(), Error> {
    if count <= MAX_COUNT {
        return Ok(());
    }
    Err(Error::InvalidSetting {
        what,
        value: count as f64,
        reason: "at most 100 000 (MAX_COUNT)",
    })
}

pub(crate) fn check_range(
    what: &'static str,
    value: f64,
    (lower, upper): (f64, f64),
    reason: &'static str,
) -> Result<(), Error> {
    if value.is_finite() && (lower..=upper).contains(&value) {
        return Ok(());
    }
    Err(Error::InvalidSetting {
        what,
        value,
        reason,
    })
}
