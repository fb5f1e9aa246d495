//! FANN 2.2's `FANN_TRAIN_RPROP`, reproduced: `libdoublefann` on `f64` networks, `libfann`
//! (`fann_type = float`) on `f32` networks.
//!
//! What FANN does, and this module with it. `tests/fann_reference.rs` replays the traces of real
//! libdoublefann 2.2.0 stored in `tests/fixtures/fann_rprop.json` and of libfann (float) in
//! `tests/fixtures/fann_rprop_f32.json` (written by
//! `tools/fann_reference.py`: 11 seeds of the paper's 2-5-2 network on 17 samples for 500 epochs,
//! and XOR 2-3-1): every epoch's MSE matches bit for bit (as f32) and so do the final weights.
//! Changing the `>=` test or the ±0.98 clip breaks the match; the summation order of the net
//! input is FANN's as documented below but the traces cannot tell it apart from others (RPROP
//! moves by signs, so one-ulp differences in the slopes do not show).
//!
//! - Activation `2/(1 + exp(−2·s·net)) − 1` (not `tanh`, which rounds differently), with the
//!   neuron's net input summed in FANN's unrolled order (the `n mod 4` remainder first, backwards,
//!   then blocks of four) and `s·net` clipped to `±150/s`.
//! - Output error: the difference `t − y` is halved for tanh outputs (a symmetric activation;
//!   linear outputs keep it whole) before the MSE, which is accumulated in single precision — so
//!   FANN's MSE is the plain MSE / 4 with tanh outputs — and then mapped by the tanh error function
//!   `e ↦ ln((1 + e)/(1 − e))` (±17 beyond ±0.9999999; FANN's default) or left as it is (the
//!   linear error function), times the derivative: `s·(1 − v²)` with `v` clipped to ±0.98 for
//!   tanh outputs, 1 for linear ones (`FANN_LINEAR` with output steepness 1, its sum clipped to
//!   ±150).
//! - Full-batch slopes (the negative gradient, up to a factor), then iRprop− with FANN's quirks:
//!   the previous step is floored at 1e-4 whatever Δmin says; a zero product of old and new slope
//!   *increases* the step (`>=`), so the first step is Δ₀·η⁺; after a sign change the slope is
//!   zeroed and the weight still moves by `+step`; weights are clipped to ±1500; η⁺, η⁻, Δ₀, Δmin
//!   and Δmax are single-precision constants (1.2f is 1.2000000476837158).

use serde::{Deserialize, Serialize};

use crate::data::Dataset;
use crate::error::Error;
use crate::float::Float;
use crate::mlp::{Mlp, MlpData, OutputActivation};

/// FANN's training error function (`fann_set_train_error_function`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FannErrorFunction {
    /// `FANN_ERRORFUNC_TANH` (FANN's default): the output difference `e` is mapped to
    /// `ln((1 + e)/(1 − e))`, ±17 beyond ±0.9999999.
    #[default]
    Tanh,
    /// `FANN_ERRORFUNC_LINEAR`: the difference itself.
    Linear,
}

/// FANN's RPROP parameters (its defaults), stored as FANN stores them: `f32`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FannRpropConfig {
    /// `rprop_increase_factor`. Default 1.2.
    pub increase_factor: f32,
    /// `rprop_decrease_factor`. Default 0.5.
    pub decrease_factor: f32,
    /// `rprop_delta_min`. Default 0.
    pub delta_min: f32,
    /// `rprop_delta_max`. Default 50.
    pub delta_max: f32,
    /// `rprop_delta_zero`. Default 0.1.
    pub delta_zero: f32,
    /// The training error function. Default [`FannErrorFunction::Tanh`].
    pub error_function: FannErrorFunction,
}

impl Default for FannRpropConfig {
    fn default() -> Self {
        FannRpropConfig {
            increase_factor: 1.2,
            decrease_factor: 0.5,
            delta_min: 0.0,
            delta_max: 50.0,
            delta_zero: 0.1,
            error_function: FannErrorFunction::Tanh,
        }
    }
}

/// One FANN epoch's figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FannEpoch {
    /// Epochs completed.
    pub epoch: u64,
    /// What `fann_train_epoch` returns: the MSE of the differences — halved for tanh outputs
    /// (plain MSE / 4), whole for linear ones — accumulated in single precision, from the
    /// forward passes before this epoch's update.
    pub fann_mse: f32,
    /// The plain MSE of the same forward passes, in double precision.
    pub mse: f64,
}

/// FANN-compatible RPROP trainer (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct FannRprop<T: Float = f64> {
    config: FannRpropConfig,
    prev_steps: Vec<T>,
    prev_slopes: Vec<T>,
    #[serde(skip)]
    slopes: Vec<T>,
    epoch: u64,
}

