//! The tracking stage's effects: where a joint really is when it follows its command through a
//! first-order lag (with a pure delay) or a second-order servo.
//!
//! Both responses are linear and start at rest, so the tracking error `z = x − x_cmd` is a
//! convolution of the command's motion with the response's kernel, over the past only:
//!
//! - lag, `τ ẏ + y = q(t − d)`: `z(t) = −∫ e^{−(t_e − s)/τ} q̇(s) ds` with `t_e = t − d`,
//!   `y = q(t_e) + z`, `ẏ = −z/τ`;
//! - servo, `ÿ = ω²(q − y) + 2ζω(k q̇ − ẏ)`: `ż = A z + (0, r)` with
//!   `r = 2ζω(k − 1) q̇ − q̈`, so `z(t) = ∫ e^{A(t − s)} (0, r(s)) ds`, `y = q + z₁`,
//!   `ẏ = q̇ + z₂`.
//!
//! Along a Bézier curve `q̇ ds = q_u du` and `q̈ ds = (q_uu t_u − q_u t_uu)/t_u² du`, so the
//! integrals are taken in the curve parameter `u` and need no time inversion at the nodes:
//! composite 8-point Gauss-Legendre on panels placed back in time from the evaluation instant,
//! at most a quarter of the motion wide, four of the kernel's shortest time scales next to the
//! instant and (for kernels of decaying exponentials, whose fast part dies out) widening away
//! from it towards four of its slowest, over the last 28 decay times of the kernel (its weight
//! beyond is below e⁻²⁸ ≈ 7e-13). The panel ends move smoothly with the curve, so the result is
//! smooth in every parameter; its error is near rounding (tested against a fine Runge-Kutta
//! integration of the ODE and against closed forms).

use bezier_traj::{JointCurve, JointMotion};

use crate::effects::Response;

/// Gauss-Legendre nodes (positive half) and weights of the 8-point rule on `[−1, 1]`.
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// The kernel's weight beyond this many decay times is negligible (e⁻²⁸ ≈ 7e-13 of the
/// command's motion: sub-nanometre at the hand).
const WINDOW: f64 = 28.0;
/// Widest panel in kernel time scales (8-point Gauss-Legendre on e⁻ˣ over 4 units: ~3e-13).
const PANEL_SCALES: f64 = 4.0;
/// At least this many panels over a whole motion (the command's own variation).
const PANELS_PER_MOTION: f64 = 4.0;
/// At most this many panels per joint (a lightly damped servo over a long motion).
const MAX_PANELS: usize = 128;

/// Executed position and velocity `(y, ẏ)` at time `t` \[s\] of a joint commanded by `motion`,
/// under `response` with the joint's lag time constant `tau` \[s\].
pub(crate) fn executed(response: Response, tau: f64, motion: &JointMotion, t: f64) -> (f64, f64) {
    let curve = match motion {
        JointMotion::Curve(c) => c,
        JointMotion::Constant(q) => return (*q, 0.0),
    };
    match response {
        Response::Exact => commanded(curve, t),
        Response::Lag { delay } if tau == 0.0 => commanded(curve, t - delay),
        Response::Lag { delay } => {
            let te = t - delay;
            let decay = 1.0 / tau;
            let scales = Scales {
                slow: tau,
                fast: tau,
                graded: true,
            };
            let z = -convolve(curve, te, scales, |d, dt| {
                let w = (-dt * decay).exp();
                [w * d.q_u, 0.0]
            })[0];
            let (q, _) = commanded(curve, te);
            (q + z, -z * decay)
        }
        Response::Servo {
            omega,
            zeta,
            feed_forward,
        } => {
            let kernel = ServoKernel::new(omega, zeta);
            let gain = 2.0 * zeta * omega * (feed_forward - 1.0);
            let [z1, z2] = convolve(curve, t, kernel.scales, |d, dt| {
                // r du = [2ζω(k − 1) q_u − (q_uu t_u − q_u t_uu)/t_u²] du
                let r = gain * d.q_u - (d.q_uu * d.t_u - d.q_u * d.t_uu) / (d.t_u * d.t_u);
                let (p12, p22) = kernel.eval(dt);
                [p12 * r, p22 * r]
            });
            let (q, qd) = commanded(curve, t);
            (q + z1, qd + z2)
        }
    }
}

