//! The JSON messages of a trace's Foxglove and idcfd topics, as pure functions of the simulated
//! state (a leaf: it uses nothing else of `trace`).
//!
//! Schemas: the Foxglove well-known JSON schemas (`tools/schemas/foxglove/`, copied, MIT) and
//! idcfd's own (`tools/schemas/idcfd/`); each message here fits its schema (the tests validate
//! every message of a case B trace). Frames: Foxglove's `world` has z up; a vehicle at (x, y,
//! z down) is drawn at (x, y, −z), a reflection, so that the top view matches the x–y plots.
//! Lengths m, angles in degrees, times as `{sec, nsec}` stamps of simulated time.

use models::airship::dynamics::{PITCH, ROLL, VX, VY, X, Y, Z};
use models::detect::monitor::Telemetry;
use models::mission::game::Content;
use models::plant::Vehicle;
use serde_json::{Value, json};

/// `foxglove.FrameTransforms`, for `/tf`.
pub const FRAME_TRANSFORMS: &str = include_str!("../../schemas/foxglove/FrameTransforms.json");
/// `foxglove.SceneUpdate`, for `/scene`.
pub const SCENE_UPDATE: &str = include_str!("../../schemas/foxglove/SceneUpdate.json");
/// `foxglove.Log`, for `/log`.
pub const LOG: &str = include_str!("../../schemas/foxglove/Log.json");
/// `idcfd.AirshipState`, for `/airship/{id}/state`.
pub const AIRSHIP_STATE: &str = include_str!("../../schemas/idcfd/AirshipState.json");
/// `idcfd.DetectorState`, for `/airship/{id}/detector`.
pub const DETECTOR_STATE: &str = include_str!("../../schemas/idcfd/DetectorState.json");

/// Foxglove's log levels.
#[derive(Clone, Copy, Debug)]
pub enum Level {
    /// Reconfigurations, re-plans, sub-formations.
    Info = 2,
    /// Faults, detections, hits.
    Warning = 3,
    /// Losses and aborts.
    Error = 4,
}

