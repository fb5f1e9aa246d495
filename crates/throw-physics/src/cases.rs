//! The physics robot's study cases: each a family of truths (sizes drawn from the case's seed)
//! with the catalogue names a right diagnosis may give, fixed here before any diagnosis setting
//! was tuned on them (see the crate's README, "Blind seeds").

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim2real::Verdict;

use crate::air::Air;
use crate::error::Error;
use crate::truth::{MountSettings, PhysicsNoise, PhysicsTruth};

/// What a right diagnosis of a case says.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expected {
    /// `none`: the robot is the model, up to noise.
    Nothing,
    /// One of these catalogue effects (or, for a case of two physical effects, one of each
    /// list), identified or confounded among at most three that include it.
    Effects(Vec<Vec<String>>),
    /// `unexplained`: an effect the catalogue does not have.
    Unexplained,
}

/// One case: its truth and what a right diagnosis says.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhysicsCase {
    /// The case's name ([`CASE_NAMES`]).
    pub name: String,
    /// The seed its sizes were drawn from.
    pub seed: u64,
    /// The truth.
    pub truth: PhysicsTruth,
    /// What a right diagnosis says.
    pub expected: Expected,
}

/// Every case: six physical effects alone, two pairs, the noise alone, and two effects the
/// catalogue does not have (a compliant mount, wind).
pub const CASE_NAMES: [&str; 11] = [
    "servo",
    "hand_latency",
    "slow_fingers",
    "ball_seat",
    "air",
    "camera",
    "hand_latency+air",
    "servo+camera",
    "noise",
    "mount",
    "wind",
];

fn names(list: &[&[&str]]) -> Expected {
    Expected::Effects(
        list.iter()
            .map(|l| l.iter().map(|s| s.to_string()).collect())
            .collect(),
    )
}

/// `lo + (hi − lo) u`, `u` uniform.
fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Case `name` at `seed`: the effect's sizes drawn from the seed (the same seed, the same
/// truth), the paper's noise ([`PhysicsNoise::paper`]) on every case.
///
/// | case | physics | right names |
/// |---|---|---|
/// | `servo` | `omega` 50-120 rad/s, `zeta` 0.6-1.2, `feed_forward` 0.5-1 | `servo`, `tracking_lag` |
/// | `hand_latency` | `latency` 10-30 ms | `release_delay` |
/// | `slow_fingers` | `opening_time` 15-40 ms | `release_delay`, `finger_slip` |
/// | `ball_seat` | `seat_offset` each −15…15 mm | `ball_offset` |
/// | `air` | sea-level air ×0.9-1.1 | `drag` |
/// | `camera` | position error each ±3 cm, turn each ±8 mrad, `k₁` ±0.08 | `vision_bias` |
/// | `hand_latency+air` | both | one of each |
/// | `servo+camera` | both | one of each |
/// | `noise` | the noise alone | `none` |
/// | `mount` | 3-8 Hz, damping 0.05-0.3 | `unexplained` |
/// | `wind` | sea-level air and a 1.5-4 m/s horizontal wind | `unexplained` |
pub fn physics_case(name: &str, seed: u64) -> Result<PhysicsCase, Error> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut truth = PhysicsTruth {
        noise: PhysicsNoise::paper(),
        ..PhysicsTruth::default()
    };
    let servo = |t: &mut PhysicsTruth, rng: &mut ChaCha8Rng| {
        t.servo.omega = uniform(rng, 50.0, 120.0);
        t.servo.zeta = uniform(rng, 0.6, 1.2);
        t.servo.feed_forward = uniform(rng, 0.5, 1.0);
    };
    let latency = |t: &mut PhysicsTruth, rng: &mut ChaCha8Rng| {
        t.hand.latency = uniform(rng, 0.01, 0.03);
    };
    let air = |t: &mut PhysicsTruth, rng: &mut ChaCha8Rng| {
        t.air = Air {
            density: Air::sea_level().density * uniform(rng, 0.9, 1.1),
            ..Air::default()
        };
    };
    let camera = |t: &mut PhysicsTruth, rng: &mut ChaCha8Rng| {
        t.camera.position_error = std::array::from_fn(|_| uniform(rng, -0.03, 0.03));
        t.camera.rotation_error = std::array::from_fn(|_| uniform(rng, -0.008, 0.008));
        t.camera.distortion = [uniform(rng, -0.08, 0.08), 0.0];
    };
    let tracking: &[&str] = &["servo", "tracking_lag"];
    let expected = match name {
        "servo" => {
            servo(&mut truth, &mut rng);
            names(&[tracking])
        }
        "hand_latency" => {
            latency(&mut truth, &mut rng);
            names(&[&["release_delay"]])
        }
        "slow_fingers" => {
            truth.hand.opening_time = uniform(&mut rng, 0.015, 0.04);
            names(&[&["release_delay", "finger_slip"]])
        }
        "ball_seat" => {
            truth.hand.seat_offset = std::array::from_fn(|_| uniform(&mut rng, -0.015, 0.015));
            names(&[&["ball_offset"]])
        }
        "air" => {
            air(&mut truth, &mut rng);
            names(&[&["drag"]])
        }
        "camera" => {
            camera(&mut truth, &mut rng);
            names(&[&["vision_bias"]])
        }
        "hand_latency+air" => {
            latency(&mut truth, &mut rng);
            air(&mut truth, &mut rng);
            names(&[&["release_delay"], &["drag"]])
        }
        "servo+camera" => {
            servo(&mut truth, &mut rng);
            camera(&mut truth, &mut rng);
            names(&[tracking, &["vision_bias"]])
        }
        "noise" => Expected::Nothing,
        "mount" => {
            truth.mount = Some(MountSettings {
                frequency_hz: uniform(&mut rng, 3.0, 8.0),
                damping: uniform(&mut rng, 0.05, 0.3),
            });
            Expected::Unexplained
        }
        "wind" => {
            let speed = uniform(&mut rng, 1.5, 4.0);
            let heading = uniform(&mut rng, 0.0, std::f64::consts::TAU);
            truth.air = Air {
                wind: [speed * heading.cos(), speed * heading.sin(), 0.0],
                ..Air::sea_level()
            };
            Expected::Unexplained
        }
        _ => {
            return Err(Error::UnknownCase {
                name: name.to_owned(),
                known: CASE_NAMES.join(", "),
            });
        }
    };
    Ok(PhysicsCase {
        name: name.to_owned(),
        seed,
        truth,
        expected,
    })
}

