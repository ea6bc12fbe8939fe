//! A user's detector (issue 20, docs/writing-a-detector.md): registered by name through
//! `tools::library::Bench`, named in a scenario's `detection.custom`, its alarms reach
//! reconfiguration under the trust rules every detector's alarms pass, and a run with it is
//! reproducible bit for bit, its draws on its own stream.

use models::detect::api::{Claim, Evidence, FaultDetector, Sample, Setup};
use models::event::Detector;
use models::formation::FollowEdge;
use tools::library::Bench;

/// The short string of four (`crate::SHORT_STRING`) fault-free, lossless, the shipped detectors
/// off (PROXIMITY stays) and `custom` the user detectors.
fn string(custom: &str, duration_s: f64) -> String {
    let fault = "        faults: [(vehicle: 2, motor: 1, kind: HardOver(force_n: 3.0), onset_s: 10.0)],\n";
    let network = "network: (loss: Bernoulli(prob: 0.1)),";
    let detection = format!(
        "network: (),\n        detection: (start_s: 5.0, dafd: None, dnfd: None, custom: [{custom}]),"
    );
    for part in [fault, network, "duration_s: 20.0,"] {
        assert!(crate::SHORT_STRING.contains(part), "{part}");
    }
    crate::SHORT_STRING
        .replace(fault, "")
        .replace(network, &detection)
        .replace("duration_s: 20.0,", &format!("duration_s: {duration_s},"))
}

/// ACCUSE: vehicle `monitor` names the vehicle it follows at every sample; vehicle `second`
/// does the same from `second_s` on. Nothing else claims.
#[derive(Clone, Debug)]
struct Accuse {
    id: u32,
    monitor: u32,
    second: (u32, u64),
}

impl FaultDetector for Accuse {
    fn name(&self) -> Detector {
        Detector::User("ACCUSE")
    }

    fn watch_followed(&mut self, s: &Sample<'_>, _ev: &mut Evidence, j: FollowEdge) -> Option<Claim> {
        let on = self.id == self.monitor || (self.id == self.second.0 && s.now_ns >= self.second.1);
        on.then_some(Claim { suspect: j.vehicle, score: 1.0, loss: false })
    }

    fn clone_box(&self) -> Box<dyn FaultDetector> {
        Box::new(self.clone())
    }
}

/// NOISE: draws one uniform number per sample from its own stream, and names the vehicle it
/// follows when the draw is below `p` (0: it draws and never claims).
#[derive(Clone, Debug)]
struct Noise {
    stream: engine::Stream,
    p: f64,
}

impl FaultDetector for Noise {
    fn name(&self) -> Detector {
        Detector::User("NOISE")
    }

    fn watch_followed(&mut self, _s: &Sample<'_>, _ev: &mut Evidence, j: FollowEdge) -> Option<Claim> {
        let u = self.stream.uniform();
        (u < self.p).then_some(Claim { suspect: j.vehicle, score: u, loss: false })
    }

    fn clone_box(&self) -> Box<dyn FaultDetector> {
        Box::new(self.clone())
    }
}

fn bench() -> Bench {
    let mut b = Bench::new();
    b.register("ACCUSE", |s: Setup<'_>| {
        let p = |k: &str| s.params.get(k).copied().unwrap_or(0.0);
        Box::new(Accuse {
            id: s.id,
            monitor: p("monitor") as u32,
            second: (p("second") as u32, (p("second_s") * 1e9) as u64),
        })
    });
    b.register("NOISE", |s: Setup<'_>| {
        Box::new(Noise { p: s.params.get("p").copied().unwrap_or(0.0), stream: s.stream })
    });
    b
}

#[test]
fn a_user_detectors_alarms_reach_reconfiguration_under_the_same_trust_rules() {
    let b = bench();
    let custom = r#"(name: "ACCUSE", params: {"monitor": 3, "second": 2, "second_s": 5.2})"#;
    let scenario = b.parse(&string(custom, 40.0), "user_detector").unwrap();
    let mut built = b.build(&scenario, 1).unwrap();
    let end = built.end();
    built.sim.run_until(end, &mut engine::NoRecorder).unwrap();
    let s = built.summary();
    let ms = |t_s: f64| libm::round(t_s * 1e3) as u64;
    let named: Vec<(&str, u32, u32, u64)> =
        s.detections.iter().map(|d| (d.detector, d.monitor, d.suspect, ms(d.time_s))).collect();
    // 3 names 2 at the start; 2 names 1 before 3's alarm reaches it (0.501 s later); 3, re-attached
    // behind 1, names 1 once its 30 s hold after the re-attachment at 5.501 s is over.
    assert_eq!(
        named,
        [("ACCUSE", 3, 2, 5_000), ("ACCUSE", 2, 1, 5_200), ("ACCUSE", 3, 1, 35_600)],
        "{named:?}"
    );
    assert!(s.detections.iter().all(|d| d.score == 1.0));
    // 3's alarm expelled 2 and re-attached 3 behind 1; 2's alarm arrived after 2 was expelled and
    // was ignored by every vehicle (1 stayed in until 3 named it); 3's second alarm expelled the
    // leader, and 3 leads.
    let moves: Vec<(u32, Option<u32>, Option<u32>, u64)> =
        s.reconfigurations.iter().map(|r| (r.vehicle, r.from, r.to, ms(r.time_s))).collect();
    assert_eq!(moves, [(3, Some(2), Some(1), 5_501), (3, Some(1), None, 36_101)], "{moves:?}");
    for i in 0..4 {
        let view = &built.onboard(i).unwrap().detectors.as_ref().unwrap().view;
        assert_eq!(view.excluded, [true, true, false, false], "vehicle {}", i + 1);
    }
    // Nothing before start_s, not even a claim made at every sample from the first.
    assert!(s.detections.iter().all(|d| d.time_s >= 5.0));
}

#[test]
fn a_user_detector_that_draws_is_reproducible_bit_for_bit_and_shifts_no_other_draw() {
    let b = bench();
    let run = |custom: &str, seed: u64| {
        let scenario = b.parse(&string(custom, 40.0), "user_detector").unwrap();
        b.run(&scenario, seed).unwrap()
    };
    let noisy = r#"(name: "NOISE", params: {"p": 0.005})"#;
    let first = run(noisy, 7);
    let again = run(noisy, 7);
    assert_eq!(serde_json::to_string(&first).unwrap(), serde_json::to_string(&again).unwrap());
    assert_eq!(first.fingerprint, again.fingerprint);
    assert!(first.detections.iter().any(|d| d.detector == "NOISE"), "{:?}", first.detections);
    // A detector that draws at every sample and never claims leaves the run as it was without
    // it: its stream is its own.
    let silent = run(r#"(name: "NOISE", params: {"p": 0.0})"#, 7);
    let without = run("", 7);
    assert_eq!(silent.fingerprint, without.fingerprint);
    assert_ne!(first.fingerprint, without.fingerprint);
}

#[test]
fn an_unregistered_detector_is_a_field_path_error_with_exit_3() {
    let dir = std::env::temp_dir().join(format!("idcfd-user-detector-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.ron");
    std::fs::write(&file, string(r#"(name: "CHI2")"#, 10.0)).unwrap();
    let (code, _, err) = crate::idcfd(&["check", file.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("world.Airships.detection.custom[0].name"), "{err}");
    assert!(err.contains("no detector registered as \"CHI2\""), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
