//! The forward model's stages (§3, Fig. 4), each with the paper's model as the default.
//!
//! Every stage is an enum of models so that an unmodelled effect (tracking lag, release delay,
//! drag, measurement bias) can be added as a variant of one stage without touching the others;
//! a stage's variants are plain data (serde), so a diagnosis can fit and store them.

use bezier_traj::JointMotion;
use serde::{Deserialize, Serialize};

use crate::config::ReleaseVelocity;
use crate::prediction::FlightState;

/// How the joints follow the commanded trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Tracking {
    /// The paper's model: every joint follows its command exactly.
    #[default]
    Exact,
}

impl Tracking {
    /// Executed joint positions, velocities and accelerations at `time` \[s\]; `phases` carries
    /// each curve's last `(time, phase)` to warm-start the next time inversion.
    pub(crate) fn joint_states(
        &self,
        motions: &[JointMotion],
        phases: &mut [(f64, f64)],
        time: f64,
        (q, qd, qdd): (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        match self {
            Tracking::Exact => {
                for (i, m) in motions.iter().enumerate() {
                    let s = match m {
                        JointMotion::Curve(c) => {
                            let (t_prev, u_prev) = phases[i];
                            let (s, u) = c.state_after(time, t_prev, u_prev);
                            phases[i] = (time, u);
                            s
                        }
                        other => other.state_at(time),
                    };
                    (q[i], qd[i], qdd[i]) = (s.q, s.qd, s.qdd);
                }
            }
        }
    }
}

/// How the ball leaves the hand at the release instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Release {
    /// The paper's model: the ball leaves from the hand's ball centre with the velocity the
    /// configuration's [`crate::ReleaseRule`] gives, at the instant of peak speed along the
    /// aperture axis.
    #[default]
    Ideal,
}

impl Release {
    /// Ball velocity at release from the hand's velocity `v` and unit aperture axis `a`.
    pub(crate) fn ball_velocity(
        &self,
        rule: ReleaseVelocity,
        v: [f64; 3],
        a: [f64; 3],
    ) -> [f64; 3] {
        match self {
            Release::Ideal => match rule {
                ReleaseVelocity::AlongAperture => {
                    let s = dot(&v, &a);
                    [s * a[0], s * a[1], s * a[2]]
                }
                ReleaseVelocity::HandVelocity => v,
            },
        }
    }
}

/// How the ball flies from release to the bin height.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Flight {
    /// The paper's model: projectile motion in vacuum, closed form (Eq. 5-7).
    #[default]
    Vacuum,
}

impl Flight {
    /// The flight from `position` \[m\] with `velocity` \[m/s\] under gravity `g` \[m/s²\] to the
    /// descending crossing of `z = h` \[m\]; `Err(apex height)` if there is none ahead in time.
    pub(crate) fn fly(
        &self,
        position: [f64; 3],
        velocity: [f64; 3],
        g: f64,
        h: f64,
    ) -> Result<FlightState, f64> {
        match self {
            Flight::Vacuum => vacuum_flight(position, velocity, g, h),
        }
    }
}

/// How the landing point is reported (the vision system of §7.2 in a real run).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Measuring {
    /// The paper's model: the landing point is measured exactly.
    #[default]
    Exact,
}

impl Measuring {
    /// The reported landing point from the true crossing `(x, y)` of `z = h` \[m\].
    pub(crate) fn measure(&self, impact: [f64; 2]) -> [f64; 2] {
        match self {
            Measuring::Exact => impact,
        }
    }
}

