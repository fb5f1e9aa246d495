//! The diagnosis's pipeline: prepare the log's throws, estimate the noise, fit every candidate,
//! rank them, decide, and measure how far the gap shrinks.

use std::collections::BTreeMap;

use ballistic_fwd::{Effects, ForwardModel, JointRole, Prediction, PreparedThrow, Stage};
use kinematics::nalgebra::DVector;
use rand::SeedableRng;
use throw_planner::{Correction, LogEntry, ResidualCorrection, ResidualForm, ThrowLog};

use super::candidates::{
    Candidate, ball_drag, candidate, separating_observation, single_joint_lags,
    single_joint_offsets, speed_only_slip,
};
use super::fit::{Fit, Prior, Problem, fit, profile_chi2, profile_chi2_each, profile_terms};
use super::golden;
use super::noise::{
    Mat2, apply, check_jitter, estimate, floor, moments, test_excess_sigmas, whitener,
};
use super::observations::{ChainGap, ObservationFit, ReleaseCheck, Releases, Traces, chain_gap};
use super::workspace::{Features, black_box_loo, dependences};
use super::{
    CandidateResult, Diagnosis, DiagnosisConfig, DiagnosisCorrection, Gap, MIN_THROWS, NoiseFloor,
    NoiseParameters, NoiseSource, ResidualPoint, Structure, Verdict, report,
};
use crate::error::Error;

/// Jitter assumed for the first fits when none is configured \[s\] (the paper's, §7.1).
const DEFAULT_JITTER: f64 = 0.014;

/// The throws of a log, prepared.
pub(super) struct Throws {
    pub(super) prepared: Vec<PreparedThrow>,
    pub(super) measured: Vec<[f64; 2]>,
    targets: Vec<[f64; 2]>,
    /// The user's model's plain predictions (no jitter).
    predicted: Vec<[f64; 2]>,
    features: Vec<Features>,
}

pub(super) fn prepare(
    model: &ForwardModel,
    log: &ThrowLog,
    which: &'static str,
) -> Result<Throws, Error> {
    let mut data = model.make_data();
    let n = log.len();
    let mut t = Throws {
        prepared: Vec::with_capacity(n),
        measured: Vec::with_capacity(n),
        targets: Vec::with_capacity(n),
        predicted: Vec::with_capacity(n),
        features: Vec::with_capacity(n),
    };
    for (i, e) in log.entries().iter().enumerate() {
        let wrap = |source: ballistic_fwd::Error| Error::LogEntry {
            log: which,
            entry: i + 1,
            source,
        };
        let p = model.prepare(&mut data, &e.configuration).map_err(wrap)?;
        let pred = model
            .predict_prepared(&mut data, &p, model.effects())
            .map_err(wrap)?;
        t.prepared.push(p);
        t.measured.push(e.measured_landing);
        t.targets.push(e.target);
        t.predicted.push(pred.landing);
        t.features.push(Features::of(&pred));
    }
    Ok(t)
}

/// How far (in the standard deviations of a χ² of its degrees of freedom) a model's χ² of the
/// landings flown from the observed releases may exceed the best model's before the
/// observations contradict it.
const AFTER_RELEASE_SIGMAS: f64 = 3.0;

/// Each throw's expected landing, jitter covariance and jitter bias (expected minus
/// jitter-free landing) under `effects`; a throw that cannot be predicted gets a NaN landing, a
/// huge covariance and no bias.
fn jitter_moments(
    model: &ForwardModel,
    throws: &Throws,
    effects: &Effects,
    sigma_t: f64,
) -> (Vec<[f64; 2]>, Vec<Mat2>, Vec<[f64; 2]>) {
    let mut data = model.make_data();
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for p in &throws.prepared {
        let m = moments(model, &mut data, p, effects, sigma_t);
        let plain = model.predict_prepared(&mut data, p, effects);
        match (m, plain) {
            (Ok(m), Ok(q)) => {
                out.0.push(m.mean);
                out.1.push(m.jitter);
                out.2
                    .push([m.mean[0] - q.landing[0], m.mean[1] - q.landing[1]]);
            }
            _ => {
                out.0.push([f64::NAN; 2]);
                out.1.push([[1.0, 0.0], [0.0, 1.0]]);
                out.2.push([0.0; 2]);
            }
        }
    }
    out
}

/// The joints that move or aim in any logged configuration, in chain order.
pub(super) fn moving_joints(model: &ForwardModel, log: &ThrowLog) -> Vec<String> {
    model
        .model()
        .joints()
        .iter()
        .enumerate()
        .filter(|(k, _)| {
            log.entries().iter().any(|e: &LogEntry| {
                !matches!(e.configuration.joints()[*k].role, JointRole::Fixed(_))
            })
        })
        .map(|(_, j)| j.name().to_string())
        .collect()
}

/// A candidate model ready to fit: the effect set (the user's effects plus the candidates') and
/// the free parameters' indices in it, with their bounds and starting points.
pub(super) struct Model {
    parts: Vec<Candidate>,
    pub(super) effects: Effects,
    pub(super) free: Vec<usize>,
    pub(super) bounds: Vec<(f64, f64)>,
    pub(super) starts: Vec<Vec<f64>>,
    /// What the encoder traces say of the free parameters (a tracking model in a log with
    /// traces).
    prior: Option<Prior>,
}

impl Model {
    pub(super) fn new(base: &ForwardModel, parts: Vec<Candidate>) -> Result<Model, Error> {
        let mut list = base.effects().effects().to_vec();
        list.extend(parts.iter().map(|c| c.effect.clone()));
        let effects = Effects::new(base.model(), list)?;
        let mut free = Vec::new();
        let mut bounds = Vec::new();
        for c in &parts {
            for (name, b) in c.free.iter().zip(&c.bounds) {
                if let Some(i) = effects.parameters().iter().position(|p| &p.name == name) {
                    let p = &effects.parameters()[i];
                    let (lo, hi) = b.unwrap_or((p.lower, p.upper));
                    free.push(i);
                    bounds.push((lo.max(p.lower), hi.min(p.upper)));
                }
            }
        }
        // Starting points: every combination of the parts' starts.
        let mut starts = vec![Vec::new()];
        for c in &parts {
            starts = starts
                .iter()
                .flat_map(|s| {
                    c.starts.iter().map(move |t| {
                        let mut v = s.clone();
                        v.extend_from_slice(t);
                        v
                    })
                })
                .collect();
        }
        Ok(Model {
            parts,
            effects,
            free,
            bounds,
            starts,
            prior: None,
        })
    }

