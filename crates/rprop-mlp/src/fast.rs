//! A branch-free `tanh` that vectorises over slices, for the batched training path.

/// Round-to-nearest by the magic number 1.5·2⁵²: `(v + M) − M` for `|v| < 2⁵¹`.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// ln 2 split for Cody-Waite reduction: the high part has 32 significant bits, so `k·LN2_HI` is
/// exact for the `k ≤ 58` used here; `LN2_HI + LN2_LO` is ln 2 to ~1e-27.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INV_LN2: f64 = std::f64::consts::LOG2_E;

/// `expm1(y)` for `y ∈ [0, 40]`: `y = k·ln 2 + r`, `|r| ≤ ln 2 / 2` (Cody-Waite), the Taylor series
/// of `expm1(r)` to degree 13 (truncation below 1e-17 relative), then
/// `expm1(y) = 2ᵏ·expm1(r) + (2ᵏ − 1)`.
#[inline(always)]
fn expm1_pos(y: f64) -> f64 {
    let kf = (y * INV_LN2 + ROUND) - ROUND;
    let k = (kf + ROUND).to_bits().wrapping_sub(ROUND.to_bits()); // k as an integer, 0 ≤ k ≤ 58
    let r = (y - kf * LN2_HI) - kf * LN2_LO;
    // Horner on r·(1 + r/2·(1 + r/3·(1 + …))): coefficients 1/n!.
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
    ] {
        p = p * r + c;
    }
    let em_r = p * r;
    let two_k = f64::from_bits((k.wrapping_add(1023)) << 52);
    two_k * em_r + (two_k - 1.0)
}

/// `tanh(x)` to within a few ulps of the correctly rounded value, without branches:
/// `tanh(|x|) = e/(e + 2)` with `e = expm1(2|x|)` (no cancellation near 0), saturated at
/// `|x| ≥ 20` (where `tanh` rounds to ±1), sign restored. NaN propagates.
#[inline(always)]
pub(crate) fn tanh(x: f64) -> f64 {
    let a = x.abs();
    let y = if a > 20.0 { 40.0 } else { 2.0 * a };
    let e = expm1_pos(y);
    (e / (e + 2.0)).copysign(x)
}

/// `v ← tanh(s·v)` for every element (see [`map_in_place`]).
pub(crate) fn tanh_scaled_in_place(s: f64, v: &mut [f64]) {
    map_in_place(v, |x| tanh(s * x));
}

/// `v ← tanh(s·v)` in single precision: evaluated by the double kernel and rounded, so within
/// one ulp of the correctly rounded `f32` result.
pub(crate) fn tanh_scaled_in_place_f32(s: f32, v: &mut [f32]) {
    map_in_place(v, |x| tanh(f64::from(s * x)) as f32);
}

/// `v[i] ← f(v[i])`. The loop vectorises; on x86-64 with AVX2 it runs a copy compiled for AVX2
/// (4 lanes of f64 instead of SSE2's 2). Both copies do the same IEEE operations in the same order
/// (Rust never contracts `a * b + c` into an FMA), so the results are bit-identical whichever runs.
#[inline(always)]
fn map_in_place<T: Copy>(v: &mut [T], f: impl Fn(T) -> T) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { map_avx2(v, f) };
        return;
    }
    map_portable(v, f);
}

#[inline(always)]
fn map_portable<T: Copy>(v: &mut [T], f: impl Fn(T) -> T) {
    for x in v.iter_mut() {
        *x = f(*x);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn map_avx2<T: Copy>(v: &mut [T], f: impl Fn(T) -> T) {
    map_portable(v, f);
}

/// Clears the upper halves of the vector registers (`vzeroupper`) after faer's products, whose
/// SIMD kernels can leave them dirty: legacy-SSE code that runs afterwards (this crate is compiled
/// for baseline x86-64, and so is most of the caller's code) then carries a false dependency on
/// every vector instruction. Measured here: FANN-compatible epochs 7.5× slower after one batched
/// epoch, back to normal after this call.
pub(crate) fn clear_upper_simd_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX (checked just above); `vzeroupper` only zeroes the upper
        // halves of the vector registers, which hold no live value in baseline-compiled code.
        unsafe { std::arch::x86_64::_mm256_zeroupper() };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn the_dispatched_slice_kernel_equals_the_scalar_one_bit_for_bit() {
        let xs: Vec<f64> = (0..1001).map(|i| -30.0 + 0.06 * i as f64).collect();
        let mut v = xs.clone();
        tanh_scaled_in_place(0.7, &mut v);
        for (x, y) in xs.iter().zip(&v) {
            assert_eq!(y.to_bits(), tanh(0.7 * x).to_bits(), "x = {x}");
        }
    }

    #[test]
    fn matches_libm_tanh_within_a_few_ulps() {
        let mut worst = (0, 0.0);
        // A dense sweep of [-22, 22], small arguments on a log scale, and the edges.
        let sweep = (0..400_001).map(|i| -22.0 + 44.0 * i as f64 / 400_000.0);
        let small = (0..2000).flat_map(|i| {
            let v = 10f64.powf(-300.0 + 0.15 * i as f64);
            [v, -v]
        });
        let edges = [
            0.0, -0.0, 1e-310, 19.99, 20.0, 20.01, 1e300, -1e300, 0.34657359,
        ];
        for x in sweep.chain(small).chain(edges) {
            let (ours, std) = (tanh(x), x.tanh());
            let u = ulps(ours, std);
            if u > worst.0 {
                worst = (u, x);
            }
        }
        assert!(worst.0 <= 3, "worst {} ulps at x = {}", worst.0, worst.1);
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    }
}
