//! Where along the chain the gap lies, from what an instrumented lab also logs (log version 2):
//! encoder traces show the tracking stage, release observations the release, and the landing
//! flown from an observed release what happens after it. They also tell confounded effects apart.

use std::collections::BTreeMap;

use ballistic_fwd::{
    Effect, Effects, ForwardModel, Prediction, PreparedThrow, ReleaseState, Stage, TrackingLag,
};
use bezier_traj::JointMotion;
use kinematics::nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use throw_planner::ThrowLog;

use super::{NoisePrior, golden};
use crate::error::Error;

/// The tracking stage, from encoder traces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingGap {
    /// Throws with a trace.
    pub throws: usize,
    /// RMS of encoder − command over the traced motion, per active joint [rad or m].
    pub rms: BTreeMap<String, f64>,
    /// The first-order lag that best explains the traces \[s\], and its 95 % interval.
    pub lag: f64,
    /// The 95 % interval of `lag` \[s\].
    pub lag_interval: [f64; 2],
    /// RMS of encoder − command with that lag: what the lag leaves [rad or m].
    pub rms_with_lag: f64,
}

/// The release stage, from release observations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReleaseGap {
    /// Throws with an observed release.
    pub throws: usize,
    /// Mean of observed minus planned release time \[s\] (a late opening), with its standard
    /// error.
    pub time_offset: [f64; 2],
    /// The release times' spread about that mean: the hand's jitter as observed \[s\].
    pub time_spread: f64,
    /// RMS of observed − predicted release position \[m\] and velocity \[m/s\].
    pub state_rms: [f64; 2],
    /// RMS of the measured landing − the landing of the observed release flown by the model
    /// \[m\]: the gap after the release (flight, measurement).
    pub after_release_rms: f64,
    /// What the observation noise and the measurement alone would leave of it \[m\].
    pub after_release_floor: f64,
}

/// Where along the chain the gap lies, by what was observed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ChainGap {
    /// From encoder traces, if the log has any.
    pub tracking: Option<TrackingGap>,
    /// From release observations, if the log has any.
    pub release: Option<ReleaseGap>,
}

impl ChainGap {
    /// Whether the observations support an effect of `stage` named `name`: `None` when they
    /// cannot tell.
    pub(crate) fn supports(&self, name: &str, stage: Stage) -> Option<bool> {
        match stage {
            Stage::Tracking => self.tracking.as_ref().map(|t| t.lag_interval[0] > 0.0),
            Stage::Release if name == "release_delay" => self.release.as_ref().map(|r| {
                r.time_offset[0].abs() > 3.0 * r.time_offset[1] && r.time_offset[0].abs() > 1e-3
            }),
            // The flight and the camera are checked model by model ([`Releases::chi2`]): a
            // small flight effect hides in the after-release gap's noise but not in its χ².
            _ => None,
        }
    }
}

/// Samples taken from each trace for the lag fit.
const SAMPLES_PER_TRACE: usize = 24;
/// Traces used for the lag fit (the first ones).
const TRACES: usize = 12;

/// The chain's gaps from the log's observations (none when it has none): the tracking stage
/// from the log's encoder `traces` ([`Traces::from_log`]), the release from its observed
/// `releases` ([`Releases::from_log`]).
pub(crate) fn chain_gap(
    model: &ForwardModel,
    traces: Option<&Traces>,
    releases: Option<&Releases>,
) -> Result<ChainGap, Error> {
    Ok(ChainGap {
        tracking: traces.map(|t| tracking_gap(model, t)).transpose()?,
        release: releases.map(|r| r.gap(model)).transpose()?,
    })
}

/// One observed release: the model's prediction of the throw, the release as observed, the
/// measured landing and the variance per coordinate the observation and measurement noise
/// alone leave of the landing flown from it \[m²\].
struct ObservedRelease {
    prepared: PreparedThrow,
    predicted: Prediction,
    observed: ReleaseState,
    measured: [f64; 2],
    floor: f64,
}

/// Which side of the release observed releases check a model on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ReleaseCheck {
    /// Up to the release: the release state at the observed instant against the observed one.
    State,
    /// After it: the landing flown from the observed release against the measured one.
    Flight,
}

impl ReleaseCheck {
    /// Residual components per observed release.
    pub(crate) fn dof(self) -> usize {
        match self {
            ReleaseCheck::State => 6,
            ReleaseCheck::Flight => 2,
        }
    }
}

