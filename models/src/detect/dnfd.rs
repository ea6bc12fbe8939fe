//! DNFD's decision function, eqs. (15) and (8) (docs/model-reference.md §5.4, A12).
//!
//! Monitor i watches its leader j using two change tests: on its own heading ψ̂_i and on ψ̂_k,
//! the heading of j's leader k (received every T_n; node 0, the reference, when j leads):
//!
//! ```text
//! F(t) = 1  if H'_0(i) at t and H'_1(k) over all of [t − t_dc, t]   (i turned, k did not)
//!        or H'_1(i) at t and H'_0(k) over all of [t − t_dc, t]      (k turned, i did not)
//! F(t) = 0  otherwise, and whenever k's decisions over the window are mixed, missing, or more
//!           than `gap_ns` apart (network gaps freeze the test)
//! ```
//!
//! "H'_1(k) over all of [t − t_dc, t]" reads each of k's decisions at the window's false-alarm
//! probability (`dnfd.k_window_p_f`; [`Reading::Window`]), "H'_0(k) over all of it" at the
//! test's ([`Reading::Test`]). By default the two are the same, the test's p_F (the paper's rule);
//! the Bonferroni p_F / M over the window's M decisions was measured and not kept.
//!
//! j is declared faulty (H_1, eq. (8)) after F = 1 on `confirm` consecutive evaluations.
//! Additions to the paper (docs/detection.md): F is 0 unless the monitor measures j out of its
//! slot, against a third vehicle, by more than it is out of its own (`monitor.rs`,
//! `leaves_slot`): a vehicle that cannot follow is the suspect of its own change, not its
//! leader; and both tests run on headings relative to the plan (a planned turn is no change).

use std::collections::VecDeque;

/// One of k's decisions: when, and whether its heading had changed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// Evaluation time, ns.
    pub t_ns: u64,
    /// H'_0 (changed).
    pub changed: bool,
    /// H'_0 at the window's false-alarm probability too (`dnfd.k_window_p_f`): the evidence of
    /// a change that a claim "k did not change over all of t_dc" must not ignore. Equal to
    /// `changed` under the paper's rule.
    pub strong: bool,
    /// The size of the change k's test saw, rad ([`ChangeEval::shift_rad`](super::change::ChangeEval)).
    pub shift_rad: f64,
    /// k said, in the packet of this decision, that it was out of its own slot (by
    /// `dnfd.slot_error_m` or more, its eq. (2) error): then every change of k counts whatever
    /// its size, since k's word can only withhold an accusation, never make one.
    pub k_out: bool,
}

/// Which of k's readings a window is judged on: "changed" at one test's p_F, or the strong
/// reading at the window's (`Decision::strong`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    /// Each decision at the test's p_F (the paper's).
    Test,
    /// Each decision at the window's p_F.
    Window,
}

/// Time-stamped decisions of k's test, covering the last t_dc.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DecisionLog {
    log: VecDeque<Decision>,
}

impl DecisionLog {
    /// Appends a decision and forgets what is older than `keep_ns` before it.
    pub fn push(&mut self, d: Decision, keep_ns: u64) {
        self.log.push_back(d);
        while self.log.front().is_some_and(|o| d.t_ns - o.t_ns > keep_ns) {
            self.log.pop_front();
        }
    }

    /// Forgets every decision.
    pub fn clear(&mut self) {
        self.log.clear();
    }

    /// k's decision held constant over all of [t − t_dc, t], with no two consecutive decisions
    /// (nor the window's ends) more than `gap_ns` apart: `Some(changed)`; otherwise `None`. A run
    /// of "changed" shorter than `persist` consecutive decisions (counted over the whole log, so
    /// a run that began before the window counts whole) reads as "unchanged": the change test's
    /// own false alarms are not a change of k that could explain the monitor's (`persist` = 1:
    /// the paper's rule).
    /// `reading` says which of each decision's readings counts.
    ///
    /// A "changed" of k smaller than `explains_rad` (the size of k's change, `shift_rad`) reads
    /// as "unchanged", unless k said it was out of its slot (`k_out`) (`dnfd.k_explains_ratio`;
    /// 0: the paper's rule).
    #[allow(clippy::too_many_arguments)] // the window, its gaps and the three readings of k
    pub fn constant_over(
        &self,
        t_ns: u64,
        t_dc_ns: u64,
        gap_ns: u64,
        persist: u32,
        reading: Reading,
        explains_rad: f64,
    ) -> Option<bool> {
        let read = move |d: Decision| {
            let d = match reading {
                Reading::Test => d,
                Reading::Window => Decision { changed: d.strong, ..d },
            };
            Decision { changed: d.changed && (d.k_out || d.shift_rad >= explains_rad), ..d }
        };
        if persist <= 1 {
            return constant_in(self.log.iter().copied().map(read), t_ns, t_dc_ns, gap_ns);
        }
        constant_in(self.persistent(persist, read).into_iter(), t_ns, t_dc_ns, gap_ns)
    }

