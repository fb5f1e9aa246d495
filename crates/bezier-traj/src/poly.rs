//! Small fixed-capacity polynomials in the power basis, with real-root isolation on an interval.
//!
//! Everything here lives on the stack: the curve kernels and the exact limit maxima call it
//! without allocating.

/// Largest degree handled. The highest-degree polynomial the crate forms is the numerator of
/// `d q''/du`, of degree 9 (see [`crate::JointCurve::max_abs_acceleration`]).
pub(crate) const MAX_DEGREE: usize = 10;

/// A polynomial `Σ c[k] uᵏ` of degree at most [`MAX_DEGREE`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Poly {
    pub(crate) c: [f64; MAX_DEGREE + 1],
    /// Index of the highest stored coefficient (may be zero-valued).
    pub(crate) deg: usize,
}

impl Poly {
    pub(crate) const ZERO: Poly = Poly {
        c: [0.0; MAX_DEGREE + 1],
        deg: 0,
    };

    /// Power-basis coefficients of the degree-5 Bernstein form `Σ b[i] C(5,i) uⁱ (1-u)⁵⁻ⁱ` (Eq. 2).
    pub(crate) fn from_bernstein5(b: &[f64; 6]) -> Poly {
        // Expanding (1-u)^(5-i) u^i gives the standard change of basis:
        // c_k = C(5,k) Σ_{i<=k} (-1)^(k-i) C(k,i) b_i.
        const BINOM: [[f64; 6]; 6] = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
            [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
            [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
        ];
        let mut p = Poly::ZERO;
        for (k, row) in BINOM.iter().enumerate() {
            let mut s = 0.0;
            for (i, bi) in b.iter().enumerate().take(k + 1) {
                let sign = if (k - i) % 2 == 0 { 1.0 } else { -1.0 };
                s += sign * row[i] * bi;
            }
            p.c[k] = BINOM[5][k] * s;
        }
        p.deg = 5;
        p
    }

    /// Value at `u` (Horner).
    #[inline]
    pub(crate) fn eval(&self, u: f64) -> f64 {
        let mut acc = self.c[self.deg];
        for k in (0..self.deg).rev() {
            acc = acc * u + self.c[k];
        }
        acc
    }

    /// Value at `u` (Horner) of a polynomial of degree at most `D`, unrolled: bit-identical to
    /// [`Self::eval`] when the stored degree is `D`, and faster in the curve kernels, whose
    /// polynomials have fixed degrees (5, 4, 3).
    #[inline]
    pub(crate) fn eval_deg<const D: usize>(&self, u: f64) -> f64 {
        const { assert!(D <= MAX_DEGREE) };
        debug_assert_eq!(self.deg, D);
        let mut acc = self.c[D];
        let mut k = D;
        while k > 0 {
            k -= 1;
            acc = acc * u + self.c[k];
        }
        acc
    }

    /// First derivative.
    pub(crate) fn derivative(&self) -> Poly {
        let mut d = Poly::ZERO;
        if self.deg == 0 {
            return d;
        }
        for k in 1..=self.deg {
            d.c[k - 1] = self.c[k] * k as f64;
        }
        d.deg = self.deg - 1;
        d
    }

    /// Product; the caller guarantees `deg(a) + deg(b) <= MAX_DEGREE`.
    pub(crate) fn mul(&self, other: &Poly) -> Poly {
        debug_assert!(self.deg + other.deg <= MAX_DEGREE);
        let mut r = Poly::ZERO;
        for i in 0..=self.deg {
            for j in 0..=other.deg {
                r.c[i + j] += self.c[i] * other.c[j];
            }
        }
        r.deg = self.deg + other.deg;
        r
    }

    /// `self - k * other`.
    pub(crate) fn sub_scaled(&self, k: f64, other: &Poly) -> Poly {
        let mut r = *self;
        r.deg = self.deg.max(other.deg);
        for i in 0..=other.deg {
            r.c[i] -= k * other.c[i];
        }
        r
    }

    /// Drops leading coefficients that are negligible relative to the largest one; they arise from
    /// cancellation (e.g. the leading terms of `p''t' - p't''` cancel exactly in exact arithmetic).
    pub(crate) fn trimmed(mut self) -> Poly {
        let scale = self.c[..=self.deg]
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        while self.deg > 0 && self.c[self.deg].abs() <= 1e-13 * scale {
            self.deg -= 1;
        }
        self
    }
}

/// Real roots of `p` in `[a, b]`, sorted ascending, written to `out`; returns how many.
///
/// Isolation by recursion on derivatives: the roots of `p'` split `[a, b]` into intervals on which
/// `p` is monotone, and each interval with a sign change holds exactly one root, refined by
/// safeguarded Newton (bisection whenever Newton leaves the bracket) to the resolution of f64.
/// A double root that touches zero without a sign change is reported when `p` vanishes at a
/// critical point to within rounding.
pub(crate) fn roots_in(p: &Poly, a: f64, b: f64, out: &mut [f64; MAX_DEGREE]) -> usize {
    let p = p.trimmed();
    match p.deg {
        0 => 0,
        1 => {
            if p.c[1] == 0.0 {
                return 0;
            }
            let r = -p.c[0] / p.c[1];
            if r >= a && r <= b {
                out[0] = r;
                1
            } else {
                0
            }
        }
        _ => {
            let dp = p.derivative();
            let mut crit = [0.0; MAX_DEGREE];
            let nc = roots_in(&dp, a, b, &mut crit);
            let scale = p.c[..=p.deg].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let mut n = 0;
            let mut lo = a;
            let mut flo = p.eval(lo);
            for (k, hi) in crit[..nc].iter().copied().chain([b]).enumerate() {
                let fhi = p.eval(hi);
                if n < MAX_DEGREE {
                    if flo == 0.0 {
                        push_unique(out, &mut n, lo);
                    } else if fhi != 0.0 && (flo < 0.0) != (fhi < 0.0) {
                        let r = refine(&p, &dp, lo, hi, flo);
                        push_unique(out, &mut n, r);
                    } else if k < nc && fhi.abs() <= 1e-14 * scale {
                        // Touching root at a critical point.
                        push_unique(out, &mut n, hi);
                    }
                }
                lo = hi;
                flo = fhi;
            }
            if flo == 0.0 && n < MAX_DEGREE {
                push_unique(out, &mut n, b);
            }
            n
        }
    }
}

fn push_unique(out: &mut [f64; MAX_DEGREE], n: &mut usize, r: f64) {
    if *n > 0 && (out[*n - 1] - r).abs() <= 1e-15 * (1.0 + r.abs()) {
        return;
    }
    if *n < MAX_DEGREE {
        out[*n] = r;
        *n += 1;
    }
}

/// The single root of `p` in `[lo, hi]`, where `p` is monotone and changes sign.
fn refine(p: &Poly, dp: &Poly, mut lo: f64, mut hi: f64, flo: f64) -> f64 {
    let lo_negative = flo < 0.0;
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let fx = p.eval(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == lo_negative {
            lo = x;
        } else {
            hi = x;
        }
        let d = dp.eval(x);
        let newton = x - fx / d;
        let next = if d != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= f64::EPSILON * x.abs().max(1e-300)
            || hi - lo <= f64::EPSILON * hi.abs()
        {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(rs: &[f64]) -> Poly {
        let mut p = Poly::ZERO;
        p.c[0] = 1.0;
        for &r in rs {
            let mut f = Poly::ZERO;
            f.c[0] = -r;
            f.c[1] = 1.0;
            f.deg = 1;
            p = p.mul(&f);
        }
        p
    }

    #[test]
    fn bernstein_conversion_matches_direct_sum() {
        let b = [0.3, -1.0, 2.0, 0.5, 4.0, -2.0];
        let p = Poly::from_bernstein5(&b);
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            let bern = [
                (1.0 - u).powi(5),
                5.0 * u * (1.0 - u).powi(4),
                10.0 * u * u * (1.0 - u).powi(3),
                10.0 * u.powi(3) * (1.0 - u).powi(2),
                5.0 * u.powi(4) * (1.0 - u),
                u.powi(5),
            ];
            let direct: f64 = b.iter().zip(bern).map(|(x, y)| x * y).sum();
            assert!((p.eval(u) - direct).abs() < 1e-13);
        }
    }

    #[test]
    fn finds_all_simple_roots_of_degree_nine() {
        let rs = [0.05, 0.1, 0.2, 0.33, 0.5, 0.61, 0.7, 0.85, 0.99];
        let p = from_roots(&rs);
        let mut out = [0.0; MAX_DEGREE];
        let n = roots_in(&p, 0.0, 1.0, &mut out);
        assert_eq!(n, rs.len());
        for (a, b) in out.iter().zip(rs) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn ignores_roots_outside_interval_and_finds_double_root() {
        let p = from_roots(&[-0.5, 0.4, 0.4, 1.5]);
        let mut out = [0.0; MAX_DEGREE];
        let n = roots_in(&p, 0.0, 1.0, &mut out);
        // Rounding may split a double root into two neighbours; both must sit on it.
        assert!(n == 1 || n == 2, "{n}");
        for r in &out[..n] {
            assert!((r - 0.4).abs() < 1e-7, "{r}");
        }
    }

    #[test]
    fn root_at_interval_end() {
        let p = from_roots(&[0.0, 1.0]);
        let mut out = [0.0; MAX_DEGREE];
        let n = roots_in(&p, 0.0, 1.0, &mut out);
        assert_eq!(&out[..n], &[0.0, 1.0]);
    }
}
