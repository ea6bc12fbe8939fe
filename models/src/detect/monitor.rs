//! What one onboard computer runs for detection: its detectors (PROXIMITY, DAFD, DNFD and any
//! user's, behind [`FaultDetector`]) on the vehicle it follows and on its followers, the trust
//! rules every claim passes, its view of the formation graph, and reconfiguration.
//!
//! Each vehicle keeps its own [`FormationView`], built from the scenario's graph and changed
//! only by alarms, which every vehicle receives and applies in the same way, so all views agree.
//! In the view a monitor i follows j (its first edge), and k is j's leader, or node 0 (the
//! reference, sent by j) when j leads.

use super::api::{Claim, Evidence, FaultDetector, Gates, Sample};
pub use super::api::{PairStats, Telemetry, WindowStats};
use super::runtime::DetectionRuntime;
use super::slots::Slots;
use super::view::{FormationView, Reattach};
use crate::event::{Alarm, Measurement, Packet};
use crate::geom::{Vec2, length};
use crate::reference::Reference;

/// The detection state of one vehicle.
#[derive(Clone, Debug)]
pub struct Detectors {
    me: u32,
    rt: std::sync::Arc<DetectionRuntime>,
    /// This vehicle's view of the formation.
    pub view: FormationView,
    slots: Slots,
    /// In the order they run: PROXIMITY, DAFD, DNFD (those the scenario configures), then the
    /// user's.
    detectors: Vec<Box<dyn FaultDetector>>,
    /// What the detectors share: k's test, the statistics, the telemetry.
    pub evidence: Evidence,
    hold_until_ns: u64,
    samples: u64,
    attitude_ok_run: u32,
    /// Alarms this vehicle raised.
    pub raised: Vec<Alarm>,
}

impl Detectors {
    /// The detectors of vehicle `me` with the scenario's view of the graph: the shipped ones the
    /// scenario configures, then `user` in order.
    pub fn new(
        me: u32,
        rt: std::sync::Arc<DetectionRuntime>,
        view: FormationView,
        user: Vec<Box<dyn FaultDetector>>,
    ) -> Detectors {
        let mut detectors: Vec<Box<dyn FaultDetector>> =
            vec![Box::new(super::proximity::Proximity::default())];
        if let (Some(p), Some(s)) = (rt.dafd, rt.spec.dafd) {
            detectors.push(Box::new(super::dafd_detector::DafdDetector::new(p, s)));
        }
        if let Some(n) = rt.spec.dnfd.clone() {
            detectors.push(Box::new(super::dnfd_detector::DnfdDetector::new(n, rt.own_test.window_ns)));
        }
        detectors.extend(user);
        Detectors {
            me,
            slots: Slots::new(me, std::sync::Arc::clone(&rt), &view),
            rt,
            detectors,
            evidence: Evidence::default(),
            hold_until_ns: 0,
            samples: 0,
            attitude_ok_run: 0,
            raised: Vec::new(),
            view,
        }
    }

