//! The mission part of a run summary: the game's outcome, the decisions, and what the mission
//! knew of its vehicles against the truth (the plant's losses, passed in: this module reads no
//! model but the mission). Times in s; vehicles by id.

use serde::Serialize;

use super::belief::{OnFaulty, Taken};
use super::model::MissionCore;

/// The mission's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MissionSummary {
    /// Blue's policy.
    pub policy: &'static str,
    /// What blue knew: `"perfect"` or `"noisy"`.
    pub info: &'static str,
    /// What each zone held at t = 0.
    pub truth: Vec<&'static str>,
    /// When red moves: how many times its configuration changed (absent for a static red).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub red_relocations: Option<u32>,
    /// What becomes of a vehicle a DAFD or DNFD alarm names: `"keep"`, `"send_home"` or
    /// `"count_as_lost"`.
    pub on_faulty: &'static str,
    /// m_p per vehicle at its target (a member of its group there, not lost), minus the munitions
    /// fired (−J of eq. (16)).
    pub munitions_delivered: f64,
    /// Munitions fired at zones.
    pub munitions_fired: u32,
    /// Vehicles hit (body damage).
    pub vehicles_lost: u32,
    /// Every vehicle lost (the plant's truth) or taken for lost by the mission, in scenario order:
    /// when it was lost, when the mission knew, and from whom.
    pub known_losses: Vec<KnownLossSummary>,
    /// Every vehicle a DAFD or DNFD alarm named to the mission, in the order it had them.
    pub known_faults: Vec<KnownFaultSummary>,
    /// Per formation.
    pub formations: Vec<MissionFormationSummary>,
    /// Every engagement by a ground unit (attrition MDP only).
    pub engagements: Vec<EngagementSummary>,
    /// Every decision, in time order.
    pub decisions: Vec<DecisionSummary>,
    /// Legs flown with k = 1.25 because no tangent scale met κ_max.
    pub unflyable_legs: u32,
}

/// One engagement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngagementSummary {
    /// When the group passes the zone, s.
    pub time_s: f64,
    /// The zone (index in the scenario).
    pub zone: usize,
    /// Formation id.
    pub formation: u32,
    /// Vehicles hit.
    pub hit: u8,
}

/// One formation's mission.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MissionFormationSummary {
    /// Formation id.
    pub id: u32,
    /// Nodes its leading group visited, from the base.
    pub route: Vec<String>,
    /// Routes of the groups split off it.
    pub split_routes: Vec<Vec<String>>,
    /// Vehicles at the end that are members of its groups (as the mission believes) and not lost.
    pub survivors: u32,
    /// When its leading group's reference reached the target (the group then holds there), s.
    pub reached_target_at_s: Option<f64>,
    /// The vehicles the mission believed usable against those not lost (the truth), at t = 0 and
    /// at every change of either.
    pub usable: Vec<UsableSummary>,
}

/// The vehicles of a formation the mission believed usable, and those truly not lost, from a time on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UsableSummary {
    /// From when, s.
    pub at_s: f64,
    /// Ids the mission counted in the game state.
    pub believed: Vec<u32>,
    /// Ids not lost.
    pub truth: Vec<u32>,
}

/// What the mission knew of one lost vehicle (or one it took for lost).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KnownLossSummary {
    /// Vehicle id.
    pub vehicle: u32,
    /// Its formation id.
    pub formation: u32,
    /// When the mission's combat hit it, s (null: not hit by red; a collision, or not lost).
    pub hit_at_s: Option<f64>,
    /// When it was lost (the plant), s; null: it was not (a false alarm).
    pub lost_at_s: Option<f64>,
    /// When the mission had the alarm that named it, s; null: nobody detected it.
    pub known_at_s: Option<f64>,
    /// The detector of that alarm: `"PROXIMITY"`, `"DAFD"` or `"DNFD"`.
    pub by: Option<&'static str>,
    /// The monitor that raised it (id).
    pub monitor: Option<u32>,
    /// When the monitor raised it, s.
    pub raised_at_s: Option<f64>,
    /// What the alarm made of it: `"lost"` or `"faulty"`.
    pub taken_as: Option<&'static str>,
    /// When its group re-derived its choice because of it, s.
    pub replan_at_s: Option<f64>,
    /// `replan_at_s − lost_at_s`, s.
    pub replan_delay_s: Option<f64>,
}

