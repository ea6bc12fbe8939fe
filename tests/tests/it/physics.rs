//! Physical honesty: envelope collisions, model mismatch, and the reconfiguration bugs that put
//! two vehicles on one point (docs/model.md, "Collisions", "Model mismatch").

use engine::{NoRecorder, SimDuration, SimTime};
use models::airship::dynamics::{VX, X, Z};
use models::detect::view::{FormationView, Reattach};
use models::formation::FollowEdge;
use models::{Built, RunSummary, Scenario};

fn run(text: &str, seed: u64) -> (Built, RunSummary) {
    let scenario = Scenario::parse(text, "test.ron").unwrap();
    let mut built = Built::new(&scenario, seed).unwrap();
    let end = built.end();
    built.sim.run_until(end, &mut NoRecorder).unwrap();
    let summary = built.summary();
    (built, summary)
}

/// Two formations of one vehicle each, at the same altitude, whose leaders fly straight at each
/// other along y = 0 at 0.8 m/s from t = 5 s, 40 m apart; `plant` is the plant section.
fn head_on(plant: &str) -> String {
    format!(
        r#"(
    name: "head_on",
    duration_s: 60.0,
    world: Airships(
        time: (),
        plant: ({plant}),
        formations: [
            (id: 1, altitude_m: 5.0, leader: 1, members: [1], edges: [],
             reference: Polyline(speed_mps: 0.8, start_s: 5.0, waypoints: [(0.0, 0.0), (40.0, 0.0)])),
            (id: 2, altitude_m: 5.0, leader: 2, members: [2], edges: [],
             reference: Polyline(speed_mps: 0.8, start_s: 5.0, waypoints: [(40.0, 0.0), (0.0, 0.0)])),
        ],
    ),
)"#
    )
}

/// In the plant alone, two airships at 5 m with opposite velocities ±0.5 m/s, 3 m apart, motors
/// at hover thrust: x(t) = x₀ ± v₀ τ (1 − e^{−t/τ}), τ = M/C_x = 4 s, so their centres are
/// closer than 2r = 2 √(2 J_θ/M) from t* = −τ ln(1 − (3 − 2r)/(2 v₀ τ)) = 1.885 s on. The
/// contact is reported at the first step at or after t*, both vehicles are lost then, and not
/// a step before.
#[test]
fn two_vehicles_on_a_collision_course_collide_at_the_exact_step_and_are_both_lost() {
    let s = Scenario::parse(&head_on("dispersion_pct: 0.0"), "t.ron").unwrap();
    let models::World::Airships(w) = &s.world else { panic!() };
    let (mut plant, _) = models::assemble::airship_cores(w, 1);
    let p = plant.params;
    let (tau, v0, r) = (p.mass_kg / p.drag_ns_per_m[0], 0.5, plant.collision.envelope_radius_m);
    assert!((r - 0.56f64.sqrt()).abs() < 1e-15, "default radius {r}");
    for (i, (x, v)) in [(-1.5, v0), (1.5, -v0)].into_iter().enumerate() {
        let veh = &mut plant.vehicles[i];
        veh.state[X] = x;
        veh.state[models::airship::dynamics::Y] = 0.0;
        veh.state[Z] = -5.0;
        veh.state[VX] = v;
        veh.airborne = true;
        plant.command(i as u32, [p.hover_thrust_n() / 4.0; 4]);
    }
    let t_star = -tau * libm::log(1.0 - (3.0 - 2.0 * r) / (2.0 * v0 * tau));
    assert!((t_star - 1.885).abs() < 1e-3, "t* = {t_star}");
    let h = 0.01;
    let expected_step = libm::ceil(t_star / h) as u64;
    assert!(expected_step as f64 - t_star / h > 1e-3, "t* too close to a step for an exact test");
    let mut contact_step = None;
    for k in 1..=300u64 {
        let now_s = k as f64 * h;
        plant.step(h, now_s).unwrap();
        let c = plant.contacts();
        if !c.is_empty() {
            assert_eq!(c.len(), 1);
            assert_eq!(c[0].vehicles, [0, 1]);
            assert!((c[0].relative_speed_mps - 2.0 * v0 * libm::exp(-now_s / tau)).abs() < 1e-9);
            plant.collide(&c[0], now_s);
            contact_step = Some(k);
            break;
        }
    }
    assert_eq!(contact_step, Some(expected_step), "t* = {t_star} s");
    let at_s = expected_step as f64 * h;
    for v in &plant.vehicles {
        assert_eq!(v.status, models::plant::Status::Lost { at_s }, "vehicle {}", v.id);
    }
    assert_eq!(plant.collisions.len(), 1);
    assert_eq!(plant.collisions[0].time_s, at_s);
}

