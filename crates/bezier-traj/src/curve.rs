//! One joint's degree-5 Bézier curve in the `(t, p)` plane (Eq. 1-4).

use serde::{Deserialize, Serialize};

use crate::error::{Error, check_control, check_finite};

/// The largest size of a control time \[s\] or position [rad or m] a curve accepts (a million:
/// far beyond any robot's motion, well below where its polynomials would overflow).
pub const MAX_CONTROL_VALUE: f64 = 1e6;
use crate::poly::{MAX_DEGREE, Poly, roots_in};

/// Tolerance of the time inversion in the curve parameter `u`.
pub const PHASE_TOLERANCE: f64 = 1e-12;

/// Position, velocity and acceleration of one joint at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Position `q` [rad or m].
    pub q: f64,
    /// Velocity `dq/dt` [rad/s or m/s].
    pub qd: f64,
    /// Acceleration `d²q/dt²` [rad/s² or m/s²].
    pub qdd: f64,
}

/// A curve's coordinates and their derivatives in the curve parameter `u` at one `u`
/// ([`JointCurve::derivatives_at_phase`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseDerivatives {
    /// Time `t(u)` \[s\] (time scale applied).
    pub t: f64,
    /// `dt/du` \[s\].
    pub t_u: f64,
    /// `d²t/du²` \[s\].
    pub t_uu: f64,
    /// Position `q(u)` [rad or m].
    pub q: f64,
    /// `dq/du` [rad or m].
    pub q_u: f64,
    /// `d²q/du²` [rad or m].
    pub q_uu: f64,
}

/// An extremum of `|q'|` or `|q''|` over a curve, located exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    /// The maximum absolute value [rad/s or rad/s²].
    pub value: f64,
    /// Time at which it occurs \[s\].
    pub time: f64,
    /// Curve parameter at which it occurs.
    pub phase: f64,
}

/// One joint's trajectory: a degree-5 Bézier curve through six control points `(tᵢ, pᵢ)`
/// (Eq. 1-2) that starts and ends at rest (Eq. 3-4).
///
/// Both coordinates are blended by the Bernstein basis,
/// `t(u) = s·Σᵢ C(5,i) uⁱ(1−u)⁵⁻ⁱ tᵢ` and `q(u) = Σᵢ C(5,i) uⁱ(1−u)⁵⁻ⁱ pᵢ`, `u ∈ [0, 1]`,
/// where `s` is the joint's time-scaling factor (§4, "the time for each active joint
/// trajectory"; default 1). The joint position at a time `τ` is `q(u(τ))` with `u(τ)` the exact
/// inverse of `t(u)`, so `t(u)` must be strictly increasing; the constructor checks this exactly.
///
/// Zero end velocity holds by construction: `p₀ = p₁` and `p₄ = p₅` (Eq. 3-4, with `t₀ < t₁`
/// and `t₄ < t₅`). Before `t(0)` the joint rests at `p₀`, after `t(1)` at `p₅`. Note that the
/// acceleration at the ends is in general not zero: `q''(t₀) = 20(p₂ − p₁) / (25 s² (t₁ − t₀)²)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "CurveSpec", into = "CurveSpec")]
pub struct JointCurve {
    t: [f64; 6],
    p: [f64; 6],
    time_scale: f64,
    /// Scaled `t(u)` and its first two derivatives, power basis.
    tu: [Poly; 3],
    /// `q(u)` and its first two derivatives, power basis.
    qu: [Poly; 3],
}

/// The serialised form of a [`JointCurve`]: control points and time scale; validated on load.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveSpec {
    /// Time coordinates `t₀…t₅` of the control points [s, before scaling].
    t: [f64; 6],
    /// Position coordinates `p₀…p₅` [rad or m].
    p: [f64; 6],
    /// Time-scaling factor. Default: 1.
    #[serde(default = "one")]
    time_scale: f64,
}

