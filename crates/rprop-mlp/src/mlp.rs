//! The network: layers, weights in FANN's order, normalisation, forward pass and batch gradient.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::data::Dataset;
use crate::error::{Error, check_finite};
use crate::float::Float;

/// An affine map per coordinate, `x' = (x − offset) · scale`, stored with the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Normalisation<T: Float = f64> {
    /// Subtracted first, one per coordinate.
    pub offset: Vec<T>,
    /// Multiplied after, one per coordinate.
    pub scale: Vec<T>,
}

impl<T: Float> Normalisation<T> {
    /// The identity on `n` coordinates.
    pub fn identity(n: usize) -> Normalisation<T> {
        Normalisation {
            offset: vec![T::ZERO; n],
            scale: vec![T::ONE; n],
        }
    }

    /// Maps every coordinate's range over the `rows` (each of length `n`) onto `[-r, r]`; a
    /// constant coordinate is only centred.
    pub fn min_max<'a>(n: usize, rows: impl Iterator<Item = &'a [T]>, r: T) -> Normalisation<T> {
        let inf = T::from_f64(f64::INFINITY);
        let (mut lo, mut hi) = (vec![inf; n], vec![-inf; n]);
        for r in rows {
            for i in 0..n {
                lo[i] = lo[i].min(r[i]);
                hi[i] = hi[i].max(r[i]);
            }
        }
        let offset = lo
            .iter()
            .zip(&hi)
            .map(|(&a, &b)| T::from_f64(0.5) * (a + b))
            .collect();
        let scale = lo
            .iter()
            .zip(&hi)
            .map(|(&a, &b)| {
                if b > a {
                    T::from_f64(2.0) * r / (b - a)
                } else {
                    T::ONE
                }
            })
            .collect();
        Normalisation { offset, scale }
    }

    /// `x' = (x − offset)·scale` in place.
    pub fn apply(&self, x: &mut [T]) {
        for ((v, o), s) in x.iter_mut().zip(&self.offset).zip(&self.scale) {
            *v = (*v - *o) * *s;
        }
    }

    /// The inverse, `x = x'/scale + offset`, in place.
    pub fn invert(&self, x: &mut [T]) {
        for ((v, o), s) in x.iter_mut().zip(&self.offset).zip(&self.scale) {
            *v = *v / *s + *o;
        }
    }
}

/// From this many samples on, [`Mlp::mse_and_gradient`] takes the batched (matrix-product) path.
pub const BATCH_MIN: usize = 8;

/// How the output layer is activated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputActivation {
    /// `tanh(s·net)`, as every hidden layer (the paper's network, §5). Default.
    #[default]
    Tanh,
    /// The identity, for unbounded outputs.
    Linear,
}

/// A fully connected feed-forward network with `tanh(s·net)` hidden units (FANN's
/// "symmetric sigmoid" with steepness `s`).
///
/// Weights are stored in FANN's order: layer by layer, neuron by neuron, each neuron's incoming
/// weights from every neuron of the previous layer followed by its bias weight. Inputs and outputs
/// pass through the stored [`Normalisation`]s in [`Mlp::predict`]; the training functions work in
/// normalised units (the [`Dataset`] is normalised once by [`Mlp::normalise`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "", try_from = "StoredMlp<T>")]
pub struct Mlp<T: Float = f64> {
    layers: Vec<usize>,
    weights: Vec<T>,
    /// Steepness `s` of `tanh(s·net)`. Default 0.5 (FANN's).
    steepness: T,
    output: OutputActivation,
    input_norm: Normalisation<T>,
    output_norm: Normalisation<T>,
}

/// The most weights a network may have (2²⁴, 128 MiB in double precision): a stored network
/// with more is refused when read rather than allocated.
pub const MAX_WEIGHTS: usize = 1 << 24;

/// An [`Mlp`] as stored, before its checks.
#[derive(Deserialize)]
#[serde(bound = "", deny_unknown_fields)]
struct StoredMlp<T: Float> {
    layers: Vec<usize>,
    weights: Vec<T>,
    steepness: T,
    output: OutputActivation,
    input_norm: Normalisation<T>,
    output_norm: Normalisation<T>,
}

impl<T: Float> TryFrom<StoredMlp<T>> for Mlp<T> {
    type Error = Error;

