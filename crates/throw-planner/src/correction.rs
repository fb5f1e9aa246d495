//! The learned correction `n` of the forward model's prediction (§5, Eq. 11-12): a 2-5-2 tanh
//! network mapping predicted landings `g(c)` to the landings the real robot produced, trained by
//! RPROP on normalised inputs and outputs as in §7.3.

use std::path::Path;

use rand::Rng;
use rprop_mlp::{
    Dataset, Mlp, MlpData, OutputActivation, Rprop, RpropConfig, TrainConfig, cross_validate,
    rms_error, train, train_early_stopping,
};
use serde::{Deserialize, Serialize};

use crate::error::DataError;
use crate::log::LogEntry;

/// Version of the correction's JSON format.
pub const CORRECTION_VERSION: u32 = 1;

/// Early stopping (instead of a fixed epoch count): every `holdout_every`-th throw is held out
/// for validation and training stops after `patience` epochs without a better validation error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EarlyStopping {
    /// Hold out throws `k·holdout_every` (≥ 2).
    pub holdout_every: usize,
    /// Epochs without improvement before stopping.
    pub patience: u64,
}

/// The most hidden neurons a [`CorrectionConfig`] may ask for.
pub const MAX_HIDDEN: usize = 100;
/// The largest epoch budget a [`CorrectionConfig`] may ask for (one training of 40 throws at
/// it takes about a second; with `leave_one_out`, one per throw more).
pub const MAX_EPOCHS: u64 = 100_000;

/// How the correction is trained. Defaults: the paper's network size, initialisation and
/// training (§7.3: 2-5-2, small random weights, about 500 RPROP epochs on normalised data), but
/// the network learns the *residual* `m − g` through *linear* outputs, so that `n(g) = g + r(g)`.
/// [`CorrectionConfig::paper`] is the paper's exact form (`n(g)` directly, tanh outputs).
///
/// Why: on a real-robot-like gap that is an affine map of the prediction (a scale and an offset,
/// 20 throws over the operating range), the paper's form fits to 97 mm RMS, linear outputs to
/// 11 mm, the residual with tanh outputs to 5.5 mm, and the residual with linear outputs to
/// 0.7 mm. tanh outputs must reach ±0.9 at the ends of the normalised range, where `atanh` is
/// steep, so RPROP settles on a plateau; a residual needs no identity learnt (crate README).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CorrectionConfig {
    /// Learn the residual `m − g` (`n(g) = g + r(g)`) instead of `m` itself. Default: true.
    pub residual: bool,
    /// Output activation. Default: linear.
    pub output: OutputActivation,
    /// Hidden tanh neurons, 1 to [`MAX_HIDDEN`]. Default: 5 (2-5-2).
    pub hidden: usize,
    /// Epoch budget, 1 to [`MAX_EPOCHS`]. Default: 500.
    pub epochs: u64,
    /// Initial weights uniform in `±init_range`. Default: 0.1.
    pub init_range: f64,
    /// RPROP settings.
    pub rprop: RpropConfig,
    /// Stop early on a held-out part instead of running every epoch. Default: off.
    pub early_stopping: Option<EarlyStopping>,
    /// Also measure the leave-one-out RMS (one extra training per throw). Default: true.
    pub leave_one_out: bool,
}

impl Default for CorrectionConfig {
    fn default() -> Self {
        CorrectionConfig {
            residual: true,
            output: OutputActivation::Linear,
            hidden: 5,
            epochs: 500,
            init_range: 0.1,
            rprop: RpropConfig::default(),
            early_stopping: None,
            leave_one_out: true,
        }
    }
}

impl CorrectionConfig {
    /// The paper's form (§5, Eq. 11-12): the network maps `g` to `n(g)` directly, tanh outputs.
    pub fn paper() -> CorrectionConfig {
        CorrectionConfig {
            residual: false,
            output: OutputActivation::Tanh,
            ..CorrectionConfig::default()
        }
    }
}