/// One vehicle a DAFD or DNFD alarm named to the mission.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KnownFaultSummary {
    /// Vehicle id.
    pub vehicle: u32,
    /// The detector: `"DAFD"` or `"DNFD"`.
    pub by: &'static str,
    /// The monitor (id).
    pub monitor: u32,
    /// When the monitor raised it, s.
    pub raised_at_s: f64,
    /// When the mission had it, s.
    pub known_at_s: f64,
    /// What became of it: `"kept"`, `"sent_home"` or `"counted_lost"`.
    pub action: &'static str,
    /// When its group re-derived its choice because of it, s.
    pub replan_at_s: Option<f64>,
}

/// One mission decision.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DecisionSummary {
    /// When, s.
    pub time_s: f64,
    /// Formation id.
    pub formation: u32,
    /// Node it is taken at.
    pub node: String,
    /// The next nodes (two after a split, head first).
    pub next: Vec<String>,
    /// Vehicles in each part.
    pub sizes: Vec<u8>,
    /// Munitions fired.
    pub fired: u32,
    /// `"arrival"`, `"loss"` or `"override"`.
    pub reason: &'static str,
}

/// The truth the summary compares the mission's beliefs with: per vehicle index, its id and when
/// it was lost (the plant's).
#[derive(Clone, Debug, Default)]
pub struct Truth {
    /// Ids by index.
    pub ids: Vec<u32>,
    /// When each was lost, s.
    pub lost_at_s: Vec<Option<f64>>,
}