fn one() -> f64 {
    1.0
}

impl TryFrom<CurveSpec> for JointCurve {
    type Error = Error;
    fn try_from(s: CurveSpec) -> Result<Self, Error> {
        JointCurve::new(s.t, s.p)?.with_time_scale(s.time_scale)
    }
}

impl From<JointCurve> for CurveSpec {
    fn from(c: JointCurve) -> Self {
        CurveSpec {
            t: c.t,
            p: c.p,
            time_scale: c.time_scale,
        }
    }
}

impl JointCurve {
    /// A curve from its six control points `(t[i], p[i])` (Eq. 2).
    ///
    /// `t`: time coordinates \[s\], `p`: positions [rad or m]. Requires `p[0] == p[1]` and
    /// `p[4] == p[5]` (zero end velocity, Eq. 3-4), finite values at most
    /// [`crate::MAX_CONTROL_VALUE`] in size, and `t(u)` strictly increasing on
    /// `[0, 1]` (checked exactly at the roots of `t''(u)`, not by sampling).
    pub fn new(t: [f64; 6], p: [f64; 6]) -> Result<Self, Error> {
        for &v in &t {
            check_control("control time", v)?;
        }
        for &v in &p {
            check_control("control position", v)?;
        }
        if p[0] != p[1] {
            return Err(Error::NonZeroEndVelocity {
                end: "start",
                a: 0,
                b: 1,
                pa: p[0],
                pb: p[1],
            });
        }
        if p[4] != p[5] {
            return Err(Error::NonZeroEndVelocity {
                end: "end",
                a: 4,
                b: 5,
                pa: p[4],
                pb: p[5],
            });
        }
        let mut curve = JointCurve {
            t,
            p,
            time_scale: 1.0,
            tu: [Poly::ZERO; 3],
            qu: [Poly::ZERO; 3],
        };
        curve.rebuild();
        curve.check_monotone()?;
        Ok(curve)
    }

    /// A curve at rest at `start` and `end`, with free inner positions `p2`, `p3`
    /// (so `p = [start, start, p2, p3, end, end]`) and time coordinates `t`.
    pub fn zero_end_velocity(
        t: [f64; 6],
        start: f64,
        p2: f64,
        p3: f64,
        end: f64,
    ) -> Result<Self, Error> {
        JointCurve::new(t, [start, start, p2, p3, end, end])
    }

    /// The same curve with every time coordinate multiplied by `factor` (> 0): the per-joint
    /// time scaling of §4. Velocities scale by `1/factor`, accelerations by `1/factor²`.
    /// Replaces any earlier factor.
    pub fn with_time_scale(mut self, factor: f64) -> Result<Self, Error> {
        check_finite("time scale", factor)?;
        if factor <= 0.0 {
            return Err(Error::InvalidTimeScale(factor));
        }
        for &t in &self.t {
            check_control("scaled control time", t * factor)?;
        }
        self.time_scale = factor;
        self.rebuild();
        Ok(self)
    }

    fn rebuild(&mut self) {
        let ts = self.t.map(|v| v * self.time_scale);
        let t0 = Poly::from_bernstein5(&ts);
        let t1 = t0.derivative();
        self.tu = [t0, t1, t1.derivative()];
        let q0 = Poly::from_bernstein5(&self.p);
        let q1 = q0.derivative();
        self.qu = [q0, q1, q1.derivative()];
    }

