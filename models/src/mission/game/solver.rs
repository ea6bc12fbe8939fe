//! The exact dynamic programme of the red configurations, memoised over states, one table for
//! every unit placement.
//!
//! The memo is a [`Memo`] (open addressing, fixed hash) keyed by what the game from a state
//! still reads ([`state_key`]: the groups still to finish, the finished vehicles' count, the
//! shots of the zones ahead) and the units that can still engage from it
//! ([`Game::live_units`]): placements that differ only in zones that are spent, cleared or
//! behind every group share their entries, and so do states that differ only in their
//! finished groups. The recursion runs on [`Packed`] states (fixed size, no allocation per
//! transition or red answer). The values are those of the per-placement `BTreeMap` memo over
//! `State`s it replaced, operation for operation (the tests
//! `case_a_tables_are_bit_for_bit_those_of_the_btreemap_solver` and
//! `the_table_keyed_by_what_the_game_still_reads_has_the_whole_state_tables_values_bit_for_bit`
//! pin them).

use super::def::{Action, Game, MAX_VEHICLES, Packed, State};
use super::memo::Memo;
use super::rules::MAX_NEXT;

/// The exact dynamic programme of every configuration (by its unit mask), memoised over
/// (state, live units): V(x) = max_a Q(x, a), V(terminal) = m_p · survivors. When red moves
/// (issue 17), over (state, configuration): after each move red's configuration c becomes c′
/// with probability T(c, c′), so the next states are scored by Σ_c′ T(c, c′) V_c′(x′).
#[derive(Clone, Debug, Default)]
pub struct Solver {
    memo: Memo,
}

impl Solver {
    /// An empty solver.
    pub fn new() -> Solver {
        Solver::default()
    }

    /// (State, live units) entries solved so far (the size of the table: states where a unit
    /// can still engage and a group still moves).
    pub fn states(&self) -> usize {
        self.memo.len()
    }

    /// Bytes the table holds (its allocated capacity).
    pub fn bytes(&self) -> usize {
        self.memo.bytes()
    }

    /// V(x) when red is `red` ([`Game::red_key`]: a static red's unit mask, a moving red's
    /// configuration): the munitions delivered in expectation from x under optimal play by
    /// both sides.
    pub fn value(&mut self, game: &Game, red: u16, x: &State) -> f64 {
        self.value_packed(game, red, &Packed::of(x))
    }

    /// The key of x when red is `red`, with the red it is solved under, or its value if x is
    /// not held. Two kinds of state are not held, their value being m_p · survivors: the end
    /// (no group left to move), and a state where no unit can still engage. For a static red
    /// that value is the recursion's bit for bit (every action without a munition then has
    /// Q = −0.0 + 1.0 · (−0.0 + 1.0 · V(x′)) with x′ the same survivors, exactly V(x′); one with
    /// a munition is about one less; so the maximum is exactly m_p · survivors). A static red
    /// is solved under its live units (placements that differ only in spent, cleared or passed
    /// zones share entries); a moving red under its configuration, the key holding its index
    /// (a unit may move into a zone ahead, so nothing is shared), and with no live zone left
    /// (no zone with shots on an edge still to be taken) no unit can engage whatever moves.
    /// The state part of the key is [`state_key`]'s.
    fn key(game: &Game, red: u16, x: &Packed) -> Result<(u128, u16), f64> {
        let Some((state, ahead)) = state_key(game, x) else { return Err(game.terminal_packed(x)) };
        match game.transition {
            None => {
                let units = game.live_units(x, ahead, red as u8);
                if units == 0 {
                    return Err(game.terminal_packed(x));
                }
                // At most 120 bits of state and 8 of units.
                Ok((state << 8 | u128::from(units), u16::from(units)))
            }
            Some(_) => {
                if game.live_zones(x, ahead) == 0 {
                    return Err(game.terminal_packed(x));
                }
                // At most 128 bits (`Game::new` checks 127 for its own, one bit longer key).
                Ok((state << game.config_bits() | u128::from(red), red))
            }
        }
    }

