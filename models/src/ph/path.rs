//! Multi-segment PH paths through waypoint poses, flyability, and the time law x*(t), y*(t).
//!
//! Consecutive segments share a pose (position and heading), so a path is G1 (tangent direction
//! continuous). The tangent magnitude of each segment, `k · |chord|` (docs/model-reference.md A15), is either
//! given or tuned: over a grid of k in [0.5, 2.5], the interpolant with the smallest max |κ|,
//! which must not exceed κ_max = a_lat,max / V² (docs/model-reference.md §4.3).

use core::fmt;

use super::complex::C64;
use super::quintic::{PhQuintic, Pose, hermite};

/// Tangent scales tried when tuning: 0.5, 0.55, ..., 2.5.
pub const TANGENT_SCALES: [f64; 41] = {
    let mut k = [0.0; 41];
    let mut i = 0;
    while i < 41 {
        k[i] = 0.5 + 0.05 * i as f64;
        i += 1;
    }
    k
};

/// Why a path cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum PhError {
    /// Fewer than two poses.
    TooFewPoses(usize),
    /// Two consecutive poses at the same position.
    ZeroChord {
        /// The segment (0-based), between poses `segment` and `segment + 1`.
        segment: usize,
    },
    /// No tangent scale brings the segment's max |κ| within the bound.
    NotFlyable {
        /// The segment (0-based).
        segment: usize,
        /// The smallest max |κ| any tried tangent scale gave, 1/m.
        kappa_best_per_m: f64,
        /// The bound it had to respect, 1/m.
        kappa_max_per_m: f64,
        /// The tangent scale that gave `kappa_best_per_m`.
        tangent_scale: f64,
    },
}

impl fmt::Display for PhError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PhError::TooFewPoses(n) => write!(f, "a path needs at least 2 poses, got {n}"),
            PhError::ZeroChord { segment } => {
                write!(f, "segment {segment}: its two poses are at the same position")
            }
            PhError::NotFlyable { segment, kappa_best_per_m, kappa_max_per_m, tangent_scale } => write!(
                f,
                "segment {segment}: no tangent scale in [0.5, 2.5] meets κ_max = {kappa_max_per_m:.4} 1/m \
                 (best max|κ| = {kappa_best_per_m:.4} 1/m at k = {tangent_scale:.2})"
            ),
        }
    }
}

impl std::error::Error for PhError {}

/// How to choose each segment's tangent magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tangents {
    /// |r'(0)| = |r'(1)| = k · |chord| for every segment.
    Fixed(f64),
    /// Per segment, the k that minimises max |κ|, which must be ≤ the bound (1/m).
    Tuned {
        /// κ_max, 1/m.
        kappa_max_per_m: f64,
    },
}

/// A G1 path of PH quintic segments.
#[derive(Clone, Debug, PartialEq)]
pub struct PhPath {
    /// The segments, in order.
    pub segments: Vec<PhQuintic>,
    /// The tangent scale each segment was built with.
    pub tangent_scales: Vec<f64>,
    /// Arc length at the start of each segment, and the total at the end.
    pub cumulative_m: Vec<f64>,
    /// Whether the last segment returns to the first pose.
    pub closed: bool,
}

/// One segment between two poses.
pub fn segment(a: Pose, b: Pose, index: usize, tangents: Tangents) -> Result<(PhQuintic, f64), PhError> {
    if (b.pos - a.pos).abs() <= 1e-9 {
        return Err(PhError::ZeroChord { segment: index });
    }
    match tangents {
        Tangents::Fixed(k) => Ok((hermite(a, b, k, k), k)),
        Tangents::Tuned { kappa_max_per_m } => {
            let mut best: Option<(f64, f64, PhQuintic)> = None;
            for k in TANGENT_SCALES {
                let q = hermite(a, b, k, k);
                let km = q.curvature_max();
                if best.as_ref().is_none_or(|(bk, _, _)| km < *bk) {
                    best = Some((km, k, q));
                }
            }
            let (km, k, q) = best.expect("a non-empty grid");
            if km <= kappa_max_per_m {
                Ok((q, k))
            } else {
                Err(PhError::NotFlyable {
                    segment: index,
                    kappa_best_per_m: km,
                    kappa_max_per_m,
                    tangent_scale: k,
                })
            }
        }
    }
}

