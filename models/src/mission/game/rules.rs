//! The game's rules: the start, whose turn it is, blue's actions, suppression, red's feasible
//! engagements, Markov attrition and the transitions, Q of one action.

use super::def::{Action, Content, Game, Group, Move, State};

/// P(L = k) for k = 0..=n of L ~ Binomial(n, p): the losses of a group of n that a unit engages.
fn binomial_pmf(n: u8, p: f64) -> Vec<f64> {
    let n = usize::from(n);
    let mut out = vec![0.0; n + 1];
    let mut c = 1.0;
    for (k, o) in out.iter_mut().enumerate() {
        let mut pk = c;
        for _ in 0..k {
            pk *= p;
        }
        for _ in k..n {
            pk *= 1.0 - p;
        }
        *o = pk;
        c = c * (n - k) as f64 / (k + 1) as f64;
    }
    out
}

/// Red's feasible engagement choices, fewest engagements first (the order of red's tie-break):
/// a move can be engaged only if a unit with shots left is on its edge.
pub(super) fn red_options(threats: [Option<usize>; 2]) -> Vec<[bool; 2]> {
    [[false, false], [true, false], [false, true], [true, true]]
        .into_iter()
        .filter(|e| (!e[0] || threats[0].is_some()) && (!e[1] || threats[1].is_some()))
        .collect()
}

impl Game {
    /// The units of configuration `c` as a zone mask.
    pub fn unit_mask(&self, c: usize) -> u8 {
        self.configs[c]
            .iter()
            .enumerate()
            .filter(|(_, x)| **x == Content::Unit)
            .fold(0, |m, (z, _)| m | 1 << z)
    }

    /// The start: one group per formation at the base, every zone with its shots.
    pub fn initial(&self) -> State {
        State {
            groups: self
                .def
                .formations
                .iter()
                .enumerate()
                .map(|(v, f)| Group {
                    formation: v as u8,
                    node: self.def.base as u8,
                    n: f.size,
                    moved: false,
                })
                .collect(),
            shots: vec![self.def.shots_per_unit; self.def.zones.len()],
        }
    }

    fn finished(&self, g: &Group) -> bool {
        g.n == 0 || usize::from(g.node) == self.def.formations[usize::from(g.formation)].target
    }

    /// The group whose turn it is (None: every group is at its target).
    pub fn mover(&self, x: &State) -> Option<usize> {
        x.groups.iter().position(|g| !g.moved && !self.finished(g))
    }

    /// The zone on an edge.
    pub fn zone_on(&self, edge: usize) -> Option<usize> {
        self.zone_of_edge[edge]
    }

