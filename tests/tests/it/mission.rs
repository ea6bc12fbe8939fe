//! Mission decisions: case A (scripted and stochastic), the `idcfd game` claims, and a split
//! flown by the airships.

use models::mission::game::{Action, Move};
use models::{Built, Scenario};
use serde_json::Value;

use crate::idcfd;

pub(crate) fn scenario_path(name: &str) -> String {
    format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

pub(crate) fn run_json(args: &[&str]) -> Value {
    let (code, out, err) = idcfd(args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

fn node(name: &str) -> [f64; 2] {
    match name {
        "T1" => [120.0, 60.0],
        "T2" => [130.0, 0.0],
        "T3" => [120.0, -60.0],
        other => panic!("not a target: {other}"),
    }
}

#[test]
fn case_a_scripted_loses_exactly_three_and_the_survivors_reform_and_deliver() {
    let path = scenario_path("case_a.ron");
    let s = run_json(&["run", &path, "--json"]);
    let vehicles = s["vehicles"].as_array().unwrap();
    let lost: Vec<u64> =
        vehicles.iter().filter(|v| v["status"] == "lost").map(|v| v["id"].as_u64().unwrap()).collect();
    assert_eq!(lost.len(), 3, "{vehicles:?}");
    // One per formation, as scripted: ids 1-3, 4-6, 7-9.
    let formations: Vec<u64> = lost.iter().map(|id| (id - 1) / 3 + 1).collect();
    assert_eq!(formations, [1, 2, 3]);
    // Every survivor took off within 15 s and holds its formation's layer: 5, 7, 9 m.
    for v in vehicles.iter().filter(|v| v["status"] != "lost") {
        let layer = [5.0, 7.0, 9.0][(v["formation"].as_u64().unwrap() - 1) as usize];
        let alt = v["final_altitude_m"].as_f64().unwrap();
        assert!((alt - layer).abs() < 0.15, "vehicle {}: {alt} m, layer {layer} m", v["id"]);
        assert!(v["takeoff_s"].as_f64().unwrap() < 15.0, "{v}");
    }
    // Each loss seen by the detectors of the vehicle behind it (DAFD, before the proximity check:
    // the fall is an abrupt change of the relative motion), no false alarm, and re-formed.
    let detections = s["detections"].as_array().unwrap();
    let suspects: Vec<u64> = detections.iter().map(|d| d["suspect"].as_u64().unwrap()).collect();
    assert!(suspects.iter().all(|v| lost.contains(v)), "a false alarm: {detections:?}");
    for id in &lost {
        // A vehicle at the tail of its chain has no follower to see it go.
        if id % 3 != 0 {
            assert!(suspects.contains(id), "loss of {id} not detected: {detections:?}");
        }
    }
    for r in s["reconfigurations"].as_array().unwrap() {
        if !r["to"].is_null() {
            let settled = r["settled_after_s"].as_f64();
            assert!(settled.is_some_and(|t| t <= 20.0), "{r}");
        }
    }
    // Nobody comes close, holding at the targets included (without the rendezvous hold an
    // echelon folded to 0.85 m within a minute of arriving).
    assert!(s["formation"]["min_separation_m"].as_f64().unwrap() > 1.5, "{}", s["formation"]);
    // The survivors reach their targets: the mission says so, and so do their positions.
    let m = &s["mission"];
    assert_eq!(m["vehicles_lost"], 3);
    for f in m["formations"].as_array().unwrap() {
        assert!(f["reached_target_at_s"].as_f64().is_some(), "{f}");
        assert_eq!(f["survivors"], 2);
    }
    let survivors = vehicles.len() - lost.len();
    assert_eq!(m["munitions_delivered"].as_f64().unwrap(), 2.0 * survivors as f64);
    assert_eq!(m["munitions_fired"], 0);
    // Where the airships ended: each formation's survivors within 12 m of its target.
    let text = std::fs::read_to_string(&path).unwrap();
    let scenario = Scenario::parse(&text, &path).unwrap();
    let mut b = Built::new(&scenario, scenario.seed).unwrap();
    let end = b.end();
    b.sim.run_until(end, &mut engine::NoRecorder).unwrap();
    let p = b.plant().unwrap();
    let route_end: Vec<String> = m["formations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["route"].as_array().unwrap().last().unwrap().as_str().unwrap().to_owned())
        .collect();
    for v in &p.vehicles {
        if lost.contains(&u64::from(v.id)) {
            continue;
        }
        let t = node(&route_end[(v.formation - 1) as usize]);
        let d = libm::hypot(v.state[0] - t[0], v.state[1] - t[1]);
        assert!(d < 12.0, "vehicle {} ends {d:.1} m from its target", v.id);
    }
    // Route choices with perfect information: around the units (zones m-n2 and s1-T3).
    let routes: Vec<Vec<&str>> = m["formations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["route"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect())
        .collect();
    for r in &routes {
        assert!(!r.windows(2).any(|w| w == ["m", "n2"] || w == ["s1", "T3"]), "{routes:?}");
    }
    // The policy was re-derived after every loss of a vehicle still short of its target.
    let after_loss = m["decisions"].as_array().unwrap().iter().filter(|d| d["reason"] == "loss").count();
    assert!(after_loss >= 2, "{}", m["decisions"]);
    // Pinned: decisions, losses, detections and arrivals of seed 1.
    let mut pinned = String::new();
    for d in m["decisions"].as_array().unwrap() {
        pinned += &format!(
            "{:>8.3} s  F{} at {:<4} -> {} {} [{}]\n",
            d["time_s"].as_f64().unwrap(),
            d["formation"],
            d["node"].as_str().unwrap(),
            d["next"],
            d["sizes"],
            d["reason"].as_str().unwrap()
        );
    }
    for v in vehicles.iter().filter(|v| v["status"] == "lost") {
        pinned += &format!("lost: vehicle {} at {:.2} s\n", v["id"], v["lost_at_s"].as_f64().unwrap());
    }
    for d in detections {
        pinned += &format!(
            "{} on {} flags {} at {:.2} s\n",
            d["detector"].as_str().unwrap(),
            d["monitor"],
            d["suspect"],
            d["time_s"].as_f64().unwrap()
        );
    }
    // What told the mission of each loss, and when it re-planned (issue 17).
    for k in m["known_losses"].as_array().unwrap() {
        pinned += &format!(
            "known: vehicle {} lost {:.2} s, raised {:.2} s by {} on {}, known {:.3} s, re-plan {}\n",
            k["vehicle"],
            k["lost_at_s"].as_f64().unwrap(),
            k["raised_at_s"].as_f64().unwrap(),
            k["by"].as_str().unwrap(),
            k["monitor"],
            k["known_at_s"].as_f64().unwrap(),
            k["replan_delay_s"]
                .as_f64()
                .map_or("none (at its last leg)".to_owned(), |d| format!("{d:.3} s after the loss")),
        );
    }
    for f in m["formations"].as_array().unwrap() {
        pinned += &format!(
            "F{}: {} reached at {:.3} s with {}\n",
            f["id"],
            f["route"],
            f["reached_target_at_s"].as_f64().unwrap(),
            f["survivors"]
        );
    }
    pinned += &format!(
        "munitions delivered {}, fingerprint {}\n",
        m["munitions_delivered"],
        s["fingerprint"].as_str().unwrap()
    );
    crate::golden!("case_a_mission", pinned);
}

#[test]
fn case_a_markov_losses_are_the_engagements_and_reproducible() {
    let path = scenario_path("case_a_markov.ron");
    let mut lost_total = 0;
    for seed in ["1", "4"] {
        let s = run_json(&["run", &path, "--seed", seed, "--json"]);
        let again = run_json(&["run", &path, "--seed", seed, "--json"]);
        assert_eq!(s["fingerprint"], again["fingerprint"]);
        let m = &s["mission"];
        let hit: u64 = m["engagements"].as_array().unwrap().iter().map(|e| e["hit"].as_u64().unwrap()).sum();
        assert_eq!(m["vehicles_lost"].as_u64().unwrap(), hit, "{m}");
        let lost = s["vehicles"].as_array().unwrap().iter().filter(|v| v["status"] == "lost").count() as u64;
        assert_eq!(lost, hit);
        lost_total += lost;
        let survivors: u64 =
            m["formations"].as_array().unwrap().iter().map(|f| f["survivors"].as_u64().unwrap()).sum();
        assert_eq!(survivors + hit, 9);
        let fired = m["munitions_fired"].as_f64().unwrap();
        assert_eq!(m["munitions_delivered"].as_f64().unwrap(), 2.0 * survivors as f64 - fired);
        // Engagements only come from zones that hold a unit.
        for e in m["engagements"].as_array().unwrap() {
            assert_eq!(m["truth"][e["zone"].as_u64().unwrap() as usize], "unit", "{e}");
        }
    }
    assert!(lost_total > 0, "seeds 1 and 4 lose vehicles (measured): the check must see some");
}

#[test]
fn rollout_beats_the_table_on_2000_paired_noisy_episodes_and_the_oracle_bounds_both() {
    let cmp =
        run_json(&["game", "--compare", "rollout,table", "--episodes", "2000", "--info", "noisy", "--json"]);
    for k in ["a", "b", "episodes", "diff_mean", "diff_ci95"] {
        assert!(cmp.get(k).is_some(), "{k} missing: {cmp}");
    }
    let lo = cmp["diff_ci95"][0].as_f64().unwrap();
    assert!(cmp["diff_mean"].as_f64().unwrap() > 0.0 && lo > 0.0, "{cmp}");
    // The table has no tie in case A.
    assert_eq!(cmp["table"]["tied_unit_placements"], 1, "{cmp}");
    let one = |policy: &str| {
        run_json(&["game", "--policy", policy, "--episodes", "2000", "--info", "noisy", "--json"])
    };
    let (rollout, oracle) = (one("rollout"), one("oracle"));
    for k in ["policy", "episodes", "info", "munitions_mean", "munitions_ci95", "losses_mean"] {
        assert!(rollout.get(k).is_some(), "{k} missing: {rollout}");
    }
    assert_eq!(rollout["munitions_mean"], cmp["a_mean"]);
    let gap =
        run_json(&["game", "--compare", "oracle,rollout", "--episodes", "2000", "--info", "noisy", "--json"]);
    assert!(gap["diff_mean"].as_f64().unwrap() >= 0.0, "{gap}");
    assert!(oracle["munitions_mean"].as_f64().unwrap() >= rollout["munitions_mean"].as_f64().unwrap());
}

#[test]
fn a_split_is_flown_by_two_groups_each_with_a_leader() {
    let path = scenario_path("case_a.ron");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "losses: Scripted([\n                (at_s: 60.0, formation: 1),\n                (at_s: 110.0, formation: 2),\n                (at_s: 150.0, formation: 3),\n            ]),",
        "losses: Scripted([]),",
    );
    assert!(text.contains("Scripted([])"));
    let scenario = Scenario::parse(&text, "split.ron").unwrap();
    let mut b = Built::new(&scenario, 1).unwrap();
    // F1 at the base: two vehicles by n1, the last one by m (edges 0 and 1 of the graph).
    let m = b.mission_mut().unwrap();
    let split =
        Action { head: Move { edge: 0, n: 2, fire: false }, tail: Some(Move { edge: 1, n: 1, fire: false }) };
    m.overrides.insert(0, split);
    let end = b.end();
    b.sim.run_until(end, &mut engine::NoRecorder).unwrap();
    let s = b.summary();
    let mission = s.mission.as_ref().unwrap();
    let f1 = &mission.formations[0];
    assert_eq!(f1.route, ["base", "n1", "T1"]);
    assert_eq!(f1.split_routes, [vec!["base", "m", "n2", "T1"]]);
    assert_eq!(f1.survivors, 3);
    assert_eq!(mission.vehicles_lost, 0);
    assert_eq!(mission.munitions_delivered, 18.0);
    // Nobody mistook the split for a loss.
    assert!(s.detections.is_empty(), "{:?}", s.detections);
    // Vehicle 3 led the tail and ended at T1 with the others, the tail holding 12 m short of it
    // along its last leg (n2 to T1, heading 45°), so that the two parts do not hold on one point.
    assert!(matches!(b.onboard(2).unwrap().role, models::formation::Role::Leader(_)));
    let p = b.plant().unwrap();
    let short = 12.0 * std::f64::consts::FRAC_1_SQRT_2;
    let holds = [[120.0, 60.0], [120.0, 60.0], [120.0 - short, 60.0 - short]];
    for (v, at) in p.vehicles[..3].iter().zip(holds) {
        let d = libm::hypot(v.state[0] - at[0], v.state[1] - at[1]);
        assert!(d < 12.0, "vehicle {} ends {d:.1} m from {at:?}; collisions: {:?}", v.id, s.collisions);
    }
}
