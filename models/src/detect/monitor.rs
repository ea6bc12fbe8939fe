//! What one onboard computer runs for detection: DAFD and DNFD on the vehicle it follows, the
//! proximity check for losses, its view of the formation graph, and reconfiguration.
//!
//! Each vehicle keeps its own [`FormationView`], built from the scenario's graph and changed
//! only by alarms, which every vehicle receives and applies in the same way, so all views agree.
//! In the view a monitor i follows j (its first edge), and k is j's leader, or node 0 (the
//! reference, sent by j) when j leads.

use std::collections::BTreeMap;

use super::change::HeadingSequence;
use super::dafd::{Dafd, DafdParams};
use super::dnfd::{Confirmation, Decision, DecisionLog, decision_function};
use super::runtime::DetectionRuntime;
use super::view::{FormationView, Reattach, slot_offsets};
use crate::event::{Alarm, Detector, Measurement, Packet};
use crate::geom::{Vec2, length};
use crate::reference::Reference;

/// Statistics of one monitor on one suspect (for campaigns).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairStats {
    /// DAFD samples evaluated (gates open).
    pub dafd_samples: u64,
    /// Largest J_r seen while evaluating, m.
    pub dafd_max_m: f64,
    /// DNFD evaluations of F (gates open).
    pub dnfd_evaluations: u64,
    /// Episodes of F = 1 (rising edges).
    pub dnfd_f1_episodes: u64,
}

/// Disjoint-window false-alarm statistics of one vehicle's own change test.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindowStats {
    /// Disjoint windows evaluated.
    pub windows: u64,
    /// Of those, "changed" under the scenario's threshold (subsampled own sequence).
    pub changed: u64,
    /// Windows evaluated by the paper's test (full rate, binomial n_s, ν floor 0.5°).
    pub paper_windows: u64,
    /// Of those, "changed".
    pub paper_changed: u64,
}

/// The newest values of one vehicle's detectors, for traces and plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Telemetry {
    /// DAFD's J_r at the last sample it evaluated, m.
    pub dafd_residual_m: Option<f64>,
    /// DNFD's own change test at its last evaluation.
    pub own_test: Option<super::change::ChangeEval>,
    /// The change test on k's sequence at its last packet.
    pub k_test: Option<super::change::ChangeEval>,
    /// F of eq. (15) at the last evaluation.
    pub f: bool,
}

/// The detection state of one vehicle.
#[derive(Clone, Debug)]
pub struct Detectors {
    me: u32,
    rt: std::sync::Arc<DetectionRuntime>,
    /// This vehicle's view of the formation.
    pub view: FormationView,
    dafd: Option<(u32, Dafd)>,
    dafd_over: u32,
    /// DAFD on a follower of this vehicle that nobody follows (a tail), whom no other DAFD sees.
    tail_dafd: Option<(u32, Dafd)>,
    tail_dafd_over: u32,
    own_seq: HeadingSequence,
    /// (j, time, j's slot error) over the last 5 s ([`Self::leaving`]).
    slot_history: std::collections::VecDeque<(u32, u64, f64)>,
    /// j is leaving its slot (updated at the subsampling instants) / out of range and accused.
    j_leaving: bool,
    j_accused_in_range: bool,
    paper_seq: HeadingSequence,
    k_seq: HeadingSequence,
    k_log: DecisionLog,
    k_source: Option<(u32, bool)>,
    confirm: Confirmation,
    last_f: bool,
    hold_until_ns: u64,
    missing: u32,
    samples: u64,
    attitude_ok_run: u32,
    next_window_ns: u64,
    /// Alarms this vehicle raised.
    pub raised: Vec<Alarm>,
    /// Per suspect (vehicle index) statistics.
    pub pairs: BTreeMap<u32, PairStats>,
    /// Own change-test windows.
    pub windows: WindowStats,
    /// Each vehicle's offset behind the formation's reference point, summed along the initial
    /// graph in the frame of the reference's heading (x: behind, y: to the right), m. It does
    /// not change on reconfiguration: re-attachment keeps every slot where it was.
    slot_offsets: Vec<Vec2>,
    /// Consecutive samples each follower of this vehicle has been missing or far out of its slot.
    follower_missing: BTreeMap<u32, u32>,
    /// The newest detector values.
    pub telemetry: Telemetry,
}