/// What training measured, in metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrectionReport {
    /// Throws trained on.
    pub samples: usize,
    /// RMS distance between predicted and measured landings (no correction) \[m\].
    pub uncorrected_rms: f64,
    /// RMS distance between corrected predictions and measured landings over all the throws
    /// trained on (with early stopping, the held-out ones included) \[m\].
    pub train_rms: f64,
    /// The same with each throw predicted by a network trained without it, for the full epoch
    /// budget \[m\] (`None` when not measured).
    pub leave_one_out_rms: Option<f64>,
    /// Epochs of the final training.
    pub epochs: u64,
}

/// The correction `n`: corrected landing = `n(g(c))`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Correction {
    version: u32,
    /// `n(g) = g + network(g)` when true, `network(g)` otherwise.
    residual: bool,
    network: Mlp,
    report: Option<CorrectionReport>,
}

/// Inputs `g`, targets `m` (or `m − g` for a residual).
fn dataset(entries: &[LogEntry], residual: bool) -> Result<Dataset, DataError> {
    let mut inputs = Vec::with_capacity(2 * entries.len());
    let mut targets = Vec::with_capacity(2 * entries.len());
    for e in entries {
        let (g, m) = (e.predicted_landing, e.measured_landing);
        inputs.extend_from_slice(&g);
        if residual {
            targets.extend_from_slice(&[m[0] - g[0], m[1] - g[1]]);
        } else {
            targets.extend_from_slice(&m);
        }
    }
    Ok(Dataset::new(2, 2, inputs, targets)?)
}

impl Correction {
    /// Trains the correction on logged throws (inputs: predicted landings, outputs: measured
    /// landings), with initial weights drawn from `rng`. Needs at least 2 throws (3 with
    /// early stopping).
    pub fn train<R: Rng + ?Sized>(
        entries: &[LogEntry],
        config: &CorrectionConfig,
        rng: &mut R,
    ) -> Result<Correction, DataError> {
        let need = if config.early_stopping.is_some() {
            3
        } else {
            2
        };
        if entries.len() < need {
            return Err(DataError::NotEnoughData {
                got: entries.len(),
                need,
            });
        }
        if config.hidden == 0 {
            return Err(DataError::InvalidConfig {
                what: "hidden",
                reason: "need at least one hidden neuron",
            });
        }
        if config.hidden > MAX_HIDDEN {
            return Err(DataError::InvalidConfig {
                what: "hidden",
                reason: "at most 100 hidden neurons (the paper's network has 5)",
            });
        }
        if !(1..=MAX_EPOCHS).contains(&config.epochs) {
            return Err(DataError::InvalidConfig {
                what: "epochs",
                reason: "must be in 1 to 100 000 (the paper trains for about 500)",
            });
        }
        if !(config.init_range.is_finite() && config.init_range > 0.0) {
            return Err(DataError::InvalidConfig {
                what: "init_range",
                reason: "must be finite and > 0",
            });
        }
        if let Some(es) = config.early_stopping {
            if es.holdout_every < 2 || es.patience == 0 {
                return Err(DataError::InvalidConfig {
                    what: "early_stopping",
                    reason: "holdout_every must be ≥ 2 and patience > 0",
                });
            }
        }
        config.rprop.validate()?;
        let raw = dataset(entries, config.residual)?;
        let template = Mlp::new(&[2, config.hidden, 2], config.output)?;
        let train_config = TrainConfig {
            max_epochs: config.epochs,
            target_mse: None,
        };
        let leave_one_out_rms = if config.leave_one_out {
            let report = cross_validate(
                &template,
                &raw,
                &config.rprop,
                &train_config,
                raw.len(),
                |net| net.init_uniform(config.init_range, rng),
            )?;
            Some(report.validation_rms)
        } else {
            None
        };
        let mut net = template;
        net.init_uniform(config.init_range, rng)?;
        let epochs = match config.early_stopping {
            None => {
                let data = net.normalise(&raw)?;
                let mut trainer = Rprop::new(&config.rprop, &net)?;
                train(&mut trainer, &mut net, &data, &train_config, |_| {})?.epoch
            }
            Some(es) => {
                let fit = raw.filter(|i| i % es.holdout_every != 0);
                let held = raw.filter(|i| i % es.holdout_every == 0);
                let data = net.normalise(&fit)?;
                let validation = net.apply_normalisation(&held)?;
                let mut trainer = Rprop::new(&config.rprop, &net)?;
                train_early_stopping(
                    &mut trainer,
                    &mut net,
                    &data,
                    &validation,
                    &train_config,
                    es.patience,
                    |_, _| {},
                )?
                .epochs
            }
        };
        let uncorrected_rms = (entries
            .iter()
            .map(|e| distance2(e.predicted_landing, e.measured_landing))
            .sum::<f64>()
            / entries.len() as f64)
            .sqrt();
        // For a residual, the error of `r` is the error of `g + r`: the RMS figures are the same.
        let report = CorrectionReport {
            samples: entries.len(),
            uncorrected_rms,
            train_rms: rms_error(&net, &raw)?,
            leave_one_out_rms,
            epochs,
        };
        Ok(Correction {
            version: CORRECTION_VERSION,
            residual: config.residual,
            network: net,
            report: Some(report),
        })
    }

