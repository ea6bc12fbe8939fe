//! `idcfd plot` of a sweep and of a campaign file: the figures it writes, the axis labels (the
//! varied path as x), and files of no known kind or sweeps of three varied paths refused (exit 3).

use std::path::{Path, PathBuf};

use crate::idcfd;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("idcfd-it-plot-summary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

const FORCE: &str = "world.Airships.faults[0].kind.force_n";

/// The short scenario in a file of the test's own (tests run in parallel).
fn short(name: &str) -> String {
    let p = temp(&format!("{name}.ron"));
    std::fs::write(&p, crate::SHORT_STRING).unwrap();
    p.to_str().unwrap().to_owned()
}

/// Runs `idcfd ARGS` and asserts success.
fn ok(args: &[&str]) -> String {
    let (code, out, err) = idcfd(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    out
}

/// Plots `file` into `dir` and checks that every `names` figure was written, SVG and PNG, non-empty.
fn plots(file: &Path, dir: &str, names: &[&str]) -> PathBuf {
    let out = temp(dir);
    let printed = ok(&["plot", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    for name in names {
        for ext in ["svg", "png"] {
            let f = out.join(format!("{name}.{ext}"));
            assert!(std::fs::metadata(&f).is_ok_and(|m| m.len() > 0), "{} missing or empty", f.display());
            assert!(printed.contains(&format!("{name}.{ext}")), "{printed}");
        }
    }
    assert_eq!(printed.lines().count(), 2 * names.len(), "{printed}");
    out
}

const SWEEP_FIGURES: [&str; 3] = ["sweep_detection", "sweep_delay", "sweep_healthy"];

#[test]
fn a_sweep_of_one_path_plots_its_curves_against_the_varied_path() {
    let (s, f) = (short("one"), temp("one.json"));
    let vary = format!("{FORCE}=2.0,3.5");
    ok(&["sweep", &s, "--vary", &vary, "--seeds", "1..2", "--out", f.to_str().unwrap()]);
    let out = plots(&f, "one", &SWEEP_FIGURES);
    let svg = std::fs::read_to_string(out.join("sweep_detection.svg")).unwrap();
    assert!(svg.contains(FORCE) && svg.contains("detection probability"), "axis labels");
    assert!(svg.contains("any detector"), "the any-detector line");
    let svg = std::fs::read_to_string(out.join("sweep_delay.svg")).unwrap();
    assert!(svg.contains(FORCE) && svg.contains("delay from onset, s"), "axis labels");
    let svg = std::fs::read_to_string(out.join("sweep_healthy.svg")).unwrap();
    assert!(svg.contains("runs expelling a healthy vehicle"), "the expelling line");
}

#[test]
fn a_sweep_of_two_paths_draws_one_line_per_value_of_the_second_and_three_are_refused() {
    let (s, f) = (short("two"), temp("two.json"));
    let (force, onset) = (format!("{FORCE}=2.0,3.5"), "world.Airships.faults[0].onset_s=5,10".to_owned());
    ok(&["sweep", &s, "--vary", &force, "--vary", &onset, "--seeds", "1..1", "--out", f.to_str().unwrap()]);
    let out = plots(&f, "two", &SWEEP_FIGURES);
    let svg = std::fs::read_to_string(out.join("sweep_detection.svg")).unwrap();
    for onset in [5, 10] {
        assert!(
            svg.contains(&format!("any detector, world.Airships.faults[0].onset_s = {onset}")),
            "{onset}"
        );
    }
    assert!(!svg.contains("named the faulty vehicle"), "per-detector lines only against one path");
    // A third varied path: exit 3, naming vary.
    let loss = "world.Airships.network.loss.Bernoulli.prob=0.1".to_owned();
    let f3 = temp("three.json");
    let args = ["sweep", &s, "--vary", &force, "--vary", &onset, "--vary", &loss, "--seeds", "1..1"];
    ok(&[&args[..], &["--out", f3.to_str().unwrap()]].concat());
    let (code, _, err) = idcfd(&["plot", f3.to_str().unwrap(), "--out", temp("three").to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("vary: 3 varied paths"), "{err}");
}

#[test]
fn a_campaign_plots_false_alarms_by_monitor_and_healthy_vehicles_expelled_per_run() {
    let (s, f) = (short("campaign"), temp("campaign.json"));
    ok(&["campaign", &s, "--seeds", "1..2", "--out", f.to_str().unwrap()]);
    let out = plots(
        &f,
        "campaign",
        &["campaign_false_alarms", "campaign_healthy_expelled", "campaign_closest_approach"],
    );
    let svg = std::fs::read_to_string(out.join("campaign_closest_approach.svg")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    let c = &doc["aggregate"]["closest_approach"];
    let want = format!(
        "{:.3} m at least (seed {}, vehicles {}–{} at {:.1} s)",
        c["min_separation_m"].as_f64().unwrap(),
        c["seed"],
        c["vehicles"][0],
        c["vehicles"][1],
        c["time_s"].as_f64().unwrap()
    );
    assert!(svg.contains(&want), "the title names the closest approach: {want}");
    let svg = std::fs::read_to_string(out.join("campaign_false_alarms.svg")).unwrap();
    assert!(svg.contains("monitor (vehicle id)") && svg.contains("changed per 15 s window"), "axis labels");
    let svg = std::fs::read_to_string(out.join("campaign_healthy_expelled.svg")).unwrap();
    assert!(svg.contains("healthy vehicles expelled in the run"), "axis label");
}

#[test]
fn a_file_of_no_known_kind_is_refused_with_exit_3() {
    for (name, text) in [("other.json", r#"{"cells": [], "runs": []}"#), ("text.txt", "hello")] {
        let f = temp(name);
        std::fs::write(&f, text).unwrap();
        let (code, _, err) = idcfd(&["plot", f.to_str().unwrap(), "--out", temp("other").to_str().unwrap()]);
        assert_eq!(code, 3, "{err}");
        assert!(err.contains("not an idcfd trace (no MCAP magic), sweep file"), "{err}");
    }
}
