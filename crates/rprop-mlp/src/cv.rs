//! Error measures in raw units and k-fold / leave-one-out cross-validation.

use crate::data::Dataset;
use crate::error::Error;
use crate::mlp::Mlp;
use crate::rprop::{Rprop, RpropConfig, TrainConfig, train};

/// Root mean square of the Euclidean error over samples, in raw (un-normalised) units:
/// `sqrt(1/k Σᵢ ‖net(xᵢ) − tᵢ‖²)` — for landing points, metres (the paper's "RMS error", §7.3).
pub fn rms_error(net: &Mlp, raw: &Dataset) -> Result<f64, Error> {
    if raw.is_empty() {
        return Err(Error::EmptyData);
    }
    let mut ws = net.make_data();
    let mut out = vec![0.0; net.n_outputs()];
    let mut sum = 0.0;
    for (x, t) in raw.inputs().zip(raw.targets()) {
        net.predict(&mut ws, x, &mut out)?;
        sum += out.iter().zip(t).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    }
    Ok((sum / raw.len() as f64).sqrt())
}

/// What cross-validation measured, in raw units.
#[derive(Clone, Debug, PartialEq)]
pub struct CvReport {
    /// RMS error of a network trained on all samples, on those samples.
    pub train_rms: f64,
    /// RMS error over all samples, each predicted by the network of the fold that held it out.
    pub validation_rms: f64,
    /// Number of folds.
    pub folds: usize,
}

/// Trains `template` (after `init`, whose error is passed on, on data normalised with the training part of each fold) on
/// every fold but one, predicts the held-out fold, and reports the pooled held-out RMS error.
/// `folds = raw.len()` is leave-one-out (the right choice for the paper's 17 throws); samples go to
/// fold `i mod folds`. Also trains once on everything for the training RMS.
pub fn cross_validate(
    template: &Mlp,
    raw: &Dataset,
    rprop: &RpropConfig,
    config: &TrainConfig,
    folds: usize,
    mut init: impl FnMut(&mut Mlp) -> Result<(), Error>,
) -> Result<CvReport, Error> {
    if raw.len() < 2 {
        return Err(Error::EmptyData);
    }
    if folds < 2 || folds > raw.len() {
        return Err(Error::InvalidConfig {
            field: "folds",
            reason: "need 2 <= folds <= number of samples",
        });
    }
    let fit = |train_raw: &Dataset,
               init: &mut dyn FnMut(&mut Mlp) -> Result<(), Error>|
     -> Result<Mlp, Error> {
        let mut net = template.clone();
        init(&mut net)?;
        let data = net.normalise(train_raw)?;
        let mut t = Rprop::new(rprop, &net)?;
        train(&mut t, &mut net, &data, config, |_| {})?;
        Ok(net)
    };
    let mut sum = 0.0;
    for f in 0..folds {
        let held = raw.filter(|i| i % folds == f);
        let rest = raw.filter(|i| i % folds != f);
        let net = fit(&rest, &mut init)?;
        sum += rms_error(&net, &held)?.powi(2) * held.len() as f64;
    }
    let all = fit(raw, &mut init)?;
    Ok(CvReport {
        train_rms: rms_error(&all, raw)?,
        validation_rms: (sum / raw.len() as f64).sqrt(),
        folds,
    })
}