/// DAFD's gate: samples of the monitor's own attitude inside its envelope needed, one T_w.
fn dafd_window(dspec: &DafdParams, settings: &super::config::DafdSettings) -> u32 {
    libm::round(settings.window_s / dspec.period_s) as u32
}

/// One DAFD sample on `target` seen at `rel_m` by a monitor moving at `velocity_mps`: the
/// observer (restarted when the target changes), J_r while `open`, and whether it stayed above
/// the threshold for `confirm_s`. Returns (J_r if open, alarm).
fn dafd_step(
    (state, over): (&mut Option<(u32, Dafd)>, &mut u32),
    target: u32,
    (rel_m, velocity_mps): (Vec2, Vec2),
    open: bool,
    (dspec, settings): (&DafdParams, &super::config::DafdSettings),
    pairs: &mut BTreeMap<u32, PairStats>,
) -> (Option<f64>, bool) {
    if state.as_ref().is_none_or(|(t, _)| *t != target) {
        *state = Some((target, Dafd::new(*dspec)));
        *over = 0;
    }
    let Some((_, d)) = state.as_mut() else { return (None, false) };
    let jr = d.update(rel_m, velocity_mps);
    let (Some(jr), true) = (jr, open) else {
        *over = 0;
        return (None, false);
    };
    let st = pairs.entry(target).or_default();
    st.dafd_samples += 1;
    st.dafd_max_m = st.dafd_max_m.max(jr);
    *over = if settings.threshold_m.is_some_and(|th| jr > th) { *over + 1 } else { 0 };
    let needed = libm::ceil(settings.confirm_s / dspec.period_s - 1e-9).max(1.0) as u32;
    (Some(jr), *over >= needed)
}

impl Detectors {
    /// The detectors of vehicle `me` with the scenario's view of the graph.
    pub fn new(me: u32, rt: std::sync::Arc<DetectionRuntime>, view: FormationView) -> Detectors {
        let window = rt.own_test.window_ns;
        Detectors {
            me,
            rt,
            dafd: None,
            dafd_over: 0,
            tail_dafd: None,
            tail_dafd_over: 0,
            own_seq: HeadingSequence::new(),
            slot_history: std::collections::VecDeque::new(),
            j_leaving: false,
            j_accused_in_range: false,
            paper_seq: HeadingSequence::new(),
            k_seq: HeadingSequence::new(),
            k_log: DecisionLog::default(),
            k_source: None,
            confirm: Confirmation::default(),
            last_f: false,
            hold_until_ns: 0,
            missing: 0,
            samples: 0,
            attitude_ok_run: 0,
            next_window_ns: window,
            raised: Vec::new(),
            pairs: BTreeMap::new(),
            windows: WindowStats::default(),
            slot_offsets: slot_offsets(&view),
            follower_missing: BTreeMap::new(),
            telemetry: Telemetry::default(),
            view,
        }
    }

    /// Where vehicle `v`'s slot is at `now_ns` on the formation's plan: the plan's point
    /// `x_v / V` earlier (a string follows its leader's track), moved `y_v` to the side, with
    /// `(x_v, y_v)` its offset behind the reference point and V the cruise speed.
    fn slot_m(&self, v: u32, now_ns: u64, plan: &Reference) -> Vec2 {
        let (r, psi) = self.slot_plan(v, now_ns, plan);
        r.pos_m - self.slot_offsets[v as usize][1] * Vec2::new(-libm::sin(psi), libm::cos(psi))
    }

