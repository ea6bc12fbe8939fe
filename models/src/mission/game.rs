//! The blue–red stochastic game of paper Section II-C, eq. (16), in the reading of paper-notes
//! §2.2–2.3 (decision A18).
//!
//! - **Route graph**: a directed acyclic graph of waypoints from a base to one target per
//!   formation; threat zones lie on edges (at most one per edge).
//! - **Red configurations**: every assignment of `units` ground units, `decoys` decoys and empty
//!   zones to the K zones, enumerated in lexicographic order of the content vector (zone 0 most
//!   significant, Empty < Decoy < Unit). Red knows its configuration; blue does not, except
//!   under perfect information.
//! - **Blue state** x: the groups (formation, node, healthy vehicles N, moved this round) and
//!   the shots left in each zone. Groups move one edge per turn, in list order, round by round;
//!   a decision epoch is a group's arrival at a node.
//! - **Blue action** of the moving group: the next edge; or, with N ≥ 2 and splits allowed, a
//!   split into a head of N − t and a tail of t vehicles on two different edges; each moving part
//!   may fire one munition at the zone of its edge first (U₂ of eq. (16)): with probability
//!   `p_suppress` the zone is cleared (its shots drop to 0; blue sees whether it was cleared, not
//!   what was there).
//! - **Red action** per crossing of a zone holding a unit with shots left: engage or hold. An
//!   engagement spends one shot (the cost that makes the choice matter: with free, unlimited
//!   shots red would always engage and eq. (16) would collapse to one player) and kills
//!   L ~ Binomial(N, p_kill) of the crossing group (Markov attrition).
//! - **Cost**: J of eq. (16) with the count N_{k−1} − N_k of losses (paper-notes §2.2), so that
//!   the munitions delivered are `−J = m_p · Σ survivors − Σ U₂`. Blue maximises what is
//!   delivered, red minimises it, red answering after seeing blue's move (the min–max order of
//!   eq. (16)).
//!
//! [`Solver`] is the exact dynamic programme for one configuration (memoised over states);
//! [`Player`] holds the offline table of the most dangerous configuration and plays episodes
//! under the four policies of `idcfd game`.

use std::collections::BTreeMap;

use engine::Stream;

use super::bayes::{BayesError, Belief, Likelihood};

/// Most nodes of a route graph.
pub const MAX_NODES: usize = 32;
/// Most formations.
pub const MAX_FORMATIONS: usize = 4;
/// Most vehicles in a formation.
pub const MAX_FORMATION_SIZE: u8 = 7;
/// Most vehicles in all.
pub const MAX_VEHICLES: u32 = 9;
/// Most zones.
pub const MAX_ZONES: usize = 8;
/// Most shots per ground unit.
pub const MAX_SHOTS: u8 = 3;

/// What a zone holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Content {
    /// Nothing.
    Empty,
    /// A decoy: looks like a unit to the sensors, never engages.
    Decoy,
    /// A ground unit.
    Unit,
}

impl Content {
    /// The name used in scenarios and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Content::Empty => "empty",
            Content::Decoy => "decoy",
            Content::Unit => "unit",
        }
    }
}

/// A threat zone on an edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZoneDef {
    /// The edge it lies on (index into [`GameDef::edges`]).
    pub edge: usize,
    /// Kill probability of each vehicle of a group a unit here engages.
    pub p_kill: f64,
}

/// A formation: its size and target node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FormationDef {
    /// Vehicles at the start, 1..=7.
    pub size: u8,
    /// Target node.
    pub target: usize,
}

/// Everything that defines a game.
#[derive(Clone, Debug, PartialEq)]
pub struct GameDef {
    /// Number of nodes.
    pub nodes: usize,
    /// Directed edges (from, to).
    pub edges: Vec<(usize, usize)>,
    /// Where every formation starts.
    pub base: usize,
    /// The formations.
    pub formations: Vec<FormationDef>,
    /// The zones.
    pub zones: Vec<ZoneDef>,
    /// Ground units hidden among the zones.
    pub units: usize,
    /// Decoys hidden among the zones.
    pub decoys: usize,
    /// Shots each unit has.
    pub shots_per_unit: u8,
    /// m_p, munitions each vehicle carries.
    pub munitions_per_vehicle: u32,
    /// Probability that one munition clears a zone.
    pub p_suppress: f64,
    /// Whether groups may split.
    pub splits: bool,
    /// P(report "unit" | content), for Empty, Decoy, Unit (the likelihood rows are
    /// [p, 1 − p]; checked by the scenario).
    pub report_unit: [f64; 3],
    /// The zones a group reports on when it arrives at each node (by node).
    pub reported: Vec<Vec<usize>>,
}