    /// `like` (its parts, unfitted) with `fit` — what an observation says of its free
    /// parameters — as its prior, starting from the observation's values; `None` when the fit
    /// has no values or not finite ones (a degenerate observation says nothing).
    fn with_prior(
        base: &ForwardModel,
        like: &Model,
        fit: ObservationFit,
    ) -> Result<Option<Model>, Error> {
        let finite = fit
            .values
            .iter()
            .chain(fit.information.iter())
            .all(|v| v.is_finite());
        if fit.values.len() != like.free.len() || !finite {
            return Ok(None);
        }
        let mut m = Model::new(base, like.parts.clone())?;
        m.starts = vec![fit.values.clone()];
        m.prior = Some(Prior {
            mean: fit.values,
            information: fit.information,
        });
        Ok(Some(m))
    }

    fn name(&self) -> String {
        self.parts
            .iter()
            .map(|c| c.name)
            .collect::<Vec<_>>()
            .join("+")
    }

    /// Whether one of the parts gives the explanation `c` gives: `c` itself, or for a tracking
    /// model the other one (a joint follows one response, and a lag is a servo's overdamped
    /// limit: when both fit, they are one explanation at two resolutions).
    fn covers(&self, c: &Candidate) -> bool {
        self.parts
            .iter()
            .any(|p| p.name == c.name || (p.stage == Stage::Tracking && c.stage == Stage::Tracking))
    }
}

/// Which models' observation χ² (`dof` degrees of freedom each) is within
/// [`AFTER_RELEASE_SIGMAS`] of its own standard deviation `√(2 dof)` of the best model's, the
/// noise scaled up by what the best model leaves when that is more than `dof` (an observation
/// noisier than configured must not contradict every model but the best).
fn within_observation_noise(chi2: &[f64], dof: usize) -> Vec<bool> {
    let best = chi2.iter().copied().fold(f64::INFINITY, f64::min);
    let scale = (best / dof.max(1) as f64).max(1.0);
    let tolerance = AFTER_RELEASE_SIGMAS * (2.0 * dof as f64).sqrt();
    chi2.iter()
        .map(|&c| (c - best) / scale <= tolerance)
        .collect()
}

/// Fits each single model of one of `stages` again with what an observation says of its
/// parameters (`observe(effects, free, bounds, starts)`, from the model's starts and its fit
/// to the landings) as its prior, in place.
fn refit_observed(
    ctx: &Context<'_>,
    scored: &mut [Scored],
    stages: &[Stage],
    noise: &NoiseParameters,
    observe: impl Fn(&Effects, &[usize], &[(f64, f64)], &[Vec<f64>]) -> Result<ObservationFit, Error>,
) -> Result<(), Error> {
    let mut refits = Vec::new();
    for (k, s) in scored.iter().enumerate() {
        let fitted = !s.model.free.is_empty();
        if s.model.parts.len() != 1 || !stages.contains(&s.model.parts[0].stage) || !fitted {
            continue;
        }
        let mut starts = s.model.starts.clone();
        starts.push(s.free_values());
        let f = observe(&s.model.effects, &s.model.free, &s.model.bounds, &starts)?;
        if let Some(m) = Model::with_prior(ctx.model, &s.model, f)? {
            refits.push((k, m));
        }
    }
    rescore(ctx, scored, refits, noise)
}

/// Scores each `(index, model)` of `refits` under `noise` and puts it in `scored` at its index.
fn rescore(
    ctx: &Context<'_>,
    scored: &mut [Scored],
    refits: Vec<(usize, Model)>,
    noise: &NoiseParameters,
) -> Result<(), Error> {
    let (at, models): (Vec<usize>, Vec<Model>) = refits.into_iter().unzip();
    for (k, s) in at.into_iter().zip(ctx.score_all(models, noise)?) {
        scored[k] = s;
    }
    Ok(())
}

fn whiteners(jitter: &[Mat2], isotropic: f64) -> Vec<Mat2> {
    jitter.iter().map(|j| whitener(j, isotropic)).collect()
}

fn rms(e: &[[f64; 2]]) -> f64 {
    (e.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>() / e.len().max(1) as f64).sqrt()
}

fn chi2(e: &[[f64; 2]], w: &[Mat2]) -> f64 {
    e.iter()
        .zip(w)
        .map(|(e, w)| {
            let f = apply(w, *e);
            f[0] * f[0] + f[1] * f[1]
        })
        .sum()
}

/// A fitted candidate with its held-out residuals.
struct Scored {
    model: Model,
    fit: Fit,
    /// Held-out residuals `m − E[pred]` \[m\] (leave-one-out, or on the test log).
    held_out: Vec<[f64; 2]>,
    /// Held-out `Σ|r|²` of the profiled residuals.
    held_out_chi2: f64,
    score: f64,
    /// Each training throw's expected landing under the jitter at the fitted effects \[m\].
    expected: Vec<[f64; 2]>,
    /// Each training throw's jitter covariance under the fitted effects.
    jitter: Vec<Mat2>,
}

impl Scored {
    fn free_values(&self) -> Vec<f64> {
        self.fit.free.iter().map(|&i| self.fit.values[i]).collect()
    }

    fn fitted_effects(&self) -> Result<Effects, Error> {
        let mut fx = self.model.effects.clone();
        fx.set_values(&self.fit.values)?;
        Ok(fx)
    }

    /// The free parameters fitted at an end of the range searched that is not "no effect" (a
    /// lag of 0, no drag): the log asks for more than this form allows. `effects`: its fitted
    /// effects.
    fn at_bound(&self, effects: &Effects) -> Vec<String> {
        let mut out = Vec::new();
        for (k, &i) in self.fit.free.iter().enumerate() {
            let (p, v) = (&effects.parameters()[i], self.fit.values[i]);
            if let Some(&(lo, hi)) = self.model.bounds.get(k) {
                let edge = 1e-6 * (hi - lo);
                let at = |b: f64| (v - b).abs() <= edge && p.neutral != Some(b);
                if at(lo) || at(hi) {
                    out.push(p.name.clone());
                }
            }
        }
        out
    }

    /// The score the candidates are ranked by: a pair's with Occam's `pair_margin` on top.
    fn ranked(&self, config: &DiagnosisConfig) -> f64 {
        let occam = if self.model.parts.len() > 1 {
            config.pair_margin
        } else {
            0.0
        };
        self.score + occam
    }

    /// A servo alone at its highest damping: nearly a first-order lag, standing in for one
    /// that the lag's form cannot follow (joints lagging unequally).
    fn servo_damped(&self) -> Result<bool, Error> {
        if self.model.parts.len() != 1 || self.model.parts[0].name != "servo" {
            return Ok(false);
        }
        let effects = self.fitted_effects()?;
        let zeta = effects
            .parameters()
            .iter()
            .position(|p| p.name == "servo.zeta");
        Ok(self.at_bound(&effects).iter().any(|n| n == "servo.zeta")
            && zeta.is_some_and(|i| self.fit.values[i] > 1.0))
    }
}

