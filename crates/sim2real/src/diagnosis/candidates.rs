//! The candidate models a diagnosis fits: each catalogue effect with the parameters landings can
//! tell apart, and its starting points.

use std::collections::BTreeMap;

use ballistic_fwd::{
    BallOffset, Drag, Effect, FingerSlip, JointOffset, ReleaseDelay, Servo, Stage, TrackingLag,
    VisionBias,
};

use super::BallConfig;

/// One effect as a candidate: its instance at neutral size, the parameters fitted (by name
/// suffix after `"<effect>."`), and the starting values of those.
#[derive(Clone, Debug)]
pub(crate) struct Candidate {
    pub(crate) name: &'static str,
    pub(crate) stage: Stage,
    pub(crate) effect: Effect,
    /// Full parameter names fitted.
    pub(crate) free: Vec<String>,
    /// Starting points, one value per free parameter each.
    pub(crate) starts: Vec<Vec<f64>>,
    /// Bounds of the fit for each free parameter, within the catalogue's (`None`: the
    /// catalogue's).
    pub(crate) bounds: Vec<Option<(f64, f64)>>,
    /// Added to the score for being the best of several alike forms (`2 ln m` for one of `m`
    /// joints' offsets: each has prior odds `1/m` of the one-joint hypothesis), 0 otherwise.
    pub(crate) selection: f64,
}

impl Candidate {
    /// `effect` as a candidate fitting `free` (full parameter names) from `start`, within the
    /// catalogue's bounds, with no selection penalty.
    fn form(effect: Effect, free: Vec<String>, start: Vec<f64>) -> Candidate {
        Candidate {
            name: effect.name(),
            stage: effect.stage(),
            bounds: vec![None; free.len()],
            effect,
            free,
            starts: vec![start],
            selection: 0.0,
        }
    }
}

/// The candidate for the effect `name`, fitting offsets of `moving` joints, with `ball` for drag.
/// `None` for a name that is not a catalogue effect.
pub(crate) fn candidate(name: &str, moving: &[String], ball: &BallConfig) -> Option<Candidate> {
    let c = |name: &'static str, effect: Effect, free: &[&str], starts: Vec<Vec<f64>>| Candidate {
        name,
        stage: effect.stage(),
        effect,
        free: free.iter().map(|f| format!("{name}.{f}")).collect(),
        starts,
        bounds: vec![None; free.len()],
        selection: 0.0,
    };
    Some(match name {
        // τ alone: a pure delay looks exactly like an early release (docs/effects.md), and
        // every joint's own time constant is more than 17-40 landings can tell apart (one
        // joint's beside the common one is: `single_joint_lags`).
        "tracking_lag" => c(
            "tracking_lag",
            Effect::TrackingLag(TrackingLag {
                tau: 0.0,
                joints: BTreeMap::new(),
                delay: 0.0,
            }),
            &["tau"],
            vec![vec![0.02]],
        ),
        // Servos of joints that throw: 1-25 Hz, damped enough to be used (lighter damping and
        // stiffer servos cost the response's convolution many more nodes; a servo stiffer than
        // 150 rad/s tracks a throw within a millimetre, and no arm throws with ζ < 0.3).
        "servo" => {
            let mut s = c(
                "servo",
                Effect::Servo(Servo {
                    omega_n: 40.0,
                    zeta: 0.7,
                    feed_forward: 1.0,
                }),
                &["omega_n", "zeta", "feed_forward"],
                vec![vec![30.0, 0.7, 0.8]],
            );
            s.bounds = vec![Some((6.0, 150.0)), Some((0.3, 2.0)), Some((0.0, 1.5))];
            s
        }
        "joint_offset" => {
            if moving.is_empty() {
                return None;
            }
            let offsets = moving.iter().map(|j| (j.clone(), 0.0)).collect();
            let free: Vec<String> = moving.iter().map(|j| format!("offset[{j}]")).collect();
            let refs: Vec<&str> = free.iter().map(String::as_str).collect();
            c(
                "joint_offset",
                Effect::JointOffset(JointOffset { offsets }),
                &refs,
                vec![vec![0.0; moving.len()]],
            )
        }
        "release_delay" => c(
            "release_delay",
            Effect::ReleaseDelay(ReleaseDelay { delay: 0.0 }),
            &["delay"],
            vec![vec![0.0]],
        ),
        "ball_offset" => c(
            "ball_offset",
            Effect::BallOffset(BallOffset { offset: [0.0; 3] }),
            &["x", "y", "z"],
            vec![vec![0.0; 3]],
        ),
        // The tilt about the aperture axis (tool x) does not turn a velocity along it.
        "finger_slip" => c(
            "finger_slip",
            Effect::FingerSlip(FingerSlip {
                speed_change: 0.0,
                tilt: [0.0; 3],
                spin: [0.0; 3],
            }),
            &["speed_change", "tilt_y", "tilt_z"],
            vec![vec![0.0; 3]],
        ),
        "drag" => c(
            "drag",
            Effect::Drag(Drag {
                diameter: ball.diameter,
                mass: ball.mass,
                drag_coefficient: 0.0,
                air_density: ball.air_density,
                magnus_coefficient: 0.0,
            }),
            &["drag_coefficient"],
            vec![vec![0.3]],
        ),
        // The planar calibration error; a camera's pose error maps the plane projectively,
        // which over a bin's range is close to it.
        "vision_bias" => c(
            "vision_bias",
            Effect::VisionBias(VisionBias::default()),
            &["offset_x", "offset_y", "rotation", "scale_change"],
            vec![vec![0.0; 4]],
        ),
        _ => return None,
    })
}

