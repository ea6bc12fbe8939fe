//! Threat avoidance by an intermediate waypoint on the safety circle (Fig. 2; docs/model-reference.md §4.5,
//! A17), made algorithmic.
//!
//! For a segment from pose A to pose B whose nominal PH curve enters the threat disc (centre C,
//! radius R_T):
//! 1. find the entry and exit points X₁, X₂ (dense sampling of |r(t) − C| − R_T, then bisection);
//! 2. pass on the side opposite C relative to the chord X₁→X₂ (`Im(conj(X₂ − X₁)(C − X₁)) > 0`
//!    puts C on the left: pass right);
//! 3. put M on the safety circle (radius R_s = R_T + margin) on that side, where the
//!    perpendicular bisector of X₁X₂ (through C) cuts it, heading parallel to X₁→X₂;
//! 4. re-plan r₁ = PH(A → M) and r₂ = PH(M → B), and verify that both keep out of the disc and
//!    within κ_max;
//! 5. failing that, try M rotated about C by ±20°, ±40°, ±60° and margins ×1.5 and ×2, in that
//!    fixed order, and return [`AvoidError`] when nothing is flyable.
//!
//! Several threats are handled in order, each on the segments the previous ones produced; at the
//! end every segment is checked against every threat.

use core::fmt;

use engine::SimDuration;

use super::complex::C64;
use super::path::{PhError, PhPath, PhReference, Tangents, segment};
use super::quintic::{PhQuintic, Pose, hermite};

/// A threat and when it appears.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThreatEvent {
    /// Appearance time.
    pub at: SimDuration,
    /// The disc.
    pub threat: Threat,
}

/// Samples per segment for entry/exit and clearance.
const SAMPLES: usize = 1000;

/// A threat: a disc to keep out of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Threat {
    /// Centre, m.
    pub centre: C64,
    /// Radius R_T, m.
    pub radius_m: f64,
}

/// Why no flyable path avoids the threats.
#[derive(Clone, Debug, PartialEq)]
pub enum AvoidError {
    /// A segment's end pose lies inside a threat.
    EndpointInside {
        /// The threat (index in the list given).
        threat: usize,
    },
    /// No safety-circle waypoint gives a clear and flyable detour.
    NoFlyablePath {
        /// The threat (index in the list given).
        threat: usize,
        /// Why the last candidate detour failed, if it failed to be built at all.
        last: Option<PhError>,
    },
    /// The finished path enters this threat (a detour around another one crosses it).
    Conflict {
        /// The threat (index in the list given).
        threat: usize,
    },
}

impl fmt::Display for AvoidError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AvoidError::EndpointInside { threat } => write!(f, "threat {threat}: a waypoint lies inside it"),
            AvoidError::NoFlyablePath { threat, last } => {
                write!(f, "threat {threat}: no safety-circle waypoint gives a clear, flyable detour")?;
                if let Some(e) = last {
                    write!(f, " (last try: {e})")?;
                }
                Ok(())
            }
            AvoidError::Conflict { threat } => {
                write!(f, "threat {threat}: a detour around another threat enters it")
            }
        }
    }
}

impl std::error::Error for AvoidError {}

/// The smallest distance from a segment to the threat's centre minus its radius, m (≥ 0: clear).
pub fn clearance(q: &PhQuintic, threat: &Threat) -> f64 {
    let d = |t: f64| (q.position(t) - threat.centre).abs();
    let (mut best_i, mut best) = (0, f64::INFINITY);
    for i in 0..=SAMPLES {
        let v = d(i as f64 / SAMPLES as f64);
        if v < best {
            best = v;
            best_i = i;
        }
    }
    let (mut a, mut b) =
        (best_i.saturating_sub(1) as f64 / SAMPLES as f64, (best_i + 1).min(SAMPLES) as f64 / SAMPLES as f64);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (c, e) = (b - g * (b - a), a + g * (b - a));
        if d(c) < d(e) {
            b = e;
        } else {
            a = c;
        }
    }
    best.min(d(0.5 * (a + b))) - threat.radius_m
}