/// Why a game definition is unusable. Indices are the definition's; the scenario maps them
/// back to names.
#[derive(Clone, Debug, PartialEq)]
pub enum GameError {
    /// A node index out of range (edge index, node).
    Node(usize, usize),
    /// More nodes, formations, zones, vehicles or shots than the state encoding holds.
    TooLarge(&'static str, usize, usize),
    /// Two zones on one edge.
    TwoZones(usize),
    /// The graph has a cycle through this node.
    Cycle(usize),
    /// No path from the base to this formation's target.
    NoPath(usize),
    /// More units and decoys than zones.
    Crowded,
    /// A probability outside [0, 1]: (what, value).
    Probability(&'static str, f64),
}

impl std::fmt::Display for GameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GameError::Node(e, n) => write!(f, "edge {e}: node {n} does not exist"),
            GameError::TooLarge(what, n, max) => write!(f, "{n} {what}: at most {max}"),
            GameError::TwoZones(e) => write!(f, "edge {e} has two zones: at most one per edge"),
            GameError::Cycle(n) => write!(f, "the route graph has a cycle through node {n}"),
            GameError::NoPath(v) => write!(f, "formation {v}: no path from the base to its target"),
            GameError::Crowded => f.write_str("more units and decoys than zones"),
            GameError::Probability(what, p) => write!(f, "{what} = {p} is not a probability in [0, 1]"),
        }
    }
}

impl std::error::Error for GameError {}

/// One group of a formation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Group {
    /// Its formation (index).
    pub formation: u8,
    /// The node it is at.
    pub node: u8,
    /// Healthy vehicles.
    pub n: u8,
    /// Whether it has moved this round.
    pub moved: bool,
}

/// A blue state.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct State {
    /// The groups, in turn order.
    pub groups: Vec<Group>,
    /// Shots left in each zone (a zone is "active" while it has shots and holds a unit).
    pub shots: Vec<u8>,
}

impl State {
    /// A packed key: 11 bits per group, 2 per zone, 4 for the group count.
    fn key(&self) -> u128 {
        let mut k: u128 = self.groups.len() as u128;
        for g in &self.groups {
            k = (k << 11)
                | (u128::from(g.formation) << 9)
                | (u128::from(g.node) << 4)
                | (u128::from(g.n) << 1)
                | u128::from(g.moved);
        }
        for &s in &self.shots {
            k = (k << 2) | u128::from(s);
        }
        k
    }

    /// Healthy vehicles in all.
    pub fn survivors(&self) -> u32 {
        self.groups.iter().map(|g| u32::from(g.n)).sum()
    }
}

/// One moving part of an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Move {
    /// The edge taken.
    pub edge: usize,
    /// Vehicles taking it.
    pub n: u8,
    /// Whether it fires a munition at the edge's zone first.
    pub fire: bool,
}

/// The action of the moving group: one move, or two after a split (head first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Action {
    /// The head (the whole group without a split).
    pub head: Move,
    /// The tail of a split.
    pub tail: Option<Move>,
}

impl Action {
    fn moves(&self) -> impl Iterator<Item = &Move> {
        std::iter::once(&self.head).chain(self.tail.as_ref())
    }

    /// Munitions fired.
    pub fn fired(&self) -> u32 {
        self.moves().filter(|m| m.fire).count() as u32
    }
}

/// A validated game.
#[derive(Clone, Debug, PartialEq)]
pub struct Game {
    /// Its definition.
    pub def: GameDef,
    /// Every red configuration, in lexicographic order.
    pub configs: Vec<Vec<Content>>,
    out: Vec<Vec<usize>>,
    zone_of_edge: Vec<Option<usize>>,
    /// useful[f][e]: edge e leads (or is on the way) to formation f's target.
    useful: Vec<Vec<bool>>,
    report_likelihoods: Vec<Likelihood>,
    engaged_likelihoods: Vec<Likelihood>,
}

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
fn red_options(threats: [Option<usize>; 2]) -> Vec<[bool; 2]> {
    [[false, false], [true, false], [false, true], [true, true]]
        .into_iter()
        .filter(|e| (!e[0] || threats[0].is_some()) && (!e[1] || threats[1].is_some()))
        .collect()
}

fn check_p(what: &'static str, p: f64) -> Result<(), GameError> {
    if p.is_finite() && (0.0..=1.0).contains(&p) { Ok(()) } else { Err(GameError::Probability(what, p)) }
}