/// The log's observed releases (at least 3), to check what happens after the release against:
/// the flight and measuring stages of a model, flown from each observed release, must land the
/// ball where it was measured within the noise.
pub(crate) struct Releases {
    throws: Vec<ObservedRelease>,
    /// The observation's noise per coordinate: position \[m\], velocity \[m/s\].
    noise: [f64; 2],
}

impl Releases {
    /// The observed releases of `log` (`None` with fewer than 3), whose entries `prepared`
    /// holds prepared in order (`entries`: their record numbers, for the errors), under the observation and measurement noise of `noise`.
    pub(crate) fn from_log(
        model: &ForwardModel,
        log: &ThrowLog,
        (prepared, entries): (&[PreparedThrow], &[usize]),
        noise: &NoisePrior,
    ) -> Result<Option<Releases>, Error> {
        let mut data = model.make_data();
        let mut throws = Vec::new();
        for (i, (e, prepared)) in log.entries().iter().zip(prepared).enumerate() {
            let Some(r) = &e.release else { continue };
            // An observed release the model cannot fly (it never comes down to the bin) is a
            // broken observation: say which.
            let wrap = |source: ballistic_fwd::Error| Error::LogEntry {
                log: "training log",
                entry: entries.get(i).copied().unwrap_or(i + 1),
                source,
            };
            let predicted = model
                .predict_prepared(&mut data, prepared, model.effects())
                .map_err(wrap)?;
            // The observed release, with the hand's spin.
            let mut observed = predicted.release;
            observed.leave_time = r.leave_time;
            observed.position = r.position;
            observed.velocity = r.velocity;
            let flight_time = model
                .fly(model.effects(), &observed)
                .map_err(wrap)?
                .flight
                .time;
            // The observation's velocity error moves the landing by it times the flight time,
            // its position error by itself; the measurement adds its own.
            let floor = noise.measurement_noise.powi(2)
                + (noise.release_velocity_noise * flight_time).powi(2)
                + noise.release_position_noise.powi(2);
            throws.push(ObservedRelease {
                prepared: prepared.clone(),
                predicted,
                observed,
                measured: e.measured_landing,
                floor,
            });
        }
        let noise = [
            noise.release_position_noise.max(1e-6),
            noise.release_velocity_noise.max(1e-6),
        ];
        Ok((throws.len() >= 3).then_some(Releases { throws, noise }))
    }

    /// Each observed release's error under `effects` on one side of the release, into `out`,
    /// each coordinate over its noise:
    /// - [`ReleaseCheck::State`]: the predicted minus the observed position and velocity, the
    ///   prediction at the observed release instant (the hand's jitter moves the release along
    ///   the throw; that is no error of the model); a release that cannot be predicted is a
    ///   metre off;
    /// - [`ReleaseCheck::Flight`]: the landing flown from the observed release minus the
    ///   measured one, over `√floor`; a flight that does not come down misses by a metre.
    fn residuals(
        &self,
        model: &ForwardModel,
        effects: &Effects,
        check: ReleaseCheck,
        out: &mut Vec<f64>,
    ) {
        let mut data = model.make_data();
        let [sp, sv] = self.noise;
        out.clear();
        for t in &self.throws {
            match check {
                ReleaseCheck::State => {
                    let at_observed = model
                        .predict_prepared(&mut data, &t.prepared, effects)
                        .and_then(|p| {
                            let shift = t.observed.leave_time - p.release.leave_time;
                            model.predict_prepared_shifted(&mut data, &t.prepared, effects, shift)
                        });
                    match at_observed {
                        Ok(p) => {
                            let (q, o) = (p.release, t.observed);
                            out.extend((0..3).map(|k| (q.position[k] - o.position[k]) / sp));
                            out.extend((0..3).map(|k| (q.velocity[k] - o.velocity[k]) / sv));
                        }
                        Err(_) => out.extend([1.0 / sp; 6]),
                    }
                }
                ReleaseCheck::Flight => {
                    let w = t.floor.sqrt();
                    match model.fly(effects, &t.observed) {
                        Ok(p) => {
                            out.push((p.landing[0] - t.measured[0]) / w);
                            out.push((p.landing[1] - t.measured[1]) / w);
                        }
                        Err(_) => out.extend([1.0 / w, 1.0 / w]),
                    }
                }
            }
        }
    }

