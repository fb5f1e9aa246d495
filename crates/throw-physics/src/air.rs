//! The air the ball flies through: drag from the sphere's Reynolds number, lift from its own spin,
//! the spin's decay, and wind; integrated with fourth-order Runge-Kutta to the bin's plane.
//!
//! How it differs from the catalogue's `drag` effect (`ballistic_fwd::Drag`): the catalogue has
//! a constant drag coefficient and a lift proportional to the spin; here the drag coefficient
//! follows the smooth-sphere curve of Morrison (2013) through the Reynolds number of each
//! instant, the lift coefficient saturates with the spin ratio (Sawicki, Hubbard & Stronge
//! 2003, `C_L = 1 / (2.022 + 0.981 / S)`), the spin decays under the air's torque, and the air
//! may move (wind).

use serde::{Deserialize, Serialize};

use crate::error::{Error, check_range};

/// The air and the ball's aerodynamic size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Air {
    /// Air density \[kg/m³\], in `[0, 2]`. 0: vacuum (no drag, lift or spin decay). Default: 0.
    pub density: f64,
    /// Dynamic viscosity \[Pa·s\], in `[1e-6, 1e-3]`. Default: 1.81e-5 (air at 15 °C).
    pub viscosity: f64,
    /// The wind: the air's velocity in the world frame \[m/s\], each component in `[−15, 15]`.
    /// Default: still air.
    pub wind: [f64; 3],
    /// The spin-decay coefficient `C_τ` of the air's torque against the ball's spin,
    /// `τ = −½ ρ A r² C_τ |u| ω`, in `[0, 0.1]`. Default: 0.012.
    pub spin_decay: f64,
}

impl Default for Air {
    fn default() -> Self {
        Air {
            density: 0.0,
            viscosity: 1.81e-5,
            wind: [0.0; 3],
            spin_decay: 0.012,
        }
    }
}

impl Air {
    /// Still air at sea level (1.225 kg/m³).
    pub fn sea_level() -> Air {
        Air {
            density: 1.225,
            ..Air::default()
        }
    }

    /// Checks every setting's range.
    pub fn validate(&self) -> Result<(), Error> {
        check_range("air.density", self.density, (0.0, 2.0))?;
        check_range("air.viscosity", self.viscosity, (1e-6, 1e-3))?;
        for w in self.wind {
            check_range("air.wind", w, (-15.0, 15.0))?;
        }
        check_range("air.spin_decay", self.spin_decay, (0.0, 0.1))
    }

    /// True when the air does nothing to the ball.
    pub fn is_vacuum(&self) -> bool {
        self.density == 0.0
    }
}

/// The smooth sphere's drag coefficient at Reynolds number `re` (Morrison 2013, valid to 10⁶).
pub fn sphere_drag_coefficient(re: f64) -> f64 {
    if re <= 0.0 {
        return 0.0;
    }
    let a = re / 5.0;
    let b = re / 2.63e5;
    let c = re / 1e6;
    24.0 / re
        + 2.6 * a / (1.0 + a.powf(1.52))
        + 0.411 * b.powf(-7.94) / (1.0 + b.powf(-8.0))
        + 0.25 * c / (1.0 + c)
}

/// The spinning ball's lift coefficient at spin ratio `s = r|ω| / |u|` (Sawicki et al. 2003).
pub fn lift_coefficient(s: f64) -> f64 {
    if s <= 0.0 {
        return 0.0;
    }
    1.0 / (2.022 + 0.981 / s)
}

/// The ball as the air sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ball {
    pub(crate) radius: f64,
    pub(crate) mass: f64,
    /// Moment of inertia about its centre \[kg·m²\].
    pub(crate) inertia: f64,
}

/// The ball's flight state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct State {
    pub(crate) position: [f64; 3],
    pub(crate) velocity: [f64; 3],
    pub(crate) spin: [f64; 3],
}

