//! One-dimensional root finding for the release search.

/// A root of `f` in the bracket `[a, b]` with `f(a)·f(b) ≤ 0`, to `tol` (absolute) plus a few
/// ulps of the root: Brent's method (inverse quadratic interpolation and secant steps, safeguarded
/// by bisection), \[Brent1973\] ch. 4. `fa`, `fb`: the function values at the ends (already
/// known to the caller). Converges superlinearly on smooth `f`; at worst like bisection. Returns
/// as soon as an interpolation step is below the tolerance, without evaluating `f` there.
pub(crate) fn brent_root(
    mut f: impl FnMut(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tol: f64,
) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            // Keep the root bracketed between b and c.
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            // b is the best estimate so far.
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol1 || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Interpolate: secant when only two points are distinct, else inverse quadratic.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (r1, r2) = (fa / fc, fb / fc);
                (
                    s * (2.0 * m * r1 * (r1 - r2) - (b - a) * (r2 - 1.0)),
                    (r1 - 1.0) * (r2 - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
                if d.abs() <= tol1 {
                    // An interpolation step below the tolerance: convergence is superlinear, so
                    // b + d is within the tolerance without a confirming evaluation.
                    return b + d;
                }
            } else {
                d = m;
                e = d;
            }
        } else {
            d = m;
            e = d;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol1 { d } else { tol1.copysign(m) };
        fb = f(b);
        if fb.is_nan() {
            return b;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_of_smooth_and_kinked_functions() {
        let mut calls = 0;
        let r = brent_root(
            |x| {
                calls += 1;
                x.cos() - x
            },
            (0.0, 1.0),
            (1.0, 1.0_f64.cos() - 1.0),
            1e-14,
        );
        assert!((r.cos() - r).abs() < 1e-15, "{r}");
        assert!(calls < 12, "{calls} evaluations");
        // A kink (sign change without a zero derivative) still converges, like bisection.
        let r = brent_root(
            |x| if x < 0.3 { 1.0 } else { -2.0 },
            (0.0, 1.0),
            (1.0, -2.0),
            1e-12,
        );
        assert!((r - 0.3).abs() < 1e-11, "{r}");
        // A root at an end is returned as is.
        assert_eq!(brent_root(|x| x, (0.0, 0.0), (1.0, 1.0), 1e-12), 0.0);
    }
}