/// How a verdict's names score against a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Score {
    /// What a right diagnosis says.
    Right,
    /// An effect identified (one, or a pair, named with confidence) that is not the truth's.
    ConfidentWrong,
    /// Anything else: a confounded set without the truth or too large, `none` or
    /// `unexplained` where an effect was there, an effect where there was none.
    Wrong,
}

/// Scores a verdict that names `named` (`Diagnosis::named_effects`) against `expected`.
pub fn score(expected: &Expected, verdict: Verdict, named: &[String]) -> Score {
    let confident = verdict == Verdict::Identified;
    let right = match expected {
        Expected::Nothing => verdict == Verdict::None,
        Expected::Unexplained => verdict == Verdict::Unexplained,
        Expected::Effects(lists) => match verdict {
            // Identified: every physical effect named by one of its names, nothing else.
            Verdict::Identified => {
                named.len() == lists.len()
                    && lists.iter().all(|l| named.iter().any(|n| l.contains(n)))
                    && named.iter().all(|n| lists.iter().any(|l| l.contains(n)))
            }
            // Confounded among at most three that include (for one effect) one right name.
            Verdict::Confounded => {
                lists.len() == 1 && named.len() <= 3 && named.iter().any(|n| lists[0].contains(n))
            }
            Verdict::None | Verdict::Unexplained => false,
        },
    };
    if right {
        Score::Right
    } else if confident {
        Score::ConfidentWrong
    } else {
        Score::Wrong
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_is_built_and_the_same_seed_draws_the_same_truth() {
        for name in CASE_NAMES {
            let a = physics_case(name, 7001).expect("case");
            let b = physics_case(name, 7001).expect("case");
            assert_eq!(a, b);
            a.truth.validate(0.34).expect("valid truth");
        }
        assert_ne!(
            physics_case("servo", 1).expect("case").truth,
            physics_case("servo", 2).expect("case").truth
        );
        assert!(matches!(
            physics_case("gravity", 1),
            Err(Error::UnknownCase { .. })
        ));
    }

    #[test]
    fn scores_follow_the_rules() {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let one = names(&[&["release_delay", "finger_slip"]]);
        assert_eq!(
            score(&one, Verdict::Identified, &s(&["finger_slip"])),
            Score::Right
        );
        assert_eq!(
            score(&one, Verdict::Identified, &s(&["drag"])),
            Score::ConfidentWrong
        );
        assert_eq!(
            score(&one, Verdict::Identified, &s(&["finger_slip", "drag"])),
            Score::ConfidentWrong
        );
        assert_eq!(
            score(
                &one,
                Verdict::Confounded,
                &s(&["drag", "release_delay", "servo"])
            ),
            Score::Right
        );
        assert_eq!(
            score(
                &one,
                Verdict::Confounded,
                &s(&["drag", "release_delay", "servo", "ball_offset"])
            ),
            Score::Wrong
        );
        assert_eq!(score(&one, Verdict::Unexplained, &[]), Score::Wrong);
        let two = names(&[&["release_delay"], &["drag"]]);
        assert_eq!(
            score(&two, Verdict::Identified, &s(&["drag", "release_delay"])),
            Score::Right
        );
        assert_eq!(
            score(&two, Verdict::Identified, &s(&["drag"])),
            Score::ConfidentWrong
        );
        assert_eq!(score(&Expected::Nothing, Verdict::None, &[]), Score::Right);
        assert_eq!(
            score(&Expected::Unexplained, Verdict::Identified, &s(&["drag"])),
            Score::ConfidentWrong
        );
        assert_eq!(
            score(&Expected::Unexplained, Verdict::Unexplained, &[]),
            Score::Right
        );
    }
}
