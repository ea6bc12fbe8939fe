//! Warnings about a valid scenario that probably does not do what its author meant: detection
//! that cannot flag, vehicles and faults no detector watches, DNFD monitors that never hear k,
//! faults placed where the detectors are off, a mission that cannot learn of its losses.
//! `idcfd check` prints them (and fails on them with `--deny-warnings`); a run does not stop for
//! them.
//!
//! Who watches whom (docs/detection.md): DAFD and DNFD run on a follower i and watch j, the
//! vehicle i follows (its first edge); DNFD also needs k, j's own leader (or the reference when
//! j leads), to send i its heading over the network. A vehicle nobody follows (a string's tail)
//! is watched only by the vehicle it follows: its proximity check and DAFD (issue 16), not DNFD.

use crate::detect::config::DetectionSpec;
use crate::formation::Role;
use crate::mission::belief::OnFaulty;
use crate::network::LossModel;

use super::airships::AirshipWorld;
use super::validated::{Scenario, World};

/// One warning, with the field path it is about.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Warning {
    /// A short stable name of the kind of warning, such as `dafd_without_threshold`.
    pub code: &'static str,
    /// Field path, such as `world.Airships.detection.dafd.threshold_m`.
    pub path: String,
    /// What is wrong and what to do, naming the ids involved.
    pub message: String,
}