    /// A stored network is checked as a built one: its layers, the number of its weights, every
    /// value finite, the steepness positive, the normalisations of the right sizes with finite
    /// scales whose reciprocals are finite too.
    fn try_from(d: StoredMlp<T>) -> Result<Mlp<T>, Error> {
        let expected = weight_count(&d.layers)?;
        if d.weights.len() != expected {
            return Err(Error::DimensionMismatch {
                what: "weights",
                expected,
                got: d.weights.len(),
            });
        }
        check_finite("weights", &d.weights)?;
        let net = Mlp {
            weights: d.weights,
            output: d.output,
            input_norm: d.input_norm,
            output_norm: d.output_norm,
            steepness: T::ONE,
            layers: d.layers,
        }
        .with_steepness(d.steepness)?;
        let (n_in, n_out) = (net.n_inputs(), net.n_outputs());
        check_normalisation("input normalisation", &net.input_norm, n_in)?;
        check_normalisation("output normalisation", &net.output_norm, n_out)?;
        Ok(net)
    }
}

/// The number of weights of a network with these layers, checked.
fn weight_count(layers: &[usize]) -> Result<usize, Error> {
    if layers.len() < 2 || layers.contains(&0) {
        return Err(Error::InvalidLayers(layers.to_vec()));
    }
    layers
        .windows(2)
        .try_fold(0usize, |sum, w| {
            w[0].checked_add(1)
                .and_then(|a| a.checked_mul(w[1]))
                .and_then(|n| sum.checked_add(n))
        })
        .filter(|&n| n <= MAX_WEIGHTS)
        .ok_or(Error::InvalidConfig {
            field: "layers",
            reason: "more weights than MAX_WEIGHTS (2^24)",
        })
}

fn check_normalisation<T: Float>(
    what: &'static str,
    n: &Normalisation<T>,
    len: usize,
) -> Result<(), Error> {
    for v in [&n.offset, &n.scale] {
        if v.len() != len {
            return Err(Error::DimensionMismatch {
                what,
                expected: len,
                got: v.len(),
            });
        }
        check_finite(what, v)?;
    }
    // `invert` divides by the scale: its reciprocal must be finite too (not zero, not subnormal).
    if n.scale
        .iter()
        .any(|&s| s == T::ZERO || !(T::ONE / s).is_finite())
    {
        return Err(Error::InvalidConfig {
            field: "normalisation scale",
            reason: "must not be zero or so small that its reciprocal overflows",
        });
    }
    Ok(())
}

/// Old name of [`MlpData`].
#[deprecated(
    since = "0.1.0",
    note = "renamed to `MlpData` (one name for every Data)"
)]
pub type Workspace<T = f64> = MlpData<T>;

/// Scratch for forward and backward passes (the network's `Data` in the Model/Data split);
/// make one with [`Mlp::make_data`].
#[derive(Clone, Debug)]
pub struct MlpData<T: Float = f64> {
    /// Activations of every layer, concatenated.
    pub(crate) act: Vec<T>,
    /// Back-propagated error signals of every non-input layer, concatenated.
    pub(crate) delta: Vec<T>,
    input: Vec<T>,
    /// Batched path: every layer's activations, neuron-major (`n_l × k`, samples contiguous).
    batch_act: Vec<T>,
    /// Batched path: the error signals, same layout.
    batch_delta: Vec<T>,
    /// Batched path: one layer's weight gradient, contiguous.
    batch_grad: Vec<T>,
}

impl Mlp {
    /// A double-precision network with the given layer sizes (input, hidden…, output) and all
    /// weights zero; set them with [`Self::init_uniform`], [`Self::init_widrow_nguyen`] or
    /// [`Self::set_weights`]. For single precision: `Mlp::<f32>::with_scalar`.
    pub fn new(layers: &[usize], output: OutputActivation) -> Result<Mlp, Error> {
        Mlp::with_scalar(layers, output)
    }
}

impl<T: Float> Mlp<T> {
    /// [`Mlp::new`] for either scalar: `Mlp::<f32>::with_scalar(&[2, 5, 2], OutputActivation::Tanh)`.
    pub fn with_scalar(layers: &[usize], output: OutputActivation) -> Result<Mlp<T>, Error> {
        let n_weights = weight_count(layers)?;
        Ok(Mlp {
            layers: layers.to_vec(),
            weights: vec![T::ZERO; n_weights],
            steepness: T::from_f64(0.5),
            output,
            input_norm: Normalisation::identity(layers[0]),
            output_norm: Normalisation::identity(layers[layers.len() - 1]),
        })
    }