impl PhPath {
    /// A path made of given segments (consecutive ones must join).
    pub fn from_segments(segments: Vec<PhQuintic>, closed: bool) -> PhPath {
        let mut cumulative_m = vec![0.0];
        let mut tangent_scales = Vec::with_capacity(segments.len());
        for q in &segments {
            cumulative_m.push(cumulative_m[cumulative_m.len() - 1] + q.length());
            tangent_scales.push(q.speed(0.0) / (q.position(1.0) - q.p0).abs());
        }
        PhPath { segments, tangent_scales, cumulative_m, closed }
    }

    /// The pose at the start of each segment, and (open paths) the end pose of the last.
    pub fn poses(&self) -> Vec<Pose> {
        let mut poses: Vec<Pose> =
            self.segments.iter().map(|q| Pose { pos: q.p0, heading_rad: q.tangent(0.0).arg() }).collect();
        if !self.closed
            && let Some(q) = self.segments.last()
        {
            poses.push(Pose { pos: q.position(1.0), heading_rad: q.tangent(1.0).arg() });
        }
        poses
    }

    /// A path through `poses` (closed: back to the first).
    pub fn through(poses: &[Pose], closed: bool, tangents: Tangents) -> Result<PhPath, PhError> {
        if poses.len() < 2 {
            return Err(PhError::TooFewPoses(poses.len()));
        }
        let n = poses.len();
        let count = if closed { n } else { n - 1 };
        let mut segments = Vec::with_capacity(count);
        let mut tangent_scales = Vec::with_capacity(count);
        let mut cumulative_m = vec![0.0];
        for i in 0..count {
            let (q, k) = segment(poses[i], poses[(i + 1) % n], i, tangents)?;
            cumulative_m.push(cumulative_m[i] + q.length());
            segments.push(q);
            tangent_scales.push(k);
        }
        Ok(PhPath { segments, tangent_scales, cumulative_m, closed })
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.cumulative_m[self.cumulative_m.len() - 1]
    }

    /// max |κ| over every segment, 1/m.
    pub fn curvature_max(&self) -> f64 {
        self.segments.iter().map(PhQuintic::curvature_max).fold(0.0, f64::max)
    }

    /// Σ of the segments' absolute rotation indices.
    pub fn abs_rotation_index(&self) -> f64 {
        self.segments.iter().map(PhQuintic::abs_rotation_index).sum()
    }

    /// The segment and its parameter at arc length `s` (wrapped on a closed path, clamped on an
    /// open one).
    pub fn locate(&self, s: f64) -> (usize, f64) {
        let total = self.length();
        let s = if self.closed { s.rem_euclid(total) } else { s.clamp(0.0, total) };
        let i = self.cumulative_m.partition_point(|c| *c <= s).clamp(1, self.segments.len()) - 1;
        (i, self.segments[i].parameter_at(s - self.cumulative_m[i]))
    }

    /// Position at arc length `s`, m.
    pub fn position_at(&self, s: f64) -> C64 {
        let (i, t) = self.locate(s);
        self.segments[i].position(t)
    }

    /// Unit tangent at arc length `s`.
    pub fn tangent_at(&self, s: f64) -> C64 {
        let (i, t) = self.locate(s);
        self.segments[i].tangent(t)
    }

    /// Points every `step_m` along the path, for drawing and clearance checks.
    pub fn sample(&self, step_m: f64) -> Vec<C64> {
        let n = (self.length() / step_m).ceil().max(1.0) as usize;
        (0..=n).map(|i| self.position_at(self.length() * i as f64 / n as f64)).collect()
    }
}

/// Poses of a rounded square (docs/model-reference.md §7.3, A16): four straight legs of length `straight_m`
/// joined by 90° PH corners whose chord runs between points `corner_m` before and after each
/// corner, counter-clockwise from `origin` heading +x. Flying it: [`PhPath::through`] with
/// `closed = true`.
pub fn rounded_square(origin: C64, straight_m: f64, corner_m: f64) -> Vec<Pose> {
    let mut poses = Vec::with_capacity(8);
    let mut at = origin;
    for side in 0..4 {
        let heading = side as f64 * core::f64::consts::FRAC_PI_2;
        let dir = C64::expi(heading);
        poses.push(Pose { pos: at, heading_rad: heading });
        let end = at + dir.scale(straight_m);
        poses.push(Pose { pos: end, heading_rad: heading });
        let next_dir = C64::expi(heading + core::f64::consts::FRAC_PI_2);
        at = end + dir.scale(corner_m) + next_dir.scale(corner_m);
    }
    poses
}