    /// `Σ` of the squared [`Self::residuals`]: a χ² of [`ReleaseCheck::dof`] `× len()` degrees
    /// of freedom when the model on that side of the release is right.
    pub(crate) fn chi2(&self, model: &ForwardModel, effects: &Effects, check: ReleaseCheck) -> f64 {
        let mut r = Vec::with_capacity(check.dof() * self.throws.len());
        self.residuals(model, effects, check, &mut r);
        r.iter().map(|x| x * x).sum()
    }

    /// The `free` parameters of `effects` (within `bounds`, from `starts`) fitted to the
    /// observed releases on one side: what they say of a model of the stages up to the
    /// release (`State`) or of the flight and the camera (`Flight`). The residuals are in
    /// units of their noise, so their variance is taken as at least 1.
    pub(crate) fn fit(
        &self,
        model: &ForwardModel,
        effects: &Effects,
        free: &[usize],
        bounds: &[(f64, f64)],
        starts: &[Vec<f64>],
        check: ReleaseCheck,
    ) -> Result<ObservationFit, Error> {
        least_squares(effects, free, bounds, starts, Some(1.0), |fx, out| {
            self.residuals(model, fx, check, out);
            Ok(())
        })
    }

    /// Observed releases.
    pub(crate) fn len(&self) -> usize {
        self.throws.len()
    }

    /// The release stage's gap under the model's own effects.
    fn gap(&self, model: &ForwardModel) -> Result<ReleaseGap, Error> {
        let n = self.throws.len() as f64;
        let (mut dp, mut dv, mut after, mut floor) = (0.0, 0.0, 0.0, 0.0);
        let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
        let dt: Vec<f64> = self
            .throws
            .iter()
            .map(|t| t.observed.leave_time - t.predicted.release.planned_time)
            .collect();
        for t in &self.throws {
            dp += d2(t.observed.position, t.predicted.release.position);
            dv += d2(t.observed.velocity, t.predicted.release.velocity);
            let flown = model.fly(model.effects(), &t.observed)?;
            after += (flown.landing[0] - t.measured[0]).powi(2)
                + (flown.landing[1] - t.measured[1]).powi(2);
            floor += 2.0 * t.floor;
        }
        let mean = dt.iter().sum::<f64>() / n;
        let spread = (dt.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        Ok(ReleaseGap {
            throws: self.throws.len(),
            time_offset: [mean, spread / n.sqrt()],
            time_spread: spread,
            state_rms: [(dp / n).sqrt(), (dv / n).sqrt()],
            after_release_rms: (after / n).sqrt(),
            after_release_floor: (floor / n).sqrt(),
        })
    }
}

/// One encoder sample: (prepared throw, time, [(joint index, encoder reading)]).
type Sample = (usize, f64, Vec<(usize, f64)>);

/// Encoder samples of the log's first traced throws, to compare tracking models with.
pub(crate) struct Traces {
    /// Each traced throw, prepared.
    prepared: Vec<PreparedThrow>,
    /// The samples, active joints only.
    samples: Vec<Sample>,
    /// Per active joint: Σ (encoder − command)² and the count.
    sums: BTreeMap<String, (f64, usize)>,
    /// Throws with a trace.
    throws: usize,
}

impl Traces {
    /// The samples of the log's traces; `None` when it has none.
    pub(crate) fn from_log(model: &ForwardModel, log: &ThrowLog) -> Result<Option<Traces>, Error> {
        let traced: Vec<_> = log
            .entries()
            .iter()
            .filter_map(|e| e.encoders.as_ref().map(|t| (e, t)))
            .collect();
        let chain: Vec<&str> = model.model().joints().iter().map(|j| j.name()).collect();
        let mut data = model.make_data();
        let mut t = Traces {
            prepared: Vec::new(),
            samples: Vec::new(),
            sums: BTreeMap::new(),
            throws: traced.len(),
        };
        for (e, trace) in traced.iter().take(TRACES) {
            let p = model.prepare(&mut data, &e.configuration)?;
            let columns: Vec<Option<usize>> = chain
                .iter()
                .map(|name| trace.joint_names.iter().position(|n| n == name))
                .collect();
            let step = (trace.time.len() / SAMPLES_PER_TRACE).max(1);
            for k in (0..trace.time.len()).step_by(step) {
                let time = trace.time[k];
                let mut readings = Vec::new();
                for (j, m) in p.motions().iter().enumerate() {
                    let (JointMotion::Curve(c), Some(col)) = (m, columns[j]) else {
                        continue;
                    };
                    let enc = trace.positions_at(k)[col];
                    let d = enc - c.state_at(time).q;
                    let entry = t.sums.entry(chain[j].to_string()).or_insert((0.0, 0));
                    entry.0 += d * d;
                    entry.1 += 1;
                    readings.push((j, enc));
                }
                if !readings.is_empty() {
                    t.samples.push((t.prepared.len(), time, readings));
                }
            }
            t.prepared.push(p);
        }
        Ok((!t.samples.is_empty()).then_some(t))
    }

