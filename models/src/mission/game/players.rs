//! The players: blue's policies (the offline table, the rollout, greedy, the oracle), red's
//! fixed answer, and episodes paired across policies.

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use engine::Stream;
use serde::{Deserialize, Serialize};

use super::def::{Action, Game, State};
use super::solver::{Solver, argmax};
use crate::mission::bayes::{BayesError, Belief, Filter, Likelihood};

/// A blue policy of `idcfd game` (in scenarios by its variant name, `Rollout`; on the command
/// line and in summaries by [`Policy::name`], `rollout`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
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
    /// Every policy, in the order messages list them.
    pub const ALL: [Policy; 4] = [Policy::Table, Policy::Rollout, Policy::Greedy, Policy::Oracle];

    /// Its name: the one table of names, read both ways ([`FromStr`] searches it).
    pub fn name(self) -> &'static str {
        match self {
            Policy::Table => "table",
            Policy::Rollout => "rollout",
            Policy::Greedy => "greedy",
            Policy::Oracle => "oracle",
        }
    }
}

impl fmt::Display for Policy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Policy {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Policy, UnknownName> {
        UnknownName::find("policy", &Policy::ALL, Policy::name, s)
    }
}

/// What blue knows of red (in scenarios by its variant name, `Noisy`; on the command line and
/// in summaries by [`Info::name`], `noisy`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
pub enum Info {
    /// The true configuration (the belief is a point mass on it: case A).
    Perfect,
    /// A uniform prior, updated by noisy reports and by engagements.
    Noisy,
}

impl Info {
    /// Every kind of information, in the order messages list them.
    pub const ALL: [Info; 2] = [Info::Perfect, Info::Noisy];

    /// Its name: the one table of names, read both ways ([`FromStr`] searches it).
    pub fn name(self) -> &'static str {
        match self {
            Info::Perfect => "perfect",
            Info::Noisy => "noisy",
        }
    }
}

impl fmt::Display for Info {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Info {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Info, UnknownName> {
        UnknownName::find("information", &Info::ALL, Info::name, s)
    }
}

/// A name that is none of an enum's names: what kind of value was meant, the name given, and
/// every name allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// What the name should have named ("policy", "information").
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The names allowed, in table order.
    pub expected: Vec<&'static str>,
}

impl UnknownName {
    /// The value of `all` whose name is `s`.
    fn find<T: Copy>(
        what: &'static str,
        all: &[T],
        name: fn(T) -> &'static str,
        s: &str,
    ) -> Result<T, UnknownName> {
        all.iter().copied().find(|&x| name(x) == s).ok_or_else(|| UnknownName {
            what,
            name: s.to_owned(),
            expected: all.iter().map(|&x| name(x)).collect(),
        })
    }
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown {} {:?}: ", self.what, self.name)?;
        let n = self.expected.len();
        for (i, e) in self.expected.iter().enumerate() {
            let sep = match i {
                0 => "",
                i if i + 1 == n => " or ",
                _ => ", ",
            };
            write!(f, "{sep}{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for UnknownName {}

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

/// What blue learns of its own losses in an episode of the abstract game (issue 17): a model of
/// the detection layer of the airships, with figures measured there. The default is perfect: every
/// loss known at once, no false alarm, and no draw made.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Detection {
    /// Probability that a loss is never known: the vehicle stays in blue's state (a ghost) and
    /// delivers nothing. Ghosts are counted per formation; a later victim of that formation is a
    /// ghost with probability ghosts / the group's vehicles (a lost vehicle is not lost twice).
    pub miss: f64,
    /// Probability, at each epoch, that a healthy vehicle of the moving group is taken for lost
    /// (a false alarm, counted as lost as `CountAsLost` does: it delivers nothing).
    pub false_alarm_per_epoch: f64,
}

/// The random streams of one episode: the same for every policy (paired seeds).
struct EpisodeStreams {
    reports: Stream,
    suppress: Stream,
    losses: Stream,
    red: Stream,
    detect: Stream,
}

/// The offline table, the solver of every unit mask (one [`Solver`] table shared by the
/// placements) and the evaluations of the table's policy, shared by every episode.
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
    /// What blue learns of its losses in [`Player::play`] (default: everything, at once).
    pub detection: Detection,
    solver: Solver,
    placements: usize,
    table_actions: BTreeMap<u128, Option<Action>>,
    base_values: BTreeMap<(u16, u128), f64>,
}

impl Player {
    /// Solves every configuration from the start and picks c*.
    pub fn new(game: Game) -> Player {
        let mut solver = Solver::new();
        let x0 = game.initial();
        let config_values: Vec<f64> =
            (0..game.configs.len()).map(|c| solver.value(&game, game.red_key(c), &x0)).collect();
        let placements = (0..game.configs.len())
            .map(|c| game.red_key(c))
            .collect::<std::collections::BTreeSet<u16>>()
            .len();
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
            detection: Detection::default(),
            solver,
            placements,
            table_actions: BTreeMap::new(),
            base_values: BTreeMap::new(),
        }
    }