    /// The log, read by `read`, with every run of "changed" shorter than `persist` decisions
    /// read as unchanged.
    fn persistent(&self, persist: u32, read: impl Fn(Decision) -> Decision) -> Vec<Decision> {
        let mut out: Vec<Decision> = self.log.iter().copied().map(read).collect();
        let mut start = 0;
        while start < out.len() {
            let value = out[start].changed;
            let end = (start..out.len()).find(|&i| out[i].changed != value).unwrap_or(out.len());
            if value && ((end - start) as u64) < u64::from(persist) {
                out[start..end].iter_mut().for_each(|d| d.changed = false);
            }
            start = end;
        }
        out
    }
}

/// [`DecisionLog::constant_over`] on the decisions `log`, oldest first.
fn constant_in(log: impl Iterator<Item = Decision>, t_ns: u64, t_dc_ns: u64, gap_ns: u64) -> Option<bool> {
    let from = t_ns.checked_sub(t_dc_ns)?;
    let mut inside = log.filter(|d| d.t_ns >= from && d.t_ns <= t_ns);
    let first = inside.next()?;
    if first.t_ns - from > gap_ns {
        return None;
    }
    let mut last = first;
    for d in inside {
        if d.changed != first.changed || d.t_ns - last.t_ns > gap_ns {
            return None;
        }
        last = d;
    }
    (t_ns - last.t_ns <= gap_ns).then_some(first.changed)
}

/// Eq. (15): F from i's decision now and k's decisions over the window.
pub fn decision_function(i_changed: bool, k_constant: Option<bool>) -> bool {
    match k_constant {
        Some(k_changed) => i_changed != k_changed,
        None => false,
    }
}

/// The confirmation count: j is declared faulty after `needed` consecutive F = 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Confirmation {
    run: u32,
}

impl Confirmation {
    /// One evaluation of F; true once the run of F = 1 reaches `needed`.
    pub fn update(&mut self, f: bool, needed: u32) -> bool {
        self.run = if f { self.run + 1 } else { 0 };
        self.run >= needed
    }

    /// Starts counting again.
    pub fn reset(&mut self) {
        self.run = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    #[test]
    fn f_is_label_swap_invariant_and_zero_when_undefined() {
        for i in [false, true] {
            for k in [false, true] {
                assert_eq!(decision_function(i, Some(k)), decision_function(!i, Some(!k)));
            }
            assert!(!decision_function(i, None));
        }
        assert!(decision_function(true, Some(false)));
        assert!(decision_function(false, Some(true)));
        assert!(!decision_function(true, Some(true)));
    }

    #[test]
    fn k_must_be_constant_and_present_over_the_whole_window() {
        let mut log = DecisionLog::default();
        for t in 0..=20u64 {
            log.push(
                Decision { t_ns: t * S / 2, changed: false, strong: false, shift_rad: 0.0, k_out: false },
                30 * S,
            );
        }
        assert_eq!(log.constant_over(10 * S, 10 * S, S, 1, Reading::Test, 0.0), Some(false));
        // Window reaching before the first decision.
        assert_eq!(log.constant_over(10 * S, 11 * S, S, 1, Reading::Test, 0.0), None);
        // A gap of 2 s.
        let mut gap = DecisionLog::default();
        for t in [0, 1, 2, 3, 5, 6, 7, 8, 9, 10] {
            gap.push(
                Decision { t_ns: t * S, changed: false, strong: false, shift_rad: 0.0, k_out: false },
                30 * S,
            );
        }
        assert_eq!(gap.constant_over(10 * S, 9 * S, S, 1, Reading::Test, 0.0), None);
        assert_eq!(gap.constant_over(10 * S, 5 * S, S, 1, Reading::Test, 0.0), Some(false));
        // Mixed decisions.
        log.push(
            Decision { t_ns: 11 * S, changed: true, strong: true, shift_rad: 0.0, k_out: false },
            30 * S,
        );
        assert_eq!(log.constant_over(11 * S, 5 * S, S, 1, Reading::Test, 0.0), None);
    }

    #[test]
    fn a_flicker_of_k_shorter_than_the_persistence_is_no_change_of_k() {
        // k's decisions every 0.5 s over 20 s, "changed" once at 5 s (one decision): with the
        // paper's rule (persist 1) the window is mixed, with persist 3 it is unchanged.
        let mut log = DecisionLog::default();
        for t in 0..=40u64 {
            log.push(
                Decision { t_ns: t * S / 2, changed: t == 10, strong: t == 10, shift_rad: 0.0, k_out: false },
                30 * S,
            );
        }
        assert_eq!(log.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.0), None);
        assert_eq!(log.constant_over(20 * S, 18 * S, S, 3, Reading::Test, 0.0), Some(false));
        // Three consecutive "changed" (1.5 s) is a change of k: the window is mixed.
        let mut real = DecisionLog::default();
        for t in 0..=40u64 {
            real.push(
                Decision {
                    t_ns: t * S / 2,
                    changed: (10..13).contains(&t),
                    strong: (10..13).contains(&t),
                    shift_rad: 0.0,
                    k_out: false,
                },
                30 * S,
            );
        }
        assert_eq!(real.constant_over(20 * S, 18 * S, S, 3, Reading::Test, 0.0), None);
        // A run that began before the window counts whole: its last decision inside is still
        // part of a change of k.
        assert_eq!(real.constant_over(20 * S, 14 * S, S, 3, Reading::Test, 0.0), None);
        assert_eq!(real.constant_over(20 * S, 13 * S, S, 3, Reading::Test, 0.0), Some(false));
    }