/// Every warning of a validated scenario, in schema order.
pub fn warnings(s: &Scenario) -> Vec<Warning> {
    let World::Airships(w) = &s.world else { return Vec::new() };
    let mut out = Vec::new();
    let mut warn =
        |code, path: &str, message: String| out.push(Warning { code, path: path.to_owned(), message });
    let det = w.detection.as_ref();
    let base = "world.Airships.detection";
    let dafd_flags = det.is_some_and(|(d, _)| d.dafd.is_some_and(|a| a.threshold_m.is_some()));
    if let Some((d, _)) = det
        && d.dafd.is_some_and(|a| a.threshold_m.is_none())
    {
        warn(
            "dafd_without_threshold",
            &format!("{base}.dafd.threshold_m"),
            "DAFD is on without a threshold: it records J_r and never flags. Calibrate it on a fault-free \
             twin of this scenario (the same file without `faults`): `idcfd calibrate TWIN.ron --seeds 1001..1040`, \
             and set the threshold_m it prints"
                .to_owned(),
        );
    }
    // The followers of each vehicle (by index), and whether each runs a detector that flags.
    let n = w.vehicles.len();
    let monitors: Vec<bool> = det.map_or(vec![false; n], |(_, m)| m.clone());
    let j_of = |i: usize| match &w.vehicles[i].role {
        Role::Follower(edges) => edges.first().map(|e| e.vehicle as usize),
        Role::Leader(_) => None,
    };
    // Followers of v; those that run a detector that flags an actuator fault (DAFD with a
    // threshold, or DNFD); every follower runs the proximity loss test when detection is on.
    let followers = |v: usize| -> Vec<usize> { (0..n).filter(|&i| j_of(i) == Some(v)).collect() };
    // A tail is watched by the vehicle it follows, with DAFD (docs/detection.md).
    let flagged_by = |v: usize| -> Vec<usize> {
        let mut by: Vec<usize> = followers(v)
            .into_iter()
            .filter(|&i| dafd_flags || monitors.get(i).copied().unwrap_or(false))
            .collect();
        if followers(v).is_empty() && dafd_flags {
            by.extend(j_of(v));
        }
        by
    };
    if let Some((d, _)) = det {
        let unwatched: Vec<String> =
            (0..n).filter(|&v| followers(v).is_empty()).map(|v| w.vehicles[v].id.to_string()).collect();
        if !unwatched.is_empty() {
            let (s, them, it, s2) =
                if unwatched.len() > 1 { ("s", "them", "each", "s") } else { ("", "it", "it", "s") };
            warn(
                "unwatched_vehicles",
                base,
                format!(
                    "no vehicle follows vehicle{s} {}: DNFD never watches {them}; only the vehicle {it} \
                     follow{s2} does, by its proximity check and DAFD (a string's tail)",
                    unwatched.join(", "),
                ),
            );
        }
        dnfd_indegree(w, d, &monitors, &mut warn);
    }
    for (k, plan) in w.faults.iter().enumerate() {
        let path = format!("world.Airships.faults[{k}]");
        let candidates: Vec<usize> = if plan.vehicles.is_empty() {
            vec![plan.fault.vehicle as usize]
        } else {
            plan.vehicles.iter().map(|v| *v as usize).collect()
        };
        // A loss of buoyancy brings the vehicle down, which the proximity test of any follower
        // sees; an actuator fault needs DAFD (with a threshold) or DNFD on a follower.
        let buoyancy = matches!(
            plan.fault.kind,
            crate::faults::FaultKind::BuoyancyLossSudden { .. }
                | crate::faults::FaultKind::BuoyancyLossGradual { .. }
        );
        let blind: Vec<String> = candidates
            .iter()
            .filter(|&&v| {
                v < n
                    && (det.is_none()
                        || if buoyancy {
                            followers(v).is_empty() && j_of(v).is_none()
                        } else {
                            flagged_by(v).is_empty()
                        })
            })
            .map(|&v| w.vehicles[v].id.to_string())
            .collect();
        if !blind.is_empty() {
            let why = match det {
                None => "the scenario has no detection section".to_owned(),
                Some(_) if buoyancy => "no vehicle follows it".to_owned(),
                Some(_) if !dafd_flags => {
                    "no vehicle that follows it runs DNFD, and DAFD has no threshold".to_owned()
                }
                Some(_) => "no vehicle follows it".to_owned(),
            };
            warn(
                "fault_undetectable",
                &format!("{path}.vehicle"),
                format!("nothing can detect a fault on vehicle {}: {why}", blind.join(", ")),
            );
        }
        let (lo, hi) = match &plan.onset_s {
            None => (plan.fault.onset_s, plan.fault.onset_s),
            Some(crate::faults::Distribution::Uniform { lo, hi }) => (*lo, *hi),
            Some(crate::faults::Distribution::OneOf(xs)) => (
                xs.iter().copied().fold(f64::INFINITY, f64::min),
                xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        };
        let onset = if lo == hi { format!("{lo} s") } else { format!("in [{lo}, {hi}] s") };
        if let Some((d, _)) = det
            && lo < d.start_s
        {
            warn(
                "fault_before_detection",
                &format!("{path}.onset_s"),
                format!(
                    "the onset {onset} is before the detectors start (detection.start_s = {} s)",
                    d.start_s
                ),
            );
        }
        for &v in candidates.iter().filter(|&&v| v < n) {
            let leader = w
                .vehicles
                .iter()
                .find(|l| l.formation == w.vehicles[v].formation && matches!(l.role, Role::Leader(_)));
            if let Some(Role::Leader(r)) = leader.map(|l| &l.role)
                && lo < r.start_s()
            {
                warn(
                    "fault_during_hold",
                    &format!("{path}.onset_s"),
                    format!(
                        "the onset {onset} is while formation {} holds on the ground (its reference starts at {} s): \
                         DNFD is off below its speed floor then",
                        w.vehicles[v].formation,
                        r.start_s()
                    ),
                );
                break;
            }
        }
        if let Some(net) = &w.network {
            for o in &net.outages {
                if lo < o.end_s && hi >= o.start_s {
                    let which = if o.links.is_some() { "some links are" } else { "every link is" };
                    warn(
                        "fault_during_outage",
                        &format!("{path}.onset_s"),
                        format!(
                            "the onset {onset} is during the outage [{}, {}) s, when {which} down: DNFD misses k's headings then",
                            o.start_s, o.end_s
                        ),
                    );
                }
            }
        }
    }
    drag_limited_speed(w, &mut warn);
    // The mission learns of losses and faults only from the alarms (docs/mission.md).
    if let Some(m) = &w.mission {
        let mission = "world.Airships.mission";
        if det.is_none() {
            warn(
                "mission_without_detection",
                mission,
                "the mission learns of lost vehicles only from the detectors' alarms, and detection is off:                  it will count every vehicle to the end. Add a `detection` section (the proximity check                  needs nothing more)"
                    .to_owned(),
            );
        } else if m.on_faulty != OnFaulty::CountAsLost
            && !dafd_flags
            && det.is_some_and(|(d, _)| d.dnfd.is_none())
        {
            warn(
                "on_faulty_without_fault_detector",
                &format!("{mission}.on_faulty"),
                format!(
                    "on_faulty is {:?} but neither DAFD (with a threshold) nor DNFD runs: no alarm will name a                      vehicle faulty, so the setting never applies",
                    m.on_faulty
                ),
            );
        }
    }
    out
}

/// A formation whose followers cannot fly fast enough to keep up: a follower re-attaching (or
/// closing a gap) flies at up to the cruise speed plus `reattach_speed_mps`, and eq. (1)'s drag at
/// that speed, `C_x v`, must stay within what the tilt limit gives, `(M g − F_B) sin γ_max`
/// (docs/model.md, "The plan's trim"). Beyond it the follower cannot close on its slot and the
/// slot checks name it.
fn drag_limited_speed(w: &AirshipWorld, warn: &mut dyn FnMut(&'static str, &str, String)) {
    let authority_n = w.plant.hover_thrust_n() * libm::sin(w.gains.tilt_rad_max);
    let drag = w.plant.drag_ns_per_m[0].max(w.plant.drag_ns_per_m[1]);
    if drag <= 0.0 {
        return;
    }
    let v_max = authority_n / drag - w.gains.reattach_speed_mps;
    // Formations in file order: the order their ids first appear among the vehicles.
    let mut formations: Vec<u32> = Vec::new();
    for v in &w.vehicles {
        if !formations.contains(&v.formation) {
            formations.push(v.formation);
        }
        let Role::Leader(r) = &v.role else { continue };
        let speed = r.cruise_speed_mps();
        let fi = formations.len() - 1;
        if speed > v_max {
            warn(
                "drag_limited_speed",
                &format!("world.Airships.formations[{fi}].reference.speed_mps"),
                format!(
                    "vehicle {} leads at {speed} m/s: a follower closing on its slot flies up to {:.2} m/s (cruise + \
                     reattach_speed_mps), where drag takes {:.2} N of the {authority_n:.2} N the tilt limit gives: \
                     its followers cannot keep up; the fastest cruise that leaves the margin is {v_max:.2} m/s",
                    v.id,
                    speed + w.gains.reattach_speed_mps,
                    drag * (speed + w.gains.reattach_speed_mps),
                ),
            );
        }
    }
}

/// A DNFD monitor i whose k can never reach it (indegree 1 in G_DNFD): the link k → i loses
/// every packet.
fn dnfd_indegree(
    w: &AirshipWorld,
    d: &DetectionSpec,
    monitors: &[bool],
    warn: &mut dyn FnMut(&'static str, &str, String),
) {
    let (Some(_), Some(net)) = (&d.dnfd, &w.network) else { return };
    let j_of = |i: usize| match &w.vehicles[i].role {
        Role::Follower(edges) => edges.first().map(|e| e.vehicle as usize),
        Role::Leader(_) => None,
    };
    let always_lost = |l: &LossModel| match *l {
        LossModel::None => false,
        LossModel::Bernoulli { prob } => prob >= 1.0,
        // Lost in both states, or in a good state it never leaves (the chain starts good).
        LossModel::GilbertElliott { p_good_bad, loss_good, loss_bad, .. } => {
            loss_good >= 1.0 && (loss_bad >= 1.0 || p_good_bad == 0.0)
        }
    };
    for i in (0..w.vehicles.len()).filter(|&i| monitors.get(i).copied().unwrap_or(false)) {
        let Some(j) = j_of(i) else { continue };
        let k = j_of(j).unwrap_or(j);
        let link = (k as u32, i as u32);
        let loss = net.loss_overrides.iter().find(|(l, _)| *l == link).map_or(&net.loss, |(_, l)| l);
        if always_lost(loss) {
            let (vi, vj, vk) = (w.vehicles[i].id, w.vehicles[j].id, w.vehicles[k].id);
            warn(
                "dnfd_indegree",
                "world.Airships.detection.dnfd.monitors",
                format!(
                    "DNFD monitor {vi} (watching {vj}) has indegree 1 in G_DNFD: the link {vk} → {vi} loses every packet, \
                     so it never receives {vk}'s heading{}",
                    if k == j { " (the reference)" } else { "" }
                ),
            );
        }
    }
}
