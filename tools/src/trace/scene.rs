//! What the 3D panel shows, as state the writer keeps between frames: each airship's status and
//! whether it was expelled, the marks of collisions, and which planned paths are on screen.
//!
//! Two scene topics, each message of which is the whole picture of its topic (a deletion of
//! everything older, then every entity): `/scene` (airships, threat discs, mission zones,
//! collision marks; every scene frame) and `/scene/paths` (the planned paths of the leaders that
//! fly, written whenever that set or a reference changes). A seek shows the last message of each
//! topic, so it loses neither; nothing stale remains, since every message replaces its topic's
//! entities: a lost leader's path goes, a promoted leader's path comes.

use models::World;
use models::airship::params::PlantParams;
use models::formation::Role;
use models::plant::{PlantCore, Status as PlantStatus};
use models::reference::Reference;
use models::{Built, mission::game::Content};

use super::foxglove::{self, Entity, Status, Vec3};

/// A collision to mark: when, the two vehicles (indices), and where (the midpoint between them,
/// drawn frame, z up, m), found at the first frame after it.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionMark {
    /// When, ns.
    pub t_ns: u64,
    /// The two vehicles (indices).
    pub vehicles: (u32, u32),
    /// Where, once placed.
    pub at: Option<Vec3>,
}

/// The scene's state.
#[derive(Debug)]
pub struct Scene {
    /// The radius the airships are drawn with, m ([`envelope_radius_m`]).
    pub envelope_radius_m: f64,
    /// Paper ids by vehicle index.
    pub ids: Vec<u32>,
    /// The `/tf` frame of each vehicle, `airship_{id}`.
    pub frames: Vec<String>,
    /// Status by vehicle index, as last drawn.
    pub status: Vec<Status>,
    /// Whether each vehicle has been expelled by an alarm (the campaign's rule: an alarm expels
    /// its suspect unless the suspect or the monitor was expelled before).
    pub expelled: Vec<bool>,
    /// Collisions so far.
    pub collisions: Vec<CollisionMark>,
    /// Events that may change a planned path since the last `/scene/paths` message.
    pub path_events: u64,
    /// What the last `/scene/paths` message drew: (path events, the leaders drawn).
    drawn_paths: Option<(u64, Vec<u32>)>,
}

impl Scene {
    /// The scene of a plant's vehicles, all healthy.
    pub fn new(plant: Option<&PlantCore>) -> Scene {
        let ids: Vec<u32> = plant.map_or(Vec::new(), |p| p.vehicles.iter().map(|v| v.id).collect());
        let n = ids.len();
        Scene {
            envelope_radius_m: plant.map_or(0.0, |p| envelope_radius_m(&p.params)),
            frames: ids.iter().map(|id| format!("airship_{id}")).collect(),
            ids,
            status: vec![Status::Healthy; n],
            expelled: vec![false; n],
            collisions: Vec::new(),
            path_events: 0,
            drawn_paths: None,
        }
    }

    /// The paper id of vehicle index `i`.
    pub fn id(&self, i: u32) -> u32 {
        self.ids.get(i as usize).copied().unwrap_or(i + 1)
    }

    /// An alarm by `monitor` on `suspect` (indices): whether it expels the suspect now.
    pub fn alarm_expels(&mut self, monitor: u32, suspect: u32) -> bool {
        let known = |i: u32| self.expelled.get(i as usize).copied();
        match (known(monitor), known(suspect)) {
            (Some(false), Some(false)) => {
                self.expelled[suspect as usize] = true;
                true
            }
            (Some(_) | None, Some(_) | None) => false,
        }
    }

    /// A collision (`Ev::Collision`, from `LogBook::lines` in log.rs, which also logs it): marks
    /// the place of vehicles `a` and `b` (indices) on `/scene` from the next frame on.
    pub fn collision(&mut self, t_ns: u64, a: u32, b: u32) {
        self.collisions.push(CollisionMark { t_ns, vehicles: (a, b), at: None });
    }

    /// Places the collisions not placed yet, between their two vehicles as they are now.
    pub fn place_collisions(&mut self, plant: &PlantCore) {
        for c in self.collisions.iter_mut().filter(|c| c.at.is_none()) {
            let pos = |i: u32| plant.vehicles.get(i as usize).map(|v| v.state);
            if let (Some(a), Some(b)) = (pos(c.vehicles.0), pos(c.vehicles.1)) {
                c.at = Some(Vec3 { x: (a[0] + b[0]) / 2.0, y: (a[1] + b[1]) / 2.0, z: -(a[2] + b[2]) / 2.0 });
            }
        }
    }

