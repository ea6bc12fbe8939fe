//! Trust in alarms (issue 16, docs/detection.md "Whom to believe"): a faulty vehicle, or a
//! silent one, cannot make the formation expel a healthy vehicle; a tail is watched by the
//! vehicle it follows; a planned turn is not a change.
//!
//! Each test runs the shipped scenarios with one change, on a few evaluation seeds; the rates
//! over 20–100 seeds are in docs/detection-benchmark.md.

use crate::detection::{run, scenario_text, under_eq2_alone};

/// `text` with its `faults: [...]` list replaced.
fn with_faults(text: &str, faults: &str) -> String {
    let from = text.find("        faults: [").expect("a faults list");
    let to = from + text[from..].find("\n        ],").expect("its end") + "\n        ],".len();
    format!("{}        faults: [{faults}],{}", &text[..from], &text[to..])
}

#[test]
fn a_floating_tail_is_named_by_the_vehicle_it_follows_and_by_nobody_else() {
    // Nobody follows vehicle 9, so neither DAFD nor DNFD watches it: vehicle 8's proximity
    // sensor sees it leave its slot while 8 keeps its own (before issue 16, 9 was never
    // detected and expelled all eight healthy vehicles, one after another).
    let text = with_faults(
        &scenario_text("bench/tail.ron").replace("duration_s: 1150.0", "duration_s: 400.0"),
        "(vehicle: 9, motor: 4, kind: Float, onset_s: 240.0)",
    );
    for seed in 1..=3 {
        let s = run(&text, seed);
        // PROXIMITY, or DAFD on the tail since its threshold fell with the followers' velocity
        // damping (issue 16, tenth pass: DAFD on 8 names 9 on seed 1).
        let names: Vec<(u32, u32)> = s.detections.iter().map(|d| (d.monitor, d.suspect)).collect();
        assert_eq!(names, [(8, 9)], "seed {seed}: {:?}", s.detections);
        let delay = s.detections[0].time_s - 240.0;
        assert!(delay > 0.0 && delay < 30.0, "seed {seed}: {delay} s");
    }
}

#[test]
fn a_hard_over_too_small_for_dafd_does_not_let_the_faulty_vehicle_expel_its_leader() {
    // 1.5 N on vehicle 2 is below DAFD's reach. Before issue 16, 2 flagged its healthy leader 1
    // by DNFD in 20 of 20 runs (its own heading changed, and 1's report said it was out of
    // its slot while it lagged its reference). Now 2's own leaving of its slot, measured by 3
    // against 1, is what is seen.
    let text = with_faults(
        &scenario_text("case_b.ron").replace("duration_s: 1150.0", "duration_s: 420.0"),
        "(vehicle: 2, motor: 1, kind: HardOver(force_n: 1.5), onset_s: 240.0)",
    );
    for seed in 1..=3 {
        let s = run(&text, seed);
        assert!(s.detections.iter().all(|d| d.suspect == 2), "seed {seed}: {:?}", s.detections);
        assert!(s.detections.iter().any(|d| d.monitor == 3), "seed {seed}: 3 names 2: {:?}", s.detections);
    }
}

#[test]
fn a_long_outage_is_not_evidence_against_anyone() {
    // Every link down from 100 s to 400 s, fault-free: missing packets freeze DNFD, and a
    // range alarm needs the monitor's own measurement of the suspect against a third vehicle,
    // so nobody is named (before issue 16, two seconds without packets counted as "out of slot").
    let text = scenario_text("case_b_nofault.ron")
        .replace("outages: [(start_s: 400.0, end_s: 410.0)]", "outages: [(start_s: 100.0, end_s: 400.0)]")
        .replace("duration_s: 1150.0", "duration_s: 480.0");
    for seed in 1..=3 {
        let s = run(&text, seed);
        assert!(s.detections.is_empty(), "seed {seed}: {:?}", s.detections);
    }
}

