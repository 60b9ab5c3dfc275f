//! Small vector helpers shared by the equations: safe normalisation and saturation.
//!
//! Every normalisation in the model goes through [`unit_or_zero`], so that a
//! zero-length vector (two agents at the same point, an agent at rest) yields the zero
//! vector instead of NaN. Not for: anything stateful.

/// The vector type of the whole project. 2D runs keep `z = 0`.
pub type Vec3 = nalgebra::Vector3<f64>;

/// `v / |v|`, or the zero vector when `|v| == 0` (or `v` is not finite).
#[inline]
pub fn unit_or_zero(v: &Vec3) -> Vec3 {
    let n = v.norm();
    if n > 0.0 && n.is_finite() {
        v / n
    } else {
        Vec3::zeros()
    }
}

/// `v` with its magnitude capped at `max` (direction kept): `v/|v| * min(|v|, max)`.
#[inline]
pub fn saturate(v: &Vec3, max: f64) -> Vec3 {
    let n = v.norm();
    if n > max && n > 0.0 {
        v * (max / n)
    } else {
        *v
    }
}

/// Converts a wire array into a vector.
#[inline]
pub fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// Converts a vector into a wire array.
#[inline]
pub fn arr(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_of_zero_is_zero() {
        assert_eq!(unit_or_zero(&Vec3::zeros()), Vec3::zeros());
    }

    #[test]
    fn unit_of_3_4_is_0_6_0_8() {
        let u = unit_or_zero(&Vec3::new(3.0, 4.0, 0.0));
        assert!((u - Vec3::new(0.6, 0.8, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn saturate_caps_magnitude_and_keeps_direction() {
        let s = saturate(&Vec3::new(6.0, 8.0, 0.0), 5.0);
        assert!((s - Vec3::new(3.0, 4.0, 0.0)).norm() < 1e-12);
        let t = saturate(&Vec3::new(0.3, 0.4, 0.0), 5.0);
        assert_eq!(t, Vec3::new(0.3, 0.4, 0.0));
        assert_eq!(saturate(&Vec3::zeros(), 5.0), Vec3::zeros());
    }
}
