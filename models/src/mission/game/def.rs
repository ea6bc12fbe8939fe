//! The game's definitions: its limits, a zone's contents, the definition a scenario builds, the
//! validated [`Game`] with its red configurations, and the blue state and action types.

use super::red::{Content, RedMoves, transition};
use crate::mission::bayes::{BayesError, Likelihood, Transition};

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
    /// How red moves between decision epochs.
    pub red_moves: RedMoves,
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
    /// Red's transition matrix is unusable (configurations, the reason).
    Transition(usize, BayesError),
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
            GameError::Transition(n, BayesError::Shape) => {
                write!(f, "red's transition needs {n} rows of {n} entries, one per configuration")
            }
            GameError::Transition(_, e) => write!(f, "red's transition: {e}"),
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

/// A packed key of groups and shots: 4 bits for the group count, then 11 bits per group
/// (formation 2, node 5, vehicles 3, moved 1), then 2 bits per zone; at most 4 + 9 · 11 + 8 · 2
/// = 119 bits (the solver appends 8 bits of live units: still short of 128).
fn key_of(groups: &[Group], shots: &[u8]) -> u128 {
    let mut k: u128 = groups.len() as u128;
    for g in groups {
        k = (k << 11)
            | (u128::from(g.formation) << 9)
            | (u128::from(g.node) << 4)
            | (u128::from(g.n) << 1)
            | u128::from(g.moved);
    }
    for &s in shots {
        k = (k << 2) | u128::from(s);
    }
    k
}

impl State {
    /// The packed key ([`key_of`]).
    pub(super) fn key(&self) -> u128 {
        key_of(&self.groups, &self.shots)
    }

    /// Healthy vehicles in all.
    pub fn survivors(&self) -> u32 {
        self.groups.iter().map(|g| u32::from(g.n)).sum()
    }
}

/// Most groups of a state: every group has a vehicle.
const MAX_GROUPS: usize = MAX_VEHICLES as usize;

/// A blue state in fixed-size form: the solver's working copy of a [`State`], the same groups
/// and shots without an allocation (it is `Copy`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Packed {
    groups: [Group; MAX_GROUPS],
    len: u8,
    shots: [u8; MAX_ZONES],
    zones: u8,
}

impl Packed {
    /// The groups and shots given (at most [`MAX_GROUPS`] and [`MAX_ZONES`]: a game's states
    /// never hold more).
    pub(super) fn new(groups: &[Group], shots: &[u8]) -> Packed {
        assert!(groups.len() <= MAX_GROUPS, "{} groups: a state holds at most {MAX_GROUPS}", groups.len());
        assert!(shots.len() <= MAX_ZONES, "{} zones: a state holds at most {MAX_ZONES}", shots.len());
        let none = Group { formation: 0, node: 0, n: 0, moved: false };
        let mut p = Packed { groups: [none; MAX_GROUPS], len: 0, shots: [0; MAX_ZONES], zones: 0 };
        p.groups[..groups.len()].copy_from_slice(groups);
        p.shots[..shots.len()].copy_from_slice(shots);
        (p.len, p.zones) = (groups.len() as u8, shots.len() as u8);
        p
    }

    /// The packed form of `x`.
    pub(super) fn of(x: &State) -> Packed {
        Packed::new(&x.groups, &x.shots)
    }

    /// The [`State`] it holds.
    pub(super) fn state(&self) -> State {
        State { groups: self.groups().to_vec(), shots: self.shots().to_vec() }
    }

    /// The groups, in turn order.
    pub(super) fn groups(&self) -> &[Group] {
        &self.groups[..usize::from(self.len)]
    }

    /// Shots left in each zone.
    pub(super) fn shots(&self) -> &[u8] {
        &self.shots[..usize::from(self.zones)]
    }

    /// Healthy vehicles in all.
    pub(super) fn survivors(&self) -> u32 {
        self.groups().iter().map(|g| u32::from(g.n)).sum()
    }

    /// Removes group `i` and puts `parts` in its place (turn order kept); `shots` replaces the
    /// shots.
    pub(super) fn replace(&self, i: usize, parts: &[Group], shots: &[u8]) -> Packed {
        let g = self.groups();
        let mut out = [g[0]; MAX_GROUPS + 1];
        let mut n = 0;
        for part in g[..i].iter().chain(parts).chain(&g[i + 1..]) {
            out[n] = *part;
            n += 1;
        }
        Packed::new(&out[..n], shots)
    }

