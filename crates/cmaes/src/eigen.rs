//! Symmetric eigendecomposition for small matrices, allocation-free: Householder reduction to
//! tridiagonal form, then the implicit QL iteration with Wilkinson-type shifts (Golub & Van Loan,
//! *Matrix Computations*, §8.3). Below [`SMALL_MAX`] this beats faer's blocked solver, whose
//! set-up cost dominates at the sizes CMA-ES usually runs at (measured by
//! `benches/cmaes_speed.rs`).
//!
//! Matrices are column-major `n×n` slices.

/// Up to this dimension [`decompose`] is used instead of faer (at n = 100 it is still faster:
/// 0.9 ms per generation against 1.2-1.5 ms, `benches/cmaes_speed.rs`).
pub(crate) const SMALL_MAX: usize = 128;

/// Iterations allowed per eigenvalue before giving up (the QL iteration converges cubically; a
/// covariance matrix never needs more than a handful).
const MAX_ITERATIONS: usize = 60;

/// Decomposes the symmetric `a` (only read) into `a = V·diag(values)·Vᵀ`: `vectors` receives the
/// orthonormal eigenvectors as columns, `values` the eigenvalues (unsorted). `work` (length
/// `n·n`) and `off` (length `n`) are scratch. Returns `false` if the iteration did not converge
/// (or `a` is not finite).
///
/// On x86-64 machines with AVX2 a copy compiled for it runs (4 lanes of f64 instead of SSE2's 2).
/// Both copies do the same IEEE operations in the same order (Rust never contracts `a * b + c`
/// into an FMA), so the results are bit-identical whichever runs.
pub(crate) fn decompose(
    a: &[f64],
    n: usize,
    vectors: &mut [f64],
    values: &mut [f64],
    work: &mut [f64],
    off: &mut [f64],
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { decompose_avx2(a, n, vectors, values, work, off) };
    }
    decompose_portable(a, n, vectors, values, work, off)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn decompose_avx2(
    a: &[f64],
    n: usize,
    vectors: &mut [f64],
    values: &mut [f64],
    work: &mut [f64],
    off: &mut [f64],
) -> bool {
    decompose_portable(a, n, vectors, values, work, off)
}

#[inline(always)]
fn decompose_portable(
    a: &[f64],
    n: usize,
    vectors: &mut [f64],
    values: &mut [f64],
    work: &mut [f64],
    off: &mut [f64],
) -> bool {
    debug_assert!(a.len() == n * n && vectors.len() == n * n && work.len() == n * n);
    debug_assert!(values.len() == n && off.len() == n);
    if n == 0 {
        return true;
    }
    work.copy_from_slice(a);
    tridiagonalise(work, n, values, off);
    accumulate(work, n, vectors, values);
    ql(n, values, off, vectors)
}

/// Householder reduction of the symmetric `w` to tridiagonal `T = Qᵀ·A·Q`, from the last
/// column back. On return `off[i] = T[i, i−1]` (`off[0] = 0`) and column `i` of `w` holds, in
/// rows `0..i`, the Householder vector `uᵢ` of the reflector `Hᵢ = I − uᵢuᵢᵀ/hᵢ`, with `hᵢ` in
/// `h[i]` (0: no reflection). The diagonal of `T` is left on the diagonal of `w`.
#[inline(always)]
fn tridiagonalise(w: &mut [f64], n: usize, h: &mut [f64], off: &mut [f64]) {
    h[0] = 0.0;
    off[0] = 0.0;
    for i in (1..n).rev() {
        let (lead, rest) = w.split_at_mut(i * n);
        let u = &mut rest[..i]; // column i, rows 0..i: the entries to annihilate but the last
        let scale: f64 = u.iter().map(|v| v.abs()).sum();
        if i == 1 || scale == 0.0 {
            off[i] = u[i - 1];
            h[i] = 0.0;
            continue;
        }
        for v in u.iter_mut() {
            *v /= scale;
        }
        let sigma: f64 = u.iter().map(|v| v * v).sum();
        let f = u[i - 1];
        let g = if f >= 0.0 {
            -sigma.sqrt()
        } else {
            sigma.sqrt()
        };
        off[i] = scale * g;
        let hi = sigma - f * g;
        u[i - 1] = f - g;
        h[i] = hi;
        // p = A·u/h on the leading i×i block (symmetric, both triangles kept).
        let p = &mut off[..i]; // off[0..i] is not yet written: use it as scratch for p
        p.fill(0.0);
        for (k, &uk) in u.iter().enumerate() {
            let col = &lead[k * n..k * n + i];
            for (pj, &akj) in p.iter_mut().zip(col) {
                *pj += akj * uk;
            }
        }
        let mut up = 0.0;
        for (pj, &uj) in p.iter_mut().zip(u.iter()) {
            *pj /= hi;
            up += uj * *pj;
        }
        // q = p − (uᵀp/2h)·u; A ← A − u·qᵀ − q·uᵀ.
        let kk = up / (2.0 * hi);
        for (pj, &uj) in p.iter_mut().zip(u.iter()) {
            *pj -= kk * uj;
        }
        for k in 0..i {
            let (uk, qk) = (u[k], p[k]);
            let col = &mut lead[k * n..k * n + i];
            for ((akj, &uj), &qj) in col.iter_mut().zip(u.iter()).zip(p.iter()) {
                *akj -= uj * qk + qj * uk;
            }
        }
    }
}

