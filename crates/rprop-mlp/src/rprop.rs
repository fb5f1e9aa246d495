//! RPROP training \[Riedmiller1993\], in the four variants of \[Igel2000\].

use serde::{Deserialize, Serialize};

use crate::data::Dataset;
use crate::error::Error;
use crate::float::Float;
use crate::mlp::{Mlp, MlpData};

/// Which RPROP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Rprop with weight backtracking: after a sign change the previous update is reverted.
    RpropPlus,
    /// Rprop without backtracking.
    RpropMinus,
    /// Improved Rprop with backtracking only when the error grew \[Igel2000\].
    IRpropPlus,
    /// Improved Rprop without backtracking: after a sign change the slope is zeroed and the weight
    /// does not move \[Igel2000\]. Default (PyTorch's `torch.optim.Rprop`).
    #[default]
    IRpropMinus,
}

/// RPROP settings. Defaults are \[Igel2000\]'s (and FANN's) values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RpropConfig {
    /// The variant. Default: iRprop−.
    pub variant: Variant,
    /// Step increase factor η⁺ (> 1). Default: 1.2.
    pub eta_plus: f64,
    /// Step decrease factor η⁻ (in (0, 1)). Default: 0.5.
    pub eta_minus: f64,
    /// Initial step Δ₀ (> 0). Default: 0.1.
    pub delta0: f64,
    /// Largest step Δmax. Default: 50.
    pub delta_max: f64,
    /// Smallest step Δmin (≥ 0). Default: 1e-6.
    pub delta_min: f64,
    /// L2 weight decay λ ≥ 0: the trainer minimises `MSE + λ/2·‖w‖²` (so `λ·w` joins the
    /// gradient). Default: 0.
    pub weight_decay: f64,
}

impl Default for RpropConfig {
    fn default() -> Self {
        RpropConfig {
            variant: Variant::IRpropMinus,
            eta_plus: 1.2,
            eta_minus: 0.5,
            delta0: 0.1,
            delta_max: 50.0,
            delta_min: 1e-6,
            weight_decay: 0.0,
        }
    }
}

impl RpropConfig {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field, reason| Err(Error::InvalidConfig { field, reason });
        if !(self.eta_plus.is_finite() && self.eta_plus > 1.0) {
            return bad("eta_plus", "must be finite and > 1");
        }
        if !(self.eta_minus > 0.0 && self.eta_minus < 1.0) {
            return bad("eta_minus", "must lie in (0, 1)");
        }
        let ordered = self.delta_min >= 0.0
            && self.delta_min <= self.delta0
            && self.delta0 <= self.delta_max
            && self.delta_max.is_finite();
        if !(self.weight_decay.is_finite() && self.weight_decay >= 0.0) {
            return bad("weight_decay", "must be finite and >= 0");
        }
        if !ordered {
            return bad("delta", "need 0 <= delta_min <= delta0 <= delta_max < inf");
        }
        Ok(())
    }
}

/// What one epoch measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpochReport {
    /// Epochs completed.
    pub epoch: u64,
    /// Plain MSE over all samples and outputs, on the forward passes before this epoch's update.
    pub mse: f64,
}

/// RPROP trainer state: per-weight steps, previous slopes and updates. Serialisable; drive it
/// with [`Rprop::step`] or [`train`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Rprop<T: Float = f64> {
    config: RpropConfig,
    steps: Vec<T>,
    prev_grad: Vec<T>,
    prev_update: Vec<T>,
    prev_mse: T,
    epoch: u64,
    #[serde(skip)]
    grad: Vec<T>,
}

impl<T: Float> Rprop<T> {
    /// A trainer for `net` (its settings, given in `f64`, are rounded to the network's scalar).
    pub fn new(config: &RpropConfig, net: &Mlp<T>) -> Result<Rprop<T>, Error> {
        config.validate()?;
        let n = net.weights().len();
        Ok(Rprop {
            config: config.clone(),
            steps: vec![T::from_f64(config.delta0); n],
            prev_grad: vec![T::ZERO; n],
            prev_update: vec![T::ZERO; n],
            prev_mse: T::from_f64(f64::INFINITY),
            epoch: 0,
            grad: vec![T::ZERO; n],
        })
    }

    /// Current per-weight step sizes Δᵢ.
    pub fn steps(&self) -> &[T] {
        &self.steps
    }

