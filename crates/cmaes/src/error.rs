//! The crate's error type.

/// Invalid input or a misuse of the ask/tell protocol. Reaching a stopping criterion is not an
/// error (see [`crate::Termination`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A length that does not match the problem.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A NaN or infinity in an input that must be finite.
    #[error("{what}[{index}] is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The entry.
        index: usize,
    },
    /// σ₀ not finite and positive.
    #[error("initial step size must be finite and > 0, got {0}")]
    InvalidSigma(f64),
    /// A configuration field with an invalid value.
    #[error("invalid {field}: {reason}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A bound pair with `lower ≥ upper` or a NaN.
    #[error("bounds[{index}]: lower {lower} is not below upper {upper}")]
    InvalidBounds {
        /// The coordinate.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A start (or fixed) value outside the box under [`crate::BoundHandling::Transform`], which
    /// would otherwise be folded into the box by the transformation, far from where the caller
    /// meant to start. Clamp it into `[lower, upper]` first if that is what is wanted.
    #[error(
        "x0[{index}] = {value} is outside the bounds [{lower}, {upper}]; clamp it into the box to start there"
    )]
    StartOutsideBounds {
        /// The coordinate (full dimension).
        index: usize,
        /// The start value.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Nothing to optimise (dimension 0 or every variable fixed).
    #[error("the problem has no free variables")]
    EmptyProblem,
    /// `tell` with a token that is not the one of the pending `ask` (stale, foreign, or with no
    /// ask pending).
    #[error(
        "tell: the token (generation {generation}) is not the pending ask's (an ask is pending: {pending})"
    )]
    WrongToken {
        /// Whether any ask is pending.
        pending: bool,
        /// The token's generation number.
        generation: u64,
    },
    /// A warm-start covariance that is not symmetric positive definite.
    #[error("warm-start covariance is not symmetric positive definite")]
    InvalidCovariance,
    /// The eigendecomposition of C failed to converge.
    #[error("eigendecomposition of the covariance matrix failed")]
    Eigen,
}