    /// The same network with steepness `s` (> 0, finite).
    pub fn with_steepness(mut self, s: T) -> Result<Mlp<T>, Error> {
        if !(s.is_finite() && s > T::ZERO) {
            return Err(Error::InvalidConfig {
                field: "steepness",
                reason: "must be finite and > 0",
            });
        }
        self.steepness = s;
        Ok(self)
    }

    /// Layer sizes.
    pub fn layers(&self) -> &[usize] {
        &self.layers
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.layers[0]
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.layers[self.layers.len() - 1]
    }
    /// Weights in FANN's order.
    pub fn weights(&self) -> &[T] {
        &self.weights
    }
    /// Mutable weights in FANN's order (for optimisers).
    pub fn weights_mut(&mut self) -> &mut [T] {
        &mut self.weights
    }
    /// Steepness `s`.
    pub fn steepness(&self) -> T {
        self.steepness
    }

    /// Sets every weight, in FANN's order (so a FANN network's weights can be loaded).
    pub fn set_weights(&mut self, w: &[T]) -> Result<(), Error> {
        if w.len() != self.weights.len() {
            return Err(Error::DimensionMismatch {
                what: "weights",
                expected: self.weights.len(),
                got: w.len(),
            });
        }
        check_finite("weights", w)?;
        self.weights.copy_from_slice(w);
        Ok(())
    }

    /// Every weight uniform in `[-a, a]` (FANN's `fann_randomize_weights`, default `a = 0.1`),
    /// drawn in double precision and rounded to the network's scalar; `a` must be finite and
    /// ≥ 0.
    pub fn init_uniform<R: Rng + ?Sized>(&mut self, a: f64, rng: &mut R) -> Result<(), Error> {
        if !(a.is_finite() && a >= 0.0) {
            return Err(Error::InvalidConfig {
                field: "init range",
                reason: "must be finite and >= 0",
            });
        }
        for w in &mut self.weights {
            *w = T::from_f64(rng.random_range(-a..=a));
        }
        Ok(())
    }

