//! The flight stage: vacuum projectile in closed form (Eq. 5-7), or with air drag and the Magnus
//! force, integrated to the descending crossing of the bin height.

use serde::{Deserialize, Serialize};

use crate::prediction::FlightState;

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

/// The ball's state in flight: position and velocity.
type State = [f64; 6];

/// Steps per (vacuum-estimated) flight: the step is that flight time over this count.
const STEPS_PER_FLIGHT: f64 = 24.0;
/// Longest flight integrated, in vacuum-estimated flight times (a ball that does not come down
/// by then has no landing).
const MAX_FLIGHTS: f64 = 20.0;

/// The air's action on a ball in flight, per unit mass: `−k_d |u| u + k_m (ω × u)` with `u` the
/// ball's velocity relative to the air.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Aerodynamics {
    /// `k_d = ρ C_d A / 2m` \[1/m\].
    pub drag: f64,
    /// `k_m = ρ C_M A r / 2m` \[-\].
    pub magnus: f64,
    /// The air's velocity \[m/s\] (world frame). The catalogue's `drag` effect has still air;
    /// a wind is for testbeds (the effect a diagnosis is not told of).
    pub wind: [f64; 3],
}

/// Flight with quadratic drag and the Magnus force,
/// `p̈ = −g ẑ − k_d |u| u + k_m (ω × u)`, `u = ṗ − wind`, to the descending crossing of `z = h`;
/// `Err(apex height)` if there is none.
///
/// `spin` = `ω` \[rad/s\] (world frame, constant in flight). Classical Runge-Kutta (4th order)
/// with a fixed step of 1/24 of the vacuum flight time from the same release (so the steps move
/// smoothly with the release state); the crossing is bracketed by the step ends, guessed by the
/// cubic Hermite interpolant of the height and refined by two Newton corrections, each a
/// Runge-Kutta step from the bracket's start. The landing is within 1e-6 m of a converged
/// reference for balls a robot throws (tested: under 0.1 mm in every case). Without drag, Magnus
/// force and wind it is the vacuum flight up to rounding.
pub fn drag_flight(
    position: [f64; 3],
    velocity: [f64; 3],
    spin: [f64; 3],
    air: &Aerodynamics,
    g: f64,
    h: f64,
) -> Result<FlightState, f64> {
    let (k_d, k_m, w) = (air.drag, air.magnus, air.wind);
    let accel = |s: &State| -> [f64; 3] {
        let v = [s[3] - w[0], s[4] - w[1], s[5] - w[2]];
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let m = [
            spin[1] * v[2] - spin[2] * v[1],
            spin[2] * v[0] - spin[0] * v[2],
            spin[0] * v[1] - spin[1] * v[0],
        ];
        [
            -k_d * speed * v[0] + k_m * m[0],
            -k_d * speed * v[1] + k_m * m[1],
            -g - k_d * speed * v[2] + k_m * m[2],
        ]
    };
    let step = |s: &State, dt: f64| -> State {
        let f = |s: &State| -> State {
            let a = accel(s);
            [s[3], s[4], s[5], a[0], a[1], a[2]]
        };
        let add =
            |s: &State, k: &State, c: f64| -> State { std::array::from_fn(|i| s[i] + c * k[i]) };
        let k1 = f(s);
        let k2 = f(&add(s, &k1, dt / 2.0));
        let k3 = f(&add(s, &k2, dt / 2.0));
        let k4 = f(&add(s, &k3, dt));
        std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    // Step size from the vacuum flight (or from the rise time when there is no vacuum landing).
    let vacuum = vacuum_flight(position, velocity, g, h);
    let estimate = match vacuum {
        Ok(f) => f.time,
        Err(_) => 2.0 * velocity[2].abs().max(1.0) / g,
    };
    if estimate.is_nan() || estimate <= 0.0 {
        // Released exactly at the bin height moving down (or a degenerate release).
        return vacuum;
    }
    let dt = estimate / STEPS_PER_FLIGHT;
    let mut s: State = [
        position[0],
        position[1],
        position[2],
        velocity[0],
        velocity[1],
        velocity[2],
    ];
    let mut t = 0.0;
    // The highest point so far: the release point until the ball turns down.
    let mut apex = (0.0, s);
    let mut above = s[2] >= h;
    if !above && s[5] <= 0.0 {
        return Err(s[2]);
    }
    while t < MAX_FLIGHTS * estimate {
        let next = step(&s, dt);
        if s[5] > 0.0 && next[5] <= 0.0 {
            // The apex lies in this step: the maximum of the cubic Hermite interpolant.
            let theta = hermite_root(s[5], next[5], accel(&s)[2] * dt, accel(&next)[2] * dt);
            apex = (t + theta * dt, step(&s, theta * dt));
        }
        if above && next[2] < h {
            let mut theta = hermite_root(s[2] - h, next[2] - h, s[5] * dt, next[5] * dt);
            let mut c = step(&s, theta * dt);
            for _ in 0..2 {
                theta -= (c[2] - h) / (c[5] * dt);
                c = step(&s, theta * dt);
            }
            // The last Newton correction, applied to the state linearly (second order in a
            // correction that is already tiny).
            let dt_c = -(c[2] - h) / c[5];
            let a = accel(&c);
            let impact = [c[0] + c[3] * dt_c, c[1] + c[4] * dt_c, h];
            let ap = apex.1;
            return Ok(FlightState {
                time: t + theta * dt + dt_c,
                apex: [ap[0], ap[1], ap[2]],
                impact,
                impact_velocity: [c[3] + a[0] * dt_c, c[4] + a[1] * dt_c, c[5] + a[2] * dt_c],
            });
        }
        above |= next[2] >= h;
        if !above && next[5] <= 0.0 {
            // Turned down below the bin height without ever reaching it.
            return Err(apex.1[2].max(position[2]));
        }
        s = next;
        t += dt;
    }
    Err(apex.1[2].max(position[2]))
}

/// The root in `[0, 1]` of the cubic Hermite interpolant with end values `f0`, `f1` of opposite
/// signs (`f0·f1 ≤ 0`) and slopes `m0`, `m1` (scaled to the unit interval); Newton's method
/// safeguarded by bisection.
fn hermite_root(f0: f64, f1: f64, m0: f64, m1: f64) -> f64 {
    let p = |x: f64| {
        let (x2, x3) = (x * x, x * x * x);
        let h00 = 2.0 * x3 - 3.0 * x2 + 1.0;
        let h10 = x3 - 2.0 * x2 + x;
        let h01 = -2.0 * x3 + 3.0 * x2;
        let h11 = x3 - x2;
        let d00 = 6.0 * x2 - 6.0 * x;
        let d10 = 3.0 * x2 - 4.0 * x + 1.0;
        let d01 = -6.0 * x2 + 6.0 * x;
        let d11 = 3.0 * x2 - 2.0 * x;
        (
            h00 * f0 + h10 * m0 + h01 * f1 + h11 * m1,
            d00 * f0 + d10 * m0 + d01 * f1 + d11 * m1,
        )
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let rising = f1 > f0;
    let mut x = if f0 != f1 { f0 / (f0 - f1) } else { 0.5 };
    for _ in 0..60 {
        let (v, d) = p(x);
        if v == 0.0 {
            return x;
        }
        if (v < 0.0) != rising {
            hi = x;
        } else {
            lo = x;
        }
        let newton = x - v / d;
        x = if d != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo < 1e-15 || (v / d).abs() < 1e-15 {
            break;
        }
    }
    x.clamp(0.0, 1.0)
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
        // With drag the same: it crosses upward first, then lands on its way down.
        let d = drag_flight(
            [0.0, 0.0, 0.2],
            [1.0, 0.0, 3.0],
            [0.0; 3],
            &still(0.02, 0.0),
            9.81,
            0.34,
        )
        .unwrap();
        assert!(d.time > earlier && d.time < later && d.impact_velocity[2] < 0.0);
    }

    #[test]
    fn a_ball_that_never_reaches_the_bin_height_has_no_landing() {
        // Apex 0.2 + 1/(2·9.81) ≈ 0.251 m < 0.34 m.
        let apex = vacuum_flight([0.0, 0.0, 0.2], [1.0, 0.0, 1.0], 9.81, 0.34).unwrap_err();
        assert_relative_eq!(apex, 0.2 + 1.0 / (2.0 * 9.81), epsilon = 1e-15);
        // Below h and moving down: the crossing lies in the past.
        let apex = vacuum_flight([0.0, 0.0, 0.3], [1.0, 0.0, -1.0], 9.81, 0.34).unwrap_err();
        assert_eq!(apex, 0.3);
        // With drag: the apex is lower still, and reported.
        let k = still(0.02, 0.0);
        let apex = drag_flight([0.0, 0.0, 0.2], [1.0, 0.0, 1.0], [0.0; 3], &k, 9.81, 0.34);
        let apex = apex.unwrap_err();
        assert!(apex < 0.2 + 1.0 / (2.0 * 9.81) && apex > 0.2, "{apex}");
        assert_eq!(
            drag_flight([0.0, 0.0, 0.3], [1.0, 0.0, -1.0], [0.0; 3], &k, 9.81, 0.34).unwrap_err(),
            0.3
        );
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

    fn still(drag: f64, magnus: f64) -> Aerodynamics {
        Aerodynamics {
            drag,
            magnus,
            wind: [0.0; 3],
        }
    }

    /// The same flight by RK4 with tiny steps and bisection on the crossing step: a converged
    /// reference, independent of the step rule and crossing search above.
    fn reference(
        p: [f64; 3],
        v: [f64; 3],
        spin: [f64; 3],
        air: &Aerodynamics,
        g: f64,
        h: f64,
    ) -> [f64; 3] {
        let k = (air.drag, air.magnus);
        let accel = |v: [f64; 3]| {
            let v = [v[0] - air.wind[0], v[1] - air.wind[1], v[2] - air.wind[2]];
            let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let m = [
                spin[1] * v[2] - spin[2] * v[1],
                spin[2] * v[0] - spin[0] * v[2],
                spin[0] * v[1] - spin[1] * v[0],
            ];
            [
                -k.0 * s * v[0] + k.1 * m[0],
                -k.0 * s * v[1] + k.1 * m[1],
                -g - k.0 * s * v[2] + k.1 * m[2],
            ]
        };
        let rk = |x: [f64; 6], dt: f64| -> [f64; 6] {
            let f = |x: [f64; 6]| {
                let a = accel([x[3], x[4], x[5]]);
                [x[3], x[4], x[5], a[0], a[1], a[2]]
            };
            let add = |x: [f64; 6], k: [f64; 6], c: f64| std::array::from_fn(|i| x[i] + c * k[i]);
            let k1 = f(x);
            let k2 = f(add(x, k1, dt / 2.0));
            let k3 = f(add(x, k2, dt / 2.0));
            let k4 = f(add(x, k3, dt));
            std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        };
        let dt = 1e-5;
        let mut x = [p[0], p[1], p[2], v[0], v[1], v[2]];
        loop {
            let next = rk(x, dt);
            if next[2] < h && next[5] < 0.0 {
                let (mut lo, mut hi) = (0.0, dt);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if rk(x, mid)[2] > h {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let c = rk(x, lo);
                return [c[0], c[1], c[2]];
            }
            x = next;
        }
    }

    #[test]
    fn drag_flight_is_within_a_tenth_of_a_millimetre_of_a_converged_reference() {
        // A tennis ball (d 6.7 cm, 57 g, C_d 0.55) and a heavy ball; throws from slow and low
        // to fast and steep, with and without backspin.
        let per_mass = |d: f64, m: f64| 0.5 * 1.2 * std::f64::consts::PI * d * d / 4.0 / m;
        let tennis = per_mass(0.067, 0.057);
        let wind = Aerodynamics {
            wind: [0.5, 2.0, 0.0],
            ..still(0.55 * tennis, 0.0)
        };
        let spun = still(0.55 * tennis, tennis * 0.0335);
        let cases = [
            (
                [0.3, -0.2, 1.3],
                [4.0, 0.5, 2.0],
                [0.0; 3],
                still(0.55 * tennis, 0.0),
            ),
            ([0.3, 0.0, 1.1], [7.5, -1.0, 4.5], [0.0, -60.0, 0.0], spun),
            ([0.1, 0.2, 1.6], [2.0, 0.3, -0.5], [20.0, 0.0, 30.0], spun),
            (
                [0.0, 0.0, 1.2],
                [9.0, 0.0, 6.0],
                [0.0; 3],
                still(0.5 * per_mass(0.1, 0.2), 0.0),
            ),
            ([0.3, -0.2, 1.3], [4.0, 0.5, 2.0], [0.0; 3], wind),
        ];
        let mut worst = 0.0_f64;
        for (p, v, spin, k) in cases {
            let f = drag_flight(p, v, spin, &k, 9.81, 0.34).unwrap();
            let r = reference(p, v, spin, &k, 9.81, 0.34);
            let err = (f.impact[0] - r[0]).hypot(f.impact[1] - r[1]);
            worst = worst.max(err);
            // Drag shortens every throw here.
            let vac = vacuum_flight(p, v, 9.81, 0.34).unwrap();
            if spin == [0.0; 3] && k.wind == [0.0; 3] {
                assert!(f.impact[0] < vac.impact[0]);
            }
        }
        assert!(worst < 1e-4, "worst landing error {worst} m");
        // In fact far below: a tenth of a micrometre.
        assert!(worst < 1e-7, "worst landing error {worst} m");
    }

    #[test]
    fn a_crosswind_carries_the_ball_downwind() {
        let (p, v) = ([0.3, 0.0, 1.3], [4.0, 0.0, 2.0]);
        let calm = drag_flight(p, v, [0.0; 3], &still(0.02, 0.0), 9.81, 0.34).unwrap();
        let air = Aerodynamics {
            wind: [0.0, 3.0, 0.0],
            ..still(0.02, 0.0)
        };
        let windy = drag_flight(p, v, [0.0; 3], &air, 9.81, 0.34).unwrap();
        assert_eq!(calm.impact[1], 0.0);
        assert!(windy.impact[1] > 0.005, "{:?}", windy.impact);
        // A ball moving with the wind feels no drag: a tailwind equal to the horizontal speed
        // makes it fly like a vacuum throw horizontally, with drag only on its vertical speed.
        let tail = Aerodynamics {
            wind: [4.0, 0.0, 0.0],
            ..still(0.02, 0.0)
        };
        let f = drag_flight(p, v, [0.0; 3], &tail, 9.81, 0.34).unwrap();
        assert_relative_eq!(f.impact_velocity[0], 4.0, epsilon = 1e-12);
    }

    #[test]
    fn without_drag_the_integrated_flight_is_the_vacuum_flight() {
        let (p, v) = ([0.3, -0.2, 1.3], [4.0, 0.5, 2.0]);
        let d = drag_flight(p, v, [0.0; 3], &still(0.0, 0.0), 9.81, 0.34).unwrap();
        let f = vacuum_flight(p, v, 9.81, 0.34).unwrap();
        assert_relative_eq!(d.time, f.time, epsilon = 1e-13);
        for k in 0..3 {
            assert_relative_eq!(d.impact[k], f.impact[k], epsilon = 1e-13);
            assert_relative_eq!(d.impact_velocity[k], f.impact_velocity[k], epsilon = 1e-12);
            assert_relative_eq!(d.apex[k], f.apex[k], epsilon = 1e-12);
        }
    }
}