    /// Σ (executed − encoder)² over the samples with the joints following `effects`, and the
    /// number of readings.
    pub(crate) fn sse(
        &self,
        model: &ForwardModel,
        effects: &Effects,
    ) -> Result<(f64, usize), Error> {
        let mut r = Vec::new();
        self.residuals(model, effects, &mut r)?;
        Ok((r.iter().map(|x| x * x).sum(), r.len()))
    }

    /// Every reading's executed − encoder with the joints following `effects`, into `out`.
    fn residuals(
        &self,
        model: &ForwardModel,
        effects: &Effects,
        out: &mut Vec<f64>,
    ) -> Result<(), Error> {
        let n = model.model().dof();
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        out.clear();
        for (p, t, readings) in &self.samples {
            model.executed_joints(&self.prepared[*p], effects, *t, &mut q, &mut qd)?;
            out.extend(readings.iter().map(|&(j, enc)| q[j] - enc));
        }
        Ok(())
    }

    /// The tracking model's fit to the traces: the least RMS of executed − encoder \[rad or m\]
    /// over the `free` parameters of `effects` (within `bounds`), from each of `starts` — how
    /// well the model can explain the traces at all — with the best values and their
    /// information matrix (the readings' noise taken from what the fit leaves).
    pub(crate) fn fit(
        &self,
        model: &ForwardModel,
        effects: &Effects,
        free: &[usize],
        bounds: &[(f64, f64)],
        starts: &[Vec<f64>],
    ) -> Result<ObservationFit, Error> {
        least_squares(effects, free, bounds, starts, None, |fx, out| {
            self.residuals(model, fx, out)
        })
    }
}

/// Levenberg-Marquardt on `residuals` (written into the vector for the effects given) over the
/// `free` parameters of `effects` within `bounds`, from each of `starts`: the best fit, with
/// its information matrix `JᵀJ / σ²`, `σ²` the mean square the fit leaves per degree of
/// freedom (at least `noise_floor`, when given, for residuals already in units of their noise).
fn least_squares(
    effects: &Effects,
    free: &[usize],
    bounds: &[(f64, f64)],
    starts: &[Vec<f64>],
    noise_floor: Option<f64>,
    residuals: impl Fn(&Effects, &mut Vec<f64>) -> Result<(), Error>,
) -> Result<ObservationFit, Error> {
    let mut fx = effects.clone();
    let (mut r, mut trial) = (Vec::new(), Vec::new());
    // The forward-difference Jacobian at `values` (`r` the residuals there).
    let jacobian = |fx: &mut Effects,
                    values: &[f64],
                    r: &[f64],
                    trial: &mut Vec<f64>|
     -> Result<DMatrix<f64>, Error> {
        let mut jac = DMatrix::zeros(r.len(), free.len());
        for (k, &i) in free.iter().enumerate() {
            let h = 1e-4 * fx.parameters()[i].typical.max(1e-6);
            let h = if values[i] + h > bounds[k].1 { -h } else { h };
            fx.set_value(i, values[i] + h)?;
            residuals(fx, trial)?;
            fx.set_value(i, values[i])?;
            for (row, (a, b)) in trial.iter().zip(r).enumerate() {
                jac[(row, k)] = (a - b) / h;
            }
        }
        Ok(jac)
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    for start in starts {
        let mut values = fx.values().to_vec();
        for (k, &i) in free.iter().enumerate() {
            values[i] = start[k].clamp(bounds[k].0, bounds[k].1);
        }
        if fx.set_values(&values).is_err() {
            continue;
        }
        residuals(&fx, &mut r)?;
        let mut sse: f64 = r.iter().map(|x| x * x).sum();
        let mut mu = 1e-3;
        for _ in 0..30 {
            let jac = jacobian(&mut fx, &values, &r, &mut trial)?;
            let a = jac.transpose() * &jac;
            let g = jac.transpose() * DVector::from_column_slice(&r);
            let mut improved = false;
            for _ in 0..8 {
                let mut m = a.clone();
                for k in 0..free.len() {
                    m[(k, k)] += mu * a[(k, k)].max(1e-18);
                }
                let Some(step) = m.lu().solve(&(-&g)) else {
                    break;
                };
                let mut next = values.clone();
                for (k, &i) in free.iter().enumerate() {
                    next[i] = (values[i] + step[k]).clamp(bounds[k].0, bounds[k].1);
                }
                fx.set_values(&next)?;
                residuals(&fx, &mut trial)?;
                let s: f64 = trial.iter().map(|x| x * x).sum();
                if s < sse {
                    let gain = sse - s;
                    (values, sse) = (next, s);
                    std::mem::swap(&mut r, &mut trial);
                    mu = (mu / 3.0).max(1e-12);
                    improved = gain > 1e-6 * sse;
                    break;
                }
                fx.set_values(&values)?;
                mu *= 8.0;
            }
            if !improved {
                break;
            }
        }
        if best.as_ref().is_none_or(|b| sse < b.0) {
            best = Some((sse, values));
        }
    }
    let Some((sse, values)) = best else {
        return Ok(ObservationFit {
            rms: f64::INFINITY,
            values: Vec::new(),
            information: DMatrix::zeros(free.len(), free.len()),
        });
    };
    fx.set_values(&values)?;
    residuals(&fx, &mut r)?;
    let jac = jacobian(&mut fx, &values, &r, &mut trial)?;
    let dof = r.len().saturating_sub(free.len()).max(1) as f64;
    // At least an encoder's (1e-5 rad)² for raw readings.
    let var = (sse / dof).max(noise_floor.unwrap_or(1e-10));
    Ok(ObservationFit {
        rms: (sse / r.len().max(1) as f64).sqrt(),
        values: free.iter().map(|&i| values[i]).collect(),
        information: jac.transpose() * &jac / var,
    })
}

/// A model's parameters fitted to an observation (encoder traces, observed releases).
pub(crate) struct ObservationFit {
    /// RMS of the residuals at the best values (executed − encoder \[rad or m\]; the
    /// after-release miss in units of its noise); ∞ when no start could be set.
    pub(crate) rms: f64,
    /// The free parameters' best values.
    pub(crate) values: Vec<f64>,
    /// Their information matrix: `JᵀJ / σ²`, `σ` the residuals' noise as the fit leaves it.
    pub(crate) information: DMatrix<f64>,
}

fn tracking_gap(model: &ForwardModel, traces: &Traces) -> Result<TrackingGap, Error> {
    let lag = |tau: f64| -> Result<Effects, Error> {
        Ok(Effects::new(
            model.model(),
            vec![Effect::TrackingLag(TrackingLag {
                tau,
                joints: BTreeMap::new(),
                delay: 0.0,
            })],
        )?)
    };
    let sse = |tau: f64| -> Result<f64, Error> { Ok(traces.sse(model, &lag(tau)?)?.0) };
    // Golden section on τ ∈ [0, 0.2] (a failed evaluation ranks last; it fails again below).
    let tau = golden(|t| sse(t).unwrap_or(f64::INFINITY), 0.0, 0.2, 30);
    let m = traces.sse(model, &lag(0.0)?)?.1 as f64;
    let s0 = sse(tau)?;
    // Interval from the curvature of the sum of squares (σ² from the residual).
    let h = 1e-3_f64.max(0.05 * tau);
    let curvature = (sse(tau + h)? - 2.0 * s0 + sse((tau - h).max(0.0))?) / (h * h);
    let sigma2 = s0 / (m - 1.0).max(1.0);
    let se = if curvature > 0.0 {
        (2.0 * sigma2 / curvature).sqrt()
    } else {
        f64::INFINITY
    };
    Ok(TrackingGap {
        throws: traces.throws,
        rms: traces
            .sums
            .iter()
            .map(|(k, &(s, c))| (k.clone(), (s / c as f64).sqrt()))
            .collect(),
        lag: tau,
        lag_interval: [(tau - 1.96 * se).max(0.0), tau + 1.96 * se],
        rms_with_lag: (s0 / m).sqrt(),
    })
}
