//! The mission learns of losses from the vehicles' alarms only (issue 17): in no shipped mission
//! scenario does a decision count a vehicle as gone before an alarm told the mission, or count one
//! that an alarm took out; a loss nobody detected never reaches a decision, a false alarm does.

use models::event::{Alarm, Detector};
use models::summary::MissionSummary;
use models::{Built, Scenario};

fn scenario_path(name: &str) -> String {
    format!("{}/../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn built(text: &str, seed: u64) -> Built {
    let scenario = Scenario::parse(text, "test.ron").unwrap();
    Built::new(&scenario, seed).unwrap()
}

fn run(text: &str, seed: u64) -> models::RunSummary {
    let mut b = built(text, seed);
    let end = b.end();
    b.sim.run_until(end, &mut engine::NoRecorder).unwrap();
    b.summary()
}

/// Every decision of formation `f` counts exactly its members less those an accepted alarm had
/// taken out by then (the alarms that remove are `known_losses` taken as lost and, unless kept,
/// `known_faults`); every "loss" re-plan is at the instant such an alarm arrived. Returns the
/// decisions checked after a vehicle of `f` was truly lost; None when `f` split (this check follows
/// one group per formation: the parts' decisions count their own members).
fn decisions_count_only_what_alarms_told(m: &MissionSummary, f: usize, members: &[u32]) -> Option<usize> {
    let fm = &m.formations[f];
    if !fm.split_routes.is_empty() {
        return None;
    }
    let removed: Vec<f64> = members
        .iter()
        .filter_map(|&v| {
            let loss = m.known_losses.iter().find(|k| k.vehicle == v && k.taken_as == Some("lost"));
            let fault = m.known_faults.iter().find(|k| k.vehicle == v && k.action != "kept");
            loss.and_then(|k| k.known_at_s).or(fault.map(|k| k.known_at_s))
        })
        .collect();
    let first_loss = m
        .known_losses
        .iter()
        .filter(|k| members.contains(&k.vehicle))
        .filter_map(|k| k.lost_at_s)
        .fold(f64::INFINITY, f64::min);
    let mut after_loss = 0;
    for d in m.decisions.iter().filter(|d| d.formation == fm.id) {
        let gone = removed.iter().filter(|&&t| t <= d.time_s).count();
        let n: u32 = d.sizes.iter().map(|&s| u32::from(s)).sum();
        assert_eq!(
            n as usize,
            members.len() - gone,
            "F{} at {} s: {d:?}; alarms at {removed:?}",
            fm.id,
            d.time_s
        );
        if d.reason == "loss" {
            assert!(
                removed.contains(&d.time_s),
                "a re-plan at {} s that no alarm caused: {removed:?}",
                d.time_s
            );
        }
        after_loss += usize::from(d.time_s > first_loss);
    }
    Some(after_loss)
}

/// Decisions checked after a loss, losses nobody detected, reports on vehicles not lost, formations
/// not checked because they split.
fn check_scenario(text: &str, seeds: &[u64]) -> (usize, usize, usize, usize) {
    let scenario = Scenario::parse(text, "test.ron").unwrap();
    let models::World::Airships(w) = &scenario.world else { panic!("not an airship world") };
    let ids: Vec<u32> = w.vehicles.iter().map(|v| v.id).collect();
    let formations: Vec<Vec<u32>> = w
        .mission
        .as_ref()
        .unwrap()
        .formations
        .iter()
        .map(|f| f.members.iter().map(|&i| ids[i as usize]).collect())
        .collect();
    let (mut checked, mut unseen, mut false_reports, mut split) = (0, 0, 0, 0);
    for &seed in seeds {
        let s = run(text, seed);
        let m = s.mission.unwrap();
        for (f, members) in formations.iter().enumerate() {
            match decisions_count_only_what_alarms_told(&m, f, members) {
                Some(n) => checked += n,
                None => split += 1,
            }
        }
        unseen += m.known_losses.iter().filter(|k| k.lost_at_s.is_some() && k.known_at_s.is_none()).count();
        let lost = |v: u32| m.known_losses.iter().any(|k| k.vehicle == v && k.lost_at_s.is_some());
        false_reports += m.known_faults.iter().filter(|f| !lost(f.vehicle)).count()
            + m.known_losses.iter().filter(|k| k.lost_at_s.is_none()).count();
    }
    (checked, unseen, false_reports, split)
}

#[test]
fn in_every_shipped_mission_scenario_decisions_count_only_what_alarms_told() {
    let dir = format!("{}/../scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    let mut scenarios = 0;
    let (mut checked, mut unseen, mut false_reports) = (0, 0, 0);
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let Ok(scenario) = Scenario::parse(&text, "test.ron") else { continue };
        let models::World::Airships(w) = &scenario.world else { continue };
        let Some(m) = &w.mission else { continue };
        scenarios += 1;
        // Case A Markov (measured): seed 7 has a collision loss the mission learns of, seed 16 two
        // losses (a chain's middle and tail in one engagement) that nobody can see, seed 73 a false
        // DAFD alarm from a falling monitor. Measured under eq. (2) alone, and flown so: with the
        // followers' velocity damping (issue 16, tenth pass) these seeds no longer hold the unseen
        // losses and the false report the check needs.
        let text = crate::detection::under_eq2_alone(&text);
        let seeds: Vec<u64> = match m.losses {
            models::mission::world::Losses::Scripted(_) => vec![scenario.seed],
            models::mission::world::Losses::Markov => vec![1, 4, 7, 16, 73],
        };
        let (c, u, f, split) = check_scenario(&text, &seeds);
        (checked, unseen, false_reports) = (checked + c, unseen + u, false_reports + f);
        // A static red's table and rollout never split in case A; a moving red's may (hedging
        // against a unit that comes to the zone ahead), and those formations are not checked.
        let moving = m.game.transition.is_some();
        assert!(split == 0 || moving, "{}: {split} formations split under a static red", path.display());
        assert!(split < seeds.len() * m.formations.len(), "{}: every formation split", path.display());
    }
    assert!(scenarios >= 3, "case_a.ron, case_a_markov.ron and case_a_nofault.ron at least");
    assert!(checked >= 4, "decisions after a loss must be checked: {checked}");
    assert!(
        unseen >= 2 && false_reports >= 1,
        "the seeds must hold unseen losses ({unseen}) and a false report ({false_reports})"
    );
}

#[test]
fn a_loss_nobody_detects_never_reaches_a_decision() {
    // Case A without its detectors: the same three hits, and nobody tells the mission.
    let text = std::fs::read_to_string(scenario_path("case_a.ron")).unwrap();
    let from = text.find("        detection: (\n").expect("case_a.ron has a detection section");
    let to = from + text[from..].find("\n        ),\n").unwrap() + "\n        ),\n".len();
    let blind = format!("{}{}", &text[..from], &text[to..]);
    assert!(!blind.contains("detection") && blind.contains("mission: ("), "{blind}");
    let s = run(&blind, 1);
    let lost: Vec<u32> = s.vehicles.iter().filter(|v| v.status == "lost").map(|v| v.id).collect();
    assert_eq!(lost, [2, 4, 7]);
    let m = s.mission.unwrap();
    assert!(m.decisions.iter().all(|d| d.reason != "loss"), "{:?}", m.decisions);
    assert!(m.decisions.iter().all(|d| d.sizes == [3]), "{:?}", m.decisions);
    // F1 decides at n1 after its loss (61.8 s) with all three.
    assert!(
        m.decisions.iter().any(|d| d.formation == 1 && d.node == "n1" && d.time_s > 62.0),
        "{:?}",
        m.decisions
    );
    let known: Vec<(u32, Option<f64>)> = m.known_losses.iter().map(|k| (k.vehicle, k.known_at_s)).collect();
    assert_eq!(known, [(2, None), (4, None), (7, None)]);
    let f1 = &m.formations[0].usable;
    let last = f1.last().unwrap();
    assert_eq!((last.believed.as_slice(), last.truth.as_slice()), ([1, 2, 3].as_slice(), [1, 3].as_slice()));
    // What is delivered is the truth: two of each formation.
    assert_eq!(m.munitions_delivered, 12.0);
}

#[test]
fn a_false_alarm_reaches_the_decision_and_the_summary_says_it_was_one() {
    let text = std::fs::read_to_string(scenario_path("case_a.ron")).unwrap();
    let mut b = built(&text, 1);
    let t = engine::SimTime::ZERO + engine::SimDuration::from_secs_f64(30.0).unwrap();
    b.sim.run_until(t, &mut engine::NoRecorder).unwrap();
    let m = b.mission_mut().unwrap();
    let before = m.decisions.len();
    // Vehicle 3 (index 2) says vehicle 2 (index 1), healthy, is lost.
    let a =
        Alarm { detector: Detector::Proximity, monitor: 2, suspect: 1, time_ns: 29_500_000_000, score: 0.0 };
    let fx = m.alarm(&a, 30.0);
    assert!(fx.routes.is_empty() && fx.detached.is_empty());
    assert_eq!(m.tracks[0].members, [0, 2]);
    let d = &m.decisions[before..];
    assert_eq!((d.len(), d[0].sizes.as_slice(), d[0].reason.name()), (1, [2u8].as_slice(), "loss"), "{d:?}");
    // The same alarm again, or one from the vehicle now taken for lost, is ignored (the views'
    // trust rule).
    m.alarm(&a, 31.0);
    let from_suspect =
        Alarm { detector: Detector::Dafd, monitor: 1, suspect: 0, time_ns: 31_000_000_000, score: 0.0 };
    m.alarm(&from_suspect, 31.5);
    assert_eq!((m.tracks[0].members.as_slice(), m.decisions.len() - before), ([0u32, 2].as_slice(), 1));
    assert_eq!(m.beliefs.reports.len(), 1);
    let end = b.end();
    b.sim.run_until(end, &mut engine::NoRecorder).unwrap();
    let m = b.summary().mission.unwrap();
    let k = m.known_losses.iter().find(|k| k.vehicle == 2).unwrap();
    assert_eq!(
        (k.lost_at_s, k.known_at_s, k.by, k.monitor),
        (None, Some(30.0), Some("PROXIMITY"), Some(3)),
        "{k:?}"
    );
}

/// Case A with a float of motor 2 of vehicle 5 (F2's middle) at 46 s, which DNFD on 6 flags at
/// 54.9 s (measured), under the mission setting `on_faulty`. (The float was at 40 s, flagged by
/// DNFD at 47.9 s, until DNFD's sequences stopped taking headings at rest: k's decisions over
/// t_dc reached back into the hover before the start; a fault at 40 s now waits for PROXIMITY,
/// which the mission takes as a loss. docs/detection.md, "The decision function".)
fn case_a_with_a_fault(on_faulty: &str) -> String {
    let text = std::fs::read_to_string(scenario_path("case_a.ron")).unwrap();
    let faulty = text
        .replace(
            "        metrics_from_s: 60.0,",
            "        metrics_from_s: 60.0,\n        faults: [(vehicle: 5, motor: 2, kind: Float, onset_s: 46.0)],",
        )
        .replace("            losses: Scripted([", &format!("            on_faulty: {on_faulty},\n            losses: Scripted(["));
    assert_eq!(faulty.matches("on_faulty").count(), 1, "case_a.ron moved: update this test");
    faulty
}

#[test]
fn each_on_faulty_setting_is_what_the_policies_see() {
    for (on, action, at_m) in
        [("Keep", "kept", 3), ("SendHome", "sent_home", 2), ("CountAsLost", "counted_lost", 2)]
    {
        let mut b = built(&case_a_with_a_fault(on), 1);
        let end = b.end();
        b.sim.run_until(end, &mut engine::NoRecorder).unwrap();
        let m = b.summary().mission.unwrap();
        let f = &m.known_faults[0];
        assert_eq!(
            (f.vehicle, f.by, f.monitor, f.action),
            (5, "DNFD", 6, action),
            "{on}: {:?}",
            m.known_faults
        );
        // F2's decision at m (65 s, after the alarm) counts the faulty vehicle only if kept.
        let at_m_decision = m.decisions.iter().find(|d| d.formation == 2 && d.node == "m").unwrap();
        assert_eq!(at_m_decision.sizes, [at_m], "{on}: {at_m_decision:?}");
        let replanned =
            m.decisions.iter().any(|d| d.formation == 2 && d.reason == "loss" && d.time_s == f.known_at_s);
        assert_eq!(replanned, on != "Keep", "{on}: {:?}", m.decisions);
        // Sent home: detached and given a leg to the base (whether a vehicle with a floating motor
        // can fly it is another matter: this one cannot, docs/mission.md).
        let sent = b.mission().unwrap().sent_home.iter().map(|h| h.1).collect::<Vec<_>>();
        assert_eq!(sent.contains(&4), on == "SendHome", "{on}: {sent:?}");
        // What the game state counted for F2 at the end: 5 only if kept (4, hit at 110 s, is
        // flagged by DAFD as faulty, so it too stays counted under Keep: the risk of keeping).
        let believed = &m.formations[1].usable.last().unwrap().believed;
        assert_eq!(believed.contains(&5), on == "Keep", "{on}: {:?}", m.formations[1].usable);
    }
}

#[test]
fn check_warns_of_a_mission_that_cannot_learn_of_its_losses_or_faults() {
    let text = std::fs::read_to_string(scenario_path("case_a.ron")).unwrap();
    let codes = |t: &str| -> Vec<&'static str> {
        models::scenario::warnings::warnings(&Scenario::parse(t, "test.ron").unwrap())
            .iter()
            .map(|w| w.code)
            .collect()
    };
    assert!(
        !codes(&text).iter().any(|c| c.starts_with("mission") || c.starts_with("on_faulty")),
        "{:?}",
        codes(&text)
    );
    let from = text.find("        detection: (\n").unwrap();
    let to = from + text[from..].find("\n        ),\n").unwrap() + "\n        ),\n".len();
    let blind = format!("{}{}", &text[..from], &text[to..]);
    assert!(codes(&blind).contains(&"mission_without_detection"), "{:?}", codes(&blind));
    let proximity_only = text
        .replace(
            "            dafd: (threshold_m: 0.2247),\n",
            "            dafd: None,\n            dnfd: None,\n",
        )
        .replace(
            "            losses: Scripted([",
            "            on_faulty: Keep,\n            losses: Scripted([",
        );
    assert!(
        codes(&proximity_only).contains(&"on_faulty_without_fault_detector"),
        "{:?}",
        codes(&proximity_only)
    );
}