#[test]
fn on_a_loop_of_slow_turns_the_plan_relative_test_sees_far_fewer_changes() {
    // The change test on the heading minus the planned heading (dnfd.plan_relative, default)
    // against the raw heading, fault-free on the PH loop of scenarios/bench/ph_loop.ron: a
    // planned turn is not a change. Over seeds 1-20 (docs/detection-benchmark.md) 3.2 % of
    // windows changed against 12.5 %.
    let relative = scenario_text("bench/ph_loop.ron").replace("duration_s: 900.0", "duration_s: 500.0");
    let raw = relative.replace(
        "dafd: (threshold_m: 0.2261),",
        "dafd: (threshold_m: 0.2261),\n            dnfd: (plan_relative: false),",
    );
    assert_ne!(raw, relative);
    let changed = |text: &str| -> (u64, u64) {
        (1..=2).map(|seed| run(text, seed)).fold((0, 0), |acc, s| {
            s.detectors.iter().fold(acc, |(c, w), m| (c + m.windows_changed, w + m.windows))
        })
    };
    let (rc, rw) = changed(&relative);
    let (ac, aw) = changed(&raw);
    assert!(rw > 300 && aw > 300, "windows {rw} {aw}");
    let (r, a) = (rc as f64 / rw as f64, ac as f64 / aw as f64);
    assert!(r < 0.5 * a, "plan-relative {r:.4} against raw {a:.4}");
}

#[test]
fn a_reduced_safety_sweep_never_cascades_and_no_healthy_pair_collides() {
    // The CI version of docs/detection-benchmark.md's safety targets, on cells that cascaded
    // or collided before issue 16: a float on the tail, a lock-in-place on a middle vehicle,
    // a hard-over too small for DAFD, and case B's faults under a 60 s outage over the onsets.
    // Targets: in no run more than one healthy vehicle expelled, no collision between two
    // healthy vehicles (the benchmark's figures: no healthy vehicle expelled in any of these
    // cells over seeds 1-20).
    let short = |name: &str| scenario_text(name).replace("duration_s: 1150.0", "duration_s: 420.0");
    let cells = [
        with_faults(&short("bench/tail.ron"), "(vehicle: 9, motor: 4, kind: Float, onset_s: 240.0)"),
        with_faults(
            &short("bench/fault_kinds.ron"),
            "(vehicle: 5, motor: 2, kind: LockInPlace, onset_s: 240.0)",
        ),
        with_faults(
            &short("case_b.ron"),
            "(vehicle: 2, motor: 1, kind: HardOver(force_n: 1.5), onset_s: 240.0)",
        ),
        short("case_b.ron").replace(
            "outages: [(start_s: 400.0, end_s: 410.0)]",
            "outages: [(start_s: 230.0, end_s: 290.0)]",
        ),
    ];
    for (c, text) in cells.iter().enumerate() {
        for seed in 1..=6 {
            let s = run(text, seed);
            let faulty: Vec<u32> = s.faults.iter().map(|f| f.vehicle).collect();
            let mut healthy: Vec<u32> =
                s.detections.iter().map(|d| d.suspect).filter(|v| !faulty.contains(v)).collect();
            healthy.sort_unstable();
            healthy.dedup();
            assert!(
                healthy.len() <= 1,
                "cell {c} seed {seed}: healthy expelled {healthy:?}: {:?}",
                s.detections
            );
            let healthy_pairs: Vec<_> = s.collisions.iter().filter(|x| x.faulty.is_empty()).collect();
            assert!(healthy_pairs.is_empty(), "cell {c} seed {seed}: {healthy_pairs:?}");
        }
    }
}

#[test]
fn a_follower_chasing_a_surging_leader_brakes_before_the_vehicle_ahead() {
    // docs/model.md "Separation": a float on vehicle 6 makes it surge along the +x leg (at 101 s)
    // or stall and back up on the -x leg (at 945 s). Vehicle 7, which follows it, closes on 5 at
    // 0.6 m/s, or stops and 8 closes on it at 1 m/s; with a fixed 2.25 m separation and the
    // plan's trim flying them on, 5 and 7 collided (seed 17) and 7 and 8 (seed 20). The braking
    // margin, measured on vehicles the sensor sees within its range, and the trim that no longer
    // pushes towards a vehicle too close, keep them apart.
    for (onset_s, until_s, seed) in [(101.0, 130.0, 17), (945.0, 965.0, 20)] {
        let text = scenario_text("bench/float_onset.ron")
            .replace("onset_s: 242.0", &format!("onset_s: {onset_s:.1}"))
            .replace("duration_s: 1150.0", &format!("duration_s: {until_s:.1}"));
        let s = run(&text, seed);
        assert!(s.collisions.is_empty(), "float at {onset_s} s, seed {seed}: {:?}", s.collisions);
    }
}