fn add(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl Air {
    /// The aerodynamic force \[N\] and torque \[N·m\] on `ball` moving at `velocity` spinning at
    /// `spin` through this air.
    pub(crate) fn load(
        &self,
        ball: &Ball,
        velocity: [f64; 3],
        spin: [f64; 3],
    ) -> ([f64; 3], [f64; 3]) {
        if self.is_vacuum() {
            return ([0.0; 3], [0.0; 3]);
        }
        let u = add(velocity, self.wind, -1.0);
        let speed = norm(u);
        if speed == 0.0 {
            return ([0.0; 3], [0.0; 3]);
        }
        let area = std::f64::consts::PI * ball.radius * ball.radius;
        let q = 0.5 * self.density * area * speed;
        let re = self.density * speed * 2.0 * ball.radius / self.viscosity;
        // Drag along −u, |F| = ½ ρ A C_D |u|².
        let drag = q * sphere_drag_coefficient(re);
        let mut force = [-drag * u[0], -drag * u[1], -drag * u[2]];
        let w = norm(spin);
        let mut torque = [0.0; 3];
        if w > 0.0 {
            let s = ball.radius * w / speed;
            // Lift along ω × u, |F| = ½ ρ A C_L |u|².
            let lift = q * lift_coefficient(s) / w;
            force = add(force, cross(spin, u), lift);
            // The air's torque against the spin, |τ| = ½ ρ A r C_M |u| r|ω|.
            let t = q * ball.radius * ball.radius * self.spin_decay;
            torque = [-t * spin[0], -t * spin[1], -t * spin[2]];
        }
        (force, torque)
    }

    /// The state's time derivative under gravity `g` (along −z) and this air.
    fn derivative(&self, ball: &Ball, g: f64, s: &State) -> State {
        let (f, t) = self.load(ball, s.velocity, s.spin);
        State {
            position: s.velocity,
            velocity: [f[0] / ball.mass, f[1] / ball.mass, f[2] / ball.mass - g],
            spin: [
                t[0] / ball.inertia,
                t[1] / ball.inertia,
                t[2] / ball.inertia,
            ],
        }
    }

    /// One fourth-order Runge-Kutta step of `dt`.
    fn step(&self, ball: &Ball, g: f64, s: &State, dt: f64) -> State {
        let shift = |a: &State, d: &State, h: f64| State {
            position: add(a.position, d.position, h),
            velocity: add(a.velocity, d.velocity, h),
            spin: add(a.spin, d.spin, h),
        };
        let k1 = self.derivative(ball, g, s);
        let k2 = self.derivative(ball, g, &shift(s, &k1, dt / 2.0));
        let k3 = self.derivative(ball, g, &shift(s, &k2, dt / 2.0));
        let k4 = self.derivative(ball, g, &shift(s, &k3, dt));
        let combine = |a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]| {
            std::array::from_fn(|i| (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]) * dt / 6.0)
        };
        State {
            position: add(
                s.position,
                combine(k1.position, k2.position, k3.position, k4.position),
                1.0,
            ),
            velocity: add(
                s.velocity,
                combine(k1.velocity, k2.velocity, k3.velocity, k4.velocity),
                1.0,
            ),
            spin: add(s.spin, combine(k1.spin, k2.spin, k3.spin, k4.spin), 1.0),
        }
    }

    /// Flies `start` until its centre comes down through height `h`: the crossing point and its
    /// time after `start`, or `None` when it never comes down through `h` within 10 s (thrown
    /// below the plane and not rising above it, or too high).
    pub(crate) fn fly_to(&self, ball: &Ball, g: f64, start: State, h: f64) -> Option<(State, f64)> {
        const DT: f64 = 1e-3;
        let mut s = start;
        let mut t = 0.0;
        let mut above = s.position[2] > h;
        while t < 10.0 {
            let next = self.step(ball, g, &s, DT);
            let next_above = next.position[2] > h;
            if above && !next_above {
                // Bisection on the step length: RK4 from `s` is accurate on the whole step.
                let (mut lo, mut hi) = (0.0, DT);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if self.step(ball, g, &s, mid).position[2] > h {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let at = self.step(ball, g, &s, hi);
                return Some((at, t + hi));
            }
            above = next_above;
            s = next;
            t += DT;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BALL: Ball = Ball {
        radius: 0.035,
        mass: 0.057,
        inertia: 0.4 * 0.057 * 0.035 * 0.035,
    };

    #[test]
    fn vacuum_flight_lands_where_the_parabola_does() {
        let air = Air::default();
        let start = State {
            position: [0.0, 0.0, 1.0],
            velocity: [3.0, 1.0, 2.0],
            spin: [0.0, 5.0, 0.0],
        };
        let (g, h) = (9.81, 0.34);
        let (end, t) = air.fly_to(&BALL, g, start, h).expect("comes down");
        // z(t) = 1 + 2t − g t²/2 = h.
        let tt = (2.0 + (4.0 + 2.0 * g * (1.0 - h)).sqrt()) / g;
        assert!((t - tt).abs() < 1e-12, "{t} vs {tt}");
        assert!((end.position[0] - 3.0 * tt).abs() < 1e-10);
        assert!((end.position[1] - tt).abs() < 1e-10);
        assert!((end.position[2] - h).abs() < 1e-10);
    }

    #[test]
    fn drag_coefficient_follows_the_sphere_curve() {
        // Stokes' law at low Re; the subcritical plateau near 0.4-0.5; the drag crisis past 3e5.
        assert!((sphere_drag_coefficient(0.01) * 0.01 / 24.0 - 1.0).abs() < 0.01);
        let plateau = sphere_drag_coefficient(1.3e4);
        assert!((0.38..0.5).contains(&plateau), "{plateau}");
        assert!(sphere_drag_coefficient(5e5) < 0.25);
    }

    #[test]
    fn backspin_lifts_and_drag_shortens() {
        let (g, h) = (9.81, 0.34);
        let throw = |air: &Air, spin: [f64; 3]| {
            let start = State {
                position: [0.0, 0.0, 1.0],
                velocity: [4.0, 0.0, 2.0],
                spin,
            };
            air.fly_to(&BALL, g, start, h)
                .expect("comes down")
                .0
                .position[0]
        };
        let vacuum = throw(&Air::default(), [0.0; 3]);
        let still = throw(&Air::sea_level(), [0.0; 3]);
        // Backspin about −y for a throw along +x: ω × u points up.
        let backspin = throw(&Air::sea_level(), [0.0, -30.0, 0.0]);
        assert!(still < vacuum - 0.02, "drag: {still} vs {vacuum}");
        assert!(backspin > still + 0.01, "lift: {backspin} vs {still}");
    }

    #[test]
    fn a_tail_wind_carries_the_ball() {
        let (g, h) = (9.81, 0.34);
        let start = State {
            position: [0.0, 0.0, 1.0],
            velocity: [4.0, 0.0, 2.0],
            spin: [0.0; 3],
        };
        let still = Air::sea_level();
        let windy = Air {
            wind: [0.0, 3.0, 0.0],
            ..Air::sea_level()
        };
        let a = still.fly_to(&BALL, g, start, h).expect("lands").0;
        let b = windy.fly_to(&BALL, g, start, h).expect("lands").0;
        assert!(a.position[1].abs() < 1e-12);
        assert!(b.position[1] > 0.005, "{}", b.position[1]);
    }
}