impl<T: Float> FannRprop<T> {
    /// A trainer for `net`. Its hidden neurons are FANN's `FANN_SIGMOID_SYMMETRIC` with the
    /// network's steepness; tanh outputs are the same with the same steepness, linear outputs are
    /// `FANN_LINEAR` with steepness 1 (`fann_set_activation_steepness_output(ann, 1)`), which is
    /// what [`Mlp::forward`] computes. FANN settings outside these (another output steepness,
    /// other activation functions) have no counterpart in [`Mlp`].
    pub fn new(config: &FannRpropConfig, net: &Mlp<T>) -> Result<FannRprop<T>, Error> {
        let n = net.weights().len();
        Ok(FannRprop {
            config: config.clone(),
            prev_steps: vec![T::from_f64(f64::from(config.delta_zero)); n],
            prev_slopes: vec![T::ZERO; n],
            slopes: vec![T::ZERO; n],
            epoch: 0,
        })
    }

    /// One epoch of `fann_train_epoch` with `FANN_TRAIN_RPROP` on `data` (normalised units).
    pub fn step(
        &mut self,
        net: &mut Mlp<T>,
        ws: &mut MlpData<T>,
        data: &Dataset<T>,
    ) -> Result<FannEpoch, Error> {
        net.check_data(data)?;
        if data.is_empty() {
            return Err(Error::EmptyData);
        }
        let n = net.weights().len();
        if self.prev_steps.len() != n {
            return Err(Error::DimensionMismatch {
                what: "trainer (made for another network)",
                expected: self.prev_steps.len(),
                got: n,
            });
        }
        if self.slopes.len() != n {
            self.slopes = vec![T::ZERO; n];
        }
        let total: usize = net.layers().iter().sum();
        self.slopes.fill(T::ZERO);
        let s = net.steepness();
        let n_out = net.n_outputs();
        let linear = net.output_activation() == OutputActivation::Linear;
        let tanh_error = self.config.error_function == FannErrorFunction::Tanh;
        let (mut mse_f32, mut sse) = (0.0_f32, 0.0_f64);
        let mut count = 0u32;
        for (x, t) in data.inputs().zip(data.targets()) {
            fann_forward(net, ws, x);
            let out_off = total - n_out;
            for (o, &target) in t.iter().enumerate() {
                let y = ws.act[out_off + o];
                // In the network's precision, as FANN's `fann_type`; the error function's
                // comparisons and logarithm in double, as C promotes them. FANN halves the
                // difference of symmetric activations only.
                let mut diff = if linear {
                    target - y
                } else {
                    (target - y) / T::from_f64(2.0)
                };
                mse_f32 += (diff * diff).to_f64() as f32;
                let e = (target - y).to_f64();
                sse += e * e;
                count += 1;
                if tanh_error {
                    let d = diff.to_f64();
                    diff = if d < -0.9999999 {
                        T::from_f64(-17.0)
                    } else if d > 0.9999999 {
                        T::from_f64(17.0)
                    } else {
                        T::from_f64(((1.0 + d) / (1.0 - d)).ln())
                    };
                }
                // FANN_LINEAR's derivative is its steepness, 1.
                let slope = if linear { T::ONE } else { derived(s, y) };
                ws.delta[out_off + o] = slope * diff;
            }
            // Back-propagate: error_prev[i] += e_j·w_ji over j, then times the derivative.
            let layers = net.layers();
            let w = net.weights();
            let mut a_hi = out_off;
            let mut w_hi = w.len();
            for l in (1..layers.len() - 1).rev() {
                let (m, h) = (layers[l], layers[l + 1]);
                let a_lo = a_hi - m;
                let w_lo = w_hi - (m + 1) * h;
                ws.delta[a_lo..a_hi].fill(T::ZERO);
                for j in 0..h {
                    let e = ws.delta[a_hi + j];
                    let wn = &w[w_lo + j * (m + 1)..w_lo + j * (m + 1) + m];
                    for (d, &wi) in ws.delta[a_lo..a_hi].iter_mut().zip(wn) {
                        *d += e * wi;
                    }
                }
                for i in a_lo..a_hi {
                    ws.delta[i] *= derived(s, ws.act[i]);
                }
                a_hi = a_lo;
                w_hi = w_lo;
            }
            // Slopes: slope_ji += e_j·value_i (the bias value is 1).
            let (mut a_off, mut w_off) = (0, 0);
            for win in layers.windows(2) {
                let (m, h) = (win[0], win[1]);
                for j in 0..h {
                    let e = ws.delta[a_off + m + j];
                    let sl = &mut self.slopes[w_off + j * (m + 1)..w_off + (j + 1) * (m + 1)];
                    for (si, &v) in sl[..m].iter_mut().zip(&ws.act[a_off..a_off + m]) {
                        *si += e * v;
                    }
                    sl[m] += e;
                }
                a_off += m;
                w_off += (m + 1) * h;
            }
        }
        self.update_weights(net.weights_mut());
        self.epoch += 1;
        Ok(FannEpoch {
            epoch: self.epoch,
            fann_mse: mse_f32 / count as f32,
            mse: sse / (data.len() * n_out) as f64,
        })
    }