    fn value_packed(&mut self, game: &Game, red: u16, x: &Packed) -> f64 {
        match Solver::key(game, red, x) {
            Err(v) => v,
            Ok((key, red)) => self.memo.get(key).unwrap_or_else(|| self.solve(game, red, x, key)),
        }
    }

    /// The values of the next states `ys` of a move made while red is `red`, in order. A
    /// static red: each state's value, their slots touched first, then each read or solved. A
    /// moving red: red moves once the move is played out, so each is Σ_c' T(red, c') V_c'(y).
    fn values_packed(&mut self, game: &Game, red: u16, ys: &[Packed], out: &mut [f64]) {
        if let Some(t) = &game.transition {
            for (y, o) in ys.iter().zip(out) {
                let mut v = 0.0;
                for &(c, q) in t.row(usize::from(red)) {
                    v += q * self.value_packed(game, c as u16, y);
                }
                *o = v;
            }
            return;
        }
        assert!(ys.len() <= MAX_NEXT, "{} next states in one batch: at most {MAX_NEXT}", ys.len());
        let mut keys = [Err(0.0); MAX_NEXT];
        for (k, y) in keys.iter_mut().zip(ys) {
            *k = Solver::key(game, red, y);
        }
        let keys = &keys[..ys.len()];
        self.memo.touch(keys.iter().filter_map(|k| k.ok().map(|k| k.0)));
        for ((y, k), o) in ys.iter().zip(keys).zip(out) {
            *o = match *k {
                Err(v) => v,
                Ok((key, live)) => self.memo.get(key).unwrap_or_else(|| self.solve(game, live, y, key)),
            };
        }
    }

    /// Solves x (not held) when red is `red` and holds its value.
    fn solve(&mut self, game: &Game, red: u16, x: &Packed, key: u128) -> f64 {
        let actions = game.actions_in(x.groups(), x.shots());
        let units = game.units_of(red);
        let qs = game.qs_packed(x, &actions, units, &mut |ys, out| self.values_packed(game, red, ys, out));
        let best = qs.into_iter().fold(f64::NEG_INFINITY, f64::max);
        self.memo.insert(key, best);
        best
    }

    /// The table's action at x when red is `red`: the first action of [`Game::actions`] with
    /// the highest Q.
    pub fn best(&mut self, game: &Game, red: u16, x: &State) -> Option<Action> {
        let p = Packed::of(x);
        let actions = game.actions(x);
        let units = game.units_of(red);
        let mut qs = game
            .qs_packed(&p, &actions, units, &mut |ys, out| self.values_packed(game, red, ys, out))
            .into_iter();
        argmax(actions, |_| qs.next().unwrap_or(f64::NAN))
    }

    /// Red's best answer to `a` at x after the suppression outcome `shots` when red is `red`:
    /// (the zones that could engage each move, the engagements).
    pub(super) fn red_answer(
        &mut self,
        game: &Game,
        red: u16,
        x: &State,
        a: &Action,
        shots: &[u8],
    ) -> ([Option<usize>; 2], [bool; 2]) {
        let threats = game.threats(a, game.units_of(red), shots);
        if threats == [None, None] {
            return (threats, [false, false]);
        }
        let p = Packed::of(x);
        let (_, e) =
            game.red_min_packed(&p, a, shots, threats, &mut |ys, out| self.values_packed(game, red, ys, out));
        (threats, e)
    }
}