#[test]
fn a_follower_behind_a_stopping_leader_keeps_its_braking() {
    // docs/model.md "Separation": when the part of eq. (2)'s error across the line to a vehicle
    // too close was bounded together with its part away from it, a follower's braking was cut to
    // the shortfall: at the PH loop's end vehicle 2 ran into its stopping leader 1 (seed 13 at
    // 658.8 s, and in 3 of 20 runs). Only the part across is bounded now.
    let text = scenario_text("bench/ph_loop.ron").replace("duration_s: 900.0", "duration_s: 700.0");
    let s = run(&text, 13);
    assert!(s.collisions.is_empty(), "{:?}", s.collisions);
}

#[test]
fn a_faulty_vehicle_that_drags_its_followers_away_is_named_by_the_vehicle_it_follows() {
    // docs/detection.md "Every vehicle also watches its followers": a lock-in-place of motor 2
    // on vehicle 5 yaws it and it leads 6-9 off the path. 6, dragged along, is out of its own
    // slot, so the trust rules keep it from accusing 5; before 4 watched its non-tail followers,
    // 5 was named by 6 only at 280.1 s (seed 119, then 9 named 8 and 7 named 9, healthy both)
    // and at 292.6 s (seed 106, then 7 named 6). 4 keeps its slot and names 5 first.
    let text = with_faults(
        &scenario_text("bench/fault_kinds.ron").replace("duration_s: 1150.0", "duration_s: 380.0"),
        "(vehicle: 5, motor: 2, kind: LockInPlace, onset_s: 240.0)",
    );
    for (seed, by_s) in [(119, 270.0), (106, 280.0)] {
        let s = run(&text, seed);
        let first = s.detections.first().expect("5 is named");
        assert_eq!((first.monitor, first.suspect), (4, 5), "seed {seed}: {:?}", s.detections);
        assert!(first.time_s < by_s, "seed {seed}: {:?}", s.detections);
        assert!(s.detections.iter().all(|d| d.suspect == 5), "seed {seed}: {:?}", s.detections);
    }
}

#[test]
fn a_vehicle_squeezed_between_two_steps_aside_instead_of_into_the_one_ahead() {
    // docs/model.md "Separation", fourth pass: pushed from behind by a vehicle closing on it and
    // held back by the one ahead, a vehicle took whichever push its sensor listed last, and
    // was pushed into the other: with a lock-in-place of motor 2 on 5, 5 pushed 4 into 3
    // (seed 20, 263.5 s); with a float of motor 2 on 5, 8 was pushed into 7 (seed 10, 261.8 s).
    // The pushes are now summed and the part that cancels goes sideways.
    let short = scenario_text("bench/fault_kinds.ron").replace("duration_s: 1150.0", "duration_s: 290.0");
    for (kind, seed) in [("LockInPlace", 20), ("Float", 10)] {
        let text = with_faults(&short, &format!("(vehicle: 5, motor: 2, kind: {kind}, onset_s: 240.0)"));
        let s = run(&text, seed);
        let healthy_pairs: Vec<_> = s.collisions.iter().filter(|x| x.faulty.is_empty()).collect();
        assert!(healthy_pairs.is_empty(), "{kind} seed {seed}: {healthy_pairs:?}");
    }
}

#[test]
fn a_follower_re_attached_from_beside_its_new_leader_goes_round_it() {
    // docs/model.md "Re-attachment at a bounded speed": after the locked 5 was expelled, 6 was
    // beside and ahead of 4, its new leader; its slot ramped straight through 4 and 6 flew into
    // it at 321.3 s (lock-in-place of motor 4 on 5, seed 120, a fresh seed of the fourth pass's
    // hold-out). The ramp now goes round the leader.
    let kinds = scenario_text("bench/fault_kinds.ron").replace("duration_s: 1150.0", "duration_s: 340.0");
    let text = with_faults(&kinds, "(vehicle: 5, motor: 4, kind: LockInPlace, onset_s: 240.0)");
    let s = run(&text, 120);
    let healthy_pairs: Vec<_> = s.collisions.iter().filter(|x| x.faulty.is_empty()).collect();
    assert!(healthy_pairs.is_empty(), "lock-in-place of motor 4 on 5, seed 120: {healthy_pairs:?}");
}