    /// The actions of the moving group, in a fixed order (edges in definition order, no fire
    /// before fire, whole group before splits by tail size): the tie-break of every argmax.
    pub fn actions(&self, x: &State) -> Vec<Action> {
        let Some(i) = self.mover(x) else { return Vec::new() };
        let g = x.groups[i];
        let edges: Vec<usize> = self.out[usize::from(g.node)]
            .iter()
            .copied()
            .filter(|&e| self.useful[usize::from(g.formation)][e])
            .collect();
        let fires = |e: usize| -> Vec<bool> {
            match self.zone_of_edge[e] {
                Some(z) if x.shots[z] > 0 => vec![false, true],
                Some(_) | None => vec![false],
            }
        };
        let mut out = Vec::new();
        for &e in &edges {
            for fire in fires(e) {
                out.push(Action { head: Move { edge: e, n: g.n, fire }, tail: None });
            }
        }
        if self.def.splits && usize::from(g.n) >= 2 {
            for t in 1..g.n {
                for &e1 in &edges {
                    for &e2 in &edges {
                        if e1 == e2 {
                            continue;
                        }
                        for f1 in fires(e1) {
                            for f2 in fires(e2) {
                                out.push(Action {
                                    head: Move { edge: e1, n: g.n - t, fire: f1 },
                                    tail: Some(Move { edge: e2, n: t, fire: f2 }),
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The suppression outcomes of an action: (probability, shots after).
    pub(super) fn suppression(&self, x: &State, a: &Action) -> Vec<(f64, Vec<u8>)> {
        let mut out = vec![(1.0, x.shots.clone())];
        for m in a.moves().filter(|m| m.fire) {
            let Some(z) = self.zone_of_edge[m.edge] else { continue };
            let p = self.def.p_suppress;
            let mut next = Vec::with_capacity(out.len() * 2);
            for (q, s) in out {
                let mut cleared = s.clone();
                cleared[z] = 0;
                next.push((q * p, cleared));
                next.push((q * (1.0 - p), s));
            }
            out = next;
        }
        out
    }

    /// The zones of the action's moves that an engagement could come from, given the units and
    /// the shots (one entry per move: Some(zone) if a unit there can fire).
    pub(super) fn threats(&self, a: &Action, units: u8, shots: &[u8]) -> [Option<usize>; 2] {
        let t = |m: &Move| self.zone_of_edge[m.edge].filter(|&z| units & (1 << z) != 0 && shots[z] > 0);
        [t(&a.head), a.tail.as_ref().and_then(t)]
    }

    /// The state after the moving group takes `a` with shots `shots`, the engagements chosen
    /// by red and the losses of each move.
    pub(super) fn next(
        &self,
        x: &State,
        a: &Action,
        shots: &[u8],
        engaged: [bool; 2],
        lost: [u8; 2],
    ) -> State {
        let i = self.mover(x).unwrap_or(0);
        let g = x.groups[i];
        let mut s = shots.to_vec();
        let mut parts = Vec::with_capacity(2);
        for (k, m) in a.moves().enumerate() {
            if engaged[k]
                && let Some(z) = self.zone_of_edge[m.edge]
            {
                s[z] -= 1;
            }
            let n = m.n - lost[k];
            if n > 0 {
                let node = self.def.edges[m.edge].1 as u8;
                parts.push(Group { formation: g.formation, node, n, moved: true });
            }
        }
        let mut groups = Vec::with_capacity(x.groups.len() + 1);
        groups.extend_from_slice(&x.groups[..i]);
        groups.extend(parts);
        groups.extend_from_slice(&x.groups[i + 1..]);
        let mut y = State { groups, shots: s };
        if self.mover(&y).is_none() {
            // A new round, unless every group is done.
            for g in &mut y.groups {
                g.moved = false;
            }
        }
        y
    }

    /// Q(x, a) under the units `units`: −U₂ + Σ_supp P · min_red Σ_losses P · value(x'). Red
    /// minimises after seeing the suppression outcome; `value` scores the next states.
    pub fn q(&self, x: &State, a: &Action, units: u8, value: &mut dyn FnMut(&State) -> f64) -> f64 {
        let mut total = -f64::from(a.fired());
        for (ps, shots) in self.suppression(x, a) {
            let threats = self.threats(a, units, &shots);
            total += ps * self.red_min(x, a, &shots, threats, value).0;
        }
        total
    }

    /// The next states of an action after the suppression outcome `shots` and red's
    /// engagements `e`, with their probabilities (the loss draws).
    pub(super) fn branches(
        &self,
        x: &State,
        a: &Action,
        shots: &[u8],
        threats: [Option<usize>; 2],
        e: [bool; 2],
    ) -> Vec<(f64, State)> {
        let moves = [Some(a.head), a.tail];
        let pmf = |k: usize| -> Vec<f64> {
            match (threats[k], moves[k]) {
                (Some(z), Some(m)) if e[k] => binomial_pmf(m.n, self.def.zones[z].p_kill),
                (Some(_) | None, _) => vec![1.0],
            }
        };
        let (p0, p1) = (pmf(0), pmf(1));
        let mut out = Vec::with_capacity(p0.len() * p1.len());
        for (l0, q0) in p0.iter().enumerate() {
            for (l1, q1) in p1.iter().enumerate() {
                if q0 * q1 > 0.0 {
                    out.push((q0 * q1, self.next(x, a, shots, e, [l0 as u8, l1 as u8])));
                }
            }
        }
        out
    }

    /// Red's best answer (lowest expected value; ties go to fewer engagements, then to the
    /// head): (value, engagements).
    pub(super) fn red_min(
        &self,
        x: &State,
        a: &Action,
        shots: &[u8],
        threats: [Option<usize>; 2],
        value: &mut dyn FnMut(&State) -> f64,
    ) -> (f64, [bool; 2]) {
        let mut best = (f64::INFINITY, [false, false]);
        for e in red_options(threats) {
            let v: f64 = self.branches(x, a, shots, threats, e).iter().map(|(p, y)| p * value(y)).sum();
            if v < best.0 - 1e-12 {
                best = (v, e);
            }
        }
        best
    }

    /// What is delivered from a terminal state: m_p per healthy vehicle.
    pub fn terminal_value(&self, x: &State) -> f64 {
        f64::from(self.def.munitions_per_vehicle * x.survivors())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_binomial_pmf_sums_to_one_and_is_exact_at_one_half() {
        for n in 0..=7u8 {
            let s: f64 = binomial_pmf(n, 0.25).iter().sum();
            assert!((s - 1.0).abs() < 1e-12);
        }
        assert_eq!(binomial_pmf(2, 0.5), vec![0.25, 0.5, 0.25]);
    }
}
