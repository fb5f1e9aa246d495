//! The release search (§3): the commanded hand along the trajectory and the instant its speed
//! along the aperture axis peaks, on a refined grid or on the controller's samples.

use bezier_traj::JointMotion;
use kinematics::nalgebra::{Matrix3, Point3, Vector3};
use kinematics::{PointVelocity, forward, point_acceleration, point_velocity};

use crate::error::Error;
use crate::model::{ForwardData, ForwardModel};
use crate::model_config::Differentiation;
use crate::root::brent_root;

/// The hand at one instant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HandSample {
    pub(crate) time: f64,
    pub(crate) position: Vector3<f64>,
    pub(crate) velocity: Vector3<f64>,
    /// The tool's angular velocity.
    pub(crate) angular: Vector3<f64>,
    /// The tool's orientation.
    pub(crate) rotation: Matrix3<f64>,
    pub(crate) axis: Vector3<f64>,
    /// Speed along the aperture axis.
    pub(crate) speed: f64,
    /// Its time derivative (NaN when not computed).
    pub(crate) slope: f64,
}

impl HandSample {
    /// The hand at `time` from the ball's velocity `pv` and the unit aperture axis `axis` in the
    /// tool frame; `slope`: the speed's time derivative, or NaN.
    pub(crate) fn new(time: f64, pv: &PointVelocity, axis: &Vector3<f64>, slope: f64) -> Self {
        let axis = pv.tool.rotation * axis;
        HandSample {
            time,
            position: pv.position.coords,
            velocity: pv.linear,
            angular: pv.angular,
            rotation: pv.tool.rotation,
            axis,
            speed: pv.linear.dot(&axis),
            slope,
        }
    }
}

impl ForwardModel {
    /// The commanded joint states at `time` into `data.q`, `qd`, `qdd` (the release is planned on
    /// the command).
    pub(crate) fn track(&self, data: &mut ForwardData, time: f64) {
        for (i, m) in data.motions.iter().enumerate() {
            let s = match m {
                JointMotion::Curve(c) => {
                    let (t_prev, u_prev) = data.phases[i];
                    let (s, u) = c.state_after(time, t_prev, u_prev);
                    data.phases[i] = (time, u);
                    s
                }
                other => other.state_at(time),
            };
            (data.q[i], data.qd[i], data.qdd[i]) = (s.q, s.qd, s.qdd);
        }
    }

    /// The commanded hand at `time`: joint states, then kinematics (with the acceleration when
    /// `slope`).
    pub(crate) fn hand_at(
        &self,
        data: &mut ForwardData,
        time: f64,
        slope: bool,
    ) -> Result<HandSample, Error> {
        self.track(data, time);
        let ForwardData {
            kin, q, qd, qdd, ..
        } = data;
        let origin = Point3::origin();
        let (pv, s_dot) = if slope {
            let pa = point_acceleration(&self.model, kin, q, qd, qdd, &origin)?;
            let axis = pa.velocity.tool.rotation * self.axis;
            // s' = d/dt (v·a) = a_p·a + v·(ω × a).
            let s_dot =
                pa.linear.dot(&axis) + pa.velocity.linear.dot(&pa.velocity.angular.cross(&axis));
            (pa.velocity, s_dot)
        } else {
            (point_velocity(&self.model, kin, q, qd, &origin)?, f64::NAN)
        };
        Ok(HandSample::new(time, &pv, &self.axis, s_dot))
    }

    /// [`PeakSearch::Refined`].
    pub(crate) fn refined_peak(
        &self,
        data: &mut ForwardData,
        duration: f64,
        per_motion: usize,
    ) -> Result<HandSample, Error> {
        // `per_motion` intervals over the shortest active motion, the same spacing throughout.
        let shortest = data
            .motions
            .iter()
            .filter_map(|m| match m {
                JointMotion::Curve(c) => Some(c.end_time()),
                JointMotion::Constant(_) => None,
            })
            .fold(duration, f64::min);
        let n =
            ((per_motion as f64 * duration / shortest).ceil() as usize).clamp(per_motion, 100_000);
        // Grid times: the uniform grid, plus both sides of every active joint's end, where its
        // acceleration (and so s') jumps: a kink inside an interval could hide a maximum next to
        // a minimum from the sign test.
        let times = &mut data.grid_times;
        times.clear();
        times.extend((0..=n).map(|j| duration * j as f64 / n as f64));
        for m in &data.motions {
            if let JointMotion::Curve(c) = m {
                let e = c.end_time();
                if e > 0.0 && e < duration * (1.0 - 1e-12) {
                    times.extend([e, e + KINK_SIDE]);
                }
            }
        }
        times.sort_unstable_by(f64::total_cmp);
        data.grid.clear();
        let mut best: Option<HandSample> = None;
        for k in 0..data.grid_times.len() {
            let h = self.hand_at(data, data.grid_times[k], true)?;
            data.grid.push((h.time, h.speed, h.slope));
            if best.is_none_or(|b| h.speed > b.speed) {
                best = Some(h);
            }
        }
        let Some(mut best) = best else {
            return Err(Error::NoRelease { peak_speed: 0.0 });
        };
        for j in 0..data.grid.len() - 1 {
            let ((ta, sa, da), (tb, sb, db)) = (data.grid[j], data.grid[j + 1]);
            if !(da > 0.0 && db <= 0.0) {
                continue;
            }
            // First guess: the maximum of the cubic Hermite interpolant of s on the bracket.
            let tg = ta + (tb - ta) * hermite_peak(sa, sb, da * (tb - ta), db * (tb - ta));
            let g = self.hand_at(data, tg, true)?;
            let (lo, hi) = if g.slope > 0.0 {
                ((tg, g.slope), (tb, db))
            } else {
                ((ta, da), (tg, g.slope))
            };
            let mut last = g;
            let mut failure = None;
            let t = brent_root(
                |t| match self.hand_at(data, t, true) {
                    Ok(h) => {
                        last = h;
                        h.slope
                    }
                    Err(e) => {
                        failure.get_or_insert(e);
                        f64::NAN
                    }
                },
                lo,
                hi,
                1e-12,
            );
            if let Some(e) = failure {
                return Err(e);
            }
            let h = if last.time == t {
                last
            } else {
                self.hand_at(data, t, false)?
            };
            if h.speed > best.speed {
                best = h;
            }
        }
        Ok(best)
    }