#[test]
fn a_floating_vehicle_passing_over_its_followers_does_not_kick_them_into_each_other() {
    // docs/model.md "Separation", sixth pass: the float on motor 3 of 6 on the −x leg (382 s)
    // sends 6 back through the stalled string 1.45 m above its followers; its full-length push
    // on 8 turned round as it passed over, and the derivative of that turn flew 8 into 7 at
    // 390.8 s (seed 3). The push now fades as the other vehicle is more above than beside.
    let text = scenario_text("bench/float_onset.ron")
        .replace("duration_s: 1150.0", "duration_s: 400.0")
        .replace("kind: Float, onset_s: 242.0", "kind: Float, onset_s: 382.0");
    let s = run(&text, 3);
    assert!(s.collisions.is_empty(), "float at 382 s, seed 3: {:?}", s.collisions);
    assert!(s.detections.iter().any(|d| d.suspect == 6), "6 is still named: {:?}", s.detections);
}

#[test]
fn a_vehicle_closing_fast_keeps_clear_before_its_tilt_has_turned() {
    // docs/model.md "Separation", seventh pass: a lock-in-place of motor 2 on vehicle 8 drags
    // 9 beside the string; after 8 is named, 9 re-attaches 12 m ahead of its new slot and, at
    // the corner, 5 and 9 closed at 0.5 m/s with their tilts at the limit towards each other
    // and touched at 316.86 s (seed 306): the keep distance now grows by the response time of
    // the attitude loop times each one's share of the closing speed.
    let text = scenario_text("bench/fault_kinds.ron")
        .replace("duration_s: 1150.0", "duration_s: 340.0")
        .replace("(vehicle: 5, motor: 1, kind: LockInPlace", "(vehicle: 8, motor: 2, kind: LockInPlace");
    let s = run(&text, 306);
    let healthy_pairs: Vec<_> = s.collisions.iter().filter(|x| x.faulty.is_empty()).collect();
    assert!(healthy_pairs.is_empty(), "lock-in-place of motor 2 on 8, seed 306: {healthy_pairs:?}");
    assert!(s.detections.iter().any(|d| d.suspect == 8), "8 is still named: {:?}", s.detections);
}

#[test]
fn a_vehicle_met_diagonally_gives_way_at_the_limit_when_asked_to() {
    // docs/model.md "Separation", eighth pass: with the tilt clamped axis by axis, a push away
    // that is diagonal loses most of its braking to the slot's pull across the line. Found on
    // seed 313 of a lock-in-place of motor 2 on 2 (4 and 5 touched at 313.56 s); since the
    // watcher must keep its own slot (docs/detection.md, ninth pass) 1 no longer names 2 there
    // while 2 presses it, and the default no longer collides on that seed. The run kept for the
    // option is fresh seed 419 of a lock-in-place of motor 2 on 8: by default 9 re-attaches to 7
    // and meets 4 at the corner (316.83 s); with `control.separation_gives_way` the clamp gives
    // the push away its room first and no healthy pair touches. The whole run changes with it
    // (9 names 8 by DNFD at 288.9 s instead of 7 at 313.6 s), so this shows the option's effect
    // on one run; the mechanism is the unit test of `clamp_giving_way`, and the rates are in
    // docs/detection-benchmark.md, "Eighth pass" (not the default). Found under eq. (2) alone;
    // with the followers' velocity damping (the tenth pass) the default no longer collides on
    // seed 419, so both runs are flown as then (`under_eq2_alone`).
    let text = scenario_text("bench/fault_kinds.ron")
        .replace("duration_s: 1150.0", "duration_s: 330.0")
        .replace("(vehicle: 5, motor: 1, kind: LockInPlace", "(vehicle: 8, motor: 2, kind: LockInPlace");
    let healthy_pairs = |s: &models::RunSummary| s.collisions.iter().filter(|x| x.faulty.is_empty()).count();
    let boxed = run(&under_eq2_alone(&text), 419);
    assert!(healthy_pairs(&boxed) > 0, "the default clamp: {:?}", boxed.collisions);
    let gives_way = run(
        &under_eq2_alone(&text.replacen(
            "        faults: [",
            "        control: (separation_gives_way: true),\n        faults: [",
            1,
        )),
        419,
    );
    assert_eq!(healthy_pairs(&gives_way), 0, "giving way, seed 419: {:?}", gives_way.collisions);
    assert!(gives_way.detections.iter().any(|d| d.suspect == 8), "8 is named: {:?}", gives_way.detections);
}

