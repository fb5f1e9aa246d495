//! Effects deliberately outside the catalogue of `ballistic_fwd::Effect`: the testbed's robot can
//! have them, a diagnosis cannot name them. They test whether a diagnosis says "unexplained"
//! rather than naming the least bad catalogue effect.

use ballistic_fwd::{Aerodynamics, PreparedThrow, ReleaseState};
use bezier_traj::JointMotion;
use serde::{Deserialize, Serialize};

use crate::error::{Error, check_range};

/// A steady wind: the ball's drag acts on its velocity relative to the moving air, so the wind
/// carries it along by an amount that grows with its flight time and falls with its speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    /// The air's horizontal velocity (world x, y) \[m/s\], each in `[−15, 15]`.
    pub velocity: [f64; 2],
    /// The ball's diameter \[m\], in `(0, 1]`, used when the truth has no `drag` effect.
    /// Default: 0.067 (a tennis ball).
    #[serde(default = "diameter")]
    pub diameter: f64,
    /// The ball's mass \[kg\], in `(0, 10]`, as `diameter`. Default: 0.057.
    #[serde(default = "mass")]
    pub mass: f64,
    /// The ball's drag coefficient, in `(0, 2]`, as `diameter`. Default: 0.55.
    #[serde(default = "drag_coefficient")]
    pub drag_coefficient: f64,
}

fn diameter() -> f64 {
    0.067
}

fn mass() -> f64 {
    0.057
}

fn drag_coefficient() -> f64 {
    0.55
}

/// A compliant base that sways under the throw's reaction: the robot pitches about the world's
/// y axis through the floor point below it, a damped oscillator driven by the joints' commanded
/// accelerations, `φ̈ + 2ζω φ̇ + ω² φ = κ Σⱼ q̈ⱼ(t)`, from rest. At release the ball's position and
/// velocity are those of the swaying robot: `p' = R_y(φ) p`, `v' = R_y(φ) v + φ̇ ŷ × p'`.
///
/// Where in its oscillation the base is at release depends on the whole motion before it, so the
/// landing error varies from throw to throw in a way no joint offset, lag or delay reproduces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSway {
    /// Natural frequency of the base's pitch \[Hz\], in `[0.5, 20]`.
    pub frequency: f64,
    /// Damping ratio \[-\], in `[0.01, 2]`.
    pub damping: f64,
    /// `κ`: pitch acceleration per unit of summed joint acceleration \[-\], in `[−1, 1]`.
    pub gain: f64,
}

/// An effect outside the catalogue, available only in the testbed; in JSON `{"<name>": {…}}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum HiddenEffect {
    /// A steady wind.
    Wind(Wind),
    /// A compliant, swaying base.
    BaseSway(BaseSway),
}

/// The names of the out-of-catalogue effects.
pub const HIDDEN_NAMES: [&str; 2] = ["wind", "base_sway"];

impl HiddenEffect {
    /// `"wind"` or `"base_sway"`.
    pub fn name(&self) -> &'static str {
        match self {
            HiddenEffect::Wind(_) => "wind",
            HiddenEffect::BaseSway(_) => "base_sway",
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        const WHY: &str = "outside its documented range";
        match self {
            HiddenEffect::Wind(w) => {
                for v in w.velocity {
                    check_range("wind.velocity", v, (-15.0, 15.0), WHY)?;
                }
                check_range("wind.diameter", w.diameter, (1e-4, 1.0), WHY)?;
                check_range("wind.mass", w.mass, (1e-4, 10.0), WHY)?;
                check_range(
                    "wind.drag_coefficient",
                    w.drag_coefficient,
                    (1e-4, 2.0),
                    WHY,
                )
            }
            HiddenEffect::BaseSway(b) => {
                check_range("base_sway.frequency", b.frequency, (0.5, 20.0), WHY)?;
                check_range("base_sway.damping", b.damping, (0.01, 2.0), WHY)?;
                check_range("base_sway.gain", b.gain, (-1.0, 1.0), WHY)
            }
        }
    }
}

impl Wind {
    /// The air of a flight in this wind: the truth's drag when it has one, else this ball's.
    pub(crate) fn air(&self, truth: Option<Aerodynamics>) -> Aerodynamics {
        let mut air = truth.unwrap_or_else(|| {
            let area = std::f64::consts::PI * self.diameter * self.diameter / 4.0;
            Aerodynamics {
                drag: 0.5 * 1.2 * area * self.drag_coefficient / self.mass,
                ..Default::default()
            }
        });
        air.wind = [self.velocity[0], self.velocity[1], 0.0];
        air
    }
}

/// Step of the base's integration \[s\].
const SWAY_STEP: f64 = 5e-4;

impl BaseSway {
    /// The base's pitch and pitch rate `(φ, φ̇)` at `time` \[s\] of a throw: classical
    /// Runge-Kutta at 2 kHz from rest, the forcing sampled from the commanded accelerations.
    pub(crate) fn state_at(&self, motions: &[JointMotion], time: f64) -> (f64, f64) {
        self.integrate(motions, time, SWAY_STEP)
    }

