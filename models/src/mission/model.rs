//! The mission model: the game of [`super::game`] played in the engine (lane DECISION).
//!
//! - Every group (a formation, or a sub-formation after a split) has a *track*: its healthy
//!   members in chain order, the node its current leg ends at, its route so far.
//! - `Epoch` (a group's reference reaches its node): the group reports on the zones in range
//!   (noisy information: the Bayesian filter), the policy picks the next edge (or a split, or a
//!   suppression shot) from the game state built from every track, and the leaders get a PH leg
//!   to the next node (`Route` to every member; a split's tail leader is `Detached` first).
//!   The decision is the game's move: suppression, red's answer (its configuration's DP) and
//!   the Binomial losses are drawn at once; the losses strike when the leg passes the zone
//!   (`Engage`): red's shots are spent at the epoch, blue learns of the engagement at the
//!   crossing and of the losses from the alarms.
//! - `Engage` / `ScriptedHit`: the combat world (this model's truth, which its decisions never
//!   read): the victims are drawn uniformly among the group's (formation's) members not hit yet
//!   and the plant gets `Hit` (a sudden loss of all buoyancy, paper §III). An engagement is seen
//!   by the engaged group when it crosses the zone (the filter and the shots blue knows of).
//! - `Alarm` (lane DETECT, from every monitor, the alarm latency after it was raised): the only
//!   way the decisions learn of a lost or faulty vehicle ([`super::belief`]). A suspect taken as
//!   lost, or faulty and not kept, leaves its group's members, which are what the game state
//!   counts; the policy is re-derived at once with the new N (logged as a decision with reason
//!   "loss": the group's next choice, applied on arrival where it is computed again with what
//!   was learnt). A faulty vehicle sent home is detached and flies a leg back to the base.
//!
//! Headings at the nodes: a leg ends at its node heading along the bisector of the leg's own
//! direction and the direction from the node to the group's target (the direction of the leg at
//! the target); the next leg starts with that heading, so the executed path is G1.

use engine::{Context, Model, ModelId, SimDuration, SimTime, Stream};

use super::bayes::{Belief, Filter};
use super::belief::{Beliefs, OnFaulty, Taken};
use super::game::{Action, Group, Info, Player, State};
pub use super::record::{Decision, DecisionReason, Engagement, Track};
use super::world::{Losses, MissionWorld};
use crate::event::{Alarm, Ev, RouteOrder};
use crate::ph::{C64, PhPath, PhReference, Pose, Tangents};
use crate::reference::Reference;

/// The mission's state and math.
#[derive(Debug)]
pub struct MissionCore {
    /// The validated mission.
    pub world: MissionWorld,
    player: Player,
    /// The true configuration now (it changes when red moves).
    pub truth: usize,
    /// The true configuration at t = 0, and how many times red has moved since.
    pub truth_at_start: (usize, u32),
    /// One track per group, in creation order.
    pub tracks: Vec<Track>,
    /// Shots left per zone, as red has them (the combat world).
    shots: Vec<u8>,
    /// Shots left per zone as blue knows them: suppression seen at once, engagements when the
    /// engaged group crosses the zone.
    known_shots: Vec<u8>,
    /// Per track: the zone engaging its current leg until it crosses it, and the filter's epoch.
    pending_engagements: std::collections::BTreeMap<usize, (usize, usize)>,
    filter: Filter,
    /// What the decisions know of the vehicles: the alarms they accepted.
    pub beliefs: Beliefs,
    /// Vehicles the combat world hit (truth: never read by a decision).
    hit: std::collections::BTreeSet<u32>,
    /// (time s, vehicle index) of every faulty vehicle sent home.
    pub sent_home: Vec<(f64, u32)>,
    reports: Stream,
    suppress: Stream,
    losses: Stream,
    victims: Stream,
    red: Stream,
    /// Munitions fired at zones.
    pub fired: u32,
    /// Every decision, in time order.
    pub decisions: Vec<Decision>,
    /// (time s, vehicle index) of every hit (truth).
    pub hits: Vec<(f64, u32)>,
    /// Every engagement, in the order the decisions drew them.
    pub engagements: Vec<Engagement>,
    /// Legs for which no flyable PH path existed at κ_max (flown with k = 1.25 instead).
    pub unflyable_legs: u32,
    /// Actions imposed on a track's next epoch instead of the policy's (what-if studies and
    /// tests; logged with [`DecisionReason::Override`]).
    pub overrides: std::collections::BTreeMap<usize, Action>,
    /// The current leg of each track.
    legs: std::collections::BTreeMap<usize, Reference>,
    kappa_max: f64,
}