/// Sent home, a vehicle that can fly reaches the base. Case A Markov on seed 73 under `SendHome`:
/// DAFD on the falling vehicle 8 names its healthy leader 7 faulty (measured: known at 104.6 s,
/// about (66, −12) m from the base); 7 is detached, flies its leg to the base at the expelled
/// altitude and holds there. The vehicle of `each_on_faulty_setting_is_what_the_policies_see`
/// cannot: its floating motor 2 makes it sink from the fault's onset (40 s, 8 s before DNFD names
/// it), under every `on_faulty` (under `Keep` and `CountAsLost` it ends lost on the ground), so
/// the order it is given does not matter (docs/mission.md).
#[test]
fn a_healthy_vehicle_sent_home_reaches_the_base() {
    // Measured under eq. (2) alone, and flown so (with the followers' velocity damping of issue
    // 16's tenth pass, seed 73 has no false alarm to send a healthy vehicle home).
    let text = crate::detection::under_eq2_alone(
        &std::fs::read_to_string(scenario_path("case_a_markov.ron")).unwrap(),
    );
    let sent = text.replace(
        "            losses: Markov,",
        "            on_faulty: SendHome,\n            losses: Markov,",
    );
    assert_eq!(sent.matches("on_faulty").count(), 1, "case_a_markov.ron moved: update this test");
    let mut b = built(&sent, 73);
    let end = b.end();
    b.sim.run_until(end, &mut engine::NoRecorder).unwrap();
    let s = b.summary();
    let m = s.mission.as_ref().unwrap();
    let f = m.known_faults.iter().find(|f| f.vehicle == 7).unwrap();
    assert_eq!((f.by, f.action), ("DAFD", "sent_home"), "{:?}", m.known_faults);
    assert_eq!(s.vehicles[6].status, "healthy");
    let v = &b.plant().unwrap().vehicles[6];
    let from_base_m = libm::hypot(v.state[0], v.state[1]);
    assert!(from_base_m < 1.0, "vehicle 7 ends {from_base_m} m from the base");
    assert!((-v.state[2] - models::onboard::EXPELLED_ALTITUDE_M).abs() < 0.3, "altitude {}", -v.state[2]);
}