/// The state part of the table's key of x, with the zones on an edge some group can still
/// take (a mask); None at the end (no group left to move). The key is the same for every state
/// whose game from here on is the same bit for bit: a 1 bit, then 11 bits per group still to
/// finish, in turn order (formation 2, node 5, vehicles 3, moved 1: [`State::key`]'s fields),
/// then 4 bits of the vehicles of the finished groups (at most [`MAX_VEHICLES`] = 9), then 2
/// bits of shots per zone, those of a zone no group can still reach written as 0. At most
/// 1 + 9 · 11 + 4 + 8 · 2 = 120 bits; the leading 1 marks where the groups start (their count
/// is the key's length).
///
/// Why this loses nothing: a finished group never moves and is never the mover; its place in
/// the turn order, its node, its flag and how its vehicles are split into groups are read by
/// nothing but the survivors' count of the end values (an integer: m_p · survivors, exact); and
/// no action from x or later takes an edge whose zone is behind every group, so those shots are
/// never read. Two states with the same key therefore have the same actions, the same next
/// keys and the same end values, and the recursion computes the same bits for both.
fn state_key(game: &Game, x: &Packed) -> Option<(u128, u8)> {
    const { assert!(MAX_VEHICLES < 16, "the finished vehicles' count has 4 bits") };
    let (mut k, mut finished, mut ahead, mut to_move) = (1u128, 0u128, 0u8, false);
    for g in x.groups() {
        if game.finished(g) {
            finished += u128::from(g.n);
            continue;
        }
        // A group still to finish that has not moved this round: someone moves (the mover is
        // the first of them, [`Game::mover_in`]).
        to_move |= !g.moved;
        ahead |= game.ahead[usize::from(g.formation)][usize::from(g.node)];
        k = (k << 11)
            | (u128::from(g.formation) << 9)
            | (u128::from(g.node) << 4)
            | (u128::from(g.n) << 1)
            | u128::from(g.moved);
    }
    if !to_move {
        return None;
    }
    k = k << 4 | finished;
    for (z, &s) in x.shots().iter().enumerate() {
        let s = if ahead >> z & 1 == 1 { s } else { 0 };
        k = (k << 2) | u128::from(s);
    }
    Some((k, ahead))
}

/// The first action with the highest score (ties within 1e-12 go to the earlier action).
pub(super) fn argmax(actions: Vec<Action>, mut score: impl FnMut(&Action) -> f64) -> Option<Action> {
    let mut best: Option<(f64, Action)> = None;
    for a in actions {
        let s = score(&a);
        if best.as_ref().is_none_or(|(b, _)| s > *b + 1e-12) {
            best = Some((s, a));
        }
    }
    best.map(|(_, a)| a)
}

