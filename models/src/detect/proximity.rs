//! PROXIMITY behind the detector interface: losses seen by the proximity sensors, on the vehicle
//! this one follows and on its followers (docs/detection.md, "Losses seen by the proximity
//! sensors", and the "leaving" rule of "Whom to believe").

use std::collections::{BTreeMap, VecDeque};

use super::api::{Claim, Evidence, FaultDetector, Sample};
use super::dnfd::Reading;
use crate::event::Detector;
use crate::formation::FollowEdge;
use crate::geom::length;

/// The proximity check of one vehicle.
#[derive(Clone, Debug, Default)]
pub struct Proximity {
    /// (j, time, j's slot error) over the last 5 s ([`Self::leaving`]).
    slot_history: VecDeque<(u32, u64, f64)>,
    /// j is leaving its slot (updated at the subsampling instants).
    j_leaving: bool,
    /// j is out of range and accused.
    j_accused_in_range: bool,
    /// ... and out of its slot by more than twice the range alarm's distance ([`Self::gross`]).
    j_gross: bool,
    /// Consecutive samples j has been missing or far.
    missing: u32,
    /// What this vehicle keeps on each of its followers ([`FollowerWatch`]).
    followers: BTreeMap<u32, FollowerWatch>,
    /// The followers of the first sample have been recorded.
    watching: bool,
    /// When this vehicle was last measured out of its own slot (by `dnfd.slot_error_m` or more), ns.
    own_out_ns: Option<u64>,
}

/// What a vehicle keeps on one of its followers.
#[derive(Clone, Debug, Default)]
struct FollowerWatch {
    /// Consecutive samples it has been missing or far out of its slot.
    missing: u32,
    /// (time, slot error) over the last 5 s ([`leaving`]).
    history: VecDeque<(u32, u64, f64)>,
    /// It is closing a re-attachment gap: it became this vehicle's follower after the first
    /// sample and has not yet come within `slot_error_m` of its range. A tail closing its gap is
    /// judged by the leaving rule, not named at once.
    closing: bool,
    /// When it became this vehicle's follower, ns (0 for those of the first sample).
    since_ns: u64,
}

impl Proximity {
    /// Whether followed vehicle `j` is leaving its slot ([`leaving`]).
    fn leaving(&mut self, j: u32, errors: Option<(f64, f64)>, now_ns: u64, far_m: f64) -> bool {
        leaving(&mut self.slot_history, j, errors.map(|e| e.0), now_ns, far_m)
    }
}

/// Whether vehicle `j` is leaving its slot: its slot error `error` farther than `far_m` and not
/// closing (it has not fallen by 1 m in the last 5 s: a vehicle re-attaching closes at
/// `reattach_speed_mps`, 2 m in 5 s at the default). Keeps the history of j's error.
fn leaving(
    history: &mut VecDeque<(u32, u64, f64)>,
    j: u32,
    error: Option<f64>,
    now_ns: u64,
    far_m: f64,
) -> bool {
    const SPAN_NS: u64 = 5_000_000_000;
    if history.front().is_some_and(|h| h.0 != j) {
        history.clear();
    }
    let Some(e) = error else { return false };
    history.push_back((j, now_ns, e));
    while history.front().is_some_and(|h| now_ns - h.1 > SPAN_NS) {
        history.pop_front();
    }
    let oldest = history.front().filter(|h| now_ns - h.1 >= SPAN_NS * 4 / 5);
    e > far_m && oldest.is_some_and(|h| e > h.2 - 1.0)
}

/// Whether a followed vehicle `error_m` out of its slot has left the formation whatever a
/// reconfiguration is doing (issue 16, eleventh pass): a re-attachment closes one gap, at most
/// the expelled vehicle's range, so its transient stays inside the range alarm's distance
/// `far_m` (3 ρ*); twice that is no transient. Such a vehicle is lost to the formation, and the
/// claim passes the hold of the tests, as a vehicle gone from the sensors does: a float two
/// links behind a hard-over, hidden by the hold of the hard-over's reconfiguration for its 30 s,
/// dragged its followers 36 m away and got one of them named after it (docs/detection.md).
fn gross(error_m: f64, far_m: f64) -> bool {
    error_m > 2.0 * far_m
}

impl FaultDetector for Proximity {
    fn name(&self) -> Detector {
        Detector::Proximity
    }

