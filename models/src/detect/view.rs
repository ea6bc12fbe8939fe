//! One vehicle's view of the formation graph, and what reconfiguration does to it
//! (docs/model-reference.md A14): whom each vehicle follows, who is excluded, the
//! re-attachment of an excluded vehicle's followers, and every slot's offset behind the
//! formation's reference point, which re-attachment keeps.

use crate::formation::FollowEdge;
use crate::geom::Vec2;

/// One vehicle's view of the formation graph: whom each vehicle follows (first edge), and who
/// has been excluded by an alarm.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationView {
    /// The followed vehicle of each vehicle (None: a leader).
    pub leader_of: Vec<Option<FollowEdge>>,
    /// Excluded vehicles (flagged or lost).
    pub excluded: Vec<bool>,
    /// Formation of each vehicle.
    pub formation: Vec<u32>,
}

/// What a reconfiguration does to one vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reattach {
    /// Follow another vehicle at this offset.
    Follow(FollowEdge),
    /// Lead the formation (the leader was lost).
    Lead,
}

/// Sum of two body-frame offsets (range, line-of-sight) (docs/model-reference.md A14).
fn add_offsets(a: &FollowEdge, b: &FollowEdge, vehicle: u32) -> FollowEdge {
    let x = a.range_m * libm::cos(a.los_rad) + b.range_m * libm::cos(b.los_rad);
    let y = a.range_m * libm::sin(a.los_rad) + b.range_m * libm::sin(b.los_rad);
    FollowEdge { vehicle, range_m: libm::hypot(x, y), los_rad: libm::atan2(y, x) }
}

/// Difference a − b of two offsets.
fn sub_offsets(a: &FollowEdge, b: &FollowEdge, vehicle: u32) -> FollowEdge {
    let x = a.range_m * libm::cos(a.los_rad) - b.range_m * libm::cos(b.los_rad);
    let y = a.range_m * libm::sin(a.los_rad) - b.range_m * libm::sin(b.los_rad);
    FollowEdge { vehicle, range_m: libm::hypot(x, y), los_rad: libm::atan2(y, x) }
}

impl FormationView {
    /// Excludes `s` and re-attaches its followers: to s's leader with vector-summed offsets, or,
    /// if s led, the first follower (by index) leads and the others follow it, keeping their
    /// slots. Returns the re-attachments in index order.
    pub fn exclude(&mut self, s: u32) -> Vec<(u32, Reattach)> {
        if self.excluded[s as usize] {
            return Vec::new();
        }
        self.excluded[s as usize] = true;
        // An excluded vehicle keeps its last edge but is nobody's follower any more: it is never
        // re-attached, and never promoted to lead.
        let followers: Vec<u32> = (0..self.leader_of.len() as u32)
            .filter(|&f| !self.excluded[f as usize])
            .filter(|&f| self.leader_of[f as usize].is_some_and(|l| l.vehicle == s))
            .collect();
        let mut out = Vec::new();
        match self.leader_of[s as usize] {
            Some(up) => {
                for f in followers {
                    let own = self.leader_of[f as usize].unwrap_or(up);
                    let next = add_offsets(&own, &up, up.vehicle);
                    self.leader_of[f as usize] = Some(next);
                    out.push((f, Reattach::Follow(next)));
                }
            }
            None => {
                let Some((&first, rest)) = followers.split_first() else { return out };
                let head = self.leader_of[first as usize];
                self.leader_of[first as usize] = None;
                out.push((first, Reattach::Lead));
                for &f in rest {
                    if let (Some(own), Some(head)) = (self.leader_of[f as usize], head) {
                        let next = sub_offsets(&own, &head, first);
                        self.leader_of[f as usize] = Some(next);
                        out.push((f, Reattach::Follow(next)));
                    }
                }
            }
        }
        out
    }

    /// j of vehicle i.
    pub fn j(&self, i: u32) -> Option<FollowEdge> {
        self.leader_of[i as usize]
    }

    /// k of vehicle i: `Some((k, false))` for a vehicle, `Some((j, true))` for node 0 (the
    /// reference, sent by the leader j).
    pub fn k(&self, i: u32) -> Option<(u32, bool)> {
        let j = self.j(i)?;
        Some(match self.j(j.vehicle) {
            Some(k) => (k.vehicle, false),
            None => (j.vehicle, true),
        })
    }

    /// The vehicles that need vehicle v's packets: those that follow it, and those whose leader
    /// follows it, if not excluded.
    pub fn receivers(&self, v: u32) -> Vec<u32> {
        (0..self.leader_of.len() as u32)
            .filter(|&w| w != v && !self.excluded[w as usize])
            .filter(|&w| {
                self.j(w).is_some_and(|j| j.vehicle == v)
                    || self.k(w).is_some_and(|(k, node0)| !node0 && k == v)
            })
            .collect()
    }
}

/// Offsets of every vehicle behind its formation's reference point: the sum of ρ* (cos λ*,
/// sin λ*) along its chain of first edges (eq. (2): r_ij = ρ* [cos(λ* + ψ), sin(λ* + ψ)]).
pub(crate) fn slot_offsets(view: &FormationView) -> Vec<Vec2> {
    let n = view.leader_of.len();
    (0..n as u32)
        .map(|v| {
            let mut d = Vec2::zeros();
            let mut at = v;
            // A chain longer than the formation would be a circle, which validation rejects.
            for _ in 0..n {
                let Some(e) = view.leader_of[at as usize] else { break };
                d += Vec2::new(e.range_m * libm::cos(e.los_rad), e.range_m * libm::sin(e.los_rad));
                at = e.vehicle;
            }
            d
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_excluded_vehicle_is_never_promoted() {
        // 1 leads, 2 follows 1, 3 follows 2 (indices 0, 1, 2). 2 is excluded, so 3 follows 1;
        // then 1 is excluded: 3 leads. Before issue 16, 2 (excluded, its edge to 1 kept) led.
        let e = |v, r| Some(FollowEdge { vehicle: v, range_m: r, los_rad: 0.0 });
        let mut view = FormationView {
            leader_of: vec![None, e(0, 3.0), e(1, 3.0)],
            excluded: vec![false; 3],
            formation: vec![1; 3],
        };
        view.exclude(1);
        assert_eq!(view.j(2).map(|j| j.vehicle), Some(0));
        assert_eq!(view.exclude(0), vec![(2, Reattach::Lead)]);
    }
}