    /// Distinct reds solved: unit placements of a static red, configurations of a moving one.
    pub fn placements(&self) -> usize {
        self.placements
    }

    /// Entries of the table, (state, live units), over every placement ([`Solver::states`]).
    pub fn solved_states(&self) -> usize {
        self.solver.states()
    }

    /// Bytes the table holds (its allocated capacity).
    pub fn table_bytes(&self) -> usize {
        self.solver.bytes()
    }

    fn best_of(&mut self, red: u16, x: &State) -> Option<Action> {
        self.solver.best(&self.game, red, x)
    }

    /// The table's action at x (optimal against c*: when red moves, against red in c* at x and
    /// moving on by its chain), memoised.
    pub fn table_action(&mut self, x: &State) -> Option<Action> {
        let key = x.key();
        if let Some(a) = self.table_actions.get(&key) {
            return *a;
        }
        let a = self.best_of(self.game.red_key(self.worst), x);
        self.table_actions.insert(key, a);
        a
    }

    /// Red's answer when red is `red` ([`Game::red_key`]): the engagements of the best answer
    /// of its DP.
    fn red_answer(
        &mut self,
        x: &State,
        a: &Action,
        shots: &[u8],
        red: u16,
    ) -> ([Option<usize>; 2], [bool; 2]) {
        self.solver.red_answer(&self.game, red, x, a, shots)
    }

    /// Expected delivery of action `a` at x when red is `red` against red's fixed answer, with
    /// the next states scored by W (`base`; when red moves, Σ_c′ T(red, c′) W_c′) or by
    /// m_p · survivors.
    fn q_fixed(&mut self, x: &State, a: &Action, red: u16, base: bool) -> f64 {
        let mut total = -f64::from(a.fired());
        let moves: Option<Vec<(usize, f64)>> =
            self.game.transition.as_ref().map(|t| t.row(usize::from(red)).to_vec());
        for (ps, shots) in self.game.suppression(x, a) {
            let (threats, e) = self.red_answer(x, a, &shots, red);
            for (p, y) in self.game.branches(x, a, &shots, threats, e) {
                let v = match (base, &moves) {
                    (false, _) => self.game.terminal_value(&y),
                    (true, None) => self.base_value(red, &y),
                    (true, Some(row)) => row.iter().map(|&(c, q)| q * self.base_value(c as u16, &y)).sum(),
                };
                total += ps * p * v;
            }
        }
        total
    }

    /// W_m(x): what following the table's policy from x delivers in expectation when red is
    /// `red` ([`Game::red_key`]; red answering with its DP, and moving by its chain).
    pub fn base_value(&mut self, red: u16, x: &State) -> f64 {
        let key = (red, x.key());
        if let Some(v) = self.base_values.get(&key) {
            return *v;
        }
        let v = match self.table_action(x) {
            None => self.game.terminal_value(x),
            Some(a) => self.q_fixed(x, &a, red, true),
        };
        self.base_values.insert(key, v);
        v
    }