    /// `fann_update_weights_irpropm`.
    fn update_weights(&mut self, w: &mut [T]) {
        let c = &self.config;
        let f = |v: f32| T::from_f64(f64::from(v));
        let (inc, dec) = (f(c.increase_factor), f(c.decrease_factor));
        let (dmin, dmax) = (f(c.delta_min), f(c.delta_max));
        let (floor, limit) = (T::from_f64(0.0001), T::from_f64(1500.0));
        for ((wi, slope), (prev_step, prev_slope)) in w
            .iter_mut()
            .zip(self.slopes.iter_mut())
            .zip(self.prev_steps.iter_mut().zip(self.prev_slopes.iter_mut()))
        {
            let step = prev_step.max(floor);
            let mut sl = *slope;
            let next = if *prev_slope * sl >= T::ZERO {
                (step * inc).min(dmax)
            } else {
                sl = T::ZERO;
                (step * dec).max(dmin)
            };
            if sl < T::ZERO {
                *wi -= next;
                if *wi < -limit {
                    *wi = -limit;
                }
            } else {
                *wi += next;
                if *wi > limit {
                    *wi = limit;
                }
            }
            *prev_step = next;
            *prev_slope = sl;
            *slope = T::ZERO;
        }
    }
}

/// FANN's derivative of the symmetric sigmoid at output `v` (clipped to ±0.98f).
#[inline]
fn derived<T: Float>(s: T, v: T) -> T {
    let lim = T::from_f64(f64::from(0.98_f32));
    let v = if v < -lim {
        -lim
    } else if v > lim {
        lim
    } else {
        v
    };
    s * (T::ONE - v * v)
}

/// `fann_run`: FANN's summation order, steepness, clipping and activation formula.
pub(crate) fn fann_forward<T: Float>(net: &Mlp<T>, ws: &mut MlpData<T>, x: &[T]) {
    let layers = net.layers();
    let w = net.weights();
    let n0 = layers[0];
    let last = layers.len() - 2;
    let linear = net.output_activation() == OutputActivation::Linear;
    ws.act[..n0].copy_from_slice(&x[..n0]);
    let (mut a_off, mut w_off) = (0, 0);
    for (l, win) in layers.windows(2).enumerate() {
        let (m, h) = (win[0], win[1]);
        let linear_layer = linear && l == last;
        let s = if linear_layer {
            T::ONE
        } else {
            net.steepness()
        };
        let (prev, next) = ws.act.split_at_mut(a_off + m);
        let prev = &prev[a_off..];
        // Neuron values of the previous layer with the bias neuron (value 1) last.
        let value = |i: usize| if i < m { prev[i] } else { T::ONE };
        for j in 0..h {
            let wn = &w[w_off + j * (m + 1)..w_off + (j + 1) * (m + 1)];
            let num = m + 1;
            let mut sum = T::ZERO;
            let rem = num & 3;
            // The switch falls through from the highest remainder index down to 0.
            for i in (0..rem).rev() {
                sum += wn[i] * value(i);
            }
            let mut i = rem;
            while i != num {
                sum += wn[i] * value(i)
                    + wn[i + 1] * value(i + 1)
                    + wn[i + 2] * value(i + 2)
                    + wn[i + 3] * value(i + 3);
                i += 4;
            }
            let mut ns = s * sum;
            let max_sum = T::from_f64(150.0) / s;
            if ns > max_sum {
                ns = max_sum;
            } else if ns < -max_sum {
                ns = -max_sum;
            }
            if linear_layer {
                next[j] = ns;
                continue;
            }
            // `2.0f/(1.0f + exp(-2.0f * sum)) - 1.0f`: the product in the network's precision,
            // `exp` and the rest in double (C promotes to `exp`'s double), then rounded back.
            let x = (T::from_f64(-2.0) * ns).to_f64();
            next[j] = T::from_f64(2.0 / (1.0 + x.exp()) - 1.0);
        }
        a_off += m;
        w_off += (m + 1) * h;
    }
}