    /// The plan's sample and heading at vehicle `v`'s slot at `now_ns` (`x_v / V` earlier).
    fn slot_plan(&self, v: u32, now_ns: u64, plan: &Reference) -> (crate::reference::RefSample, f64) {
        let d = self.slot_offsets[v as usize];
        let speed = self.rt.cruise_mps.get(v as usize).copied().unwrap_or(1.0).max(0.1);
        let t = now_ns as f64 * 1e-9 - d[0] / speed;
        (plan.sample(t), plan.course_at(t))
    }

    /// A heading made relative to the plan at `t_ns`, `behind_m` along the track behind the
    /// reference point, when the settings say so (`dnfd.plan_relative`): a planned turn is then
    /// not a change.
    fn relative_heading(&self, behind_m: f64, t_ns: u64, psi_rad: f64, plan: Option<&Reference>) -> f64 {
        let relative = self.rt.spec.dnfd.as_ref().is_some_and(|d| d.plan_relative);
        match plan {
            Some(plan) if relative => {
                let speed = self.rt.cruise_mps.get(self.me as usize).copied().unwrap_or(1.0).max(0.1);
                super::change::wrap(psi_rad - plan.course_at(t_ns as f64 * 1e-9 - behind_m / speed))
            }
            Some(_) | None => psi_rad,
        }
    }

    fn t_dc_ns(&self) -> u64 {
        let n = self.rt.spec.dnfd.clone().unwrap_or_default();
        if let Some(t) = n.t_dc_s {
            return (t * 1e9) as u64;
        }
        let Some(j) = self.view.j(self.me) else { return 0 };
        let jk = self.view.j(j.vehicle).map_or(j.range_m, |k| k.range_m);
        let v = self.rt.cruise_mps.get(self.me as usize).copied().unwrap_or(1.0).max(0.1);
        ((2.0 * (j.range_m + jk) / v + n.t_dc_margin_s) * 1e9) as u64
    }

    /// A packet arrived: feeds k's sequence and test when it comes from k. `plan` is the
    /// formation's reference as this vehicle knows it.
    pub fn packet(&mut self, p: &Packet, plan: Option<&Reference>) {
        let Some((k, node0)) = self.view.k(self.me) else { return };
        if p.from != k || self.view.excluded[k as usize] {
            return;
        }
        let psi = if node0 {
            match p.payload.reference {
                Some((_, v)) => self.relative_heading(0.0, p.sent_ns, libm::atan2(v[1], v[0]), plan),
                None => return,
            }
        } else {
            let behind = self.slot_offsets[k as usize][0];
            self.relative_heading(behind, p.sent_ns, p.payload.course_rad, plan)
        };
        let spec = &self.rt.k_test;
        self.k_seq.push(p.sent_ns, psi, spec.window_ns);
        let eval = self.k_seq.evaluate(p.sent_ns, spec);
        self.telemetry.k_test = eval;
        if let Some(e) = eval {
            self.k_log
                .push(Decision { t_ns: p.sent_ns, changed: e.changed }, self.t_dc_ns() + spec.window_ns);
        }
    }