/// How far apart the parts of a split formation hold at its target, m: three times case A's
/// ρ* = 4 m, so that a part's echelon (two followers at 4 m) fits between. Without it two parts
/// that reach the target by different edges hold on the same point at the same altitude, and
/// collide (measured on case_a_moving.ron: vehicles 1 and 3 at 186.8 s in 3 of 200 runs).
const SPLIT_HOLD_SPACING_M: f64 = 12.0;

impl MissionCore {
    /// The mission at t = 0, each formation a group at the base, its leg ending at the
    /// leader's start pose.
    pub fn new(world: MissionWorld, seed: u64, starts: &[Pose], lateral_accel_mps2: f64) -> MissionCore {
        let player = Player::new(world.game.clone());
        let truth = world.truth.unwrap_or_else(|| {
            Stream::new(seed, "mission/truth").below(world.game.configs.len() as u64) as usize
        });
        let n = world.game.configs.len();
        let belief = match world.info {
            Info::Perfect => Belief::point_mass(n, truth),
            Info::Noisy => Belief::uniform(n),
        };
        let base = world.game.def.base;
        let tracks = world
            .formations
            .iter()
            .enumerate()
            .map(|(f, mf)| Track {
                formation: f,
                members: mf.members.clone(),
                node: base,
                route: vec![base],
                end: starts[f],
                reached_target_s: None,
            })
            .collect();
        let kappa_max = lateral_accel_mps2 / (world.speed_mps * world.speed_mps);
        MissionCore {
            shots: vec![world.game.def.shots_per_unit; world.game.def.zones.len()],
            known_shots: vec![world.game.def.shots_per_unit; world.game.def.zones.len()],
            pending_engagements: std::collections::BTreeMap::new(),
            beliefs: Beliefs::default(),
            hit: std::collections::BTreeSet::new(),
            sent_home: Vec::new(),
            player,
            truth,
            truth_at_start: (truth, 0),
            tracks,
            filter: Filter::new(belief),
            reports: Stream::new(seed, "mission/reports"),
            suppress: Stream::new(seed, "mission/suppress"),
            losses: Stream::new(seed, "mission/losses"),
            victims: Stream::new(seed, "mission/victims"),
            red: Stream::new(seed, "mission/red"),
            fired: 0,
            decisions: Vec::new(),
            hits: Vec::new(),
            engagements: Vec::new(),
            unflyable_legs: 0,
            overrides: std::collections::BTreeMap::new(),
            legs: std::collections::BTreeMap::new(),
            kappa_max,
            world,
        }
    }

    /// The game state seen by group `t` deciding: every group with members (those the mission
    /// believes usable), those before it having moved this round, and the shots blue knows of.
    /// Returns the state and `t`'s position in it.
    fn state_for(&self, t: usize, node: usize) -> (State, usize) {
        let mut groups = Vec::new();
        let mut at = 0;
        for (i, tr) in self.tracks.iter().enumerate() {
            if tr.members.is_empty() {
                continue;
            }
            if i == t {
                at = groups.len();
            }
            groups.push(Group {
                formation: tr.formation as u8,
                node: if i == t { node as u8 } else { tr.node as u8 },
                n: tr.members.len() as u8,
                moved: i < t,
            });
        }
        (State { groups, shots: self.known_shots.clone() }, at)
    }

    fn heading_at(&self, from: [f64; 2], node: usize, target: usize) -> f64 {
        let p = self.world.nodes[node].1;
        let leg = libm::atan2(p[1] - from[1], p[0] - from[0]);
        if node == target {
            return leg;
        }
        let t = self.world.nodes[target].1;
        let on = libm::atan2(t[1] - p[1], t[0] - p[0]);
        let (x, y) = (libm::cos(leg) + libm::cos(on), libm::sin(leg) + libm::sin(on));
        if libm::hypot(x, y) < 1e-9 { leg } else { libm::atan2(y, x) }
    }