    /// Clears every group's moved flag (a new round).
    pub(super) fn new_round(&mut self) {
        for g in &mut self.groups[..usize::from(self.len)] {
            g.moved = false;
        }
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
    pub(super) fn moves(&self) -> impl Iterator<Item = &Move> {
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
    pub(super) out: Vec<Vec<usize>>,
    pub(super) zone_of_edge: Vec<Option<usize>>,
    /// useful[f][e]: edge e leads (or is on the way) to formation f's target.
    pub(super) useful: Vec<Vec<bool>>,
    /// ahead[f][n]: the zones (a mask) on the useful edges a group of formation f at node n
    /// can still take, on its way or later.
    pub(super) ahead: Vec<Vec<u8>>,
    pub(super) report_likelihoods: Vec<Likelihood>,
    pub(super) engaged_likelihoods: Vec<Likelihood>,
    /// Red's moves between decision epochs (None: red is static).
    pub transition: Option<Transition>,
}

fn check_p(what: &'static str, p: f64) -> Result<(), GameError> {
    if p.is_finite() && (0.0..=1.0).contains(&p) { Ok(()) } else { Err(GameError::Probability(what, p)) }
}

impl Game {
    /// The zone on edge `edge`, if any.
    pub fn zone_of(&self, edge: usize) -> Option<usize> {
        self.zone_of_edge.get(edge).copied().flatten()
    }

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
        let ahead = useful
            .iter()
            .map(|u: &Vec<bool>| {
                let mut ahead = vec![0u8; def.nodes];
                // The graph is acyclic: a fixed point after at most `nodes` sweeps.
                loop {
                    let mut changed = false;
                    for (e, &(a, b)) in def.edges.iter().enumerate() {
                        if !u[e] {
                            continue;
                        }
                        let here = zone_of_edge[e].map_or(0, |z: usize| 1u8 << z) | ahead[b];
                        if ahead[a] | here != ahead[a] {
                            ahead[a] |= here;
                            changed = true;
                        }
                    }
                    if !changed {
                        break ahead;
                    }
                }
            })
            .collect();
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
        if let RedMoves::Relocate(p) = def.red_moves {
            check_p("red_moves.Relocate", p)?;
        }
        let transition =
            transition(&def.red_moves, &configs).map_err(|e| GameError::Transition(configs.len(), e))?;
        let vehicles: u32 = def.formations.iter().map(|f| u32::from(f.size)).sum();
        let bits = 4 + 11 * vehicles + 2 * def.zones.len() as u32 + config_bits(configs.len());
        if transition.is_some() && bits > 127 {
            // A moving red's table is keyed by the packed state and the configuration (the
            // live-units sharing of a static red does not hold: a unit may move into a zone ahead).
            return Err(GameError::TooLarge("bits in a moving red's state key", bits as usize, 127));
        }
        Ok(Game {
            def,
            configs,
            out,
            zone_of_edge,
            useful,
            ahead,
            report_likelihoods,
            engaged_likelihoods,
            transition,
        })
    }

    /// Bits of a configuration index in a moving red's table key.
    pub(super) fn config_bits(&self) -> u32 {
        config_bits(self.configs.len())
    }
}

/// Bits that hold every index below `n`.
fn config_bits(n: usize) -> u32 {
    usize::BITS - n.saturating_sub(1).leading_zeros()
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A game on `nodes` nodes with node 0 the base.
    pub(in crate::mission::game) fn def(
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
            red_moves: RedMoves::Static,
        }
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
    }

    #[test]
    fn a_configuration_prints_as_the_scenario_writes_it_and_reads_back() {
        let c = [Content::Unit, Content::Unit, Content::Empty, Content::Decoy];
        let text = Content::ron_list(&c);
        assert_eq!(text, "[Unit, Unit, Empty, Decoy]");
        assert_eq!(ron::from_str::<Vec<Content>>(&text).unwrap(), c);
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
    fn relocation_moves_one_unit_to_a_zone_without_one_and_rows_are_checked() {
        let mut d = def(
            9,
            &[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)],
            &[(0, 0.25), (1, 0.25), (2, 0.25), (3, 0.25)],
            &[(3, 5)],
        );
        (d.units, d.decoys, d.red_moves) = (2, 1, RedMoves::Relocate(0.4));
        let g = Game::new(d.clone()).unwrap();
        let t = g.transition.as_ref().unwrap();
        // [Unit, Unit, Decoy, Empty] (11): stays with 0.6; each unit to zone 2 (swapping with the
        // decoy) or zone 3, 0.1 each: four other configurations.
        let c = g
            .configs
            .iter()
            .position(|c| *c == [Content::Unit, Content::Unit, Content::Decoy, Content::Empty]);
        let row = t.row(c.unwrap());
        assert_eq!(row.len(), 5, "{row:?}");
        let stay = row.iter().find(|(j, _)| Some(*j) == c).unwrap().1;
        assert!((stay - 0.6).abs() < 1e-12);
        let to = [Content::Decoy, Content::Unit, Content::Unit, Content::Empty];
        let j = g.configs.iter().position(|c| *c == to).unwrap();
        assert!((row.iter().find(|(k, _)| *k == j).unwrap().1 - 0.1).abs() < 1e-12);
        d.red_moves = RedMoves::Matrix(vec![vec![1.0 / 12.0; 12]; 11]);
        assert_eq!(Game::new(d.clone()).unwrap_err(), GameError::Transition(12, BayesError::Shape));
        let mut rows = vec![vec![1.0 / 12.0; 12]; 12];
        rows[3][0] = -0.1;
        d.red_moves = RedMoves::Matrix(rows);
        assert!(matches!(
            Game::new(d).unwrap_err(),
            GameError::Transition(12, BayesError::OutOfRange(3, 0, _))
        ));
    }
}
