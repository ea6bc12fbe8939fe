//! Attitude as a rotation: the unit quaternion of an airship's yaw θ, pitch γ and roll φ.
//!
//! Frame: world x, y horizontal, z down (eq. (1)); body axes start aligned with the world's.
//! Eq. (1) tilts the thrust, which acts along −z of the body, by γ towards +x and by φ towards +y
//! (`ẍ ∝ T sin γ`, `ÿ ∝ T sin φ`). The rotation that does the same is yaw θ about z, then a
//! rotation of −γ about y (a right-handed +γ about y would tip −z towards −x), then φ about x:
//! `R = R_z(θ) R_y(−γ) R_x(φ)`. It sends the body's −z to `(sin γ cos φ, sin φ, −cos γ cos φ)`,
//! eq. (1)'s thrust direction to first order in the smaller angle (eq. (1) itself has
//! `(sin γ, sin φ, −cos γ cos φ)`, not a unit vector). Used to show attitude, not to integrate it.
//! nalgebra evaluates the half-angle sines and cosines through `libm` (`libm-force`).

use nalgebra::UnitQuaternion;

use super::dynamics::{PITCH, ROLL, State, YAW};

/// The body-to-world rotation of yaw θ, pitch γ and roll φ, rad.
pub fn body_to_world(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll_rad, -pitch_rad, yaw_rad)
}

/// The body-to-world rotation of a state's attitude.
pub fn of_state(x: &State) -> UnitQuaternion<f64> {
    body_to_world(x[YAW], x[PITCH], x[ROLL])
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    #[test]
    fn the_thrust_axis_tips_the_way_eq_1_accelerates() {
        let down = Vector3::new(0.0, 0.0, -1.0);
        let (g, p) = (0.3, 0.2);
        let t = body_to_world(0.0, g, p) * down;
        let want = Vector3::new(libm::sin(g) * libm::cos(p), libm::sin(p), -libm::cos(g) * libm::cos(p));
        assert!((t - want).amax() < 1e-12, "{t:?} vs {want:?}");
        // Pure pitch: thrust forward (+x); pure roll: thrust to +y.
        assert!((body_to_world(0.0, g, 0.0) * down).x > 0.0);
        assert!((body_to_world(0.0, 0.0, p) * down).y > 0.0);
    }

    #[test]
    fn yaw_turns_the_nose_about_the_vertical() {
        let nose = body_to_world(core::f64::consts::FRAC_PI_2, 0.0, 0.0) * Vector3::new(1.0, 0.0, 0.0);
        assert!((nose - Vector3::new(0.0, 1.0, 0.0)).amax() < 1e-15);
    }
}