impl MissionSummary {
    /// The summary of mission `m` against `truth`.
    pub fn of(m: &MissionCore, truth: &Truth) -> MissionSummary {
        let id = |v: u32| truth.ids.get(v as usize).copied().unwrap_or(v);
        let lost_at = |v: u32| truth.lost_at_s.get(v as usize).copied().flatten();
        let lost: Vec<bool> = truth.lost_at_s.iter().map(Option::is_some).collect();
        let name = |n: usize| m.world.nodes[n].0.clone();
        let names = |r: &[usize]| r.iter().map(|&n| name(n)).collect::<Vec<_>>();
        let at_target = m.at_target(&lost);
        let formations = m
            .world
            .formations
            .iter()
            .enumerate()
            .map(|(f, mf)| {
                let tracks: Vec<_> = m.tracks.iter().filter(|t| t.formation == f).collect();
                MissionFormationSummary {
                    id: mf.id,
                    route: tracks.first().map(|t| names(&t.route)).unwrap_or_default(),
                    split_routes: tracks.iter().skip(1).map(|t| names(&t.route)).collect(),
                    survivors: mf.members.iter().filter(|v| at_target.contains(v)).count() as u32,
                    reached_target_at_s: tracks.first().and_then(|t| t.reached_target_s),
                    usable: usable(m, &mf.members, &lost_at, &id),
                }
            })
            .collect();
        let formation_of =
            |v: u32| m.world.formations.iter().find(|f| f.members.contains(&v)).map_or(0, |f| f.id);
        let known_losses = m
            .world
            .formations
            .iter()
            .flat_map(|f| f.members.iter().copied())
            .collect::<std::collections::BTreeSet<u32>>()
            .into_iter()
            .filter_map(|v| {
                let r = m.beliefs.report(v);
                let lost_s = lost_at(v);
                if lost_s.is_none() && !r.is_some_and(|r| r.taken == Taken::Lost) {
                    return None;
                }
                let replan_s = r.and_then(|r| r.replan_s);
                Some(KnownLossSummary {
                    vehicle: id(v),
                    formation: formation_of(v),
                    hit_at_s: m.hits.iter().find(|h| h.1 == v).map(|h| h.0),
                    lost_at_s: lost_s,
                    known_at_s: r.map(|r| r.known_s),
                    by: r.map(|r| r.by.name()),
                    monitor: r.map(|r| id(r.monitor)),
                    raised_at_s: r.map(|r| r.raised_s),
                    taken_as: r.map(|r| r.taken.name()),
                    replan_at_s: replan_s,
                    replan_delay_s: replan_s.zip(lost_s).map(|(a, b)| a - b),
                })
            })
            .collect();
        let known_faults = m
            .beliefs
            .reports
            .iter()
            .filter(|r| r.taken == Taken::Faulty)
            .map(|r| KnownFaultSummary {
                vehicle: id(r.vehicle),
                by: r.by.name(),
                monitor: id(r.monitor),
                raised_at_s: r.raised_s,
                known_at_s: r.known_s,
                action: match m.world.on_faulty {
                    OnFaulty::Keep => "kept",
                    OnFaulty::SendHome if m.sent_home.iter().any(|h| h.1 == r.vehicle) => "sent_home",
                    OnFaulty::SendHome | OnFaulty::CountAsLost => "counted_lost",
                },
                replan_at_s: r.replan_s,
            })
            .collect();
        MissionSummary {
            policy: m.world.policy.name(),
            info: m.world.info.name(),
            truth: m.world.game.configs[m.truth_at_start.0].iter().map(|c| c.name()).collect(),
            red_relocations: m.world.game.transition.as_ref().map(|_| m.truth_at_start.1),
            on_faulty: m.world.on_faulty.name(),
            munitions_delivered: m.delivered(&lost),
            munitions_fired: m.fired,
            vehicles_lost: m.hits.len() as u32,
            known_losses,
            known_faults,
            formations,
            engagements: m
                .engagements
                .iter()
                .map(|e| EngagementSummary {
                    time_s: e.time_s,
                    zone: e.zone,
                    formation: m.world.formations[e.formation].id,
                    hit: e.hit,
                })
                .collect(),
            decisions: m
                .decisions
                .iter()
                .map(|d| DecisionSummary {
                    time_s: d.time_s,
                    formation: d.formation,
                    node: name(d.node),
                    next: d.next.iter().map(|&n| name(n)).collect(),
                    sizes: d.sizes.clone(),
                    fired: d.fired,
                    reason: d.reason.name(),
                })
                .collect(),
            unflyable_legs: m.unflyable_legs,
        }
    }
}

/// The change points of a formation's believed-usable and not-lost vehicles (`members` by index).
fn usable(
    m: &MissionCore,
    members: &[u32],
    lost_at: &dyn Fn(u32) -> Option<f64>,
    id: &dyn Fn(u32) -> u32,
) -> Vec<UsableSummary> {
    let removed_at = |v: u32| m.beliefs.report(v).filter(|r| r.removed).map(|r| r.known_s);
    let mut times: Vec<f64> = std::iter::once(0.0)
        .chain(members.iter().filter_map(|&v| removed_at(v)))
        .chain(members.iter().filter_map(|&v| lost_at(v)))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut out: Vec<UsableSummary> = Vec::new();
    for t in times {
        let believed =
            members.iter().filter(|&&v| removed_at(v).is_none_or(|s| s > t)).map(|&v| id(v)).collect();
        let truth = members.iter().filter(|&&v| lost_at(v).is_none_or(|s| s > t)).map(|&v| id(v)).collect();
        if out.last().is_some_and(|u| u.believed == believed && u.truth == truth) {
            continue;
        }
        out.push(UsableSummary { at_s: t, believed, truth });
    }
    out
}