#[cfg(test)]
mod tests {
    use super::super::def::tests::def;
    use super::super::def::{Group, Move, Packed};
    use super::super::rules::{one_by_one, red_options};
    use super::*;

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
                red_options(threats).nth(rho[k]).expect("option")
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
            red.iter().map(|(_, a, s)| red_options(g.threats(a, units, s)).count()).collect();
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
                let dp = Solver::new().value(g, m.into(), &g.initial());
                let (bf, pairs) = brute_force(g, m);
                assert!((dp - bf).abs() < 1e-12, "{name}, units {m:#b}: DP {dp} vs brute force {bf}");
                assert!(pairs > 100, "{name}: only {pairs} policy pairs enumerated");
            }
        }
    }

    /// The state of a packed key ([`State::key`]) of a game with `zones` zones.
    fn state_of_key(mut k: u128, zones: usize) -> State {
        let mut shots = vec![0u8; zones];
        for s in shots.iter_mut().rev() {
            *s = (k & 0b11) as u8;
            k >>= 2;
        }
        let mut groups = Vec::new();
        while k >> 11 != 0 {
            let b = (k & 0x7ff) as u16;
            groups.push(Group {
                formation: (b >> 9) as u8,
                node: ((b >> 4) & 0x1f) as u8,
                n: ((b >> 1) & 0b111) as u8,
                moved: b & 1 == 1,
            });
            k >>= 11;
        }
        assert_eq!(k as usize, groups.len(), "the group count heads the key");
        groups.reverse();
        State { groups, shots }
    }

    /// FNV-1a over every unit placement's table of case A as the per-placement solver held it
    /// (every state reachable under the placement, in key order): each state's key, the bits of
    /// its value and the table's action there.
    fn case_a_digest() -> (u64, usize) {
        let text = include_str!("../../../../scenarios/case_a.ron");
        let scenario = crate::Scenario::parse(text, "case_a.ron").unwrap();
        let crate::World::Airships(w) = &scenario.world else { panic!("case A is an airship world") };
        let g = w.mission.as_ref().unwrap().game.clone();
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
            }
        };
        let masks: std::collections::BTreeSet<u8> = (0..g.configs.len()).map(|c| g.unit_mask(c)).collect();
        let mut s = Solver::new();
        let mut states = 0;
        for m in masks {
            eat(s.value(&g, m.into(), &g.initial()).to_bits());
            // The keys of the old per-placement table: every state reachable under m.
            let mut seen = std::collections::BTreeSet::new();
            let mut todo = vec![g.initial()];
            while let Some(x) = todo.pop() {
                if !seen.insert(x.key()) {
                    continue;
                }
                for a in g.actions(&x) {
                    for (_, shots) in g.suppression(&x, &a) {
                        let threats = g.threats(&a, m, &shots);
                        for e in red_options(threats) {
                            todo.extend(g.branches(&x, &a, &shots, threats, e).into_iter().map(|(_, y)| y));
                        }
                    }
                }
            }
            states += seen.len();
            for k in seen {
                let x = state_of_key(k, g.def.zones.len());
                assert_eq!(x.key(), k);
                eat(k as u64);
                eat((k >> 64) as u64);
                eat(s.value(&g, m.into(), &x).to_bits());
                let code = |mv: &Move| (mv.edge as u64) << 8 | u64::from(mv.n) << 1 | u64::from(mv.fire);
                match s.best(&g, m.into(), &x) {
                    None => eat(u64::MAX),
                    Some(a) => {
                        eat(code(&a.head));
                        eat(a.tail.as_ref().map_or(u64::MAX - 1, code));
                    }
                }
            }
        }
        (h, states)
    }

    #[test]
    fn case_a_tables_are_bit_for_bit_those_of_the_btreemap_solver() {
        // The digest of main's BTreeMap solver (b1635ff) over case A's six unit placements.
        let (h, states) = case_a_digest();
        assert_eq!((h, states), (0x074b_79a5_c858_4962, 199_590), "{h:#x}");
    }

    /// The solver as it was before its key dropped what the game from a state no longer
    /// reads (cc5bbfe^): the same recursion and the same states not held, keyed by the whole
    /// state ([`State::key`]: every group in turn order, every zone's shots) and the red.
    #[derive(Default)]
    struct WholeStateSolver {
        memo: std::collections::BTreeMap<(u128, u16), f64>,
    }

    impl WholeStateSolver {
        fn value(&mut self, g: &Game, red: u16, x: &Packed) -> f64 {
            let Some((_, ahead)) = state_key(g, x) else { return g.terminal_packed(x) };
            assert!(g.mover_in(x.groups()).is_some(), "{x:?}: state_key found a group to move");
            let (red, live) = match g.transition {
                None => (u16::from(g.live_units(x, ahead, red as u8)), g.live_units(x, ahead, red as u8)),
                Some(_) => (red, g.live_zones(x, ahead)),
            };
            if live == 0 {
                return g.terminal_packed(x);
            }
            let key = (x.state().key(), red);
            if let Some(v) = self.memo.get(&key) {
                return *v;
            }
            let actions = g.actions_in(x.groups(), x.shots());
            let qs = g.qs_packed(x, &actions, g.units_of(red), &mut |ys, out| {
                for (y, o) in ys.iter().zip(out) {
                    *o = match &g.transition {
                        None => self.value(g, red, y),
                        Some(t) => {
                            let mut v = 0.0;
                            for &(c, q) in t.row(usize::from(red)) {
                                v += q * self.value(g, c as u16, y);
                            }
                            v
                        }
                    };
                }
            });
            let best = qs.into_iter().fold(f64::NEG_INFINITY, f64::max);
            self.memo.insert(key, best);
            best
        }
    }

    #[test]
    fn the_table_keyed_by_what_the_game_still_reads_has_the_whole_state_tables_values_bit_for_bit() {
        // Three formations (one, one and two vehicles) that all cross the base's zone, split,
        // finish at different times and share zones; two units of two shots among four zones:
        // states that differ only in their finished groups or in the shots of zones behind
        // every group share an entry, and a zone's second shot matters.
        let edges = [(0, 1), (1, 2), (1, 3), (2, 4), (3, 4), (4, 5), (2, 5)];
        let zones = [(0, 0.3), (1, 0.4), (4, 0.25), (5, 0.5)];
        let mut d = def(6, &edges, &zones, &[(1, 5), (1, 4), (2, 5)]);
        (d.units, d.shots_per_unit) = (2, 2);
        let fixed = Game::new(d.clone()).unwrap();
        d.red_moves = super::super::RedMoves::Relocate(0.3);
        let moving = Game::new(d).unwrap();
        for g in [&fixed, &moving] {
            let (mut s, mut whole) = (Solver::new(), WholeStateSolver::default());
            let mut states: Vec<State> = Vec::new();
            for c in 0..g.configs.len() {
                for x in reachable(g, g.unit_mask(c)).0 {
                    if !states.contains(&x) {
                        states.push(x);
                    }
                }
            }
            let with_finished = states.iter().filter(|x| x.groups.iter().any(|gr| g.finished(gr))).count();
            assert!(
                states.len() > 3000 && with_finished > 2000,
                "{} states, {with_finished} with a finished group",
                states.len()
            );
            for c in 0..g.configs.len() {
                let red = g.red_key(c);
                for x in &states {
                    let (a, b) = (s.value(g, red, x), whole.value(g, red, &Packed::of(x)));
                    assert_eq!(a.to_bits(), b.to_bits(), "configuration {c}, {x:?}: {a} against {b}");
                }
            }
            // Static: 967 entries against 7 656; moving: 1 944 against 26 766.
            assert!(s.states() * 3 < whole.memo.len(), "{} entries against {}", s.states(), whole.memo.len());
        }
    }

    #[test]
    fn the_shared_red_answers_give_every_q_bit_for_bit() {
        let d = def(4, &[(0, 1), (0, 2), (1, 3), (2, 3)], &[(0, 0.5), (3, 0.3)], &[(2, 3), (1, 3)]);
        let g = Game::new(d).unwrap();
        for units in [0b01, 0b10, 0b11] {
            let mut s = Solver::new();
            let (blue, _) = reachable(&g, units);
            assert!(blue.len() > 20, "{} states", blue.len());
            for x in &blue {
                let p = Packed::of(x);
                let actions = g.actions(x);
                let mut value = |y: &Packed| s.value(&g, units.into(), &y.state());
                let mut values = one_by_one(&mut value);
                let shared = g.qs_packed(&p, &actions, units, &mut values);
                for (a, q) in actions.iter().zip(shared) {
                    assert_eq!(g.q_packed(&p, a, units, &mut values).to_bits(), q.to_bits(), "{x:?} {a:?}");
                }
            }
        }
    }

    #[test]
    fn a_moving_red_values_equal_a_hand_computation_and_a_red_that_never_moves_is_static() {
        // Base 0 → 1 → 2, zone 0 on (0, 1), zone 1 on (1, 2), one vehicle, one unit, p_kill and
        // p_suppress 0.5, m_p = 2. Configurations: 0 = [Empty, Unit], 1 = [Unit, Empty]. Static:
        // V = 1 in both (red engages the one crossing its zone: 2 · 0.5). Moving, Relocate(0.5):
        // every zone has its shot and after each move the unit goes to the other zone w.p. 0.5.
        // From node 1 with zone 1 loaded: 1 if the unit is there, 2 if not; from the base
        // under 0: no engagement, then 0.5 · 1 + 0.5 · 2 = 1.5; under 1: red engages on
        // (0, 1) (0.5 · 1.5 = 0.75 against 1.5 if it holds), and firing first gives
        // −1 + 0.5 · 1.5 + 0.5 · 0.75 = 0.125: V = 0.75.
        let mut d = def(3, &[(0, 1), (1, 2)], &[(0, 0.5), (1, 0.5)], &[(1, 2)]);
        d.splits = false;
        let g = Game::new(d.clone()).unwrap();
        for c in 0..2 {
            assert!((Solver::new().value(&g, g.red_key(c), &g.initial()) - 1.0).abs() < 1e-12);
        }
        d.red_moves = super::super::RedMoves::Relocate(0.5);
        let moving = Game::new(d.clone()).unwrap();
        let mut s = Solver::new();
        let v: Vec<f64> = (0..2).map(|c| s.value(&moving, moving.red_key(c), &moving.initial())).collect();
        assert!((v[0] - 1.5).abs() < 1e-12 && (v[1] - 0.75).abs() < 1e-12, "{v:?}");
        // A red that never moves (Relocate(0)) has the static red's values, with every zone's
        // shot: the two-formation game of the brute-force test, every configuration.
        let mut d = def(4, &[(0, 1), (1, 3), (0, 2), (2, 3)], &[(1, 0.5), (3, 0.2)], &[(1, 3), (2, 3)]);
        d.splits = false;
        let fixed = Game::new(d.clone()).unwrap();
        d.red_moves = super::super::RedMoves::Relocate(0.0);
        let still = Game::new(d).unwrap();
        for c in 0..fixed.configs.len() {
            let a = Solver::new().value(&fixed, fixed.red_key(c), &fixed.initial());
            let b = Solver::new().value(&still, still.red_key(c), &still.initial());
            assert!((a - b).abs() < 1e-12, "configuration {c}: static {a}, never moving {b}");
        }
    }

    #[test]
    fn red_holds_its_one_shot_for_the_bigger_group() {
        // One route through one zone; formation 0 (one vehicle) crosses before formation 1 (two).
        let mut d = def(3, &[(0, 1), (1, 2)], &[(1, 0.5)], &[(1, 2), (2, 2)]);
        d.splits = false;
        d.p_suppress = 0.0;
        let g = Game::new(d).unwrap();
        let mut s = Solver::new();
        // Both groups reach node 1 first; then the single vehicle crosses the zone.
        let mut x = g.initial();
        for _ in 0..2 {
            let a = g.actions(&x)[0];
            x = g.branches(&x, &a, &x.shots.clone(), [None, None], [false, false]).remove(0).1;
        }
        let a = g.actions(&x)[0];
        assert_eq!(a.head.n, 1);
        let threats = g.threats(&a, 0b1, &x.shots);
        let (_, e) = g.red_min(&x, &a, &x.shots, threats, &mut |y| s.value(&g, 0b1, y));
        assert_eq!(e, [false, false], "red should hold for the pair");
        // Red then engages the pair: 2 × (1 + 2 − 2 · 0.5) = 4 munitions delivered.
        assert!((s.value(&g, 0b1, &g.initial()) - 4.0).abs() < 1e-12, "{}", s.value(&g, 0b1, &g.initial()));
        // With a second shot red engages both: 2 × (3 − 0.5 − 1) = 3.
        let mut d2 = g.def.clone();
        d2.shots_per_unit = 2;
        let g2 = Game::new(d2).unwrap();
        assert!((Solver::new().value(&g2, 0b1, &g2.initial()) - 3.0).abs() < 1e-12);
    }
}