/// Groups of identical configurations, by index, with two or more throws.
fn repeat_groups(log: &ThrowLog) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, e) in log.entries().iter().enumerate() {
        match groups
            .iter_mut()
            .find(|g| log.entries()[g[0]].configuration == e.configuration)
        {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups.retain(|g| g.len() > 1);
    groups
}

/// What the candidates are scored against.
struct Context<'a> {
    model: &'a ForwardModel,
    train: &'a Throws,
    test: Option<&'a Throws>,
    config: &'a DiagnosisConfig,
}

impl Context<'_> {
    fn problem<'p>(&'p self, throws: &'p Throws, noise: &NoiseParameters) -> Problem<'p> {
        Problem {
            model: self.model,
            throws: &throws.prepared,
            measured: &throws.measured,
            sigma_t: noise.release_jitter,
            sigma_m: noise.isotropic,
        }
    }

    /// Fits `m` (each throw with its own opening error, profiled) and scores it on held-out
    /// throws.
    fn score(&self, mut m: Model, noise: &NoiseParameters) -> Result<Scored, Error> {
        let (model, train) = (self.model, self.train);
        let problem = self.problem(train, noise);
        let fit = fit(
            &problem,
            &mut m.effects,
            &m.free,
            &m.bounds,
            &m.starts,
            m.prior.as_ref(),
        );
        let (expected, jitter, _) = jitter_moments(model, train, &m.effects, noise.release_jitter);
        let (held_out, held_out_chi2) = match self.test {
            Some(t) => {
                let (c, _) = profile_chi2(&self.problem(t, noise), &m.effects);
                let (mean, _, _) = jitter_moments(model, t, &m.effects, noise.release_jitter);
                (errors(&t.measured, &mean, None), c)
            }
            None => (
                errors(&train.measured, &expected, Some(&fit.loo_shift)),
                fit.loo_chi2,
            ),
        };
        let selection: f64 = m.parts.iter().map(|c| c.selection).sum();
        let score = held_out_chi2
            + self.config.penalty(train.prepared.len()) * m.free.len() as f64
            + selection;
        Ok(Scored {
            model: m,
            fit,
            held_out,
            held_out_chi2,
            score,
            expected,
            jitter,
        })
    }

    /// [`Context::score`] of each model, in order; in parallel with the `rayon` feature (the
    /// same results: every fit is independent and deterministic).
    fn score_all(&self, models: Vec<Model>, noise: &NoiseParameters) -> Result<Vec<Scored>, Error> {
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            models
                .into_par_iter()
                .map(|m| self.score(m, noise))
                .collect()
        }
        #[cfg(not(feature = "rayon"))]
        {
            models.into_iter().map(|m| self.score(m, noise)).collect()
        }
    }
}

/// The isotropic noise (and, unless `jitter_known`, the jitter) that maximises the likelihood
/// of the log under `effects`, each throw's opening error profiled with the Laplace
/// approximation: `−log p = Σᵢ ½|rᵢ|² + 2 log σ_m + ½ log(1 + σ_t²|∂L/∂δ|²/σ_m²)` (the prior's
/// normalisation is in the last term), the isotropic part at least `floor`. `dof` corrects for the fitted parameters.
fn estimate_noise(
    ctx: &Context<'_>,
    effects: &Effects,
    start: NoiseParameters,
    jitter_known: bool,
    floor: f64,
    fitted: usize,
) -> NoiseParameters {
    let n = ctx.train.prepared.len() as f64;
    let reml = 2.0 * n / (2.0 * n - fitted as f64).max(1.0);
    let mut delta = vec![0.0; ctx.train.prepared.len()];
    let mut nll = |p: NoiseParameters| -> f64 {
        let problem = ctx.problem(ctx.train, &p);
        profile_terms(&problem, effects, &mut delta)
            .iter()
            .map(|&(c, slope2)| {
                let (st, sm) = (p.release_jitter, p.isotropic);
                0.5 * c / reml + 2.0 * sm.ln() + 0.5 * (1.0 + st * st * slope2 / (sm * sm)).ln()
            })
            .sum()
    };
    let mut p = start;
    let rounds = if jitter_known { 1 } else { 3 };
    for _ in 0..rounds {
        let lm = golden(
            |x| {
                nll(NoiseParameters {
                    isotropic: x.exp(),
                    ..p
                })
            },
            floor.max(1e-4).ln(),
            1.0_f64.ln(),
            24,
        );
        p.isotropic = lm.exp().max(floor);
        if !jitter_known {
            p.release_jitter = golden(
                |t| {
                    nll(NoiseParameters {
                        release_jitter: t,
                        ..p
                    })
                },
                1e-4,
                0.1,
                24,
            );
        }
    }
    p
}

/// `m − (p + shift)` per throw (a failed prediction gives a large error).
fn errors(
    measured: &[[f64; 2]],
    predicted: &[[f64; 2]],
    shift: Option<&[[f64; 2]]>,
) -> Vec<[f64; 2]> {
    measured
        .iter()
        .zip(predicted)
        .enumerate()
        .map(|(i, (m, p))| {
            if !p[0].is_finite() {
                return [1e3; 2];
            }
            let d = shift.map_or([0.0; 2], |s| s[i]);
            [m[0] - p[0] - d[0], m[1] - p[1] - d[1]]
        })
        .collect()
}

