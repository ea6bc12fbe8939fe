//! The `/log` lines of a trace: every fault, detection, expulsion, re-attachment, loss,
//! re-plan, hit, sub-formation, engagement and abort, each naming its vehicles by paper id and
//! stamped with the exact time of the event (the alarm's own time for a detection, the loss's
//! step for a loss), not the sample at which the trace notices it.

use engine::{Delivery, SimDuration};
use models::Ev;
use models::faults::Fault;
use models::plant::PlantCore;

use super::foxglove::Level;
use super::scene::Scene;

/// One `/log` line.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Its time, ns.
    pub t_ns: u64,
    /// Its level.
    pub level: Level,
    /// Its name (the Log panel's "node"): `fault`, `detection`, `expulsion`, `reconfiguration`,
    /// `plant`, `decision`, `mission`, `engine`.
    pub name: &'static str,
    /// The text.
    pub message: String,
}

/// What the lines need that the events do not carry: the scenario's faults as drawn for the seed.
#[derive(Debug, Default)]
pub struct LogBook {
    faults: Vec<Fault>,
}

/// "61.78 s": an exact instant, in seconds with as many digits as it needs.
fn at(t_ns: u64) -> String {
    SimDuration::from_ns(t_ns).to_string()
}

/// The `/log` line of a collision between vehicles `a` and `b` (indices) at `t_ns`: the hook for
/// `Ev::Collision` (with [`Scene::collision`]).
pub fn collision_line(scene: &Scene, t_ns: u64, a: u32, b: u32) -> Line {
    let message = format!("vehicles {} and {} collide at {}", scene.id(a), scene.id(b), at(t_ns));
    Line { t_ns, level: Level::Error, name: "plant", message }
}

impl LogBook {
    /// The book of a plant's faults.
    pub fn new(plant: Option<&PlantCore>) -> LogBook {
        LogBook { faults: plant.map_or(Vec::new(), |p| p.faults.iter().map(|f| f.fault).collect()) }
    }

