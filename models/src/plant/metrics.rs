//! The formation figures the plant accumulates from the truth at every sample: spacing error,
//! closest approach (with its time and pair), and how re-attached followers settle.
//!
//! Healthy means neither lost nor faulty (a faulty vehicle is not part of the formation);
//! separations count between healthy vehicles at least [`SEPARATION_ALTITUDE_M`] up.

use crate::airship::dynamics::{X, Y, Z};

use super::Vehicle;

/// Altitude a vehicle must have for its separations to count in `min_separation_m`, m.
pub const SEPARATION_ALTITUDE_M: f64 = 1.0;

/// Within this distance of its commanded altitude a vehicle has taken off, m.
pub const TAKEOFF_TOLERANCE_M: f64 = 0.5;

/// Spacing error below which a re-attached follower counts as settled, m.
pub const SETTLED_ERROR_M: f64 = 1.5;

/// How long the spacing error must stay below [`SETTLED_ERROR_M`] to count as settled, s.
pub const SETTLED_HOLD_S: f64 = 10.0;

/// A follower–leader pair whose spacing is scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpacingPair {
    /// Follower index.
    pub follower: u32,
    /// Index of the vehicle it follows.
    pub leader: u32,
    /// Prescribed range ρ*, m.
    pub range_m: f64,
}

/// Formation figures accumulated from the truth at every sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Samples before this time are the initial transient and not scored, s.
    pub from_s: f64,
    spacing_sq_sum_m2: f64,
    spacing_count: u64,
    /// Smallest distance between two healthy airborne vehicles so far, m (∞ if none).
    pub min_separation_m: f64,
    /// When it was reached (the first sample that reached it), s.
    pub min_separation_time_s: Option<f64>,
    /// The pair that reached it, by index, lower first.
    pub min_separation_pair: Option<[u32; 2]>,
    /// The same since the first re-attachment (None before it).
    pub min_separation_after_reconfiguration_m: Option<f64>,
}

impl Metrics {
    /// Nothing scored yet; samples count from `from_s`.
    pub fn new(from_s: f64) -> Metrics {
        Metrics {
            from_s,
            spacing_sq_sum_m2: 0.0,
            spacing_count: 0,
            min_separation_m: f64::INFINITY,
            min_separation_time_s: None,
            min_separation_pair: None,
            min_separation_after_reconfiguration_m: None,
        }
    }

    /// RMS over healthy followers and samples after the transient of |distance| − ρ*, m.
    pub fn spacing_error_rms_m(&self) -> Option<f64> {
        (self.spacing_count > 0).then(|| (self.spacing_sq_sum_m2 / self.spacing_count as f64).sqrt())
    }
}

/// A re-attached follower's spacing after its re-attachment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReattachTrack {
    /// Follower index.
    pub vehicle: u32,
    /// New leader index (None: it leads).
    pub leader: Option<u32>,
    /// New range, m.
    pub range_m: f64,
    /// When, s.
    pub at_s: f64,
    /// Start of the current run of samples with | |distance| − ρ* | < [`SETTLED_ERROR_M`], s.
    pub below_since_s: Option<f64>,
    /// Time from the re-attachment to the start of the first such run that lasted
    /// [`SETTLED_HOLD_S`], s.
    pub settled_after_s: Option<f64>,
    /// The spacing error at the last sample, m.
    pub error_m: Option<f64>,
}

/// What one sample adds to the figures.
pub(super) struct Scoring<'a> {
    pub vehicles: &'a [Vehicle],
    pub healthy: &'a [bool],
    pub pairs: &'a [SpacingPair],
    pub order: &'a mut Vec<u32>,
}

impl Scoring<'_> {
    /// Updates `m` and `reattached` with the truth at `now_s`.
    pub fn update(self, m: &mut Metrics, reattached: &mut [ReattachTrack], now_s: f64) {
        let Scoring { vehicles: vs, healthy, pairs, order } = self;
        for t in reattached {
            let Some(l) = t.leader else { continue };
            let (f, l) = (&vs[t.vehicle as usize], &vs[l as usize]);
            let d = libm::hypot(l.state[X] - f.state[X], l.state[Y] - f.state[Y]);
            let e = (d - t.range_m).abs();
            t.error_m = Some(e);
            if e >= SETTLED_ERROR_M {
                t.below_since_s = None;
            } else {
                let since = *t.below_since_s.get_or_insert(now_s);
                if t.settled_after_s.is_none() && now_s - since >= SETTLED_HOLD_S {
                    t.settled_after_s = Some((since - t.at_s).max(0.0));
                }
            }
        }
        if now_s >= m.from_s {
            for p in pairs {
                let (f, l) = (&vs[p.follower as usize], &vs[p.leader as usize]);
                if healthy[p.follower as usize] && healthy[p.leader as usize] {
                    let d = libm::hypot(l.state[X] - f.state[X], l.state[Y] - f.state[Y]);
                    m.spacing_sq_sum_m2 += (d - p.range_m) * (d - p.range_m);
                    m.spacing_count += 1;
                }
            }
        }
        // Closest approach: a sweep along x over healthy airborne vehicles, stopping each scan
        // once the x gap alone exceeds the best distance so far.
        order.clear();
        order.extend(
            (0..vs.len() as u32)
                .filter(|&i| healthy[i as usize] && -vs[i as usize].state[Z] >= SEPARATION_ALTITUDE_M),
        );
        order.sort_by(|a, b| vs[*a as usize].state[X].total_cmp(&vs[*b as usize].state[X]).then(a.cmp(b)));
        let mut best = m.min_separation_m;
        let mut best_pair = None;
        // Since the first re-attachment: the current sample's own closest pair.
        let mut here = f64::INFINITY;
        let since_reconfiguration = m.min_separation_after_reconfiguration_m.is_some();
        for (k, &i) in order.iter().enumerate() {
            let a = &vs[i as usize].state;
            for &j in &order[k + 1..] {
                let b = &vs[j as usize].state;
                let dx = b[X] - a[X];
                if dx >= best && (!since_reconfiguration || dx >= here) {
                    break;
                }
                let d = (dx * dx + (b[Y] - a[Y]) * (b[Y] - a[Y]) + (b[Z] - a[Z]) * (b[Z] - a[Z])).sqrt();
                if d < best {
                    best = d;
                    best_pair = Some([i.min(j), i.max(j)]);
                }
                here = here.min(d);
            }
        }
        if let Some(a) = m.min_separation_after_reconfiguration_m.as_mut() {
            *a = a.min(here);
        }
        if best_pair.is_some() {
            m.min_separation_pair = best_pair;
            m.min_separation_time_s = Some(now_s);
        }
        m.min_separation_m = best;
    }
}