/// Diagnoses the gap between `model` (the user's forward model; its own effects are kept) and
/// the robot that produced `log`. With `test`, the held-out figures are measured on it (the
/// candidates are fitted on `log` only).
pub fn diagnose(
    log: &ThrowLog,
    test: Option<&ThrowLog>,
    model: &ForwardModel,
    config: &DiagnosisConfig,
) -> Result<Diagnosis, Error> {
    config.validate()?;
    if log.len() < MIN_THROWS {
        return Err(Error::TooFewThrows {
            got: log.len(),
            need: MIN_THROWS,
        });
    }
    if test.is_some_and(ThrowLog::is_empty) {
        return Err(Error::TooFewThrows { got: 0, need: 1 });
    }
    let train = prepare(model, log, "training log")?;
    let test_throws = test.map(|t| prepare(model, t, "test log")).transpose()?;
    let n = train.prepared.len();
    let ctx = Context {
        model,
        train: &train,
        test: test_throws.as_ref(),
        config,
    };
    let measurement = config.noise.measurement_noise;
    let prior_jitter = config.noise.release_jitter.unwrap_or(DEFAULT_JITTER);
    let (_, base_jitter, _) = jitter_moments(model, &train, model.effects(), prior_jitter);

    // The noise floor: repeats (the scatter of one configuration thrown again, no model
    // needed), else the configured jitter and measurement noise.
    let groups = repeat_groups(log);
    let deviations: usize = groups.iter().map(|g| g.len() - 1).sum();
    let (source, mut noise, floor_se) = if deviations >= 6 {
        let (mut e, mut j, mut f) = (Vec::new(), Vec::new(), Vec::new());
        for g in &groups {
            let k = g.len() as f64;
            let mean = [
                g.iter().map(|&i| train.measured[i][0]).sum::<f64>() / k,
                g.iter().map(|&i| train.measured[i][1]).sum::<f64>() / k,
            ];
            for &i in g {
                e.push([
                    train.measured[i][0] - mean[0],
                    train.measured[i][1] - mean[1],
                ]);
                j.push(base_jitter[i]);
                f.push(1.0 - 1.0 / k);
            }
        }
        let (p, se) = estimate(&e, &j, prior_jitter, &f, false, 1e-3);
        (NoiseSource::Repeats, p, se)
    } else {
        let source = if config.noise.release_jitter.is_some() {
            NoiseSource::Configured
        } else {
            NoiseSource::BestModel
        };
        let p = NoiseParameters {
            release_jitter: prior_jitter,
            isotropic: measurement,
        };
        (source, p, [0.0; 2])
    };
    let mut floor_noise = noise;

    // The candidates.
    let moving = moving_joints(model, log);
    let present: Vec<&str> = model.effects().effects().iter().map(|e| e.name()).collect();
    // A tracking model in the user's excludes the other (a joint follows one response).
    let tracked = model
        .effects()
        .effects()
        .iter()
        .any(|e| e.stage() == Stage::Tracking);
    let mut singles: Vec<Candidate> = config
        .candidates
        .iter()
        .filter(|c| !present.contains(&c.as_str()))
        .filter_map(|c| candidate(c, &moving, &config.ball))
        .filter(|c| !(tracked && c.stage == Stage::Tracking))
        .collect();
    if singles.iter().any(|c| c.name == "joint_offset") {
        singles.extend(single_joint_offsets(&moving));
    }
    if singles.iter().any(|c| c.name == "finger_slip") {
        singles.push(speed_only_slip());
    }
    if singles.iter().any(|c| c.name == "drag") {
        singles.push(ball_drag(&config.ball));
    }

    // Pass 1 under the floor's noise: which effect fits best? (Not the servo: its response costs
    // ten times a lag's, and the lag stands in for it here.)
    let mut models = vec![Model::new(model, Vec::new())?];
    for c in singles.iter().filter(|c| c.name != "servo") {
        models.push(Model::new(model, vec![c.clone()])?);
    }
    let pass1 = ctx.score_all(models, &noise)?;
    let best1 = pass1
        .iter()
        .min_by(|a, b| a.score.total_cmp(&b.score))
        .ok_or(Error::Empty { what: "candidates" })?;
    // The isotropic noise the best model leaves (and the jitter, if not known), never below the
    // measurement noise: the noise of pass 2.
    let known = source != NoiseSource::BestModel;
    let left = estimate_noise(
        &ctx,
        &best1.fitted_effects()?,
        noise,
        known,
        noise.isotropic,
        best1.fit.free.len(),
    );
    let best_model_isotropic = left.isotropic;
    if source == NoiseSource::BestModel {
        floor_noise.release_jitter = left.release_jitter;
    }
    noise = left;

    // Pass 2: every single (from its pass-1 optimum), then pairs of the best.
    let mut models = Vec::with_capacity(pass1.len() + 1);
    for s in &pass1 {
        let mut parts = s.model.parts.clone();
        if let Some(c) = parts.first_mut() {
            c.starts = vec![s.free_values()];
        }
        models.push(Model::new(model, parts)?);
    }
    for c in singles.iter().filter(|c| c.name == "servo") {
        models.push(Model::new(model, vec![c.clone()])?);
    }
    let mut scored = ctx.score_all(models, &noise)?;
    let baseline = scored.remove(0);
    scored.sort_by(|a, b| a.score.total_cmp(&b.score));
    // One joint lagging otherwise: tried when a servo at its highest damping, nearly a
    // first-order lag, fits about as well as the best single (it stands in for joints lagging
    // unequally), from the common lag's optimum.
    let mut damped = false;
    for s in &scored {
        if s.score > scored[0].score + config.confounded_margin {
            break;
        }
        damped = damped || s.servo_damped()?;
    }
    if damped && singles.iter().any(|c| c.name == "tracking_lag") {
        let common = scored
            .iter()
            .find(|s| s.model.parts[0].name == "tracking_lag")
            .map(Scored::free_values);
        let lags = single_joint_lags(&moving);
        let mut models = Vec::with_capacity(lags.len());
        for mut c in lags {
            if let Some(&tau) = common.as_ref().and_then(|v| v.first()) {
                c.starts = vec![vec![tau, tau]];
            }
            models.push(Model::new(model, vec![c])?);
        }
        scored.extend(ctx.score_all(models, &noise)?);
        scored.sort_by(|a, b| a.score.total_cmp(&b.score));
    }
    // The servo pairs with nothing: it is the costliest fit and as flexible as a pair already.
    // One form of each effect pairs (the best-scoring: the joints' offsets, or one joint's).
    let mut top: Vec<usize> = Vec::new();
    for (k, s) in scored.iter().enumerate() {
        if top.len() == config.pairs_of_best {
            break;
        }
        let name = s.model.parts[0].name;
        if name != "servo" && !top.iter().any(|&t| scored[t].model.parts[0].name == name) {
            top.push(k);
        }
    }
    let mut pairs = Vec::new();
    for (i, &a) in top.iter().enumerate() {
        for &b in &top[i + 1..] {
            let (sa, sb) = (&scored[a], &scored[b]);
            let (ca, cb) = (&sa.model.parts[0], &sb.model.parts[0]);
            let both_tracking = ca.stage == Stage::Tracking && cb.stage == Stage::Tracking;
            if both_tracking || 2 * (sa.fit.free.len() + sb.fit.free.len()) >= n {
                continue;
            }
            let (mut pa, mut pb) = (ca.clone(), cb.clone());
            pa.starts = vec![sa.free_values()];
            pb.starts = vec![sb.free_values()];
            pairs.push(Model::new(model, vec![pa, pb])?);
        }
    }
    scored.extend(ctx.score_all(pairs, &noise)?);
    // What the observations contradict goes (but never every candidate).
    let traces = Traces::from_log(model, log)?;
    let releases = Releases::from_log(model, log, &ctx.train.prepared, &config.noise)?;
    let chain = chain_gap(model, traces.as_ref(), releases.as_ref())?;
    // The observed release states measure the stages up to the release: each single model of
    // the kinematics or the release is fitted again with what they say of its parameters.
    if let Some(r) = &releases {
        let stages = [Stage::Kinematics, Stage::Release];
        refit_observed(&ctx, &mut scored, &stages, &noise, |e, f, b, s| {
            r.fit(model, e, f, b, s, ReleaseCheck::State)
        })?;
    }
    // After the release: each model's flight and camera, flown from the observed releases, must
    // land the balls where they were measured about as well as the best model's do.
    let after: Vec<f64> = match &releases {
        Some(r) => scored
            .iter()
            .map(|s| Ok(r.chi2(model, &s.fitted_effects()?, ReleaseCheck::Flight)))
            .collect::<Result<_, Error>>()?,
        None => vec![0.0; scored.len()],
    };
    let observed = releases.as_ref().map_or(0, Releases::len);
    let after_ok = within_observation_noise(&after, ReleaseCheck::Flight.dof() * observed);
    // Up to the release: each model's release state at the observed instant must match the
    // observed one about as well as the best model's does. Tracking models are left to the
    // encoder traces: fitted to landings alone, a servo's three parameters miss the observed
    // states though the servo is right.
    let tracking = |s: &Scored| s.model.parts.iter().any(|c| c.stage == Stage::Tracking);
    let up_to: Vec<f64> = match &releases {
        Some(r) => scored
            .iter()
            .map(|s| {
                if tracking(s) {
                    return Ok(f64::INFINITY);
                }
                Ok(r.chi2(model, &s.fitted_effects()?, ReleaseCheck::State))
            })
            .collect::<Result<_, Error>>()?,
        None => vec![0.0; scored.len()],
    };
    let up_to_ok = within_observation_noise(&up_to, ReleaseCheck::State.dof() * observed);
    let agreed: Vec<bool> = scored
        .iter()
        .zip(after_ok.iter().zip(&up_to_ok))
        .map(|(s, (&a, &b))| {
            a && (b || tracking(s))
                && s.model
                    .parts
                    .iter()
                    .all(|c| chain.supports(c.name, c.stage) != Some(false))
        })
        .collect();
    if agreed.iter().any(|&a| a) {
        let mut keep = agreed.iter();
        scored.retain(|_| keep.next().copied().unwrap_or(true));
    }
    // The flights from the observed releases also measure a flight or camera model: each is
    // fitted again with what they say of its parameters added to the landings' likelihood.
    if let Some(r) = &releases {
        let stages = [Stage::Flight, Stage::Measuring];
        refit_observed(&ctx, &mut scored, &stages, &noise, |e, f, b, s| {
            r.fit(model, e, f, b, s, ReleaseCheck::Flight)
        })?;
    }
    // Encoder traces also tell tracking models apart. Each tracking model is fitted to the
    // traces (from its start and from its fit to the landings): one that cannot explain them
    // within twice the best one's RMS (and 1e-4, an encoder's noise) is contradicted by them;
    // one that explains them no better than a model with fewer parameters (a servo's
    // overdamped limit is a lag) adds nothing the traces can see. The others are fitted again
    // with what the traces say of their parameters added to the landings' likelihood: the
    // traces measure a tracking model far better than landings do.
    if let Some(traces) = &traces {
        let mut family: Vec<(usize, ObservationFit, usize)> = Vec::new();
        for (k, s) in scored.iter().enumerate() {
            let c = &s.model.parts[0];
            if s.model.parts.len() != 1 || c.stage != Stage::Tracking {
                continue;
            }
            let mut starts = s.model.starts.clone();
            starts.push(s.free_values());
            let (effects, free, bounds) = (&s.model.effects, &s.model.free, &s.model.bounds);
            let f = traces.fit(model, effects, free, bounds, &starts)?;
            family.push((k, f, free.len()));
        }
        let best = family.iter().map(|f| f.1.rms).fold(f64::INFINITY, f64::min);
        let ranks: Vec<(f64, usize)> = family.iter().map(|f| (f.1.rms, f.2)).collect();
        let (mut dropped, mut kept, mut refits) = (Vec::new(), Vec::new(), Vec::new());
        for (k, fit, p) in family {
            let contradicted = fit.rms > 2.0 * best + 1e-4;
            let superfluous = ranks.iter().any(|g| g.1 < p && g.0 <= 1.1 * fit.rms + 1e-6);
            if contradicted || superfluous {
                dropped.push(k);
                continue;
            }
            kept.push(scored[k].model.parts[0].name);
            if let Some(m) = Model::with_prior(model, &scored[k].model, fit)? {
                refits.push((k, m));
            }
        }
        // An effect goes with its last form (one joint's own lag beside the common one is
        // superfluous where the common lag explains the traces): the pairs with it too.
        let gone: Vec<&str> = dropped
            .iter()
            .map(|&k| scored[k].model.parts[0].name)
            .filter(|n| !kept.contains(n))
            .collect();
        rescore(&ctx, &mut scored, refits, &noise)?;
        let mut k = 0;
        scored.retain(|s| {
            let keep =
                !dropped.contains(&k) && !s.model.parts.iter().any(|c| gone.contains(&c.name));
            k += 1;
            keep
        });
    }
    scored.sort_by(|a, b| a.score.total_cmp(&b.score));
    // Occam: a pair ranks above its better part only if it beats it by `pair_margin`.
    scored.sort_by(|a, b| a.ranked(config).total_cmp(&b.ranked(config)));

    decide(
        &ctx,
        log,
        &groups,
        baseline,
        scored,
        chain,
        Noise {
            source,
            floor: floor_noise,
            floor_se,
            fitted: noise,
            best_model_isotropic,
            base_jitter,
        },
    )
}