    /// Widrow-Nguyen initialisation: per hidden layer, weights uniform in `[-1, 1]` rescaled so
    /// that each neuron's weight vector has norm `β = 0.7·h^(1/m)` (h neurons, m inputs), biases
    /// uniform in `[-β, β]`; the output layer uniform in `[-0.5, 0.5]` (drawn in double
    /// precision).
    pub fn init_widrow_nguyen<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let mut off = 0;
        let last = self.layers.len() - 2;
        let mut neuron = Vec::new();
        for (l, w) in self.layers.windows(2).enumerate() {
            let (m, h) = (w[0], w[1]);
            let beta = 0.7 * (h as f64).powf(1.0 / m as f64);
            for _ in 0..h {
                neuron.clear();
                if l == last {
                    neuron.extend((0..=m).map(|_| rng.random_range(-0.5..=0.5)));
                } else {
                    neuron.extend((0..m).map(|_| rng.random_range(-1.0..=1.0)));
                    let norm = neuron.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if norm > 0.0 {
                        for v in neuron.iter_mut() {
                            *v *= beta / norm;
                        }
                    }
                    neuron.push(rng.random_range(-beta..=beta));
                }
                for (dst, &v) in self.weights[off..off + m + 1].iter_mut().zip(&neuron) {
                    *dst = T::from_f64(v);
                }
                off += m + 1;
            }
        }
    }

    /// Stores input and output normalisations fitted to `data` in raw units, and returns the
    /// data normalised with them: inputs min-max onto `[-1, 1]`; targets onto `[-0.9, 0.9]` for a
    /// tanh output layer (which reaches ±1 only asymptotically) and `[-1, 1]` for a linear one.
    pub fn normalise(&mut self, data: &Dataset<T>) -> Result<Dataset<T>, Error> {
        self.check_data(data)?;
        if data.is_empty() {
            return Err(Error::EmptyData);
        }
        let r = match self.output {
            OutputActivation::Tanh => T::from_f64(0.9),
            OutputActivation::Linear => T::ONE,
        };
        self.input_norm = Normalisation::min_max(data.n_inputs(), data.inputs(), T::ONE);
        self.output_norm = Normalisation::min_max(data.n_outputs(), data.targets(), r);
        let mut out = data.clone();
        out.map_in_place(&self.input_norm, &self.output_norm);
        Ok(out)
    }

    /// `data` mapped through the stored normalisations, without refitting them (for a validation
    /// set of a network fitted by [`Self::normalise`]).
    pub fn apply_normalisation(&self, data: &Dataset<T>) -> Result<Dataset<T>, Error> {
        self.check_data(data)?;
        let mut out = data.clone();
        out.map_in_place(&self.input_norm, &self.output_norm);
        Ok(out)
    }

    /// The stored normalisations (input, output).
    pub fn normalisations(&self) -> (&Normalisation<T>, &Normalisation<T>) {
        (&self.input_norm, &self.output_norm)
    }

    /// Old name of [`Self::make_data`].
    #[deprecated(
        since = "0.1.0",
        note = "renamed to `make_data` (one name for every Data)"
    )]
    pub fn make_workspace(&self) -> MlpData<T> {
        self.make_data()
    }

    /// Scratch sized for this network (allocates; reuse it).
    pub fn make_data(&self) -> MlpData<T> {
        let total: usize = self.layers.iter().sum();
        MlpData {
            act: vec![T::ZERO; total],
            delta: vec![T::ZERO; total],
            input: vec![T::ZERO; self.n_inputs()],
            batch_act: Vec::new(),
            batch_delta: Vec::new(),
            batch_grad: Vec::new(),
        }
    }

    /// The output layer's activation.
    pub fn output_activation(&self) -> OutputActivation {
        self.output
    }

    pub(crate) fn check_data(&self, data: &Dataset<T>) -> Result<(), Error> {
        if data.n_inputs() != self.n_inputs() {
            return Err(Error::DimensionMismatch {
                what: "data inputs",
                expected: self.n_inputs(),
                got: data.n_inputs(),
            });
        }
        if data.n_outputs() != self.n_outputs() {
            return Err(Error::DimensionMismatch {
                what: "data targets",
                expected: self.n_outputs(),
                got: data.n_outputs(),
            });
        }
        Ok(())
    }

    /// Forward pass on a normalised input; returns the normalised output (a borrow of `ws`).
    pub fn forward<'w>(&self, ws: &'w mut MlpData<T>, x: &[T]) -> &'w [T] {
        let n0 = self.layers[0];
        ws.act[..n0].copy_from_slice(&x[..n0]);
        let (mut a_off, mut w_off) = (0, 0);
        let last = self.layers.len() - 2;
        for (l, w) in self.layers.windows(2).enumerate() {
            let (m, h) = (w[0], w[1]);
            let (prev, next) = ws.act.split_at_mut(a_off + m);
            let prev = &prev[a_off..];
            for (j, out) in next[..h].iter_mut().enumerate() {
                let wn = &self.weights[w_off + j * (m + 1)..w_off + (j + 1) * (m + 1)];
                let net = wn[..m].iter().zip(prev).map(|(&a, &b)| a * b).sum::<T>() + wn[m];
                *out = if l == last && self.output == OutputActivation::Linear {
                    net
                } else {
                    (self.steepness * net).tanh()
                };
            }
            a_off += m;
            w_off += (m + 1) * h;
        }
        let total = ws.act.len();
        &ws.act[total - self.n_outputs()..]
    }

    /// Prediction in raw units: normalise `x`, forward, de-normalise into `out`.
    pub fn predict(&self, ws: &mut MlpData<T>, x: &[T], out: &mut [T]) -> Result<(), Error> {
        if x.len() != self.n_inputs() || out.len() != self.n_outputs() {
            return Err(Error::DimensionMismatch {
                what: "predict input/output",
                expected: self.n_inputs(),
                got: x.len(),
            });
        }
        check_finite("input", x)?;
        let mut input = std::mem::take(&mut ws.input);
        input.copy_from_slice(x);
        self.input_norm.apply(&mut input);
        out.copy_from_slice(self.forward(ws, &input));
        ws.input = input;
        self.output_norm.invert(out);
        // Finite weights can still overflow (huge weights, a huge output scale).
        check_finite("output", out)
    }

    /// Plain mean squared error over all samples and outputs (normalised units), forward passes
    /// only.
    pub fn mse(&self, ws: &mut MlpData<T>, data: &Dataset<T>) -> Result<T, Error> {
        self.check_data(data)?;
        if data.is_empty() {
            return Err(Error::EmptyData);
        }
        let mut sse = T::ZERO;
        for (x, t) in data.inputs().zip(data.targets()) {
            let y = self.forward(ws, x);
            sse += y.iter().zip(t).map(|(&a, &b)| (a - b) * (a - b)).sum::<T>();
        }
        Ok(sse / T::from_f64((data.len() * self.n_outputs()) as f64))
    }

    /// Plain mean squared error over all samples and outputs, and its gradient with respect to
    /// every weight (FANN order) accumulated into `grad` (overwritten):
    /// `E = 1/(k·n_out) Σ (yᵢ − tᵢ)²` on normalised data (Eq. 11 up to the constant factor).
    /// Allocation-free.
    pub fn mse_and_gradient(
        &self,
        ws: &mut MlpData<T>,
        data: &Dataset<T>,
        grad: &mut [T],
    ) -> Result<T, Error> {
        self.check_data(data)?;
        if grad.len() != self.weights.len() {
            return Err(Error::DimensionMismatch {
                what: "gradient",
                expected: self.weights.len(),
                got: grad.len(),
            });
        }
        if data.is_empty() {
            return Err(Error::EmptyData);
        }
        grad.fill(T::ZERO);
        if data.len() >= BATCH_MIN {
            return Ok(self.mse_and_gradient_batched(ws, data, grad));
        }
        let n_out = self.n_outputs();
        let norm = T::ONE / T::from_f64((data.len() * n_out) as f64);
        let mut sse = T::ZERO;
        let layers = &self.layers;
        let nl = layers.len();
        for (x, t) in data.inputs().zip(data.targets()) {
            self.forward(ws, x);
            // Output deltas: dE/dnet = 2(y − t)·norm·f'(net).
            let total = ws.act.len();
            let out_off = total - n_out;
            for (o, &target) in t.iter().enumerate() {
                let y = ws.act[out_off + o];
                let e = y - target;
                sse += e * e;
                let d = match self.output {
                    OutputActivation::Linear => T::ONE,
                    OutputActivation::Tanh => self.steepness * (T::ONE - y * y),
                };
                ws.delta[out_off + o] = T::from_f64(2.0) * e * norm * d;
            }
            // Backward over layers: weights of layer l connect layer l (size m) to l+1 (size h).
            let mut a_hi = total - n_out; // start of layer l+1 activations
            let mut w_hi = self.weights.len();
            for l in (0..nl - 1).rev() {
                let (m, h) = (layers[l], layers[l + 1]);
                let a_lo = a_hi - m;
                let w_lo = w_hi - (m + 1) * h;
                for j in 0..h {
                    let dj = ws.delta[a_hi + j];
                    let g = &mut grad[w_lo + j * (m + 1)..w_lo + (j + 1) * (m + 1)];
                    for (gi, &a) in g[..m].iter_mut().zip(&ws.act[a_lo..a_lo + m]) {
                        *gi += dj * a;
                    }
                    g[m] += dj;
                }
                if l > 0 {
                    // δᵢ = f'(aᵢ)·Σⱼ δⱼ wⱼᵢ, accumulated neuron by neuron (contiguous weights).
                    let (lower, upper) = ws.delta.split_at_mut(a_hi);
                    let d_lo = &mut lower[a_lo..];
                    d_lo.fill(T::ZERO);
                    for (j, &dj) in upper[..h].iter().enumerate() {
                        let wn = &self.weights[w_lo + j * (m + 1)..w_lo + j * (m + 1) + m];
                        for (d, &w) in d_lo.iter_mut().zip(wn) {
                            *d += dj * w;
                        }
                    }
                    for (d, &a) in d_lo.iter_mut().zip(&ws.act[a_lo..a_hi]) {
                        *d *= self.steepness * (T::ONE - a * a);
                    }
                }
                a_hi = a_lo;
                w_hi = w_lo;
            }
        }
        Ok(sse * norm)
    }

    /// [`Self::mse_and_gradient`] for `k ≥ BATCH_MIN` samples: the whole batch layer by layer as
    /// matrix products (faer), activations neuron-major so that `tanh` runs over contiguous rows
    /// ([`crate::fast::tanh`], within 3 ulps of libm). Allocates the batch buffers on the first
    /// call for a data set of a new size. `grad` is zeroed by the caller.
    fn mse_and_gradient_batched(
        &self,
        ws: &mut MlpData<T>,
        data: &Dataset<T>,
        grad: &mut [T],
    ) -> T {
        use faer::linalg::matmul::matmul;
        use faer::{Accum, MatMut, MatRef, Par};
        let k = data.len();
        let layers = &self.layers;
        let nl = layers.len();
        let total: usize = layers.iter().sum();
        if ws.batch_act.len() != total * k {
            ws.batch_act = vec![T::ZERO; total * k];
            ws.batch_delta = vec![T::ZERO; total * k];
            let widest = layers.windows(2).map(|w| w[0] * w[1]).max().unwrap_or(0);
            ws.batch_grad = vec![T::ZERO; widest];
        }
        let n_out = self.n_outputs();
        let norm = T::ONE / T::from_f64((k * n_out) as f64);
        for (s, x) in data.inputs().enumerate() {
            for (i, &v) in x.iter().enumerate() {
                ws.batch_act[i * k + s] = v;
            }
        }
        // Forward: Z = W·A + b, then tanh(s·Z) (not on a linear output layer).
        let (mut a_off, mut w_off) = (0, 0);
        for l in 0..nl - 1 {
            let (m, h) = (layers[l], layers[l + 1]);
            let (lo, hi) = ws.batch_act.split_at_mut(a_off + m * k);
            let a = MatRef::from_row_major_slice(&lo[a_off..], m, k);
            let z = &mut hi[..h * k];
            let wl = &self.weights[w_off..w_off + h * (m + 1)];
            for (j, row) in z.chunks_exact_mut(k).enumerate() {
                row.fill(wl[j * (m + 1) + m]);
            }
            let w = MatRef::from_row_major_slice_with_stride(wl, h, m, m + 1);
            matmul(
                MatMut::from_row_major_slice_mut(z, h, k),
                Accum::Add,
                w,
                a,
                T::ONE,
                Par::Seq,
            );
            if !(l == nl - 2 && self.output == OutputActivation::Linear) {
                T::tanh_scaled_in_place(self.steepness, z);
            }
            a_off += m * k;
            w_off += (m + 1) * h;
        }
        // Output error signals: dE/dnet = 2(y − t)·norm·f'(net).
        let out_off = (total - n_out) * k;
        let mut sse = T::ZERO;
        for (s, t) in data.targets().enumerate() {
            for (o, &target) in t.iter().enumerate() {
                let y = ws.batch_act[out_off + o * k + s];
                let e = y - target;
                sse += e * e;
                let d = match self.output {
                    OutputActivation::Linear => T::ONE,
                    OutputActivation::Tanh => self.steepness * (T::ONE - y * y),
                };
                ws.batch_delta[out_off + o * k + s] = T::from_f64(2.0) * e * norm * d;
            }
        }
        // Backward: ∂E/∂W = D·Aᵀ, ∂E/∂b = Σ D, D_below = (Wᵀ·D) ⊙ s(1 − A²).
        let mut a_hi = out_off;
        let mut w_hi = self.weights.len();
        for l in (0..nl - 1).rev() {
            let (m, h) = (layers[l], layers[l + 1]);
            let a_lo = a_hi - m * k;
            let w_lo = w_hi - (m + 1) * h;
            let (d_below, d_here) = ws.batch_delta.split_at_mut(a_hi);
            let d = &d_here[..h * k];
            let a = &ws.batch_act[a_lo..a_hi];
            let g = &mut grad[w_lo..w_hi];
            let gw = &mut ws.batch_grad[..h * m];
            matmul(
                MatMut::from_row_major_slice_mut(gw, h, m),
                Accum::Replace,
                MatRef::from_row_major_slice(d, h, k),
                MatRef::from_row_major_slice(a, m, k).transpose(),
                T::ONE,
                Par::Seq,
            );
            for (j, row) in d.chunks_exact(k).enumerate() {
                let gj = &mut g[j * (m + 1)..(j + 1) * (m + 1)];
                for (t, &v) in gj[..m].iter_mut().zip(&gw[j * m..(j + 1) * m]) {
                    *t += v;
                }
                gj[m] += row.iter().copied().sum::<T>();
            }
            if l > 0 {
                let below = &mut d_below[a_lo..];
                let w = MatRef::from_row_major_slice_with_stride(
                    &self.weights[w_lo..w_hi],
                    h,
                    m,
                    m + 1,
                );
                matmul(
                    MatMut::from_row_major_slice_mut(below, m, k),
                    Accum::Replace,
                    w.transpose(),
                    MatRef::from_row_major_slice(d, h, k),
                    T::ONE,
                    Par::Seq,
                );
                for (dv, &av) in below.iter_mut().zip(a) {
                    *dv *= self.steepness * (T::ONE - av * av);
                }
            }
            a_hi = a_lo;
            w_hi = w_lo;
        }
        crate::fast::clear_upper_simd_state();
        sse * norm
    }
}
