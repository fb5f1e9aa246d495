//! Degree-5 Bézier joint trajectories that start and end at rest (the paper's Eq. 1-4, §2).
//!
//! A [`JointCurve`] blends six control points `(tᵢ, pᵢ)` by the degree-5 Bernstein basis; with
//! `p₀ = p₁` and `p₄ = p₅` it starts and ends with zero velocity. Unlike the paper, which samples
//! the curve parameter `u` and interpolates, this crate evaluates `q(t)`, `q'(t)` and `q''(t)` at
//! any time by exact inversion of `t(u)` (safeguarded Newton, to 1e-12 in `u`) and the chain rule;
//! the paper's scheme is kept as [`Trajectory::sample_paper_into`] for reproduction. Limit checks
//! are exact: the convex hull bounds the position, and the maxima of `|q'|` and `|q''|` are found
//! at the real roots of their derivative polynomials, not by sampling. A [`Trajectory`] holds one
//! curve or constant per joint over a common duration and samples it at a control rate into
//! caller buffers, for export as CSV or JSON.
//!
//! It does not know about robots, joint limits or kinematics: callers compare the extrema with
//! their own limits.
//!
//! ```
//! use bezier_traj::{JointCurve, JointMotion, Trajectory};
//! # fn main() -> Result<(), bezier_traj::Error> {
//! let elbow = JointCurve::zero_end_velocity([0.0, 0.3, 0.5, 0.6, 0.8, 1.0], -1.0, -1.2, 1.0, 0.5)?
//!     .with_time_scale(0.8)?;
//! assert_eq!(elbow.state_at(0.0).qd, 0.0);
//! let vmax = elbow.max_abs_velocity();
//! assert!(vmax.value > 0.0 && vmax.time < elbow.end_time());
//! let traj = Trajectory::new(1.0, vec![JointMotion::Curve(elbow), JointMotion::Constant(0.2)])?;
//! let samples = traj.sample(100.0)?; // 101 ticks
//! assert_eq!(samples.len(), 101);
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! None; serde (JSON) support is always on.
//!
//! # References
//! - `[Paper]` *Realizing Target-Directed Throwing With a Real Robot Using Machine Learning Techniques*
//!   (the paper this workspace implements; equation numbers are its), §2, Eq. (1)-(4).
//! - `[Farin]` G. Farin, *Curves and Surfaces for CAGD*, 5th ed., ch. 4-5 (Bernstein basis,
//!   derivatives, convex hull).

mod curve;
mod error;
mod poly;
mod trajectory;

pub use curve::{
    Extremum, JointCurve, JointState, MAX_CONTROL_VALUE, PHASE_TOLERANCE, PhaseDerivatives,
};
pub use error::Error;
pub use trajectory::{Event, JointMotion, MAX_SAMPLES, RosDuration, Samples, Trajectory};

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn types_cross_threads() {
        assert_send_sync::<JointCurve>();
        assert_send_sync::<Trajectory>();
        assert_send_sync::<Samples>();
        assert_send_sync::<Error>();
    }
}