/// The noise the verdict works with.
struct Noise {
    source: NoiseSource,
    /// The noise floor's parameters.
    floor: NoiseParameters,
    floor_se: [f64; 2],
    /// The noise pass 2 was fitted with.
    fitted: NoiseParameters,
    best_model_isotropic: f64,
    /// The user's model's jitter covariances at the floor's jitter.
    base_jitter: Vec<Mat2>,
}

/// True when `b` is only a part or an extension of `a` (the same explanation, not a rival; the
/// two tracking models count as one, [`Model::covers`]).
fn nested(a: &Model, b: &Model) -> bool {
    a.parts.iter().all(|c| b.covers(c)) || b.parts.iter().all(|c| a.covers(c))
}

/// The candidates that explain the log as well as the best (within `confounded_margin`, each
/// scored as ranked: a pair with `pair_margin` more) and are
/// other explanations: not the best's parts or extensions, not a single that a better rival
/// already gives (the servo after the lag, or the lag after the servo), and not pairs whose
/// parts are already rivals (a pair of two equal explanations adds none). When the best is a
/// tracking model and nothing else is close, the other tracking model within the margin is the
/// rival: the log cannot tell a lag from a servo then, and encoder traces can.
fn rivals<'s>(scored: &'s [Scored], config: &DiagnosisConfig) -> Vec<&'s Scored> {
    let Some(best) = scored.first() else {
        return Vec::new();
    };
    let within = |s: &&Scored| s.ranked(config) <= best.ranked(config) + config.confounded_margin;
    let others = distinct_rivals(best, scored.iter().skip(1).filter(within));
    if !others.is_empty() || best.model.parts.len() != 1 {
        return others;
    }
    let tracking = |s: &&Scored| {
        s.model.parts.len() == 1
            && s.model.parts[0].stage == Stage::Tracking
            && best.model.parts[0].stage == Stage::Tracking
            && s.model.parts[0].name != best.model.parts[0].name
    };
    scored
        .iter()
        .skip(1)
        .filter(within)
        .find(tracking)
        .into_iter()
        .collect()
}