/// The first entry and last exit parameters of a segment into a threat disc, if it enters.
pub fn crossing(q: &PhQuintic, threat: &Threat) -> Option<(f64, f64)> {
    let inside = |t: f64| (q.position(t) - threat.centre).abs() < threat.radius_m;
    let ts: Vec<f64> = (0..=SAMPLES).map(|i| i as f64 / SAMPLES as f64).collect();
    let first = ts.iter().position(|t| inside(*t))?;
    let last = ts.iter().rposition(|t| inside(*t))?;
    let refine = |mut out: f64, mut inn: f64| {
        for _ in 0..60 {
            let m = 0.5 * (out + inn);
            if inside(m) {
                inn = m;
            } else {
                out = m;
            }
        }
        0.5 * (out + inn)
    };
    let t1 = if first == 0 { 0.0 } else { refine(ts[first - 1], ts[first]) };
    let t2 = if last == SAMPLES { 1.0 } else { refine(ts[last + 1], ts[last]) };
    Some((t1, t2))
}

/// Settings of the avoidance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Avoidance {
    /// R_s − R_T, m (default 2: docs/model-reference.md A17).
    pub margin_m: f64,
    /// κ_max of the detour, 1/m.
    pub kappa_max_per_m: f64,
    /// How the detour's tangents are chosen.
    pub tangents: Tangents,
}

fn flyable(parts: &[PhQuintic], threat: &Threat, kappa_max: f64) -> bool {
    parts.iter().all(|q| clearance(q, threat) >= 0.0 && q.curvature_max() <= kappa_max)
}

/// The detour of one segment A → B around one threat, or the nominal segment if it stays clear.
pub fn avoid_segment(
    a: Pose,
    b: Pose,
    threat: &Threat,
    index: usize,
    s: &Avoidance,
) -> Result<Vec<PhQuintic>, AvoidError> {
    let nominal = match s.tangents {
        Tangents::Fixed(k) => hermite(a, b, k, k),
        Tangents::Tuned { .. } => {
            segment(a, b, 0, s.tangents).map(|x| x.0).unwrap_or_else(|_| hermite(a, b, 1.25, 1.25))
        }
    };
    let Some((t1, t2)) = crossing(&nominal, threat) else { return Ok(vec![nominal]) };
    for p in [a.pos, b.pos] {
        if (p - threat.centre).abs() < threat.radius_m {
            return Err(AvoidError::EndpointInside { threat: index });
        }
    }
    let (x1, x2) = (nominal.position(t1), nominal.position(t2));
    let mut chord = x2 - x1;
    if chord.abs() < 1e-9 {
        chord = nominal.tangent(0.5 * (t1 + t2));
    }
    let dir = chord.scale(1.0 / chord.abs());
    let right = C64::new(dir.im, -dir.re);
    let side = (chord.conj() * (threat.centre - x1)).im;
    // C left of the chord (side > 0): pass right; otherwise left (ties: right).
    let normal = if side >= 0.0 { right } else { -right };
    let mut last = None;
    for scale in [1.0, 1.5, 2.0] {
        let rs = threat.radius_m + s.margin_m * scale;
        for deg in [0.0, 20.0, -20.0, 40.0, -40.0, 60.0, -60.0] {
            let rot = C64::expi(f64::to_radians(deg));
            let m = Pose { pos: threat.centre + (normal * rot).scale(rs), heading_rad: (dir * rot).arg() };
            let parts =
                segment(a, m, 0, s.tangents).and_then(|(q1, _)| Ok((q1, segment(m, b, 1, s.tangents)?.0)));
            match parts {
                Ok((q1, q2)) if flyable(&[q1, q2], threat, s.kappa_max_per_m) => return Ok(vec![q1, q2]),
                Ok(_) => {}
                Err(e) => last = Some(e),
            }
        }
    }
    Err(AvoidError::NoFlyablePath { threat: index, last })
}

