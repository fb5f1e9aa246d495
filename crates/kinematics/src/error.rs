//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong loading a URDF, building a chain or evaluating it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read.
    #[error("cannot read {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a parseable URDF document.
    #[error("unparseable URDF: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// The text is an unexpanded xacro file (run `xacro` on it first): an element in the xacro
    /// namespace, or a `${...}` / `$(...)` substitution in an attribute value. Comments do not
    /// count (xacro keeps the source's comments in its output).
    #[error(
        "line {line}: {found} is unexpanded xacro: run `xacro file.urdf.xacro > file.urdf` first"
    )]
    UnexpandedXacro {
        /// 1-based line of the element.
        line: usize,
        /// What was found (`element <xacro:property>`, `attribute name="${prefix}a"`).
        found: String,
    },
    /// The text is longer than [`crate::MAX_URDF_BYTES`].
    #[error("the URDF is {bytes} bytes long, more than the {limit} accepted")]
    TooLarge {
        /// Its length.
        bytes: usize,
        /// The limit.
        limit: usize,
    },
    /// Elements nest deeper than [`crate::MAX_URDF_DEPTH`].
    #[error("line {line}: elements nest deeper than {limit} levels")]
    TooDeep {
        /// 1-based line of the first element too deep.
        line: usize,
        /// The limit.
        limit: usize,
    },
    /// An attribute that holds a fixed count of numbers (`xyz`, `rpy`, `size`, `scale`, `rgba`)
    /// holds something else (urdf-rs would silently drop the tokens it cannot read).
    #[error(
        "line {line}: <{element} {attribute}=\"{value}\"> must hold exactly {expected} numbers"
    )]
    MalformedNumbers {
        /// 1-based line.
        line: usize,
        /// The element (`origin`, `axis`, …).
        element: String,
        /// The attribute.
        attribute: String,
        /// Its text.
        value: String,
        /// How many numbers it must hold.
        expected: usize,
    },
    /// The URDF declares no link.
    #[error("the URDF declares no link")]
    EmptyRobot,
    /// The chain's reach — the sum of its offsets, its prismatic travel and its tool offset — is
    /// beyond [`crate::MAX_REACH`]: a unit mistake or a broken file, and large enough to overflow
    /// the quantities computed from it.
    #[error(
        "the chain {base:?} -> {tip:?} reaches up to {reach:e} m, more than the {limit:e} m accepted"
    )]
    ChainTooLong {
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
        /// The bound on the distance of the tool from the base \[m\].
        reach: f64,
        /// The limit \[m\].
        limit: f64,
    },
    /// Two links share a name.
    #[error("link {link:?} is declared twice")]
    DuplicateLink {
        /// The name.
        link: String,
    },
    /// Two joints share a name.
    #[error("joint {joint:?} is declared twice")]
    DuplicateJoint {
        /// The name.
        joint: String,
    },
    /// A joint names a parent or child link that is not declared.
    #[error("joint {joint:?} names undeclared {role} link {link:?}")]
    UndeclaredLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link {link:?} has two parent joints, {first:?} and {second:?}")]
    MultipleParents {
        /// The link.
        link: String,
        /// One parent joint.
        first: String,
        /// The other.
        second: String,
    },
    /// More than one link has no parent joint.
    #[error("the URDF has several root links: {roots:?}")]
    MultipleRoots {
        /// Every link without a parent joint.
        roots: Vec<String>,
    },
    /// No link is without a parent: the joints form a cycle.
    #[error("the URDF has no root link (its joints form a cycle through {link:?})")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// The base or tip link named by the caller does not exist.
    #[error("unknown {role} link {link:?}{}", suggest(suggestions))]
    UnknownLink {
        /// `"base"` or `"tip"`.
        role: &'static str,
        /// The name asked for.
        link: String,
        /// The URDF's links whose names are closest to it, closest first (at most five).
        suggestions: Vec<String>,
    },
    /// A `<collision>` or `<visual>` primitive with a size that is negative or not finite.
    #[error("{element}: {field} {value} must be finite and ≥ 0")]
    InvalidGeometry {
        /// Where (`link "forearm" collision`).
        element: String,
        /// Which value (`radius`, `length`, `size`).
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// The tip is not a descendant of the base.
    #[error("no kinematic path from base {base:?} down to tip {tip:?}")]
    NoPath {
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
    },
    /// A joint type this crate does not model lies inside the chain (floating, planar,
    /// spherical). Peers silently make these fixed; that would be a wrong model.
    #[error("joint {joint:?} in the chain has unsupported type {kind}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: &'static str,
    },
    /// A mimic joint lies inside the chain; mimic joints are refused, not emulated.
    #[error("joint {joint:?} in the chain mimics {mimicked:?}{}; mimic joints are not supported in a chain", if *.mimicked_exists { "" } else { " (which does not exist)" })]
    MimicInChain {
        /// The mimicking joint.
        joint: String,
        /// The joint it names.
        mimicked: String,
        /// Whether the named joint exists.
        mimicked_exists: bool,
    },
    /// A moving joint's axis is zero (it has no direction).
    #[error("joint {joint:?} has a zero axis")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A revolute or prismatic joint without `<limit>`, or without finite position limits.
    #[error("joint {joint:?} is {kind} but has no (finite) position limits")]
    MissingLimits {
        /// The joint.
        joint: String,
        /// `"revolute"` or `"prismatic"`.
        kind: &'static str,
    },
    /// Lower position limit above the upper one.
    #[error("joint {joint:?}: lower limit {lower} is above upper limit {upper}")]
    InvalidPositionLimits {
        /// The joint.
        joint: String,
        /// Lower limit [rad or m].
        lower: f64,
        /// Upper limit [rad or m].
        upper: f64,
    },
    /// A velocity limit that is not strictly positive, or a negative effort limit.
    #[error("joint {joint:?}: invalid {which} limit {value}")]
    InvalidRateLimit {
        /// The joint.
        joint: String,
        /// `"velocity"` or `"effort"`.
        which: &'static str,
        /// The value.
        value: f64,
    },
    /// A NaN (or an infinity where only finite numbers make sense) in the URDF or in a tool
    /// frame.
    #[error("{element}: {field} is not finite")]
    NonFinite {
        /// Where (`joint "elbow"`, `tool frame`).
        element: String,
        /// Which value (`origin xyz`, `axis`).
        field: &'static str,
    },
    /// A tool frame or base placement whose rotation is not a proper rotation (orthonormal,
    /// determinant +1).
    #[error("{what} rotation is not orthonormal with determinant +1 (deviation {deviation:e})")]
    NotARotation {
        /// `"tool frame"` or `"base placement"`.
        what: &'static str,
        /// Largest entry of `|RᵀR − I|`, or `|det R − 1|`.
        deviation: f64,
    },
    /// A joint-space input whose length does not match the chain.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The chain's degrees of freedom.
        expected: usize,
        /// The input's length.
        got: usize,
    },
    /// A joint-space input with a NaN or infinite entry.
    #[error("{what}[{index}] is not finite")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// The entry.
        index: usize,
    },
}

/// ` (did you mean "a", "b"?)` for a non-empty list of names.
fn suggest(names: &[String]) -> String {
    if names.is_empty() {
        return String::new();
    }
    let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    format!(" (did you mean {}?)", quoted.join(", "))
}