    /// On this vehicle's followers: the first one missing, or far out of its slot while this
    /// vehicle keeps its own (within `dnfd.slot_error_m`, for the last 2 M/C_x; and, unless it is
    /// a tail, leaving it), for
    /// `proximity.missing_samples` samples. A follower that others
    /// follow is watched by them too (the check on j, DAFD and DNFD), but a faulty vehicle that
    /// leaves drags them with it: they are out of their own slots, so the trust rules keep them
    /// from accusing it, and only the vehicle it follows, which keeps its slot, can (a
    /// lock-in-place on 5 led 6–9 60 m off the path for 124 s before anyone spoke).
    fn watch_followers(&mut self, s: &Sample<'_>, _ev: &mut Evidence) -> Option<Claim> {
        let prox = s.rt.spec.proximity;
        let view = s.view;
        let n = view.leader_of.len() as u32;
        let follows =
            |f: u32, l: u32| !view.excluded[f as usize] && view.j(f).is_some_and(|e| e.vehicle == l);
        let followers: Vec<(u32, f64, bool)> = (0..n)
            .filter(|&f| follows(f, s.me))
            .filter_map(|f| view.j(f).map(|e| (f, e.range_m, !(0..n).any(|g| follows(g, f)))))
            .collect();
        self.followers.retain(|f, _| followers.iter().any(|(g, ..)| g == f));
        // This vehicle's own slot error, at the subsampling instants (and below, whenever a
        // follower is out of range).
        if s.gates.subsample && !followers.is_empty() {
            let own = s.slots.slot_errors(view, s.me, s.measurement, s.now_ns, s.plan);
            if own.is_some_and(|e| e.1 >= s.rt.dnfd_settings.slot_error_m) {
                self.own_out_ns = Some(s.now_ns);
            }
        }
        let mut found = None;
        let first = !self.watching;
        self.watching = true;
        for (f, range_m, tail) in followers {
            let rel = s.rel_m(f);
            let far_m = prox.range_factor * range_m;
            // Out of range and out of its slot by more than this vehicle; a follower that others
            // follow must also not be closing on it: one re-attaching from afar, after a faulty
            // vehicle ahead of it was expelled, is on its way back, not leaving (without this,
            // the dragged tail of a lock-in-place on 5 was named vehicle after vehicle). A tail
            // has no other watcher: it is named without that wait, as before.
            //
            // And this vehicle must keep its own slot, within `slot_error_m` (issue 16, ninth
            // pass): Definition 1 with the roles turned, f left while the vehicle it follows did
            // not. A watcher that has itself left its slot drags its follower behind it, and the
            // follower's error against it grows with its own: on held-out seed 397 the locked 5,
            // 8 m out of its slot and flying off at 1 m/s, named its healthy follower 6, 12 m
            // behind it, by the 0.5 m margin of rule 2 alone.
            let slot_error_m = s.rt.dnfd_settings.slot_error_m;
            let errors = rel
                .filter(|r| length(*r) > far_m)
                .and_then(|_| s.slots.slot_errors(view, f, s.measurement, s.now_ns, s.plan));
            if errors.is_some_and(|e| e.1 >= slot_error_m) {
                self.own_out_ns = Some(s.now_ns);
            }
            // For the follower's time to answer: it takes up its watcher's motion only after the
            // watcher's velocity time constants, so the watcher must have kept its slot for the
            // settling time 2 M/C_x (ninth pass: on a vehicle no sweep had used, a lock-in-place
            // of motor 2 on 3, seed 433, 8 came back within 1.5 m of its slot after a corner
            // and named its tail 9, still 9.5 m behind, at once).
            // (A watcher out of its slot now has `own_out_ns` now, so this also asks rule 1 above.)
            let kept_own = self.own_out_ns.is_none_or(|t| s.now_ns >= t + s.rt.speed_settle_ns);
            let errors = errors.filter(|e| s.slots.accuses(*e) && kept_own);
            // A follower that became this vehicle's follower after the first sample was
            // re-attached: until it has come within `slot_error_m` of its range it is closing
            // a re-attachment gap (the settling of docs/detection.md's re-attachment figures),
            // and a tail among them is judged as the others are, by whether it closes (issue
            // 16: a new edge must not accuse a vehicle still closing its gap; a tail re-attached
            // 16 m behind its new leader, still braking from the faulty vehicle it had followed
            // away, was named 1.5 s later).
            let settle_m = range_m + s.rt.dnfd_settings.slot_error_m;
            let watch = self.followers.entry(f).or_insert_with(|| FollowerWatch {
                closing: !first,
                since_ns: if first { 0 } else { s.now_ns },
                ..FollowerWatch::default()
            });
            if rel.is_some_and(|r| length(r) <= settle_m) {
                watch.closing = false;
            }
            // Whether it closes is asked only once it could have taken up a new speed (issue 16,
            // eighth pass): a follower re-attached while moving off, or to a new leader flying
            // fast, did not close 1 m in the first 5 s and was named 4.3 s after re-attaching
            // (seed 399 of a lock-in-place of motor 4 on 2: 6 by 4, after 5).
            let settling = watch.closing && s.now_ns < watch.since_ns + s.rt.speed_settle_ns;
            if settling {
                watch.history.clear();
            }
            let out = if tail && !watch.closing {
                errors.is_some()
            } else {
                !settling && leaving(&mut watch.history, f, errors.map(|e| e.0), s.now_ns, far_m)
            };
            let far = s.gates.self_ok && out;
            let count = &mut watch.missing;
            *count = if rel.is_none() || (far && !s.gates.held) { *count + 1 } else { 0 };
            // An alarm already raised on f is on its way (a network period): one is enough.
            if s.gates.started && found.is_none() && !s.pending(f) && *count >= prox.missing_samples {
                found = Some(Claim { suspect: f, score: f64::from(*count), loss: rel.is_none() });
            }
        }
        found
    }