/// Builds `Q = H_{n−1}⋯H₁` into `v` from the reflectors left in `w` by [`tridiagonalise`], and
/// moves T's diagonal into `d` (which held the `hᵢ`).
#[inline(always)]
fn accumulate(w: &[f64], n: usize, v: &mut [f64], d: &mut [f64]) {
    v.fill(0.0);
    for k in 0..n {
        v[k * n + k] = 1.0;
    }
    // Q = H_{n−1}(H_{n−2}(⋯H₁)): apply Hᵢ from the left for ascending i. Before step i the
    // product differs from I only in its leading i×i block, and Hᵢ only touches rows 0..i.
    for i in 1..n {
        let h = d[i];
        if h == 0.0 {
            continue;
        }
        let u = &w[i * n..i * n + i];
        for c in 0..i {
            let col = &mut v[c * n..c * n + i];
            let s = col.iter().zip(u).map(|(a, b)| a * b).sum::<f64>() / h;
            for (vc, &uk) in col.iter_mut().zip(u) {
                *vc -= s * uk;
            }
        }
    }
    for (k, dk) in d.iter_mut().enumerate() {
        *dk = w[k * n + k];
    }
}

/// `√(a² + b²)` without libm's `hypot` (slow) unless squaring would over- or underflow.
#[inline(always)]
fn pythag(a: f64, b: f64) -> f64 {
    let r = (a * a + b * b).sqrt();
    if r.is_finite() && (r > 1e-150 || (a == 0.0 && b == 0.0)) {
        r
    } else {
        a.hypot(b)
    }
}