    /// The PH leg from `start` to `node`, moving from `now_s` (None: the two poses coincide),
    /// ending `short_m` before the node along its last heading.
    fn leg(
        &mut self,
        start: Pose,
        node: usize,
        target: usize,
        now_s: f64,
        short_m: f64,
    ) -> Option<PhReference> {
        let p = self.world.nodes[node].1;
        let heading_rad = self.heading_at([start.pos.re, start.pos.im], node, target);
        let back = C64::new(short_m * libm::cos(heading_rad), short_m * libm::sin(heading_rad));
        let end = Pose { pos: C64::new(p[0], p[1]) - back, heading_rad };
        let tuned = Tangents::Tuned { kappa_max_per_m: self.kappa_max };
        let (path, tangents) = match PhPath::through(&[start, end], false, tuned) {
            Ok(p) => (p, tuned),
            Err(_) => {
                self.unflyable_legs += 1;
                let fixed = Tangents::Fixed(1.25);
                (PhPath::through(&[start, end], false, fixed).ok()?, fixed)
            }
        };
        Some(PhReference {
            path,
            speed_mps: self.world.speed_mps,
            start_s: now_s,
            tangents,
            kappa_max_per_m: self.kappa_max,
        })
    }

    /// The policy's action for track `t` at `node`, with the belief so far.
    fn choose(&mut self, t: usize, node: usize) -> Option<Action> {
        let (x, _) = self.state_for(t, node);
        self.player.choose(self.world.policy, &x, self.filter.belief(), self.truth)
    }

    fn record(&mut self, t: usize, node: usize, a: &Action, now_s: f64, reason: DecisionReason) {
        let edges = &self.world.game.def.edges;
        let moves = [Some(a.head), a.tail];
        self.decisions.push(Decision {
            time_s: now_s,
            formation: self.world.formations[self.tracks[t].formation].id,
            node,
            next: moves.iter().flatten().map(|m| edges[m.edge].1).collect(),
            sizes: moves.iter().flatten().map(|m| m.n).collect(),
            fired: a.fired(),
            reason,
        });
    }
}

/// What an epoch asks the engine to do.
#[derive(Debug, Default)]
pub struct EpochEffects {
    /// (vehicle, order) to send to onboards.
    pub routes: Vec<RouteOrder>,
    /// Vehicles that start leading a split-off tail.
    pub detached: Vec<u32>,
    /// (delay from now, track, lost) of the engagements.
    pub engagements: Vec<(SimDuration, u32, u8)>,
    /// (delay from now, track) of the next epochs.
    pub epochs: Vec<(SimDuration, u32)>,
}