/// The reference along a path at constant speed from `start_s` (holding at the start before).
#[derive(Clone, Debug, PartialEq)]
pub struct PhReference {
    /// The path.
    pub path: PhPath,
    /// Speed along it, m/s.
    pub speed_mps: f64,
    /// Time it starts moving, s.
    pub start_s: f64,
    /// How its segments' tangents were chosen (re-plans use the same rule).
    pub tangents: Tangents,
    /// κ_max the path must respect, 1/m.
    pub kappa_max_per_m: f64,
}

impl PhReference {
    /// Position, m, and feed-forward velocity, m/s, at `t_s`: s* = V (t − t₀), then
    /// x* + i y* = r(t_u(s*)) and ẋ* + i ẏ* = V r'/|r'| (docs/model-reference.md §4.4). An open path ends
    /// at rest at its last point.
    pub fn sample(&self, t_s: f64) -> (C64, C64) {
        let s = (t_s - self.start_s).max(0.0) * self.speed_mps;
        let moving = t_s > self.start_s && (self.path.closed || s < self.path.length());
        let pos = self.path.position_at(s);
        let vel = if moving { self.path.tangent_at(s).scale(self.speed_mps) } else { C64::default() };
        (pos, vel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rounded_square_is_c1_at_every_joint_and_flyable_at_0_8_mps() {
        let kappa_max = 0.36 / (0.8 * 0.8);
        let poses = rounded_square(C64::new(0.0, 0.0), 80.0, 8.0);
        let path = PhPath::through(&poses, true, Tangents::Tuned { kappa_max_per_m: kappa_max }).unwrap();
        assert_eq!(path.segments.len(), 8);
        for i in 0..8 {
            let (a, b) = (&path.segments[i], &path.segments[(i + 1) % 8]);
            assert!((a.position(1.0) - b.position(0.0)).abs() < 1e-9, "joint {i} position");
            assert!((a.tangent(1.0) - b.tangent(0.0)).abs() < 1e-9, "joint {i} tangent");
        }
        assert!(path.curvature_max() <= kappa_max, "{}", path.curvature_max());
        // The straights are straight.
        assert!(path.segments[0].curvature_max() < 1e-9);
    }

    #[test]
    fn an_impossible_turn_is_an_explicit_error() {
        let a = Pose { pos: C64::new(0.0, 0.0), heading_rad: 0.0 };
        let b = Pose { pos: C64::new(0.0, 2.0), heading_rad: core::f64::consts::PI };
        let e = PhPath::through(&[a, b], false, Tangents::Tuned { kappa_max_per_m: 0.56 }).unwrap_err();
        assert!(matches!(e, PhError::NotFlyable { segment: 0, .. }), "{e:?}");
        assert!(e.to_string().contains("no tangent scale"), "{e}");
    }

    #[test]
    fn the_time_law_moves_at_constant_speed_along_the_path() {
        let poses = rounded_square(C64::new(0.0, 0.0), 80.0, 8.0);
        let path = PhPath::through(&poses, true, Tangents::Fixed(1.25)).unwrap();
        let r = PhReference {
            path,
            speed_mps: 0.8,
            start_s: 10.0,
            tangents: Tangents::Fixed(1.25),
            kappa_max_per_m: 1.0,
        };
        let (p0, v0) = r.sample(0.0);
        assert_eq!((p0, v0), (C64::new(0.0, 0.0), C64::default()));
        // Along a straight: exactly V (t − t0) from the start.
        let (p, v) = r.sample(60.0);
        assert!((p - C64::new(40.0, 0.0)).abs() < 1e-9, "{p:?}");
        assert!((v - C64::new(0.8, 0.0)).abs() < 1e-9);
        // Arc length between samples one second apart is V · 1 s everywhere, corners included.
        for k in 0..400 {
            let t = 10.0 + k as f64;
            let s = |t: f64| (t - 10.0) * 0.8;
            let (i, u) = r.path.locate(s(t));
            let arc = r.path.cumulative_m[i] + r.path.segments[i].arclength(u);
            assert!((arc - s(t).rem_euclid(r.path.length())).abs() < 1e-9, "t = {t}");
        }
    }
}
