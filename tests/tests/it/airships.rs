//! The airship layer through the scenario boundary: formation figures of the shipped
//! scenarios, the cross-check against `tools/checks/altav_sanity.py`, and bad input.

use engine::{NoRecorder, SimTime};
use models::airship::dynamics::{PITCH, VX};
use models::{Built, RunSummary, Scenario};

fn scenario_text(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn run(text: &str, seed: u64, until_s: Option<f64>) -> (Built, RunSummary) {
    let scenario = Scenario::parse(text, "test.ron").unwrap();
    let mut built = Built::new(&scenario, seed).unwrap();
    let end = until_s.map_or(built.end(), |s| SimTime::from_secs_f64(s).unwrap());
    built.sim.run_until(end, &mut NoRecorder).unwrap();
    let summary = built.summary();
    (built, summary)
}

#[test]
fn string9_flies_healthy_at_5_m_keeps_spacing_and_takes_off_within_20_s() {
    let (_, s) = run(&scenario_text("string9.ron"), 1, None);
    assert_eq!(s.vehicles.len(), 9);
    for v in &s.vehicles {
        assert_eq!(v.status, "healthy", "vehicle {}", v.id);
        assert!((v.final_altitude_m - 5.0).abs() <= 0.3, "vehicle {} ends at {} m", v.id, v.final_altitude_m);
        let takeoff = v.takeoff_s.expect("took off");
        assert!(takeoff <= 20.0, "vehicle {} took {takeoff} s to reach 5 ± 0.5 m", v.id);
    }
    let f = s.formation.as_ref().unwrap();
    assert!(f.min_separation_m.unwrap() >= 1.5, "min separation {:?}", f.min_separation_m);
    assert!(f.spacing_error_rms_m.unwrap() <= 1.0, "spacing error {:?}", f.spacing_error_rms_m);
}

#[test]
fn string9_formation_figures_are_pinned() {
    // Pinned so that any change to the plant, sensors or control shows up as a reviewed diff
    // (docs/model.md, "Formation figures", has the distribution over 100 seeds).
    let mut lines = Vec::new();
    for seed in 1..=3 {
        let (_, s) = run(&scenario_text("string9.ron"), seed, None);
        let f = s.formation.unwrap();
        lines.push(format!(
            "seed {seed}: spacing_error_rms_m={:.3} min_separation_m={:.3} fingerprint={}",
            f.spacing_error_rms_m.unwrap(),
            f.min_separation_m.unwrap(),
            s.fingerprint
        ));
    }
    crate::golden!("string9_formation_figures", lines.join("\n"));
}

#[test]
fn three_formations_settle_at_5_7_and_9_m_by_formation() {
    let (_, s) = run(&scenario_text("three_formations.ron"), 1, None);
    assert_eq!(s.vehicles.len(), 9);
    for v in &s.vehicles {
        let target = match v.formation {
            1 => 5.0,
            2 => 7.0,
            3 => 9.0,
            other => panic!("unexpected formation {other}"),
        };
        assert_eq!(v.status, "healthy", "vehicle {}", v.id);
        assert!((v.final_altitude_m - target).abs() <= 0.3, "vehicle {} at {} m", v.id, v.final_altitude_m);
    }
}

#[test]
fn cruise_tilt_and_motor_forces_agree_with_altav_sanity_py() {
    // altav_sanity.py (truth feedback at 100 Hz, follower gains k_p 0.15, k_d 0.3 on the true
    // velocity difference) cruises at 0.8 m/s with pitch 7.7°, motor forces
    // [1.02, 0.74, 0.46, 0.74] N and a follower gap of 3.90 m (37.51 − 33.61). Here: noise-free,
    // control at 10 Hz, the script's follower gains, no proximity tracker, the paper's laws (no
    // plan trim, no leader feed-forward), a long straight.
    let square = "reference: RoundedSquare(\n                    speed_mps: 0.8,\n                    start_s: 20.0,\n                    origin_m: (0.0, 0.0),\n                    straight_m: 84.0,\n                    corner_m: 8.0,\n                ),";
    let straight =
        "reference: Polyline(speed_mps: 0.8, start_s: 20.0, waypoints: [(0.0, 0.0), (1000.0, 0.0)]),";
    let text = string9_with(square, straight).replacen(
        "formations: [",
        "plant: (dispersion_pct: 0.0),\n        sensors: (gps_m: 0.0, altitude_m: 0.0, attitude_rad: 0.0, gyro_radps: 0.0, \
         vertical_speed_mps: 0.0, proximity_m: 0.0),\n        control: (follower_kp_rad_per_m: 0.15, \
         follower_kd_rads_per_m: 0.3, proximity_tracker: false, \
         plan_trim: false, leader_velocity_feedforward: false),\n        formations: [",
        1,
    );
    let (built, _) = run(&text, 1, Some(150.0));
    let vehicles = &built.plant().unwrap().vehicles;
    let leader = &vehicles[0];
    let gap = leader.state[models::airship::dynamics::X] - vehicles[1].state[models::airship::dynamics::X];
    assert!((gap - 3.90).abs() < 0.01, "follower gap {gap} m");
    let pitch_deg = leader.state[PITCH].to_degrees();
    assert!((leader.state[VX] - 0.8).abs() < 0.01, "cruise speed {}", leader.state[VX]);
    assert!((pitch_deg - 7.7).abs() < 0.1, "cruise pitch {pitch_deg}°");
    let expected = [1.02, 0.74, 0.46, 0.74];
    for (f, e) in leader.forces_n.iter().zip(expected) {
        assert!((f - e).abs() < 0.01, "motor forces {:?} vs {expected:?}", leader.forces_n);
    }
}

fn errors_of(text: &str) -> String {
    match Scenario::parse(text, "bad.ron") {
        Ok(_) => panic!("accepted a bad scenario"),
        Err(e) => e.to_string(),
    }
}

fn string9_with(from: &str, to: &str) -> String {
    let text = scenario_text("string9.ron");
    assert!(text.contains(from), "string9.ron no longer contains {from:?}");
    text.replacen(from, to, 1)
}

#[test]
fn bad_airship_inputs_are_field_path_errors() {
    let cases = [
        (
            string9_with("time: (", "plant: (mass_kg: -2.0), time: ("),
            "bad.ron: world.Airships.plant.mass_kg: must be a finite number > 0, got -2",
        ),
        (
            string9_with("step_ms: 10.0", "step_ms: 0.0"),
            "bad.ron: world.Airships.time.step_ms: must be a finite number of ms > 0, got 0",
        ),
        (
            string9_with("step_ms: 10.0", "step_ms: 30.0"),
            "bad.ron: world.Airships.time.sample_ms: T_s = 100 ms must be a whole multiple of the step h = 30 ms",
        ),
        (
            string9_with("network_period_samples: 5", "network_period_samples: 0"),
            "bad.ron: world.Airships.time.network_period_samples: p in T_n = p·T_s must be a positive integer, got 0",
        ),
        (
            string9_with("(follower: 5, leader: 4,", "(follower: 5, leader: 42,"),
            "bad.ron: world.Airships.formations[0].edges[3].leader: vehicle 42 is not a member of formation 1",
        ),
        (
            string9_with("(follower: 2, leader: 1,", "(follower: 2, leader: 3,"),
            "bad.ron: world.Airships.formations[0].edges: follower chain 2 → 3 → 2 never reaches leader 1",
        ),
        (
            string9_with("members: [1, 2, 3,", "members: [1, 2, 2,"),
            "bad.ron: world.Airships.formations[0].members[2]: duplicate vehicle id 2",
        ),
        (
            string9_with("(follower: 9, leader: 8, range_m: 3.0, los_deg: 0.0),", ""),
            "bad.ron: world.Airships.formations[0].edges: vehicle 9 of formation 1 follows no one and is not its leader 1",
        ),
    ];
    for (text, expected) in cases {
        let msg = errors_of(&text);
        assert!(msg.contains(expected), "expected {expected:?} in:\n{msg}");
    }
}

/// Start positions far from the origin (an edge of 1e300 m) are binned without overflow: the
/// start-clash check found by the fuzzer once subtracted 1 from a saturated cell index. Two
/// vehicles 1e300 m out and 0.5 m apart still clash (at that scale their distance rounds to 0).
#[test]
fn start_positions_far_out_are_checked_without_overflow() {
    let text = string9_with(
        "(follower: 2, leader: 1, range_m: 3.0, los_deg: 0.0)",
        "(follower: 2, leader: 1, range_m: 1e300, los_deg: 0.0)",
    );
    let text = text.replacen(
        "(follower: 3, leader: 2, range_m: 3.0, los_deg: 0.0)",
        "(follower: 3, leader: 2, range_m: 0.5, los_deg: 0.0)",
        1,
    );
    let e = errors_of(&text);
    assert!(e.contains("vehicles 2 and 3 start 0.000 m apart"), "{e}");
}

/// The vehicle cap is the number of vehicles accepted, not one fewer; a string of that size
/// checks (linearly: about 0.7 s in release), and one vehicle more is a field-path error.
#[test]
fn a_string_of_vehicles_max_airships_validates_and_one_more_is_refused() {
    let max = models::scenario::airships::VEHICLES_MAX as u32;
    let text = tools::bench::string_scenario(max, 10.0, 60.0);
    assert!(text.len() <= models::scenario::FILE_BYTES_MAX, "{} bytes", text.len());
    let s = Scenario::parse(&text, "max.ron").unwrap();
    let models::World::Airships(w) = &s.world else { panic!("not airships") };
    assert_eq!(w.vehicles.len(), max as usize);
    let over = errors_of(&tools::bench::string_scenario(max + 1, 10.0, 60.0));
    assert!(over.contains("world.Airships.formations: more than 100000 vehicles"), "{over}");
}

#[test]
fn a_wrong_type_is_positioned() {
    let text = string9_with("network_period_samples: 5", "network_period_samples: 2.5");
    let line = text.lines().position(|l| l.contains("network_period_samples: 2.5")).unwrap() + 1;
    let msg = errors_of(&text);
    assert!(msg.starts_with(&format!("bad.ron:{line}:")), "expected line {line}: {msg}");
}

#[test]
fn a_threat_makes_the_leader_replan_and_the_string_stays_out_of_the_disc() {
    let text = scenario_text("string9_threat.ron");
    let scenario = Scenario::parse(&text, "string9_threat.ron").unwrap();
    let mut built = Built::new(&scenario, 1).unwrap();
    let (centre, radius) = ((60.0, 1.0), 5.0);
    let mut clearance = f64::INFINITY;
    for k in 1..=3000 {
        built.sim.run_until(SimTime::from_ns(k * 100_000_000), &mut NoRecorder).unwrap();
        for v in &built.plant().unwrap().vehicles {
            let d = libm::hypot(v.state[0] - centre.0, v.state[1] - centre.1) - radius;
            clearance = clearance.min(d);
        }
    }
    let s = built.summary();
    assert_eq!(s.replans.len(), 1, "{:?}", s.replans);
    let r = &s.replans[0];
    assert!(r.ok && r.detoured && r.vehicle == 1 && r.time_s == 40.0, "{r:?}");
    assert!(clearance >= 0.0, "a vehicle entered the threat disc: clearance {clearance} m");
    assert!(s.vehicles.iter().all(|v| v.status == "healthy"));
}

#[test]
fn threats_need_ph_leaders_and_must_appear_inside_the_run() {
    let text = scenario_text("string9_threat.ron").replace("appears_s: 40.0", "appears_s: 400.0");
    assert!(
        errors_of(&text).contains("bad.ron: world.Airships.threats[0].appears_s: 400 s is after the end")
    );
    let text = scenario_text("string9_threat.ron").replace("radius_m: 5.0", "radius_m: 0.0");
    assert!(errors_of(&text).contains("world.Airships.threats[0].radius_m: must be a finite number > 0"));
}

/// string9 with faults inserted, run to `until_s`, stepping every 0.1 s and calling `each`.
fn string9_with_faults(
    faults: &str,
    until_s: f64,
    mut each: impl FnMut(f64, &models::plant::PlantCore),
) -> RunSummary {
    let text = string9_with(
        "        metrics_from_s: 60.0,\n",
        &format!("        metrics_from_s: 60.0,\n        faults: [{faults}],\n"),
    );
    let scenario = Scenario::parse(&text, "faults.ron").unwrap();
    let mut built = Built::new(&scenario, 1).unwrap();
    let steps = (until_s * 10.0).round() as u64;
    for k in 1..=steps {
        built.sim.run_until(SimTime::from_ns(k * 100_000_000), &mut NoRecorder).unwrap();
        each(k as f64 / 10.0, built.plant().unwrap());
    }
    built.summary()
}

#[test]
fn a_hard_over_on_motor_1_of_vehicle_2_pitches_it_beyond_30_degrees_within_5_s() {
    let mut first = None;
    let s = string9_with_faults(
        "(vehicle: 2, motor: 1, kind: HardOver(force_n: 3.5), onset_s: 120.0)",
        130.0,
        |t, p| {
            if first.is_none() && p.vehicles[1].state[PITCH].abs() > 30f64.to_radians() {
                first = Some(t);
            }
        },
    );
    let t = first.expect("vehicle 2 never pitched beyond 30°");
    assert!(t > 120.0 && t <= 125.0, "pitch beyond 30° at {t} s, onset 120 s");
    assert_eq!(s.faults.len(), 1);
    assert_eq!((s.faults[0].vehicle, s.faults[0].motor, s.faults[0].kind), (2, Some(1), "hard_over"));
    // Nothing detects it here: it surges into its leader within about 2 s and both are lost
    // (docs/model.md, "Collisions").
    assert_eq!(s.vehicles[1].status, "lost");
    assert_eq!(s.collisions.len(), 1, "{:?}", s.collisions);
    assert_eq!((s.collisions[0].vehicles, s.collisions[0].faulty.clone()), ([1, 2], vec![2]));
    assert!(s.collisions[0].time_s > 120.0 && s.collisions[0].time_s < 125.0);
}

#[test]
fn a_float_on_motor_3_of_vehicle_6_deviates_slowly() {
    // Deviation of vehicle 6 from its fault-free twin (same seed, same draws until the onset).
    let mut healthy = Vec::new();
    string9_with_faults("", 150.0, |_, p| {
        healthy.push([p.vehicles[5].state[0], p.vehicles[5].state[1], p.vehicles[5].state[2]])
    });
    let mut deviation = Vec::new();
    string9_with_faults("(vehicle: 6, motor: 3, kind: Float, onset_s: 120.0)", 150.0, |t, p| {
        let h = healthy[deviation.len()];
        let s = &p.vehicles[5].state;
        let d = [s[0] - h[0], s[1] - h[1], s[2] - h[2]];
        deviation.push((t, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()));
    });
    let at = |t: f64| deviation.iter().find(|(u, _)| (*u - t).abs() < 1e-9).unwrap().1;
    assert!(at(119.9) < 1e-12, "diverged before the onset: {}", at(119.9));
    // Nonabrupt: well under a metre after one second, growing to metres within half a minute.
    assert!(at(121.0) < 0.5, "deviation 1 s after onset {} m", at(121.0));
    assert!(at(150.0) > 1.0, "deviation 30 s after onset only {} m", at(150.0));
}

#[test]
fn a_sudden_total_loss_of_buoyancy_loses_the_vehicle_within_15_s() {
    let s = string9_with_faults(
        "(vehicle: 4, kind: BuoyancyLossSudden(fraction: 1.0), onset_s: 120.0)",
        140.0,
        |_, _| {},
    );
    let v = &s.vehicles[3];
    assert_eq!(v.status, "lost");
    let at = v.lost_at_s.unwrap();
    assert!(at > 120.0 && at <= 135.0, "lost at {at} s");
    assert!(v.final_altitude_m.abs() < 1e-9, "a lost vehicle stays on the ground");
}

#[test]
fn bad_faults_are_field_path_errors() {
    let with = |fault: &str| {
        errors_of(&string9_with(
            "        metrics_from_s: 60.0,\n",
            &format!("        metrics_from_s: 60.0,\n        faults: [{fault}],\n"),
        ))
    };
    for (fault, expected) in [
        (
            "(vehicle: 42, motor: 1, kind: Float, onset_s: 10.0)",
            "world.Airships.faults[0].vehicle: no vehicle 42 in the scenario",
        ),
        (
            "(vehicle: 2, motor: 5, kind: Float, onset_s: 10.0)",
            "world.Airships.faults[0].motor: motor 5 does not exist",
        ),
        (
            "(vehicle: 2, kind: Float, onset_s: 10.0)",
            "world.Airships.faults[0].motor: a float fault needs a motor",
        ),
        (
            "(vehicle: 2, motor: 1, kind: Float, onset_s: -1.0)",
            "world.Airships.faults[0].onset_s: time must not be negative",
        ),
        (
            "(vehicle: 2, motor: 1, kind: Float, onset_s: 301.0)",
            "world.Airships.faults[0].onset_s: 301 s is after the end",
        ),
        (
            "(vehicle: 2, motor: 1, kind: HardOver(force_n: 9.0), onset_s: 10.0)",
            "world.Airships.faults[0].kind.force_n: must be in [0, 3.5] N",
        ),
        (
            "(vehicle: 2, motor: 1, kind: LossOfEffectiveness(factor: 1.5), onset_s: 10.0)",
            "world.Airships.faults[0].kind.factor",
        ),
        (
            "(vehicle: 2, kind: BuoyancyLossSudden(fraction: NaN), onset_s: 10.0)",
            "world.Airships.faults[0].kind.fraction: must be in [0, 1]",
        ),
    ] {
        let msg = with(fault);
        assert!(msg.contains(expected), "{fault}: expected {expected:?} in\n{msg}");
    }
}

#[test]
fn faults_demo_shows_every_fault_kind_on_a_lossy_network() {
    let (built, s) = run(&scenario_text("faults_demo.ron"), 1, None);
    let kinds: Vec<&str> = s.faults.iter().map(|f| f.kind).collect();
    assert_eq!(
        kinds,
        [
            "hard_over",
            "lock_in_place",
            "hard_over_ramp",
            "hard_over_first_order",
            "float",
            "loss_of_effectiveness",
            "buoyancy_loss_gradual",
            "buoyancy_loss_sudden"
        ]
    );
    let v9 = &s.vehicles[8];
    assert_eq!(v9.status, "lost");
    assert!(v9.lost_at_s.unwrap() > 170.0 && v9.lost_at_s.unwrap() < 185.0, "{:?}", v9.lost_at_s);
    let n = s.network.unwrap();
    assert_eq!(n.sent, n.delivered + n.lost);
    assert!(n.lost_outage > 0, "the outage dropped nothing");
    // 20 % Bernoulli loss on the packets sent outside the outage: 99.9 % binomial interval.
    let tried = (n.sent - n.lost_outage) as f64;
    let random = (n.lost - n.lost_outage) as f64;
    assert!((random - 0.2 * tried).abs() <= 3.29 * (tried * 0.2 * 0.8).sqrt(), "{random} of {tried} lost");
    assert!(built.network().is_some());
}

#[test]
fn a_lost_vehicle_stops_sending_and_disappears_from_its_followers_sensors() {
    let text = string9_with(
        "        metrics_from_s: 60.0,\n",
        "        metrics_from_s: 60.0,\n        faults: [(vehicle: 4, kind: BuoyancyLossSudden(), onset_s: 120.0)],\n",
    );
    let (built, s) = run(&text, 1, None);
    let lost_at = s.vehicles[3].lost_at_s.expect("vehicle 4 lost");
    let net = built.network().unwrap();
    // Vehicle 4 (index 3) sends to 5 and 6 every T_n = 0.5 s from t = 0 while it flies.
    let sent = net.links.get(&(3, 4)).unwrap().counters.sent;
    let bound = (lost_at / 0.5).floor() as u64 + 1;
    assert!(sent <= bound, "vehicle 4 sent {sent} packets, at most {bound} before its loss at {lost_at} s");
    assert!(sent + 100 < net.links.get(&(2, 3)).unwrap().counters.sent, "it went on sending");
    assert!(built.onboard(4).unwrap().received.contains_key(&3), "packets from 4 did arrive before the loss");
    // Its follower's proximity sensor no longer sees it: sample a copy of the final plant.
    let mut plant = built.plant().unwrap().clone();
    let samples = plant.sample(300.0);
    let m5 = samples.iter().find(|m| m.vehicle == 4).expect("vehicle 5 is measured");
    assert!(m5.neighbours.iter().all(|n| n.vehicle != 3), "vehicle 5 still senses the lost vehicle 4");
    assert!(samples.iter().all(|m| m.vehicle != 3), "the lost vehicle is still measured");
}

#[test]
fn bad_network_inputs_are_field_path_errors() {
    let with = |net: &str| {
        errors_of(&string9_with(
            "        metrics_from_s: 60.0,\n",
            &format!("        metrics_from_s: 60.0,\n        network: {net},\n"),
        ))
    };
    for (net, expected) in [
        ("(loss: Bernoulli(prob: 1.5))", "world.Airships.network.loss.prob: must be in [0, 1], got 1.5"),
        ("(loss: Bernoulli(prob: NaN))", "world.Airships.network.loss.prob: must be in [0, 1], got NaN"),
        (
            "(loss: GilbertElliott(p_good_bad: -0.1, p_bad_good: 0.5))",
            "world.Airships.network.loss.p_good_bad: must be in [0, 1]",
        ),
        (
            "(outages: [(start_s: 20.0, end_s: 10.0)])",
            "world.Airships.network.outages[0].end_s: the outage ends (10 s) before it starts (20 s)",
        ),
        (
            "(outages: [(start_s: 1.0, end_s: 2.0, links: [(1, 77)])])",
            "world.Airships.network.outages[0].links[0].1: no vehicle 77",
        ),
        ("(delay_ms: -5.0)", "world.Airships.network.delay_ms: must be a finite number ≥ 0, got -5"),
    ] {
        let msg = with(net);
        assert!(msg.contains(expected), "{net}: expected {expected:?} in\n{msg}");
    }
}