    #[test]
    fn the_claim_that_k_did_not_change_reads_k_at_the_windows_threshold() {
        // k's decisions every 0.5 s over 20 s; at 5 s one decision said "changed" at the test's
        // p_F but not at the window's (weak), and one at 8 s at both (strong).
        let weak = |strong_at: Option<u64>| {
            let mut log = DecisionLog::default();
            for t in 0..=40u64 {
                let changed = t == 10 || Some(t) == strong_at;
                log.push(
                    Decision {
                        t_ns: t * S / 2,
                        changed,
                        strong: Some(t) == strong_at,
                        shift_rad: 0.0,
                        k_out: false,
                    },
                    30 * S,
                );
            }
            log
        };
        let log = weak(None);
        assert_eq!(
            log.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.0),
            None,
            "the paper's reading: mixed"
        );
        assert_eq!(
            log.constant_over(20 * S, 18 * S, S, 1, Reading::Window, 0.0),
            Some(false),
            "no strong change"
        );
        let log = weak(Some(16));
        assert_eq!(
            log.constant_over(20 * S, 18 * S, S, 1, Reading::Window, 0.0),
            None,
            "a strong change vetoes"
        );
        // "k changed over all of the window" needs every decision changed at the test's p_F.
        let mut all = DecisionLog::default();
        for t in 0..=40u64 {
            all.push(
                Decision { t_ns: t * S / 2, changed: true, strong: t % 2 == 0, shift_rad: 0.0, k_out: false },
                30 * S,
            );
        }
        assert_eq!(all.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.0), Some(true));
        assert_eq!(all.constant_over(20 * S, 18 * S, S, 1, Reading::Window, 0.0), None);
    }

    #[test]
    fn a_change_of_k_smaller_than_the_part_asked_of_it_is_no_change_of_k() {
        // k's test said "changed" at 5 s, with its heading 3° off; the monitor's own moved 20°.
        let mut log = DecisionLog::default();
        for t in 0..=40u64 {
            let changed = t == 10;
            let shift_rad = if changed { 3f64.to_radians() } else { 0.5f64.to_radians() };
            log.push(Decision { t_ns: t * S / 2, changed, strong: changed, shift_rad, k_out: false }, 30 * S);
        }
        let own = 20f64.to_radians();
        assert_eq!(
            log.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.0),
            None,
            "the paper's rule: a veto"
        );
        // Asked for a tenth of the monitor's move (2°), k's 3° explains it: still a veto.
        assert_eq!(log.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.1 * own), None);
        // Asked for a quarter (5°), k's 3° explains nothing: k did not change.
        assert_eq!(log.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.25 * own), Some(false));
        // Unless k said it was out of its slot: then its change counts whatever its size.
        let mut out = DecisionLog::default();
        for t in 0..=40u64 {
            let changed = t == 10;
            let shift_rad = if changed { 3f64.to_radians() } else { 0.5f64.to_radians() };
            out.push(
                Decision { t_ns: t * S / 2, changed, strong: changed, shift_rad, k_out: changed },
                30 * S,
            );
        }
        assert_eq!(out.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.25 * own), None);
        // A change of k over all of the window is still one, however small, when nothing is asked.
        let mut all = DecisionLog::default();
        for t in 0..=40u64 {
            all.push(
                Decision { t_ns: t * S / 2, changed: true, strong: true, shift_rad: 0.01, k_out: false },
                30 * S,
            );
        }
        assert_eq!(all.constant_over(20 * S, 18 * S, S, 1, Reading::Test, 0.0), Some(true));
    }

    #[test]
    fn confirmation_needs_a_run() {
        let mut c = Confirmation::default();
        assert!(!c.update(true, 3));
        assert!(!c.update(true, 3));
        assert!(!c.update(false, 3));
        assert!(!c.update(true, 3));
        assert!(!c.update(true, 3));
        assert!(c.update(true, 3));
    }
}
