//! Ensembles of independently trained networks: mean prediction and spread.

use crate::error::Error;
use crate::mlp::Mlp;

/// Networks of the same shape trained from different seeds; the spread of their outputs is an
/// uncertainty estimate (large where the training data say little).
#[derive(Clone, Debug, PartialEq)]
pub struct Ensemble {
    members: Vec<Mlp>,
}

impl Ensemble {
    /// From trained members (at least one, all with the same inputs and outputs).
    pub fn new(members: Vec<Mlp>) -> Result<Ensemble, Error> {
        let Some(first) = members.first() else {
            return Err(Error::EmptyData);
        };
        let (ni, no) = (first.n_inputs(), first.n_outputs());
        if let Some(m) = members
            .iter()
            .find(|m| m.n_inputs() != ni || m.n_outputs() != no)
        {
            return Err(Error::DimensionMismatch {
                what: "ensemble member outputs",
                expected: no,
                got: m.n_outputs(),
            });
        }
        Ok(Ensemble { members })
    }

    /// The members.
    pub fn members(&self) -> &[Mlp] {
        &self.members
    }

    /// Mean and standard deviation over members of each output, raw units, for input `x`.
    pub fn predict(&self, x: &[f64], mean: &mut [f64], spread: &mut [f64]) -> Result<(), Error> {
        let no = self.members[0].n_outputs();
        if mean.len() != no || spread.len() != no {
            return Err(Error::DimensionMismatch {
                what: "ensemble outputs",
                expected: no,
                got: mean.len().min(spread.len()),
            });
        }
        mean.fill(0.0);
        spread.fill(0.0);
        let mut out = vec![0.0; no];
        for m in &self.members {
            let mut ws = m.make_data();
            m.predict(&mut ws, x, &mut out)?;
            for i in 0..no {
                mean[i] += out[i];
                spread[i] += out[i] * out[i];
            }
        }
        let k = self.members.len() as f64;
        for i in 0..no {
            mean[i] /= k;
            spread[i] = (spread[i] / k - mean[i] * mean[i]).max(0.0).sqrt();
        }
        Ok(())
    }
}
