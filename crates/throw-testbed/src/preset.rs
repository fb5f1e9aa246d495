//! Named truths for the virtual robot: the paper's model exactly, one per catalogue effect at a
//! plausible size for a human-scale robot, a mixture like the paper's robot, and the effects
//! outside the catalogue.

use std::collections::BTreeMap;

use ballistic_fwd::{
    BallOffset, Drag, Effect, FingerSlip, JointOffset, JointRole, ReleaseDelay, Servo,
    ThrowConfiguration, TrackingLag, VisionBias,
};

use crate::error::Error;
use crate::hidden::{BaseSway, HiddenEffect, Wind};
use crate::noise::NoiseModel;
use crate::robot::Truth;

/// Every preset's name: `ideal`, `paper_noise`, one per catalogue effect, `paper_like`, and the
/// two effects outside the catalogue.
pub const PRESET_NAMES: [&str; 13] = [
    "ideal",
    "paper_noise",
    "tracking_lag",
    "servo",
    "joint_offset",
    "release_delay",
    "ball_offset",
    "finger_slip",
    "drag",
    "vision_bias",
    "paper_like",
    "wind",
    "base_sway",
];

/// A named truth with a description of its numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// The preset's name (one of [`PRESET_NAMES`]).
    pub name: &'static str,
    /// What it is, with its numbers.
    pub description: &'static str,
    /// The truth.
    pub truth: Truth,
}

fn tennis_ball(drag_coefficient: f64, magnus_coefficient: f64) -> Drag {
    Drag {
        diameter: 0.067,
        mass: 0.057,
        drag_coefficient,
        air_density: 1.2,
        magnus_coefficient,
    }
}

