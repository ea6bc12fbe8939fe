//! Red that moves (issue 17): in the airships, red's configuration steps along its chain between
//! decision epochs and engages from where it is now; `idcfd paired` compares a sweep's policies
//! seed by seed.

use serde_json::Value;

use crate::idcfd;
use crate::mission::{run_json, scenario_path};

#[test]
fn a_moving_red_engages_from_a_zone_it_moved_to_and_the_summary_counts_its_moves() {
    // Seed 1 of case_a_moving.ron (measured): red starts as [unit, decoy, empty, unit], moves
    // once, and engages formation 2 from zone 2, empty at the start.
    let s = run_json(&["run", &scenario_path("case_a_moving.ron"), "--json"]);
    let m = &s["mission"];
    assert_eq!(m["truth"], serde_json::json!(["unit", "decoy", "empty", "unit"]));
    assert!(m["red_relocations"].as_u64().unwrap() >= 1, "{}", m["red_relocations"]);
    let zones: Vec<u64> =
        m["engagements"].as_array().unwrap().iter().map(|e| e["zone"].as_u64().unwrap()).collect();
    assert!(
        zones.iter().any(|&z| m["truth"][z as usize] != "unit"),
        "every engagement came from a zone that held a unit at the start: {zones:?}"
    );
    // A static red has no `red_relocations` in its summary (case A's snapshots do not move).
    let s = run_json(&["run", &scenario_path("case_a_markov.ron"), "--json", "--until", "20"]);
    assert!(s["mission"].get("red_relocations").is_none(), "{}", s["mission"]);
}

#[test]
fn paired_differences_are_the_mean_of_the_per_seed_differences() {
    let dir = std::env::temp_dir().join(format!("idcfd-paired-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("sweep.json");
    let out_s = out.to_str().unwrap();
    let path = scenario_path("case_a_moving.ron");
    let vary = "world.Airships.mission.policy=Table,Oracle";
    let (code, _, err) = idcfd(&["sweep", &path, "--vary", vary, "--seeds", "1..3", "--out", out_s]);
    assert_eq!(code, 0, "{err}");
    let sweep: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let delivered = |cell: usize| -> Vec<f64> {
        sweep["cells"][cell]["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["mission"]["munitions_delivered"].as_f64().unwrap())
            .collect()
    };
    let (table, oracle) = (delivered(0), delivered(1));
    let want = oracle.iter().zip(&table).map(|(b, a)| b - a).sum::<f64>() / 3.0;
    let v = run_json(&["paired", out_s, "--json"]);
    assert_eq!(v["seeds"], serde_json::json!([1, 2, 3]));
    let pair = &v["pairs"][0];
    assert_eq!((pair["a"].as_str().unwrap(), pair["b"].as_str().unwrap()), ("policy=Table", "policy=Oracle"));
    let got = pair["b_minus_a"]["munitions_delivered"]["mean"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    let (code, text, err) = idcfd(&["paired", out_s]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.lines().any(|l| l.starts_with("policy=Oracle - policy=Table: munitions_delivered ")),
        "{text}"
    );
    // A campaign's output is not a sweep's: exit 3, the file named.
    std::fs::write(dir.join("bad.json"), "{\"runs\": []}").unwrap();
    let (code, _, err) = idcfd(&["paired", dir.join("bad.json").to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("bad.json: no `cells`"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
