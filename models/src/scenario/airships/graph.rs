//! Validation of one formation's graph: members, edges, and follower chains that reach the leader.

use std::collections::{BTreeMap, BTreeSet};

use crate::scenario::checker::Checker;
use crate::scenario::schema::{EdgeSpec, FormationSpec};

/// Checks one formation's graph: every member but the leader follows a member, the leader
/// follows no one, and every follower chain reaches the leader. Returns the first edge of each
/// follower (by member id) when the graph is sound.
///
/// O(n log n) in members and edges: membership and duplicate edges are set look-ups, and each
/// follower chain is walked only until it meets a member already known to reach the leader.
pub(super) fn graph<'a>(
    c: &mut Checker,
    path: &str,
    f: &'a FormationSpec,
) -> Option<BTreeMap<u32, &'a EdgeSpec>> {
    let before = c.error_count();
    let members: BTreeSet<u32> = f.members.iter().copied().collect();
    if !members.contains(&f.leader) {
        c.fail(
            format!("{path}.leader"),
            format!("leader {} is not a member of formation {}", f.leader, f.id),
        );
    }
    let mut first: BTreeMap<u32, &EdgeSpec> = BTreeMap::new();
    let mut seen: BTreeSet<(u32, u32)> = BTreeSet::new();
    for (k, e) in f.edges.iter().enumerate() {
        let ep = format!("{path}.edges[{k}]");
        for (field, v) in [("follower", e.follower), ("leader", e.leader)] {
            if !members.contains(&v) {
                c.fail(format!("{ep}.{field}"), format!("vehicle {v} is not a member of formation {}", f.id));
            }
        }
        if e.follower == e.leader {
            c.fail(ep.clone(), format!("vehicle {} follows itself", e.follower));
        }
        if e.follower == f.leader {
            c.fail(
                format!("{ep}.follower"),
                format!("vehicle {} is the formation leader and follows no one", f.leader),
            );
        }
        if !seen.insert((e.follower, e.leader)) {
            c.fail(ep.clone(), format!("duplicate edge {} → {}", e.follower, e.leader));
        }
        c.positive(&format!("{ep}.range_m"), e.range_m);
        if !e.los_deg.is_finite() {
            c.out_of_range(format!("{ep}.los_deg"), format!("must be finite, got {}", e.los_deg));
        }
        first.entry(e.follower).or_insert(e);
    }
    for m in &f.members {
        if *m != f.leader && !first.contains_key(m) {
            c.fail(
                format!("{path}.edges"),
                format!(
                    "vehicle {m} of formation {} follows no one and is not its leader {}",
                    f.id, f.leader
                ),
            );
        }
    }
    if c.error_count() > before {
        return None;
    }
    // Every chain of first edges must end at the leader. A walk that meets a member known to
    // reach it stops there; one that meets itself is a cycle (each member has one first edge,
    // so a chain that cycles never meets a member known to reach the leader).
    let mut reaches: BTreeSet<u32> = BTreeSet::from([f.leader]);
    for m in &f.members {
        let mut chain = vec![*m];
        let mut on_chain = BTreeSet::from([*m]);
        let mut at = *m;
        while !reaches.contains(&at) {
            at = first[&at].leader;
            chain.push(at);
            if !on_chain.insert(at) {
                let text: Vec<String> = chain.iter().map(u32::to_string).collect();
                c.fail(
                    format!("{path}.edges"),
                    format!("follower chain {} never reaches leader {}", text.join(" → "), f.leader),
                );
                return None;
            }
        }
        reaches.extend(chain);
    }
    Some(first)
}
