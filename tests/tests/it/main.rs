//! The one integration-test binary of idcfd. Modules by subject; each test names what must hold.

mod airships;
mod bad_inputs;
mod campaign;
mod cli;
mod detection;
mod determinism;
mod draws;
mod kernel;
mod lanes;
mod mission;
mod mission_beliefs;
mod ph;
mod physics;
mod plot_summary;
mod red_moves;
mod reliability;
mod samplers;
mod scenario_doc;
mod structure;
mod sweep;
mod trace;
mod trace_app;
mod trust;
mod user_detector;

/// Four airships in a string, 20 s, a hard-over of vehicle 2 at 10 s: one run takes well under a
/// second (the sweep and plot tests).
pub const SHORT_STRING: &str = r#"(
    name: "short_string",
    duration_s: 20.0,
    world: Airships(
        time: (step_ms: 10.0, sample_ms: 100.0, network_period_samples: 5),
        formations: [(
            id: 1, altitude_m: 5.0, leader: 1, members: [1, 2, 3, 4],
            edges: [
                (follower: 2, leader: 1, range_m: 3.0, los_deg: 0.0),
                (follower: 3, leader: 2, range_m: 3.0, los_deg: 0.0),
                (follower: 4, leader: 3, range_m: 3.0, los_deg: 0.0),
            ],
            reference: Polyline(speed_mps: 0.5, start_s: 2.0, waypoints: [(0.0, 0.0), (50.0, 0.0)]),
        )],
        faults: [(vehicle: 2, motor: 1, kind: HardOver(force_n: 3.0), onset_s: 10.0)],
        network: (loss: Bernoulli(prob: 0.1)),
    ),
)"#;

/// `idcfd ARGS…` through its entry point: (exit code, stdout, stderr).
pub fn idcfd(args: &[&str]) -> (i32, String, String) {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let argv = std::iter::once("idcfd").chain(args.iter().copied());
    let code = tools::main_with(argv, &mut out, &mut err);
    (code, String::from_utf8(out).unwrap(), String::from_utf8(err).unwrap())
}

/// Snapshot settings shared by every module: reviewed outputs live in `golden/`.
#[macro_export]
macro_rules! golden {
    ($name:expr, $value:expr) => {
        insta::with_settings!({ snapshot_path => "../../../golden", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}