/// [`rivals`] among `close`, the candidates within the margin of `best` (best first).
fn distinct_rivals<'s>(
    best: &'s Scored,
    close: impl Iterator<Item = &'s Scored>,
) -> Vec<&'s Scored> {
    let mut out: Vec<&Scored> = Vec::new();
    let close = close.filter(|s| !nested(&best.model, &s.model));
    // Singles first, so that a pair of rivals is recognised.
    let (singles, pairs): (Vec<&Scored>, Vec<&Scored>) =
        close.partition(|s| s.model.parts.len() == 1);
    for s in singles {
        if !out.iter().any(|o| nested(&o.model, &s.model)) {
            out.push(s);
        }
    }
    for p in pairs {
        let covered = p
            .model
            .parts
            .iter()
            .any(|c| best.model.covers(c) || out.iter().any(|o| o.model.covers(c)));
        if !covered {
            out.push(p);
        }
    }
    out
}

fn decide(
    ctx: &Context<'_>,
    log: &ThrowLog,
    groups: &[Vec<usize>],
    baseline: Scored,
    scored: Vec<Scored>,
    chain: ChainGap,
    noise: Noise,
) -> Result<Diagnosis, Error> {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let n = train.prepared.len();
    let expected = 2.0 * n as f64;
    let sd = (4.0 * n as f64).sqrt();
    let penalty = config.penalty(n);

    // Does the best effect beat the user's model?
    let best = scored.first();
    let improves = best.is_some_and(|b| baseline.score - b.score > config.none_margin);
    let judged = if improves { best } else { None };
    let (j_jitter, j_fit, j_params) = match judged {
        Some(b) => (&b.jitter, &b.fit, b.fit.free.len()),
        None => (&baseline.jitter, &baseline.fit, 0),
    };
    // Is what it leaves at the noise floor? Its χ² under the floor's noise (each throw's
    // opening error profiled; 2 per throw expected, less the fitted parameters)...
    let judged_effects = match judged {
        Some(b) => b.fitted_effects()?,
        None => baseline.fitted_effects()?,
    };
    let (_, chi2_floor) = profile_chi2(&ctx.problem(train, &noise.floor), &judged_effects);
    let expected = expected - j_params as f64;
    let excess = (chi2_floor - expected) / sd;
    let excess_found = noise.source != NoiseSource::BestModel && excess > config.excess_sigmas;
    // With a test log, the same check on throws the fit never saw, under the floor's noise (or,
    // when the floor is the best model's own, the noise it left on the training log): a model
    // that explains its training throws only where they lie (a crosswind on flights all alike
    // looks like a camera's offset) fails it.
    let test_excess = match ctx.test {
        Some(t) => {
            let judged_noise = match noise.source {
                NoiseSource::BestModel => &noise.fitted,
                _ => &noise.floor,
            };
            let each = profile_chi2_each(&ctx.problem(t, judged_noise), &judged_effects);
            Some(test_excess_sigmas(&each, j_params, n))
        }
        None => None,
    };
    let excess_found = excess_found || test_excess.is_some_and(|e| e > config.excess_sigmas);
    // ...and is there a structure left, that a linear model of the throws' features finds? Both
    // compared as Gaussian residuals, each throw weighted by its jitter's spread.
    let j_expected = match judged {
        Some(b) => &b.expected,
        None => &baseline.expected,
    };
    let features: Vec<Features> = j_expected
        .iter()
        .zip(&train.features)
        .map(|(p, f)| Features {
            landing: if p[0].is_finite() { *p } else { f.landing },
            ..*f
        })
        .collect();
    let w = whiteners(j_jitter, noise.fitted.isotropic);
    let j_residuals = errors(&train.measured, j_expected, None);
    let j_loo = errors(&train.measured, j_expected, Some(&j_fit.loo_shift));
    let model_chi2 = chi2(&j_loo, &w) + penalty * j_params as f64;
    let (bb_chi2, bb_params) = black_box_loo(&features, &j_residuals, &w);
    let bb_score = bb_chi2 + penalty * (j_params + bb_params) as f64;
    let structure_found = model_chi2 - bb_score > config.structure_margin;
    // Does the configured jitter fit what the judged model leaves? (A hand that opens less
    // precisely than configured looks like an effect outside the catalogue; one that opens more
    // precisely hides small effects below a floor set too high.)
    let jitter_check = (noise.source == NoiseSource::Configured).then(|| {
        check_jitter(
            noise.fitted.release_jitter,
            config.noise.measurement_noise,
            j_params,
            |sigma| {
                let (mean, jitter, _) = jitter_moments(model, train, &judged_effects, sigma);
                mean.iter()
                    .zip(&jitter)
                    .zip(&train.measured)
                    .filter(|((p, _), _)| p[0].is_finite() && p[1].is_finite())
                    .map(|((p, j), m)| ([m[0] - p[0], m[1] - p[1]], *j))
                    .unzip()
            },
        )
    });
    let verdict = if excess_found || structure_found {
        Verdict::Unexplained
    } else if !improves {
        Verdict::None
    } else if rivals(&scored, config).is_empty() {
        Verdict::Identified
    } else {
        Verdict::Confounded
    };

    let (confounded_with, separating_observations) = if verdict == Verdict::Confounded {
        let best_model = &scored[0].model;
        let mut names = vec![best_model.name()];
        let mut seps: Vec<String> = Vec::new();
        for r in rivals(&scored, config) {
            names.push(r.model.name());
            let sep = separating_observation(&best_model.parts[0], &r.model.parts[0]);
            if !seps.contains(&sep) {
                seps.push(sep);
            }
        }
        (names, seps)
    } else {
        (Vec::new(), Vec::new())
    };

    // How far it shrinks: the user's model, with the effect, with a correction on top.
    let chosen = match verdict {
        Verdict::None => None,
        _ => scored.first(),
    };
    let baseline_held_out_rms = rms(&baseline.held_out);
    let with_effect_held_out_rms = chosen.map_or(baseline_held_out_rms, |c| rms(&c.held_out));
    let (with_correction_held_out_rms, correction_form) =
        correction_rms(ctx, chosen, log, with_effect_held_out_rms)?;

    let mut results: Vec<CandidateResult> = scored
        .iter()
        .map(|s| result(model, train, s))
        .collect::<Result<_, _>>()?;
    // A form with nothing fitted (the ball's drag at its configured coefficient) is as sure as
    // its assumption: its size's interval is as wide as the log measures it, the same effect
    // fitted, about its own size.
    for (k, s) in scored.iter().enumerate() {
        if s.fit.free.is_empty() && s.model.parts.len() == 1 {
            let name = s.model.parts[0].name;
            let fitted = scored.iter().position(|o| {
                o.model.parts.len() == 1 && o.model.parts[0].name == name && !o.fit.free.is_empty()
            });
            let size = results[k].landing_shift_rms;
            results[k].landing_shift_interval = fitted
                .and_then(|f| results[f].landing_shift_interval.map(|i| (i, &results[f])))
                .map(|([lo, hi], f)| {
                    let at = f.landing_shift_rms;
                    [(size - (at - lo)).max(0.0), size + (hi - at)]
                });
        }
    }
    let floor_jitter = match chosen {
        Some(c) => &c.jitter,
        None => &noise.base_jitter,
    };
    let floor_rms = floor(floor_jitter, noise.floor.isotropic);
    let baseline_residuals: Vec<[f64; 2]> = train
        .measured
        .iter()
        .zip(&train.predicted)
        .map(|(m, p)| [m[0] - p[0], m[1] - p[1]])
        .collect();
    let mut gap = gap(
        train,
        &baseline_residuals,
        NoiseFloor {
            rms: floor_rms,
            uncertainty: floor_uncertainty(&noise.floor, noise.floor_se, floor_jitter),
            parameters: noise.floor,
            source: noise.source,
            best_model_isotropic: noise.best_model_isotropic,
            jitter_check,
        },
    );
    if let Some(c) = chosen {
        for (point, p) in gap.map.iter_mut().zip(&c.expected) {
            point.with_effect = *p;
        }
    }
    let structure = Structure {
        chi2_vs_floor: [chi2_floor, expected],
        excess_sigmas: excess,
        test_excess_sigmas: test_excess,
        black_box_chi2: [model_chi2, bb_score],
        workspace: dependences(&features, &j_residuals),
    };
    // The floor of the held-out throws (the test log's own when there is one: a throw's noise
    // depends on its sensitivity to the opening time).
    let held_out_floor = match ctx.test {
        Some(t) => {
            let effects = match chosen {
                Some(c) => c.fitted_effects()?,
                None => model.effects().clone(),
            };
            let (_, j, _) = jitter_moments(model, t, &effects, noise.floor.release_jitter);
            floor(&j, noise.floor.isotropic)
        }
        None => floor_rms,
    };
    let mut d = Diagnosis {
        verdict,
        effects: results,
        confounded_with,
        separating_observations,
        noise_floor: held_out_floor,
        baseline_held_out_rms,
        with_effect_held_out_rms,
        with_correction_held_out_rms,
        correction_form,
        tested_on_separate_log: ctx.test.is_some(),
        gap,
        chain,
        structure,
        advice: Vec::new(),
    };
    d.advice = report::advice(&d, groups.len());
    Ok(d)
}