/// One joint's zero offset alone, for each of `moving` (two or more): a single miscalibrated
/// encoder is the common case, and fitting all the moving joints' offsets for it pays the
/// parameter penalty of all of them, so that a slip at the fingers (three parameters) moving
/// the release alike won (a 0.08 rad elbow offset: `finger_slip` in 3 of 5 logs of 17 throws).
/// Each is the `joint_offset` explanation too, and pays for being the best of `m` joints
/// (`selection`: without it, one joint's offset, a parameter that moves every landing a little,
/// joined the weak servo's confounded sets as a third and the servo was named in 16 of 20 logs
/// of 40 throws instead of 19).
pub(crate) fn single_joint_offsets(moving: &[String]) -> Vec<Candidate> {
    per_joint(moving, |j| {
        let effect = Effect::JointOffset(JointOffset {
            offsets: [(j.to_string(), 0.0)].into(),
        });
        (effect, vec![format!("joint_offset.offset[{j}]")], vec![0.0])
    })
}

/// One candidate of `form(joint)` (its effect, free parameters and start) for each of
/// `moving` (none for fewer than two), each paying `2 ln m` for being the best of `m` joints.
fn per_joint(
    moving: &[String],
    form: impl Fn(&str) -> (Effect, Vec<String>, Vec<f64>),
) -> Vec<Candidate> {
    if moving.len() < 2 {
        return Vec::new();
    }
    moving
        .iter()
        .map(|j| {
            let (effect, free, start) = form(j);
            Candidate {
                selection: 2.0 * (moving.len() as f64).ln(),
                ..Candidate::form(effect, free, start)
            }
        })
        .collect()
}

/// One joint lagging otherwise than the others, for each of `moving` (two or more): the common
/// time constant and that joint's own (a heavier link's axis, or one joint's softer gains). The
/// `tracking_lag` explanation too, paying `2 ln m` for being the best of `m` joints as
/// [`single_joint_offsets`] do. (Without them, joints lagging 60, 30 and 10 ms were named a servo
/// at its highest damping or a pair in 10 of 10 logs of 17 and 40 throws; with them
/// `tracking_lag` in 7 of 10.)
pub(crate) fn single_joint_lags(moving: &[String]) -> Vec<Candidate> {
    per_joint(moving, |j| {
        let effect = Effect::TrackingLag(TrackingLag {
            tau: 0.0,
            joints: [(j.to_string(), 0.0)].into(),
            delay: 0.0,
        });
        let free = vec!["tracking_lag.tau".into(), format!("tracking_lag.tau[{j}]")];
        (effect, free, vec![0.02, 0.02])
    })
}

