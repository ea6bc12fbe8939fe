//! `idcfd where SCENARIO --at T`: where everything is at one time, so that a fault can be placed
//! on a chosen leg without arithmetic. For each formation: the reference's pose, heading, leg
//! (segment index of its path; on a rounded square legs alternate straight and corner) and the
//! distance it has travelled; and, from a run of the scenario to T (its seed, or `--seed`),
//! where each vehicle is and its slot: the reference for the leader, and for a follower ρ*
//! back along heading + λ* from where the vehicle it follows is (the heading being the
//! reference's), with the distance between the two.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;
use engine::{NoRecorder, SimTime};
use models::formation::Role;
use models::geom::{Vec2, polar};
use models::reference::Reference;
use models::{Built, World};
use serde::Serialize;

use crate::exit::BadInput;

/// Arguments of `idcfd where`.
#[derive(Debug, Args)]
pub struct WhereArgs {
    /// Scenario file (RON).
    pub scenario: PathBuf,
    /// The time, s.
    #[arg(long)]
    pub at: f64,
    /// Master seed of the run to T; overrides the scenario's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// One vehicle at T.
#[derive(Debug, Serialize)]
pub struct VehicleAt {
    /// The paper's id.
    pub id: u32,
    /// The id of the vehicle it follows (none: the leader).
    pub follows: Option<u32>,
    /// Its slot (x, y), m: the reference for the leader; ρ* back along heading + λ* from the
    /// vehicle it follows, for a follower.
    pub slot_m: [f64; 2],
    /// Where it is in the run (x, y, altitude), m.
    pub at_m: [f64; 3],
    /// Its distance from the slot, m (horizontal).
    pub slot_error_m: f64,
    /// Its course (direction of its horizontal velocity), deg; none below 0.05 m/s.
    pub course_deg: Option<f64>,
}

/// One formation at T.
#[derive(Debug, Serialize)]
pub struct FormationAt {
    /// Formation id.
    pub id: u32,
    /// The reference's kind: `Ph` (rounded squares too) or `Polyline`.
    pub reference: &'static str,
    /// The reference position (x, y), m.
    pub reference_m: [f64; 2],
    /// The reference heading, deg (the direction of its path there, also while it holds).
    pub heading_deg: f64,
    /// Whether the reference is moving at T.
    pub moving: bool,
    /// The leg (0-based segment of its path) and the number of legs.
    pub leg: usize,
    /// Legs of the path.
    pub legs: usize,
    /// Whether the leg is straight (zero curvature).
    pub straight: bool,
    /// Distance travelled along the path since the start, m (laps included).
    pub travelled_m: f64,
    /// Length of one pass (lap) of the path, m.
    pub path_length_m: f64,
    /// The members.
    pub vehicles: Vec<VehicleAt>,
}

/// The report of `idcfd where`.
#[derive(Debug, Serialize)]
pub struct WhereReport {
    /// The time, s.
    pub at_s: f64,
    /// The seed of the run.
    pub seed: u64,
    /// The formations, in file order.
    pub formations: Vec<FormationAt>,
}

/// The reference heading at `t_s`, rad: the direction of its path at the point it has reached.
fn heading_rad(r: &Reference, t_s: f64) -> f64 {
    let v = r.sample(t_s).vel_mps;
    if models::geom::length(v) > 0.0 {
        return models::geom::direction_rad(v);
    }
    match r {
        Reference::Ph(p) => {
            let s = (t_s - p.start_s).max(0.0) * p.speed_mps;
            p.path.tangent_at(s).arg()
        }
        // A polyline at rest: the direction of the leg it is on (its first before it starts).
        Reference::Polyline(_) => {
            let later = r.sample(t_s + 1e-3 + (r.start_s() - t_s).max(0.0));
            let here = r.sample(t_s).pos_m;
            let d = later.pos_m - here;
            if models::geom::length(d) > 0.0 {
                models::geom::direction_rad(d)
            } else {
                r.initial_heading_rad()
            }
        }
    }
}

/// `idcfd where`.
pub fn locate(a: &WhereArgs, out: &mut dyn Write) -> Result<()> {
    let (_, scenario) = crate::run::load(Some(&a.scenario))?;
    let World::Airships(w) = &scenario.world else {
        return Err(BadInput(format!("{}: not an airship scenario", a.scenario.display())).into());
    };
    let end = scenario.duration.as_secs_f64();
    if !(a.at.is_finite() && a.at >= 0.0 && a.at <= end) {
        return Err(BadInput(format!("--at {} s is outside the scenario's [0, {end}] s", a.at)).into());
    }
    let seed = a.seed.unwrap_or(scenario.seed);
    let mut built = Built::new(&scenario, seed)?;
    let until = SimTime::from_secs_f64(a.at).map_err(|e| BadInput(format!("--at: {e}")))?;
    built.sim.run_until(until, &mut NoRecorder).context("running the scenario to --at")?;
    let plant = built.plant().context("an airship scenario has a plant")?;
    let mut formations: Vec<FormationAt> = Vec::new();
    for v in &w.vehicles {
        let Role::Leader(r) = &v.role else { continue };
        let heading = heading_rad(r, a.at);
        let (leg, legs, travelled_m) = r.leg_at(a.at);
        let straight = match r {
            Reference::Ph(p) => p.path.segments[leg].curvature_max() < 1e-9,
            Reference::Polyline(_) => true,
        };
        // Slots: the reference for the leader; for a follower, ρ* back along heading + λ* from
        // where the vehicle it follows is at T (what it steers to), the heading being the
        // reference's.
        let members: Vec<usize> =
            (0..w.vehicles.len()).filter(|&k| w.vehicles[k].formation == v.formation).collect();
        let pos = |k: usize| Vec2::new(plant.vehicles[k].state[0], plant.vehicles[k].state[1]);
        let slot = |k: usize| match &w.vehicles[k].role {
            Role::Leader(_) => r.sample(a.at).pos_m,
            Role::Follower(edges) => match edges.first() {
                Some(e) => pos(e.vehicle as usize) - polar(e.range_m, e.los_rad + heading),
                None => pos(k),
            },
        };
        let vehicles = members
            .iter()
            .map(|&k| {
                let s = plant.vehicles[k].state;
                let at = Vec2::new(s[0], s[1]);
                let sl = slot(k);
                let vel = Vec2::new(s[6], s[7]);
                let follows = match &w.vehicles[k].role {
                    Role::Follower(edges) => edges.first().map(|e| w.vehicles[e.vehicle as usize].id),
                    Role::Leader(_) => None,
                };
                VehicleAt {
                    id: w.vehicles[k].id,
                    follows,
                    slot_m: [sl[0], sl[1]],
                    at_m: [s[0], s[1], -s[2]],
                    slot_error_m: models::geom::length(at - sl),
                    course_deg: (models::geom::length(vel) >= 0.05)
                        .then(|| models::geom::direction_rad(vel).to_degrees()),
                }
            })
            .collect();
        let p = r.sample(a.at).pos_m;
        formations.push(FormationAt {
            id: v.formation,
            reference: match r {
                Reference::Ph(_) => "Ph",
                Reference::Polyline(_) => "Polyline",
            },
            reference_m: [p[0], p[1]],
            heading_deg: heading.to_degrees(),
            moving: models::geom::length(r.sample(a.at).vel_mps) > 0.0,
            leg,
            legs,
            straight,
            travelled_m,
            path_length_m: r.length_m(),
            vehicles,
        });
    }
    let report = WhereReport { at_s: a.at, seed, formations };
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report).context("serialising the report")?)?;
        return Ok(());
    }
    writeln!(out, "t = {:.3} s (a run of seed {seed} to t)", report.at_s)?;
    for f in &report.formations {
        let laps = if f.path_length_m > 0.0 { f.travelled_m / f.path_length_m } else { 0.0 };
        writeln!(
            out,
            "formation {}: reference ({:.2}, {:.2}) m heading {:.1}°, {}leg {} of {} ({}), {:.1} m travelled ({laps:.3} passes of {:.1} m)",
            f.id,
            f.reference_m[0],
            f.reference_m[1],
            f.heading_deg,
            if f.moving { "" } else { "holding, " },
            f.leg,
            f.legs,
            if f.straight { "straight" } else { "turn" },
            f.travelled_m,
            f.path_length_m
        )?;
        for v in &f.vehicles {
            let role = v.follows.map_or("leads".to_owned(), |j| format!("follows {j}"));
            let course = v.course_deg.map_or("at rest".to_owned(), |c| format!("course {c:.1}°"));
            writeln!(
                out,
                "  vehicle {} ({role}): slot ({:.2}, {:.2}) m; at ({:.2}, {:.2}) m, altitude {:.2} m, {course}, {:.2} m from its slot",
                v.id, v.slot_m[0], v.slot_m[1], v.at_m[0], v.at_m[1], v.at_m[2], v.slot_error_m
            )?;
        }
    }
    Ok(())
}
