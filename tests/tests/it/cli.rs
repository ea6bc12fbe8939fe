//! `idcfd` through its entry point: outputs, JSON contract and exit codes.

use std::path::PathBuf;

use crate::idcfd;

fn scenario(name: &str) -> String {
    format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("idcfd-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn run_json_has_the_contract_fields_and_is_reproducible() {
    let path = scenario("phold_small.ron");
    let (code, out, err) = idcfd(&["run", &path, "--json"]);
    assert_eq!(code, 0, "{err}");
    let a: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in ["scenario", "seed", "sim_time_s", "events", "fingerprint", "wall_s", "realtime_factor"] {
        assert!(a.get(key).is_some(), "missing {key} in {out}");
    }
    assert_eq!(a["scenario"], "phold_small");
    assert_eq!(a["seed"], 1);
    assert_eq!(a["sim_time_s"], 200.0);
    assert_eq!(a["fingerprint"].as_str().unwrap().len(), 16);
    let (_, out_b, _) = idcfd(&["run", &path, "--json"]);
    let b: serde_json::Value = serde_json::from_str(&out_b).unwrap();
    assert_eq!(a["fingerprint"], b["fingerprint"]);
    let (_, out_c, _) = idcfd(&["run", &path, "--json", "--seed", "2"]);
    let c: serde_json::Value = serde_json::from_str(&out_c).unwrap();
    assert_eq!(c["seed"], 2);
    assert_ne!(a["fingerprint"], c["fingerprint"]);
}

#[test]
fn bare_run_uses_the_built_in_default_and_until_shortens_it() {
    let (code, out, err) = idcfd(&["run", "--until", "10"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("simulated 10.000 s"), "{out}");
    assert!(out.contains("fingerprint "), "{out}");
}

#[test]
fn a_missing_scenario_is_bad_input() {
    let (code, _, err) = idcfd(&["run", "/no/such/file.ron"]);
    assert_eq!(code, 3);
    assert!(err.contains("/no/such/file.ron: cannot read"), "{err}");
}

#[test]
fn a_malformed_scenario_is_a_positioned_error_with_exit_3() {
    let p = temp_file(
        "broken.ron",
        "(\n  name: \"x\",\n  duration_s: 1.0,\n  world: Phold(lps: 2, init_events: 1, remote_prob: 0.5, mean_increment_s: 1.0, extra: 3),\n)\n",
    );
    let (code, _, err) = idcfd(&["run", p.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("broken.ron:4:"), "{err}");
    assert!(err.contains("extra"), "{err}");
    let p = temp_file("truncated.ron", "(\n  name: \"x\",\n  duration_s: 1.");
    let (code, _, err) = idcfd(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("truncated.ron:3:"), "{err}");
}

#[test]
fn invalid_values_are_field_path_errors_with_exit_3() {
    let p = temp_file(
        "invalid.ron",
        "(name: \"x\", duration_s: 0.0, world: Phold(lps: 2, init_events: 1, remote_prob: NaN, mean_increment_s: -1.0))",
    );
    let (code, _, err) = idcfd(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    for path in ["duration_s", "world.Phold.remote_prob", "world.Phold.mean_increment_s"] {
        assert!(err.contains(&format!("invalid.ron: {path}: ")), "{path} missing in {err}");
    }
}

#[test]
fn check_accepts_a_good_scenario() {
    let (code, out, _) = idcfd(&["check", &scenario("phold_small.ron")]);
    assert_eq!(code, 0);
    assert!(out.contains("ok (phold_small, 200 s simulated)"), "{out}");
    let (code, out, _) = idcfd(&["check", &scenario("three_formations.ron")]);
    assert_eq!(code, 0);
    assert!(out.contains("ok (three_formations, 240 s simulated)"), "{out}");
}

#[test]
fn usage_errors_exit_2_and_version_names_the_commit() {
    assert_eq!(idcfd(&["run", "--seed", "minus-one"]).0, 2);
    assert_eq!(idcfd(&["run", "--until", "-3"]).0, 2);
    assert_eq!(idcfd(&["frobnicate"]).0, 2);
    let (code, out, _) = idcfd(&["--version"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("idcfd 0.1.0 (commit "), "{out}");
}

#[test]
fn bench_phold_prints_its_key_value_line_last() {
    let (code, out, err) =
        idcfd(&["bench", "phold", "--lps", "20", "--init", "4", "--events", "5000", "--reps", "1"]);
    assert_eq!(code, 0, "{err}");
    let last = out.lines().last().unwrap();
    let keys: Vec<&str> = last.split_whitespace().skip(1).map(|kv| kv.split('=').next().unwrap()).collect();
    assert_eq!(
        keys,
        ["lps", "init", "remote", "events", "engine_ev_per_s", "heap_ev_per_s", "ratio", "bytes_per_pending"]
    );
    assert!(last.starts_with("phold lps=20 init=4 remote=0.9 events=5000 "), "{last}");
}

#[test]
fn bench_game_prints_case_a_with_its_states_seconds_and_bytes() {
    let (code, out, err) = idcfd(&["bench", "game", "--case-a-only"]);
    assert_eq!(code, 0, "{err}");
    let last = out.lines().last().unwrap();
    let keys: Vec<&str> = last.split_whitespace().skip(1).map(|kv| kv.split('=').next().unwrap()).collect();
    assert_eq!(
        keys,
        [
            "case",
            "placements",
            "states",
            "seconds",
            "us_per_state",
            "heap_bytes_per_state",
            "rss_bytes_per_state",
            "worst",
            "worst_value"
        ]
    );
    // Case A's six unit placements share 2 681 entries; c* is configuration 10 at 16.5.
    assert!(last.starts_with("game case=case_a placements=6 states=2681 "), "{last}");
    assert!(last.ends_with(" worst=10 worst_value=16.5"), "{last}");
}

#[test]
fn game_prints_the_most_dangerous_configuration_as_the_scenario_writes_it() {
    let (code, out, err) = idcfd(&["game", "--episodes", "5"]);
    assert_eq!(code, 0, "{err}");
    let line = out.lines().find(|l| l.starts_with("table: ")).unwrap();
    assert!(
        line.starts_with("table: most dangerous configuration [Unit, Unit, Empty, Decoy] (value 16.5;"),
        "{line}"
    );
}

#[test]
fn bench_airship_prints_its_key_value_line_last() {
    let (code, out, err) =
        idcfd(&["bench", "airship", "--vehicles", "3", "--step-ms", "10", "--seconds", "5", "--reps", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("same_work=yes"), "{out}");
    let last = out.lines().last().unwrap();
    let keys: Vec<&str> = last.split_whitespace().skip(1).map(|kv| kv.split('=').next().unwrap()).collect();
    assert_eq!(
        keys,
        ["vehicles", "step_ms", "sim_s", "events", "ev_per_s", "realtime_factor", "overhead_ratio"]
    );
}

#[test]
fn airship_run_json_lists_every_vehicle_and_the_formation_figures() {
    let (code, out, err) = idcfd(&["run", &scenario("string9.ron"), "--until", "30", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["vehicles"].as_array().unwrap().len(), 9);
    for key in ["id", "formation", "status", "lost_at_s", "final_altitude_m"] {
        assert!(v["vehicles"][0].get(key).is_some(), "vehicle field {key} missing");
    }
    assert!(v["formation"]["min_separation_m"].is_number());
    assert!(v["faults"].as_array().unwrap().is_empty());
    assert!(v["detections"].as_array().unwrap().is_empty());
}

#[test]
fn an_invalid_airship_scenario_exits_3_naming_the_field() {
    let text =
        std::fs::read_to_string(scenario("string9.ron")).unwrap().replace("step_ms: 10.0", "step_ms: 30.0");
    let p = temp_file("bad_step.ron", &text);
    let (code, _, err) = idcfd(&["run", p.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("bad_step.ron: world.Airships.time.sample_ms: T_s = 100 ms must be a whole multiple"),
        "{err}"
    );
}

#[test]
fn path_reproduces_the_worked_example_of_model_reference_4_2() {
    let (code, out, err) =
        idcfd(&["path", "--waypoints", "0,0,0;10,5,90", "--tangent-scale", "1.2", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let near = |key: &str, want: f64| {
        let got = v[key].as_f64().unwrap();
        assert!((got - want).abs() <= 0.005 * want, "{key} = {got}, want {want} ± 0.5 %");
    };
    near("abs_rotation_index", 0.251);
    near("kappa_peak_per_m", 0.2416);
    near("length_m", 12.5624);
    assert_eq!(v["replanned"], false);
    assert!(v["min_clearance_m"].is_null());
    assert_eq!(v["segments"].as_array().unwrap().len(), 1);
}

#[test]
fn path_around_a_threat_replans_keeps_clear_and_draws_svg() {
    let svg = std::env::temp_dir().join(format!("idcfd-it-{}-fig2.svg", std::process::id()));
    let (code, out, err) = idcfd(&[
        "path",
        "--waypoints",
        "0,0,0;100,0,0",
        "--threat",
        "50,1,8",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["replanned"], true);
    assert!(v["min_clearance_m"].as_f64().unwrap() >= 0.0);
    assert!(v["kappa_peak_per_m"].as_f64().unwrap() <= v["kappa_bound_per_m"].as_f64().unwrap());
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.contains("stroke=\"blue\"") && drawing.contains("stroke=\"green\""), "{drawing}");
    assert!(drawing.contains("stroke-dasharray"), "safety circle missing");
}

#[test]
fn an_unflyable_path_is_bad_input_and_a_malformed_pose_is_usage() {
    let (code, _, err) = idcfd(&["path", "--waypoints", "0,0,0;0,2,180"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("no tangent scale"), "{err}");
    assert_eq!(idcfd(&["path", "--waypoints", "0,0;1,1,0"]).0, 2);
    assert_eq!(idcfd(&["path", "--waypoints", "0,0,0;5,0,0", "--threat", "1,1,-2"]).0, 2);
}

fn short_string9() -> PathBuf {
    let text = std::fs::read_to_string(scenario("string9.ron"))
        .unwrap()
        .replace("duration_s: 300.0", "duration_s: 30.0");
    temp_file("string9_30s.ron", &text)
}

fn campaign_file(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("idcfd-it-{}-{name}", std::process::id()))
}

#[test]
fn campaigns_do_not_depend_on_jobs_and_shards_merge_to_the_same_bytes() {
    let s = short_string9();
    let s = s.to_str().unwrap();
    let (j1, j2) = (campaign_file("j1.json"), campaign_file("j2.json"));
    assert_eq!(idcfd(&["campaign", s, "--seeds", "1..8", "--jobs", "1", "--out", j1.to_str().unwrap()]).0, 0);
    assert_eq!(idcfd(&["campaign", s, "--seeds", "1..8", "--jobs", "2", "--out", j2.to_str().unwrap()]).0, 0);
    let whole = std::fs::read(&j1).unwrap();
    assert_eq!(whole, std::fs::read(&j2).unwrap(), "--jobs changed the output");
    let parts: Vec<PathBuf> = (0..4).map(|i| campaign_file(&format!("part{i}.json"))).collect();
    for (i, p) in parts.iter().enumerate() {
        let shard = format!("{i}/4");
        assert_eq!(
            idcfd(&["campaign", s, "--seeds", "1..8", "--shard", &shard, "--out", p.to_str().unwrap()]).0,
            0
        );
    }
    let merged = campaign_file("merged.json");
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    assert_eq!(idcfd(&args).0, 0);
    assert_eq!(std::fs::read(&merged).unwrap(), whole, "merged shards differ from the unsharded run");
    let v: serde_json::Value = serde_json::from_slice(&whole).unwrap();
    let seeds: Vec<u64> = v["runs"].as_array().unwrap().iter().map(|r| r["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds, (1..=8).collect::<Vec<_>>());
    assert_eq!(v["aggregate"]["runs"], 8);
    // A missing shard, or one given twice, is reported with exit 3.
    let (code, _, err) = idcfd(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        parts[3].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("missing shard(s) 2 of 4"), "{err}");
    let (code, _, err) = idcfd(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        parts[2].to_str().unwrap(),
        parts[3].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("shard 0 given twice"), "{err}");
    // A run summary without a field the aggregate reads is refused, not counted as zero.
    let mut part: serde_json::Value = serde_json::from_slice(&std::fs::read(&parts[2]).unwrap()).unwrap();
    part["runs"][0]["formation"].as_object_mut().unwrap().remove("min_separation_m");
    let edited = campaign_file("part2_edited.json");
    std::fs::write(&edited, serde_json::to_string(&part).unwrap()).unwrap();
    let (code, _, err) = idcfd(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        edited.to_str().unwrap(),
        parts[3].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("seed 3") && err.contains("missing field `min_separation_m`"), "{err}");
}

#[test]
fn the_human_summary_of_an_airship_run_lists_states_faults_and_network() {
    let (code, out, err) = idcfd(&["run", &scenario("faults_demo.ron")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("vehicles: 0 healthy, 5 faulty, 4 lost"), "{out}");
    assert!(out.contains("fault: vehicle 2 motor 1 hard_over at 100.00 s"), "{out}");
    assert!(out.contains("network: 7299 sent, 5649 delivered, 1650 lost (220 to outages)"), "{out}");
}

#[test]
fn bare_run_is_case_b_and_reports_its_detections() {
    let (code, out, err) = idcfd(&["run"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("scenario case_b  seed 1"), "{out}");
    assert!(
        out.contains("detection: DAFD on vehicle 3 flags vehicle 2 at 241.70 s, 1.70 s after its fault"),
        "{out}"
    );
    assert!(out.contains("detection: DNFD on vehicle 7 flags vehicle 6"), "{out}");
    assert!(out.contains("re-attachment: vehicle 3 follows 1 at 6.0 m"), "{out}");
}

/// case_b_nofault cut to 150 s (detectors from 80 s), for quick calibrations and campaigns.
fn short_case_b(faults: bool) -> PathBuf {
    let name = if faults { "case_b.ron" } else { "case_b_nofault.ron" };
    let text = std::fs::read_to_string(scenario(name)).unwrap();
    assert!(text.contains("duration_s: 1150.0"));
    let text =
        text.replace("duration_s: 1150.0", "duration_s: 150.0").replace("onset_s: 240.0", "onset_s: 120.0");
    temp_file(&format!("short_{name}"), &text)
}

#[test]
fn calibrate_prints_a_threshold_from_fault_free_runs_only() {
    let p = short_case_b(false);
    let (code, out, err) = idcfd(&["calibrate", p.to_str().unwrap(), "--seeds", "1..3", "--jobs", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("3 fault-free runs (seeds 1..3): J_r max"), "{out}");
    let line = out.lines().find(|l| l.starts_with("threshold_m: ")).unwrap();
    let th: f64 = line["threshold_m: ".len()..].split_whitespace().next().unwrap().parse().unwrap();
    assert!(th > 0.05 && th < 1.0, "{line}");
    // The same with one thread: the result does not depend on --jobs.
    let (_, one, _) = idcfd(&["calibrate", p.to_str().unwrap(), "--seeds", "1..3"]);
    assert_eq!(one, out);
    let f = short_case_b(true);
    let (code, _, err) = idcfd(&["calibrate", f.to_str().unwrap(), "--seeds", "1..2"]);
    assert_eq!(code, 3);
    assert!(
        err.contains("world.Airships.faults: calibration needs a fault-free scenario (2 faults)"),
        "{err}"
    );
}

#[test]
fn a_campaign_aggregates_detections_per_pair() {
    let p = short_case_b(true);
    let out = std::env::temp_dir().join(format!("idcfd-it-{}/detections.json", std::process::id()));
    let (code, _, err) = idcfd(&[
        "campaign",
        p.to_str().unwrap(),
        "--seeds",
        "1..3",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let d = &doc["aggregate"]["detection"];
    let pair = |detector: &str| {
        d["true_detections"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["detector"] == detector && r["monitor"] == 3 && r["suspect"] == 2)
            .map_or(0, |r| r["runs_detected"].as_u64().unwrap())
    };
    // The 3.5 N hard-over at 120 s (on the +x leg) drives 2 into its leader 1 at 2.6-2.7 m/s
    // about 1.7 s later, on each of seeds 1-3. DAFD (threshold 0.2261 m since issue 16's tenth
    // pass) names it just before, in 2 of the 3 runs; in the third both are lost and 3 names 2 by
    // PROXIMITY (a lost vehicle). Each run names 2 once, so the pairs add up to the vehicle's.
    assert_eq!((pair("DAFD"), pair("PROXIMITY")), (2, 1), "{d}");
    let v2 = d["faults"]["by_vehicle"].as_array().unwrap().iter().find(|r| r["vehicle"] == 2).unwrap();
    assert_eq!(v2["detected"]["count"], 3, "{d}");
    assert!(v2["delay_s_max"].as_f64().unwrap() <= 5.0);
    assert_eq!(v2["detected"]["of"], 3);
    let [lo, hi] = [0, 1].map(|i| v2["detected"]["ci95"][i].as_f64().unwrap());
    assert!(lo > 0.292 && lo < 0.293 && hi == 1.0, "3 of 3: [0.2924, 1]: {lo} {hi}");
    assert_eq!(d["runs_with_false_detection"], 0, "{d}");
    assert_eq!(d["runs_naming_healthy"]["count"], 0, "{d}");
    assert_eq!(d["healthy_expelled_runs"], serde_json::json!([3]), "{d}");
    // Two faulty vehicles in each of three runs: every one detected or listed as missed.
    let f = &d["faults"];
    assert_eq!(f["faulty"], 6, "{f}");
    let listed = f["misses"].as_array().unwrap().len() as u64;
    assert_eq!(f["missed"]["count"].as_u64().unwrap(), listed, "{f}");
    let counted = ["detected_first", "detected_after_healthy_expelled", "missed"]
        .map(|k| f[k]["count"].as_u64().unwrap())
        .iter()
        .sum::<u64>();
    assert_eq!(counted, 6, "{f}");
    let c = &d["change_test"];
    assert!(c["windows"].as_u64().unwrap() > 0);
    assert!(c.get("false_alarm_rate").is_none(), "renamed: it counts corners");
    assert!(c["upper_95"].as_f64().unwrap() >= c["changed_per_window"].as_f64().unwrap());
    let monitors = c["by_monitor"].as_array().unwrap();
    let pooled: u64 = monitors.iter().map(|m| m["windows"].as_u64().unwrap()).sum();
    assert_eq!(pooled, c["windows"].as_u64().unwrap(), "the monitors' windows add up to the pool");
}

#[test]
fn calibrate_tabulates_false_alarms_and_detections_per_threshold() {
    let (nf, f) = (short_case_b(false), short_case_b(true));
    let (nf, f) = (nf.to_str().unwrap(), f.to_str().unwrap());
    let args = ["calibrate", nf, "--seeds", "1..2", "--thresholds", "0.1..0.2:0.05", "--faulty", f];
    let (code, out, err) = idcfd(&[&args[..], &["--faulty-seeds", "3..4", "--jobs", "2", "--json"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t = &v["thresholds"];
    assert_eq!(t["faulty"]["seeds"], serde_json::json!([3, 4]), "its own seeds");
    let rows = t["rows"].as_array().unwrap();
    let th: Vec<f64> = rows.iter().map(|r| r["threshold_m"].as_f64().unwrap()).collect();
    assert_eq!(th, [0.1, 0.15, 0.2], "one row per threshold, in order");
    let count = |r: &serde_json::Value, side: &str, what: &str| r[side][what]["count"].as_u64().unwrap();
    for w in rows.windows(2) {
        // Until DAFD's first alarm a run does not depend on its threshold, and a higher one
        // alarms no earlier: fault-free false alarms never rise with the threshold.
        assert!(
            count(&w[1], "fault_free", "false_alarm") <= count(&w[0], "fault_free", "false_alarm"),
            "{t}"
        );
        // A faulty run detected at the higher threshold is, at the lower one, detected or
        // falsely alarmed first (after which it reconfigures and may miss): the only way a
        // lower threshold detects less.
        let (lo, hi) = (&w[0], &w[1]);
        assert!(
            count(hi, "faulty", "detected")
                <= count(lo, "faulty", "detected") + count(lo, "faulty", "false_alarm")
        );
        if count(lo, "faulty", "false_alarm") == 0 {
            assert!(count(hi, "faulty", "detected") <= count(lo, "faulty", "detected"), "{t}");
        }
    }
    // 0.1 m is below the fault-free J_r (a false alarm in every run); 0.2 m is above it, and
    // DAFD on 3 flags the hard-over of 2 in both faulty runs.
    assert_eq!(count(&rows[0], "fault_free", "false_alarm"), 2, "{t}");
    assert_eq!(count(&rows[2], "fault_free", "false_alarm"), 0, "{t}");
    assert_eq!(count(&rows[2], "faulty", "detected"), 2, "{t}");
    assert!(rows[2]["faulty"]["delay_s_median"].as_f64().unwrap() < 3.0, "{t}");
    assert!(t["runs_reused"].as_u64().unwrap() >= 2, "runs above their largest J_r are not run again: {t}");
    // The same JSON, given to `idcfd plot`, draws the ROC and the rates against the threshold.
    let file = temp_file("calibration.json", &out);
    let dir = std::env::temp_dir().join(format!("idcfd-it-{}-roc", std::process::id()));
    let (code, printed, err) = idcfd(&["plot", file.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for (name, label) in [
        ("calibrate_roc", "fault-free runs with a false alarm (fraction)"),
        ("calibrate_thresholds", "threshold J_th, m"),
    ] {
        assert!(printed.contains(&format!("{name}.png")), "{printed}");
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.contains(label), "{name}: axis label");
    }
    // The text table has the same rows.
    let (code, text, err) = idcfd(&[&args[..], &["--faulty-seeds", "3..4", "--jobs", "2"]].concat());
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with("0.")).collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(
        lines[2].contains("0/2 0.000 [0.000, 0.842]") && lines[2].contains("2/2 1.000 [0.158, 1.000]"),
        "{text}"
    );
}

#[test]
fn calibrate_refuses_bad_threshold_tables_naming_the_argument() {
    let (nf, f) = (short_case_b(false), short_case_b(true));
    let (nf, f) = (nf.to_str().unwrap(), f.to_str().unwrap());
    for (extra, says) in [
        (vec!["--thresholds", "0.3..0.2:0.01"], "--thresholds: `0.3..0.2:0.01`: the range is empty"),
        (vec!["--thresholds", "0.2,-1"], "--thresholds: `-1`: a threshold must be finite and > 0"),
        (vec!["--thresholds", "0.2..0.3"], "--thresholds: `0.2..0.3`: expected LO..HI:STEP"),
        (vec!["--thresholds", "0.001..10:0.001"], "more than 1000 thresholds"),
        (vec!["--faulty", f], "--faulty needs --thresholds"),
        (vec!["--eval-seeds", "5..6"], "--eval-seeds needs --thresholds"),
        (vec!["--thresholds", "0.2", "--faulty-seeds", "5..6"], "--faulty-seeds needs --faulty"),
        (vec!["--thresholds", "0.2", "--faulty", nf], "--faulty needs a scenario with faults"),
    ] {
        let (code, _, err) = idcfd(&[&["calibrate", nf, "--seeds", "1..2"][..], &extra].concat());
        assert_eq!(code, 3, "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
    }
}
