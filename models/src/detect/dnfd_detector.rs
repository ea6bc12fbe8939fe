//! DNFD behind the detector interface: the own heading sequence and its change test, the
//! decision function eq. (15) against k's test, and the confirmation (docs/detection.md, "DNFD").

use super::api::{Claim, Evidence, FaultDetector, Sample};
use super::change::HeadingSequence;
use super::config::DnfdSettings;
use super::dnfd::{Confirmation, Reading, decision_function};
use crate::event::Detector;
use crate::formation::FollowEdge;
use crate::geom::length;

/// DNFD of one vehicle on the vehicle it follows.
#[derive(Clone, Debug)]
pub struct DnfdDetector {
    settings: DnfdSettings,
    own_seq: HeadingSequence,
    paper_seq: HeadingSequence,
    confirm: Confirmation,
    last_f: bool,
    next_window_ns: u64,
    /// The suspect and the last time this monitor measured it closer than the separation
    /// distance, ns.
    close: Option<(u32, u64)>,
}

impl DnfdDetector {
    /// DNFD with the scenario's settings; the first disjoint window ends at `window_ns`.
    pub fn new(settings: DnfdSettings, window_ns: u64) -> DnfdDetector {
        DnfdDetector {
            settings,
            own_seq: HeadingSequence::new(),
            paper_seq: HeadingSequence::new(),
            confirm: Confirmation::default(),
            last_f: false,
            next_window_ns: window_ns,
            close: None,
        }
    }

    fn moving(&self, s: &Sample<'_>) -> bool {
        s.speed_mps >= self.settings.speed_min_mps
    }
}

impl FaultDetector for DnfdDetector {
    fn name(&self) -> Detector {
        Detector::Dnfd
    }

    /// The own sequences (the subsampled one, plan-relative, and the paper's at full rate) and
    /// the disjoint-window statistics of the own test.
    fn observe(&mut self, s: &Sample<'_>, ev: &mut Evidence) {
        let rt = s.rt;
        self.paper_seq.push(s.now_ns, s.course_rad, rt.paper_test.window_ns);
        // Below DNFD's speed the course is noise (a hovering or stopped vehicle): no sample, so
        // a stop and a move-off are missing information, not a change of heading.
        if s.gates.subsample && self.moving(s) {
            let behind = s.slots.offset_m(s.me)[0];
            let psi = s.slots.relative_heading(behind, s.now_ns, s.course_rad, s.plan);
            self.own_seq.push(s.now_ns, psi, rt.own_test.window_ns);
        }
        if s.now_ns >= self.next_window_ns {
            self.next_window_ns = s.now_ns + rt.own_test.window_ns;
            if s.gates.started && self.moving(s) && !s.gates.held {
                if let Some(e) = self.own_seq.evaluate(s.now_ns, &rt.own_test) {
                    ev.windows.windows += 1;
                    ev.windows.changed += u64::from(e.changed);
                }
                if let Some(e) = self.paper_seq.evaluate(s.now_ns, &rt.paper_test) {
                    ev.windows.paper_windows += 1;
                    ev.windows.paper_changed += u64::from(e.changed);
                }
            }
        }
    }

    /// On j, at the own subsampling instants.
    fn watch_followed(&mut self, s: &Sample<'_>, ev: &mut Evidence, j: FollowEdge) -> Option<Claim> {
        let rt = s.rt;
        // A monitor that came inside the suspect's separation distance may itself have moved
        // it: j keeps clear of it (docs/model.md "Separation"), and a departure from j's slot
        // within t_dc after that is no evidence against j (a locked 2 pressing 1.6 m behind its
        // leader for 30 s made 1 sidestep at a corner, and 2 named 1).
        if s.rel_m(j.vehicle).is_some_and(|r| length(r) < rt.separation_m) {
            self.close = Some((j.vehicle, s.now_ns));
        }
        if !s.gates.subsample || !rt.dnfd_monitors.get(s.me as usize).copied().unwrap_or(false) {
            return None;
        }
        let k = s.view.k(s.me);
        if k != ev.k.source {
            ev.k.source = k;
            ev.k.seq.clear();
            ev.k.log.clear();
            self.confirm.reset();
        }
        let (kv, _) = k?;
        let now_ns = s.now_ns;
        let fresh = ev.k.seq.newest_ns().is_some_and(|t| now_ns.saturating_sub(t) <= 2 * rt.tn_ns);
        let g = s.gates;
        let open = g.started && !g.held && self.moving(s) && g.self_ok && !s.view.excluded[kv as usize];
        let eval = self.own_seq.evaluate(now_ns, &rt.own_test);
        ev.telemetry.own_test = eval;
        let (Some(e), true) = (eval, open) else {
            self.confirm.reset();
            self.last_f = false;
            ev.telemetry.own_test = None;
            ev.telemetry.f = false;
            return None;
        };
        if !fresh {
            // A network gap freezes the test: no decision, the confirmation count held.
            return None;
        }
        // Missing decisions (lost packets, too few samples) are missing information, not change:
        // gaps up to 10 T_n inside the window are tolerated; longer ones (outages) void it.
        let t_dc = s.slots.t_dc_ns(s.view);
        // "k did not change over all of t_dc" is read on the window's threshold, "k changed over
        // all of it" on the test's (the two claims of eq. (15)).
        let reading = if e.changed { Reading::Window } else { Reading::Test };
        // A change of k too small to explain the monitor's is no explanation (`dnfd.k_explains_ratio`):
        // with the followers' velocity damping a swing does not grow from link to link, so a
        // change at i much larger than any of k's in the window was not passed down from k;
        // but a change k made while it said it was out of its slot counts whatever its size,
        // for a faulty k's own estimate of its course may be wrong (a locked motor's is).
        // k's word may only withhold an accusation.
        let explains_rad = if e.changed { self.settings.k_explains_ratio * e.shift_rad } else { 0.0 };
        let k_constant = ev.k.log.constant_over(
            now_ns,
            t_dc,
            10 * rt.tn_ns,
            self.settings.k_confirm,
            reading,
            explains_rad,
        );
        let pressed = self.close.is_some_and(|(v, t)| v == j.vehicle && now_ns.saturating_sub(t) <= t_dc);
        let f = decision_function(e.changed, k_constant)
            && !pressed
            && s.slots.leaves_slot(s.view, j.vehicle, s.measurement, now_ns, s.plan);
        ev.telemetry.f = f;
        let st = ev.pairs.entry(j.vehicle).or_default();
        st.dnfd_evaluations += 1;
        st.dnfd_f1_episodes += u64::from(f && !self.last_f);
        self.last_f = f;
        self.confirm.update(f, self.settings.confirm).then(|| Claim {
            suspect: j.vehicle,
            score: f64::from(self.settings.confirm),
            loss: false,
        })
    }

    fn hold(&mut self) {
        self.confirm.reset();
    }

    fn clone_box(&self) -> Box<dyn FaultDetector> {
        Box::new(self.clone())
    }
}
