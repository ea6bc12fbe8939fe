//! Leader references: the trajectory x*(t), y*(t) a formation leader tracks, with its velocity.
//!
//! [`Reference`] is the interface the controllers see: a PH path flown at constant speed (the
//! default in every shipped scenario) or a constant-speed polyline through waypoints (sharp
//! corners).

use crate::geom::Vec2;
use crate::ph::PhReference;

/// Where the reference is at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefSample {
    /// x*, y*, m.
    pub pos_m: Vec2,
    /// ẋ*, ẏ*, m/s.
    pub vel_mps: Vec2,
}

/// A polyline flown at constant speed from `start_s`; before it, the reference holds at the
/// first waypoint. An open polyline ends at its last waypoint; a closed one loops.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    points_m: Vec<Vec2>,
    /// Arc length at each point, m (closed: one more entry, the closing segment).
    cumulative_m: Vec<f64>,
    speed_mps: f64,
    start_s: f64,
    closed: bool,
}

impl Polyline {
    /// A polyline through `points_m` (≥ 2, no zero-length segment: validated by the scenario).
    pub fn new(points_m: Vec<Vec2>, speed_mps: f64, start_s: f64, closed: bool) -> Polyline {
        let mut cumulative_m = vec![0.0];
        let n = points_m.len();
        let segments = if closed { n } else { n - 1 };
        for i in 0..segments {
            let (a, b) = (points_m[i], points_m[(i + 1) % n]);
            let len = libm::hypot(b[0] - a[0], b[1] - a[1]);
            cumulative_m.push(cumulative_m[i] + len);
        }
        Polyline { points_m, cumulative_m, speed_mps, start_s, closed }
    }

    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.cumulative_m[self.cumulative_m.len() - 1]
    }

    fn sample(&self, t_s: f64) -> RefSample {
        let n = self.points_m.len();
        let travelled = (t_s - self.start_s).max(0.0) * self.speed_mps;
        let total = self.length_m();
        let s = if self.closed { travelled % total } else { travelled.min(total) };
        let moving = t_s > self.start_s && (self.closed || travelled < total);
        // The segment that contains arc length s (the last one at the very end).
        let seg = self.cumulative_m.partition_point(|c| *c <= s).clamp(1, self.cumulative_m.len() - 1) - 1;
        let (a, b) = (self.points_m[seg], self.points_m[(seg + 1) % n]);
        let len = self.cumulative_m[seg + 1] - self.cumulative_m[seg];
        let u = ((s - self.cumulative_m[seg]) / len).clamp(0.0, 1.0);
        let dir = (b - a) / len;
        let v = if moving { self.speed_mps } else { 0.0 };
        RefSample { pos_m: a + (b - a) * u, vel_mps: dir * v }
    }

    /// The leg (segment index) at `t_s`, the number of legs, and the distance travelled along
    /// the path, m (wrapped on a closed path, clamped on an open one).
    fn leg_at(&self, t_s: f64) -> (usize, usize, f64) {
        let travelled = (t_s - self.start_s).max(0.0) * self.speed_mps;
        let total = self.length_m();
        let s = if self.closed { travelled % total } else { travelled.min(total) };
        let seg = self.cumulative_m.partition_point(|c| *c <= s).clamp(1, self.cumulative_m.len() - 1) - 1;
        (seg, self.cumulative_m.len() - 1, travelled)
    }

    /// Direction of the first segment, rad.
    fn initial_heading_rad(&self) -> f64 {
        let (a, b) = (self.points_m[0], self.points_m[1]);
        libm::atan2(b[1] - a[1], b[0] - a[0])
    }
}

/// A leader reference.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Constant speed along straight segments.
    Polyline(Polyline),
    /// Constant speed along a G1 path of PH quintics (docs/model-reference.md §4.4).
    Ph(PhReference),
}

impl Reference {
    /// The reference a leader flies `delay_s` behind (a promoted or split-off leader keeping its
    /// slot along track): the sample at `now_s − delay_s`; while that is before the reference
    /// starts, the start pose moved back along the initial heading by V × (start − (now − delay)),
    /// at most V × delay, so that before the start it holds its slot behind the start pose instead
    /// of flying onto it (where the formation's leader waits) and moves off at the cruise speed
    /// with no jump when its slot's turn comes; and once an open reference has ended, the point
    /// `delay_s` before its end, so that it stops its slot short of the end (where the leader
    /// holds) instead of flying onto it (measured: a split's tail leader into vehicle 2 at T1).
    pub fn sample_behind(&self, now_s: f64, delay_s: f64) -> RefSample {
        if delay_s <= 0.0 {
            return self.sample(now_s);
        }
        let start = self.start_s();
        let speed = self.cruise_speed_mps();
        let end = if speed > 0.0 { start + self.length_m() / speed } else { f64::INFINITY };
        let open = end.is_finite() && {
            let v = self.sample(end + 1.0).vel_mps;
            v[0] == 0.0 && v[1] == 0.0
        };
        let t = if open && now_s > end { end - delay_s } else { now_s - delay_s };
        let mut r = self.sample(t);
        if open && now_s > end {
            r.vel_mps = Vec2::zeros();
        } else if t < start {
            let back_m = speed * (start - t).min(delay_s);
            let (s, c) = libm::sincos(self.initial_heading_rad());
            r.pos_m -= back_m * Vec2::new(c, s);
            if start - t < delay_s {
                r.vel_mps = speed * Vec2::new(c, s);
            }
        }
        r
    }