#[test]
fn expelled_vehicles_keep_clear_of_each_other_in_the_layer_below() {
    // docs/model.md "Separation", eighth pass: every vehicle ignored the vehicles it knew to be
    // expelled (they left its layer), the expelled ones too, so two expelled vehicles in the
    // layer below did not see each other. At 1.2 m/s (`speed.ron`, outside the envelope `check`
    // warns about) with the float on 6 at 74 s, the healthy 9 and 7 were named at 175.7 and
    // 238.8 s (seed 8) and, ignoring each other, touched in the layer below at 384.52 s. Since
    // issue 16's ninth pass (a watcher must have kept its own slot for 2 M/C_x) seed 8 no longer
    // expels 9, so the pinned collision cannot happen there; the test now runs seed 12, where 9
    // and 8 are both expelled (at 295.0 and 370.0 s) and share the layer below. It asserts the
    // property (no contact) but is no longer a pinned regression: seed 12 does not collide
    // without the fix either. Flown under eq. (2) alone, as then: with the followers' velocity
    // damping (the tenth pass) seed 12 expels neither.
    let text = under_eq2_alone(&scenario_text("bench/speed.ron"))
        .replace("duration_s: 800.0", "duration_s: 390.0")
        .replace("kind: Float, onset_s: 168.0", "kind: Float, onset_s: 74.0");
    let s = run(&text, 12);
    let named: Vec<u32> = s.detections.iter().map(|d| d.suspect).collect();
    assert!(named.contains(&8) && named.contains(&9), "8 and 9 expelled: {:?}", s.detections);
    assert!(s.collisions.is_empty(), "seed 12, float at 74 s, 1.2 m/s: {:?}", s.collisions);
}

#[test]
fn with_k_asked_to_persist_a_one_decision_flicker_of_k_does_not_veto_dnfd() {
    // docs/detection.md, "k's change must persist": on case B's calibration seed 1017 vehicle
    // 5's (k's) test said "changed" for one decision at 230.6 s, and under the paper's rule (the
    // default) that vetoes F for t_dc = 25 s, so the float on 6 waits for PROXIMITY. With k's
    // change asked to persist for 3 decisions, DNFD on 7 names 6 first. Under eq. (2) alone, as
    // then: the followers' velocity damping (the tenth pass) changes the run.
    let text =
        under_eq2_alone(&scenario_text("case_b.ron").replace("duration_s: 1150.0", "duration_s: 300.0"));
    let first_on_6 = |s: &models::RunSummary| {
        s.detections.iter().find(|d| d.suspect == 6).map(|d| (d.detector, d.monitor, d.time_s))
    };
    let paper = run(&text, 1017);
    assert_eq!(first_on_6(&paper).map(|d| d.0), Some("PROXIMITY"), "{:?}", paper.detections);
    let persist = text.replace(
        "dnfd: (k_window_p_f: None, k_explains_ratio: 0.0)",
        "dnfd: (k_window_p_f: None, k_explains_ratio: 0.0, k_confirm: 3)",
    );
    let now = run(&persist, 1017);
    let (detector, monitor, t) = first_on_6(&now).expect("6 is named");
    assert_eq!((detector, monitor), ("DNFD", 7), "{:?}", now.detections);
    assert!(t - 240.0 < 10.0, "within 10 s of the float: {t}");
    assert!(now.detections.iter().all(|d| d.suspect == 2 || d.suspect == 6), "{:?}", now.detections);
}

#[test]
fn a_formation_stopping_at_its_target_and_moving_off_is_no_change_of_heading() {
    // docs/detection.md, "The decision function": in case A formation 3 reaches its target at
    // 195.4 s and stops; the course of a vehicle at rest is noise, and with those samples in
    // its windows 9's own test said "changed" as it moved off again, and DNFD on 9 named its
    // healthy leader 8 at 202.9 s (seed 1034, with k's decisions read at 2·10⁻⁴, where a weak
    // "changed" of k no longer vetoes). Below DNFD's speed no heading sample is taken, the own
    // nor k's.
    let text = scenario_text("case_a.ron").replace(
        "dafd: (threshold_m: 0.2247),",
        "dafd: (threshold_m: 0.2247),\n            dnfd: (k_window_p_f: Some(0.0002)),",
    );
    assert!(text.contains("k_window_p_f"), "case A's DAFD line");
    let s = run(&text, 1034);
    let faulty: Vec<u32> = s.faults.iter().map(|f| f.vehicle).collect();
    let healthy_named: Vec<_> = s.detections.iter().filter(|d| !faulty.contains(&d.suspect)).collect();
    assert!(healthy_named.is_empty(), "seed 1034: {healthy_named:?}");
}