    /// One sample at `now_ns`: the measurement, this vehicle's own course, speed and velocity
    /// estimates, its measured tilt (largest of |γ|, |φ|) and the formation's plan as it knows
    /// it. Returns the alarms it raises.
    #[allow(clippy::too_many_arguments)] // the inputs of one DETECT step
    pub fn sample(
        &mut self,
        now_ns: u64,
        m: &Measurement,
        course_rad: f64,
        speed_mps: f64,
        velocity_mps: Vec2,
        tilt_rad: f64,
        plan: Option<&Reference>,
    ) -> Vec<Alarm> {
        let rt = std::sync::Arc::clone(&self.rt);
        let spec = &rt.spec;
        self.samples += 1;
        self.telemetry.dafd_residual_m = None;
        let mut alarms = Vec::new();
        let started = now_ns as f64 * 1e-9 >= spec.start_s;
        let held = now_ns < self.hold_until_ns;
        // Own sequences.
        let stride = u64::from(spec.dnfd.as_ref().map_or(1, |d| d.stride_samples.max(1)));
        let moving = spec.dnfd.as_ref().is_some_and(|d| speed_mps >= d.speed_min_mps);
        self.paper_seq.push(now_ns, course_rad, rt.paper_test.window_ns);
        let subsample = self.samples.is_multiple_of(stride);
        if subsample {
            let behind = self.slot_offsets[self.me as usize][0];
            let psi = self.relative_heading(behind, now_ns, course_rad, plan);
            self.own_seq.push(now_ns, psi, rt.own_test.window_ns);
        }
        // Disjoint-window statistics of the own test.
        if now_ns >= self.next_window_ns {
            self.next_window_ns = now_ns + rt.own_test.window_ns;
            if started && moving && !held {
                if let Some(e) = self.own_seq.evaluate(now_ns, &rt.own_test) {
                    self.windows.windows += 1;
                    self.windows.changed += u64::from(e.changed);
                }
                if let Some(e) = self.paper_seq.evaluate(now_ns, &rt.paper_test) {
                    self.windows.paper_windows += 1;
                    self.windows.paper_changed += u64::from(e.changed);
                }
            }
        }
        // The self-gate: a monitor outside its own attitude envelope in the last T_w accuses
        // nobody of anything but a loss (its own estimates are wrong, and it may be the faulty one).
        let (gate_deg, gate_s) = spec.dafd.map_or((20.0, 1.0), |d| (d.attitude_gate_deg, d.window_s));
        self.attitude_ok_run = if tilt_rad <= gate_deg.to_radians() { self.attitude_ok_run + 1 } else { 0 };
        let self_ok = u64::from(self.attitude_ok_run) * rt.period_ns > (gate_s * 1e9) as u64;
        if self.view.excluded[self.me as usize] {
            self.telemetry = Telemetry::default();
            return alarms;
        }
        // Proximity on a tail follower: missing, or far out of its slot while this vehicle keeps
        // its own, it is lost (nobody else watches a tail).
        if let Some(f) = self.watch_followers(now_ns, m, (started, held), self_ok, plan) {
            alarms.push(self.raise(Detector::Proximity, f, now_ns));
            return alarms;
        }
        // DAFD on a tail follower: the observer needs only the target's relative position and
        // this vehicle's velocity, whichever of the two follows the other.
        let tail = self.tail_follower();
        if let (Some(dspec), Some(settings), Some((f, r))) = (
            rt.dafd,
            spec.dafd,
            tail.and_then(|f| m.neighbours.iter().find(|n| n.vehicle == f).map(|n| (f, n.rel_m))),
        ) {
            let open = started && !held && self.attitude_ok_run > dafd_window(&dspec, &settings);
            let (_, alarm) = dafd_step(
                (&mut self.tail_dafd, &mut self.tail_dafd_over),
                f,
                (r, velocity_mps),
                open,
                (&dspec, &settings),
                &mut self.pairs,
            );
            if alarm && !self.raised.iter().any(|a| a.suspect == f) {
                alarms.push(self.raise(Detector::Dafd, f, now_ns));
                return alarms;
            }
        }
        let Some(j) = self.view.j(self.me) else { return alarms };
        if self.view.excluded[j.vehicle as usize] {
            self.telemetry = Telemetry::default();
            return alarms;
        }
        // This monitor's alarm on j is on its way (the broadcast takes a network period): raising
        // it again every sample until it comes back would add nothing but duplicates.
        if self.raised.iter().any(|a| a.suspect == j.vehicle) {
            return alarms;
        }
        let rel = m.neighbours.iter().find(|n| n.vehicle == j.vehicle).map(|n| n.rel_m);
        // Proximity: the followed vehicle is missing, or much farther than its slot while this
        // vehicle keeps its own.
        let prox = spec.proximity;
        let far_m = prox.range_factor * j.range_m;
        let out_of_range = rel.is_some_and(|r| length(r) > far_m);
        // The slot errors cost plan samples: every sample only when j is out of range, else at
        // the subsampling instants, where the leaving state is updated and then held.
        if out_of_range || subsample {
            let errors = self.slot_errors(j.vehicle, m, now_ns, plan);
            let accused = errors.is_some_and(|e| self.accuses(e));
            if subsample {
                // Definition 1 on the slot: j left it while k's heading did not change (a j that
                // cannot keep up with a k that leaves is not the one who left).
                let leaving = self.leaving(j.vehicle, errors, now_ns, far_m);
                self.j_leaving = accused
                    && leaving
                    && self.k_log.constant_over(now_ns, self.t_dc_ns(), 10 * rt.tn_ns) == Some(false);
            }
            self.j_accused_in_range = out_of_range && accused;
        } else {
            self.j_accused_in_range = false;
        }
        let far = self_ok && rel.is_some() && (self.j_accused_in_range || self.j_leaving);
        self.missing = if rel.is_none() || (far && !held) { self.missing + 1 } else { 0 };
        if started && self.missing >= prox.missing_samples {
            alarms.push(self.raise(Detector::Proximity, j.vehicle, now_ns));
            return alarms;
        }
        // DAFD on j.
        if let (Some(dspec), Some(settings), Some(r)) = (rt.dafd, spec.dafd, rel) {
            let open = started && !held && self.attitude_ok_run > dafd_window(&dspec, &settings);
            let (jr, alarm) = dafd_step(
                (&mut self.dafd, &mut self.dafd_over),
                j.vehicle,
                (r, velocity_mps),
                open,
                (&dspec, &settings),
                &mut self.pairs,
            );
            self.telemetry.dafd_residual_m = jr;
            if alarm {
                alarms.push(self.raise(Detector::Dafd, j.vehicle, now_ns));
                return alarms;
            }
        }
        // DNFD on j, at the own subsampling instants.
        let Some(n) = spec.dnfd.as_ref() else { return alarms };
        if !subsample || !rt.dnfd_monitors.get(self.me as usize).copied().unwrap_or(false) {
            return alarms;
        }
        let k = self.view.k(self.me);
        if k != self.k_source {
            self.k_source = k;
            self.k_seq.clear();
            self.k_log.clear();
            self.confirm.reset();
        }
        let Some((kv, _)) = k else { return alarms };
        let fresh = self.k_seq.newest_ns().is_some_and(|t| now_ns.saturating_sub(t) <= 2 * rt.tn_ns);
        let open = started && !held && moving && self_ok && !self.view.excluded[kv as usize];
        let eval = self.own_seq.evaluate(now_ns, &rt.own_test);
        self.telemetry.own_test = eval;
        let (Some(e), true) = (eval, open) else {
            self.confirm.reset();
            self.last_f = false;
            self.telemetry.own_test = None;
            self.telemetry.f = false;
            return alarms;
        };
        if !fresh {
            // A network gap freezes the test: no decision, the confirmation count held.
            return alarms;
        }
        // Missing decisions (lost packets, too few samples) are missing information, not change: gaps
        // up to 10 T_n inside the window are tolerated; longer ones (outages) void it.
        let k_constant = self.k_log.constant_over(now_ns, self.t_dc_ns(), 10 * rt.tn_ns);
        let f = decision_function(e.changed, k_constant) && self.leaves_slot(j.vehicle, m, now_ns, plan);
        self.telemetry.f = f;
        let st = self.pairs.entry(j.vehicle).or_default();
        st.dnfd_evaluations += 1;
        st.dnfd_f1_episodes += u64::from(f && !self.last_f);
        self.last_f = f;
        if self.confirm.update(f, n.confirm) {
            alarms.push(self.raise(Detector::Dnfd, j.vehicle, now_ns));
        }
        alarms
    }

