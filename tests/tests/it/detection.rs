//! Fault detection and reconfiguration (paper Section II-B, case B): the pinned detection table,
//! the n_s table against `tools/checks/ns_table.py`, behaviour that must hold on every seed we
//! run here, and bad detection settings.
//!
//! The figures over seeds 1–100 (detection rates, delay quantiles, false alarms, the change
//! test's false-alarm rate) are campaign-scale: `idcfd campaign` measures them
//! (docs/detection.md); the tests pin the per-seed facts.

use engine::NoRecorder;
use models::detect::threshold::{beta_binomial_ns, beta_binomial_pf, paper_ns, paper_pf};
use models::{Built, RunSummary, Scenario};

pub(crate) fn scenario_text(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// `text` flown as before issue 16's tenth pass: the paper's eq. (2) alone (no velocity damping
/// of the followers), k's window read at the paper's p_F with every change of k a veto (no
/// `k_explains_ratio`, the eleventh pass), and DAFD at the thresholds calibrated
/// for that (0.2902 m for case B's family, 0.2370 m for case A's). Tests whose run was found
/// before the damping and no longer reaches the situation they pin run this (bit for bit the
/// runs of that time: docs/detection-benchmark.md, "Tenth pass").
pub(crate) fn under_eq2_alone(text: &str) -> String {
    let k = "dnfd: (k_window_p_f: None, k_explains_ratio: 0.0)";
    let t = text
        .replace("dafd: (threshold_m: 0.2261),", &format!("dafd: (threshold_m: 0.2902), {k},"))
        .replace("dafd: (threshold_m: 0.2247),", &format!("dafd: (threshold_m: 0.2370), {k},"));
    assert!(t.contains(k), "a scenario with a calibrated DAFD threshold");
    let t = if t.contains("        control: (") {
        t.replacen("        control: (", "        control: (follower_velocity_damping_rad_per_mps: 0.0, ", 1)
    } else {
        t.replacen(
            "        network: (",
            "        control: (follower_velocity_damping_rad_per_mps: 0.0),\n        network: (",
            1,
        )
    };
    assert!(t.contains("follower_velocity_damping_rad_per_mps: 0.0"), "a world with a network");
    t
}

pub(crate) fn run(text: &str, seed: u64) -> RunSummary {
    let scenario = Scenario::parse(text, "test.ron").unwrap();
    let mut built = Built::new(&scenario, seed).unwrap();
    let end = built.end();
    built.sim.run_until(end, &mut NoRecorder).unwrap();
    built.summary()
}

fn errors_of(text: &str) -> String {
    match Scenario::parse(text, "bad.ron") {
        Ok(_) => panic!("accepted a bad scenario"),
        Err(e) => e.to_string(),
    }
}

/// Python's `{:.2e}` (two-digit exponent), for comparing with the script's output.
fn py_exp(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$e}");
    let (mantissa, exp) = s.split_once('e').unwrap();
    let e: i32 = exp.parse().unwrap();
    format!("{mantissa}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

#[test]
fn the_ns_table_matches_ns_table_py_and_is_pinned() {
    let mut paper = Vec::new();
    for n1 in [10u32, 25, 50, 100] {
        for alpha in [0.9, 0.95, 0.99] {
            for p_f in [1e-2, 1e-3, 1e-4] {
                let ns = paper_ns(n1, alpha, p_f);
                let achieved = if ns > 0 { paper_pf(n1, alpha, ns) } else { 0.0 };
                paper.push(format!(
                    "N1={n1:3} alpha={alpha:.2} pF={} n_s={ns:3} p_s={:.2} P_F={}",
                    py_exp(p_f, 0),
                    f64::from(ns) / f64::from(n1),
                    py_exp(achieved, 2)
                ));
            }
        }
    }
    let python =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../golden/ns_table.binom_check.txt"))
            .unwrap();
    let python: Vec<&str> = python.lines().collect();
    assert_eq!(paper, python, "regenerate with python3 tools/checks/ns_table.py if the script changed");
    assert_eq!(paper_ns(50, 0.95, 1e-3), 42, "docs/model-reference.md §5.3");
    // The corrected thresholds for the same test sizes, against a reference window twice as long.
    let mut corrected = Vec::new();
    for n in [10u32, 25, 50, 100] {
        for alpha in [0.9, 0.95, 0.99] {
            for p_f in [1e-2, 1e-3, 1e-4] {
                let ns = beta_binomial_ns(n, 2 * n, alpha, p_f);
                corrected.push(format!(
                    "n={n:3} m={:3} alpha={alpha:.2} pF={} n_s={ns:3} P_F={}",
                    2 * n,
                    py_exp(p_f, 0),
                    py_exp(beta_binomial_pf(n, 2 * n, alpha, ns), 2)
                ));
            }
        }
    }
    let text = format!(
        "# the paper's binomial n_s (eq. (14), corrected reading)\n{}\n# beta-binomial n_s for an estimated band (m reference samples)\n{}",
        paper.join("\n"),
        corrected.join("\n")
    );
    crate::golden!("ns_table", text);
}

#[test]
fn case_b_detection_table_for_seeds_1_to_5_is_pinned() {
    let text = scenario_text("case_b.ron");
    let mut lines = vec!["detector monitor suspect onset_s detection_s delay_s".to_owned()];
    for seed in 1..=5 {
        let s = run(&text, seed);
        for d in &s.detections {
            let onset = s.faults.iter().find(|f| f.vehicle == d.suspect).map(|f| f.onset_s);
            lines.push(format!(
                "seed {seed}: {} {} {} {} {:.1} {}",
                d.detector,
                d.monitor,
                d.suspect,
                onset.map_or("-".to_owned(), |t| format!("{t:.1}")),
                d.time_s,
                onset.map_or("-".to_owned(), |t| format!("{:.1}", d.time_s - t))
            ));
        }
        // What must hold on every seed (issue 6): DAFD on 3 flags 2 within 5 s, 7 flags
        // 6, nobody else is named, DAFD leaves the float alone, and the string re-forms.
        let by = |det: &str, m: u32, sus: u32| {
            s.detections.iter().find(|d| d.detector == det && d.monitor == m && d.suspect == sus)
        };
        let dafd =
            by("DAFD", 3, 2).unwrap_or_else(|| panic!("seed {seed}: DAFD on 3 missed 2: {:?}", s.detections));
        assert!(dafd.time_s - 240.0 <= 5.0, "seed {seed}: DAFD delay {}", dafd.time_s - 240.0);
        // Vehicle 7 names 6: by DNFD (the paper's detector) or, since followers lay their slots
        // out along the plan's course (docs/model.md, "The heading that lays out the slots"),
        // by PROXIMITY when DNFD is slower (seed 2 here; about half of seeds 1-100, measured).
        assert!(
            by("DNFD", 7, 6).or(by("PROXIMITY", 7, 6)).is_some(),
            "seed {seed}: 7 missed 6: {:?}",
            s.detections
        );
        assert!(
            s.detections.iter().all(|d| d.suspect == 2 || d.suspect == 6),
            "seed {seed}: {:?}",
            s.detections
        );
        assert!(by("DAFD", 7, 6).is_none(), "seed {seed}: DAFD flagged the float");
        let f = s.formation.as_ref().unwrap();
        let after = f.min_separation_after_reconfiguration_m.unwrap();
        assert!(after >= 1.5, "seed {seed}: closest approach after reconfiguration {after} m");
        for r in &s.reconfigurations {
            let settled = r.settled_after_s.unwrap_or(f64::INFINITY);
            assert!(settled <= 30.0, "seed {seed}: vehicle {} took {settled} s to settle", r.vehicle);
        }
        let pairs: Vec<(u32, Option<u32>)> = s.reconfigurations.iter().map(|r| (r.vehicle, r.to)).collect();
        assert_eq!(pairs, [(3, Some(1)), (7, Some(5))], "seed {seed}: 3 re-attaches to 1 and 7 to 5");
        assert!(s.reconfigurations.iter().all(|r| (r.range_m - 6.0).abs() < 1e-9), "vector-summed 3 m + 3 m");
    }
    crate::golden!("case_b_detections", lines.join("\n"));
}

#[test]
fn case_b_without_faults_names_nobody_on_seeds_1_to_5() {
    let text = scenario_text("case_b_nofault.ron");
    for seed in 1..=5 {
        let s = run(&text, seed);
        assert!(s.detections.is_empty(), "seed {seed}: {:?}", s.detections);
        assert!(s.reconfigurations.is_empty());
        // Every follower ran both detectors on its leader for most of the run.
        for m in s.detectors.iter().filter(|m| m.vehicle != 1) {
            let on = &m.suspects[0];
            assert_eq!(on.suspect, m.vehicle - 1);
            assert!(
                on.dafd_monitored_s > 900.0,
                "seed {seed}: DAFD on {} ran {} s",
                m.vehicle,
                on.dafd_monitored_s
            );
            assert!(
                on.dnfd_monitored_s > 600.0,
                "seed {seed}: DNFD on {} ran {} s",
                m.vehicle,
                on.dnfd_monitored_s
            );
            assert!(on.dafd_max_residual_m < 0.2261, "below the calibrated threshold");
        }
    }
}

#[test]
fn a_lost_leader_hands_over_to_the_next_vehicle() {
    // Body damage (total, sudden) on the leader of case_b_nofault: 2 sees it fall (DAFD, since
    // its threshold was re-calibrated with the followers' velocity damping of issue 16's tenth
    // pass; PROXIMITY, a vehicle that vanished, before), leads along the reference, and 3 keeps
    // following 2.
    let text = scenario_text("case_b_nofault.ron").replacen(
        "        network: (",
        "        faults: [(vehicle: 1, kind: BuoyancyLossSudden(fraction: 1.0), onset_s: 150.0)],\n        network: (",
        1,
    );
    let s = run(&text.replace("duration_s: 1150.0", "duration_s: 400.0"), 1);
    let d = &s.detections[0];
    assert_eq!((d.monitor, d.suspect), (2, 1), "{:?}", s.detections);
    assert_eq!(s.detections.len(), 1, "nobody else: {:?}", s.detections);
    assert!(d.time_s > 150.0 && d.time_s < 170.0, "{}", d.time_s);
    assert_eq!(s.reconfigurations[0].vehicle, 2);
    assert_eq!(s.reconfigurations[0].to, None, "2 leads");
    assert!(s.vehicles[1..].iter().all(|v| v.status == "healthy" && (v.final_altitude_m - 5.0).abs() < 0.5));
    let f = s.formation.unwrap();
    assert!(f.min_separation_after_reconfiguration_m.unwrap() >= 1.5);
}

#[test]
fn bad_detection_settings_name_the_field_and_the_vehicle() {
    let base = scenario_text("case_b_nofault.ron");
    let with = |from: &str, to: &str| {
        assert!(base.contains(from), "case_b_nofault.ron no longer contains {from:?}");
        errors_of(&base.replacen(from, to, 1))
    };
    let m =
        with("dafd: (threshold_m: 0.2261),", "dafd: (threshold_m: 0.2261), dnfd: (monitors: [1, 4, 12]),");
    assert!(m.contains("world.Airships.detection.dnfd.monitors[0]: vehicle 1 leads formation 1 and has no leader to monitor"), "{m}");
    assert!(m.contains("world.Airships.detection.dnfd.monitors[2]: no vehicle 12 in the scenario"), "{m}");
    let m = with("        network: (", "        network: (enabled: false,");
    assert!(m.contains("vehicle 2 has indegree 1 in G_DNFD"), "{m}");
    let m = with(
        "dafd: (threshold_m: 0.2261),",
        "dafd: (threshold_m: -1.0, poles: (0.0, 1.0)), dnfd: (n1: 50, n2: 40, alpha: 1.0),",
    );
    for needle in [
        "world.Airships.detection.dafd.threshold_m",
        "world.Airships.detection.dafd.poles.0",
        "world.Airships.detection.dnfd.n2: needs 0 < n1 < n2",
        "world.Airships.detection.dnfd.alpha: must lie strictly between 0 and 1",
    ] {
        assert!(m.contains(needle), "{needle} not in {m}");
    }
    let m = with("dafd: (threshold_m: 0.2261),", "dafd: (threshold_m: 0.2261, tau: 1.0),");
    assert!(m.contains("tau"), "{m}");
}

#[test]
fn case_b_is_reproducible_bit_for_bit() {
    let text = scenario_text("case_b.ron");
    let (a, b) = (run(&text, 3), run(&text, 3));
    assert_eq!(a.fingerprint, b.fingerprint);
    assert_eq!(a.detections, b.detections);
    assert_ne!(a.fingerprint, run(&text, 4).fingerprint);
}

/// `idcfd calibrate --thresholds` reuses a DAFD-free run for every threshold at or above its
/// largest J_r: that run must be the run at such a threshold, event for event.
#[test]
fn a_dafd_threshold_at_the_largest_residual_changes_nothing_in_the_run() {
    let text = scenario_text("case_b_nofault.ron").replace("duration_s: 1150.0", "duration_s: 120.0");
    assert!(text.contains("dafd: (threshold_m: 0.2261)"));
    let free = run(&text.replace("dafd: (threshold_m: 0.2261)", "dafd: ()"), 3);
    assert!(free.detections.iter().all(|d| d.detector != "DAFD"));
    let largest =
        free.detectors.iter().flat_map(|m| &m.suspects).map(|s| s.dafd_max_residual_m).fold(0.0, f64::max);
    assert!(largest > 0.05, "DAFD evaluated: {largest}");
    let at =
        run(&text.replace("dafd: (threshold_m: 0.2261)", &format!("dafd: (threshold_m: {largest:?})")), 3);
    assert_eq!(at.fingerprint, free.fingerprint);
    // Just below it, DAFD may alarm: the shortcut stops there.
    let below = run(
        &text.replace("dafd: (threshold_m: 0.2261)", &format!("dafd: (threshold_m: {:?})", largest * 0.5)),
        3,
    );
    assert!(below.detections.iter().any(|d| d.detector == "DAFD"), "half the largest J_r alarms");
}
