//! Errors of planning ([`PlanError`]) and of reading, training and storing data ([`DataError`]).

use thiserror::Error;

use crate::plan::ThrowPlan;

/// Why a plan could not be made.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The target has a NaN or infinite coordinate.
    #[error("target ({x}, {y}) is not finite")]
    NonFiniteTarget {
        /// Forward coordinate \[m\].
        x: f64,
        /// Lateral coordinate \[m\].
        y: f64,
    },
    /// The target is not in front of the robot (`x ≤ 0`).
    #[error("target ({x:.3}, {y:.3}) m is behind the robot (x must be > 0)")]
    BehindRobot {
        /// Forward coordinate \[m\].
        x: f64,
        /// Lateral coordinate \[m\].
        y: f64,
    },
    /// The target is in front of the robot but outside the configured operating range.
    #[error(
        "target ({x:.3}, {y:.3}) m is outside the operating range x ∈ [{x_min}, {x_max}], y ∈ [{y_min}, {y_max}] m"
    )]
    OutOfRange {
        /// Forward coordinate \[m\].
        x: f64,
        /// Lateral coordinate \[m\].
        y: f64,
        /// Range bounds \[m\].
        x_min: f64,
        /// Range bounds \[m\].
        x_max: f64,
        /// Range bounds \[m\].
        y_min: f64,
        /// Range bounds \[m\].
        y_max: f64,
    },
    /// No feasible throw within the tolerance was found within the evaluation budget: the target
    /// is out of the robot's reach (or the budget too small). Carries the closest feasible landing
    /// found (`None` if no candidate was feasible at all).
    #[error("target ({:.3}, {:.3}) m not reached within {evaluations} evaluations; {}", target[0], target[1], closest_text(closest, *distance))]
    Unreachable {
        /// The target \[m\].
        target: [f64; 2],
        /// The closest (corrected) landing of a feasible throw \[m\], if any.
        closest: Option<[f64; 2]>,
        /// Its distance to the target \[m\] (∞ if none).
        distance: f64,
        /// Evaluations spent.
        evaluations: u64,
        /// The closest feasible throw as a plan, for a caller that accepts a near miss (a
        /// centimetre off is still inside a bin).
        closest_plan: Option<Box<ThrowPlan>>,
    },
    /// The target lies outside the robot's reachable region ([`crate::Region`], set as
    /// [`crate::PlannerConfig::region`]): refused before any search.
    #[error(
        "target ({x:.3}, {y:.3}) m is outside the robot's reachable region; the nearest reachable point is ({:.3}, {:.3}) m", nearest[0], nearest[1]
    )]
    OutsideRegion {
        /// Forward coordinate \[m\].
        x: f64,
        /// Lateral coordinate \[m\].
        y: f64,
        /// The nearest point of the region \[m\].
        nearest: [f64; 2],
    },
    /// The robot cannot throw: the farthest landing the search for a first throw found
    /// ([`crate::first_throw`]) carries the ball less than the required distance.
    #[error("this robot cannot throw: {reason}{hint}")]
    CannotThrow {
        /// The farthest landing from the region's origin \[m\].
        best_distance: f64,
        /// That throw's horizontal carry from release to landing \[m\].
        carry: f64,
        /// The carry asked for \[m\].
        min_carry: f64,
        /// Where the distance is measured from \[m\].
        origin: [f64; 2],
        /// Why its farthest throw is no throw, in words: it drops the ball, carries it too
        /// little, breaks a limit, goes into the table or lands off to the side.
        reason: String,
        /// What limits it, as a sentence (may be empty).
        hint: String,
    },
    /// [`crate::first_throw`] found the robot's farthest throw, but the planner could not aim a
    /// throw at the source point between the nearest and the farthest (throws so hard that
    /// the velocity limits leave the planner no room).
    #[error(
        "first_throw found throws up to {best_distance:.2} m ahead, but the planner could not aim \
         one at the source point {source_distance:.2} m ahead: {missed}; {hint}"
    )]
    SourceNotPlanned {
        /// The farthest landing from the region's origin \[m\].
        best_distance: f64,
        /// The source point's distance from the origin \[m\].
        source_distance: f64,
        /// How close the planner came, in words.
        missed: String,
        /// What to change, in words.
        hint: String,
    },
    /// [`crate::first_throw`] found throws along +x but too few directions around it to make a
    /// reachable region of.
    #[error("this robot has no reachable region to plan in: {reason}")]
    NoRegion {
        /// Why, and what to do.
        reason: String,
    },
    /// A throw configuration given to the planner (its source) starts with the arm inside a
    /// keep-out plane's margin ([`crate::KeepOutConfig`]): a real arm would stand in its table.
    #[error(
        "the {what} starts with {} {:.3} m from the {} (at least {} m needed): move its start clear, or set keep_out",
        clearance.link, clearance.distance, clearance.plane, clearance.margin
    )]
    KeepOut {
        /// Which configuration (`"source configuration"`).
        what: &'static str,
        /// Where it comes nearest.
        clearance: crate::keep_out::Clearance,
    },
    /// A planner configuration that is not valid JSON or not of the right shape (an unknown
    /// field, a wrong type): serde's error, with its line and column.
    #[error("planner configuration: {0}")]
    ConfigJson(#[source] serde_json::Error),
    /// A planner setting is out of range or contradicts another.
    #[error("invalid planner setting {what}: {reason}")]
    InvalidConfig {
        /// Which setting.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// The forward model, the encoding or a configuration refused an input.
    #[error(transparent)]
    Model(#[from] ballistic_fwd::Error),
    /// The robot chain refused an input.
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
    /// The optimiser refused its set-up.
    #[error(transparent)]
    Optimiser(#[from] cmaes::Error),
    /// Sampling the planned trajectory failed.
    #[error(transparent)]
    Trajectory(#[from] bezier_traj::Error),
    /// The correction network refused an input.
    #[error("correction: {0}")]
    Correction(#[from] rprop_mlp::Error),
}

fn closest_text(closest: &Option<[f64; 2]>, distance: f64) -> String {
    match closest {
        Some(c) => format!(
            "closest feasible landing ({:.3}, {:.3}) m, {:.3} m away",
            c[0], c[1], distance
        ),
        None => "no feasible throw was found".to_string(),
    }
}

/// Why a throw log, template library or correction could not be read, trained or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DataError {
    /// A line of a throw log is not a valid record (1-based line number).
    #[error("throw log line {line}: {reason}")]
    BrokenLine {
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A record's format version is not one this crate reads.
    #[error(
        "throw log line {line}: unsupported version {version} (this crate reads versions 1 to {supported})"
    )]
    UnsupportedVersion {
        /// 1-based line number.
        line: usize,
        /// The version found (as written, however large).
        version: u64,
        /// The version supported.
        supported: u32,
    },
    /// A saved correction or template library of a format version this crate does not read.
    #[error("{what} of format version {version}: this crate reads version {supported}")]
    UnsupportedFileVersion {
        /// What was read: "correction" or "template library".
        what: &'static str,
        /// The version found.
        version: u32,
        /// The version supported.
        supported: u32,
    },
    /// An entry to be logged has a version this crate does not write.
    #[error("log entry of unsupported version {version} (this crate writes version {supported})")]
    UnsupportedEntryVersion {
        /// The version found.
        version: u32,
        /// The version supported.
        supported: u32,
    },
    /// A region file whose polygon is not a valid region (`Region::validate`).
    #[error("invalid region: {reason}")]
    InvalidRegion {
        /// What is wrong.
        reason: String,
    },
    /// An encoder trace whose shape or values are wrong.
    #[error("invalid encoder trace: {reason}")]
    InvalidTrace {
        /// What is wrong.
        reason: String,
    },
    /// Training a correction on no (or too few) throws.
    #[error("not enough training data: {got} throws, need at least {need}")]
    NotEnoughData {
        /// Throws given.
        got: usize,
        /// Throws needed.
        need: usize,
    },
    /// A value that must be finite is not.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which value.
        what: String,
    },
    /// A correction setting is out of range.
    #[error("invalid correction setting {what}: {reason}")]
    InvalidConfig {
        /// Which setting.
        what: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The network or its training refused an input.
    #[error(transparent)]
    Network(#[from] rprop_mlp::Error),
    /// A stored configuration is invalid.
    #[error(transparent)]
    Configuration(#[from] ballistic_fwd::Error),
    /// Reading or writing a stream failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// Reading or writing a file failed: which file, and why.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A JSON document (library, correction) is malformed.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}
