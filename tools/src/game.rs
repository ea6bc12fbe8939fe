//! `idcfd game`: the abstract blue–red game of a mission scenario (the built-in case A by
//! default), played for many episodes under one policy, or two policies compared on paired
//! episodes (episode k: the same red configuration and the same random streams under every
//! policy; docs/model-reference.md §2.3, A18).

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use models::World;
use models::mission::game::{Content, Detection, Info, Player, Policy};
use serde_json::json;

use crate::exit::BadInput;
use crate::stats::mean_ci95_normal;

/// The scenario `idcfd game` plays when none is given.
pub const DEFAULT_GAME: (&str, &str) = ("<built-in case_a>", include_str!("../../scenarios/case_a.ron"));

/// Arguments of `idcfd game`.
#[derive(Debug, Args)]
pub struct GameArgs {
    /// A scenario with a `mission` (default: the built-in case A).
    pub scenario: Option<PathBuf>,
    /// Blue's policy: table, rollout, greedy or oracle.
    #[arg(long, default_value = "rollout")]
    pub policy: Policy,
    /// Episodes to play.
    #[arg(long, default_value_t = 2000)]
    pub episodes: u64,
    /// Master seed of the episodes.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// What blue knows: perfect or noisy (default: the scenario's).
    #[arg(long)]
    pub info: Option<Info>,
    /// Compare two policies on paired episodes: "a,b" prints the mean of a − b.
    #[arg(long, value_parser = parse_pair)]
    pub compare: Option<(Policy, Policy)>,
    /// What blue learns of its own losses, "MISS,FALSE": the probability that a loss is never
    /// known and that of a false alarm at each epoch (default: every loss known, none false;
    /// docs/mission.md, "The comparison with detection in the loop").
    #[arg(long, value_parser = parse_detection)]
    pub detection: Option<Detection>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// "MISS,FALSE": two probabilities.
fn parse_detection(s: &str) -> Result<Detection, String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("expected \"MISS,FALSE\", got {s:?}"))?;
    let p = |x: &str| match x.trim().parse::<f64>() {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err(format!("{x:?} is not a probability in [0, 1]")),
    };
    Ok(Detection { miss: p(a)?, false_alarm_per_epoch: p(b)? })
}

/// Two policy names "a,b" (each by [`Policy`]'s own parser).
fn parse_pair(s: &str) -> Result<(Policy, Policy), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("expected two policies \"a,b\", got {s:?}"))?;
    let policy = |x: &str| x.trim().parse::<Policy>().map_err(|e| e.to_string());
    Ok((policy(a)?, policy(b)?))
}

/// The outcomes of `episodes` episodes under `policy`.
fn play(
    player: &mut Player,
    policy: Policy,
    info: Info,
    seed: u64,
    episodes: u64,
) -> Result<Vec<(f64, f64)>> {
    (0..episodes)
        .map(|k| {
            let o = player.play(policy, info, seed, k)?;
            Ok((o.delivered, f64::from(o.losses)))
        })
        .collect()
}

/// `idcfd game`.
pub fn game(a: &GameArgs, out: &mut dyn Write) -> Result<()> {
    let (name, scenario) = match &a.scenario {
        Some(p) => crate::run::load(Some(p))?,
        None => (DEFAULT_GAME.0.to_owned(), models::Scenario::parse(DEFAULT_GAME.1, DEFAULT_GAME.0)?),
    };
    let World::Airships(w) = &scenario.world else {
        bail!(BadInput(format!("{name}: the game needs an airship scenario with a mission")));
    };
    let Some(m) = &w.mission else {
        bail!(BadInput(format!("{name}: world.Airships.mission: no mission to play")));
    };
    if a.episodes == 0 {
        bail!(BadInput("--episodes must be at least 1".to_owned()));
    }
    let info = a.info.unwrap_or(m.info);
    let mut player = Player::new(m.game.clone());
    player.detection = a.detection.unwrap_or_default();
    let detection = json!({
        "miss": player.detection.miss,
        "false_alarm_per_epoch": player.detection.false_alarm_per_epoch,
    });
    let worst: Vec<&str> = player.game.configs[player.worst].iter().map(|c| c.name()).collect();
    let table = json!({
        "worst": worst,
        "worst_value": player.config_values[player.worst],
        "tied_unit_placements": player.worst_ties,
        "states": player.solved_states(),
    });
    if let Some(d) = a.detection
        && !a.json
    {
        writeln!(
            out,
            "detection: a loss never known with probability {}, a false alarm at an epoch with probability {}",
            d.miss, d.false_alarm_per_epoch
        )?;
    }
    if let Some((pa, pb)) = a.compare {
        let ra = play(&mut player, pa, info, a.seed, a.episodes)?;
        let rb = play(&mut player, pb, info, a.seed, a.episodes)?;
        let diffs: Vec<f64> = ra.iter().zip(&rb).map(|(x, y)| x.0 - y.0).collect();
        let (mean, ci) = mean_ci95_normal(&diffs);
        if a.json {
            let v = json!({
                "a": pa.name(), "b": pb.name(), "episodes": a.episodes, "info": info.name(),
                "diff_mean": mean, "diff_ci95": ci, "detection": detection,
                "a_mean": mean_ci95_normal(&ra.iter().map(|x| x.0).collect::<Vec<_>>()).0,
                "b_mean": mean_ci95_normal(&rb.iter().map(|x| x.0).collect::<Vec<_>>()).0,
                "table": table,
            });
            writeln!(out, "{v}")?;
        } else {
            writeln!(
                out,
                "{} - {}: munitions delivered, paired over {} episodes ({} information): {mean:.4}, 95 % interval [{:.4}, {:.4}]",
                pa.name(),
                pb.name(),
                a.episodes,
                info.name(),
                ci[0],
                ci[1]
            )?;
        }
        return Ok(());
    }
    let r = play(&mut player, a.policy, info, a.seed, a.episodes)?;
    let (m_mean, m_ci) = mean_ci95_normal(&r.iter().map(|x| x.0).collect::<Vec<_>>());
    let (l_mean, l_ci) = mean_ci95_normal(&r.iter().map(|x| x.1).collect::<Vec<_>>());
    if a.json {
        let v = json!({
            "policy": a.policy.name(), "episodes": a.episodes, "info": info.name(),
            "munitions_mean": m_mean, "munitions_ci95": m_ci,
            "losses_mean": l_mean, "losses_ci95": l_ci, "detection": detection,
            "table": table,
        });
        writeln!(out, "{v}")?;
    } else {
        writeln!(
            out,
            "{}: {} episodes, {} information: munitions delivered {m_mean:.4} [{:.4}, {:.4}], losses {l_mean:.4} [{:.4}, {:.4}]",
            a.policy.name(),
            a.episodes,
            info.name(),
            m_ci[0],
            m_ci[1],
            l_ci[0],
            l_ci[1]
        )?;
        writeln!(
            out,
            "table: most dangerous configuration {} (value {:.4}; {} tied unit placement(s)), {} states",
            Content::ron_list(&player.game.configs[player.worst]),
            table["worst_value"],
            table["tied_unit_placements"],
            table["states"]
        )?;
    }
    Ok(())
}