    /// One full-batch epoch: gradient of the MSE over `data` (normalised units), then one RPROP
    /// update of every weight. Allocation-free.
    pub fn step(
        &mut self,
        net: &mut Mlp<T>,
        ws: &mut MlpData<T>,
        data: &Dataset<T>,
    ) -> Result<EpochReport, Error> {
        let n = net.weights().len();
        if self.steps.len() != n {
            return Err(Error::DimensionMismatch {
                what: "trainer (made for another network)",
                expected: self.steps.len(),
                got: n,
            });
        }
        if self.grad.len() != n {
            self.grad = vec![T::ZERO; n];
        }
        let mse = net.mse_and_gradient(ws, data, &mut self.grad)?;
        let c = &self.config;
        if c.weight_decay > 0.0 {
            let decay = T::from_f64(c.weight_decay);
            for (g, &w) in self.grad.iter_mut().zip(net.weights()) {
                *g += decay * w;
            }
        }
        let (eta_plus, eta_minus) = (T::from_f64(c.eta_plus), T::from_f64(c.eta_minus));
        let (delta_max, delta_min) = (T::from_f64(c.delta_max), T::from_f64(c.delta_min));
        let error_grew = mse > self.prev_mse;
        let w = net.weights_mut();
        // Parallel per-weight arrays, indexed together.
        #[allow(clippy::needless_range_loop)]
        for i in 0..n {
            let g = self.grad[i];
            let prod = g * self.prev_grad[i];
            if prod > T::ZERO {
                self.steps[i] = (self.steps[i] * eta_plus).min(delta_max);
            } else if prod < T::ZERO {
                self.steps[i] = (self.steps[i] * eta_minus).max(delta_min);
            }
            let update = match c.variant {
                Variant::RpropPlus => {
                    if prod < T::ZERO {
                        // Revert the previous update and forget this slope.
                        let u = -self.prev_update[i];
                        self.prev_grad[i] = T::ZERO;
                        self.prev_update[i] = T::ZERO;
                        w[i] += u;
                        continue;
                    }
                    Self::move_against(g, self.steps[i])
                }
                Variant::RpropMinus => Self::move_against(g, self.steps[i]),
                Variant::IRpropPlus => {
                    if prod < T::ZERO {
                        let u = if error_grew {
                            -self.prev_update[i]
                        } else {
                            T::ZERO
                        };
                        self.prev_grad[i] = T::ZERO;
                        self.prev_update[i] = T::ZERO;
                        w[i] += u;
                        continue;
                    }
                    Self::move_against(g, self.steps[i])
                }
                Variant::IRpropMinus => {
                    if prod < T::ZERO {
                        self.prev_grad[i] = T::ZERO;
                        self.prev_update[i] = T::ZERO;
                        continue;
                    }
                    Self::move_against(g, self.steps[i])
                }
            };
            w[i] += update;
            self.prev_grad[i] = g;
            self.prev_update[i] = update;
        }
        self.prev_mse = mse;
        self.epoch += 1;
        Ok(EpochReport {
            epoch: self.epoch,
            mse: mse.to_f64(),
        })
    }

    /// The step `−sign(g)·Δ` (no move when `g = 0`).
    #[inline]
    fn move_against(g: T, step: T) -> T {
        if g > T::ZERO {
            -step
        } else if g < T::ZERO {
            step
        } else {
            T::ZERO
        }
    }
}

/// When [`train`] stops.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Epoch budget. Default: 500 (the paper's, §7.3).
    pub max_epochs: u64,
    /// Stop once the plain MSE is at or below this. Default: none.
    pub target_mse: Option<f64>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            max_epochs: 500,
            target_mse: None,
        }
    }
}

/// Trains until the epoch budget or the target MSE, calling `observer` after every epoch;
/// returns the last epoch's report.
pub fn train<T: Float>(
    trainer: &mut Rprop<T>,
    net: &mut Mlp<T>,
    data: &Dataset<T>,
    config: &TrainConfig,
    mut observer: impl FnMut(&EpochReport),
) -> Result<EpochReport, Error> {
    if data.is_empty() {
        return Err(Error::EmptyData);
    }
    let mut ws = net.make_data();
    let mut last = EpochReport {
        epoch: 0,
        mse: f64::INFINITY,
    };
    for _ in 0..config.max_epochs {
        last = trainer.step(net, &mut ws, data)?;
        observer(&last);
        if config.target_mse.is_some_and(|t| last.mse <= t) {
            break;
        }
    }
    Ok(last)
}

/// What [`train_early_stopping`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EarlyStopReport {
    /// The epoch with the lowest validation MSE (its weights are the ones left in the network).
    pub best_epoch: u64,
    /// That validation MSE (plain, normalised units).
    pub best_validation_mse: f64,
    /// Epochs run.
    pub epochs: u64,
}

/// Trains on `data` while watching the plain MSE on `validation` (both normalised with the
/// network's stored normalisation); stops after `patience` epochs without a new best, or at
/// `config.max_epochs` / `config.target_mse`, and leaves the best epoch's weights in `net`.
pub fn train_early_stopping<T: Float>(
    trainer: &mut Rprop<T>,
    net: &mut Mlp<T>,
    data: &Dataset<T>,
    validation: &Dataset<T>,
    config: &TrainConfig,
    patience: u64,
    mut observer: impl FnMut(&EpochReport, f64),
) -> Result<EarlyStopReport, Error> {
    if data.is_empty() || validation.is_empty() {
        return Err(Error::EmptyData);
    }
    let mut ws = net.make_data();
    let mut best_w = net.weights().to_vec();
    let mut best = EarlyStopReport {
        best_epoch: 0,
        best_validation_mse: net.mse(&mut ws, validation)?.to_f64(),
        epochs: 0,
    };
    for e in 1..=config.max_epochs {
        let r = trainer.step(net, &mut ws, data)?;
        let v = net.mse(&mut ws, validation)?.to_f64();
        observer(&r, v);
        best.epochs = e;
        if v < best.best_validation_mse {
            best.best_validation_mse = v;
            best.best_epoch = e;
            best_w.copy_from_slice(net.weights());
        } else if e - best.best_epoch >= patience {
            break;
        }
        if config.target_mse.is_some_and(|t| r.mse <= t) {
            break;
        }
    }
    net.set_weights(&best_w)?;
    Ok(best)
}