pub(crate) fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Vacuum projectile flight (Eq. 5) to the descending crossing of `z = h` (Eq. 6-7).
///
/// `0 = z₀ − h + ż₀ t − g t²/2` has the descending root `t = (ż₀ + √(ż₀² + 2g(z₀ − h))) / g`
/// (the root printed in Eq. 6 has a sign/term slip). When `ż₀ < 0` the same root is evaluated as
/// `2(z₀ − h) / (√(…) − ż₀)`, which does not cancel. No real root (the apex stays below `h`) or a
/// negative one (released below `h` moving down) means no landing: `Err(apex height)`.
pub fn vacuum_flight(
    position: [f64; 3],
    velocity: [f64; 3],
    g: f64,
    h: f64,
) -> Result<FlightState, f64> {
    let [x0, y0, z0] = position;
    let [vx, vy, vz] = velocity;
    let (t_apex, apex_height) = if vz > 0.0 {
        (vz / g, z0 + vz * vz / (2.0 * g))
    } else {
        (0.0, z0)
    };
    let dz = z0 - h;
    let disc = vz * vz + 2.0 * g * dz;
    if disc < 0.0 {
        return Err(apex_height);
    }
    let root = disc.sqrt();
    let t = if vz >= 0.0 {
        (vz + root) / g // Eq. (6), descending root
    } else {
        2.0 * dz / (root - vz)
    };
    if t.is_nan() || t < 0.0 {
        return Err(apex_height);
    }
    let at = |t: f64| [x0 + vx * t, y0 + vy * t, z0 + vz * t - 0.5 * g * t * t]; // Eq. (5)
    let [xi, yi, _] = at(t);
    Ok(FlightState {
        time: t,
        apex: at(t_apex),
        impact: [xi, yi, h],
        impact_velocity: [vx, vy, vz - g * t],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn flight_from_a_known_release_matches_eq_5_to_7_solved_by_hand() {
        // z(t) = 1.5 + 2t − 4.905t² = 0.34 → t = (2 + √(4 + 2·9.81·1.16)) / 9.81.
        let (g, h) = (9.81, 0.34);
        let f = vacuum_flight([0.1, -0.2, 1.5], [3.0, 0.5, 2.0], g, h).unwrap();
        let t = (2.0 + (4.0_f64 + 2.0 * 9.81 * 1.16).sqrt()) / 9.81;
        assert_relative_eq!(f.time, t, epsilon = 1e-15);
        assert_relative_eq!(f.impact[0], 0.1 + 3.0 * t, epsilon = 1e-14);
        assert_relative_eq!(f.impact[1], -0.2 + 0.5 * t, epsilon = 1e-14);
        assert_eq!(f.impact[2], h);
        // The crossing really is at z = h, going down.
        let z = 1.5 + 2.0 * t - 0.5 * g * t * t;
        assert_relative_eq!(z, h, epsilon = 1e-13);
        assert!(f.impact_velocity[2] < 0.0);
        // Apex at t = ż₀/g, height z₀ + ż₀²/2g.
        assert_relative_eq!(f.apex[2], 1.5 + 4.0 / (2.0 * g), epsilon = 1e-14);
        assert_relative_eq!(f.apex[0], 0.1 + 3.0 * 2.0 / g, epsilon = 1e-14);
        // Energy is conserved from release to impact.
        let e0 = 0.5 * (9.0 + 0.25 + 4.0) + g * 1.5;
        let v = f.impact_velocity;
        let e1 = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + g * h;
        assert_relative_eq!(e0, e1, epsilon = 1e-12);
    }

    #[test]
    fn released_below_the_bin_the_ball_lands_on_its_way_down() {
        // From z0 = 0.2 < h = 0.34 going up at 3 m/s: both roots are positive; the descending one
        // is the later: 0.2 + 3t − 4.905t² = 0.34.
        let f = vacuum_flight([0.0, 0.0, 0.2], [1.0, 0.0, 3.0], 9.81, 0.34).unwrap();
        let (a, b, c) = (-4.905, 3.0, 0.2 - 0.34);
        let disc: f64 = b * b - 4.0 * a * c;
        let later = (-b - disc.sqrt()) / (2.0 * a);
        let earlier = (-b + disc.sqrt()) / (2.0 * a);
        assert!(earlier > 0.0 && later > earlier);
        assert_relative_eq!(f.time, later, epsilon = 1e-14);
        assert!(f.impact_velocity[2] < 0.0);
    }

    #[test]
    fn a_ball_that_never_reaches_the_bin_height_has_no_landing() {
        // Apex 0.2 + 1/(2·9.81) ≈ 0.251 m < 0.34 m.
        let apex = vacuum_flight([0.0, 0.0, 0.2], [1.0, 0.0, 1.0], 9.81, 0.34).unwrap_err();
        assert_relative_eq!(apex, 0.2 + 1.0 / (2.0 * 9.81), epsilon = 1e-15);
        // Below h and moving down: the crossing lies in the past.
        let apex = vacuum_flight([0.0, 0.0, 0.3], [1.0, 0.0, -1.0], 9.81, 0.34).unwrap_err();
        assert_eq!(apex, 0.3);
    }

    #[test]
    fn thrown_downward_from_above_uses_the_non_cancelling_form() {
        // z0 − h tiny and ż₀ < 0: t ≈ (z0 − h)/|ż₀| without cancellation.
        let f = vacuum_flight([0.0, 0.0, 0.34 + 1e-9], [1.0, 0.0, -5.0], 9.81, 0.34).unwrap();
        let dz: f64 = (0.34 + 1e-9) - 0.34;
        let exact = 2.0 * dz / ((25.0 + 2.0 * 9.81 * dz).sqrt() + 5.0);
        assert_relative_eq!(f.time, exact, max_relative = 1e-14);
        assert_eq!(f.apex[2], 0.34 + 1e-9);
    }
}
