//! The landing's derivatives with respect to the release time, the effects' parameters and the
//! configuration: what a fitter of effects steps with, and what makes a throw's noise (its
//! sensitivity to the hand's opening time varies tenfold between throws that hit the same bin).

use serde::{Deserialize, Serialize};

use crate::effects::Effects;
use crate::encoding::Encoding;
use crate::error::Error;
use crate::model::{ForwardData, ForwardModel, PreparedThrow};

/// Derivatives of one throw's (measured) landing, `∂landing/∂·` as `[∂x, ∂y]`.
///
/// By central differences of the smooth forward model (one-sided, second order, at a parameter's
/// bound), with steps of 10 µs in the release time, 1e-4 of each effect parameter's typical size
/// and 1e-6 (relative, at least absolute 1e-6) of each configuration parameter: the truncation
/// and rounding errors are below 1e-6 of the derivatives (tested against closed forms and finer
/// differences).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensitivities {
    /// The landing \[m\].
    pub landing: [f64; 2],
    /// `∂landing/∂t`: how far the landing moves per second that the hand opens later \[m/s\].
    pub release_time: [f64; 2],
    /// Per effect parameter ([`Effects::parameters`] order) \[m per parameter unit\].
    pub effects: Vec<[f64; 2]>,
    /// Per configuration parameter (the encoding's order) \[m per parameter unit\].
    pub configuration: Vec<[f64; 2]>,
}

/// Release-time step \[s\].
const TIME_STEP: f64 = 1e-5;
/// Release-time step of the first and second derivative together \[s\]: large enough for the
/// second difference to stay clear of rounding, small against the jitter's 14 ms.
const JITTER_STEP: f64 = 1e-3;
/// Effect-parameter step, as a fraction of the parameter's typical size.
const EFFECT_STEP: f64 = 1e-4;
/// Configuration-parameter step (relative, and absolute for values below 1).
const CONFIG_STEP: f64 = 1e-6;

/// `(f(x+h) − f(x−h)) / 2h`.
fn central(minus: [f64; 2], plus: [f64; 2], h: f64) -> [f64; 2] {
    std::array::from_fn(|i| (plus[i] - minus[i]) / (2.0 * h))
}

/// `(−3f(x) + 4f(x+h) − f(x+2h)) / 2h`, second order; a negative `h` gives the backward form.
fn one_sided(f0: [f64; 2], f1: [f64; 2], f2: [f64; 2], h: f64) -> [f64; 2] {
    std::array::from_fn(|i| (-3.0 * f0[i] + 4.0 * f1[i] - f2[i]) / (2.0 * h))
}

impl ForwardModel {
    /// `∂landing/∂t` of a prepared throw under `effects`: how the landing moves when the hand
    /// opens later \[m/s\]. Two predictions of the prepared throw, no allocation.
    pub fn release_time_sensitivity(
        &self,
        data: &mut ForwardData,
        throw: &PreparedThrow,
        effects: &Effects,
    ) -> Result<[f64; 2], Error> {
        let plus = self.predict_prepared_shifted(data, throw, effects, TIME_STEP)?;
        let minus = self.predict_prepared_shifted(data, throw, effects, -TIME_STEP)?;
        Ok(central(minus.landing, plus.landing, TIME_STEP))
    }

    /// Predicts the flat parameter vector `x` of `encoding` as [`Self::predict_encoded`] does and
    /// gives with it `∂landing/∂t` and `∂²landing/∂t²` (central differences over ±1 ms, two
    /// more flights from the same motions): the first and second order of how the landing moves
    /// when the hand opens late, what a planner that minimises the miss under the opening-time
    /// jitter scores. No allocation after the first call.
    pub fn predict_encoded_with_release_sensitivity(
        &self,
        data: &mut ForwardData,
        encoding: &Encoding,
        x: &[f64],
    ) -> Result<(crate::Prediction, [f64; 2], [f64; 2]), Error> {
        let (p, plus, minus) = self.run_encoded_shifted(data, encoding, x, JITTER_STEP)?;
        let (f0, fp, fm) = (p.landing, plus.landing, minus.landing);
        let d1 = central(fm, fp, JITTER_STEP);
        let d2 =
            std::array::from_fn(|i| (fp[i] - 2.0 * f0[i] + fm[i]) / (JITTER_STEP * JITTER_STEP));
        Ok((p, d1, d2))
    }

    /// `∂landing/∂θₖ` of a prepared throw for every parameter of `effects` into `out` (length
    /// `effects.parameters().len()`), and the landing. `effects` is moved and restored (each
    /// parameter in turn, within its range); no allocation.
    pub fn effect_sensitivities_into(
        &self,
        data: &mut ForwardData,
        throw: &PreparedThrow,
        effects: &mut Effects,
        out: &mut [[f64; 2]],
    ) -> Result<[f64; 2], Error> {
        let n = effects.parameters().len();
        if out.len() != n {
            return Err(Error::DimensionMismatch {
                what: "effect sensitivities",
                expected: n,
                got: out.len(),
            });
        }
        let f0 = self.predict_prepared(data, throw, effects)?.landing;
        for (k, o) in out.iter_mut().enumerate() {
            let p = &effects.parameters()[k];
            let (lower, upper) = (p.lower, p.upper);
            let h = EFFECT_STEP * p.typical;
            let v = effects.values()[k];
            let mut at = |offset: f64| -> Result<[f64; 2], Error> {
                effects.set_value(k, v + offset)?;
                let r = self
                    .predict_prepared(data, throw, effects)
                    .map(|p| p.landing);
                effects.set_value(k, v)?;
                r
            };
            *o = if v - h < lower {
                one_sided(f0, at(h)?, at(2.0 * h)?, h)
            } else if v + h > upper {
                one_sided(f0, at(-h)?, at(-2.0 * h)?, -h)
            } else {
                central(at(-h)?, at(h)?, h)
            };
        }
        Ok(f0)
    }

    /// Every sensitivity of the throw `x` of `encoding` under this model's effects.
    pub fn sensitivities(
        &self,
        data: &mut ForwardData,
        encoding: &Encoding,
        x: &[f64],
    ) -> Result<Sensitivities, Error> {
        let throw = self.prepare_encoded(data, encoding, x)?;
        let mut effects = self.effects().clone();
        let mut d_effects = vec![[0.0; 2]; effects.parameters().len()];
        let landing = self.effect_sensitivities_into(data, &throw, &mut effects, &mut d_effects)?;
        let release_time = self.release_time_sensitivity(data, &throw, self.effects())?;
        let mut xs = x.to_vec();
        let mut configuration = Vec::with_capacity(x.len());
        for k in 0..x.len() {
            let h = CONFIG_STEP * x[k].abs().max(1.0);
            let mut at = |offset: f64| -> Result<[f64; 2], Error> {
                xs[k] = x[k] + offset;
                let r = self.predict_encoded(data, encoding, &xs).map(|p| p.landing);
                xs[k] = x[k];
                r
            };
            configuration.push(central(at(-h)?, at(h)?, h));
        }
        Ok(Sensitivities {
            landing,
            release_time,
            effects: d_effects,
            configuration,
        })
    }
}