    /// [`PeakSearch::Sampled`] at `rate` \[Hz\].
    pub(crate) fn sampled_peak(
        &self,
        data: &mut ForwardData,
        duration: f64,
        rate: f64,
        velocity: Differentiation,
    ) -> Result<HandSample, Error> {
        let n = tick_count(duration, rate)?;
        match velocity {
            Differentiation::Jacobian => {
                let mut best = self.hand_at(data, 0.0, false)?;
                for k in 1..n {
                    let h = self.hand_at(data, k as f64 / rate, false)?;
                    if h.speed > best.speed {
                        best = h;
                    }
                }
                Ok(best)
            }
            Differentiation::Differencing => {
                data.points.clear();
                for k in 0..n {
                    self.track(data, k as f64 / rate);
                    let pose = forward(&self.model, &mut data.kin, &data.q)?;
                    let sample = (pose.translation, pose.rotation * self.axis);
                    data.points.push(sample);
                }
                let mut best: Option<HandSample> = None;
                let p = &data.points;
                for k in 0..n {
                    let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n - 1));
                    if lo == hi {
                        continue;
                    }
                    let v = (p[hi].0 - p[lo].0) * (rate / (hi - lo) as f64);
                    let speed = v.dot(&p[k].1);
                    if best.is_none_or(|b| speed > b.speed) {
                        best = Some(HandSample {
                            time: k as f64 / rate,
                            position: p[k].0,
                            velocity: v,
                            angular: Vector3::zeros(),
                            rotation: Matrix3::identity(),
                            axis: p[k].1,
                            speed,
                            slope: f64::NAN,
                        });
                    }
                }
                let mut best = best.ok_or(Error::NoRelease { peak_speed: 0.0 })?;
                // The paper differences positions only; the tool's orientation and angular
                // velocity (for finger slip and spin) come from the model at that instant.
                let exact = self.hand_at(data, best.time, false)?;
                (best.angular, best.rotation) = (exact.angular, exact.rotation);
                Ok(best)
            }
        }
    }
}

/// Where the cubic Hermite interpolant on `[0, 1]` with values `s0`, `s1` and slopes
/// `m0 > 0 ≥ m1` peaks: the root in `[0, 1]` of its derivative `Aτ² + Bτ + C`.
fn hermite_peak(s0: f64, s1: f64, m0: f64, m1: f64) -> f64 {
    let a = 6.0 * (s0 - s1) + 3.0 * (m0 + m1);
    let b = 6.0 * (s1 - s0) - 4.0 * m0 - 2.0 * m1;
    let c = m0;
    let disc = (b * b - 4.0 * a * c).max(0.0);
    // Stable roots q/a and c/q; p'(0) = m0 > 0 ≥ p'(1) = m1, so one lies in [0, 1].
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let tau = [q / a, c / q]
        .into_iter()
        .find(|r| (0.0..=1.0).contains(r))
        .unwrap_or(0.5);
    tau.clamp(1e-3, 1.0 - 1e-3)
}

/// Offset of the grid node just after a joint's end time \[s\]: the right side of its kink.
const KINK_SIDE: f64 = 1e-9;

/// Samples `k / rate` for `k = 0 ..= ceil(T·rate)` (the last at or just past the end), at most
/// [`bezier_traj::MAX_SAMPLES`].
pub(crate) fn tick_count(duration: f64, rate: f64) -> Result<usize, Error> {
    let n = (duration * rate * (1.0 - 1e-12)).ceil() + 1.0;
    if n <= bezier_traj::MAX_SAMPLES as f64 {
        Ok(n as usize)
    } else {
        Err(Error::InvalidSetting {
            what: "samples (duration × rate)",
            value: n,
            reason: "at most bezier_traj::MAX_SAMPLES (10^8): lower the rate",
        })
    }
}
