//! Training data: rows of inputs and targets.

use serde::{Deserialize, Serialize};

use crate::error::{Error, check_finite};
use crate::float::Float;
use crate::mlp::Normalisation;

/// `k` samples of `n_inputs` inputs and `n_outputs` targets, row-major, in the network's
/// scalar type (`f64` by default, `f32` for single-precision networks).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "", try_from = "DatasetData<T>")]
pub struct Dataset<T: Float = f64> {
    n_inputs: usize,
    n_outputs: usize,
    inputs: Vec<T>,
    targets: Vec<T>,
}

/// A [`Dataset`] as stored, before [`Dataset::new`]'s checks.
#[derive(Deserialize)]
#[serde(bound = "", deny_unknown_fields)]
struct DatasetData<T: Float> {
    n_inputs: usize,
    n_outputs: usize,
    inputs: Vec<T>,
    targets: Vec<T>,
}

impl<T: Float> TryFrom<DatasetData<T>> for Dataset<T> {
    type Error = Error;

    fn try_from(d: DatasetData<T>) -> Result<Dataset<T>, Error> {
        Dataset::new(d.n_inputs, d.n_outputs, d.inputs, d.targets)
    }
}

impl<T: Float> Dataset<T> {
    /// From row-major inputs (`k × n_inputs`) and targets (`k × n_outputs`); rejects ragged
    /// lengths and non-finite values. An empty set is allowed here and refused by training.
    pub fn new(
        n_inputs: usize,
        n_outputs: usize,
        inputs: Vec<T>,
        targets: Vec<T>,
    ) -> Result<Dataset<T>, Error> {
        if n_inputs == 0 || n_outputs == 0 {
            return Err(Error::InvalidLayers(vec![n_inputs, n_outputs]));
        }
        if !inputs.len().is_multiple_of(n_inputs) {
            return Err(Error::DimensionMismatch {
                what: "inputs (not a multiple of n_inputs)",
                expected: n_inputs.saturating_mul(inputs.len() / n_inputs + 1),
                got: inputs.len(),
            });
        }
        let k = inputs.len() / n_inputs;
        let expected = k.saturating_mul(n_outputs);
        if targets.len() != expected {
            return Err(Error::DimensionMismatch {
                what: "targets",
                expected,
                got: targets.len(),
            });
        }
        check_finite("inputs", &inputs)?;
        check_finite("targets", &targets)?;
        Ok(Dataset {
            n_inputs,
            n_outputs,
            inputs,
            targets,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.inputs.len() / self.n_inputs
    }
    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }
    /// Inputs per sample.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }
    /// Targets per sample.
    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }
    /// Input rows.
    pub fn inputs(&self) -> std::slice::ChunksExact<'_, T> {
        self.inputs.chunks_exact(self.n_inputs)
    }
    /// Target rows.
    pub fn targets(&self) -> std::slice::ChunksExact<'_, T> {
        self.targets.chunks_exact(self.n_outputs)
    }

    /// The samples whose indices `keep` returns true for.
    pub fn filter(&self, keep: impl Fn(usize) -> bool) -> Dataset<T> {
        let mut out = Dataset {
            n_inputs: self.n_inputs,
            n_outputs: self.n_outputs,
            inputs: Vec::new(),
            targets: Vec::new(),
        };
        for (i, (x, t)) in self.inputs().zip(self.targets()).enumerate() {
            if keep(i) {
                out.inputs.extend_from_slice(x);
                out.targets.extend_from_slice(t);
            }
        }
        out
    }

    pub(crate) fn map_in_place(&mut self, input: &Normalisation<T>, output: &Normalisation<T>) {
        for x in self.inputs.chunks_exact_mut(self.n_inputs) {
            input.apply(x);
        }
        for t in self.targets.chunks_exact_mut(self.n_outputs) {
            output.apply(t);
        }
    }
}
