//! The game's rules: the start, whose turn it is, blue's actions, suppression, red's feasible
//! engagements, Markov attrition and the transitions, Q of one action.

use super::def::{Action, Game, Group, MAX_FORMATION_SIZE, MAX_ZONES, Move, Packed, State};
use super::red::Content;

/// P(L = k) for k = 0..=n of L ~ Binomial(n, p): the losses of a group of n that a unit engages
/// (entries 0..=n of the array; n ≤ 7).
fn binomial_pmf(n: u8, p: f64) -> [f64; MAX_FORMATION_SIZE as usize + 1] {
    let n = usize::from(n);
    let mut out = [0.0; MAX_FORMATION_SIZE as usize + 1];
    let mut c = 1.0;
    for (k, o) in out[..=n].iter_mut().enumerate() {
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
pub(super) fn red_options(threats: [Option<usize>; 2]) -> impl Iterator<Item = [bool; 2]> + Clone {
    [[false, false], [true, false], [false, true], [true, true]]
        .into_iter()
        .filter(move |e| (!e[0] || threats[0].is_some()) && (!e[1] || threats[1].is_some()))
}

/// Scores next states in a batch: writes the value of each state to the slice (as long as the
/// states), in order.
pub(super) type Values<'a> = dyn FnMut(&[Packed], &mut [f64]) + 'a;

/// Most next states of one red answer: (n₀ + 2)(n₁ + 2) for a split into n₀ + n₁ ≤ 7 vehicles,
/// every option's loss draws together (at most 5 · 6 = 30).
pub(super) const MAX_NEXT: usize = 32;

/// A batch scorer that scores one state at a time with `value`.
#[cfg(test)]
pub(super) fn one_by_one<'a>(
    value: &'a mut dyn FnMut(&Packed) -> f64,
) -> impl FnMut(&[Packed], &mut [f64]) + 'a {
    move |ys, out| {
        for (y, o) in ys.iter().zip(out) {
            *o = value(y);
        }
    }
}

/// The suppression outcomes of an action, (probability, shots after), in a fixed-size list: at
/// most two munitions, so at most four outcomes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Suppressed {
    len: usize,
    outcomes: [(f64, [u8; MAX_ZONES]); 4],
    zones: usize,
}

impl Suppressed {
    /// The outcomes in order: (probability, shots after).
    pub(super) fn iter(&self) -> impl Iterator<Item = (f64, &[u8])> {
        self.outcomes[..self.len].iter().map(|(p, s)| (*p, &s[..self.zones]))
    }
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

    /// Red's index in the solver's tables for configuration `c`: a static red's unit mask
    /// (placements that differ only in the decoy's zone share a table), a moving red's
    /// configuration itself (the decoy's place changes where the chain goes next).
    pub fn red_key(&self, c: usize) -> u16 {
        match self.transition {
            None => u16::from(self.unit_mask(c)),
            Some(_) => c as u16,
        }
    }