/// The commanded position and velocity at `t` (at rest outside the curve).
fn commanded(curve: &JointCurve, t: f64) -> (f64, f64) {
    let s = curve.state_at(t);
    (s.q, s.qd)
}

/// The time scales of a response's kernel.
#[derive(Clone, Copy, Debug)]
struct Scales {
    /// The slowest decay time \[s\]: the window's length is [`WINDOW`] of them.
    slow: f64,
    /// The shortest time scale \[s\]: the panels next to the evaluation time are
    /// [`PANEL_SCALES`] of them wide.
    fast: f64,
    /// Whether the kernel is a sum of decaying exponentials (a lag, an overdamped servo), so
    /// that panels may widen away from the evaluation time, where the fast part has decayed and
    /// only the slow part is left to resolve; an oscillating kernel needs the fine panels
    /// throughout.
    graded: bool,
}

/// How much wider a panel of a graded kernel is per second of distance from the evaluation time.
const GROWTH: f64 = 0.5;

/// `∫ f(u) du` over the part of the curve in `[te − WINDOW·slow, te]`, where
/// `f(d, te − t(u))` is the kernel times the integrand at curve derivatives `d`.
fn convolve(
    curve: &JointCurve,
    te: f64,
    scales: Scales,
    f: impl Fn(&bezier_traj::PhaseDerivatives, f64) -> [f64; 2],
) -> [f64; 2] {
    let (s0, s1) = (curve.start_time(), curve.end_time());
    let hi = te.min(s1);
    let lo = s0.max(te - WINDOW * scales.slow);
    if hi.is_nan() || hi <= lo {
        return [0.0; 2];
    }
    let cap = (s1 - s0) / PANELS_PER_MOTION;
    let narrowest = (PANEL_SCALES * scales.fast).min(cap);
    let widest = if scales.graded {
        (PANEL_SCALES * scales.slow).min(cap)
    } else {
        narrowest
    }
    .max(narrowest)
    // Never more than MAX_PANELS panels.
    .max((hi - lo) / MAX_PANELS as f64);
    let phase = |time: f64, guess: f64| {
        if time <= s0 {
            0.0
        } else if time >= s1 {
            1.0
        } else {
            curve.phase_near(time, guess)
        }
    };
    // Panels from the upper end back: each as wide as its distance from `te` allows.
    let (mut b, mut u_b) = (hi, phase(hi, (hi - s0) / (s1 - s0)));
    let mut sum = [0.0; 2];
    while b > lo {
        let width = (narrowest + GROWTH * (te - b)).clamp(narrowest, widest);
        let a = (b - width).max(lo);
        let u_a = if a <= lo {
            phase(lo, (lo - s0) / (s1 - s0))
        } else {
            phase(a, u_b - width / (s1 - s0))
        };
        let (mid, half) = (0.5 * (u_a + u_b), 0.5 * (u_b - u_a));
        for (x, w) in GL_X.iter().zip(&GL_W) {
            for u in [mid - half * x, mid + half * x] {
                let d = curve.derivatives_at_phase(u);
                let v = f(&d, te - d.t);
                sum[0] += w * half * v[0];
                sum[1] += w * half * v[1];
            }
        }
        (b, u_b) = (a, u_a);
    }
    sum
}

/// The second column of `e^{A t}` for `A = [[0, 1], [−ω², −2ζω]]`, stable for every damping.
#[derive(Clone, Copy, Debug)]
struct ServoKernel {
    sigma: f64,
    /// `ω²(1 − ζ²)`: the square of the damped frequency (negative when overdamped).
    mu: f64,
    /// Slowest decay time and shortest time scale \[s\].
    scales: Scales,
}

