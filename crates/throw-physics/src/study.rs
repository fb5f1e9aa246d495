//! The diagnosis checked on the physics robot: logs of a case whose truth it is not told, and
//! whether it names it.

use kinematics::Urdf;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim2real::{Diagnosis, DiagnosisConfig, Verdict, diagnose};
use throw_planner::Planner;
use throw_testbed::{CampaignConfig, StudySetup, exploration_logs};

use crate::cases::{PhysicsCase, Score, score};
use crate::error::Error;
use crate::robot::PhysicsRobot;

/// One diagnosis of one physics case's logs, scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhysicsStudyCase {
    /// The case.
    pub case: String,
    /// The case's seed (its truth's sizes).
    pub case_seed: u64,
    /// The logs' seed (the exploration throws and the robot's noise).
    pub seed: u64,
    /// Training throws.
    pub throws: usize,
    /// The verdict.
    pub verdict: Verdict,
    /// The names the verdict gives: the identified effects, or the confounded set.
    pub named: Vec<String>,
    /// The score.
    pub score: Score,
    /// Held-out RMS of the paper's model, with the diagnosed effect, and the noise floor \[m\].
    pub held_out: [f64; 3],
}

/// Diagnoses logs of `setup.throws` training and `setup.test_throws` test throws of the physics
/// robot of `case` — exploration throws around `planner`'s source landing where it takes
/// targets, the robot built from `urdf` and the planner's chain and scene — and scores the
/// verdict. The diagnosis is given the planner's forward model.
pub fn study_physics(
    planner: &Planner,
    urdf: &Urdf,
    case: &PhysicsCase,
    setup: &StudySetup,
    config: &DiagnosisConfig,
) -> Result<(PhysicsStudyCase, Diagnosis), Error> {
    let paper = planner.forward_model();
    let mut robot = PhysicsRobot::new(
        urdf,
        paper.model().clone(),
        paper.config().clone(),
        case.truth.clone(),
    )?;
    if setup.observe {
        robot = robot.with_encoder_trace(500.0)?;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(setup.seed);
    let campaign = CampaignConfig {
        log_release: setup.observe,
        log_encoders: setup.observe,
        ..CampaignConfig::default()
    };
    let logs = exploration_logs(
        planner,
        &robot,
        (setup.throws, setup.test_throws),
        &campaign,
        &mut rng,
    )?;
    let d = diagnose(&logs.train, logs.test.as_ref(), paper, config)?;
    let named = d.named_effects();
    let s = score(&case.expected, d.verdict, &named);
    let case = PhysicsStudyCase {
        case: case.name.clone(),
        case_seed: case.seed,
        seed: setup.seed,
        throws: setup.throws,
        verdict: d.verdict,
        named,
        score: s,
        held_out: [
            d.baseline_held_out_rms,
            d.with_effect_held_out_rms,
            d.noise_floor,
        ],
    };
    Ok((case, d))
}