/// The segments of a path through `poses` avoiding every threat, and whether any detour was made.
pub fn avoid_path(
    poses: &[Pose],
    closed: bool,
    threats: &[Threat],
    s: &Avoidance,
) -> Result<(Vec<PhQuintic>, bool), AvoidError> {
    let n = poses.len();
    let count = if closed { n } else { n.saturating_sub(1) };
    // Work on pose pairs: each detour inserts its waypoint M between the pair.
    let mut pairs: Vec<(Pose, Pose)> = (0..count).map(|i| (poses[i], poses[(i + 1) % n])).collect();
    let mut replanned = false;
    for (k, threat) in threats.iter().enumerate() {
        let mut next = Vec::with_capacity(pairs.len() + 1);
        for (a, b) in pairs {
            let parts = avoid_segment(a, b, threat, k, s)?;
            if parts.len() == 2 {
                replanned = true;
                let m = Pose { pos: parts[1].p0, heading_rad: parts[1].tangent(0.0).arg() };
                next.push((a, m));
                next.push((m, b));
            } else {
                next.push((a, b));
            }
        }
        pairs = next;
    }
    let mut segments = Vec::with_capacity(pairs.len());
    for (i, (a, b)) in pairs.iter().enumerate() {
        let q = match s.tangents {
            Tangents::Fixed(k) => hermite(*a, *b, k, k),
            Tangents::Tuned { .. } => {
                segment(*a, *b, i, s.tangents)
                    .map_err(|e| AvoidError::NoFlyablePath { threat: 0, last: Some(e) })?
                    .0
            }
        };
        segments.push(q);
    }
    for (k, threat) in threats.iter().enumerate() {
        if segments.iter().any(|q| clearance(q, threat) < 0.0) {
            return Err(AvoidError::Conflict { threat: k });
        }
    }
    Ok((segments, replanned))
}

/// Re-planning lives beside the avoidance it calls, so that `path.rs` needs nothing from here.
impl PhReference {
    /// A re-plan at `now_s` from the reference's current pose through the rest of its poses
    /// (a closed path loops back round to the current pose), around `threats`. Returns the new
    /// reference (moving from `now_s`) and whether any detour was needed.
    pub fn replanned(
        &self,
        now_s: f64,
        threats: &[Threat],
        margin_m: f64,
    ) -> Result<(PhReference, bool), AvoidError> {
        let s = (now_s - self.start_s).max(0.0) * self.speed_mps;
        let (seg, _) = self.path.locate(s);
        let here = Pose { pos: self.path.position_at(s), heading_rad: self.path.tangent_at(s).arg() };
        let old = self.path.poses();
        let n = self.path.segments.len();
        let mut poses = vec![here];
        if self.path.closed {
            // The end of the current segment, round the loop, to the start of the current one.
            poses.extend((1..=n).map(|k| old[(seg + k) % n]));
        } else {
            poses.extend(old[seg + 1..].iter().copied());
        }
        // Drop a next pose that coincides with the current one (a re-plan exactly at a joint).
        poses.dedup_by(|b, a| (b.pos - a.pos).abs() < 1e-6);
        let closed = self.path.closed;
        if poses.len() < 2 {
            return Ok((PhReference { start_s: now_s, ..self.clone() }, false));
        }
        let avoid = Avoidance { margin_m, kappa_max_per_m: self.kappa_max_per_m, tangents: self.tangents };
        let (segments, detoured) = avoid_path(&poses, closed, threats, &avoid)?;
        let path = PhPath::from_segments(segments, closed);
        Ok((PhReference { path, start_s: now_s, ..self.clone() }, detoured))
    }
}