    /// The names of this vehicle's detectors, in the order they run.
    pub fn names(&self) -> Vec<&'static str> {
        self.detectors.iter().map(|d| d.name().name()).collect()
    }

    /// A packet arrived: feeds k's sequence and test when it comes from k, then every detector.
    /// `plan` is the formation's reference as this vehicle knows it.
    pub fn packet(&mut self, p: &Packet, plan: Option<&Reference>) {
        self.k_packet(p, plan);
        for d in &mut self.detectors {
            d.packet(p);
        }
    }

    fn k_packet(&mut self, p: &Packet, plan: Option<&Reference>) {
        let Some((k, node0)) = self.view.k(self.me) else { return };
        if p.from != k || self.view.excluded[k as usize] {
            return;
        }
        // A course at rest is no heading (atan2 of noise, or of a reference that stopped): no
        // sample, as the own sequence takes none below the speed DNFD needs.
        let v = match (node0, p.payload.reference) {
            (true, Some((_, v))) => v,
            (true, None) => return,
            (false, _) => p.payload.velocity_mps,
        };
        if length(v) < self.rt.dnfd_settings.speed_min_mps {
            return;
        }
        let psi = if node0 {
            self.slots.relative_heading(0.0, p.sent_ns, libm::atan2(v[1], v[0]), plan)
        } else {
            let behind = self.slots.offset_m(k)[0];
            self.slots.relative_heading(behind, p.sent_ns, p.payload.course_rad, plan)
        };
        let spec = &self.rt.k_test;
        let ev = &mut self.evidence;
        ev.k.seq.push(p.sent_ns, psi, spec.window_ns);
        let eval = ev.k.seq.evaluate(p.sent_ns, spec);
        ev.telemetry.k_test = eval;
        if let Some(e) = eval {
            let keep_ns = self.slots.t_dc_ns(&self.view) + spec.window_ns;
            let strong = e.k < self.rt.k_window_table.ns(e.n, e.m);
            // k's word that it is out of its slot: a change of k then counts whatever its size.
            let k_out = p.payload.slot_error_m >= self.rt.dnfd_settings.slot_error_m;
            let shift_rad = e.shift_rad;
            let d = super::dnfd::Decision { t_ns: p.sent_ns, changed: e.changed, strong, shift_rad, k_out };
            ev.k.log.push(d, keep_ns);
        }
    }

    /// One sample at `now_ns`: the measurement, this vehicle's own course, speed and velocity
    /// estimates, its measured tilt (largest of |γ|, |φ|), the formation's plan as it knows
    /// it and the newest packets. Returns the alarm it raises, if any: the first claim of the
    /// detectors, in order, that the trust rules admit (`detect/api.rs`).
    #[allow(clippy::too_many_arguments)] // the inputs of one DETECT step
    pub fn sample(
        &mut self,
        now_ns: u64,
        m: &Measurement,
        (course_rad, speed_mps, velocity_mps): (f64, f64, Vec2),
        tilt_rad: f64,
        plan: Option<&Reference>,
        received: &std::collections::BTreeMap<u32, Packet>,
        nominal: &crate::airship::params::PlantParams,
    ) -> Vec<Alarm> {
        let rt = std::sync::Arc::clone(&self.rt);
        let spec = &rt.spec;
        self.samples += 1;
        let stride = u64::from(spec.dnfd.as_ref().map_or(1, |d| d.stride_samples.max(1)));
        // The self-gate: a monitor outside its own attitude envelope in the last T_w accuses
        // nobody of anything but a loss (its own estimates are wrong, and it may be the faulty one).
        let (gate_deg, gate_s) = spec.dafd.map_or((20.0, 1.0), |d| (d.attitude_gate_deg, d.window_s));
        self.attitude_ok_run = if tilt_rad <= gate_deg.to_radians() { self.attitude_ok_run + 1 } else { 0 };
        let gates = Gates {
            started: now_ns as f64 * 1e-9 >= spec.start_s,
            held: now_ns < self.hold_until_ns,
            self_ok: u64::from(self.attitude_ok_run) * rt.period_ns > (gate_s * 1e9) as u64,
            attitude_ok_samples: self.attitude_ok_run,
            subsample: self.samples.is_multiple_of(stride),
        };
        let s = Sample {
            now_ns,
            me: self.me,
            measurement: m,
            course_rad,
            speed_mps,
            velocity_mps,
            tilt_rad,
            plan,
            view: &self.view,
            received,
            nominal,
            rt: &rt,
            slots: &self.slots,
            gates,
            raised: &self.raised,
        };
        let ev = &mut self.evidence;
        for d in &mut self.detectors {
            d.observe(&s, ev);
        }
        if self.view.excluded[self.me as usize] {
            ev.telemetry = Telemetry::default();
            return Vec::new();
        }
        let mut found = None;
        for d in &mut self.detectors {
            if let Some(c) = d.watch_followers(&s, ev).filter(|c| admitted(&s, c)) {
                found = Some((d.name(), c));
                break;
            }
        }
        if found.is_none() {
            let Some(j) = self.view.j(self.me) else { return Vec::new() };
            if self.view.excluded[j.vehicle as usize] {
                ev.telemetry = Telemetry::default();
                return Vec::new();
            }
            // This monitor's alarm on j is on its way (the broadcast takes a network period):
            // raising it again every sample until it comes back would add nothing but duplicates.
            if s.pending(j.vehicle) {
                return Vec::new();
            }
            for d in &mut self.detectors {
                if let Some(c) = d.watch_followed(&s, ev, j).filter(|c| admitted(&s, c)) {
                    found = Some((d.name(), c));
                    break;
                }
            }
        }
        let Some((detector, c)) = found else { return Vec::new() };
        let a = Alarm { detector, monitor: self.me, suspect: c.suspect, time_ns: now_ns, score: c.score };
        self.raised.push(a);
        vec![a]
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
            for d in &mut self.detectors {
                d.hold();
            }
        }
        changes.into_iter().find(|(v, _)| *v == me).map(|(_, r)| r)
    }
}

/// The trust rules every claim passes, whichever detector made it (`detect/api.rs`).
fn admitted(s: &Sample<'_>, c: &Claim) -> bool {
    let g = s.gates;
    let suspect_ok = c.suspect != s.me
        && s.view.excluded.get(c.suspect as usize).is_some_and(|x| !x)
        && !s.pending(c.suspect);
    suspect_ok && g.started && (c.loss || (g.self_ok && !g.held))
}
