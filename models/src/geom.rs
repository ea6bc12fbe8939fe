//! Plane geometry: the one 2-D vector type of the crate, and the operations on it whose rounding
//! the results depend on.
//!
//! Every horizontal position, velocity, offset and tilt pair is a [`Vec2`] (nalgebra's
//! `Vector2<f64>`), world frame (x, y) unless its name says otherwise, in the unit its name
//! carries. nalgebra is built with `libm-force`, so what it computes goes through `libm`; the
//! element-wise `+`, `-` and scaling are exact IEEE operations, component by component, the same
//! as written out by hand.
//!
//! Two things are deliberately not nalgebra's: the length is [`length`] (`libm::hypot`, as the
//! fingerprints were made with; `norm()` is `sqrt(x² + y²)`, which rounds differently), and dot
//! products are written out where they matter, because nalgebra's sum starts from `+0.0` and so
//! turns a `−0.0` result into `+0.0` (which `atan2` would see). The PH code keeps its own
//! complex type [`crate::ph::C64`]: its curve algebra is complex multiplication, not vectors.

/// A horizontal vector: position (m), velocity (m/s), offset (m) or tilt pair (rad).
pub type Vec2 = nalgebra::Vector2<f64>;

/// The vector's length, `libm::hypot(x, y)`.
pub fn length(v: Vec2) -> f64 {
    libm::hypot(v.x, v.y)
}

/// The vector's direction from the x axis, `libm::atan2(y, x)`, rad.
pub fn direction_rad(v: Vec2) -> f64 {
    libm::atan2(v.y, v.x)
}

/// The vector of length `r` at angle `angle_rad` from the x axis: `(r cos a, r sin a)`.
pub fn polar(r: f64, angle_rad: f64) -> Vec2 {
    Vec2::new(r * libm::cos(angle_rad), r * libm::sin(angle_rad))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_is_hypot_not_the_square_root_of_the_squares() {
        // 3e200 squared overflows: norm() would say infinity.
        let v = Vec2::new(3e200, 4e200);
        assert!((length(v) / 5e200 - 1.0).abs() < 1e-15, "{}", length(v));
        assert!(v.norm().is_infinite());
    }

    #[test]
    fn polar_and_direction_invert_each_other() {
        let v = polar(2.0, 0.75);
        assert!((length(v) - 2.0).abs() < 1e-15 && (direction_rad(v) - 0.75).abs() < 1e-15);
    }
}
