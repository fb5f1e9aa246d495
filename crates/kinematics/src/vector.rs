//! Unit vectors from user input, without overflow.

use nalgebra::Vector3;

/// `v` made unit length, scaled by its largest entry first so that huge entries do not
/// overflow the norm (`(1e200, 0, 0)` is `x`) nor tiny ones underflow it; `None` when `v` is
/// zero or not finite.
pub fn unit_vector(v: [f64; 3]) -> Option<Vector3<f64>> {
    if !v.iter().all(|x| x.is_finite()) {
        return None;
    }
    let v = Vector3::from(v);
    let scale = v.amax();
    if scale == 0.0 {
        return None;
    }
    // In the ordinary range the norm cannot overflow: normalised as it is (the same bits as
    // `normalize` alone).
    if (1e-100..=1e100).contains(&scale) {
        return Some(v.normalize());
    }
    Some((v / scale).normalize())
}

/// The length of `v`, scaled first as [`unit_vector`] (`inf` only when it really exceeds
/// `f64::MAX`; `NaN` when an entry is not finite).
pub fn vector_length(v: [f64; 3]) -> f64 {
    let v = Vector3::from(v);
    if !v.iter().all(|x| x.is_finite()) {
        return f64::NAN;
    }
    let scale = v.amax();
    if scale == 0.0 {
        return 0.0;
    }
    scale * (v / scale).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_vectors_keep_their_direction() {
        let u = unit_vector([1e200, 0.0, 0.0]).unwrap();
        assert_eq!([u.x, u.y, u.z], [1.0, 0.0, 0.0]);
        let u = unit_vector([1e308, -1e308, 0.0]).unwrap();
        assert!((u.x - 0.5_f64.sqrt()).abs() < 1e-15 && (u.y + 0.5_f64.sqrt()).abs() < 1e-15);
        let u = unit_vector([0.0, 3e-320, 4e-320]).unwrap();
        assert!(
            (u.y - 0.6).abs() < 1e-3 && (u.z - 0.8).abs() < 1e-3,
            "{u:?}"
        );
        assert!(unit_vector([0.0; 3]).is_none());
        assert!(unit_vector([f64::NAN, 1.0, 0.0]).is_none());
        assert!(unit_vector([f64::INFINITY, 0.0, 0.0]).is_none());
        assert_eq!(vector_length([1e200, 0.0, 0.0]), 1e200);
        assert_eq!(vector_length([3.0, 4.0, 0.0]), 5.0);
        assert_eq!(vector_length([0.0; 3]), 0.0);
        assert!(vector_length([f64::NAN, 0.0, 0.0]).is_nan());
    }
}