impl ServoKernel {
    fn new(omega: f64, zeta: f64) -> ServoKernel {
        let sigma = zeta * omega;
        let mu = omega * omega * (1.0 - zeta * zeta);
        let scales = if mu >= 0.0 {
            Scales {
                slow: 1.0 / sigma,
                fast: 1.0 / omega,
                graded: false,
            }
        } else {
            let delta = (-mu).sqrt();
            // σ − δ = ω²/(σ + δ) without cancellation.
            Scales {
                slow: (sigma + delta) / (omega * omega),
                fast: 1.0 / (sigma + delta),
                graded: true,
            }
        };
        ServoKernel { sigma, mu, scales }
    }

    /// `(Φ₁₂(t), Φ₂₂(t))`: `e^{−σt} S(t)` and `e^{−σt}(C(t) − σ S(t))` with `S = sin(ω_d t)/ω_d`,
    /// `C = cos(ω_d t)` (hyperbolic when overdamped; `S = t`, `C = 1` when critical).
    fn eval(&self, t: f64) -> (f64, f64) {
        let sigma = self.sigma;
        let (es, ec) = if self.mu >= 0.0 {
            let wd = self.mu.sqrt();
            let x = wd * t;
            let (sin, cos) = kinematics::sin_cos(x);
            let sinc = if x.abs() < 1e-4 {
                1.0 - x * x / 6.0
            } else {
                sin / x
            };
            let e = (-sigma * t).exp();
            (e * t * sinc, e * cos)
        } else {
            let delta = (-self.mu).sqrt();
            let x = delta * t;
            if x < 0.1 {
                let x2 = x * x;
                let sinhc =
                    1.0 + x2 / 6.0 * (1.0 + x2 / 20.0 * (1.0 + x2 / 42.0 * (1.0 + x2 / 72.0)));
                let e = (-sigma * t).exp();
                (e * t * sinhc, e * x.cosh())
            } else {
                let slow = (-t / self.scales.slow).exp();
                let fast = (-(sigma + delta) * t).exp();
                ((slow - fast) / (2.0 * delta), 0.5 * (slow + fast))
            }
        };
        (es, ec - sigma * es)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use bezier_traj::JointCurve;

    fn throw_curve() -> JointCurve {
        JointCurve::zero_end_velocity([0.0, 0.12, 0.45, 0.62, 0.85, 1.0], 0.4, -0.3, 1.9, 1.2)
            .unwrap()
            .with_time_scale(0.7)
            .unwrap()
    }

    /// The ODE of `response` integrated by classical RK4 with `steps` steps per second from rest,
    /// with the command evaluated exactly: an independent computation of `(y, ẏ)` at `t`.
    fn rk4(response: Response, tau: f64, curve: &JointCurve, t: f64, steps: usize) -> (f64, f64) {
        let cmd = |s: f64| {
            let st = curve.state_at(s);
            (st.q, st.qd)
        };
        let deriv = |s: f64, y: [f64; 2]| -> [f64; 2] {
            match response {
                Response::Lag { delay } => [(cmd(s - delay).0 - y[0]) / tau, 0.0],
                Response::Servo {
                    omega,
                    zeta,
                    feed_forward,
                } => {
                    let (q, qd) = cmd(s);
                    let a = omega * omega * (q - y[0])
                        + 2.0 * zeta * omega * (feed_forward * qd - y[1]);
                    [y[1], a]
                }
                Response::Exact => unreachable!(),
            }
        };
        let n = ((t * steps as f64).ceil() as usize).max(1);
        let h = t / n as f64;
        let mut y = [curve.start(), 0.0];
        for k in 0..n {
            let s = k as f64 * h;
            let add = |y: [f64; 2], d: [f64; 2], c: f64| [y[0] + c * d[0], y[1] + c * d[1]];
            let k1 = deriv(s, y);
            let k2 = deriv(s + h / 2.0, add(y, k1, h / 2.0));
            let k3 = deriv(s + h / 2.0, add(y, k2, h / 2.0));
            let k4 = deriv(s + h, add(y, k3, h));
            for i in 0..2 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        match response {
            Response::Lag { delay } => (y[0], (cmd(t - delay).0 - y[0]) / tau),
            _ => (y[0], y[1]),
        }
    }

    #[test]
    fn lag_and_servo_agree_with_a_fine_runge_kutta_integration() {
        let curve = throw_curve();
        let motion = JointMotion::Curve(curve.clone());
        let cases = [
            (Response::Lag { delay: 0.0 }, 0.03),
            (Response::Lag { delay: 0.012 }, 0.1),
            (Response::Lag { delay: 0.0 }, 0.004),
            (
                Response::Servo {
                    omega: 40.0,
                    zeta: 0.7,
                    feed_forward: 0.8,
                },
                0.0,
            ),
            (
                Response::Servo {
                    omega: 25.0,
                    zeta: 0.2,
                    feed_forward: 1.0,
                },
                0.0,
            ),
            (
                Response::Servo {
                    omega: 60.0,
                    zeta: 1.0,
                    feed_forward: 0.0,
                },
                0.0,
            ),
            (
                Response::Servo {
                    omega: 30.0,
                    zeta: 3.0,
                    feed_forward: 0.5,
                },
                0.0,
            ),
        ];
        for (response, tau) in cases {
            for t in [0.05, 0.31, 0.52, 0.69, 0.9, 1.6] {
                let (y, yd) = executed(response, tau, &motion, t);
                // RK4 at 20 kHz: its own error is ~1e-11 here (the command's kinks at the ends
                // of the motion limit it to second order across one step).
                let (ry, ryd) = rk4(response, tau, &curve, t, 20_000);
                assert_relative_eq!(y, ry, epsilon = 1e-8);
                assert_relative_eq!(yd, ryd, epsilon = 1e-6);
            }
        }
    }

    #[test]
    fn a_lag_of_a_polynomial_command_matches_the_closed_form() {
        // Equally spaced control times make t(u) = T u, so q(t) is a quintic polynomial and
        // τẏ + y = q has the particular solution y_p = Σ (−τ)ᵐ q⁽ᵐ⁾ plus (q(0) − y_p(0)) e^{−t/τ}.
        let big_t = 0.8;
        let curve =
            JointCurve::zero_end_velocity([0.0, 0.2, 0.4, 0.6, 0.8, 1.0], 0.1, 0.7, -0.5, 1.4)
                .unwrap()
                .with_time_scale(big_t)
                .unwrap();
        let tau = 0.05_f64;
        // Power-basis coefficients of q(t) by fitting the curve at 6 times (exact for a quintic).
        let ts: Vec<f64> = (0..6).map(|k| big_t * k as f64 / 5.0).collect();
        let qs: Vec<f64> = ts.iter().map(|&t| curve.state_at(t).q).collect();
        let a = kinematics::nalgebra::DMatrix::from_fn(6, 6, |i, j| ts[i].powi(j as i32));
        let c = a
            .lu()
            .solve(&kinematics::nalgebra::DVector::from_vec(qs))
            .unwrap();
        let deriv = |c: &[f64]| -> Vec<f64> { (1..c.len()).map(|k| k as f64 * c[k]).collect() };
        let eval = |c: &[f64], t: f64| c.iter().rev().fold(0.0, |acc, &x| acc * t + x);
        let mut ders = vec![c.as_slice().to_vec()];
        for _ in 0..5 {
            let next = deriv(ders.last().unwrap());
            ders.push(next);
        }
        let yp = |t: f64| {
            ders.iter()
                .enumerate()
                .map(|(m, d)| (-tau).powi(m as i32) * eval(d, t))
                .sum::<f64>()
        };
        let motion = JointMotion::Curve(curve.clone());
        for t in [0.1, 0.35, 0.6, 0.79] {
            let exact = yp(t) + (curve.start() - yp(0.0)) * (-t / tau).exp();
            let (y, _) = executed(Response::Lag { delay: 0.0 }, tau, &motion, t);
            assert_relative_eq!(y, exact, epsilon = 1e-10);
        }
    }

    #[test]
    fn responses_settle_at_the_end_and_rest_before_the_start() {
        let curve = throw_curve();
        let motion = JointMotion::Curve(curve.clone());
        let servo = Response::Servo {
            omega: 40.0,
            zeta: 0.7,
            feed_forward: 1.0,
        };
        for (response, tau) in [(Response::Lag { delay: 0.02 }, 0.03), (servo, 0.0)] {
            assert_eq!(executed(response, tau, &motion, -0.1), (curve.start(), 0.0));
            let (y, yd) = executed(response, tau, &motion, 6.0);
            assert_relative_eq!(y, curve.end(), epsilon = 1e-12);
            assert!(yd.abs() < 1e-10);
        }
        // Held joints do not move.
        assert_eq!(
            executed(servo, 0.0, &JointMotion::Constant(0.3), 0.4),
            (0.3, 0.0)
        );
        // A pure delay shifts the command.
        let (y, yd) = executed(Response::Lag { delay: 0.05 }, 0.0, &motion, 0.4);
        let s = curve.state_at(0.35);
        assert_relative_eq!(y, s.q, epsilon = 1e-14);
        assert_relative_eq!(yd, s.qd, epsilon = 1e-13);
    }

    #[test]
    fn the_lag_converges_to_exact_tracking_as_tau_shrinks() {
        // z ≈ −τ q̇ for small τ: the error shrinks linearly.
        let curve = throw_curve();
        let motion = JointMotion::Curve(curve.clone());
        let s = curve.state_at(0.4);
        for tau in [1e-3, 1e-4, 1e-6] {
            let (y, _) = executed(Response::Lag { delay: 0.0 }, tau, &motion, 0.4);
            assert_relative_eq!(
                y - s.q,
                -tau * s.qd,
                epsilon = 2.0 * tau * tau * s.qdd.abs()
            );
        }
    }

    #[test]
    fn the_servo_kernel_is_continuous_across_critical_damping() {
        let t = 0.037;
        let at = |zeta: f64| ServoKernel::new(30.0, zeta).eval(t);
        // A change of ζ by 1e-9 moves the kernel by about 1e-9·ωt·|Φ| ≈ 1e-11: the three
        // branches (underdamped, critical, overdamped) join within that.
        let (a, b, c) = (at(1.0 - 1e-9), at(1.0), at(1.0 + 1e-9));
        for (x, y) in [(a, b), (b, c)] {
            assert_relative_eq!(x.0, y.0, epsilon = 3e-11);
            assert_relative_eq!(x.1, y.1, epsilon = 3e-10);
        }
        // And the overdamped branches (series and exponentials) meet at δt = 0.1 (the change of
        // ζ by 2e-12 moves the kernel by about 3e-14).
        let zeta = (1.0 + (0.1 / (30.0 * t)).powi(2)).sqrt();
        let (lo, hi) = (at(zeta * (1.0 - 1e-12)), at(zeta * (1.0 + 1e-12)));
        assert_relative_eq!(lo.0, hi.0, epsilon = 1e-13);
        assert_relative_eq!(lo.1, hi.1, epsilon = 1e-12);
        // Critical damping in closed form: Φ₁₂ = t e^{−ωt}, Φ₂₂ = (1 − ωt) e^{−ωt}.
        let e = (-30.0 * t).exp();
        assert_relative_eq!(b.0, t * e, epsilon = 1e-15);
        assert_relative_eq!(b.1, (1.0 - 30.0 * t) * e, epsilon = 1e-15);
    }
}
