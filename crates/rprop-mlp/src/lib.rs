//! Small multilayer perceptrons with `tanh(s·net)` units trained by RPROP: the paper's 2-5-2
//! correction network (§5, Eq. 11-12), and any other small regression network.
//!
//! An [`Mlp`] stores its layer sizes, its weights in FANN's order (so a FANN network's weights can
//! be loaded), its steepness `s` and the input/output [`Normalisation`]s it was trained with.
//! [`Mlp::mse_and_gradient`] computes the batch MSE and its back-propagated gradient into a
//! reusable [`MlpData`] without allocating; [`Rprop`] applies one full-batch epoch of Rprop+,
//! Rprop−, iRprop+ or iRprop− \[Igel2000\] per [`Rprop::step`], and [`train`] loops with an
//! observer.
//!
//! [`cross_validate`] runs k-fold or leave-one-out validation and reports RMS errors in raw
//! units ([`rms_error`]).
//!
//! [`FannRprop`] reproduces FANN 2.2's `FANN_TRAIN_RPROP` bit for bit, in double precision
//! (`libdoublefann`) on `f64` networks and in single precision (`libfann`) on `f32` ones.
//!
//! Networks, data sets and trainers are generic over the sealed [`Float`] (`f64` by default,
//! `f32`): `Mlp::<f32>::with_scalar(&[2, 5, 2], OutputActivation::Tanh)`. From [`BATCH_MIN`]
//! samples on, the gradient is computed for the whole batch by matrix products.
//!
//! [`train_early_stopping`] keeps the best weights on a validation set, [`RpropConfig`] has an
//! optional L2 weight decay, and an [`Ensemble`] of seeds reports the spread of its members'
//! outputs as an uncertainty estimate.
//!
//! ```
//! use rprop_mlp::{Dataset, Mlp, OutputActivation, Rprop, RpropConfig, TrainConfig, train};
//! use rand::SeedableRng;
//! # fn main() -> Result<(), rprop_mlp::Error> {
//! // XOR on ±1 with a 2-3-1 network.
//! let data = Dataset::new(2, 1, vec![-1., -1., -1., 1., 1., -1., 1., 1.], vec![-0.9, 0.9, 0.9, -0.9])?;
//! let mut net = Mlp::new(&[2, 3, 1], OutputActivation::Tanh)?.with_steepness(1.0)?;
//! net.init_uniform(0.5, &mut rand_chacha::ChaCha8Rng::seed_from_u64(2))?;
//! let mut trainer = Rprop::new(&RpropConfig::default(), &net)?;
//! let config = TrainConfig { max_epochs: 1000, target_mse: Some(1e-4) };
//! let last = train(&mut trainer, &mut net, &data, &config, |_| {})?;
//! assert!(last.mse <= 1e-4);
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! None.
//!
//! # References
//! - `[Riedmiller1993]` M. Riedmiller, H. Braun, *A direct adaptive method for faster
//!   backpropagation learning: the RPROP algorithm*, ICNN 1993.
//! - `[Igel2000]` C. Igel, M. Hüsken, *Improving the Rprop learning algorithm*, NC 2000.
//! - `[Paper]` *Realizing Target-Directed Throwing With a Real Robot Using Machine Learning Techniques*
//!   (the paper this workspace implements), §5 and §7.3, Eq. (11)-(12).

mod cv;
mod data;
mod ensemble;
mod error;
mod fann;
mod fast;
mod float;
mod mlp;
mod rprop;

pub use cv::{CvReport, cross_validate, rms_error};
pub use data::Dataset;
pub use ensemble::Ensemble;
pub use error::Error;
pub use fann::{FannEpoch, FannErrorFunction, FannRprop, FannRpropConfig};
pub use float::Float;
#[allow(deprecated)]
pub use mlp::Workspace;
pub use mlp::{BATCH_MIN, MAX_WEIGHTS, Mlp, MlpData, Normalisation, OutputActivation};
pub use rprop::{
    EarlyStopReport, EpochReport, Rprop, RpropConfig, TrainConfig, Variant, train,
    train_early_stopping,
};
