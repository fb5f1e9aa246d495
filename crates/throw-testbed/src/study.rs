//! Checking the diagnosis on withheld-effect data: logs of a virtual robot whose truth the
//! diagnosis is not told, and whether it names the truth.

use ballistic_fwd::{ForwardData, ForwardModel, ThrowConfiguration};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use throw_planner::Planner;

use crate::campaign::CampaignConfig;

use crate::error::Error;
use crate::explore::exploration_logs;
use crate::preset::Preset;
use crate::robot::{Truth, VirtualRobot};
use sim2real::{Diagnosis, DiagnosisConfig, Verdict, diagnose};

/// One diagnosis of one virtual robot's logs, scored against its truth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyCase {
    /// The preset (the truth).
    pub preset: String,
    /// The truth's catalogue effects (empty for the paper's model and for effects outside the
    /// catalogue).
    pub truth: Vec<String>,
    /// Whether the truth has effects outside the catalogue.
    pub hidden: bool,
    /// Training throws.
    pub throws: usize,
    /// The seed.
    pub seed: u64,
    /// The verdict.
    pub verdict: Verdict,
    /// The names the verdict gives: the identified effect, or the confounded set.
    pub named: Vec<String>,
    /// Whether that is right: the truth identified or in a confounded set of at most two; `none`
    /// for no effect; `unexplained` for an effect outside the catalogue.
    pub correct: bool,
    /// The named truth's size (RMS landing shift) over the true effect's, when named.
    pub size_ratio: Option<f64>,
    /// The size's 95 % interval over the true effect's size, when named (whether it holds 1 is
    /// the interval's check; its width is how precisely the log can measure the size).
    #[serde(default)]
    pub size_interval: Option<[f64; 2]>,
    /// Held-out RMS of the paper's model, with the diagnosed effect, and the noise floor \[m\].
    pub held_out: [f64; 3],
    /// RMS over the training throws of how far the truth's catalogue effects move the landing
    /// from the paper's model's (0 without catalogue effects) \[m\]: beside the noise floor, how
    /// visible the truth is in this log.
    #[serde(default)]
    pub true_shift: f64,
}

/// RMS over `configs` of how far the truth's catalogue effects move the landing from the paper's
/// model's.
fn true_shift(
    truth: &ForwardModel,
    paper: &ForwardModel,
    configs: &[ThrowConfiguration],
) -> Result<f64, Error> {
    let (mut a, mut b): (ForwardData, ForwardData) = (truth.make_data(), paper.make_data());
    let mut sum = 0.0;
    for c in configs {
        let t = truth.predict_with(&mut a, c)?.landing;
        let p = paper.predict_with(&mut b, c)?.landing;
        sum += (t[0] - p[0]).powi(2) + (t[1] - p[1]).powi(2);
    }
    Ok((sum / configs.len() as f64).sqrt())
}

/// Whether `a` and `b` name the same effects, in any order.
fn same_names(a: &[String], b: &[String]) -> bool {
    a.len() == b.len() && b.iter().all(|n| a.contains(n))
}

/// The logs of a study case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StudySetup {
    /// Training throws.
    pub throws: usize,
    /// Test throws (0: no test log; the diagnosis validates by leave-one-out).
    pub test_throws: usize,
    /// The seed of the exploration throws and the robot's noise.
    pub seed: u64,
    /// Log the release observations and 500 Hz encoder traces (log version 2).
    pub observe: bool,
}

/// Diagnoses logs of `setup.throws` training and `setup.test_throws` test throws (exploration
/// throws around the planner's source, landing where it takes targets) of the virtual robot
/// `preset` — the planner's robot and scene with the preset's truth — and scores the verdict
/// against its truth. The diagnosis is given the planner's forward model (the paper's).
pub fn study_case(
    planner: &Planner,
    preset: &str,
    setup: &StudySetup,
    config: &DiagnosisConfig,
) -> Result<(StudyCase, Diagnosis), Error> {
    let p = Preset::named(preset, planner.source())?;
    study_truth(planner, preset, &p.truth, setup, config)
}

/// [`study_case`] of any truth (`name` labels the case): effects at other sizes than the
/// presets', other noise, effects outside the catalogue. A catalogue effect counts as named
/// when the verdict gives its name (a truth of two effects: both, identified together).
pub fn study_truth(
    planner: &Planner,
    name: &str,
    truth: &Truth,
    setup: &StudySetup,
    config: &DiagnosisConfig,
) -> Result<(StudyCase, Diagnosis), Error> {
    let paper = planner.forward_model();
    let mut robot =
        VirtualRobot::new(paper.model().clone(), paper.config().clone(), truth.clone())?;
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
    let (train, test, train_c) = (logs.train, logs.test, logs.configurations);
    let d = diagnose(&train, test.as_ref(), paper, config)?;
    let hidden = !truth.hidden.is_empty();
    let truth: Vec<String> = truth.effects.iter().map(|e| e.name().to_string()).collect();
    let named = d.named_effects();
    let correct = if hidden {
        d.verdict == Verdict::Unexplained
    } else if truth.is_empty() {
        d.verdict == Verdict::None
    } else {
        match d.verdict {
            Verdict::Identified => same_names(&named, &truth),
            Verdict::Confounded => {
                named.len() <= 2 && truth.len() == 1 && named.contains(&truth[0])
            }
            _ => false,
        }
    };
    let want = true_shift(robot.forward_model(), paper, &train_c)?;
    let (size_ratio, size_interval) = if correct && !truth.is_empty() {
        let named = d.effects.iter().find(|e| same_names(&e.effects, &truth));
        (
            named.map(|e| e.landing_shift_rms / want),
            named
                .and_then(|e| e.landing_shift_interval)
                .map(|[lo, hi]| [lo / want, hi / want]),
        )
    } else {
        (None, None)
    };
    let case = StudyCase {
        preset: name.to_string(),
        truth,
        hidden,
        throws: setup.throws,
        seed: setup.seed,
        verdict: d.verdict,
        named,
        correct,
        size_ratio,
        size_interval,
        held_out: [
            d.baseline_held_out_rms,
            d.with_effect_held_out_rms,
            d.noise_floor,
        ],
        true_shift: want,
    };
    Ok((case, d))
}