#[test]
fn a_tail_re_attached_from_afar_is_not_named_while_it_closes_its_gap() {
    // A float on motor 3 of vehicle 8 on the −x leg (382 s): 8 sinks and flies back under 9,
    // which follows it away; 7 names 8, and 9 re-attaches to 7 16 m behind it, still braking.
    // 7's watch on its new tail named 9 1.5 s later (seed 305) before the re-attached follower
    // was judged by whether it closes its gap. Found under eq. (2) alone; with the followers'
    // velocity damping (the tenth pass) 9 names 8 itself on this seed, so the run is flown as it
    // was then.
    let text = under_eq2_alone(&scenario_text("bench/float_onset.ron"))
        .replace("duration_s: 1150.0", "duration_s: 440.0")
        .replace(
            "(vehicle: 6, motor: 3, kind: Float, onset_s: 242.0)",
            "(vehicle: 8, motor: 3, kind: Float, onset_s: 382.0)",
        );
    let s = run(&text, 305);
    let named: Vec<(&str, u32, u32)> =
        s.detections.iter().map(|d| (d.detector, d.monitor, d.suspect)).collect();
    assert_eq!(named, [("PROXIMITY", 7, 8)], "seed 305: {:?}", s.detections);
    assert!(s.collisions.is_empty(), "{:?}", s.collisions);
}

#[test]
fn a_follower_re_attached_from_afar_has_time_to_take_up_speed_before_it_is_judged() {
    // docs/detection.md, "Losses seen by the proximity sensors", eighth pass: a lock-in-place of
    // motor 4 on vehicle 2 (held-out seed 399); 1 names 2, 4 names 5 (the string accordions
    // behind the re-attachment), and 6 re-attaches to 4 26.6 m away, still moving off at its tilt
    // limit while 4 flies at 1.5 m/s. The leaving rule asked 6 to close 1 m in its first 5 s and
    // 4 named it 4.3 s after re-attaching: two healthy vehicles expelled in one run.
    let text = scenario_text("bench/fault_kinds.ron")
        .replace("duration_s: 1150.0", "duration_s: 370.0")
        .replace("(vehicle: 5, motor: 1, kind: LockInPlace", "(vehicle: 2, motor: 4, kind: LockInPlace");
    let s = run(&text, 399);
    let named: Vec<(&str, u32, u32)> =
        s.detections.iter().map(|d| (d.detector, d.monitor, d.suspect)).collect();
    assert!(named.contains(&("PROXIMITY", 1, 2)), "2 is named: {:?}", s.detections);
    let healthy = named.iter().filter(|n| n.2 != 2).count();
    assert!(healthy <= 1, "no cascade, seed 399: {:?}", s.detections);
    assert!(!named.iter().any(|n| n.2 == 6), "6 is not named: {:?}", s.detections);
}

#[test]
fn a_watcher_that_has_left_its_own_slot_does_not_name_the_follower_it_drags() {
    // docs/detection.md, "Losses seen by the proximity sensors", ninth pass: a lock-in-place of
    // motor 2 on vehicle 5 (held-out seed 397). The locked 5 flies off at about 1 m/s, 6–9 m out
    // of its own slot; its follower 6, healthy, falls 12 m behind it, and 5 named 6 at 316.7 s
    // by rule 2's 0.5 m margin alone, 4.1 s before 5 was named itself (and then 4 named 3).
    // Definition 1 with the roles turned: a follower is accused of leaving only while the
    // vehicle it follows keeps its own slot. Found under eq. (2) alone, and flown so: with the
    // followers' velocity damping (the tenth pass) the locked 5 rams 4 on this seed.
    let text = under_eq2_alone(&scenario_text("bench/fault_kinds.ron"))
        .replace("duration_s: 1150.0", "duration_s: 340.0")
        .replace("(vehicle: 5, motor: 1, kind: LockInPlace", "(vehicle: 5, motor: 2, kind: LockInPlace");
    let s = run(&text, 397);
    let named: Vec<(&str, u32, u32)> =
        s.detections.iter().map(|d| (d.detector, d.monitor, d.suspect)).collect();
    assert!(named.iter().any(|n| n.2 == 5), "5 is named: {:?}", s.detections);
    assert!(named.iter().all(|n| n.2 == 5), "nobody else, seed 397: {:?}", s.detections);
    assert!(s.collisions.is_empty(), "{:?}", s.collisions);
}