    /// The lines of a delivered event, appended to `out`; expulsions are noted in `scene`.
    pub fn lines(&self, d: &Delivery<'_, Ev>, onboard: Option<u32>, scene: &mut Scene, out: &mut Vec<Line>) {
        let t = d.at.as_ns();
        let mut line = |t_ns: u64, level: Level, name: &'static str, message: String| {
            out.push(Line { t_ns, level, name, message });
        };
        match d.event {
            // Once, at its monitor (the alarm is broadcast to every vehicle).
            Ev::Alarm(a) if onboard == Some(a.monitor) => {
                let (monitor, suspect) = (scene.id(a.monitor), scene.id(a.suspect));
                let msg = format!(
                    "{}: vehicle {monitor} flags vehicle {suspect} at {}",
                    a.detector.name(),
                    at(a.time_ns)
                );
                line(a.time_ns, Level::Warning, "detection", msg);
                if scene.alarm_expels(a.monitor, a.suspect) {
                    let msg = format!(
                        "vehicle {suspect} expelled from the formation by vehicle {monitor}'s {} alarm at {}",
                        a.detector.name(),
                        at(a.time_ns)
                    );
                    line(a.time_ns, Level::Warning, "expulsion", msg);
                }
            }
            Ev::Reattached(r) => {
                let to = r.to.map_or("leads the formation".to_owned(), |l| {
                    format!("follows vehicle {} at {:.1} m", scene.id(l), r.range_m)
                });
                line(
                    r.time_ns,
                    Level::Info,
                    "reconfiguration",
                    format!("vehicle {} {to} from {}", scene.id(r.vehicle), at(r.time_ns)),
                );
            }
            Ev::FaultOnset { fault } => {
                let msg = match self.faults.get(*fault as usize) {
                    Some(f) => {
                        // Motors as the scenario numbers them (1..4; the model's index is 0..3).
                        let motor =
                            f.motor.map_or(String::new(), |m| format!(", motor {}", u32::from(m) + 1));
                        format!(
                            "fault {fault}: vehicle {}{motor}, {:?} begins at {}",
                            scene.id(f.vehicle),
                            f.kind,
                            at(t)
                        )
                    }
                    None => format!("fault {fault} begins at {}", at(t)),
                };
                line(t, Level::Warning, "fault", msg);
            }
            Ev::Replanned { vehicle, threat, detoured, ok } => {
                let msg = format!(
                    "vehicle {} re-planned around threat {threat} at {} (detour: {detoured}, flyable: {ok})",
                    scene.id(*vehicle),
                    at(t)
                );
                line(t, Level::Info, "decision", msg);
            }
            Ev::RunAborted(c) => {
                let msg =
                    format!("run aborted: vehicle {}: non-finite {} at {}", c.vehicle_id, c.field, at(t));
                line(t, Level::Error, "engine", msg);
            }
            Ev::Collision(c) => {
                scene.collision(t, c.vehicles[0], c.vehicles[1]);
                out.push(collision_line(scene, t, c.vehicles[0], c.vehicles[1]));
            }
            Ev::Hit { vehicle } => {
                let msg =
                    format!("vehicle {} hit: body damage, buoyancy lost, at {}", scene.id(*vehicle), at(t));
                line(t, Level::Warning, "mission", msg);
            }
            Ev::Route(r) if r.lead => {
                line(
                    t,
                    Level::Info,
                    "mission",
                    format!("vehicle {} leads a sub-formation from {}", scene.id(r.vehicle), at(t)),
                );
            }
            Ev::Engage { group, lost } => {
                line(
                    t,
                    Level::Warning,
                    "mission",
                    format!("group {group} engaged: {lost} vehicle(s) hit at {}", at(t)),
                );
            }
            Ev::Alarm(_)
            | Ev::Route(_)
            | Ev::Epoch { .. }
            | Ev::ScriptedHit { .. }
            | Ev::Detached { .. }
            | Ev::Phold
            | Ev::Step
            | Ev::Sample
            | Ev::Measured(_)
            | Ev::ControlTick
            | Ev::DetectTick
            | Ev::Command { .. }
            | Ev::Send(_)
            | Ev::Deliver(_)
            | Ev::ThreatAppears { .. } => {}
        }
    }

    /// The line of vehicle `i`'s loss, at the step it was lost (`at_s`, rounded to the ns).
    pub fn loss(scene: &Scene, i: u32, at_s: f64) -> Line {
        let t_ns = libm::round(at_s * 1e9) as u64;
        Line {
            t_ns,
            level: Level::Error,
            name: "plant",
            message: format!("vehicle {} lost at {}", scene.id(i), at(t_ns)),
        }
    }
}

/// Whether an event may change a leader's planned path (re-plans, routes, sub-formations,
/// re-attachments, hits).
pub fn moves_paths(e: &Ev) -> bool {
    match e {
        Ev::Replanned { .. } | Ev::Route(_) | Ev::Detached { .. } | Ev::Reattached(_) | Ev::Hit { .. } => {
            true
        }
        Ev::Phold
        | Ev::Step
        | Ev::RunAborted(_)
        | Ev::Collision(_)
        | Ev::Sample
        | Ev::Measured(_)
        | Ev::ControlTick
        | Ev::DetectTick
        | Ev::Alarm(_)
        | Ev::Command { .. }
        | Ev::Send(_)
        | Ev::Deliver(_)
        | Ev::FaultOnset { .. }
        | Ev::ThreatAppears { .. }
        | Ev::Epoch { .. }
        | Ev::Engage { .. }
        | Ev::ScriptedHit { .. } => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_print_exactly() {
        assert_eq!(at(61_780_000_000), "61.78 s");
        assert_eq!(at(1), "0.000000001 s");
        let s = Scene::new(None);
        let l = collision_line(&s, 5, 0, 1);
        assert_eq!(l.level, Level::Error);
        assert!(l.message.starts_with("vehicles 1 and 2 collide"), "{}", l.message);
    }
}