    /// Each vehicle's status now.
    pub fn statuses(plant: &PlantCore) -> impl Iterator<Item = Status> + '_ {
        plant.vehicles.iter().enumerate().map(|(i, v)| match v.status {
            PlantStatus::Lost { .. } => Status::Lost,
            PlantStatus::Healthy if plant.is_faulty(i) => Status::Faulty,
            PlantStatus::Healthy => Status::Healthy,
        })
    }

    /// The entities of a `/scene` message at `t_ns`.
    pub fn entities<'a>(&'a self, built: &Built, t_ns: u64) -> Vec<Entity<'a>> {
        let mut out: Vec<Entity<'a>> = (0..self.ids.len())
            .map(|i| {
                let (id, frame, r) = (self.ids[i], &self.frames[i], self.envelope_radius_m);
                foxglove::airship_entity(t_ns, id, frame, r, self.status[i], self.expelled[i])
            })
            .collect();
        if let World::Airships(w) = &built.scenario.world {
            for (k, th) in w.threats.iter().enumerate().filter(|(_, th)| th.at.as_ns() <= t_ns) {
                let c = [th.threat.centre.re, th.threat.centre.im];
                out.push(foxglove::disc(
                    t_ns,
                    format!("threat_{k}"),
                    c,
                    th.threat.radius_m,
                    [1.0, 0.1, 0.1, 0.4],
                ));
            }
        }
        if let Some(m) = built.mission() {
            for (k, (c, r)) in m.world.zones.iter().enumerate() {
                let color = match m.world.game.configs[m.truth][k] {
                    Content::Unit => [1.0, 0.1, 0.1, 0.4],
                    Content::Decoy => [1.0, 0.6, 0.0, 0.4],
                    Content::Empty => [0.6, 0.6, 0.6, 0.3],
                };
                out.push(foxglove::disc(t_ns, format!("threat_zone_{k}"), *c, *r, color));
            }
        }
        for (k, c) in self.collisions.iter().enumerate() {
            let Some(at) = c.at else { continue };
            let (a, b) = (self.id(c.vehicles.0), self.id(c.vehicles.1));
            let text = format!("collision {a} and {b} at {:.2} s", c.t_ns as f64 * 1e-9);
            out.push(foxglove::label(t_ns, format!("collision_{k}"), at, text));
            out.push(foxglove::disc(
                t_ns,
                format!("collision_disc_{k}"),
                [at.x, at.y],
                3.0,
                [1.0, 0.0, 0.0, 0.6],
            ));
        }
        out
    }

    /// The leaders that fly (indices), whose paths `/scene/paths` draws.
    fn leaders(&self, built: &Built) -> Vec<u32> {
        (0..self.ids.len())
            .filter(|&i| self.status[i] != Status::Lost)
            .filter(|&i| matches!(built.onboard(i).map(|o| &o.role), Some(Role::Leader(_))))
            .map(|i| i as u32)
            .collect()
    }

    /// The entities of a `/scene/paths` message, if the paths changed since the last one (or none
    /// was written yet).
    pub fn paths_if_changed(
        &mut self,
        built: &Built,
        plant: &PlantCore,
        t_ns: u64,
    ) -> Option<Vec<Entity<'static>>> {
        let leaders = self.leaders(built);
        let key = (self.path_events, leaders);
        if self.drawn_paths.as_ref() == Some(&key) {
            return None;
        }
        let entities = key
            .1
            .iter()
            .filter_map(|&i| {
                let v = &plant.vehicles[i as usize];
                let Some(Role::Leader(r)) = built.onboard(i as usize).map(|o| &o.role) else { return None };
                let points: Vec<Vec3> = match r {
                    // A PH path sampled every 2 m, at the commanded altitude.
                    Reference::Ph(ph) => {
                        ph.path.sample(2.0).iter().map(|c| Vec3 { x: c.re, y: c.im, z: -v.z_ref_m }).collect()
                    }
                    // A polyline reference draws none.
                    Reference::Polyline(_) => return None,
                };
                Some(foxglove::path_entity(t_ns, v.id, points))
            })
            .collect();
        self.drawn_paths = Some(key);
        Some(entities)
    }
}

/// The radius of an airship's envelope as drawn, m: that of a body whose yaw inertia is a
/// disc's about its axis, `J_θ = M r² / 2`, so `r = √(2 J_θ / M)` (0.748 m with the defaults,
/// an envelope 1.5 m across). The plant has no envelope size of its own yet; when it gets one,
/// this is the one place to read it.
pub fn envelope_radius_m(p: &PlantParams) -> f64 {
    libm::sqrt(2.0 * p.inertia_yaw_kgm2 / p.mass_kg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_envelope_is_1_5_m_across() {
        let r = envelope_radius_m(&PlantParams::default());
        assert!((r - 0.748_331).abs() < 1e-6, "{r}");
        let e = foxglove::airship_entity(0, 3, "airship_3", r, Status::Healthy, false);
        let v = serde_json::to_value(&e).unwrap();
        let body = &v["spheres"][0]["size"];
        for axis in ["x", "y", "z"] {
            assert_eq!(body[axis].as_f64(), Some(1.4967), "{axis}");
        }
        // The nose sits on the envelope, on the body's x axis.
        assert_eq!(v["spheres"][1]["pose"]["position"]["x"].as_f64(), Some(0.7483));
    }

    #[test]
    fn an_expelled_vehicle_expels_nobody_and_is_expelled_once() {
        let mut s = Scene::new(None);
        s.ids = vec![1, 2, 3];
        s.expelled = vec![false; 3];
        assert!(s.alarm_expels(2, 1));
        assert!(!s.alarm_expels(0, 1), "already expelled");
        assert!(!s.alarm_expels(1, 0), "an expelled monitor cannot expel");
        assert!(s.alarm_expels(0, 2));
        assert!(!s.alarm_expels(9, 0), "an unknown index is ignored");
    }

    #[test]
    fn a_collision_is_marked_once_placed() {
        let mut s = Scene::new(None);
        s.collision(7, 0, 1);
        assert_eq!(s.collisions, [CollisionMark { t_ns: 7, vehicles: (0, 1), at: None }]);
    }
}