    /// The reference at time `t_s`.
    pub fn sample(&self, t_s: f64) -> RefSample {
        match self {
            Reference::Polyline(p) => p.sample(t_s),
            Reference::Ph(p) => {
                let (pos, vel) = p.sample(t_s);
                RefSample { pos_m: Vec2::new(pos.re, pos.im), vel_mps: Vec2::new(vel.re, vel.im) }
            }
        }
    }

    /// The heading the formation starts with (its offsets are laid out along it), rad.
    pub fn initial_heading_rad(&self) -> f64 {
        match self {
            Reference::Polyline(p) => p.initial_heading_rad(),
            Reference::Ph(p) => p.path.tangent_at(0.0).arg(),
        }
    }

    /// The planned course at `t_s`, rad: the direction of motion; at rest, the direction it last
    /// moved in after an open reference's end (where the formation holds, each vehicle keeping the
    /// heading it had), or the one it starts in before its start.
    pub fn course_at(&self, t_s: f64) -> f64 {
        let moving = |v: Vec2| (libm::hypot(v[0], v[1]) > 1e-9).then(|| libm::atan2(v[1], v[0]));
        if let Some(c) = moving(self.sample(t_s).vel_mps) {
            return c;
        }
        let (start, speed) = (self.start_s(), self.cruise_speed_mps());
        let end = if speed > 0.0 { start + self.length_m() / speed } else { start };
        let last = (t_s > start).then(|| moving(self.sample(end.min(t_s) - 1e-3).vel_mps)).flatten();
        last.unwrap_or_else(|| self.initial_heading_rad())
    }

    /// The speed it moves at once started, m/s.
    pub fn cruise_speed_mps(&self) -> f64 {
        match self {
            Reference::Polyline(p) => p.speed_mps,
            Reference::Ph(p) => p.speed_mps,
        }
    }

    /// The leg (segment index, 0-based) the reference is on at `t_s`, the number of legs, and
    /// the distance travelled since it started, m (laps included on a closed path).
    pub fn leg_at(&self, t_s: f64) -> (usize, usize, f64) {
        match self {
            Reference::Polyline(p) => p.leg_at(t_s),
            Reference::Ph(p) => {
                let travelled = (t_s - p.start_s).max(0.0) * p.speed_mps;
                (p.path.locate(travelled).0, p.path.segments.len(), travelled)
            }
        }
    }

    /// Total length of one pass (one lap of a closed path), m.
    pub fn length_m(&self) -> f64 {
        match self {
            Reference::Polyline(p) => p.length_m(),
            Reference::Ph(p) => p.path.length(),
        }
    }

    /// The time it starts moving, s (it holds at its start point before).
    pub fn start_s(&self) -> f64 {
        match self {
            Reference::Polyline(p) => p.start_s,
            Reference::Ph(p) => p.start_s,
        }
    }

    /// The start point, m.
    pub fn start_m(&self) -> Vec2 {
        self.sample(0.0).pos_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_polyline_holds_then_moves_at_constant_speed_and_loops() {
        let sq = Polyline::new(
            vec![Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(10.0, 10.0), Vec2::new(0.0, 10.0)],
            1.0,
            5.0,
            true,
        );
        let r = Reference::Polyline(sq);
        assert_eq!(r.sample(0.0), RefSample { pos_m: Vec2::new(0.0, 0.0), vel_mps: Vec2::new(0.0, 0.0) });
        assert_eq!(r.sample(10.0).pos_m, Vec2::new(5.0, 0.0));
        assert_eq!(r.sample(10.0).vel_mps, Vec2::new(1.0, 0.0));
        let s = r.sample(20.0);
        assert!((s.pos_m[0] - 10.0).abs() < 1e-12 && (s.pos_m[1] - 5.0).abs() < 1e-12, "{s:?}");
        assert!((s.vel_mps[1] - 1.0).abs() < 1e-12);
        let lap = r.sample(45.0 + 5.0);
        assert!((lap.pos_m[0] - 5.0).abs() < 1e-9 && lap.pos_m[1].abs() < 1e-9, "{lap:?}");
        assert_eq!(r.initial_heading_rad(), 0.0);
    }

    #[test]
    fn an_open_polyline_stops_at_its_end() {
        let r = Reference::Polyline(Polyline::new(
            vec![Vec2::new(0.0, 0.0), Vec2::new(0.0, 4.0)],
            2.0,
            0.0,
            false,
        ));
        assert_eq!(r.sample(100.0), RefSample { pos_m: Vec2::new(0.0, 4.0), vel_mps: Vec2::new(0.0, 0.0) });
    }
}
