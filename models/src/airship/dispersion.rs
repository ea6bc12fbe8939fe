//! Model mismatch: each vehicle's plant parameters dispersed around the nominal ones, per seed.
//!
//! The detectors and the controllers keep the nominal [`PlantParams`]; only the plant's truth
//! uses the drawn ones (docs/model.md, "Model mismatch"). Every factor is uniform on
//! [1 − d, 1 + d], d = `dispersion_pct` / 100, drawn from the vehicle's own stream
//! `scenario/plant/{id}` in a fixed order (mass, net weight, C_x, C_y, C_z, the four motor
//! gains), so that a vehicle's draws depend on the seed and its id only: adding a vehicle, a
//! fault or a draw elsewhere shifts nothing. With d = 0 nothing is drawn and every factor is
//! exactly 1.
//!
//! The buoyancy is dispersed through the net weight M g − F_B, not on its own: the parameters
//! the detectors' model is written in (eqs. (4)–(7), docs/model-reference.md §1.4) are D/M and
//! (M g − F_B)/M, and the polytope they are designed for bounds those. A 2 kg envelope trimmed
//! to 15 % of its weight has F_B = 0.85 M g, so ±3 % on M and on F_B separately would move the
//! net weight by up to ±37 %, far outside a ±20 % polytope; ±d on the net weight itself keeps
//! (M g − F_B)/M within about ±2d. The draw gives F_B = M' g − f_w (M g − F_B).

use engine::Stream;

use super::params::PlantParams;

/// One vehicle's plant: its own parameters and the gain of each motor (output = gain × command).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehiclePlant {
    /// The vehicle's parameters (mass, net weight through the buoyancy, and linear drag
    /// dispersed; the rest nominal).
    pub params: PlantParams,
    /// Gain of motors 1..4: the force produced per newton commanded. Exactly 1 for the nominal
    /// plant.
    pub motor_gain: [f64; 4],
}

impl VehiclePlant {
    /// The nominal plant, every factor exactly 1.
    pub fn nominal(p: &PlantParams) -> VehiclePlant {
        VehiclePlant { params: *p, motor_gain: [1.0; 4] }
    }
}

/// The name of vehicle `id`'s dispersion stream.
pub fn stream_name(id: u32) -> String {
    format!("scenario/plant/{id}")
}

/// Vehicle `id`'s plant under master seed `seed`: every dispersed parameter times a factor
/// uniform on [1 − d, 1 + d], d = `pct` / 100 (validated: 0 ≤ pct < 100).
pub fn disperse(nominal: &PlantParams, pct: f64, seed: u64, id: u32) -> VehiclePlant {
    if pct == 0.0 {
        return VehiclePlant::nominal(nominal);
    }
    let d = pct / 100.0;
    let mut s = Stream::new(seed, &stream_name(id));
    let mut factor = || s.uniform_range(1.0 - d, 1.0 + d);
    let mut p = *nominal;
    let net_weight_n = nominal.mass_kg * nominal.gravity_mps2 - nominal.buoyancy_n;
    p.mass_kg *= factor();
    p.buoyancy_n = p.mass_kg * p.gravity_mps2 - net_weight_n * factor();
    for c in &mut p.drag_ns_per_m {
        *c *= factor();
    }
    let motor_gain = [factor(), factor(), factor(), factor()];
    VehiclePlant { params: p, motor_gain }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_dispersion_is_the_nominal_plant_exactly() {
        let p = PlantParams::default();
        assert_eq!(disperse(&p, 0.0, 7, 3), VehiclePlant::nominal(&p));
    }

    /// Every factor stays in its band, the draws differ between vehicles and seeds, and a
    /// vehicle's draws do not depend on any other vehicle.
    #[test]
    fn factors_stay_in_the_band_and_depend_on_seed_and_id_only() {
        let p = PlantParams::default();
        let a = disperse(&p, 3.0, 1, 2);
        let net = |q: &PlantParams| q.mass_kg * q.gravity_mps2 - q.buoyancy_n;
        for (x, n) in [(a.params.mass_kg, p.mass_kg), (net(&a.params), net(&p))]
            .into_iter()
            .chain(a.params.drag_ns_per_m.iter().copied().zip(p.drag_ns_per_m))
            .chain(a.motor_gain.iter().copied().zip([1.0; 4]))
        {
            assert!((x / n - 1.0).abs() <= 0.03 && x != n, "{x} against {n}");
        }
        assert_eq!(a, disperse(&p, 3.0, 1, 2));
        assert_ne!(a, disperse(&p, 3.0, 1, 3));
        assert_ne!(a, disperse(&p, 3.0, 2, 2));
        assert_eq!(a.params.inertia_yaw_kgm2, p.inertia_yaw_kgm2);
    }
}