    /// A correction from a network trained elsewhere (2 inputs, 2 outputs, its normalisation
    /// stored in it); `residual`: the network gives `m − g` (`n(g) = g + network(g)`) rather than
    /// `m`.
    pub fn from_network(network: Mlp, residual: bool) -> Result<Correction, DataError> {
        check_shape(&network)?;
        Ok(Correction {
            version: CORRECTION_VERSION,
            residual,
            network,
            report: None,
        })
    }

    /// True when the network gives the residual `m − g`.
    pub fn is_residual(&self) -> bool {
        self.residual
    }

    /// The network.
    pub fn network(&self) -> &Mlp {
        &self.network
    }

    /// What training measured (`None` for [`Self::from_network`]).
    pub fn report(&self) -> Option<&CorrectionReport> {
        self.report.as_ref()
    }

    /// Old name of [`Self::make_data`].
    #[deprecated(
        since = "0.1.0",
        note = "renamed to `make_data` (one name for every Data)"
    )]
    pub fn make_workspace(&self) -> MlpData {
        self.make_data()
    }

    /// Scratch space for [`Self::apply_with`].
    pub fn make_data(&self) -> MlpData {
        self.network.make_data()
    }

    /// `n(g)`, allocation-free with a workspace from [`Self::make_data`].
    pub fn apply_with(&self, ws: &mut MlpData, g: [f64; 2]) -> Result<[f64; 2], rprop_mlp::Error> {
        let mut out = [0.0; 2];
        self.network.predict(ws, &g, &mut out)?;
        if self.residual {
            out[0] += g[0];
            out[1] += g[1];
            if let Some(index) = out.iter().position(|v| !v.is_finite()) {
                return Err(rprop_mlp::Error::NonFinite {
                    what: "corrected landing",
                    index,
                });
            }
        }
        Ok(out)
    }

    /// `n(g)` (allocates a workspace; see [`Self::apply_with`]).
    pub fn apply(&self, g: [f64; 2]) -> Result<[f64; 2], rprop_mlp::Error> {
        self.apply_with(&mut self.make_data(), g)
    }

    /// The correction as JSON.
    pub fn to_json(&self) -> Result<String, DataError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Reads a correction written by [`Self::to_json`].
    pub fn from_json(text: &str) -> Result<Correction, DataError> {
        let c: Correction = serde_json::from_str(text)?;
        if c.version != CORRECTION_VERSION {
            return Err(DataError::UnsupportedFileVersion {
                what: "correction",
                version: c.version,
                supported: CORRECTION_VERSION,
            });
        }
        check_shape(&c.network)?;
        Ok(c)
    }

    /// Writes the correction to a JSON file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        crate::files::write_atomically(path.as_ref(), self.to_json()?.as_bytes())
    }

    /// Reads a correction from a JSON file.
    pub fn load(path: impl AsRef<Path>) -> Result<Correction, DataError> {
        Correction::from_json(&crate::files::read_to_string(path.as_ref())?)
    }
}

/// A landing correction maps (x, y) to (x, y).
fn check_shape(network: &Mlp) -> Result<(), DataError> {
    if network.n_inputs() != 2 || network.n_outputs() != 2 {
        return Err(DataError::InvalidConfig {
            what: "network",
            reason: "a landing correction maps (x, y) to (x, y): 2 inputs and 2 outputs",
        });
    }
    Ok(())
}

pub(crate) fn distance2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}
