//! The slots' geometry one monitor measures: where each slot lies on the plan, headings made
//! relative to it, t_dc, and the slot errors of a suspect and of the monitor (docs/detection.md,
//! "Whom to believe", rules 1 and 2), every position the monitor's own measurement.

use std::sync::Arc;

use super::runtime::DetectionRuntime;
use super::view::{FormationView, slot_offsets};
use crate::event::Measurement;
use crate::geom::{Vec2, length};
use crate::reference::Reference;

/// The slots' geometry of monitor `me`.
#[derive(Clone, Debug)]
pub struct Slots {
    me: u32,
    rt: Arc<DetectionRuntime>,
    /// Each vehicle's offset behind the formation's reference point, summed along the initial
    /// graph in the frame of the reference's heading (x: behind, y: to the right), m. It does
    /// not change on reconfiguration: re-attachment keeps every slot where it was.
    offsets: Vec<Vec2>,
}

impl Slots {
    /// The geometry of monitor `me` on the scenario's view of the graph.
    pub fn new(me: u32, rt: Arc<DetectionRuntime>, view: &FormationView) -> Slots {
        Slots { me, rt, offsets: slot_offsets(view) }
    }

    /// Vehicle `v`'s offset behind the reference point, m.
    pub fn offset_m(&self, v: u32) -> Vec2 {
        self.offsets[v as usize]
    }

    /// Where vehicle `v`'s slot is at `now_ns` on the formation's plan: the plan's point
    /// `x_v / V` earlier (a string follows its leader's track), moved `y_v` to the side, with
    /// `(x_v, y_v)` its offset behind the reference point and V the cruise speed.
    pub fn slot_m(&self, v: u32, now_ns: u64, plan: &Reference) -> Vec2 {
        let (r, psi) = self.slot_plan(v, now_ns, plan);
        r.pos_m - self.offsets[v as usize][1] * Vec2::new(-libm::sin(psi), libm::cos(psi))
    }

    /// The plan's sample and heading at vehicle `v`'s slot at `now_ns` (`x_v / V` earlier).
    pub fn slot_plan(&self, v: u32, now_ns: u64, plan: &Reference) -> (crate::reference::RefSample, f64) {
        let d = self.offsets[v as usize];
        let speed = self.rt.cruise_mps.get(v as usize).copied().unwrap_or(1.0).max(0.1);
        let t = now_ns as f64 * 1e-9 - d[0] / speed;
        (plan.sample(t), plan.course_at(t))
    }

    /// A heading made relative to the plan at `t_ns`, `behind_m` along the track behind the
    /// reference point, when the settings say so (`dnfd.plan_relative`): a planned turn is then
    /// not a change.
    pub fn relative_heading(&self, behind_m: f64, t_ns: u64, psi_rad: f64, plan: Option<&Reference>) -> f64 {
        let relative = self.rt.spec.dnfd.as_ref().is_some_and(|d| d.plan_relative);
        match plan {
            Some(plan) if relative => {
                let speed = self.rt.cruise_mps.get(self.me as usize).copied().unwrap_or(1.0).max(0.1);
                super::change::wrap(psi_rad - plan.course_at(t_ns as f64 * 1e-9 - behind_m / speed))
            }
            Some(_) | None => psi_rad,
        }
    }

    /// t_dc of the decision function (docs/detection.md, "The decision function"), ns.
    pub fn t_dc_ns(&self, view: &FormationView) -> u64 {
        let n = &self.rt.dnfd_settings;
        if let Some(t) = n.t_dc_s {
            return (t * 1e9) as u64;
        }
        let Some(j) = view.j(self.me) else { return 0 };
        let jk = view.j(j.vehicle).map_or(j.range_m, |k| k.range_m);
        let v = self.rt.cruise_mps.get(self.me as usize).copied().unwrap_or(1.0).max(0.1);
        ((2.0 * (j.range_m + jk) / v + n.t_dc_margin_s) * 1e9) as u64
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
    pub fn leaves_slot(
        &self,
        view: &FormationView,
        s: u32,
        m: &Measurement,
        now_ns: u64,
        plan: Option<&Reference>,
    ) -> bool {
        self.slot_errors(view, s, m, now_ns, plan).is_some_and(|e| self.accuses(e))
    }

    /// Whether errors (suspect, monitor) from [`Self::slot_errors`] accuse the suspect.
    pub fn accuses(&self, (e_s, e_me): (f64, f64)) -> bool {
        let n = &self.rt.dnfd_settings;
        e_s >= n.slot_error_m && e_s >= e_me + n.slot_margin_m
    }

    /// The slot errors of suspect `s` and of this monitor, as [`Self::leaves_slot`] measures them.
    pub fn slot_errors(
        &self,
        view: &FormationView,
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
        let error = |v: u32| match view.j(v) {
            Some(w) => {
                let rel_w = rel(w.vehicle)?;
                let (sn, cs) = libm::sincos(self.slot_plan(v, now_ns, plan).1);
                let d = self.offsets[v as usize] - self.offsets[w.vehicle as usize];
                rel(v).map(|r| length(r - rel_w + Vec2::new(cs * d[0] - sn * d[1], sn * d[0] + cs * d[1])))
            }
            None => {
                let own = Vec2::new(m.own.pos_m[0], m.own.pos_m[1]);
                rel(v).map(|r| length(own + r - self.slot_m(v, now_ns, plan)))
            }
        };
        error(s).zip(error(self.me))
    }
}