    /// The action of `policy` at x with belief `b` (the truth `truth` only for the oracle).
    pub fn choose(&mut self, policy: Policy, x: &State, b: &Belief, truth: usize) -> Option<Action> {
        match policy {
            Policy::Table => self.table_action(x),
            Policy::Oracle => self.best_of(self.game.red_key(truth), x),
            Policy::Rollout | Policy::Greedy => {
                // The belief over reds: unit placements when red is static (what the
                // transitions depend on), configurations when it moves.
                let mut masks: BTreeMap<u16, f64> = BTreeMap::new();
                for (c, p) in b.probabilities().iter().enumerate() {
                    if *p > 0.0 {
                        *masks.entry(self.game.red_key(c)).or_insert(0.0) += p;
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
            red: Stream::new(seed, &format!("game/{k}/red")),
            detect: Stream::new(seed, &format!("game/{k}/detect")),
        };
        let n = self.game.configs.len();
        let mut belief = match info {
            Info::Perfect => Belief::point_mass(n, truth),
            Info::Noisy => Belief::uniform(n),
        };
        let mut truth = truth;
        let mut x = self.game.initial();
        let (mut fired, start) = (0, x.survivors());
        let mut ghosts = vec![0u32; self.game.def.formations.len()];
        while let Some(i) = self.game.mover(&x) {
            if self.detection.false_alarm_per_epoch > 0.0
                && rng.detect.bernoulli(self.detection.false_alarm_per_epoch)
            {
                // A healthy vehicle of the moving group taken for lost (never a ghost).
                let f = usize::from(x.groups[i].formation);
                if u32::from(x.groups[i].n) > ghosts[f] {
                    x.groups[i].n -= 1;
                    continue;
                }
            }
            if info == Info::Noisy {
                let node = usize::from(x.groups[i].node);
                for z in self.game.def.reported[node].clone() {
                    let p = self.game.def.report_unit[self.game.configs[truth][z] as usize];
                    let r = usize::from(!rng.reports.bernoulli(p));
                    belief.update(&self.game.report_likelihoods[z], r)?;
                }
            }
            let Some(a) = self.choose(policy, &x, &belief, truth) else { break };
            let (next, engaged) = self.step(&x, &a, truth, &mut rng, &mut ghosts);
            fired += a.fired();
            if info == Info::Noisy {
                for z in engaged {
                    belief.update(&self.game.engaged_likelihoods[z], 0)?;
                }
            }
            x = next;
            self.move_red(&mut truth, &mut belief, info, &mut rng.red);
        }
        let survivors = x.survivors().saturating_sub(ghosts.iter().sum::<u32>());
        Ok(Outcome {
            delivered: f64::from(self.game.def.munitions_per_vehicle * survivors) - f64::from(fired),
            losses: start - survivors,
            fired,
        })
    }

    /// One move played out: suppression draws, red's answer (its DP's, with red in the true
    /// configuration `truth`; None: no red engages, as in scripted losses), loss draws.
    pub fn resolve(
        &mut self,
        x: &State,
        a: &Action,
        truth: Option<usize>,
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
        let (threats, engaged) = match truth {
            Some(c) => self.red_answer(x, a, &shots, self.game.red_key(c)),
            None => ([None, None], [false, false]),
        };
        let moves = [Some(a.head), a.tail];
        let mut lost = [0u8; 2];
        for k in 0..2 {
            if let (true, Some(z), Some(m)) = (engaged[k], threats[k], moves[k]) {
                lost[k] = losses.binomial(u64::from(m.n), self.game.def.zones[z].p_kill) as u8;
            }
        }
        Resolution { shots, threats, engaged, lost }
    }

    /// Red moves between decision epochs (after a move is played out): the true configuration
    /// steps along the chain (one draw of `stream`), and blue's belief is predicted (noisy
    /// information: the filter's predict step, before its next update) or follows the truth
    /// (perfect information). Returns whether the configuration changed; a static red draws
    /// nothing.
    pub fn move_red(&self, truth: &mut usize, belief: &mut Belief, info: Info, stream: &mut Stream) -> bool {
        let Some(t) = &self.game.transition else { return false };
        let moved = self.step_red(truth, stream);
        match info {
            Info::Perfect => *belief = Belief::point_mass(t.configurations(), *truth),
            Info::Noisy => belief.predict(t),
        }
        moved
    }

    /// The true configuration steps along red's chain (one draw of `stream`; a static red draws
    /// nothing). Returns whether it changed.
    fn step_red(&self, truth: &mut usize, stream: &mut Stream) -> bool {
        let Some(t) = &self.game.transition else { return false };
        let before = *truth;
        *truth = t.draw(before, stream.uniform());
        *truth != before
    }

    /// [`Player::move_red`] with the airships' [`Filter`]: it predicts (noisy information) or
    /// restarts on the truth (perfect information).
    pub fn move_red_filtered(
        &self,
        truth: &mut usize,
        filter: &mut Filter,
        info: Info,
        stream: &mut Stream,
    ) -> bool {
        let Some(t) = &self.game.transition else { return false };
        let moved = self.step_red(truth, stream);
        match info {
            Info::Perfect => *filter = Filter::new(Belief::point_mass(t.configurations(), *truth)),
            Info::Noisy => filter.predict(t),
        }
        moved
    }

    /// An engagement from zone `z`, drawn at the filter's epoch `epoch`, seen now: it tells of that
    /// epoch's configuration, not of the one red may have moved to since ([`Filter::update_at`];
    /// a static red has one epoch and gets the plain update).
    pub fn engaged_seen(&self, filter: &mut Filter, z: usize, epoch: usize) -> Result<(), BayesError> {
        let l = &self.game.engaged_likelihoods[z];
        match &self.game.transition {
            Some(t) => filter.update_at(epoch, l, 0, t),
            None => filter.update(l, 0),
        }
    }

    /// The likelihood of a classification report on zone `z`.
    pub fn report_likelihood(&self, z: usize) -> &Likelihood {
        &self.game.report_likelihoods[z]
    }

    /// One move played out, and what blue learns of its losses ([`Detection`]): the state after
    /// it drops the victims blue knows of; `ghosts` (per formation) gains the ones it missed.
    fn step(
        &mut self,
        x: &State,
        a: &Action,
        truth: usize,
        rng: &mut EpisodeStreams,
        ghosts: &mut [u32],
    ) -> (State, Vec<usize>) {
        let mut r = self.resolve(x, a, Some(truth), &mut rng.suppress, &mut rng.losses);
        let d = self.detection;
        if d.miss > 0.0 {
            let f = usize::from(x.groups[self.game.mover(x).unwrap_or(0)].formation);
            for (k, m) in [Some(a.head), a.tail].into_iter().enumerate() {
                let Some(m) = m else { continue };
                // The victims, drawn without replacement among the move's m.n vehicles, of
                // which g are ghosts (at most the formation's).
                let (mut known, mut g) = (0, ghosts[f].min(u32::from(m.n)));
                for j in 0..r.lost[k] {
                    let ghost = g > 0 && rng.detect.uniform() * f64::from(m.n - j) < f64::from(g);
                    if ghost {
                        g -= 1;
                    } else {
                        if rng.detect.bernoulli(d.miss) {
                            ghosts[f] += 1;
                        } else {
                            known += 1;
                        }
                    }
                }
                r.lost[k] = known;
            }
        }
        (self.game.next(x, a, &r.shots, r.engaged, r.lost), r.engaged_zones())
    }
}

#[cfg(test)]
mod tests {
    use super::super::def::tests::def;
    use super::*;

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
            let m = p.game.red_key(c);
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

    #[test]
    fn a_missed_loss_delivers_nothing_and_a_false_alarm_takes_a_healthy_vehicle() {
        // A pair crosses one zone whose unit kills every vehicle it engages (p_kill 1).
        let mut d = def(3, &[(0, 1), (1, 2)], &[(1, 1.0)], &[(2, 2)]);
        (d.splits, d.p_suppress) = (false, 0.0);
        let mut p = Player::new(Game::new(d).unwrap());
        let perfect = p.play(Policy::Table, Info::Perfect, 1, 0).unwrap();
        assert_eq!((perfect.delivered, perfect.losses), (0.0, 2));
        // Blue never learns of the two losses: they stay in its state, and deliver nothing.
        p.detection = Detection { miss: 1.0, false_alarm_per_epoch: 0.0 };
        let missed = p.play(Policy::Table, Info::Perfect, 1, 0).unwrap();
        assert_eq!((missed.delivered, missed.losses), (0.0, 2));
        // A false alarm at every epoch takes both vehicles at the base, before red can.
        p.detection = Detection { miss: 0.0, false_alarm_per_epoch: 1.0 };
        let alarmed = p.play(Policy::Table, Info::Perfect, 1, 0).unwrap();
        assert_eq!((alarmed.delivered, alarmed.losses, alarmed.fired), (0.0, 2, 0));
        // Without the zone's unit (p_kill 0) the pair delivers 4, and a missed nothing changes nothing.
        let mut d = def(3, &[(0, 1), (1, 2)], &[(1, 0.0)], &[(2, 2)]);
        (d.splits, d.p_suppress) = (false, 0.0);
        let mut p = Player::new(Game::new(d).unwrap());
        p.detection = Detection { miss: 1.0, false_alarm_per_epoch: 0.0 };
        assert_eq!(p.play(Policy::Table, Info::Perfect, 1, 0).unwrap().delivered, 4.0);
    }

    #[test]
    fn every_name_reads_back_and_an_unknown_one_lists_the_names() {
        for p in Policy::ALL {
            assert_eq!(p.name().parse::<Policy>(), Ok(p));
            assert_eq!(p.to_string(), p.name());
        }
        for i in Info::ALL {
            assert_eq!(i.name().parse::<Info>(), Ok(i));
        }
        let e = "Rollout".parse::<Policy>().unwrap_err();
        assert_eq!(e.to_string(), "unknown policy \"Rollout\": table, rollout, greedy or oracle");
        let e = "partial".parse::<Info>().unwrap_err();
        assert_eq!(e.to_string(), "unknown information \"partial\": perfect or noisy");
    }
}
