//! The figures a diagnosis reports: each candidate's fitted parameters, intervals and size; the
//! gap with its noise floor; the structure the judged model leaves.

use std::collections::BTreeMap;

use ballistic_fwd::{ForwardModel, Stage};
use kinematics::nalgebra::DVector;

use crate::diagnosis::noise::{Figure, Mat2, Undetermined, floor};
use crate::diagnosis::scoring::{Scored, Throws, rms};
use crate::diagnosis::workspace::dependences;
use crate::diagnosis::{
    CandidateResult, Gap, NoiseFloor, NoiseParameters, ResidualPoint, Structure,
};
use crate::error::Error;

use super::decide::Decision;
use super::noise::Noise;
use super::share::Energies;
use super::shrink::Shrink;

/// Every candidate's figures, in rank order. A form with nothing fitted (the ball's drag at its
/// configured coefficient) is as sure as its assumption: its size's interval is as wide as the
/// log measures it, the same effect fitted, about its own size.
pub(super) fn results(
    model: &ForwardModel,
    train: &Throws,
    scored: &[Scored],
    energies: &Energies,
) -> Result<Vec<CandidateResult>, Error> {
    let mut results: Vec<CandidateResult> = scored
        .iter()
        .enumerate()
        .map(|(k, s)| {
            result(model, train, s).map(|r| CandidateResult {
                gap_share: energies.share(k),
                ..r
            })
        })
        .collect::<Result<_, _>>()?;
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
    Ok(results)
}

/// The gap of the user's model on the training throws, against the noise floor, with the
/// chosen model's landings beside (`with_effect`: its expected landings, when there is one).
pub(super) fn the_gap(
    train: &Throws,
    with_effect: Option<&Scored>,
    noise: &Noise,
    decision: &mut Decision,
    shrink: &Shrink,
) -> Gap {
    let floor_jitter = with_effect.map_or(&noise.base_jitter, |c| &c.jitter);
    let residuals: Vec<[f64; 2]> = train
        .measured
        .iter()
        .zip(&train.predicted)
        .map(|(m, p)| [m[0] - p[0], m[1] - p[1]])
        .collect();
    let mut gap = gap(
        train,
        &residuals,
        NoiseFloor {
            rms: shrink.floor_rms,
            uncertainty: Figure::of(
                floor_uncertainty(&noise.floor, noise.floor_se, floor_jitter),
                Undetermined::FlatLikelihood,
            ),
            parameters: noise.floor,
            source: noise.source,
            best_model_isotropic: noise.best_model_isotropic,
            jitter_check: decision.jitter_check.take(),
        },
    );
    if let Some(c) = with_effect {
        for (point, p) in gap.map.iter_mut().zip(&c.expected) {
            point.with_effect = *p;
        }
    }
    gap
}

/// What the judged model leaves.
pub(super) fn structure(decision: &Decision) -> Structure {
    Structure {
        chi2_vs_floor: decision.chi2_vs_floor,
        excess_sigmas: decision.excess,
        test_excess_sigmas: decision.test_excess,
        black_box_chi2: decision.black_box_chi2,
        workspace: dependences(&decision.features, &decision.residuals),
    }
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
        gap_share: None,
    })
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