/// One re-plan of a leader's reference around a threat that appeared (by the onboard computer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Replan {
    /// When, s.
    pub time_s: f64,
    /// The threat that caused it.
    pub threat: u32,
    /// Whether a detour was needed.
    pub detoured: bool,
    /// Whether a flyable path was found.
    pub ok: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn settings() -> Avoidance {
        Avoidance {
            margin_m: 2.0,
            kappa_max_per_m: 0.56,
            tangents: Tangents::Tuned { kappa_max_per_m: 0.56 },
        }
    }

    #[test]
    fn a_threat_on_a_straight_leg_is_passed_on_the_far_side() {
        let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: 0.0 };
        let b = Pose { pos: C64::new(100.0, 0.0), heading_rad: 0.0 };
        // Centre slightly left of the leg: pass right (negative y).
        let threat = Threat { centre: C64::new(50.0, 1.0), radius_m: 8.0 };
        let parts = avoid_segment(a, b, &threat, 0, &settings()).unwrap();
        assert_eq!(parts.len(), 2);
        let m = parts[1].p0;
        assert!(m.im < -8.0, "waypoint {m:?} should be on the right");
        for q in &parts {
            assert!(clearance(q, &threat) >= 0.0);
            assert!(q.curvature_max() <= 0.56);
        }
    }

    #[test]
    fn a_segment_that_stays_clear_is_kept() {
        let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: 0.0 };
        let b = Pose { pos: C64::new(100.0, 0.0), heading_rad: 0.0 };
        let threat = Threat { centre: C64::new(50.0, 20.0), radius_m: 8.0 };
        assert_eq!(avoid_segment(a, b, &threat, 0, &settings()).unwrap().len(), 1);
    }

    #[test]
    fn a_waypoint_inside_a_threat_is_an_error() {
        let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: 0.0 };
        let b = Pose { pos: C64::new(30.0, 0.0), heading_rad: 0.0 };
        let threat = Threat { centre: C64::new(28.0, 0.0), radius_m: 5.0 };
        assert_eq!(
            avoid_segment(a, b, &threat, 3, &settings()),
            Err(AvoidError::EndpointInside { threat: 3 })
        );
    }

    /// The same draws as the property test, from a seeded stream: most of them must end in a
    /// detour, so the property above is not satisfied by errors alone.
    #[test]
    fn most_random_crossings_get_a_detour() {
        let mut r = engine::Stream::new(1, "test/threats");
        let (mut crossing_cases, mut detours, mut errors) = (0, 0, 0);
        for _ in 0..100 {
            let len = r.uniform_range(40.0, 150.0);
            let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: r.uniform_range(-0.5, 0.5) };
            let b = Pose {
                pos: C64::new(len, r.uniform_range(-20.0, 20.0)),
                heading_rad: r.uniform_range(-0.5, 0.5),
            };
            let radius = r.uniform_range(2.0, 12.0);
            let mid = a.pos + (b.pos - a.pos).scale(r.uniform_range(0.3, 0.7));
            let threat =
                Threat { centre: mid + C64::new(0.0, r.uniform_range(-0.9, 0.9) * radius), radius_m: radius };
            let nominal = segment(a, b, 0, settings().tangents)
                .map(|x| x.0)
                .unwrap_or_else(|_| hermite(a, b, 1.25, 1.25));
            if crossing(&nominal, &threat).is_none() {
                continue;
            }
            crossing_cases += 1;
            match avoid_segment(a, b, &threat, 0, &settings()) {
                Ok(parts) => {
                    assert_eq!(parts.len(), 2);
                    assert!(parts.iter().all(|q| clearance(q, &threat) >= 0.0));
                    detours += 1;
                }
                Err(_) => errors += 1,
            }
        }
        assert!(crossing_cases >= 50, "only {crossing_cases} of 100 random threats cross the nominal");
        assert!(
            detours * 10 >= crossing_cases * 9,
            "{detours} detours, {errors} errors of {crossing_cases} crossings"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(4),
            ..ProptestConfig::default()
        })]

        /// A random threat across a random nominal segment: the detour keeps out of the disc and
        /// within κ_max, or an explicit error comes back.
        #[test]
        fn detours_keep_clear_and_flyable_or_fail_explicitly(
            len in 40.0..150.0f64, lateral in -20.0..20.0f64, h0 in -0.5..0.5f64, h1 in -0.5..0.5f64,
            along in 0.3..0.7f64, offset in -0.9..0.9f64, radius in 2.0..12.0f64,
        ) {
            let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: h0 };
            let b = Pose { pos: C64::new(len, lateral), heading_rad: h1 };
            let mid = a.pos + (b.pos - a.pos).scale(along);
            let threat = Threat { centre: mid + C64::new(0.0, offset * radius), radius_m: radius };
            match avoid_segment(a, b, &threat, 0, &settings()) {
                Ok(parts) => {
                    for q in &parts {
                        prop_assert!(clearance(q, &threat) >= 0.0, "clearance {}", clearance(q, &threat));
                        if parts.len() == 2 {
                            prop_assert!(q.curvature_max() <= 0.56, "κ {}", q.curvature_max());
                        }
                    }
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
