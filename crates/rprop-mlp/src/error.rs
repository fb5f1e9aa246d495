//! The crate's error type.

/// Invalid networks, data or training settings.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Fewer than two layers, or a layer of zero neurons.
    #[error("invalid layer sizes {0:?}: need at least an input and an output layer, none empty")]
    InvalidLayers(Vec<usize>),
    /// A length that does not match the network or the data.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// Training or normalising on no samples.
    #[error("the data set has no samples")]
    EmptyData,
    /// A NaN or infinity in data, weights or settings.
    #[error("{what}[{index}] is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The entry.
        index: usize,
    },
    /// A training parameter out of its range.
    #[error("invalid {field}: {reason}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// Why.
        reason: &'static str,
    },
}

pub(crate) fn check_finite<T: crate::float::Float>(
    what: &'static str,
    v: &[T],
) -> Result<(), Error> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { what, index }),
        None => Ok(()),
    }
}
