//! Contact between airship envelopes: each envelope a sphere about the vehicle's centre, and two
//! envelopes in contact when their centres are closer than the sum of their radii (3-D).
//!
//! The plant checks every live vehicle after every integration step (h = 10 ms by default: at
//! the 1.6 m/s of two vehicles closing head-on at cruise speed that is 16 mm of travel, so a
//! contact is never stepped over). A pair counts once per contact: a new [`Contact`] is
//! reported when the pair touches and was not touching at the previous check.
//!
//! The default radius comes from the plant parameters: the yaw inertia of a uniform disc of mass
//! M and radius r is ½ M r², so r = √(2 J_θ / M) = √(2 · 0.56 / 2) = 0.748 m, an envelope about
//! 1.5 m across (docs/model.md, "Collisions").

use std::collections::BTreeSet;

use crate::airship::params::PlantParams;
use crate::event::Contact;

/// What contact does to both vehicles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CollisionEffect {
    /// Both are lost where they touched.
    Lost,
    /// Each loses this fraction of its buoyancy at once and flies on (faulty).
    Damage {
        /// β ∈ (0, 1].
        buoyancy_loss: f64,
    },
}

/// The collision settings of a plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionParams {
    /// Envelope radius of every vehicle, m.
    pub envelope_radius_m: f64,
    /// What a contact does.
    pub effect: CollisionEffect,
}

impl CollisionParams {
    /// The default: radius from the plant's yaw inertia and mass, contact loses both vehicles.
    pub fn of(p: &PlantParams) -> CollisionParams {
        CollisionParams { envelope_radius_m: envelope_radius_m(p), effect: CollisionEffect::Lost }
    }
}

/// √(2 J_θ / M): the radius of a uniform disc of mass M with yaw inertia J_θ, m.
pub fn envelope_radius_m(p: &PlantParams) -> f64 {
    (2.0 * p.inertia_yaw_kgm2 / p.mass_kg).sqrt()
}

/// One live vehicle as the contact check sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Index of the vehicle.
    pub vehicle: u32,
    /// Centre, m.
    pub pos_m: [f64; 3],
    /// Velocity, m/s.
    pub vel_m: [f64; 3],
    /// Envelope radius, m.
    pub radius_m: f64,
}

/// The pairs in contact at the last check, to report each contact once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactTracker {
    touching: BTreeSet<[u32; 2]>,
    order: Vec<usize>,
}

impl ContactTracker {
    /// The contacts among `bodies` that are new since the last check, by lower index then
    /// higher. A sweep along x: a pair is compared only when its x gap is below the largest sum
    /// of radii.
    pub fn check(&mut self, bodies: &[Body]) -> Vec<Contact> {
        let reach = 2.0 * bodies.iter().map(|b| b.radius_m).fold(0.0, f64::max);
        let order = &mut self.order;
        order.clear();
        order.extend(0..bodies.len());
        order.sort_by(|&a, &b| {
            bodies[a].pos_m[0].total_cmp(&bodies[b].pos_m[0]).then(bodies[a].vehicle.cmp(&bodies[b].vehicle))
        });
        let mut now: BTreeSet<[u32; 2]> = BTreeSet::new();
        let mut found = Vec::new();
        for (k, &i) in order.iter().enumerate() {
            let a = &bodies[i];
            for &j in &order[k + 1..] {
                let b = &bodies[j];
                if b.pos_m[0] - a.pos_m[0] >= reach {
                    break;
                }
                let d = dist(&a.pos_m, &b.pos_m);
                if d < a.radius_m + b.radius_m {
                    let pair =
                        if a.vehicle < b.vehicle { [a.vehicle, b.vehicle] } else { [b.vehicle, a.vehicle] };
                    if !self.touching.contains(&pair) {
                        found.push(Contact {
                            vehicles: pair,
                            distance_m: d,
                            relative_speed_mps: dist(&a.vel_m, &b.vel_m),
                        });
                    }
                    now.insert(pair);
                }
            }
        }
        self.touching = now;
        found.sort_by_key(|c| c.vehicles);
        found
    }
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(vehicle: u32, x: f64, z: f64) -> Body {
        Body { vehicle, pos_m: [x, 0.0, z], vel_m: [0.0; 3], radius_m: 0.75 }
    }

    #[test]
    fn the_default_envelope_is_the_disc_of_the_yaw_inertia() {
        let r = envelope_radius_m(&PlantParams::default());
        assert!((r - 0.56f64.sqrt()).abs() < 1e-15 && (r - 0.748).abs() < 1e-3, "{r}");
    }

    /// Contact is 3-D and strict, and a pair that stays in contact is reported once; after it
    /// separates, a new contact is reported again.
    #[test]
    fn a_contact_is_reported_once_per_touch() {
        let mut t = ContactTracker::default();
        assert!(t.check(&[body(0, 0.0, -5.0), body(1, 1.5, -5.0)]).is_empty(), "1.5 m is not < 1.5 m");
        assert!(t.check(&[body(0, 0.0, -5.0), body(1, 1.0, -3.5)]).is_empty(), "1.80 m apart in 3-D");
        let c = t.check(&[body(1, 1.4, -5.0), body(0, 0.0, -5.0)]);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].vehicles, [0, 1]);
        assert!((c[0].distance_m - 1.4).abs() < 1e-12);
        assert!(t.check(&[body(0, 0.0, -5.0), body(1, 1.2, -5.0)]).is_empty());
        assert!(t.check(&[body(0, 0.0, -5.0), body(1, 2.0, -5.0)]).is_empty());
        assert_eq!(t.check(&[body(0, 0.0, -5.0), body(1, 1.0, -5.0)]).len(), 1);
    }

    /// The sweep misses nothing: against every pair compared, on a random cloud.
    #[test]
    fn the_sweep_finds_every_pair_brute_force_finds() {
        let mut rng = engine::Stream::new(4, "contact-test");
        for _ in 0..50 {
            let bodies: Vec<Body> = (0..30)
                .map(|i| Body {
                    vehicle: i,
                    pos_m: [
                        rng.uniform_range(0.0, 10.0),
                        rng.uniform_range(0.0, 10.0),
                        rng.uniform_range(-6.0, -4.0),
                    ],
                    vel_m: [0.0; 3],
                    radius_m: 0.75,
                })
                .collect();
            let mut brute = Vec::new();
            for i in 0..bodies.len() {
                for j in i + 1..bodies.len() {
                    if dist(&bodies[i].pos_m, &bodies[j].pos_m) < 1.5 {
                        brute.push([i as u32, j as u32]);
                    }
                }
            }
            let found: Vec<[u32; 2]> =
                ContactTracker::default().check(&bodies).iter().map(|c| c.vehicles).collect();
            assert_eq!(found, brute);
        }
    }
}