    fn check_monotone(&self) -> Result<(), Error> {
        // Sufficient and cheap: t'(u) = 5 Σ (tᵢ₊₁ − tᵢ) B⁴ᵢ(u) > 0 on [0, 1] when every
        // difference is ≥ 0 and the first and last are > 0 (B⁴₀(0) = B⁴₄(1) = 1).
        let d: [f64; 5] = std::array::from_fn(|i| self.t[i + 1] - self.t[i]);
        if d.iter().all(|&v| v >= 0.0) && d[0] > 0.0 && d[4] > 0.0 {
            return Ok(());
        }
        // min of t'(u) over [0, 1] is at an end or at a root of t''(u).
        let mut crit = [0.0; MAX_DEGREE];
        let n = roots_in(&self.tu[2], 0.0, 1.0, &mut crit);
        let (mut u_min, mut s_min) = (0.0, self.tu[1].eval_deg::<4>(0.0));
        for &u in crit[..n].iter().chain([1.0].iter()) {
            let s = self.tu[1].eval_deg::<4>(u);
            if s < s_min {
                (u_min, s_min) = (u, s);
            }
        }
        if s_min > 0.0 {
            Ok(())
        } else {
            Err(Error::NonMonotoneTime {
                u: u_min,
                slope: s_min,
            })
        }
    }

    /// Control time coordinates `t₀…t₅` before time scaling \[s\].
    pub fn control_times(&self) -> [f64; 6] {
        self.t
    }

    /// Control positions `p₀…p₅` [rad or m].
    pub fn control_positions(&self) -> [f64; 6] {
        self.p
    }

    /// The time-scaling factor (default 1).
    pub fn time_scale(&self) -> f64 {
        self.time_scale
    }

    /// Time at which the motion starts, `s·t₀` \[s\].
    pub fn start_time(&self) -> f64 {
        self.t[0] * self.time_scale
    }

    /// Time at which the motion ends, `s·t₅` \[s\].
    pub fn end_time(&self) -> f64 {
        self.t[5] * self.time_scale
    }

    /// Start position `p₀`.
    pub fn start(&self) -> f64 {
        self.p[0]
    }

    /// End position `p₅`.
    pub fn end(&self) -> f64 {
        self.p[5]
    }

    /// `(t(u), q(u))` at curve parameter `u ∈ [0, 1]` (clamped) (Eq. 2).
    #[inline]
    pub fn point_at_phase(&self, u: f64) -> (f64, f64) {
        let u = u.clamp(0.0, 1.0);
        (self.tu[0].eval_deg::<5>(u), self.qu[0].eval_deg::<5>(u))
    }

    /// Position, velocity and acceleration in real time at curve parameter `u` (clamped to
    /// `[0, 1]`), by the chain rule: `q' = q_u / t_u`, `q'' = (q_uu t_u − q_u t_uu) / t_u³`.
    #[inline]
    pub fn state_at_phase(&self, u: f64) -> JointState {
        let u = u.clamp(0.0, 1.0);
        let tu = self.tu[1].eval_deg::<4>(u);
        let tuu = self.tu[2].eval_deg::<3>(u);
        // Exactly zero at the ends (Eq. 3-4), where the power basis would leave rounding.
        let qu = if u == 0.0 || u == 1.0 {
            0.0
        } else {
            self.qu[1].eval_deg::<4>(u)
        };
        let quu = self.qu[2].eval_deg::<3>(u);
        JointState {
            q: self.qu[0].eval_deg::<5>(u),
            qd: qu / tu,
            qdd: (quu * tu - qu * tuu) / (tu * tu * tu),
        }
    }

    /// `t(u)`, `q(u)` and their first two derivatives with respect to the curve parameter at
    /// `u` (clamped to `[0, 1]`), for callers that integrate along the curve in `u`: along the
    /// curve `dt = t_u du` and `dq = q_u du`, so `∫ f(t) q'(t) dt = ∫ f(t(u)) q_u(u) du` needs
    /// no time inversion. Unlike [`Self::state_at_phase`], `q_u` is not zeroed at the ends.
    #[inline]
    pub fn derivatives_at_phase(&self, u: f64) -> PhaseDerivatives {
        let u = u.clamp(0.0, 1.0);
        PhaseDerivatives {
            t: self.tu[0].eval_deg::<5>(u),
            t_u: self.tu[1].eval_deg::<4>(u),
            t_uu: self.tu[2].eval_deg::<3>(u),
            q: self.qu[0].eval_deg::<5>(u),
            q_u: self.qu[1].eval_deg::<4>(u),
            q_uu: self.qu[2].eval_deg::<3>(u),
        }
    }