#[test]
fn a_watcher_just_back_in_its_slot_gives_its_follower_time_to_follow() {
    // docs/detection.md, "Losses seen by the proximity sensors", ninth pass: a lock-in-place of
    // motor 2 on vehicle 3 (seed 433, tried as a new user would on a vehicle no sweep had
    // used): the locked 3 rams 2 at 271.41 s, both are lost, and 4 re-attaches to 1 9 m behind
    // it. At the next corner the rear of the string stretches: 8 is 4–5 m out of its slot, its
    // tail 9 more; at 338.1 s 8 had come back within 1.5 m of its slot and named 9, still 9.5 m
    // behind it, at once. The follower answers its watcher's motion only after the watcher's
    // own velocity time constants, so the watcher must have kept its slot for 2 M/C_x (8 s).
    let text = scenario_text("bench/fault_kinds.ron")
        .replace("duration_s: 1150.0", "duration_s: 350.0")
        .replace("(vehicle: 5, motor: 1, kind: LockInPlace", "(vehicle: 3, motor: 2, kind: LockInPlace");
    let s = run(&text, 433);
    let lost_at = |v: u32| s.vehicles.iter().find(|x| x.id == v).and_then(|x| x.lost_at_s);
    assert!(s.detections.iter().any(|d| d.suspect == 3), "3 is named: {:?}", s.detections);
    let healthy: Vec<_> = (s.detections.iter())
        .filter(|d| d.suspect != 3 && lost_at(d.suspect).is_none_or(|t| d.time_s < t))
        .collect();
    assert!(healthy.is_empty(), "seed 433: {healthy:?}");
}

#[test]
fn a_monitor_that_pressed_its_leader_cannot_accuse_it_of_the_sidestep() {
    // docs/detection.md, "Whom to believe": a lock-in-place of motor 2 on vehicle 2 (seed
    // 312) sinks 2 by 0.7 m and presses it 1.5-1.8 m behind its leader 1 for 30 s; at the
    // corner 1 keeps clear of it and leaves its plan by 3 m, and 2's DNFD named 1 at 294.9 s,
    // 33 s before 3 named 2 (since then 3 named 2 by DNFD at 296.4 s; since the separation's
    // response time, 1 names it by PROXIMITY at 304.4 s). A monitor that was inside the
    // suspect's separation distance within t_dc may have moved it, and does not accuse it.
    let kinds = scenario_text("bench/fault_kinds.ron").replace("duration_s: 1150.0", "duration_s: 340.0");
    let text = with_faults(&kinds, "(vehicle: 2, motor: 2, kind: LockInPlace, onset_s: 240.0)");
    let s = run(&text, 312);
    let named: Vec<(&str, u32, u32)> =
        s.detections.iter().map(|d| (d.detector, d.monitor, d.suspect)).collect();
    assert!(named.iter().all(|d| d.2 == 2), "seed 312: {:?}", s.detections);
    assert!(named.iter().any(|d| d.2 == 2), "2 is named: {:?}", s.detections);
}