impl MissionCore {
    /// Group `t`'s leg ends now: decide and launch the next legs.
    pub fn epoch(&mut self, t: usize, now_s: f64) -> EpochEffects {
        let mut fx = EpochEffects::default();
        let track = self.tracks[t].clone();
        if track.members.is_empty() || track.reached_target_s.is_some() {
            return fx;
        }
        let target = self.world.formations[track.formation].target;
        if track.node == target && track.route.len() > 1 {
            self.tracks[t].reached_target_s = Some(now_s);
            // The rendezvous hold: every member keeps the leg it ended and its heading.
            if let Some(Reference::Ph(leg)) = &self.legs.get(&t) {
                for &v in &track.members {
                    fx.routes.push(RouteOrder {
                        vehicle: v,
                        reference: Reference::Ph(leg.clone()),
                        lead: false,
                        hold: true,
                    });
                }
            }
            return fx;
        }
        if self.world.info == Info::Noisy {
            for z in self.world.game.def.reported[track.node].clone() {
                let p = self.world.game.def.report_unit[self.world.game.configs[self.truth][z] as usize];
                let r = usize::from(!self.reports.bernoulli(p));
                let _ = self.filter.update(self.player.report_likelihood(z), r);
            }
        }
        let (a, reason) = match self.overrides.remove(&t) {
            Some(a) => (a, DecisionReason::Override),
            None => {
                let Some(a) = self.choose(t, track.node) else { return fx };
                (a, DecisionReason::Arrival)
            }
        };
        self.record(t, track.node, &a, now_s, reason);
        // The game's move, drawn now: suppression, red's answer (with the shots red has), losses.
        // The move is the one ordered: a vehicle lost without the mission knowing still counts
        // in it (for red's answer and the Binomial draw), but cannot be hit twice.
        let (mut x, _) = self.state_for(t, track.node);
        x.shots = self.shots.clone();
        let markov = self.world.losses == Losses::Markov;
        let r =
            self.player.resolve(&x, &a, markov.then_some(self.truth), &mut self.suppress, &mut self.losses);
        self.shots = r.shots.clone();
        for z in r.engaged_zones() {
            self.shots[z] = self.shots[z].saturating_sub(1);
        }
        let (epoch, info) = (self.filter.epoch(), self.world.info); // red moves once the move is drawn
        let moved = self.player.move_red_filtered(&mut self.truth, &mut self.filter, info, &mut self.red);
        self.truth_at_start.1 += u32::from(moved);
        // Blue sees at once whether a zone it fired at was cleared.
        for m in [Some(a.head), a.tail].into_iter().flatten().filter(|m| m.fire) {
            if let Some(z) = self.world.game.zone_of(m.edge)
                && r.shots[z] == 0
            {
                self.known_shots[z] = 0;
            }
        }
        self.fired += a.fired();
        // Split the members: the head keeps the first ones (and the leader).
        let mut parts = vec![(t, a.head)];
        if let Some(tail) = a.tail {
            let keep = track.members.len() - usize::from(tail.n);
            let tail_members = self.tracks[t].members.split_off(keep);
            fx.detached.push(tail_members[0]);
            self.tracks.push(Track { members: tail_members, ..track.clone() });
            parts.push((self.tracks.len() - 1, tail));
        }
        for (k, (ti, m)) in parts.into_iter().enumerate() {
            let next = self.world.game.def.edges[m.edge].1;
            let start = self.tracks[ti].end;
            // The parts of a split formation hold apart at its target: the k-th part of the
            // formation ends its last leg k · SPLIT_HOLD_SPACING_M short of it.
            let part =
                self.tracks[..ti].iter().filter(|tr| tr.formation == self.tracks[ti].formation).count();
            let short_m = if next == target { part as f64 * SPLIT_HOLD_SPACING_M } else { 0.0 };
            let Some(leg) = self.leg(start, next, target, now_s.max(self.world.start_s), short_m) else {
                continue;
            };
            let depart_s = now_s.max(self.world.start_s);
            let arrive_in = depart_s - now_s + leg.path.length() / self.world.speed_mps;
            if let Ok(d) = SimDuration::from_secs_f64(arrive_in) {
                fx.epochs.push((d, ti as u32));
            }
            if r.engaged[k]
                && let Some(z) = r.threats[k]
            {
                let c = self.world.zones[z].0;
                let s = closest_arc(&leg.path, C64::new(c[0], c[1]));
                let at = depart_s - now_s + s / self.world.speed_mps;
                self.engagements.push(Engagement {
                    time_s: now_s + at,
                    zone: z,
                    formation: track.formation,
                    hit: r.lost[k],
                });
                if let Ok(d) = SimDuration::from_secs_f64(at) {
                    self.pending_engagements.insert(ti, (z, epoch));
                    fx.engagements.push((d, ti as u32, r.lost[k]));
                }
            }
            let end = leg.path.length();
            let tr = &mut self.tracks[ti];
            tr.node = next;
            tr.route.push(next);
            tr.end = Pose { pos: leg.path.position_at(end), heading_rad: leg.path.tangent_at(end).arg() };
            for (j, &v) in tr.members.iter().enumerate() {
                fx.routes.push(RouteOrder {
                    vehicle: v,
                    reference: Reference::Ph(leg.clone()),
                    lead: k == 1 && j == 0,
                    hold: false,
                });
            }
            self.legs.insert(ti, Reference::Ph(leg));
        }
        fx
    }