    /// The curve parameter `u` with `t(u) = time`, to [`PHASE_TOLERANCE`]; `0` before the start
    /// and `1` after the end. Newton's method safeguarded by bisection on the bracket `[0, 1]`.
    pub fn phase_at(&self, time: f64) -> f64 {
        let (t0, t1) = (self.start_time(), self.end_time());
        self.phase_from(time, (time - t0) / (t1 - t0))
    }

    /// [`Self::phase_at`] starting Newton from `guess` (e.g. the phase of a nearby time; a
    /// guess outside `(0, 1)` starts from the middle). The result does not depend on the guess
    /// beyond [`PHASE_TOLERANCE`].
    pub fn phase_near(&self, time: f64, guess: f64) -> f64 {
        self.phase_from(time, guess)
    }

    /// [`Self::phase_at`] starting Newton from `guess` (e.g. the previous sample's phase).
    pub(crate) fn phase_from(&self, time: f64, guess: f64) -> f64 {
        if time.is_nan() {
            return f64::NAN;
        }
        if time <= self.start_time() {
            return 0.0;
        }
        if time >= self.end_time() {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let mut u = if guess > 0.0 && guess < 1.0 {
            guess
        } else {
            0.5
        };
        for _ in 0..100 {
            let f = self.tu[0].eval_deg::<5>(u) - time;
            if f == 0.0 {
                return u;
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let d = self.tu[1].eval_deg::<4>(u);
            let newton = u - f / d;
            if d > 0.0 && newton > lo && newton < hi {
                let step = (newton - u).abs();
                u = newton;
                // Newton's error after a step of size h is about h²·|t''|/(2t'); once that is
                // below the tolerance (in the quadratic regime, h < 1e-4) the iterate is done.
                if step < 1e-4
                    && step * step * self.tu[2].eval_deg::<3>(u).abs() < 0.2 * PHASE_TOLERANCE * d
                {
                    break;
                }
            } else {
                u = 0.5 * (lo + hi);
            }
            // A bracket below the tolerance bounds the error directly.
            if hi - lo < PHASE_TOLERANCE {
                break;
            }
        }
        u
    }

    /// Position, velocity and acceleration at `time` \[s\] by exact inversion of `t(u)`.
    /// Outside `[start_time, end_time]` the joint is at rest at its end position.
    #[inline]
    pub fn state_at(&self, time: f64) -> JointState {
        self.state_near(time, f64::NAN).0
    }

    /// [`Self::state_near`] for a time close to an earlier evaluation at `previous_time` that
    /// returned `previous_phase`: the guess is the first-order prediction
    /// `u + (time − previous_time) / t_u(u)`, which saves Newton steps when sampling a
    /// trajectory in order or refining a time. Pass NaN as the phase for a cold start.
    #[inline]
    pub fn state_after(
        &self,
        time: f64,
        previous_time: f64,
        previous_phase: f64,
    ) -> (JointState, f64) {
        let guess = if previous_phase > 0.0 && previous_phase < 1.0 {
            previous_phase + (time - previous_time) / self.tu[1].eval_deg::<4>(previous_phase)
        } else {
            f64::NAN
        };
        self.state_near(time, guess)
    }

    /// [`Self::state_at`] with the time inversion warm-started at the curve parameter `guess`
    /// (e.g. the phase returned for a nearby time; NaN for a cold start); returns the state and
    /// the phase `u(time)`. The result does not depend on the guess beyond the inversion's
    /// [`PHASE_TOLERANCE`]; a good guess saves Newton steps when sampling densely.
    #[inline]
    pub fn state_near(&self, time: f64, guess: f64) -> (JointState, f64) {
        if time < self.start_time() {
            return (rest(self.p[0]), 0.0);
        }
        if time > self.end_time() {
            return (rest(self.p[5]), 1.0);
        }
        let guess = if guess.is_nan() {
            (time - self.start_time()) / (self.end_time() - self.start_time())
        } else {
            guess
        };
        let u = self.phase_from(time, guess);
        (self.state_at_phase(u), u)
    }

    /// Bounds on the position from the convex-hull property (§2): `q(t)` lies in
    /// `[min pᵢ, max pᵢ]`, so control points inside joint limits keep the whole curve inside.
    pub fn hull_bounds(&self) -> (f64, f64) {
        let lo = self.p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self.p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// The exact range `[min q, max q]` of the curve (roots of `q_u`), never wider than
    /// [`Self::hull_bounds`].
    pub fn position_range(&self) -> (f64, f64) {
        let mut r = [0.0; MAX_DEGREE];
        let n = roots_in(&self.qu[1], 0.0, 1.0, &mut r);
        let (mut lo, mut hi) = (self.p[0].min(self.p[5]), self.p[0].max(self.p[5]));
        for &u in &r[..n] {
            let q = self.qu[0].eval_deg::<5>(u);
            lo = lo.min(q);
            hi = hi.max(q);
        }
        (lo, hi)
    }

    /// The numerator `N(u) = q_uu t_u − q_u t_uu` of `dq'/du · t_u²`; its degree-7 terms cancel.
    fn velocity_numerator(&self) -> Poly {
        self.qu[2]
            .mul(&self.tu[1])
            .sub_scaled(1.0, &self.qu[1].mul(&self.tu[2]))
            .trimmed()
    }

    /// The exact maximum of `|q'(t)|` over the curve, for velocity limit checks: `q' = q_u/t_u` is
    /// extremal where `q_uu t_u − q_u t_uu = 0` (a polynomial of degree ≤ 6 in `u`, whose real
    /// roots in `[0, 1]` are isolated exactly) or at the ends (where it is 0).
    pub fn max_abs_velocity(&self) -> Extremum {
        self.max_over(&self.velocity_numerator(), |s| s.qd)
    }

    /// The exact maximum of `|q''(t)|` over the curve, for acceleration limit checks:
    /// `q'' = N/t_u³` with `N` as in [`Self::max_abs_velocity`] is extremal where
    /// `N_u t_u − 3 N t_uu = 0` (degree ≤ 9) or at the ends.
    pub fn max_abs_acceleration(&self) -> Extremum {
        let num = self.velocity_numerator();
        let crit = num
            .derivative()
            .mul(&self.tu[1])
            .sub_scaled(3.0, &num.mul(&self.tu[2]));
        self.max_over(&crit, |s| s.qdd)
    }

    /// The largest `|value(state)|` over the real roots of `crit` in `[0, 1]` and both ends.
    fn max_over(&self, crit: &Poly, value: impl Fn(JointState) -> f64) -> Extremum {
        let mut r = [0.0; MAX_DEGREE];
        let n = roots_in(crit, 0.0, 1.0, &mut r);
        let mut best = Extremum {
            value: -1.0,
            time: 0.0,
            phase: 0.0,
        };
        for &u in r[..n].iter().chain(&[0.0, 1.0]) {
            let v = value(self.state_at_phase(u)).abs();
            if v > best.value {
                best = Extremum {
                    value: v,
                    time: self.tu[0].eval_deg::<5>(u),
                    phase: u,
                };
            }
        }
        best
    }
}

fn rest(q: f64) -> JointState {
    JointState {
        q,
        qd: 0.0,
        qdd: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample() -> JointCurve {
        JointCurve::zero_end_velocity([0.0, 0.2, 0.4, 0.6, 0.8, 1.0], 0.0, 1.0, 2.0, 1.5).unwrap()
    }

    #[test]
    fn uniform_times_make_t_linear_in_u() {
        // Equally spaced tᵢ give t(u) = u exactly (linear precision of Bernstein polynomials).
        let c = sample();
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert_relative_eq!(c.point_at_phase(u).0, u, epsilon = 1e-14);
            assert_relative_eq!(c.phase_at(u), u, epsilon = 1e-13);
        }
    }

    #[test]
    fn phase_derivatives_match_central_differences_and_the_chain_rule() {
        let c =
            JointCurve::zero_end_velocity([0.0, 0.15, 0.5, 0.55, 0.9, 1.0], 0.2, -0.4, 1.3, 1.0)
                .unwrap()
                .with_time_scale(0.7)
                .unwrap();
        let h = 1e-6;
        for k in 1..10 {
            let u = k as f64 / 10.0;
            let d = c.derivatives_at_phase(u);
            let (t, q) = c.point_at_phase(u);
            assert_eq!((d.t, d.q), (t, q));
            let (tp, qp) = c.point_at_phase(u + h);
            let (tm, qm) = c.point_at_phase(u - h);
            // Central differences: error O(h²) ~ 1e-12 times the third derivative (~10).
            assert_relative_eq!(d.t_u, (tp - tm) / (2.0 * h), epsilon = 1e-8);
            assert_relative_eq!(d.q_u, (qp - qm) / (2.0 * h), epsilon = 1e-8);
            let up = c.derivatives_at_phase(u + h);
            let um = c.derivatives_at_phase(u - h);
            assert_relative_eq!(d.t_uu, (up.t_u - um.t_u) / (2.0 * h), epsilon = 1e-7);
            assert_relative_eq!(d.q_uu, (up.q_u - um.q_u) / (2.0 * h), epsilon = 1e-7);
            // The chain rule of state_at_phase.
            let s = c.state_at_phase(u);
            assert_relative_eq!(s.qd, d.q_u / d.t_u, epsilon = 1e-14);
        }
    }

    #[test]
    fn rejects_non_zero_end_velocity_and_non_monotone_time() {
        let t = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
        assert!(matches!(
            JointCurve::new(t, [0.0, 0.1, 0.0, 0.0, 1.0, 1.0]),
            Err(Error::NonZeroEndVelocity { end: "start", .. })
        ));
        assert!(matches!(
            JointCurve::new(t, [0.0, 0.0, 0.0, 0.0, 1.0, 0.9]),
            Err(Error::NonZeroEndVelocity { end: "end", .. })
        ));
        // Inner times far out of order: t(u) turns back in the interior.
        let bad = [0.0, 0.9, -1.5, 2.5, 0.1, 1.0];
        assert!(matches!(
            JointCurve::new(bad, [0.0; 6]),
            Err(Error::NonMonotoneTime { .. })
        ));
        // t0 = t1 is rejected too: zero slope at u = 0.
        assert!(matches!(
            JointCurve::new([0.0, 0.0, 0.4, 0.6, 0.8, 1.0], [0.0; 6]),
            Err(Error::NonMonotoneTime { .. })
        ));
        // Non-monotone control times can still give a monotone t(u): allowed.
        assert!(JointCurve::new([0.0, 0.3, 0.25, 0.6, 0.8, 1.0], [0.0; 6]).is_ok());
        assert!(matches!(
            JointCurve::new([0.0, f64::NAN, 0.4, 0.6, 0.8, 1.0], [0.0; 6]),
            Err(Error::NonFinite { .. })
        ));
        assert!(matches!(
            sample().with_time_scale(0.0),
            Err(Error::InvalidTimeScale(_))
        ));
    }

    #[test]
    fn warm_started_inversion_matches_cold_to_tolerance() {
        let c = JointCurve::zero_end_velocity([0.0, 0.05, 0.5, 0.55, 0.9, 1.0], 0.0, 1.0, 2.0, 1.5)
            .unwrap();
        for k in 1..100 {
            let t = k as f64 / 100.0;
            let cold = c.phase_at(t);
            for guess in [0.001, 0.5, 0.999, cold + 1e-3, cold - 1e-6] {
                let warm = c.phase_from(t, guess);
                assert!(
                    (warm - cold).abs() <= PHASE_TOLERANCE,
                    "t {t} guess {guess}"
                );
                // A phase error of 1e-12 moves t by at most max(dt/du) = 5·max gap ≈ 2.3 times that.
                assert!((c.point_at_phase(warm).0 - t).abs() < 2.5e-12);
            }
        }
    }

    #[test]
    fn time_scale_scales_derivatives() {
        let c = sample();
        let s = c.clone().with_time_scale(2.0).unwrap();
        let a = c.state_at(0.3);
        let b = s.state_at(0.6);
        assert_relative_eq!(a.q, b.q, epsilon = 1e-12);
        assert_relative_eq!(a.qd, 2.0 * b.qd, epsilon = 1e-12);
        assert_relative_eq!(a.qdd, 4.0 * b.qdd, epsilon = 1e-10);
        assert_relative_eq!(s.end_time(), 2.0);
    }

    #[test]
    fn closed_form_velocity_for_linear_time() {
        // With t(u) = u, q'(t) = dq/du, a quartic; compare with the hand-derived polynomial.
        let c = sample();
        // q(u) = Σ C(5,i) pᵢ …, p = [0,0,1,2,1.5,1.5]
        let u: f64 = 0.37;
        let bern_d = |u: f64| {
            // dq/du = 5 Σ (p_{i+1}-p_i) C(4,i) u^i (1-u)^(4-i)
            let dp = [0.0, 1.0, 1.0, -0.5, 0.0];
            let b4 = [
                (1.0 - u).powi(4),
                4.0 * u * (1.0 - u).powi(3),
                6.0 * u * u * (1.0 - u).powi(2),
                4.0 * u.powi(3) * (1.0 - u),
                u.powi(4),
            ];
            5.0 * dp.iter().zip(b4).map(|(a, b)| a * b).sum::<f64>()
        };
        assert_relative_eq!(c.state_at(u).qd, bern_d(u), epsilon = 1e-12);
    }

    #[test]
    fn maxima_match_dense_sampling() {
        let c =
            JointCurve::zero_end_velocity([0.0, 0.3, 0.35, 0.9, 1.1, 1.2], -0.5, 2.0, -1.0, 0.7)
                .unwrap()
                .with_time_scale(0.8)
                .unwrap();
        let (mut vmax, mut amax) = (0.0_f64, 0.0_f64);
        for k in 0..=200_000 {
            let s = c.state_at_phase(k as f64 / 200_000.0);
            vmax = vmax.max(s.qd.abs());
            amax = amax.max(s.qdd.abs());
        }
        let v = c.max_abs_velocity();
        let a = c.max_abs_acceleration();
        // The exact maximum is never below a sample, and dense samples approach it.
        assert!(v.value >= vmax * (1.0 - 1e-12));
        assert_relative_eq!(v.value, vmax, max_relative = 1e-8);
        assert!(a.value >= amax * (1.0 - 1e-12));
        assert_relative_eq!(a.value, amax, max_relative = 1e-6);
        assert_relative_eq!(c.state_at(v.time).qd.abs(), v.value, max_relative = 1e-9);
    }

    #[test]
    fn serde_round_trip_validates() {
        let c = sample().with_time_scale(1.5).unwrap();
        let s = serde_json::to_string(&c).unwrap();
        let back: JointCurve = serde_json::from_str(&s).unwrap();
        assert_eq!(back, c);
        let bad = r#"{"t":[0,0.2,0.4,0.6,0.8,1],"p":[0,1,0,0,0,0]}"#;
        assert!(serde_json::from_str::<JointCurve>(bad).is_err());
    }
}