fn stamp(t_ns: u64) -> Value {
    json!({ "sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000 })
}

fn pose(x: f64, y: f64, z: f64) -> Value {
    json!({ "position": { "x": x, "y": y, "z": z }, "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

/// An empty scene entity in the world frame, to which one kind of primitive is then given.
fn entity(t_ns: u64, id: &str) -> Value {
    json!({
        "timestamp": stamp(t_ns), "frame_id": "world", "id": id, "lifetime": { "sec": 0, "nsec": 0 },
        "frame_locked": false, "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
    })
}

/// A flat disc on the ground (threats and threat zones).
fn disc(t_ns: u64, id: &str, centre: [f64; 2], radius_m: f64, color: Value) -> Value {
    let mut e = entity(t_ns, id);
    let d = 2.0 * radius_m;
    e["cylinders"] = json!([{ "pose": pose(centre[0], centre[1], 0.05), "size": { "x": d, "y": d, "z": 0.1 }, "bottom_scale": 1.0, "top_scale": 1.0, "color": color }]);
    e
}

/// A `/log` message.
pub fn log_message(t_ns: u64, level: Level, name: &str, message: String) -> Value {
    json!({ "timestamp": stamp(t_ns), "level": level as u8, "message": message, "name": name, "file": "", "line": 0 })
}

/// An `/airship/{id}/state` message: position, altitude, ground speed, attitude and `status`
/// (`healthy`, `faulty` or `lost`).
pub fn airship_state(t_ns: u64, v: &Vehicle, status: &str) -> Value {
    let s = &v.state;
    json!({
        "timestamp": stamp(t_ns), "x_m": s[X], "y_m": s[Y], "altitude_m": -s[Z],
        "speed_mps": libm::hypot(s[VX], s[VY]), "pitch_deg": s[PITCH].to_degrees(),
        "roll_deg": s[ROLL].to_degrees(), "status": status,
    })
}

/// An `/airship/{id}/detector` message: the newest values of the vehicle's detectors, and DAFD's
/// threshold if the scenario sets one.
pub fn detector_state(t_ns: u64, tm: &Telemetry, dafd_threshold_m: Option<f64>) -> Value {
    json!({
        "timestamp": stamp(t_ns),
        "dafd_residual_m": tm.dafd_residual_m, "dafd_threshold_m": dafd_threshold_m,
        "own_inside": tm.own_test.map(|e| e.k), "own_samples": tm.own_test.map(|e| e.n),
        "own_ns": tm.own_test.map(|e| e.ns), "own_nu_deg": tm.own_test.map(|e| e.nu_rad.to_degrees()),
        "own_changed": tm.own_test.map(|e| e.changed),
        "k_inside": tm.k_test.map(|e| e.k), "k_samples": tm.k_test.map(|e| e.n),
        "k_ns": tm.k_test.map(|e| e.ns), "k_changed": tm.k_test.map(|e| e.changed),
        "f": tm.f,
    })
}

/// A `/tf` message: world → `airship_{id}` for every vehicle (translation only).
pub fn frame_transforms(t_ns: u64, vehicles: &[Vehicle]) -> Value {
    let transforms: Vec<Value> = vehicles
        .iter()
        .map(|v| {
            json!({
                "timestamp": stamp(t_ns), "parent_frame_id": "world", "child_frame_id": format!("airship_{}", v.id),
                "translation": { "x": v.state[X], "y": v.state[Y], "z": -v.state[Z] },
                "rotation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 },
            })
        })
        .collect();
    json!({ "transforms": transforms })
}

/// A `/scene` message of `entities`.
pub fn scene_update(entities: Vec<Value>) -> Value {
    json!({ "deletions": [], "entities": entities })
}

/// An airship: a sphere coloured by its status (blue healthy, orange faulty, grey lost) and its
/// id above it.
pub fn airship_entity(t_ns: u64, v: &Vehicle, status: &str) -> Value {
    let color = match status {
        "lost" => json!({ "r": 0.5, "g": 0.5, "b": 0.5, "a": 1.0 }),
        "faulty" => json!({ "r": 1.0, "g": 0.5, "b": 0.0, "a": 1.0 }),
        _ => json!({ "r": 0.2, "g": 0.4, "b": 1.0, "a": 1.0 }),
    };
    let (x, y, z) = (v.state[X], v.state[Y], -v.state[Z]);
    let mut e = entity(t_ns, &format!("airship_{}", v.id));
    e["spheres"] =
        json!([{ "pose": pose(x, y, z), "size": { "x": 1.2, "y": 1.2, "z": 0.6 }, "color": color }]);
    e["texts"] = json!([{ "pose": pose(x, y, z + 1.0), "billboard": true, "font_size": 14.0, "scale_invariant": true, "color": { "r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0 }, "text": v.id.to_string() }]);
    e
}

/// Threat `k` of the scenario, once it has appeared: a red disc.
pub fn threat_entity(t_ns: u64, k: usize, centre: [f64; 2], radius_m: f64) -> Value {
    disc(t_ns, &format!("threat_{k}"), centre, radius_m, json!({ "r": 1.0, "g": 0.1, "b": 0.1, "a": 0.4 }))
}

/// The mission's threat zone `k`, coloured by what it holds (red: unit, orange: decoy, grey:
/// empty).
pub fn zone_entity(t_ns: u64, k: usize, centre: [f64; 2], radius_m: f64, content: Content) -> Value {
    let color = match content {
        Content::Unit => json!({ "r": 1.0, "g": 0.1, "b": 0.1, "a": 0.4 }),
        Content::Decoy => json!({ "r": 1.0, "g": 0.6, "b": 0.0, "a": 0.4 }),
        Content::Empty => json!({ "r": 0.6, "g": 0.6, "b": 0.6, "a": 0.3 }),
    };
    disc(t_ns, &format!("threat_zone_{k}"), centre, radius_m, color)
}

/// Leader `v`'s planned path through `points` (x, y in the plane, m), drawn at its commanded
/// altitude: a green line.
pub fn path_entity(t_ns: u64, v: &Vehicle, points: &[[f64; 2]]) -> Value {
    let points: Vec<Value> =
        points.iter().map(|p| json!({ "x": p[0], "y": p[1], "z": -v.z_ref_m })).collect();
    let mut e = entity(t_ns, &format!("path_{}", v.id));
    e["lines"] = json!([{ "type": 0, "pose": pose(0.0, 0.0, 0.0), "thickness": 2.0, "scale_invariant": true, "points": points, "color": { "r": 0.1, "g": 0.8, "b": 0.2, "a": 1.0 }, "colors": [], "indices": [] }]);
    e
}