impl Game {
    /// Validates `def` and enumerates the configurations.
    pub fn new(def: GameDef) -> Result<Game, GameError> {
        let limit = |what, n: usize, max: usize| {
            if n > max { Err(GameError::TooLarge(what, n, max)) } else { Ok(()) }
        };
        limit("nodes", def.nodes, MAX_NODES)?;
        limit("formations", def.formations.len(), MAX_FORMATIONS)?;
        limit("zones", def.zones.len(), MAX_ZONES)?;
        limit("shots per unit", usize::from(def.shots_per_unit), usize::from(MAX_SHOTS))?;
        for f in &def.formations {
            limit("vehicles in a formation", usize::from(f.size), usize::from(MAX_FORMATION_SIZE))?;
        }
        let total: u32 = def.formations.iter().map(|f| u32::from(f.size)).sum();
        limit("vehicles", total as usize, MAX_VEHICLES as usize)?;
        if def.base >= def.nodes {
            return Err(GameError::Node(usize::MAX, def.base));
        }
        for (e, &(a, b)) in def.edges.iter().enumerate() {
            for n in [a, b] {
                if n >= def.nodes {
                    return Err(GameError::Node(e, n));
                }
            }
        }
        let mut zone_of_edge = vec![None; def.edges.len()];
        for (z, zone) in def.zones.iter().enumerate() {
            if zone.edge >= def.edges.len() {
                return Err(GameError::Node(zone.edge, usize::MAX));
            }
            if zone_of_edge[zone.edge].replace(z).is_some() {
                return Err(GameError::TwoZones(zone.edge));
            }
            check_p("p_kill", zone.p_kill)?;
        }
        check_p("p_suppress", def.p_suppress)?;
        for p in def.report_unit {
            check_p("P(report unit)", p)?;
        }
        if def.units + def.decoys > def.zones.len() {
            return Err(GameError::Crowded);
        }
        let mut out = vec![Vec::new(); def.nodes];
        for (e, &(a, _)) in def.edges.iter().enumerate() {
            out[a].push(e);
        }
        // Cycle check: depth-first search with colours.
        fn visit(
            n: usize,
            out: &[Vec<usize>],
            edges: &[(usize, usize)],
            colour: &mut [u8],
        ) -> Result<(), usize> {
            colour[n] = 1;
            for &e in &out[n] {
                let m = edges[e].1;
                match colour[m] {
                    1 => return Err(m),
                    0 => visit(m, out, edges, colour)?,
                    _ => {}
                }
            }
            colour[n] = 2;
            Ok(())
        }
        let mut colour = vec![0u8; def.nodes];
        for n in 0..def.nodes {
            if colour[n] == 0 {
                visit(n, &out, &def.edges, &mut colour).map_err(GameError::Cycle)?;
            }
        }
        // Which nodes reach each target (the graph is acyclic: iterate to a fixed point).
        let mut useful = Vec::new();
        for (v, f) in def.formations.iter().enumerate() {
            if f.target >= def.nodes {
                return Err(GameError::Node(usize::MAX, f.target));
            }
            let mut reaches = vec![false; def.nodes];
            reaches[f.target] = true;
            loop {
                let mut changed = false;
                for &(a, b) in &def.edges {
                    if reaches[b] && !reaches[a] && a != f.target {
                        reaches[a] = true;
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            if !reaches[def.base] {
                return Err(GameError::NoPath(v));
            }
            useful.push(def.edges.iter().map(|&(a, b)| reaches[b] && a != f.target).collect());
        }
        let k = def.zones.len();
        let mut configs = Vec::new();
        let mut c = vec![Content::Empty; k];
        let all = [Content::Empty, Content::Decoy, Content::Unit];
        for mut i in 0..3usize.pow(k as u32) {
            for z in (0..k).rev() {
                c[z] = all[i % 3];
                i /= 3;
            }
            let units = c.iter().filter(|x| **x == Content::Unit).count();
            let decoys = c.iter().filter(|x| **x == Content::Decoy).count();
            if units == def.units && decoys == def.decoys {
                configs.push(c.clone());
            }
        }
        let row = |x: Content| {
            let p = def.report_unit[x as usize];
            vec![p, 1.0 - p]
        };
        let report_likelihoods = (0..k)
            .map(|z| Likelihood::new(configs.iter().map(|c| row(c[z])).collect()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| GameError::Probability("P(report unit)", f64::NAN))?;
        let engaged_likelihoods = (0..k)
            .map(|z| {
                Likelihood::new(
                    configs
                        .iter()
                        .map(|c| if c[z] == Content::Unit { vec![1.0, 0.0] } else { vec![0.0, 1.0] })
                        .collect(),
                )
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| GameError::Probability("engagement", f64::NAN))?;
        Ok(Game { def, configs, out, zone_of_edge, useful, report_likelihoods, engaged_likelihoods })
    }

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
    fn suppression(&self, x: &State, a: &Action) -> Vec<(f64, Vec<u8>)> {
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
    fn threats(&self, a: &Action, units: u8, shots: &[u8]) -> [Option<usize>; 2] {
        let t = |m: &Move| self.zone_of_edge[m.edge].filter(|&z| units & (1 << z) != 0 && shots[z] > 0);
        [t(&a.head), a.tail.as_ref().and_then(t)]
    }

    /// The state after the moving group takes `a` with shots `shots`, the engagements chosen
    /// by red and the losses of each move.
    fn next(&self, x: &State, a: &Action, shots: &[u8], engaged: [bool; 2], lost: [u8; 2]) -> State {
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
    fn branches(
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
    fn red_min(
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

/// The exact dynamic programme of one configuration (its unit mask), memoised over states:
/// V(x) = max_a Q(x, a), V(terminal) = m_p · survivors.
#[derive(Clone, Debug, Default)]
pub struct Solver {
    units: u8,
    memo: BTreeMap<u128, f64>,
}

impl Solver {
    /// A solver for the units `units`.
    pub fn new(units: u8) -> Solver {
        Solver { units, memo: BTreeMap::new() }
    }

    /// States solved so far (the size of the table).
    pub fn states(&self) -> usize {
        self.memo.len()
    }

    /// V(x): the munitions delivered in expectation from x under optimal play by both sides.
    pub fn value(&mut self, game: &Game, x: &State) -> f64 {
        let key = x.key();
        if let Some(v) = self.memo.get(&key) {
            return *v;
        }
        let v = if game.mover(x).is_none() {
            game.terminal_value(x)
        } else {
            let units = self.units;
            let mut best = f64::NEG_INFINITY;
            for a in game.actions(x) {
                let q = game.q(x, &a, units, &mut |y| self.value(game, y));
                best = best.max(q);
            }
            best
        };
        self.memo.insert(key, v);
        v
    }

    /// The table's action at x: the first action of [`Game::actions`] with the highest Q.
    pub fn best(&mut self, game: &Game, x: &State) -> Option<Action> {
        let units = self.units;
        argmax(game.actions(x), |a| game.q(x, a, units, &mut |y| self.value(game, y)))
    }
}

fn argmax(actions: Vec<Action>, mut score: impl FnMut(&Action) -> f64) -> Option<Action> {
    let mut best: Option<(f64, Action)> = None;
    for a in actions {
        let s = score(&a);
        if best.as_ref().is_none_or(|(b, _)| s > *b + 1e-12) {
            best = Some((s, a));
        }
    }
    best.map(|(_, a)| a)
}

/// A blue policy of `idcfd game`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Policy {
    /// The offline table: optimal against the most dangerous configuration.
    Table,
    /// One-step lookahead over the belief, scoring next states with the table.
    Rollout,
    /// One-step lookahead over the belief, scoring next states by m_p · survivors.
    Greedy,
    /// The DP of the true configuration (an upper bound: it knows what blue cannot).
    Oracle,
}

impl Policy {
    /// Parses a policy name.
    pub fn parse(s: &str) -> Option<Policy> {
        match s {
            "table" => Some(Policy::Table),
            "rollout" => Some(Policy::Rollout),
            "greedy" => Some(Policy::Greedy),
            "oracle" => Some(Policy::Oracle),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Policy::Table => "table",
            Policy::Rollout => "rollout",
            Policy::Greedy => "greedy",
            Policy::Oracle => "oracle",
        }
    }
}

/// What blue knows of red.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Info {
    /// The true configuration (the belief is a point mass on it: case A).
    Perfect,
    /// A uniform prior, updated by noisy reports and by engagements.
    Noisy,
}

impl Info {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Info::Perfect => "perfect",
            Info::Noisy => "noisy",
        }
    }
}

/// The outcome of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// −J: m_p · survivors − munitions fired.
    pub delivered: f64,
    /// Vehicles lost.
    pub losses: u32,
    /// Munitions fired at zones.
    pub fired: u32,
}

/// How one move turned out.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolution {
    /// Shots left in each zone after suppression (engagements not yet counted).
    pub shots: Vec<u8>,
    /// The zone that could engage each move.
    pub threats: [Option<usize>; 2],
    /// Whether it did.
    pub engaged: [bool; 2],
    /// Vehicles lost by each move.
    pub lost: [u8; 2],
}

impl Resolution {
    /// The zones that engaged.
    pub fn engaged_zones(&self) -> Vec<usize> {
        (0..2).filter(|&k| self.engaged[k]).filter_map(|k| self.threats[k]).collect()
    }
}

/// The random streams of one episode: the same for every policy (paired seeds).
struct EpisodeStreams {
    reports: Stream,
    suppress: Stream,
    losses: Stream,
}

/// The offline table, the solvers of every unit mask and the evaluations of the table's
/// policy, shared by every episode.
///
/// Red's behaviour is fixed: at every crossing it plays the best answer of its own
/// configuration's DP ([`Solver`] of the true units), as if blue were the oracle. The rollout
/// scores a move by what following the table's policy afterwards delivers under each unit
/// placement against that red (`W_m(x')`), weighted by the belief: the one-step lookahead
/// policy improvement of Bertsekas' rollout, with the table's policy as the base policy.
#[derive(Debug)]
pub struct Player {
    /// The game.
    pub game: Game,
    /// V*_c(x₀) of every configuration.
    pub config_values: Vec<f64>,
    /// c*: the most dangerous configuration (lowest V*_c(x₀); ties to the lowest index).
    pub worst: usize,
    /// Distinct unit placements within 1e-9 of the worst value (1 = no tie: configurations
    /// that differ only in where the decoy is have the same table).
    pub worst_ties: usize,
    solvers: BTreeMap<u8, Solver>,
    table_actions: BTreeMap<u128, Option<Action>>,
    base_values: BTreeMap<(u8, u128), f64>,
}

impl Player {
    /// Solves every configuration from the start and picks c*.
    pub fn new(game: Game) -> Player {
        let mut solvers = BTreeMap::new();
        let x0 = game.initial();
        let mut config_values = Vec::with_capacity(game.configs.len());
        for c in 0..game.configs.len() {
            let m = game.unit_mask(c);
            let s = solvers.entry(m).or_insert_with(|| Solver::new(m));
            config_values.push(s.value(&game, &x0));
        }
        let (mut worst, mut low) = (0, f64::INFINITY);
        for (c, &v) in config_values.iter().enumerate() {
            if v < low - 1e-9 {
                (worst, low) = (c, v);
            }
        }
        let tied: std::collections::BTreeSet<u8> = (0..game.configs.len())
            .filter(|&c| (config_values[c] - low).abs() <= 1e-9)
            .map(|c| game.unit_mask(c))
            .collect();
        Player {
            game,
            config_values,
            worst,
            worst_ties: tied.len(),
            solvers,
            table_actions: BTreeMap::new(),
            base_values: BTreeMap::new(),
        }
    }

    /// States in the offline table (the solver of c*).
    pub fn table_states(&self) -> usize {
        self.solvers.get(&self.game.unit_mask(self.worst)).map_or(0, Solver::states)
    }

    fn best_of(&mut self, mask: u8, x: &State) -> Option<Action> {
        let mut s = self.solvers.remove(&mask).unwrap_or_else(|| Solver::new(mask));
        let a = s.best(&self.game, x);
        self.solvers.insert(mask, s);
        a
    }

    /// The table's action at x (optimal against c*), memoised.
    pub fn table_action(&mut self, x: &State) -> Option<Action> {
        let key = x.key();
        if let Some(a) = self.table_actions.get(&key) {
            return *a;
        }
        let a = self.best_of(self.game.unit_mask(self.worst), x);
        self.table_actions.insert(key, a);
        a
    }

    /// Red's answer under unit mask `mask`: the engagements of the best answer of its DP.
    fn red_answer(
        &mut self,
        x: &State,
        a: &Action,
        shots: &[u8],
        mask: u8,
    ) -> ([Option<usize>; 2], [bool; 2]) {
        let threats = self.game.threats(a, mask, shots);
        if threats == [None, None] {
            return (threats, [false, false]);
        }
        let mut red = self.solvers.remove(&mask).unwrap_or_else(|| Solver::new(mask));
        let (_, e) = self.game.red_min(x, a, shots, threats, &mut |y| red.value(&self.game, y));
        self.solvers.insert(mask, red);
        (threats, e)
    }

    /// Expected delivery of action `a` at x under unit mask `mask` against red's fixed answer,
    /// with the next states scored by W_m (`base`) or by m_p · survivors.
    fn q_fixed(&mut self, x: &State, a: &Action, mask: u8, base: bool) -> f64 {
        let mut total = -f64::from(a.fired());
        for (ps, shots) in self.game.suppression(x, a) {
            let (threats, e) = self.red_answer(x, a, &shots, mask);
            for (p, y) in self.game.branches(x, a, &shots, threats, e) {
                let v = if base { self.base_value(mask, &y) } else { self.game.terminal_value(&y) };
                total += ps * p * v;
            }
        }
        total
    }

    /// W_m(x): what following the table's policy from x delivers in expectation when the units
    /// are `mask` (red answering with its DP).
    pub fn base_value(&mut self, mask: u8, x: &State) -> f64 {
        let key = (mask, x.key());
        if let Some(v) = self.base_values.get(&key) {
            return *v;
        }
        let v = match self.table_action(x) {
            None => self.game.terminal_value(x),
            Some(a) => self.q_fixed(x, &a, mask, true),
        };
        self.base_values.insert(key, v);
        v
    }

    /// The action of `policy` at x with belief `b` (the truth `truth` only for the oracle).
    pub fn choose(&mut self, policy: Policy, x: &State, b: &Belief, truth: usize) -> Option<Action> {
        match policy {
            Policy::Table => self.table_action(x),
            Policy::Oracle => self.best_of(self.game.unit_mask(truth), x),
            Policy::Rollout | Policy::Greedy => {
                // The belief over unit placements (what the transitions depend on).
                let mut masks: BTreeMap<u8, f64> = BTreeMap::new();
                for (c, p) in b.probabilities().iter().enumerate() {
                    if *p > 0.0 {
                        *masks.entry(self.game.unit_mask(c)).or_insert(0.0) += p;
                    }
                }
                let base = policy == Policy::Rollout;
                let actions = self.game.actions(x);
                argmax(actions, |a| masks.iter().map(|(&m, &p)| p * self.q_fixed(x, a, m, base)).sum())
            }
        }
    }

    /// Plays episode `k` of master seed `seed` under `policy`: the true configuration and every
    /// random draw come from streams named by (seed, k), the same under every policy.
    pub fn play(&mut self, policy: Policy, info: Info, seed: u64, k: u64) -> Result<Outcome, BayesError> {
        let truth =
            Stream::new(seed, &format!("game/{k}/config")).below(self.game.configs.len() as u64) as usize;
        self.play_config(policy, info, seed, k, truth)
    }

    /// [`Player::play`] with the true configuration given.
    pub fn play_config(
        &mut self,
        policy: Policy,
        info: Info,
        seed: u64,
        k: u64,
        truth: usize,
    ) -> Result<Outcome, BayesError> {
        let mut rng = EpisodeStreams {
            reports: Stream::new(seed, &format!("game/{k}/reports")),
            suppress: Stream::new(seed, &format!("game/{k}/suppress")),
            losses: Stream::new(seed, &format!("game/{k}/losses")),
        };
        let n = self.game.configs.len();
        let mut belief = match info {
            Info::Perfect => {
                let mut p = vec![0.0; n];
                p[truth] = 1.0;
                Belief::new(p)?
            }
            Info::Noisy => Belief::uniform(n),
        };
        let true_mask = self.game.unit_mask(truth);
        let mut x = self.game.initial();
        let (mut fired, start) = (0, x.survivors());
        while let Some(i) = self.game.mover(&x) {
            if info == Info::Noisy {
                let node = usize::from(x.groups[i].node);
                for z in self.game.def.reported[node].clone() {
                    let p = self.game.def.report_unit[self.game.configs[truth][z] as usize];
                    let r = usize::from(!rng.reports.bernoulli(p));
                    belief.update(&self.game.report_likelihoods[z], r)?;
                }
            }
            let Some(a) = self.choose(policy, &x, &belief, truth) else { break };
            let (next, engaged) = self.step(&x, &a, true_mask, &mut rng);
            fired += a.fired();
            if info == Info::Noisy {
                for z in engaged {
                    belief.update(&self.game.engaged_likelihoods[z], 0)?;
                }
            }
            x = next;
        }
        let survivors = x.survivors();
        Ok(Outcome {
            delivered: self.game.terminal_value(&x) - f64::from(fired),
            losses: start - survivors,
            fired,
        })
    }

    /// One move played out: suppression draws, red's answer (its DP's, under `true_mask`),
    /// loss draws.
    pub fn resolve(
        &mut self,
        x: &State,
        a: &Action,
        true_mask: u8,
        suppress: &mut Stream,
        losses: &mut Stream,
    ) -> Resolution {
        let mut shots = x.shots.clone();
        for m in [Some(a.head), a.tail].into_iter().flatten().filter(|m| m.fire) {
            if let Some(z) = self.game.zone_of_edge[m.edge]
                && suppress.bernoulli(self.game.def.p_suppress)
            {
                shots[z] = 0;
            }
        }
        let (threats, engaged) = self.red_answer(x, a, &shots, true_mask);
        let moves = [Some(a.head), a.tail];
        let mut lost = [0u8; 2];
        for k in 0..2 {
            if let (true, Some(z), Some(m)) = (engaged[k], threats[k], moves[k]) {
                lost[k] = losses.binomial(u64::from(m.n), self.game.def.zones[z].p_kill) as u8;
            }
        }
        Resolution { shots, threats, engaged, lost }
    }

    /// The likelihood of a classification report on zone `z`.
    pub fn report_likelihood(&self, z: usize) -> &Likelihood {
        &self.game.report_likelihoods[z]
    }

    /// The likelihood of "zone `z` engaged" (a unit is there).
    pub fn engaged_likelihood(&self, z: usize) -> &Likelihood {
        &self.game.engaged_likelihoods[z]
    }

    fn step(
        &mut self,
        x: &State,
        a: &Action,
        true_mask: u8,
        rng: &mut EpisodeStreams,
    ) -> (State, Vec<usize>) {
        let r = self.resolve(x, a, true_mask, &mut rng.suppress, &mut rng.losses);
        (self.game.next(x, a, &r.shots, r.engaged, r.lost), r.engaged_zones())
    }
}

/// Mean and normal-approximation 95 % interval of a sample.
pub fn mean_ci95(xs: &[f64]) -> (f64, [f64; 2]) {
    let n = xs.len() as f64;
    if xs.is_empty() {
        return (f64::NAN, [f64::NAN, f64::NAN]);
    }
    let mean = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (mean, [mean, mean]);
    }
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    let half = 1.959_963_984_540_054 * libm::sqrt(var / n);
    (mean, [mean - half, mean + half])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A game on `nodes` nodes with node 0 the base.
    fn def(
        nodes: usize,
        edges: &[(usize, usize)],
        zones: &[(usize, f64)],
        formations: &[(u8, usize)],
    ) -> GameDef {
        GameDef {
            nodes,
            edges: edges.to_vec(),
            base: 0,
            formations: formations.iter().map(|&(size, target)| FormationDef { size, target }).collect(),
            zones: zones.iter().map(|&(edge, p_kill)| ZoneDef { edge, p_kill }).collect(),
            units: 1,
            decoys: 0,
            shots_per_unit: 1,
            munitions_per_vehicle: 2,
            p_suppress: 0.5,
            splits: true,
            report_unit: [0.05, 0.3, 0.8],
            reported: vec![Vec::new(); nodes],
        }
    }

    /// A red decision point: (state, action, shots after suppression).
    type Point = (State, Action, Vec<u8>);

    /// Every blue decision state and every red decision point reachable under any play.
    fn reachable(g: &Game, units: u8) -> (Vec<State>, Vec<Point>) {
        let (mut blue, mut red): (Vec<State>, Vec<Point>) = (Vec::new(), Vec::new());
        let mut todo = vec![g.initial()];
        while let Some(x) = todo.pop() {
            if g.mover(&x).is_none() || blue.contains(&x) {
                continue;
            }
            blue.push(x.clone());
            for a in g.actions(&x) {
                for (_, shots) in g.suppression(&x, &a) {
                    let threats = g.threats(&a, units, &shots);
                    if threats != [None, None] {
                        red.push((x.clone(), a, shots.clone()));
                    }
                    for e in red_options(threats) {
                        for (_, y) in g.branches(&x, &a, &shots, threats, e) {
                            todo.push(y);
                        }
                    }
                }
            }
        }
        (blue, red)
    }

    /// E[delivered] from x when blue plays `pi` (action index per blue state) and red `rho`
    /// (option index per red point): every path enumerated, no max or min anywhere.
    fn evaluate(
        g: &Game,
        units: u8,
        x: &State,
        pi: &[usize],
        blue: &[State],
        rho: &[usize],
        red: &[Point],
    ) -> f64 {
        if g.mover(x).is_none() {
            return g.terminal_value(x);
        }
        let i = blue.iter().position(|b| b == x).expect("reachable");
        let a = g.actions(x)[pi[i]];
        let mut v = -f64::from(a.fired());
        for (ps, shots) in g.suppression(x, &a) {
            let threats = g.threats(&a, units, &shots);
            let e = if threats == [None, None] {
                [false, false]
            } else {
                let k =
                    red.iter().position(|(rx, ra, rs)| rx == x && *ra == a && *rs == shots).expect("point");
                red_options(threats)[rho[k]]
            };
            for (p, y) in g.branches(x, &a, &shots, threats, e) {
                v += ps * p * evaluate(g, units, &y, pi, blue, rho, red);
            }
        }
        v
    }

    /// Steps a mixed-radix counter; false when it wraps.
    fn next_index(idx: &mut [usize], radix: &[usize]) -> bool {
        for (i, r) in idx.iter_mut().zip(radix) {
            *i += 1;
            if *i < *r {
                return true;
            }
            *i = 0;
        }
        false
    }

    /// max over every blue policy of min over every red policy of the expected delivery.
    fn brute_force(g: &Game, units: u8) -> (f64, u64) {
        let (blue, red) = reachable(g, units);
        let blue_radix: Vec<usize> = blue.iter().map(|x| g.actions(x).len()).collect();
        let red_radix: Vec<usize> =
            red.iter().map(|(_, a, s)| red_options(g.threats(a, units, s)).len()).collect();
        let (mut best, mut count) = (f64::NEG_INFINITY, 0u64);
        let mut pi = vec![0; blue.len()];
        loop {
            let mut worst = f64::INFINITY;
            let mut rho = vec![0; red.len()];
            loop {
                worst = worst.min(evaluate(g, units, &g.initial(), &pi, &blue, &rho, &red));
                count += 1;
                if !next_index(&mut rho, &red_radix) {
                    break;
                }
            }
            best = best.max(worst);
            if !next_index(&mut pi, &blue_radix) {
                break;
            }
        }
        (best, count)
    }

    #[test]
    fn the_table_value_equals_brute_force_over_every_blue_and_red_policy() {
        // One formation of two, two routes, a zone on each; splits and suppression allowed.
        let one =
            Game::new(def(4, &[(0, 1), (0, 2), (1, 3), (2, 3)], &[(0, 0.5), (3, 0.3)], &[(2, 3)])).unwrap();
        // Two formations (one and two vehicles) that must share a zone whose unit has one shot:
        // red holds its shot for the bigger group when it can.
        let mut d = def(4, &[(0, 1), (1, 3), (0, 2), (2, 3)], &[(1, 0.5), (3, 0.2)], &[(1, 3), (2, 3)]);
        d.splits = false;
        let two = Game::new(d).unwrap();
        for (name, g) in [("one", &one), ("two", &two)] {
            for c in 0..g.configs.len() {
                let m = g.unit_mask(c);
                let dp = Solver::new(m).value(g, &g.initial());
                let (bf, pairs) = brute_force(g, m);
                assert!((dp - bf).abs() < 1e-12, "{name}, units {m:#b}: DP {dp} vs brute force {bf}");
                assert!(pairs > 100, "{name}: only {pairs} policy pairs enumerated");
            }
        }
    }

    #[test]
    fn red_holds_its_one_shot_for_the_bigger_group() {
        // One route through one zone; formation 0 (one vehicle) crosses before formation 1 (two).
        let mut d = def(3, &[(0, 1), (1, 2)], &[(1, 0.5)], &[(1, 2), (2, 2)]);
        d.splits = false;
        d.p_suppress = 0.0;
        let g = Game::new(d).unwrap();
        let mut s = Solver::new(0b1);
        // Both groups reach node 1 first; then the single vehicle crosses the zone.
        let mut x = g.initial();
        for _ in 0..2 {
            let a = g.actions(&x)[0];
            x = g.branches(&x, &a, &x.shots.clone(), [None, None], [false, false]).remove(0).1;
        }
        let a = g.actions(&x)[0];
        assert_eq!(a.head.n, 1);
        let threats = g.threats(&a, 0b1, &x.shots);
        let (_, e) = g.red_min(&x, &a, &x.shots, threats, &mut |y| s.value(&g, y));
        assert_eq!(e, [false, false], "red should hold for the pair");
        // Red then engages the pair: 2 × (1 + 2 − 2 · 0.5) = 4 munitions delivered.
        assert!((s.value(&g, &g.initial()) - 4.0).abs() < 1e-12, "{}", s.value(&g, &g.initial()));
        // With a second shot red engages both: 2 × (3 − 0.5 − 1) = 3.
        let mut d2 = g.def.clone();
        d2.shots_per_unit = 2;
        let g2 = Game::new(d2).unwrap();
        assert!((Solver::new(0b1).value(&g2, &g2.initial()) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn configurations_are_every_placement_in_lexicographic_order() {
        let mut d = def(
            9,
            &[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)],
            &[(0, 0.25), (1, 0.25), (2, 0.25), (3, 0.25)],
            &[(3, 5)],
        );
        d.units = 2;
        d.decoys = 1;
        let g = Game::new(d).unwrap();
        assert_eq!(g.configs.len(), 12);
        assert_eq!(g.configs[0], [Content::Empty, Content::Decoy, Content::Unit, Content::Unit]);
        assert_eq!(g.configs[11], [Content::Unit, Content::Unit, Content::Decoy, Content::Empty]);
        assert!(g.configs.windows(2).all(|w| w[0] < w[1]));
        for n in 0..=7u8 {
            let s: f64 = binomial_pmf(n, 0.25).iter().sum();
            assert!((s - 1.0).abs() < 1e-12);
        }
        assert_eq!(binomial_pmf(2, 0.5), vec![0.25, 0.5, 0.25]);
    }

    #[test]
    fn bad_graphs_are_refused_with_the_reason() {
        let def = |n, e: &[(usize, usize)], z: &[(usize, f64)], f: &[(u8, usize)]| GameDef {
            units: 0,
            ..def(n, e, z, f)
        };
        let cyc = Game::new(def(3, &[(0, 1), (1, 0), (1, 2)], &[], &[(1, 2)])).unwrap_err();
        assert!(matches!(cyc, GameError::Cycle(_)), "{cyc:?}");
        let nopath = Game::new(def(3, &[(0, 1)], &[], &[(1, 2)])).unwrap_err();
        assert_eq!(nopath, GameError::NoPath(0));
        let two = Game::new(def(2, &[(0, 1)], &[(0, 0.2), (0, 0.3)], &[(1, 1)])).unwrap_err();
        assert_eq!(two, GameError::TwoZones(0));
        let p = Game::new(def(2, &[(0, 1)], &[(0, 1.5)], &[(1, 1)])).unwrap_err();
        assert_eq!(p, GameError::Probability("p_kill", 1.5));
    }

    #[test]
    fn episodes_are_paired_and_reproducible_and_the_oracle_bounds_the_table() {
        let mut d = def(4, &[(0, 1), (0, 2), (1, 3), (2, 3)], &[(0, 0.5), (3, 0.3)], &[(2, 3), (1, 3)]);
        d.reported = vec![vec![0, 1]; 4];
        let mut p = Player::new(Game::new(d).unwrap());
        let run = |p: &mut Player, pol| -> Vec<f64> {
            (0..300).map(|k| p.play(pol, Info::Noisy, 7, k).unwrap().delivered).collect()
        };
        let t1 = run(&mut p, Policy::Table);
        assert_eq!(t1, run(&mut p, Policy::Table));
        let oracle = run(&mut p, Policy::Oracle);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(mean(&oracle) >= mean(&t1) - 0.2, "{} vs {}", mean(&oracle), mean(&t1));
        // The same episode under two policies has the same true configuration.
        let k = 5;
        let truth = Stream::new(7, &format!("game/{k}/config")).below(p.game.configs.len() as u64) as usize;
        assert_eq!(
            p.play(Policy::Table, Info::Noisy, 7, k),
            p.play_config(Policy::Table, Info::Noisy, 7, k, truth)
        );
    }

    #[test]
    fn under_perfect_information_the_rollout_is_a_policy_improvement_over_the_table() {
        // Rollout with the exact evaluation W_m of the table's policy: at every state, for the
        // true units, max_a Q_m(x, a) ≥ W_m(x) (Bertsekas' rollout property).
        let mut d = def(4, &[(0, 1), (0, 2), (1, 3), (2, 3)], &[(0, 0.5), (3, 0.3)], &[(2, 3), (1, 3)]);
        d.reported = vec![vec![0, 1]; 4];
        let mut p = Player::new(Game::new(d).unwrap());
        for c in 0..p.game.configs.len() {
            let m = p.game.unit_mask(c);
            let x = p.game.initial();
            let base = p.base_value(m, &x);
            let best = p
                .game
                .actions(&x)
                .iter()
                .map(|a| p.q_fixed(&x, a, m, true))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(best >= base - 1e-12, "config {c}: {best} < {base}");
        }
    }
}