impl Preset {
    /// The preset `name` for a robot thrown from `source` (joint offsets go to its active and
    /// aiming joints).
    ///
    /// | preset | truth | noise |
    /// |---|---|---|
    /// | `ideal` | the paper's model | none |
    /// | `paper_noise` | the paper's model | the paper's |
    /// | `tracking_lag` | τ = 30 ms on every joint | the paper's |
    /// | `servo` | ω_n = 30 rad/s, ζ = 0.6, velocity feed-forward 0.7 | the paper's |
    /// | `joint_offset` | +0.05, −0.04, +0.03, −0.05, +0.04, −0.03 rad on the active and aiming joints in chain order | the paper's |
    /// | `release_delay` | the hand opens 25 ms late | the paper's |
    /// | `ball_offset` | the ball 2.5 cm off along the tool's z and 1 cm along its y | the paper's |
    /// | `finger_slip` | −5 % speed, tilted 0.04 rad about the tool's y, 0.02 about its z | the paper's |
    /// | `drag` | a tennis ball (6.7 cm, 57 g, C_d 0.55, C_M 0.5) | the paper's |
    /// | `vision_bias` | the ground plane off by (4, −3) cm, turned 0.02 rad, scaled +3 % | the paper's |
    /// | `paper_like` | τ = 40 ms, the hand 30 ms late, the ball 2.2 cm off, −5 % speed at the fingers, a tennis ball's drag, the ground plane off by (5, −5) cm and −7 % | the paper's, with 1 % speed and 0.01 rad direction repeatability |
    /// | `wind` | a 7 m/s crosswind (to the left) on a tennis ball | the paper's |
    /// | `base_sway` | the base pitching at 2.5 Hz, ζ = 0.08, gain 0.25 | the paper's |
    ///
    /// The paper's noise ([`NoiseModel::paper`]) is 14 ms of opening-time jitter and 1 cm of
    /// landing measurement noise.
    pub fn named(name: &str, source: &ThrowConfiguration) -> Result<Preset, Error> {
        let paper = NoiseModel::paper();
        let with = |_: &str, effects: Vec<Effect>| Truth {
            effects,
            hidden: Vec::new(),
            noise: paper,
        };
        let (name, description, truth): (&'static str, &'static str, Truth) = match name {
            "ideal" => (
                "ideal",
                "the paper's model exactly, without noise",
                Truth {
                    noise: NoiseModel::none(),
                    ..Truth::default()
                },
            ),
            "paper_noise" => (
                "paper_noise",
                "the paper's model exactly, with the paper's noise (14 ms jitter, 1 cm measurement)",
                Truth::default(),
            ),
            "tracking_lag" => {
                let d = "every joint lags its command by a first-order lag, τ = 30 ms";
                let lag = TrackingLag {
                    tau: 0.03,
                    joints: BTreeMap::new(),
                    delay: 0.0,
                };
                ("tracking_lag", d, with(d, vec![Effect::TrackingLag(lag)]))
            }
            "servo" => {
                let d = "every joint is a PD servo: ω_n = 30 rad/s, ζ = 0.6, feed-forward 0.7";
                let servo = Servo {
                    omega_n: 30.0,
                    zeta: 0.6,
                    feed_forward: 0.7,
                };
                ("servo", d, with(d, vec![Effect::Servo(servo)]))
            }
            "joint_offset" => {
                let d = "zero offsets of +0.05, −0.04, +0.03, … rad on the moving joints";
                let joints: Vec<&str> = source
                    .joints()
                    .iter()
                    .filter(|j| !matches!(j.role, JointRole::Fixed(_)))
                    .map(|j| j.name.as_str())
                    .collect();
                if joints.is_empty() {
                    return Err(Error::PresetDoesNotFit {
                        preset: name.into(),
                        reason: "the source configuration has no active or aiming joint".into(),
                    });
                }
                const SIZES: [f64; 6] = [0.05, -0.04, 0.03, -0.05, 0.04, -0.03];
                let offsets = joints
                    .iter()
                    .zip(SIZES.iter().cycle())
                    .map(|(j, &v)| (j.to_string(), v))
                    .collect();
                let e = Effect::JointOffset(JointOffset { offsets });
                ("joint_offset", d, with(d, vec![e]))
            }
            "release_delay" => {
                let d = "the hand opens 25 ms after the planned instant";
                let e = Effect::ReleaseDelay(ReleaseDelay { delay: 0.025 });
                ("release_delay", d, with(d, vec![e]))
            }
            "ball_offset" => {
                let d =
                    "the ball sits 2.5 cm off the assumed centre along the tool's z, 1 cm along y";
                let e = Effect::BallOffset(BallOffset {
                    offset: [0.0, 0.01, 0.025],
                });
                ("ball_offset", d, with(d, vec![e]))
            }
            "finger_slip" => {
                let d = "the fingers take 5 % of the speed and tilt the ball 0.04 rad about the tool's y, 0.02 about z";
                let e = Effect::FingerSlip(FingerSlip {
                    speed_change: -0.05,
                    tilt: [0.0, 0.04, 0.02],
                    spin: [0.0; 3],
                });
                ("finger_slip", d, with(d, vec![e]))
            }
            "drag" => {
                let d = "a tennis ball in air: 6.7 cm, 57 g, C_d = 0.55, Magnus C_M = 0.5";
                let e = Effect::Drag(tennis_ball(0.55, 0.5));
                ("drag", d, with(d, vec![e]))
            }
            "vision_bias" => {
                let d = "the camera's ground plane is off by (4, −3) cm, turned 0.02 rad and scaled +3 %";
                let e = Effect::VisionBias(VisionBias {
                    offset: [0.04, -0.03],
                    rotation: 0.02,
                    scale_change: 0.03,
                    camera: None,
                });
                ("vision_bias", d, with(d, vec![e]))
            }
            "paper_like" => {
                let d = "a mixture like the paper's robot: τ = 40 ms, the hand 30 ms late, the ball 2.2 cm off, −5 % speed at the fingers, drag, the ground plane off by (5, −5) cm and −7 %; 14 ms jitter, 1 % speed and 0.01 rad direction repeatability, 1 cm measurement noise";
                let truth = Truth {
                    effects: vec![
                        Effect::TrackingLag(TrackingLag {
                            tau: 0.04,
                            joints: BTreeMap::new(),
                            delay: 0.0,
                        }),
                        Effect::ReleaseDelay(ReleaseDelay { delay: 0.03 }),
                        Effect::BallOffset(BallOffset {
                            offset: [0.0, 0.01, 0.02],
                        }),
                        Effect::FingerSlip(FingerSlip {
                            speed_change: -0.05,
                            tilt: [0.0; 3],
                            spin: [0.0; 3],
                        }),
                        Effect::Drag(tennis_ball(0.55, 0.0)),
                        Effect::VisionBias(VisionBias {
                            offset: [0.05, -0.05],
                            rotation: 0.0,
                            scale_change: -0.07,
                            camera: None,
                        }),
                    ],
                    hidden: Vec::new(),
                    noise: NoiseModel {
                        speed_noise: 0.01,
                        direction_noise: 0.01,
                        ..paper
                    },
                };
                ("paper_like", d, truth)
            }
            "wind" => {
                let d = "a steady 7 m/s crosswind blowing to the left, on a tennis ball (outside the catalogue)";
                let truth = Truth {
                    effects: Vec::new(),
                    hidden: vec![HiddenEffect::Wind(Wind {
                        velocity: [0.0, 7.0],
                        diameter: 0.067,
                        mass: 0.057,
                        drag_coefficient: 0.55,
                    })],
                    noise: paper,
                };
                ("wind", d, truth)
            }
            "base_sway" => {
                let d = "the base pitches under the throw's reaction: 2.5 Hz, ζ = 0.08, gain 0.25 (outside the catalogue)";
                let truth = Truth {
                    effects: Vec::new(),
                    hidden: vec![HiddenEffect::BaseSway(BaseSway {
                        frequency: 2.5,
                        damping: 0.08,
                        gain: 0.25,
                    })],
                    noise: paper,
                };
                ("base_sway", d, truth)
            }
            other => {
                return Err(Error::UnknownPreset {
                    name: other.to_string(),
                    known: PRESET_NAMES.join(", "),
                });
            }
        };
        Ok(Preset {
            name,
            description,
            truth,
        })
    }
}