    /// Group `t` crosses the zone whose unit engages it, and `lost` of its vehicles are hit now:
    /// the victims (indices), drawn uniformly among its members not hit yet. The group sees the
    /// engagement (the filter, the shots blue knows of), not whom it hit.
    pub fn engage(&mut self, t: usize, lost: u8, now_s: f64) -> Vec<u32> {
        if let Some((z, epoch)) = self.pending_engagements.remove(&t) {
            self.known_shots[z] = self.known_shots[z].saturating_sub(1);
            if self.world.info == Info::Noisy {
                let _ = self.player.engaged_seen(&mut self.filter, z, epoch);
            }
        }
        let mut left: Vec<u32> =
            self.tracks[t].members.iter().copied().filter(|v| !self.hit.contains(v)).collect();
        let mut out = Vec::new();
        for _ in 0..lost {
            if left.is_empty() {
                break;
            }
            let k = self.victims.below(left.len() as u64) as usize;
            out.push(left.remove(k));
        }
        self.struck(&out, now_s);
        out
    }

    /// Scripted hit on formation `f`: one victim drawn uniformly among its members not hit yet.
    pub fn scripted_hit(&mut self, f: usize, now_s: f64) -> Option<u32> {
        let alive: Vec<u32> = self
            .tracks
            .iter()
            .filter(|t| t.formation == f)
            .flat_map(|t| t.members.iter().copied())
            .filter(|v| !self.hit.contains(v))
            .collect();
        if alive.is_empty() {
            return None;
        }
        let v = alive[self.victims.below(alive.len() as u64) as usize];
        self.struck(&[v], now_s);
        Some(v)
    }

    fn struck(&mut self, victims: &[u32], now_s: f64) {
        for &v in victims {
            self.hit.insert(v);
            self.hits.push((now_s, v));
        }
    }

    /// Munitions delivered: m_p per member of the groups at their targets that is not lost
    /// (`lost`, by vehicle index: the plant's truth, for the summary), minus the munitions fired.
    pub fn delivered(&self, lost: &[bool]) -> f64 {
        let at_target = self.at_target(lost);
        f64::from(self.world.game.def.munitions_per_vehicle) * at_target.len() as f64 - f64::from(self.fired)
    }

    /// The members of the groups at their targets that are not lost (`lost` by vehicle index).
    pub fn at_target(&self, lost: &[bool]) -> Vec<u32> {
        self.tracks
            .iter()
            .filter(|t| t.reached_target_s.is_some())
            .flat_map(|t| t.members.iter().copied())
            .filter(|&v| !lost.get(v as usize).copied().unwrap_or(false))
            .collect()
    }
}

impl MissionCore {
    /// An alarm reaches the mission at `now_s` ([`super::belief`]): a suspect taken as lost, or as
    /// faulty and not kept, leaves its group (sent home under [`OnFaulty::SendHome`]), and the
    /// group re-derives its next choice with the new N. The effects have routes and detachments
    /// only.
    pub fn alarm(&mut self, a: &Alarm, now_s: f64) -> EpochEffects {
        let mut fx = EpochEffects::default();
        let Some(r) = self.beliefs.accept(a, now_s, self.world.on_faulty) else { return fx };
        let Some(t) = self.tracks.iter().position(|tr| tr.members.contains(&r.vehicle)) else { return fx };
        if !r.removed {
            return fx;
        }
        self.tracks[t].members.retain(|&v| v != r.vehicle);
        if r.taken == Taken::Faulty
            && self.world.on_faulty == OnFaulty::SendHome
            && let Some(home) = self.home_leg(t, now_s)
        {
            fx.detached.push(r.vehicle);
            fx.routes.push(RouteOrder {
                vehicle: r.vehicle,
                reference: Reference::Ph(home),
                lead: true,
                hold: false,
            });
            self.sent_home.push((now_s, r.vehicle));
        }
        let tr = &self.tracks[t];
        let target = self.world.formations[tr.formation].target;
        if tr.members.is_empty() || tr.reached_target_s.is_some() || tr.node == target {
            return fx;
        }
        let node = tr.node;
        if let Some(a) = self.choose(t, node) {
            self.record(t, node, &a, now_s, DecisionReason::Loss);
            self.beliefs.replanned(now_s);
        }
        fx
    }

    /// A leg from where group `t`'s reference is at `now_s` back to the base (None before its
    /// first leg, or if no leg can be made).
    fn home_leg(&mut self, t: usize, now_s: f64) -> Option<PhReference> {
        let Some(Reference::Ph(leg)) = self.legs.get(&t) else { return None };
        let s = ((now_s - leg.start_s) * leg.speed_mps).clamp(0.0, leg.path.length());
        let start = Pose { pos: leg.path.position_at(s), heading_rad: leg.path.tangent_at(s).arg() };
        let base = self.world.game.def.base;
        self.leg(start, base, base, now_s, 0.0)
    }
}