    /// The unit mask of the red of [`Game::red_key`] `red`.
    pub fn units_of(&self, red: u16) -> u8 {
        match self.transition {
            None => red as u8,
            Some(_) => self.unit_mask(usize::from(red)),
        }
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

    /// Whether a group is done: at its target, or with no vehicle left. A finished group never
    /// moves again and counts only by its vehicles (m_p each at the end).
    pub(super) fn finished(&self, g: &Group) -> bool {
        g.n == 0 || usize::from(g.node) == self.def.formations[usize::from(g.formation)].target
    }

    /// The group whose turn it is among `groups` (None: every group is at its target).
    pub(super) fn mover_in(&self, groups: &[Group]) -> Option<usize> {
        groups.iter().position(|g| !g.moved && !self.finished(g))
    }

    /// The group whose turn it is (None: every group is at its target).
    pub fn mover(&self, x: &State) -> Option<usize> {
        self.mover_in(&x.groups)
    }

    /// The units of `units` that can still engage from x: those in a zone with shots left on
    /// an edge some group can still take (`ahead`, a mask of zones). The game from x
    /// is the same under `units` and under this subset (the same actions, threats, red options
    /// and transitions at every later state: shots never come back and groups only move ahead),
    /// so its values are the same bit for bit, and every placement with the same subset shares
    /// one table entry.
    pub(super) fn live_units(&self, x: &Packed, ahead: u8, units: u8) -> u8 {
        units & self.live_zones(x, ahead)
    }

    /// The zones with shots left on an edge some group can still take (`ahead`, a mask of
    /// zones): where a unit could still engage from x (under a moving red,
    /// whichever unit comes there).
    pub(super) fn live_zones(&self, x: &Packed, ahead: u8) -> u8 {
        let shots = x.shots();
        let loaded = (0..shots.len()).filter(|&z| shots[z] > 0).fold(0u8, |m, z| m | 1 << z);
        loaded & ahead
    }

    /// The zone on an edge.
    pub fn zone_on(&self, edge: usize) -> Option<usize> {
        self.zone_of_edge[edge]
    }

    /// The actions of the moving group, in a fixed order (edges in definition order, no fire
    /// before fire, whole group before splits by tail size): the tie-break of every argmax.
    pub fn actions(&self, x: &State) -> Vec<Action> {
        self.actions_in(&x.groups, &x.shots)
    }

    /// [`Game::actions`] of the groups and shots given.
    pub(super) fn actions_in(&self, groups: &[Group], shots: &[u8]) -> Vec<Action> {
        let Some(i) = self.mover_in(groups) else { return Vec::new() };
        let g = groups[i];
        let useful = &self.useful[usize::from(g.formation)];
        let edges = || self.out[usize::from(g.node)].iter().copied().filter(|&e| useful[e]);
        let fires = |e: usize| -> &'static [bool] {
            match self.zone_of_edge[e] {
                Some(z) if shots[z] > 0 => &[false, true],
                Some(_) | None => &[false],
            }
        };
        let mut out = Vec::new();
        for e in edges() {
            for &fire in fires(e) {
                out.push(Action { head: Move { edge: e, n: g.n, fire }, tail: None });
            }
        }
        if self.def.splits && usize::from(g.n) >= 2 {
            for t in 1..g.n {
                for e1 in edges() {
                    for e2 in edges() {
                        if e1 == e2 {
                            continue;
                        }
                        for &f1 in fires(e1) {
                            for &f2 in fires(e2) {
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
        self.suppressed(&x.shots, a).iter().map(|(p, s)| (p, s.to_vec())).collect()
    }

    /// [`Game::suppression`] from the shots `shots`, without an allocation.
    pub(super) fn suppressed(&self, shots: &[u8], a: &Action) -> Suppressed {
        let zones = shots.len();
        let mut first = [0; MAX_ZONES];
        first[..zones].copy_from_slice(shots);
        let mut out = Suppressed { len: 1, outcomes: [(1.0, first); 4], zones };
        for m in a.moves().filter(|m| m.fire) {
            let Some(z) = self.zone_of_edge[m.edge] else { continue };
            let p = self.def.p_suppress;
            let mut next = out;
            next.len = 0;
            for &(q, s) in &out.outcomes[..out.len] {
                let mut cleared = s;
                cleared[z] = 0;
                next.outcomes[next.len] = (q * p, cleared);
                next.outcomes[next.len + 1] = (q * (1.0 - p), s);
                next.len += 2;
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
        self.next_packed(&Packed::of(x), a, shots, engaged, lost).state()
    }

    /// [`Game::next`] in packed form.
    fn next_packed(&self, x: &Packed, a: &Action, shots: &[u8], engaged: [bool; 2], lost: [u8; 2]) -> Packed {
        let i = self.mover_in(x.groups()).unwrap_or(0);
        let g = x.groups()[i];
        let mut s = [0; MAX_ZONES];
        let s = &mut s[..shots.len()];
        s.copy_from_slice(shots);
        let mut parts = [g; 2];
        let mut len = 0;
        for (k, m) in a.moves().enumerate() {
            if engaged[k]
                && let Some(z) = self.zone_of_edge[m.edge]
            {
                s[z] -= 1;
            }
            let n = m.n - lost[k];
            if n > 0 {
                let node = self.def.edges[m.edge].1 as u8;
                parts[len] = Group { formation: g.formation, node, n, moved: true };
                len += 1;
            }
        }
        let mut y = x.replace(i, &parts[..len], s);
        if self.mover_in(y.groups()).is_none() {
            // A new round, unless every group is done.
            y.new_round();
        }
        y
    }

    /// Q(x, a) under the units `units`: −U₂ + Σ_supp P · min_red Σ_losses P · value(x'). Red
    /// minimises after seeing the suppression outcome; `value` scores the next states. (The
    /// definition; the solver computes it for every action at once with [`Game::qs_packed`].)
    #[cfg(test)]
    pub(super) fn q_packed(&self, x: &Packed, a: &Action, units: u8, values: &mut Values<'_>) -> f64 {
        let mut total = -f64::from(a.fired());
        for (ps, shots) in self.suppressed(x.shots(), a).iter() {
            let threats = self.threats(a, units, shots);
            total += ps * self.red_min_packed(x, a, shots, threats, values).0;
        }
        total
    }

    /// Q(x, a) of every action of `actions` (the actions at x, in [`Game::actions_in`] order).
    /// Red's answer depends on the moves and the shots after suppression, not on who fired, so
    /// the fire variants of one move shape (consecutive in that order) share red's answer to
    /// each suppression outcome: each is computed once, and every Q is the sum of
    /// [`Game::q_packed`], term for term.
    pub(super) fn qs_packed(
        &self,
        x: &Packed,
        actions: &[Action],
        units: u8,
        values: &mut Values<'_>,
    ) -> Vec<f64> {
        let shape = |a: &Action| (a.head.edge, a.head.n, a.tail.map(|t| (t.edge, t.n)));
        let mut current = None;
        let mut answers: [Option<f64>; 4] = [None; 4];
        let mut out = Vec::with_capacity(actions.len());
        for a in actions {
            if current != Some(shape(a)) {
                current = Some(shape(a));
                answers = [None; 4];
            }
            let mut total = -f64::from(a.fired());
            for (ps, shots) in self.suppressed(x.shots(), a).iter() {
                // Which moves' zones this outcome cleared (a move fires only at a zone with shots).
                let cleared = |m: Option<&Move>| {
                    m.filter(|m| m.fire)
                        .and_then(|m| self.zone_of_edge[m.edge])
                        .is_some_and(|z| shots[z] == 0)
                };
                let k = usize::from(cleared(Some(&a.head))) | usize::from(cleared(a.tail.as_ref())) << 1;
                let r = match answers[k] {
                    Some(r) => r,
                    None => {
                        let threats = self.threats(a, units, shots);
                        let r = self.red_min_packed(x, a, shots, threats, values).0;
                        answers[k] = Some(r);
                        r
                    }
                };
                total += ps * r;
            }
            out.push(total);
        }
        out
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
        let mut out = Vec::new();
        self.for_branches(&Packed::of(x), a, shots, threats, e, &mut |p, y| out.push((p, y.state())));
        out
    }

    /// Calls `f` with every next state of [`Game::branches`] and its probability, in order.
    fn for_branches(
        &self,
        x: &Packed,
        a: &Action,
        shots: &[u8],
        threats: [Option<usize>; 2],
        e: [bool; 2],
        f: &mut dyn FnMut(f64, &Packed),
    ) {
        let moves = [Some(a.head), a.tail];
        let pmf = |k: usize| -> ([f64; MAX_FORMATION_SIZE as usize + 1], usize) {
            match (threats[k], moves[k]) {
                (Some(z), Some(m)) if e[k] => {
                    (binomial_pmf(m.n, self.def.zones[z].p_kill), usize::from(m.n) + 1)
                }
                (Some(_) | None, _) => {
                    let mut one = [0.0; MAX_FORMATION_SIZE as usize + 1];
                    one[0] = 1.0;
                    (one, 1)
                }
            }
        };
        let ((p0, n0), (p1, n1)) = (pmf(0), pmf(1));
        for (l0, q0) in p0[..n0].iter().enumerate() {
            for (l1, q1) in p1[..n1].iter().enumerate() {
                if q0 * q1 > 0.0 {
                    f(q0 * q1, &self.next_packed(x, a, shots, e, [l0 as u8, l1 as u8]));
                }
            }
        }
    }

    /// Red's best answer (lowest expected value; ties go to fewer engagements, then to the
    /// head): (value, engagements).
    #[cfg(test)]
    pub(super) fn red_min(
        &self,
        x: &State,
        a: &Action,
        shots: &[u8],
        threats: [Option<usize>; 2],
        value: &mut dyn FnMut(&State) -> f64,
    ) -> (f64, [bool; 2]) {
        self.red_min_packed(&Packed::of(x), a, shots, threats, &mut one_by_one(&mut |y| value(&y.state())))
    }

    /// [`Game::red_min`] in packed form, the next states of every red option scored in one
    /// batch (`values` fills its vector with the value of each state, in order: the solver
    /// touches their table slots together, so that their cache misses overlap). The expectation
    /// over the loss draws adds the terms in branch order from −0.0, as `Iterator::sum` of the
    /// terms does (so the values are those of the summed list, bit for bit).
    pub(super) fn red_min_packed(
        &self,
        x: &Packed,
        a: &Action,
        shots: &[u8],
        threats: [Option<usize>; 2],
        values: &mut Values<'_>,
    ) -> (f64, [bool; 2]) {
        // Fixed-size lists (no allocation): the options' next states, each with its option
        // and probability.
        let mut option = [0usize; MAX_NEXT];
        let mut p = [0.0; MAX_NEXT];
        let mut next = [*x; MAX_NEXT];
        let mut len = 0;
        for (k, e) in red_options(threats).enumerate() {
            self.for_branches(x, a, shots, threats, e, &mut |q, y| {
                assert!(len < MAX_NEXT, "more than {MAX_NEXT} next states of one red answer");
                (option[len], p[len], next[len]) = (k, q, *y);
                len += 1;
            });
        }
        let mut v = [0.0; MAX_NEXT];
        values(&next[..len], &mut v[..len]);
        let mut best = (f64::INFINITY, [false, false]);
        let mut i = 0;
        for (k, e) in red_options(threats).enumerate() {
            let mut sum = -0.0;
            while i < len && option[i] == k {
                sum += p[i] * v[i];
                i += 1;
            }
            if sum < best.0 - 1e-12 {
                best = (sum, e);
            }
        }
        best
    }

    /// What is delivered from a terminal state: m_p per healthy vehicle.
    pub fn terminal_value(&self, x: &State) -> f64 {
        f64::from(self.def.munitions_per_vehicle * x.survivors())
    }

    /// [`Game::terminal_value`] in packed form.
    pub(super) fn terminal_packed(&self, x: &Packed) -> f64 {
        f64::from(self.def.munitions_per_vehicle * x.survivors())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_binomial_pmf_sums_to_one_and_is_exact_at_one_half() {
        for n in 0..=7u8 {
            let s: f64 = binomial_pmf(n, 0.25)[..=usize::from(n)].iter().sum();
            assert!((s - 1.0).abs() < 1e-12);
        }
        assert_eq!(binomial_pmf(2, 0.5)[..3], [0.25, 0.5, 0.25]);
    }
}