    fn integrate(&self, motions: &[JointMotion], time: f64, step: f64) -> (f64, f64) {
        let omega = std::f64::consts::TAU * self.frequency;
        let forcing = |t: f64| -> f64 {
            self.gain
                * motions
                    .iter()
                    .map(|m| match m {
                        JointMotion::Curve(c) => c.state_at(t).qdd,
                        JointMotion::Constant(_) => 0.0,
                    })
                    .sum::<f64>()
        };
        // The commanded accelerations jump where a curve starts or ends: integrate between those
        // instants, each piece from its own side, so that Runge-Kutta keeps its 4th order.
        let mut breaks: Vec<f64> = motions
            .iter()
            .filter_map(|m| match m {
                JointMotion::Curve(c) => Some([c.start_time(), c.end_time()]),
                JointMotion::Constant(_) => None,
            })
            .flatten()
            .filter(|&t| t > 0.0 && t < time)
            .collect();
        breaks.push(time);
        breaks.sort_by(f64::total_cmp);
        let mut y = (0.0, 0.0);
        let mut a = 0.0;
        for b in breaks {
            let n = ((b - a) / step).ceil() as usize;
            if n == 0 {
                continue;
            }
            let h = (b - a) / n as f64;
            let inside = 1e-12 * (b - a);
            let f = |t: f64, (phi, rate): (f64, f64)| {
                let force = forcing(t.clamp(a + inside, b - inside));
                (
                    rate,
                    force - 2.0 * self.damping * omega * rate - omega * omega * phi,
                )
            };
            for k in 0..n {
                let t = a + k as f64 * h;
                let k1 = f(t, y);
                let k2 = f(t + h / 2.0, (y.0 + h / 2.0 * k1.0, y.1 + h / 2.0 * k1.1));
                let k3 = f(t + h / 2.0, (y.0 + h / 2.0 * k2.0, y.1 + h / 2.0 * k2.1));
                let k4 = f(t + h, (y.0 + h * k3.0, y.1 + h * k3.1));
                y.0 += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                y.1 += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            }
            a = b;
        }
        y
    }

    /// The release state of a throw on the swaying base.
    pub(crate) fn sway(&self, throw: &PreparedThrow, release: &mut ReleaseState) {
        let (phi, rate) = self.state_at(throw.motions(), release.leave_time);
        let (s, c) = phi.sin_cos();
        let turn = |v: [f64; 3]| [c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]];
        let p = turn(release.position);
        let v = turn(release.velocity);
        // ω_b × p with ω_b = (0, φ̇, 0).
        let wp = [rate * p[2], 0.0, -rate * p[0]];
        release.position = p;
        release.velocity = [v[0] + wp[0], v[1] + wp[1], v[2] + wp[2]];
        release.hand_velocity = turn(release.hand_velocity);
        release.aperture_axis = turn(release.aperture_axis);
        release.spin[1] += rate;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use bezier_traj::JointCurve;

    #[test]
    fn a_swaying_base_follows_its_oscillator() {
        // Against the same ODE integrated twenty times finer.
        let curve =
            JointCurve::zero_end_velocity([0.0, 0.2, 0.4, 0.6, 0.8, 1.0], 0.0, 1.0, 2.0, 2.5)
                .unwrap()
                .with_time_scale(0.6)
                .unwrap();
        let motions = [JointMotion::Curve(curve), JointMotion::Constant(0.3)];
        let sway = BaseSway {
            frequency: 3.0,
            damping: 0.1,
            gain: 0.05,
        };
        for t in [0.2, 0.45, 0.9] {
            let (phi, rate) = sway.state_at(&motions, t);
            let (fine_phi, fine_rate) = sway.integrate(&motions, t, SWAY_STEP / 20.0);
            assert_relative_eq!(phi, fine_phi, epsilon = 1e-8);
            assert_relative_eq!(rate, fine_rate, epsilon = 1e-6);
            assert!(phi.abs() > 1e-4 && rate.abs() > 1e-3, "{phi} {rate}");
        }
        // Free oscillation after the motion: the energy decays, never grows.
        let energy = |(p, r): (f64, f64)| r * r + (std::f64::consts::TAU * 3.0 * p).powi(2);
        let (a, b) = (sway.state_at(&motions, 0.7), sway.state_at(&motions, 1.5));
        assert!(energy(b) < energy(a));
        // With no motion there is no sway.
        assert_eq!(
            sway.state_at(&[JointMotion::Constant(0.3)], 0.5),
            (0.0, 0.0)
        );
        assert_relative_eq!(sway.state_at(&motions, 0.0).0, 0.0);
    }

    #[test]
    fn settings_are_checked() {
        let bad = HiddenEffect::BaseSway(BaseSway {
            frequency: 0.0,
            damping: 0.1,
            gain: 0.1,
        });
        assert!(matches!(
            bad.validate(),
            Err(Error::InvalidSetting {
                what: "base_sway.frequency",
                ..
            })
        ));
        let wind: HiddenEffect =
            serde_json::from_str(r#"{"wind": {"velocity": [0.0, 3.0]}}"#).unwrap();
        assert_eq!(wind.name(), "wind");
        wind.validate().unwrap();
        let nan = HiddenEffect::Wind(Wind {
            velocity: [f64::NAN, 0.0],
            diameter: 0.067,
            mass: 0.057,
            drag_coefficient: 0.55,
        });
        assert!(nan.validate().is_err());
    }
}