    /// The followed vehicle is missing, or much farther than its slot while this vehicle keeps
    /// its own, or leaving its slot while k did not change.
    fn watch_followed(&mut self, s: &Sample<'_>, ev: &mut Evidence, j: FollowEdge) -> Option<Claim> {
        let rel = s.rel_m(j.vehicle);
        let prox = s.rt.spec.proximity;
        let far_m = prox.range_factor * j.range_m;
        let out_of_range = rel.is_some_and(|r| length(r) > far_m);
        let subsample = s.gates.subsample;
        // The slot errors cost plan samples: every sample only when j is out of range, else at
        // the subsampling instants, where the leaving state is updated and then held.
        if out_of_range || subsample {
            let errors = s.slots.slot_errors(s.view, j.vehicle, s.measurement, s.now_ns, s.plan);
            let accused = errors.is_some_and(|e| s.slots.accuses(e));
            if subsample {
                // Definition 1 on the slot: j left it while k's heading did not change (a j that
                // cannot keep up with a k that leaves is not the one who left).
                let leaving = self.leaving(j.vehicle, errors, s.now_ns, far_m);
                let t_dc = s.slots.t_dc_ns(s.view);
                let k_confirm = s.rt.dnfd_settings.k_confirm;
                self.j_leaving = accused
                    && leaving
                    && ev.k.log.constant_over(
                        s.now_ns,
                        t_dc,
                        10 * s.rt.tn_ns,
                        k_confirm,
                        Reading::Window,
                        0.0,
                    ) == Some(false);
            }
            self.j_accused_in_range = out_of_range && accused;
            self.j_gross = self.j_accused_in_range && errors.is_some_and(|e| gross(e.0, far_m));
        } else {
            self.j_accused_in_range = false;
            self.j_gross = false;
        }
        let far = s.gates.self_ok && rel.is_some() && (self.j_accused_in_range || self.j_leaving);
        // A departure that no re-attachment's transient reaches passes the hold, as a loss
        // does ([`gross`]).
        let gross = far && self.j_gross;
        self.missing = if rel.is_none() || (far && (!s.gates.held || gross)) { self.missing + 1 } else { 0 };
        (s.gates.started && self.missing >= prox.missing_samples).then_some(Claim {
            suspect: j.vehicle,
            score: f64::from(self.missing),
            loss: rel.is_none() || (gross && s.gates.held),
        })
    }

    fn hold(&mut self) {
        self.missing = 0;
        for watch in self.followers.values_mut() {
            watch.missing = 0;
        }
    }

    fn clone_box(&self) -> Box<dyn FaultDetector> {
        Box::new(self.clone())
    }
}
