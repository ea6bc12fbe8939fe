//! `idcfd bench game`: the game's exact DP (every unit placement solved from the start, as
//! `Player::new` does for every `idcfd game` call and every mission run) timed on case A's game
//! and on a larger route graph generated from a seed.
//!
//! The larger graph ([`large_graph`]): ten nodes in four layers (the base; three waypoints; three
//! waypoints; three targets), the base joined to every first-layer node, every other non-target
//! node to two distinct nodes of the next layer drawn from the seed's stream, every target given
//! an incoming edge if the draw left it without one; six zones on six distinct edges drawn from
//! the stream (kill probabilities 0.2, 0.25 or 0.3), three units of two shots each, no decoy,
//! three formations of three vehicles (one per target), splits allowed, m_p = 2, p_suppress = 0.5:
//! the size of the issue 17 graph that a new user tried. Between the two, case A's game with a
//! moving red (`Relocate(0.2)`, as in `scenarios/case_a_moving.ron`): twelve configurations.
//!
//! Figures: `states` is the entries of the solver's one table, shared by every placement (what
//! `idcfd game` prints as `states`; fewer than the game's states, which share entries when
//! they differ only in what the game from them no longer reads: docs/mission.md);
//! `us_per_state` is the wall seconds of the whole solve over `states`;
//! `heap_bytes_per_state` the bytes the tables hold (their allocated capacities) over `states`;
//! `rss_bytes_per_state` the process's peak resident set (`VmHWM` of /proc/self/status, read
//! after the case) less its resident set before the case (`VmRSS`), over `states`.

use std::io::Write;

use anyhow::{Context, Result, bail};
use clap::Args;
use engine::Stream;
use models::World;
use models::mission::game::{FormationDef, Game, GameDef, Player, RedMoves, ZoneDef};

use crate::clock::Stopwatch;

/// Arguments of `idcfd bench game`.
#[derive(Debug, Args, Clone)]
pub struct GameBenchArgs {
    /// Seed of the larger graph's generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Skip the larger graph (case A only).
    #[arg(long)]
    pub case_a_only: bool,
}

/// The larger route graph of seed `seed` (see the module docs): deterministic from the seed.
pub fn large_graph(seed: u64) -> GameDef {
    let mut s = Stream::new(seed, "bench/game/graph");
    let layers: [&[usize]; 4] = [&[0], &[1, 2, 3], &[4, 5, 6], &[7, 8, 9]];
    let mut edges: Vec<(usize, usize)> = layers[1].iter().map(|&b| (0, b)).collect();
    for w in 1..3 {
        let next = layers[w + 1];
        for &a in layers[w] {
            let first = next[s.below(3) as usize];
            let second = loop {
                let b = next[s.below(3) as usize];
                if b != first {
                    break b;
                }
            };
            edges.push((a, first.min(second)));
            edges.push((a, first.max(second)));
        }
    }
    for &t in layers[3] {
        if !edges.iter().any(|&(_, b)| b == t) {
            edges.push((layers[2][s.below(3) as usize], t));
        }
    }
    let mut zones: Vec<ZoneDef> = Vec::new();
    while zones.len() < 6 {
        let edge = s.below(edges.len() as u64) as usize;
        if zones.iter().all(|z| z.edge != edge) {
            let p_kill = [0.2, 0.25, 0.3][s.below(3) as usize];
            zones.push(ZoneDef { edge, p_kill });
        }
    }
    GameDef {
        nodes: 10,
        edges,
        base: 0,
        formations: layers[3].iter().map(|&target| FormationDef { size: 3, target }).collect(),
        zones,
        units: 3,
        decoys: 0,
        shots_per_unit: 2,
        munitions_per_vehicle: 2,
        p_suppress: 0.5,
        splits: true,
        report_unit: [0.05, 0.3, 0.8],
        reported: vec![Vec::new(); 10],
        red_moves: RedMoves::Static,
    }
}

/// A field of /proc/self/status in bytes (`VmHWM`, `VmRSS`); None off Linux.
fn status_bytes(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One case: the solve timed and its line printed.
fn case(name: &str, game: Game, out: &mut dyn Write) -> Result<()> {
    let rss_before = status_bytes("VmRSS:");
    let watch = Stopwatch::start();
    let player = Player::new(game);
    let secs = watch.seconds();
    let states = player.solved_states();
    if states == 0 {
        bail!("{name}: the solve holds no state");
    }
    let n = states as f64;
    let rss = match (status_bytes("VmHWM:"), rss_before) {
        (Some(h), Some(b)) => format!("{:.1}", h.saturating_sub(b) as f64 / n),
        _ => "na".to_owned(),
    };
    writeln!(
        out,
        "game case={name} placements={} states={states} seconds={secs:.3} us_per_state={:.3} heap_bytes_per_state={:.1} rss_bytes_per_state={rss} worst={} worst_value={}",
        player.placements(),
        secs / n * 1e6,
        player.table_bytes() as f64 / n,
        player.worst,
        player.config_values[player.worst],
    )?;
    Ok(())
}

/// `idcfd bench game`.
pub fn game(a: &GameBenchArgs, out: &mut dyn Write, _err: &mut dyn Write) -> Result<()> {
    let (name, text) = crate::game::DEFAULT_GAME;
    let scenario = models::Scenario::parse(text, name)?;
    let World::Airships(w) = &scenario.world else { bail!("case A is not an airship scenario") };
    let m = w.mission.as_ref().context("case A has no mission")?;
    case("case_a", m.game.clone(), out)?;
    if !a.case_a_only {
        // Case A's game with a moving red (issue 17, scenarios/case_a_moving.ron): the table
        // over (state, configuration).
        let mut moving = m.game.def.clone();
        moving.red_moves = RedMoves::Relocate(0.2);
        let moving = Game::new(moving).map_err(|e| anyhow::anyhow!("case A with a moving red: {e}"))?;
        case("case_a_moving(relocate=0.2)", moving, out)?;
        let game = Game::new(large_graph(a.seed)).map_err(|e| anyhow::anyhow!("the larger graph: {e}"))?;
        case(&format!("large(seed={})", a.seed), game, out)?;
    }
    Ok(())
}
