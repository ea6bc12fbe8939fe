//! DAFD behind the detector interface: the observer of eqs. (5)–(7) on the vehicle this one
//! follows and on a tail follower nobody else watches (docs/detection.md, "DAFD").

use std::collections::BTreeMap;

use super::api::{Claim, Evidence, FaultDetector, PairStats, Sample};
use super::config::DafdSettings;
use super::dafd::{Dafd, DafdParams};
use crate::event::Detector;
use crate::formation::FollowEdge;
use crate::geom::Vec2;

/// One target's observer and how many samples its J_r has stayed above the threshold.
#[derive(Clone, Debug, Default)]
struct Watch {
    state: Option<(u32, Dafd)>,
    over: u32,
}

/// DAFD of one vehicle: on j, and on its tail follower.
#[derive(Clone, Debug)]
pub struct DafdDetector {
    params: DafdParams,
    settings: DafdSettings,
    on_j: Watch,
    /// DAFD on a follower of this vehicle that nobody follows (a tail), whom no other DAFD sees.
    on_tail: Watch,
}

impl DafdDetector {
    /// DAFD with the observer `params` and the scenario's `settings`.
    pub fn new(params: DafdParams, settings: DafdSettings) -> DafdDetector {
        DafdDetector { params, settings, on_j: Watch::default(), on_tail: Watch::default() }
    }

    /// The gate: samples of the monitor's own attitude inside its envelope beyond one T_w.
    fn open(&self, s: &Sample<'_>) -> bool {
        let window = libm::round(self.settings.window_s / self.params.period_s) as u32;
        s.gates.started && !s.gates.held && s.gates.attitude_ok_samples > window
    }
}

/// One DAFD sample on `target` seen at `rel_m` by a monitor moving at `velocity_mps`: the
/// observer (restarted when the target changes), J_r while `open`, and whether it stayed above
/// the threshold for `confirm_s`. Returns (J_r if open, alarm).
fn dafd_step(
    w: &mut Watch,
    target: u32,
    (rel_m, velocity_mps): (Vec2, Vec2),
    open: bool,
    (dspec, settings): (&DafdParams, &DafdSettings),
    pairs: &mut BTreeMap<u32, PairStats>,
) -> (Option<f64>, bool) {
    if w.state.as_ref().is_none_or(|(t, _)| *t != target) {
        w.state = Some((target, Dafd::new(*dspec)));
        w.over = 0;
    }
    let Some((_, d)) = w.state.as_mut() else { return (None, false) };
    let jr = d.update(rel_m, velocity_mps);
    let (Some(jr), true) = (jr, open) else {
        w.over = 0;
        return (None, false);
    };
    let st = pairs.entry(target).or_default();
    st.dafd_samples += 1;
    st.dafd_max_m = st.dafd_max_m.max(jr);
    w.over = if settings.threshold_m.is_some_and(|th| jr > th) { w.over + 1 } else { 0 };
    let needed = libm::ceil(settings.confirm_s / dspec.period_s - 1e-9).max(1.0) as u32;
    (Some(jr), w.over >= needed)
}

impl FaultDetector for DafdDetector {
    fn name(&self) -> Detector {
        Detector::Dafd
    }

    fn observe(&mut self, _s: &Sample<'_>, ev: &mut Evidence) {
        ev.telemetry.dafd_residual_m = None;
    }

    /// On the first follower of this vehicle (by index) that nobody follows: the observer needs
    /// only the target's relative position and this vehicle's velocity, whichever of the two
    /// follows the other.
    fn watch_followers(&mut self, s: &Sample<'_>, ev: &mut Evidence) -> Option<Claim> {
        let v = s.view;
        let n = v.leader_of.len() as u32;
        let follows = |f: u32, l: u32| !v.excluded[f as usize] && v.j(f).is_some_and(|e| e.vehicle == l);
        let tail = (0..n).find(|&f| follows(f, s.me) && !(0..n).any(|g| follows(g, f)))?;
        let r = s.rel_m(tail)?;
        let open = self.open(s);
        let (jr, alarm) = dafd_step(
            &mut self.on_tail,
            tail,
            (r, s.velocity_mps),
            open,
            (&self.params, &self.settings),
            &mut ev.pairs,
        );
        (alarm && !s.pending(tail)).then(|| Claim { suspect: tail, score: jr.unwrap_or(0.0), loss: false })
    }

    fn watch_followed(&mut self, s: &Sample<'_>, ev: &mut Evidence, j: FollowEdge) -> Option<Claim> {
        let r = s.rel_m(j.vehicle)?;
        let open = self.open(s);
        let (jr, alarm) = dafd_step(
            &mut self.on_j,
            j.vehicle,
            (r, s.velocity_mps),
            open,
            (&self.params, &self.settings),
            &mut ev.pairs,
        );
        ev.telemetry.dafd_residual_m = jr;
        alarm.then(|| Claim { suspect: j.vehicle, score: jr.unwrap_or(0.0), loss: false })
    }

    fn hold(&mut self) {
        self.on_j.over = 0;
        self.on_tail.over = 0;
    }

    fn clone_box(&self) -> Box<dyn FaultDetector> {
        Box::new(self.clone())
    }
}