/// Arc length of the point of `path` closest to `c` (sampled every 0.25 m).
fn closest_arc(path: &PhPath, c: C64) -> f64 {
    let len = path.length();
    let steps = (len / 0.25).ceil().max(1.0) as usize;
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..=steps {
        let s = len * i as f64 / steps as f64;
        let d = (path.position_at(s) - c).abs();
        if d < best.0 {
            best = (d, s);
        }
    }
    best.1
}

/// The mission as an event-handling model.
#[derive(Debug)]
pub struct MissionModel {
    /// The mission's math.
    pub core: MissionCore,
    plant: ModelId,
    onboards: Vec<ModelId>,
}

impl MissionModel {
    /// A mission that sends hits to `plant` and routes to `onboards` (by vehicle index).
    pub fn new(core: MissionCore, plant: ModelId, onboards: Vec<ModelId>) -> MissionModel {
        MissionModel { core, plant, onboards }
    }

    /// Sends the detachments (to every onboard and the plant) and the routes of `fx`.
    fn orders(&self, fx: &EpochEffects, cx: &mut Context<'_, Ev>) {
        for &v in &fx.detached {
            for &o in &self.onboards {
                cx.send(o, Ev::Detached { vehicle: v });
            }
            cx.send(self.plant, Ev::Detached { vehicle: v });
        }
        for r in &fx.routes {
            cx.send(self.onboards[r.vehicle as usize], Ev::Route(Box::new(r.clone())));
        }
    }
}

impl Model<Ev> for MissionModel {
    fn init(&mut self, cx: &mut Context<'_, Ev>) {
        let me = cx.me();
        for t in 0..self.core.tracks.len() {
            cx.send(me, Ev::Epoch { group: t as u32 });
        }
        if let Losses::Scripted(hits) = &self.core.world.losses {
            for (k, (at, _)) in hits.iter().enumerate() {
                let _ = cx.schedule_at(SimTime::ZERO + *at, me, Ev::ScriptedHit { hit: k as u32 });
            }
        }
    }

    fn handle(&mut self, event: Ev, cx: &mut Context<'_, Ev>) {
        let me = cx.me();
        let now_s = cx.now().as_secs_f64();
        match event {
            Ev::Alarm(a) => {
                let fx = self.core.alarm(&a, now_s);
                self.orders(&fx, cx);
            }
            Ev::Epoch { group } => {
                let fx = self.core.epoch(group as usize, now_s);
                self.orders(&fx, cx);
                for (d, t, lost) in fx.engagements {
                    cx.schedule_in(d, me, Ev::Engage { group: t, lost });
                }
                for (d, t) in fx.epochs {
                    cx.schedule_in(d, me, Ev::Epoch { group: t });
                }
            }
            Ev::Engage { group, lost } => {
                for v in self.core.engage(group as usize, lost, now_s) {
                    cx.send(self.plant, Ev::Hit { vehicle: v });
                }
            }
            Ev::ScriptedHit { hit } => {
                let f = match &self.core.world.losses {
                    Losses::Scripted(h) => h.get(hit as usize).map(|(_, f)| *f),
                    Losses::Markov => None,
                };
                if let Some(v) = f.and_then(|f| self.core.scripted_hit(f, now_s)) {
                    cx.send(self.plant, Ev::Hit { vehicle: v });
                }
            }
            Ev::Phold
            | Ev::Step
            | Ev::RunAborted(_)
            | Ev::Collision(_)
            | Ev::Sample
            | Ev::Measured(_)
            | Ev::ControlTick
            | Ev::DetectTick
            | Ev::Reattached(_)
            | Ev::Command { .. }
            | Ev::Send(_)
            | Ev::Deliver(_)
            | Ev::FaultOnset { .. }
            | Ev::ThreatAppears { .. }
            | Ev::Replanned { .. }
            | Ev::Hit { .. }
            | Ev::Route(_)
            | Ev::Detached { .. } => panic!("mission: unexpected event {event:?}"),
        }
    }
}