/// The implicit QL iteration on the tridiagonal `(d, off)` (with `off[i] = T[i, i−1]`),
/// rotating the columns of `v`. On return `d` holds the eigenvalues.
#[inline(always)]
fn ql(n: usize, d: &mut [f64], off: &mut [f64], v: &mut [f64]) -> bool {
    // Re-index: e[i] couples d[i] and d[i+1].
    let e = off;
    for i in 1..n {
        e[i - 1] = e[i];
    }
    e[n - 1] = 0.0;
    for l in 0..n {
        let mut iterations = 0;
        loop {
            // The first negligible coupling at or after l splits off the block l..=m.
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iterations += 1;
            if iterations > MAX_ITERATIONS || !d[l].is_finite() || !e[l].is_finite() {
                return false;
            }
            // Shift from the leading 2×2 block (the eigenvalue of it closer to d[l]).
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = pythag(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut deflated = false;
            for i in (l..m).rev() {
                let f = s * e[i];
                let b = c * e[i];
                r = pythag(f, g);
                e[i + 1] = r;
                if r == 0.0 {
                    // Underflow: the block splits at i+1; go round again.
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    deflated = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                // Rotate columns i and i+1 of v.
                let (left, right) = v.split_at_mut((i + 1) * n);
                let vi = &mut left[i * n..];
                let vj = &mut right[..n];
                for (a, b) in vi.iter_mut().zip(vj.iter_mut()) {
                    let t = *b;
                    *b = s * *a + c * t;
                    *a = c * *a - s * t;
                }
            }
            if deflated {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn check(a: &[f64], n: usize) {
        let mut v = vec![0.0; n * n];
        let mut d = vec![0.0; n];
        let mut w = vec![0.0; n * n];
        let mut e = vec![0.0; n];
        assert!(decompose(a, n, &mut v, &mut d, &mut w, &mut e));
        let norm = a
            .iter()
            .map(|x| x.abs())
            .fold(0.0_f64, f64::max)
            .max(1e-300);
        for r in 0..n {
            for c in 0..n {
                // V·diag(d)·Vᵀ = A
                let rec: f64 = (0..n).map(|k| v[k * n + r] * d[k] * v[k * n + c]).sum();
                assert!(
                    (rec - a[c * n + r]).abs() <= 1e-12 * norm * n as f64,
                    "reconstruction ({r},{c}): {rec} vs {}",
                    a[c * n + r]
                );
                // VᵀV = I
                let dot: f64 = (0..n).map(|k| v[r * n + k] * v[c * n + k]).sum();
                let id = if r == c { 1.0 } else { 0.0 };
                assert!(
                    (dot - id).abs() <= 1e-12 * n as f64,
                    "orthogonality ({r},{c}): {dot}"
                );
            }
        }
    }

    fn symmetric(n: usize, entries: &[f64]) -> Vec<f64> {
        let mut a = vec![0.0; n * n];
        let mut k = 0;
        for c in 0..n {
            for r in c..n {
                a[c * n + r] = entries[k];
                a[r * n + c] = entries[k];
                k += 1;
            }
        }
        a
    }

    #[test]
    fn closed_form_two_by_two() {
        // [[2, 1], [1, 2]] has eigenvalues 1 and 3 with eigenvectors (1, ∓1)/√2.
        let a = [2.0, 1.0, 1.0, 2.0];
        let (mut v, mut d, mut w, mut e) = ([0.0; 4], [0.0; 2], [0.0; 4], [0.0; 2]);
        assert!(decompose(&a, 2, &mut v, &mut d, &mut w, &mut e));
        let mut sorted = d;
        sorted.sort_by(f64::total_cmp);
        assert!((sorted[0] - 1.0).abs() < 1e-15 && (sorted[1] - 3.0).abs() < 1e-15);
        check(&a, 2);
    }

    #[test]
    fn diagonal_identity_and_one_by_one() {
        check(&[4.0], 1);
        let mut a = vec![0.0; 25];
        for k in 0..5 {
            a[k * 5 + k] = [3.0, -1.0, 1e-8, 7.0, 0.0][k];
        }
        check(&a, 5);
        check(&[0.0; 9], 3);
    }

    #[test]
    fn repeated_eigenvalues_and_high_condition() {
        // A rank-one update of the identity (n−1 equal eigenvalues) and a 1e14-conditioned one.
        let n = 12;
        let u: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut a = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..n {
                a[c * n + r] = u[r] * u[c] + if r == c { 1.0 } else { 0.0 };
            }
        }
        check(&a, n);
        let mut b = vec![0.0; n * n];
        for k in 0..n {
            let ev = 10f64.powf(14.0 * k as f64 / (n - 1) as f64);
            // Rotate by a Householder reflector I − 2wwᵀ/‖w‖².
            let w2: f64 = u.iter().map(|x| x * x).sum();
            for c in 0..n {
                for r in 0..n {
                    let qr = if r == k { 1.0 } else { 0.0 } - 2.0 * u[r] * u[k] / w2;
                    let qc = if c == k { 1.0 } else { 0.0 } - 2.0 * u[c] * u[k] / w2;
                    b[c * n + r] += qr * ev * qc;
                }
            }
        }
        check(&b, n);
    }

    #[test]
    fn non_finite_input_is_reported() {
        let a = [1.0, f64::NAN, f64::NAN, 1.0];
        let (mut v, mut d, mut w, mut e) = ([0.0; 4], [0.0; 2], [0.0; 4], [0.0; 2]);
        assert!(!decompose(&a, 2, &mut v, &mut d, &mut w, &mut e));
    }

    proptest! {
        #[test]
        fn random_symmetric(n in 1usize..20, seed in proptest::collection::vec(-1e3f64..1e3, 210)) {
            let a = symmetric(n, &seed);
            check(&a, n);
        }
    }
}