    /// Whether suspect `s` (this vehicle's leader or follower) is out of its slot by at least
    /// `dnfd.slot_error_m`, and by `dnfd.slot_margin_m` more than this monitor is out of its
    /// own. Each vehicle's slot is judged against the vehicle it follows, with the offsets turned
    /// by the plan's heading at its own slot (eq. (2) as that vehicle flies it), or against the
    /// formation's plan when it leads (this monitor's position fix), and
    /// every position is this monitor's own measurement: never the suspect's word. Of two
    /// vehicles that drift apart, the one that left the vehicle it follows is accused; a healthy
    /// monitor that keeps its slot behind a leader drifting away from the formation (and drags
    /// the rest of the string with it) accuses that leader.
    fn leaves_slot(&self, s: u32, m: &Measurement, now_ns: u64, plan: Option<&Reference>) -> bool {
        self.slot_errors(s, m, now_ns, plan).is_some_and(|e| self.accuses(e))
    }

    /// Whether errors (suspect, monitor) from [`Self::slot_errors`] accuse the suspect.
    fn accuses(&self, (e_s, e_me): (f64, f64)) -> bool {
        let n = self.rt.spec.dnfd.clone().unwrap_or_default();
        e_s >= n.slot_error_m && e_s >= e_me + n.slot_margin_m
    }