/// Through the whole simulation: the head-on pair collides once, both are lost at that time,
/// and the summary lists the collision with the paper's ids; with `Damage` both fly on, faulty.
#[test]
fn a_head_on_pair_collides_in_the_summary_and_damage_leaves_them_flying_faulty() {
    let (_, s) = run(&head_on(""), 3);
    assert_eq!(s.collisions.len(), 1, "{:?}", s.collisions);
    let c = &s.collisions[0];
    assert_eq!(c.vehicles, [1, 2]);
    assert!(c.faulty.is_empty());
    // They meet near x = 20 m: 20 m each at 0.8 m/s after t = 5 s, less the envelopes, plus lag.
    assert!((25.0..35.0).contains(&c.time_s), "collision at {} s", c.time_s);
    for v in &s.vehicles {
        assert_eq!((v.status, v.lost_at_s), ("lost", Some(c.time_s)), "vehicle {}", v.id);
    }
    let (_, d) = run(&head_on("on_collision: Damage(buoyancy_loss: 0.3)"), 3);
    assert!(!d.collisions.is_empty());
    assert_eq!(d.collisions[0].time_s, c.time_s, "the same physics up to the contact");
    for v in &d.vehicles {
        assert_eq!(v.status, "faulty", "vehicle {}", v.id);
    }
    assert!(
        d.faults.iter().all(|f| f.kind == "buoyancy_loss_sudden" && f.magnitude == Some(0.3)),
        "{:?}",
        d.faults
    );
}