/// The noise floor's standard error from the noise parameters' standard errors.
fn floor_uncertainty(p: &NoiseParameters, se: [f64; 2], jitter: &[Mat2]) -> f64 {
    if se == [0.0; 2] {
        return 0.0;
    }
    let f = floor(jitter, p.isotropic);
    let mean_j = jitter.iter().map(|j| j[0][0] + j[1][1]).sum::<f64>() / jitter.len() as f64;
    // floor² = 2σ_m² + mean tr J, tr J ∝ σ_t².
    let a = 2.0 * p.isotropic * se[1];
    let b = if p.release_jitter > 0.0 {
        mean_j / p.release_jitter * se[0]
    } else {
        0.0
    };
    (a * a + b * b).sqrt() / f
}

fn result(model: &ForwardModel, train: &Throws, s: &Scored) -> Result<CandidateResult, Error> {
    let effects = s.fitted_effects()?;
    let dof = (2 * train.prepared.len())
        .saturating_sub(s.fit.free.len())
        .max(1) as f64;
    let inflate = (s.fit.quadratic / dof).max(1.0);
    let (mut parameters, mut interval, mut units) =
        (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
    let mut undetermined = Vec::new();
    let at_bound = s.at_bound(&effects);
    for (k, &i) in s.fit.free.iter().enumerate() {
        let p = &effects.parameters()[i];
        let v = s.fit.values[i];
        parameters.insert(p.name.clone(), v);
        // A parameter the log does not determine could be anywhere in its range.
        let range = if s.fit.identifiable[k] {
            let sd = (s.fit.covariance[(k, k)] * inflate).sqrt();
            [(v - 1.96 * sd).max(p.lower), (v + 1.96 * sd).min(p.upper)]
        } else {
            undetermined.push(p.name.clone());
            [p.lower, p.upper]
        };
        interval.insert(p.name.clone(), range);
        units.insert(p.name.clone(), p.unit.clone());
    }
    // The effect's size: how far it moves the (jitter-free) landings.
    let mut data = model.make_data();
    let mut shifts = Vec::with_capacity(train.prepared.len());
    // ∂ rms / ∂θ = Σᵢ sᵢᵀ Gᵢ / (n rms), for the interval (delta method).
    let mut gradient = DVector::zeros(s.fit.free.len());
    for (i, (p, base)) in train.prepared.iter().zip(&train.predicted).enumerate() {
        if let Ok(q) = model.predict_prepared(&mut data, p, &effects) {
            let d = [q.landing[0] - base[0], q.landing[1] - base[1]];
            shifts.push(d);
            for (c, dc) in d.iter().enumerate() {
                gradient += *dc * s.fit.landing_jacobian.row(2 * i + c).transpose();
            }
        }
    }
    let raw_size = rms(&shifts);
    // Less what the parameters' uncertainty adds to it: a fit to noise has a size too.
    let size = (raw_size.powi(2) - s.fit.landing_variance * inflate)
        .max(0.0)
        .sqrt();
    let size_sd = if raw_size > 0.0 && !shifts.is_empty() {
        gradient /= shifts.len() as f64 * raw_size;
        ((gradient.transpose() * &s.fit.covariance * &gradient)[(0, 0)] * inflate).sqrt()
    } else {
        (s.fit.landing_variance * inflate).sqrt()
    };
    let base = model.effects().effects().len();
    let stages: Vec<Stage> = s.model.parts.iter().map(|c| c.stage).collect();
    Ok(CandidateResult {
        name: s.model.name(),
        stage: stages
            .iter()
            .map(|st| st.name())
            .collect::<Vec<_>>()
            .join("+"),
        parameters,
        interval,
        units,
        undetermined,
        at_bound,
        held_out_rms: rms(&s.held_out),
        effects: s.model.parts.iter().map(|c| c.name.to_string()).collect(),
        stages,
        fitted: effects.effects()[base..].to_vec(),
        held_out_chi2: s.held_out_chi2,
        score: s.score,
        landing_shift_rms: size,
        landing_shift_interval: size_sd
            .is_finite()
            .then(|| [(size - 1.96 * size_sd).max(0.0), size + 1.96 * size_sd]),
    })
}

/// Held-out RMS with the chosen effect and a residual correction trained on its residuals, and
/// the correction's form; `with_effect` is the chosen model's own held-out RMS (the figure when
/// the correction chooses none).
fn correction_rms(
    ctx: &Context<'_>,
    chosen: Option<&Scored>,
    log: &ThrowLog,
    with_effect: f64,
) -> Result<(f64, String), Error> {
    match ctx.config.correction_method {
        DiagnosisCorrection::Residual => residual_correction_rms(ctx, chosen, with_effect),
        DiagnosisCorrection::Network => {
            network_correction_rms(ctx, chosen, log).map(|r| (r, "network".to_string()))
        }
    }
}

/// [`correction_rms`] with `throw_planner::ResidualCorrection`: fitted on the training throws'
/// features with each landing the chosen model's expected one (under the hand's jitter, as the
/// held-out figures are), and applied the same way to the test throws; without a test log, its
/// exact leave-one-out RMS. When it chooses no correction the figure is `with_effect`, the
/// model's own (whose leave-one-out refits the effect too).
fn residual_correction_rms(
    ctx: &Context<'_>,
    chosen: Option<&Scored>,
    with_effect: f64,
) -> Result<(f64, String), Error> {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let effects = match chosen {
        Some(c) => c.fitted_effects()?,
        None => model.effects().clone(),
    };
    let expected = chosen.map_or(&train.predicted, |c| &c.expected);
    let mut data = model.make_data();
    let (mut predicted, mut measured) = (Vec::new(), Vec::new());
    for ((throw, g), m) in train.prepared.iter().zip(expected).zip(&train.measured) {
        if let (Ok(p), true) = (
            model.predict_prepared(&mut data, throw, &effects),
            g[0].is_finite() && g[1].is_finite(),
        ) {
            predicted.push(Prediction { landing: *g, ..p });
            measured.push(*m);
        }
    }
    let c = ResidualCorrection::fit_predicted(&predicted, &measured, &config.residual)?;
    let form = c.form().name().to_string();
    if c.form() == ResidualForm::None {
        return Ok((with_effect, form));
    }
    let Some(t) = ctx.test else {
        let loo = c
            .report()
            .map_or(f64::NAN, |r| r.chosen().leave_one_out_rms);
        return Ok((loo, form));
    };
    let sigma = config.noise.release_jitter.unwrap_or(DEFAULT_JITTER);
    let (mean, _, _) = jitter_moments(model, t, &effects, sigma);
    let mut e = Vec::with_capacity(t.prepared.len());
    for ((throw, g), m) in t.prepared.iter().zip(&mean).zip(&t.measured) {
        let corrected = match model.predict_prepared(&mut data, throw, &effects) {
            Ok(p) if g[0].is_finite() && g[1].is_finite() => {
                c.apply(&Prediction { landing: *g, ..p })
            }
            _ => [f64::INFINITY; 2],
        };
        e.push([m[0] - corrected[0], m[1] - corrected[1]]);
    }
    Ok((rms(&e), form))
}

/// [`correction_rms`] with the paper's network (`throw_planner::Correction`).
fn network_correction_rms(
    ctx: &Context<'_>,
    chosen: Option<&Scored>,
    log: &ThrowLog,
) -> Result<f64, Error> {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let effects = match chosen {
        Some(c) => c.fitted_effects()?,
        None => model.effects().clone(),
    };
    let predicted = chosen.map_or(&train.predicted, |c| &c.expected);
    // The log's throws with the chosen model's predictions (a failed prediction is left out).
    let entries: Vec<LogEntry> = log
        .entries()
        .iter()
        .zip(predicted)
        .filter(|(_, p)| p[0].is_finite() && p[1].is_finite())
        .map(|(e, p)| LogEntry {
            predicted_landing: *p,
            ..e.clone()
        })
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(config.seed);
    let mut cc = config.correction.clone();
    cc.leave_one_out = ctx.test.is_none();
    let c = Correction::train(&entries, &cc, &mut rng)?;
    let Some(t) = ctx.test else {
        return Ok(c
            .report()
            .and_then(|r| r.leave_one_out_rms)
            .unwrap_or(f64::NAN));
    };
    let sigma = config.noise.release_jitter.unwrap_or(DEFAULT_JITTER);
    let (mean, _, _) = jitter_moments(model, t, &effects, sigma);
    let mut e = Vec::with_capacity(t.prepared.len());
    for (g, m) in mean.iter().zip(&t.measured) {
        let corrected = if g[0].is_finite() {
            c.apply(*g).map_err(|_| Error::InvalidSetting {
                what: "residual correction",
                value: f64::NAN,
                reason: "its network could not be evaluated",
            })?
        } else {
            [f64::INFINITY; 2]
        };
        e.push([m[0] - corrected[0], m[1] - corrected[1]]);
    }
    Ok(rms(&e))
}

fn gap(train: &Throws, residuals: &[[f64; 2]], noise_floor: NoiseFloor) -> Gap {
    let n = residuals.len() as f64;
    let mean = [
        residuals.iter().map(|r| r[0]).sum::<f64>() / n,
        residuals.iter().map(|r| r[1]).sum::<f64>() / n,
    ];
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for r in residuals {
        let (dx, dy) = (r[0] - mean[0], r[1] - mean[1]);
        sxx += dx * dx / n;
        syy += dy * dy / n;
        sxy += dx * dy / n;
    }
    let tr = sxx + syy;
    let det = sxx * syy - sxy * sxy;
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0));
    Gap {
        throws: residuals.len(),
        rms: rms(residuals),
        mean,
        spread: [l1.sqrt(), l2.sqrt()],
        spread_direction: 0.5 * (2.0 * sxy).atan2(sxx - syy),
        noise_floor,
        workspace: dependences(&train.features, residuals),
        map: train
            .targets
            .iter()
            .zip(&train.predicted)
            .zip(&train.measured)
            .map(|((t, p), m)| ResidualPoint {
                target: *t,
                predicted: *p,
                measured: *m,
                with_effect: *p,
            })
            .collect(),
    }
}