#[test]
fn with_the_followers_damped_against_the_plan_dnfd_names_case_b_float_where_k_vetoed_it() {
    // docs/model.md "Velocity damping against the plan" (issue 16, tenth pass): under eq. (2)
    // alone the hard-over on 2 sends a lateral swing down the string that grows from link to
    // link, so 5's course (k of the monitor 7) really changes, Definition 1 blames nobody, and
    // PROXIMITY names the floating 6 later, once it has left. Seeds 3, 5 and 6 were such runs
    // (PROXIMITY on 7 at 254.1, 251.9 and 252.8 s). With the followers' velocity damping DNFD
    // on 7 names 6 first.
    let text = scenario_text("case_b.ron").replace("duration_s: 1150.0", "duration_s: 300.0");
    let first_on_6 = |s: &models::RunSummary| {
        s.detections.iter().find(|d| d.suspect == 6).map(|d| (d.detector, d.monitor))
    };
    let paper = under_eq2_alone(&text);
    for seed in [3, 5, 6] {
        let damped = run(&text, seed);
        assert_eq!(first_on_6(&damped), Some(("DNFD", 7)), "seed {seed}: {:?}", damped.detections);
        assert!(
            damped.detections.iter().all(|d| d.suspect == 2 || d.suspect == 6),
            "seed {seed}: {:?}",
            damped.detections
        );
        let undamped = run(&paper, seed);
        assert_eq!(
            first_on_6(&undamped),
            Some(("PROXIMITY", 7)),
            "seed {seed}, eq. (2) alone: {:?}",
            undamped.detections
        );
    }
}

#[test]
fn a_change_of_k_too_small_to_explain_the_monitors_does_not_veto_dnfd() {
    // docs/detection.md "The decision function" (issue 16, eleventh pass): in eq. (15)'s first
    // case a "changed" of k counts only if k's heading moved by at least a quarter of the
    // monitor's own move. On case B seeds 4, 9 and 28, 7's own test turns at 245.4–245.9 s (the
    // float on 6 drags it off), and 5's (k's) test says "changed" 0.2–1.7 s later, a swing of
    // a few degrees that the re-attachment of 3 sends down the string: under the paper's rule
    // that vetoes F, and PROXIMITY names 6 once it has left. With the followers' velocity
    // damping a swing does not grow from link to link, so one a quarter the size of 7's
    // cannot be its cause: DNFD on 7 names 6.
    let text = scenario_text("case_b.ron").replace("duration_s: 1150.0", "duration_s: 300.0");
    let paper = text.replace(
        "dafd: (threshold_m: 0.2261),",
        "dafd: (threshold_m: 0.2261), dnfd: (k_explains_ratio: 0.0),",
    );
    assert!(paper.contains("k_explains_ratio: 0.0"));
    let first_on_6 = |s: &models::RunSummary| {
        s.detections.iter().find(|d| d.suspect == 6).map(|d| (d.detector, d.monitor, d.time_s))
    };
    for seed in [4, 9, 28] {
        let before = run(&paper, seed);
        assert_eq!(
            first_on_6(&before).map(|d| (d.0, d.1)),
            Some(("PROXIMITY", 7)),
            "seed {seed}, the paper's rule: {:?}",
            before.detections
        );
        let now = run(&text, seed);
        let (detector, monitor, t) = first_on_6(&now).expect("6 is named");
        assert_eq!((detector, monitor), ("DNFD", 7), "seed {seed}: {:?}", now.detections);
        assert!(t - 240.0 < 10.0, "seed {seed}: within 10 s of the float: {t}");
        assert!(
            now.detections.iter().all(|d| d.suspect == 2 || d.suspect == 6),
            "seed {seed}: {:?}",
            now.detections
        );
    }
}

#[test]
fn a_fault_that_leaves_the_formation_inside_a_reconfigurations_hold_is_named_before_it_ends() {
    // docs/detection.md "Known limits" (issue 16, eleventh pass): case B with the float moved to
    // 4, two links behind the hard-over on 2 (a new user's scenario, seed 481). DAFD expels 2 at
    // 241.7 s and the reconfiguration holds 3 and 5, 4's two watchers, until 272 s; the floating
    // 4 dragged 5–9 36 m away meanwhile, was named at 272.5 s, and 3 then named the healthy 5,
    // still closing on it. A vehicle more than twice the range alarm's distance out of its
    // slot is no re-attachment transient: it is named inside the hold, and nobody healthy is.
    let text = scenario_text("case_b.ron")
        .replace("duration_s: 1150.0", "duration_s: 340.0")
        .replace("(vehicle: 6, motor: 3, kind: Float", "(vehicle: 4, motor: 3, kind: Float");
    assert!(text.contains("(vehicle: 4, motor: 3, kind: Float"));
    let s = run(&text, 481);
    let on_4 = s.detections.iter().find(|d| d.suspect == 4).expect("4 is named");
    assert!(on_4.time_s < 265.0, "4 named inside the hold: {:?}", s.detections);
    assert!(s.detections.iter().all(|d| d.suspect == 2 || d.suspect == 4), "{:?}", s.detections);
}
