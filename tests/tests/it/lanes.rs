//! The lanes table of ARCHITECTURE.md is the one the code uses, and names every event in the
//! lane the code gives it.

use engine::Event;
use models::event::{AbortCause, Alarm, Detector, Measurement, Packet, Payload, Reattachment, RouteOrder};
use models::geom::Vec2;
use models::{Ev, lanes};

fn table() -> Vec<(u8, String, String)> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../ARCHITECTURE.md")).unwrap();
    text.lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            // | lane | name | events | why here |
            let n = cells.get(1)?.parse::<u8>().ok()?;
            Some((n, cells.get(2)?.trim_matches('`').to_owned(), (*cells.get(3)?).to_owned()))
        })
        .collect()
}

#[test]
fn architecture_lanes_table_matches_the_code() {
    let rows: Vec<(u8, String)> = table().into_iter().map(|(n, name, _)| (n, name)).collect();
    let code: Vec<(u8, String)> = lanes::ALL.iter().map(|(l, n)| (l.0, (*n).to_owned())).collect();
    assert_eq!(rows, code);
    let mut sorted = code.clone();
    sorted.sort();
    assert_eq!(sorted, code, "lanes are listed in delivery order");
}

#[test]
fn every_event_is_named_in_the_row_of_its_lane() {
    let packet = Packet {
        from: 0,
        to: 1,
        seq: 0,
        sent_ns: 0,
        payload: Payload { course_rad: 0.0, velocity_mps: Vec2::zeros(), reference: None, slot_error_m: 0.0 },
    };
    let own = models::airship::control::OwnMeasurement {
        pos_m: [0.0; 3],
        att_rad: [0.0; 3],
        rates_radps: [0.0; 3],
        vz_mps: 0.0,
    };
    let every = [
        Ev::Phold,
        Ev::Step,
        Ev::RunAborted(Box::new(AbortCause { vehicle_id: 1, field: "vx" })),
        Ev::Collision(Box::new(models::event::Contact {
            vehicles: [0, 1],
            distance_m: 1.0,
            relative_speed_mps: 0.5,
        })),
        Ev::Sample,
        Ev::Measured(Box::new(Measurement { vehicle: 0, own, neighbours: Vec::new(), nearby: Vec::new() })),
        Ev::ControlTick,
        Ev::DetectTick,
        Ev::Alarm(Box::new(Alarm {
            detector: Detector::Dafd,
            monitor: 1,
            suspect: 0,
            time_ns: 0,
            score: 0.0,
        })),
        Ev::Reattached(Box::new(Reattachment {
            vehicle: 1,
            from: Some(0),
            to: None,
            range_m: 0.0,
            los_rad: 0.0,
            time_ns: 0,
        })),
        Ev::Command { vehicle: 0, forces_n: Box::new([0.0; 4]) },
        Ev::Send(Box::new(packet)),
        Ev::Deliver(Box::new(packet)),
        Ev::FaultOnset { fault: 0 },
        Ev::ThreatAppears { threat: 0 },
        Ev::Replanned { vehicle: 0, threat: 0, detoured: false, ok: true },
        Ev::Epoch { group: 0 },
        Ev::Engage { group: 0, lost: 1 },
        Ev::ScriptedHit { hit: 0 },
        Ev::Hit { vehicle: 0 },
        Ev::Route(Box::new(RouteOrder {
            vehicle: 0,
            reference: models::reference::Reference::Polyline(models::reference::Polyline::new(
                vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)],
                1.0,
                0.0,
                false,
            )),
            lead: false,
            hold: false,
        })),
        Ev::Detached { vehicle: 0 },
    ];
    let rows = table();
    for e in &every {
        let (_, name, events) = rows.iter().find(|(n, _, _)| *n == e.lane().0).expect("a row per lane");
        assert!(
            events.contains(&format!("`{}`", e.kind())),
            "ARCHITECTURE.md: lane {name} does not name `{}`",
            e.kind()
        );
    }
}

/// Adding an event variant breaks this match: add it to the list above too.
#[allow(dead_code)]
fn the_list_above_is_exhaustive(e: &Ev) {
    match e {
        Ev::Phold
        | Ev::Step
        | Ev::RunAborted(_)
        | Ev::Collision(_)
        | Ev::Sample
        | Ev::Measured(_)
        | Ev::ControlTick
        | Ev::DetectTick
        | Ev::Alarm(_)
        | Ev::Reattached(_)
        | Ev::Command { .. }
        | Ev::Send(_)
        | Ev::Deliver(_)
        | Ev::FaultOnset { .. }
        | Ev::ThreatAppears { .. }
        | Ev::Replanned { .. }
        | Ev::Epoch { .. }
        | Ev::Engage { .. }
        | Ev::ScriptedHit { .. }
        | Ev::Hit { .. }
        | Ev::Route(_)
        | Ev::Detached { .. } => {}
    }
}