/// Each vehicle's plant is drawn from its own stream: the same whatever else the scenario draws
/// (here a fault whose onset is drawn), within ±3 %, and exactly nominal at 0 %.
#[test]
fn each_vehicle_draws_its_own_plant_and_nothing_else_shifts_it() {
    let base =
        std::fs::read_to_string(format!("{}/../scenarios/string9.ron", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let plants = |text: &str| {
        let s = Scenario::parse(text, "t.ron").unwrap();
        let b = Built::new(&s, 5).unwrap();
        b.summary().vehicles.iter().map(|v| v.plant.clone()).collect::<Vec<_>>()
    };
    let with_fault = base.replace(
        "metrics_from_s: 60.0,",
        "metrics_from_s: 60.0, faults: [(vehicle: 3, motor: 1, kind: Float, onset_s: Uniform(100.0, 200.0))],",
    );
    assert_ne!(with_fault, base);
    let a = plants(&base);
    assert_eq!(a, plants(&with_fault));
    let nominal = models::airship::params::PlantParams::default();
    for p in &a {
        assert!((p.mass_kg / nominal.mass_kg - 1.0).abs() <= 0.03 && p.mass_kg != nominal.mass_kg);
        // The net weight is dispersed, not the buoyancy on its own (docs/model.md).
        let net = |m: f64, b: f64| m * nominal.gravity_mps2 - b;
        let w = net(p.mass_kg, p.buoyancy_n) / net(nominal.mass_kg, nominal.buoyancy_n);
        assert!((w - 1.0).abs() <= 0.03 + 1e-12 && w != 1.0, "net weight factor {w}");
        assert!(p.motor_gain.iter().all(|g| (g - 1.0).abs() <= 0.03));
    }
    assert_ne!(a[0], a[1]);
    let exact =
        plants(&base.replace("metrics_from_s: 60.0,", "metrics_from_s: 60.0, plant: (dispersion_pct: 0.0),"));
    for p in &exact {
        assert_eq!((p.mass_kg, p.buoyancy_n, p.motor_gain), (nominal.mass_kg, nominal.buoyancy_n, [1.0; 4]));
    }
}

/// String 0 ← 1 ← 2 ← 3 (index i follows i − 1 at 3 m). 1 is expelled, then the leader 0:
/// 2 must lead, never the already-expelled 1 (which still has its edge to 0 in the view).
#[test]
fn exclude_never_promotes_an_already_excluded_vehicle() {
    let edge = |vehicle: u32| Some(FollowEdge { vehicle, range_m: 3.0, los_rad: 0.0 });
    let mut view = FormationView {
        leader_of: vec![None, edge(0), edge(1), edge(2)],
        excluded: vec![false; 4],
        formation: vec![1; 4],
    };
    let first = view.exclude(1);
    assert_eq!(first.len(), 1);
    assert!(
        matches!(first[0], (2, Reattach::Follow(e)) if e.vehicle == 0 && (e.range_m - 6.0).abs() < 1e-12)
    );
    let second = view.exclude(0);
    assert!(matches!(second[0], (2, Reattach::Lead)), "{second:?}");
    assert!(second.iter().all(|(v, _)| *v != 1), "{second:?}");
    assert_eq!(view.leader_of[1].map(|e| e.vehicle), Some(0), "the expelled vehicle is left alone");
}

/// A string of four, detection on; the leader and then its promoted successor lose all their
/// buoyancy and crash. Vehicle 3 leads after the second promotion: it must fly its own slot, 6 m
/// behind the reference's point (delay 6 m / 0.8 m/s = 7.5 s), not the first edge's 3 m (the
/// slot of the crashed 2). Each re-attachment comes one alarm latency (T_n + 1 tick = 0.501 s)
/// after the detection that caused it.
#[test]
fn after_two_promotions_the_new_leader_flies_its_own_slot_and_alarms_take_one_network_period() {
    let text = r#"(
    name: "two_promotions",
    duration_s: 240.0,
    world: Airships(
        time: (),
        plant: (dispersion_pct: 0.0),
        formations: [(
            id: 1, altitude_m: 5.0, leader: 1, members: [1, 2, 3, 4],
            edges: [
                (follower: 2, leader: 1, range_m: 3.0, los_deg: 0.0),
                (follower: 3, leader: 2, range_m: 3.0, los_deg: 0.0),
                (follower: 4, leader: 3, range_m: 3.0, los_deg: 0.0),
            ],
            reference: Polyline(speed_mps: 0.8, start_s: 10.0, waypoints: [(0.0, 0.0), (400.0, 0.0)]),
        )],
        faults: [
            (vehicle: 1, kind: BuoyancyLossSudden(fraction: 1.0), onset_s: 60.0),
            (vehicle: 2, kind: BuoyancyLossSudden(fraction: 1.0), onset_s: 120.0),
        ],
        detection: (),
    ),
)"#;
    let (built, s) = run(text, 2);
    let leads: Vec<_> = s.reconfigurations.iter().filter(|r| r.to.is_none()).map(|r| r.vehicle).collect();
    assert_eq!(leads, [2, 3], "{:?}", s.reconfigurations);
    let latency = models::network::alarm_latency(SimDuration::from_ns(100_000_000), 5, 0.0, 1_000_000);
    assert_eq!(latency.as_ns(), 501_000_000);
    for r in &s.reconfigurations {
        let d =
            s.detections.iter().find(|d| Some(d.suspect) == r.from).expect("a detection of the lost vehicle");
        assert!((r.time_s - d.time_s - 0.501).abs() < 1e-9, "{r:?} after {d:?}");
    }
    // Vehicle 3 (index 2) at the end against the reference x*(t) = 0.8 (t − 10) along +x: it
    // flies x*(t − 7.5 s): 6 m behind it (the leader law with the plan's trim and the velocity
    // feed-forward holds its reference; without them it trailed it by about 2.5 m more).
    let now_s = built.sim.now().as_secs_f64();
    assert_eq!(SimTime::from_secs_f64(now_s).unwrap(), built.end());
    let x3 = built.plant().unwrap().vehicles[2].state[X];
    let behind_m = 0.8 * (now_s - 10.0) - x3;
    assert!((5.7..6.5).contains(&behind_m), "vehicle 3 is {behind_m:.2} m behind the reference (6 m)");
}