/// The fingers changing the release speed alone (`finger_slip.speed_change`, one parameter): the
/// common slip, and the form whose tilt the landings do not show. The `finger_slip` explanation
/// too, nested in the full form (no selection penalty: the parameter penalty weighs the two).
/// (Fitted only in its three parameters, a 5 % slower release on the UR5's alike throws was
/// named drag with `C_d` 6, a one-parameter slowdown, twice with confidence: right in 3 of 10
/// logs of 40 throws, 6 with this form.)
pub(crate) fn speed_only_slip() -> Candidate {
    let effect = Effect::FingerSlip(FingerSlip {
        speed_change: 0.0,
        tilt: [0.0; 3],
        spin: [0.0; 3],
    });
    Candidate::form(effect, vec!["finger_slip.speed_change".into()], vec![0.0])
}

/// The configured ball's drag at its configured coefficient, nothing fitted: the physics known
/// beforehand, and the `drag` explanation too. (With `C_d` only fitted, a tennis ball's drag, a
/// quarter of the noise floor on the throwbot's landings, paid a parameter's penalty as the
/// slip's speed does: named in 15 of 20 logs of 40 throws, 19 with this form.)
pub(crate) fn ball_drag(ball: &BallConfig) -> Candidate {
    let effect = Effect::Drag(Drag {
        diameter: ball.diameter,
        mass: ball.mass,
        drag_coefficient: ball.drag_coefficient,
        air_density: ball.air_density,
        magnus_coefficient: 0.0,
    });
    Candidate::form(effect, Vec::new(), Vec::new())
}

/// The candidate form `effect` is an instance of (a diagnosis's recommended effect, or one set
/// by hand), with the same parameters free: one joint's offset or own lag for an effect on one
/// joint of `moving`, the speed alone for a slip that neither tilts nor spins, the ball's drag
/// (nothing free) for drag without lift at `ball`'s coefficient, else the effect's catalogue
/// candidate. `None` for a name outside the catalogue.
pub(crate) fn form_of(effect: &Effect, moving: &[String], ball: &BallConfig) -> Option<Candidate> {
    // The per-joint forms come in the order of `moving`.
    let one_joint = |forms: Vec<Candidate>, joint: Option<&String>| {
        let at = moving.iter().position(|m| Some(m) == joint)?;
        forms.into_iter().nth(at)
    };
    let form = match effect {
        Effect::JointOffset(o) if o.offsets.len() == 1 => {
            one_joint(single_joint_offsets(moving), o.offsets.keys().next())
        }
        Effect::TrackingLag(l) if l.joints.len() == 1 => {
            one_joint(single_joint_lags(moving), l.joints.keys().next())
        }
        Effect::FingerSlip(f) if f.tilt == [0.0; 3] && f.spin == [0.0; 3] => {
            Some(speed_only_slip())
        }
        Effect::Drag(d)
            if d.magnus_coefficient == 0.0 && d.drag_coefficient == ball.drag_coefficient =>
        {
            Some(ball_drag(ball))
        }
        _ => None,
    };
    form.or_else(|| candidate(effect.name(), moving, ball))
}

/// What would tell two confounded effects apart, for the report.
pub(crate) fn separating_observation(a: &Candidate, b: &Candidate) -> String {
    use Stage::*;
    let pair =
        |x: Stage, y: Stage| (a.stage == x && b.stage == y) || (a.stage == y && b.stage == x);
    let names = [a.name, b.name];
    let has = |n: &str| names.contains(&n);
    if has("release_delay") && (a.stage == Tracking || b.stage == Tracking) {
        "a release-time measurement (a high-speed camera on the hand) or encoder traces: a \
         tracking lag shows in the joints, a late opening does not"
            .into()
    } else if pair(Tracking, Tracking) {
        "encoder traces of a few throws: a first-order lag and a servo's overshoot differ in the \
         joints' response"
            .into()
    } else if pair(Tracking, Kinematics) || pair(Tracking, Release) {
        "encoder traces (the executed joint motion) and an observation of the release (position \
         and velocity)"
            .into()
    } else if pair(Flight, Measuring) || pair(Release, Measuring) || pair(Kinematics, Measuring) {
        "an observation of the release (position and velocity, e.g. motion capture): with it the \
         landing predicted from the observed release separates the flight and the camera from \
         what happens before"
            .into()
    } else if pair(Release, Flight) || pair(Kinematics, Flight) {
        "an observation of the release (position and velocity): the flight starts from it".into()
    } else {
        "throws that differ more (other release speeds, elevations and flight times) and an \
         observation of the release"
            .into()
    }
}