    /// The slot errors of suspect `s` and of this monitor, as [`Self::leaves_slot`] measures them.
    fn slot_errors(
        &self,
        s: u32,
        m: &Measurement,
        now_ns: u64,
        plan: Option<&Reference>,
    ) -> Option<(f64, f64)> {
        let plan = plan?;
        let rel = |v: u32| {
            if v == self.me {
                Some(Vec2::zeros())
            } else {
                m.neighbours.iter().find(|x| x.vehicle == v).map(|x| x.rel_m)
            }
        };
        let error = |v: u32| match self.view.j(v) {
            Some(w) => {
                let rel_w = rel(w.vehicle)?;
                let (sn, cs) = libm::sincos(self.slot_plan(v, now_ns, plan).1);
                let d = self.slot_offsets[v as usize] - self.slot_offsets[w.vehicle as usize];
                rel(v).map(|r| length(r - rel_w + Vec2::new(cs * d[0] - sn * d[1], sn * d[0] + cs * d[1])))
            }
            None => {
                let own = Vec2::new(m.own.pos_m[0], m.own.pos_m[1]);
                rel(v).map(|r| length(own + r - self.slot_m(v, now_ns, plan)))
            }
        };
        error(s).zip(error(self.me))
    }

    /// Whether followed vehicle `j` is leaving its slot: farther than `far_m` from it and not
    /// closing on it (its error has not fallen by 1 m in the last 5 s: a vehicle re-attaching
    /// closes at `reattach_speed_mps`, 2 m in 5 s at the default). Keeps the history of j's error.
    fn leaving(&mut self, j: u32, errors: Option<(f64, f64)>, now_ns: u64, far_m: f64) -> bool {
        const SPAN_NS: u64 = 5_000_000_000;
        if self.slot_history.front().is_some_and(|h| h.0 != j) {
            self.slot_history.clear();
        }
        let Some((e, _)) = errors else { return false };
        self.slot_history.push_back((j, now_ns, e));
        while self.slot_history.front().is_some_and(|h| now_ns - h.1 > SPAN_NS) {
            self.slot_history.pop_front();
        }
        let oldest = self.slot_history.front().filter(|h| now_ns - h.1 >= SPAN_NS * 4 / 5);
        e > far_m && oldest.is_some_and(|h| e > h.2 - 1.0)
    }

