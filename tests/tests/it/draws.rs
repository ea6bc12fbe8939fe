//! Faults drawn per seed: both syntaxes parse, draws repeat for a seed and differ across seeds,
//! the summary's drawn values are what the plant applied, and a scenario without distributions
//! draws nothing (the bad distributions are in the bad-input catalogue).

use engine::{NoRecorder, SimTime};
use models::faults::FaultKind;
use models::{Built, RunSummary, Scenario, World};

use crate::idcfd;

fn scenario_text(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// string9 with `faults` inserted.
fn string9_faults(faults: &str) -> Scenario {
    let from = "        metrics_from_s: 60.0,\n";
    let text = scenario_text("string9.ron");
    assert!(text.contains(from), "string9.ron no longer contains {from:?}");
    let text = text.replacen(from, &format!("{from}        faults: [{faults}],\n"), 1);
    Scenario::parse(&text, "draws.ron").unwrap()
}

/// Runs `scenario` under `seed` to `until_s`.
fn run(scenario: &Scenario, seed: u64, until_s: f64) -> (Built, RunSummary) {
    let mut built = Built::new(scenario, seed).unwrap();
    built.sim.run_until(SimTime::from_secs_f64(until_s).unwrap(), &mut NoRecorder).unwrap();
    let summary = built.summary();
    (built, summary)
}

fn drawn(s: &RunSummary, field: &str) -> f64 {
    let path = format!("world.Airships.faults[0].{field}");
    s.drawn.iter().find(|d| d.path == path).unwrap_or_else(|| panic!("{path} not drawn: {:?}", s.drawn)).value
}

#[test]
fn a_plain_number_and_a_distribution_are_both_fault_syntax() {
    let fixed = string9_faults("(vehicle: 3, motor: 1, kind: HardOver(force_n: 2.0), onset_s: 240.0)");
    let World::Airships(w) = &fixed.world else { panic!("not airships") };
    let plan = &w.faults[0];
    assert!(plan.vehicles.is_empty() && plan.onset_s.is_none() && plan.params.is_empty());
    assert_eq!((plan.fault.vehicle, plan.fault.onset_s), (2, 240.0));
    let random = string9_faults(
        "(vehicle: OneOf([2, 3, 4]), motor: 1, kind: HardOver(force_n: Uniform(1.0, 3.5)), onset_s: OneOf([100.0, 200.0]))",
    );
    let World::Airships(w) = &random.world else { panic!("not airships") };
    let plan = &w.faults[0];
    assert_eq!(plan.vehicles, [1, 2, 3]);
    assert!(plan.onset_s.is_some());
    assert_eq!(plan.params.iter().map(|p| p.0).collect::<Vec<_>>(), ["force_n"]);
}

#[test]
fn draws_repeat_for_a_seed_differ_across_seeds_and_stay_in_their_support() {
    let text = scenario_text("case_b_random.ron");
    let scenario = Scenario::parse(&text, "case_b_random.ron").unwrap();
    let draws = |seed: u64| Built::new(&scenario, seed).unwrap().summary().drawn;
    let mut onsets = Vec::new();
    let mut vehicles = Vec::new();
    for seed in 1..=12 {
        let d = draws(seed);
        assert_eq!(d, draws(seed), "seed {seed} drew differently twice");
        let paths: Vec<&str> = d.iter().map(|d| d.path.as_str()).collect();
        assert_eq!(
            paths,
            [
                "world.Airships.faults[0].vehicle",
                "world.Airships.faults[0].onset_s",
                "world.Airships.faults[0].kind.force_n"
            ]
        );
        assert!((2.0..=8.0).contains(&d[0].value) && d[0].value.fract() == 0.0, "{d:?}");
        assert!((120.0..1000.0).contains(&d[1].value), "{d:?}");
        assert!((1.0..3.5).contains(&d[2].value), "{d:?}");
        vehicles.push(d[0].value as u32);
        onsets.push(d[1].value);
    }
    onsets.sort_by(f64::total_cmp);
    onsets.dedup();
    assert_eq!(onsets.len(), 12, "onsets repeat across seeds: {onsets:?}");
    vehicles.sort_unstable();
    vehicles.dedup();
    assert!(vehicles.len() >= 3, "12 seeds drew only vehicles {vehicles:?}");
}

#[test]
fn the_drawn_values_in_the_summary_are_what_the_plant_applied() {
    let scenario = string9_faults(
        "(vehicle: OneOf([3, 4, 5]), motor: 2, kind: HardOverRamp(force_n: Uniform(1.0, 3.5), ramp_s: OneOf([0.5, 1.0])), onset_s: Uniform(1.0, 2.5))",
    );
    for seed in [1, 2, 3] {
        let (built, s) = run(&scenario, seed, 3.0);
        assert_eq!(s.faults.len(), 1, "seed {seed}: the fault has not begun by 3 s");
        let f = &s.faults[0];
        assert_eq!(f64::from(f.vehicle), drawn(&s, "vehicle"));
        assert_eq!(f.onset_s, drawn(&s, "onset_s"));
        assert_eq!(f.magnitude, Some(drawn(&s, "kind.force_n")));
        let applied = built.plant().unwrap().faults[0].fault;
        assert_eq!(built.plant().unwrap().vehicles[applied.vehicle as usize].id, f.vehicle);
        assert_eq!(applied.onset_s, f.onset_s);
        let FaultKind::HardOverRamp { force_n, ramp_s } = applied.kind else { panic!("{:?}", applied.kind) };
        assert_eq!((Some(force_n), ramp_s), (f.magnitude, drawn(&s, "kind.ramp_s")));
        let status = s.vehicles.iter().find(|v| v.id == f.vehicle).unwrap().status;
        assert_eq!(status, "faulty");
    }
}

#[test]
fn a_draw_from_a_single_value_runs_exactly_like_the_plain_value() {
    // Drawing takes its own streams: no model's draws move, so the runs are the same event for
    // event; and a scenario of plain values draws nothing.
    let plain = string9_faults("(vehicle: 2, motor: 1, kind: HardOver(force_n: 3.0), onset_s: 1.5)");
    let one = string9_faults(
        "(vehicle: OneOf([2]), motor: 1, kind: HardOver(force_n: OneOf([3.0])), onset_s: OneOf([1.5]))",
    );
    let (_, a) = run(&plain, 4, 3.0);
    let (_, b) = run(&one, 4, 3.0);
    assert!(a.drawn.is_empty());
    assert_eq!(b.drawn.len(), 3);
    assert_eq!(a.faults, b.faults);
    assert_eq!((a.events, &a.fingerprint), (b.events, &b.fingerprint));
}

#[test]
fn only_the_random_example_among_the_shipped_scenarios_draws() {
    let dir = format!("{}/../scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".ron"))
        .collect();
    names.sort();
    for name in names {
        let scenario = Scenario::parse(&scenario_text(&name), &name).unwrap();
        let drawn = Built::new(&scenario, 1).unwrap().summary().drawn;
        assert_eq!(drawn.is_empty(), name != "case_b_random.ron", "{name}: {drawn:?}");
    }
}

#[test]
fn idcfd_run_lists_the_drawn_values_in_text_and_json() {
    let path = format!("{}/../scenarios/case_b_random.ron", env!("CARGO_MANIFEST_DIR"));
    let (code, out, err) = idcfd(&["run", &path, "--seed", "3", "--until", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("drawn: world.Airships.faults[0].vehicle = "), "{out}");
    assert!(out.contains("drawn: world.Airships.faults[0].kind.force_n = "), "{out}");
    let (code, out, err) = idcfd(&["run", &path, "--seed", "3", "--until", "1", "--json"]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let drawn = json["drawn"].as_array().unwrap();
    assert_eq!(drawn.len(), 3);
    assert_eq!(drawn[1]["path"], "world.Airships.faults[0].onset_s");
    assert!(drawn[1]["value"].as_f64().is_some_and(|t| (120.0..1000.0).contains(&t)));
}