    /// The first follower of this vehicle (by index) that nobody follows.
    fn tail_follower(&self) -> Option<u32> {
        let v = &self.view;
        let n = v.leader_of.len() as u32;
        let follows = |f: u32, l: u32| !v.excluded[f as usize] && v.j(f).is_some_and(|e| e.vehicle == l);
        (0..n).find(|&f| follows(f, self.me) && !(0..n).any(|g| follows(g, f)))
    }

    /// The proximity check on this vehicle's tail followers (nobody follows them): the first one
    /// missing, or far out of its slot (as [`Self::leaves_slot`]), for
    /// `proximity.missing_samples` samples.
    fn watch_followers(
        &mut self,
        now_ns: u64,
        m: &Measurement,
        (started, held): (bool, bool),
        self_ok: bool,
        plan: Option<&Reference>,
    ) -> Option<u32> {
        let prox = self.rt.spec.proximity;
        let me = self.me;
        // Only tails: a follower that others follow is watched by them (the check on j), with
        // DAFD and DNFD besides.
        let n = self.view.leader_of.len() as u32;
        let follows = |f: u32, l: u32| {
            !self.view.excluded[f as usize] && self.view.j(f).is_some_and(|e| e.vehicle == l)
        };
        let followers: Vec<(u32, f64)> = (0..n)
            .filter(|&f| follows(f, me) && !(0..n).any(|g| follows(g, f)))
            .filter_map(|f| self.view.j(f).map(|e| (f, e.range_m)))
            .collect();
        self.follower_missing.retain(|f, _| followers.iter().any(|(g, _)| g == f));
        let mut found = None;
        for (f, range_m) in followers {
            let rel = m.neighbours.iter().find(|n| n.vehicle == f).map(|n| n.rel_m);
            let far = self_ok
                && rel.is_some_and(|r| {
                    length(r) > prox.range_factor * range_m && self.leaves_slot(f, m, now_ns, plan)
                });
            let count = self.follower_missing.entry(f).or_default();
            *count = if rel.is_none() || (far && !held) { *count + 1 } else { 0 };
            // An alarm already raised on f is on its way (a network period): one is enough.
            let pending = self.raised.iter().any(|a| a.suspect == f);
            if started && found.is_none() && !pending && *count >= prox.missing_samples {
                found = Some(f);
            }
        }
        found
    }

    fn raise(&mut self, detector: Detector, suspect: u32, now_ns: u64) -> Alarm {
        let a = Alarm { detector, monitor: self.me, suspect, time_ns: now_ns };
        self.raised.push(a);
        a
    }

    /// An alarm (this vehicle's or another's) arrives at `now_ns`: exclude the suspect,
    /// re-attach its followers, hold the tests of the vehicles within two hops. Returns this
    /// vehicle's own re-attachment, if any. Alarms from excluded vehicles are ignored.
    pub fn alarm(&mut self, a: &Alarm, now_ns: u64) -> Option<Reattach> {
        if self.view.excluded[a.monitor as usize] || self.view.excluded[a.suspect as usize] {
            return None;
        }
        let me = self.me;
        let before = (self.view.j(me).map(|j| j.vehicle), self.view.k(me).map(|k| k.0));
        let changes = self.view.exclude(a.suspect);
        let moved: Vec<u32> = changes.iter().map(|(v, _)| *v).collect();
        let after = (self.view.j(me).map(|j| j.vehicle), self.view.k(me).map(|k| k.0));
        let near = |v: Option<u32>| v.is_some_and(|v| v == a.suspect || moved.contains(&v));
        if moved.contains(&me) || near(before.0) || near(before.1) || near(after.0) || near(after.1) {
            self.hold_until_ns = self.hold_until_ns.max(now_ns + (self.rt.spec.hold_s * 1e9) as u64);
            self.confirm.reset();
            self.dafd_over = 0;
            self.tail_dafd_over = 0;
            self.missing = 0;
            self.follower_missing.clear();
        }
        changes.into_iter().find(|(v, _)| *v == me).map(|(_, r)| r)
    }
}
