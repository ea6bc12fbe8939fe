//! The JSON messages of a trace's Foxglove and idcfd topics, as typed structures serialised by
//! serde straight into the writer's buffer (a leaf: it uses nothing else of `trace`).
//!
//! Schemas: the Foxglove well-known JSON schemas (`tools/schemas/foxglove/`, copied, MIT) and
//! idcfd's own (`tools/schemas/idcfd/`); each message here fits its schema (the tests validate
//! every message of a case B trace), and every schema is in the subset the Foxglove app's
//! JSON-schema parser reads (one type per field: a value that may be absent is left out, never
//! null; the test `every_embedded_schema_is_in_the_apps_subset` holds them to it). Frames:
//! Foxglove's `world` has z up; a vehicle at (x, y, z down) is drawn at (x, y, −z), a
//! reflection `M = diag(1, 1, −1)`, so that the top view matches the x–y plots; the body frame
//! is reflected the same way (its z up), so a body-to-world rotation `R` is drawn as `M R M`,
//! the quaternion `(w, −x, −y, z)` ([`drawn_rotation`]). Lengths m, angles in degrees, times as
//! `{sec, nsec}` stamps of simulated time.
//!
//! Precision: these topics are for looking at; the exact record of a run is the event log. So
//! their numbers are rounded to what a panel can show ([`round_to`]): lengths and speeds to
//! 0.1 mm (mm/s), angles to 1e-4°, quaternion components to 1e-7, the detectors' residual to
//! 1 µm. Full 17-digit floats are noise that zstd cannot compress: rounding halves the trace
//! (docs/benchmarks.md, "Traces").

use models::airship::attitude;
use models::airship::dynamics::{PITCH, ROLL, State, VX, VY, X, Y, YAW, Z};
use models::detect::monitor::Telemetry;
use models::plant::Vehicle;
use serde::Serialize;

/// `foxglove.FrameTransforms`, for `/tf`.
pub const FRAME_TRANSFORMS: &str = include_str!("../../schemas/foxglove/FrameTransforms.json");
/// `foxglove.SceneUpdate`, for `/scene` and `/scene/paths`.
pub const SCENE_UPDATE: &str = include_str!("../../schemas/foxglove/SceneUpdate.json");
/// `foxglove.Log`, for `/log`.
pub const LOG: &str = include_str!("../../schemas/foxglove/Log.json");
/// `idcfd.AirshipState`, for `/airship/{id}/state`.
pub const AIRSHIP_STATE: &str = include_str!("../../schemas/idcfd/AirshipState.json");
/// `idcfd.DetectorState`, for `/airship/{id}/detector`.
pub const DETECTOR_STATE: &str = include_str!("../../schemas/idcfd/DetectorState.json");
/// `idcfd.Checkpoint`, for `/idcfd/checkpoints`.
pub const CHECKPOINT: &str = include_str!("../../schemas/idcfd/Checkpoint.json");

/// Every JSON schema a trace embeds: (name, text).
pub const SCHEMAS: [(&str, &str); 6] = [
    ("foxglove.FrameTransforms", FRAME_TRANSFORMS),
    ("foxglove.SceneUpdate", SCENE_UPDATE),
    ("foxglove.Log", LOG),
    ("idcfd.AirshipState", AIRSHIP_STATE),
    ("idcfd.DetectorState", DETECTOR_STATE),
    ("idcfd.Checkpoint", CHECKPOINT),
];

/// Foxglove's log levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Reconfigurations, re-plans, sub-formations.
    Info = 2,
    /// Faults, detections, expulsions, hits.
    Warning = 3,
    /// Losses, collisions and aborts.
    Error = 4,
}

/// A time stamp (also a `foxglove.Duration`).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Stamp {
    pub(super) sec: u64,
    pub(super) nsec: u64,
}

/// The stamp of `t_ns`.
pub fn stamp(t_ns: u64) -> Stamp {
    Stamp { sec: t_ns / 1_000_000_000, nsec: t_ns % 1_000_000_000 }
}

/// Lengths and speeds: steps of 0.1 mm (mm/s), as decimals.
pub const LENGTH_DECIMALS: usize = 4;
/// Angles in degrees: steps of 1e-4°, as decimals.
pub const DEGREE_DECIMALS: usize = 4;
/// Quaternion components: steps of 1e-7, as decimals.
pub const UNIT_DECIMALS: usize = 7;
/// The DAFD residual and threshold: steps of 1 µm, as decimals.
pub const RESIDUAL_DECIMALS: usize = 6;
const LENGTH_STEPS: f64 = 1e4;
const DEGREE_STEPS: f64 = 1e4;
const UNIT_STEPS: f64 = 1e7;
const RESIDUAL_STEPS: f64 = 1e6;

/// `x` rounded to a whole number of `1 / steps` (half away from zero).
pub fn round_to(x: f64, steps: f64) -> f64 {
    libm::round(x * steps) / steps
}

fn len(x: f64) -> f64 {
    round_to(x, LENGTH_STEPS)
}

fn deg(rad: f64) -> f64 {
    round_to(rad.to_degrees(), DEGREE_STEPS)
}

/// A point or vector.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Vec3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// A quaternion.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Quat {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) w: f64,
}

const IDENTITY: Quat = Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };

/// A pose.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Pose {
    pub(super) position: Vec3,
    pub(super) orientation: Quat,
}

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: Vec3 { x, y, z }, orientation: IDENTITY }
}

/// A colour.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Color {
    pub(super) r: f64,
    pub(super) g: f64,
    pub(super) b: f64,
    pub(super) a: f64,
}

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// `foxglove.Log`.
#[derive(Debug, Serialize)]
pub struct Log<'a> {
    timestamp: Stamp,
    level: u8,
    message: &'a str,
    name: &'a str,
    file: &'a str,
    line: u32,
}

/// A `/log` message.
pub fn log_message<'a>(t_ns: u64, level: Level, name: &'a str, message: &'a str) -> Log<'a> {
    Log { timestamp: stamp(t_ns), level: level as u8, message, name, file: "", line: 0 }
}

/// `idcfd.AirshipState`.
#[derive(Debug, Serialize)]
pub struct AirshipState<'a> {
    pub(super) timestamp: Stamp,
    pub(super) x_m: f64,
    pub(super) y_m: f64,
    pub(super) altitude_m: f64,
    pub(super) speed_mps: f64,
    pub(super) yaw_deg: f64,
    pub(super) pitch_deg: f64,
    pub(super) roll_deg: f64,
    pub(super) status: &'a str,
}

/// An `/airship/{id}/state` message: position, altitude, ground speed, attitude and `status`
/// (`healthy`, `faulty` or `lost`).
pub fn airship_state<'a>(t_ns: u64, v: &Vehicle, status: &'a str) -> AirshipState<'a> {
    let s = &v.state;
    AirshipState {
        timestamp: stamp(t_ns),
        x_m: len(s[X]),
        y_m: len(s[Y]),
        altitude_m: len(-s[Z]),
        speed_mps: len(libm::hypot(s[VX], s[VY])),
        yaw_deg: deg(s[YAW]),
        pitch_deg: deg(s[PITCH]),
        roll_deg: deg(s[ROLL]),
        status,
    }
}

/// `idcfd.DetectorState`: a field the detectors have not evaluated is left out.
#[derive(Debug, Serialize)]
pub struct DetectorState {
    pub(super) timestamp: Stamp,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) dafd_residual_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) dafd_threshold_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) own_inside: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) own_samples: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) own_ns: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) own_nu_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) own_changed: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) k_inside: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) k_samples: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) k_ns: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) k_changed: Option<bool>,
    pub(super) f: bool,
}

/// An `/airship/{id}/detector` message: the newest values of the vehicle's detectors, and DAFD's
/// threshold if the scenario sets one.
pub fn detector_state(t_ns: u64, tm: &Telemetry, dafd_threshold_m: Option<f64>) -> DetectorState {
    DetectorState {
        timestamp: stamp(t_ns),
        dafd_residual_m: tm.dafd_residual_m.map(|x| round_to(x, RESIDUAL_STEPS)),
        dafd_threshold_m: dafd_threshold_m.map(|x| round_to(x, RESIDUAL_STEPS)),
        own_inside: tm.own_test.map(|e| u64::from(e.k)),
        own_samples: tm.own_test.map(|e| u64::from(e.n)),
        own_ns: tm.own_test.map(|e| u64::from(e.ns)),
        own_nu_deg: tm.own_test.map(|e| deg(e.nu_rad)),
        own_changed: tm.own_test.map(|e| e.changed),
        k_inside: tm.k_test.map(|e| u64::from(e.k)),
        k_samples: tm.k_test.map(|e| u64::from(e.n)),
        k_ns: tm.k_test.map(|e| u64::from(e.ns)),
        k_changed: tm.k_test.map(|e| e.changed),
        f: tm.f,
    }
}

/// `idcfd.Checkpoint`.
#[derive(Debug, Serialize)]
pub struct Checkpoint {
    /// Index of the event.
    pub index: u64,
    /// Its time, s.
    pub time_s: f64,
    /// The fingerprint after it (hex).
    pub fingerprint: String,
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Serialize)]
pub struct FrameTransform<'a> {
    pub(super) timestamp: Stamp,
    pub(super) parent_frame_id: &'a str,
    pub(super) child_frame_id: &'a str,
    pub(super) translation: Vec3,
    pub(super) rotation: Quat,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Serialize)]
pub struct FrameTransforms<'a> {
    pub(super) transforms: &'a [FrameTransform<'a>],
}

/// The drawn rotation of a body-to-world rotation (module docs: `M R M`).
pub fn drawn_rotation(state: &State) -> Quat {
    let q = attitude::of_state(state);
    let u = |c: f64| round_to(c, UNIT_STEPS);
    Quat { x: u(-q.i), y: u(-q.j), z: u(q.k), w: u(q.w) }
}

/// The transform world → `frame` of vehicle `v`: its position and attitude.
pub fn frame_transform<'a>(t_ns: u64, v: &Vehicle, frame: &'a str) -> FrameTransform<'a> {
    FrameTransform {
        timestamp: stamp(t_ns),
        parent_frame_id: "world",
        child_frame_id: frame,
        translation: Vec3 { x: len(v.state[X]), y: len(v.state[Y]), z: len(-v.state[Z]) },
        rotation: drawn_rotation(&v.state),
    }
}

/// A `/tf` message.
pub fn frame_transforms<'a>(transforms: &'a [FrameTransform<'a>]) -> FrameTransforms<'a> {
    FrameTransforms { transforms }
}

/// `foxglove.SpherePrimitive`.
#[derive(Debug, Serialize)]
pub struct Sphere {
    pub(super) pose: Pose,
    pub(super) size: Vec3,
    pub(super) color: Color,
}

/// `foxglove.TextPrimitive`.
#[derive(Debug, Serialize)]
pub struct Text {
    pub(super) pose: Pose,
    pub(super) billboard: bool,
    pub(super) font_size: f64,
    pub(super) scale_invariant: bool,
    pub(super) color: Color,
    pub(super) text: String,
}

/// `foxglove.CylinderPrimitive`.
#[derive(Debug, Serialize)]
pub struct Cylinder {
    pub(super) pose: Pose,
    pub(super) size: Vec3,
    pub(super) bottom_scale: f64,
    pub(super) top_scale: f64,
    pub(super) color: Color,
}

/// `foxglove.LinePrimitive` (a line strip).
#[derive(Debug, Serialize)]
pub struct Line {
    #[serde(rename = "type")]
    pub(super) kind: u8,
    pub(super) pose: Pose,
    pub(super) thickness: f64,
    pub(super) scale_invariant: bool,
    pub(super) points: Vec<Vec3>,
    pub(super) color: Color,
    pub(super) colors: [Color; 0],
    pub(super) indices: [u32; 0],
}

/// `foxglove.SceneEntity`, with the primitives idcfd draws.
#[derive(Debug, Serialize)]
pub struct Entity<'a> {
    pub(super) timestamp: Stamp,
    pub(super) frame_id: &'a str,
    pub(super) id: String,
    pub(super) lifetime: Stamp,
    pub(super) frame_locked: bool,
    pub(super) metadata: [u8; 0],
    pub(super) arrows: [u8; 0],
    pub(super) cubes: [u8; 0],
    pub(super) spheres: Vec<Sphere>,
    pub(super) cylinders: Vec<Cylinder>,
    pub(super) lines: Vec<Line>,
    pub(super) triangles: [u8; 0],
    pub(super) texts: Vec<Text>,
    pub(super) models: [u8; 0],
}

fn entity(t_ns: u64, frame_id: &str, id: String, frame_locked: bool) -> Entity<'_> {
    Entity {
        timestamp: stamp(t_ns),
        frame_id,
        id,
        lifetime: stamp(0),
        frame_locked,
        metadata: [],
        arrows: [],
        cubes: [],
        spheres: Vec::new(),
        cylinders: Vec::new(),
        lines: Vec::new(),
        triangles: [],
        texts: Vec::new(),
        models: [],
    }
}

/// `foxglove.SceneEntityDeletion`.
#[derive(Debug, Serialize)]
pub struct Deletion {
    pub(super) timestamp: Stamp,
    #[serde(rename = "type")]
    pub(super) kind: u8,
    pub(super) id: &'static str,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Serialize)]
pub struct SceneUpdate<'a> {
    pub(super) deletions: [Deletion; 1],
    pub(super) entities: &'a [Entity<'a>],
}

/// A scene message that replaces everything its topic drew before: a deletion of every entity
/// older than `t_ns` (type ALL), then `entities`. Each message of a scene topic is thus the whole
/// picture, and a seek, which shows the last message of each topic, loses nothing.
pub fn scene_update<'a>(t_ns: u64, entities: &'a [Entity<'a>]) -> SceneUpdate<'a> {
    SceneUpdate { deletions: [Deletion { timestamp: stamp(t_ns), kind: 1, id: "" }], entities }
}

/// An airship's status, drawn by colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Flying, no fault.
    Healthy,
    /// Flying with a fault.
    Faulty,
    /// On the ground.
    Lost,
}

impl Status {
    /// The name on `/airship/{id}/state`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Healthy => "healthy",
            Status::Faulty => "faulty",
            Status::Lost => "lost",
        }
    }
}

const WHITE: Color = rgba(1.0, 1.0, 1.0, 1.0);
const RED: Color = rgba(1.0, 0.1, 0.1, 1.0);

/// An airship, in its own frame `frame` and locked to it (so it moves and turns with `/tf`, at
/// `/tf`'s rate): its envelope, a sphere of `radius_m` coloured by status (blue healthy, orange
/// faulty, grey lost), a white nose on the body's x axis (so heading, pitch and roll show), its
/// id above it, and, once expelled from the formation, the word "expelled" in red with a red
/// halo.
pub fn airship_entity<'a>(
    t_ns: u64,
    id: u32,
    frame: &'a str,
    radius_m: f64,
    status: Status,
    expelled: bool,
) -> Entity<'a> {
    let color = match status {
        Status::Lost => rgba(0.5, 0.5, 0.5, 1.0),
        Status::Faulty => rgba(1.0, 0.5, 0.0, 1.0),
        Status::Healthy => rgba(0.2, 0.4, 1.0, 1.0),
    };
    let mut e = entity(t_ns, frame, format!("airship_{id}"), true);
    let d = len(2.0 * radius_m);
    e.spheres.push(Sphere { pose: at(0.0, 0.0, 0.0), size: Vec3 { x: d, y: d, z: d }, color });
    let nose = len(0.3 * radius_m);
    e.spheres.push(Sphere {
        pose: at(len(radius_m), 0.0, 0.0),
        size: Vec3 { x: nose, y: nose, z: nose },
        color: WHITE,
    });
    let (text, tcolor) = if expelled { (format!("{id} expelled"), RED) } else { (id.to_string(), WHITE) };
    e.texts.push(Text {
        pose: at(0.0, 0.0, len(radius_m + 0.45)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: tcolor,
        text,
    });
    if expelled {
        let halo = len(3.2 * radius_m);
        e.spheres.push(Sphere {
            pose: at(0.0, 0.0, 0.0),
            size: Vec3 { x: halo, y: halo, z: halo },
            color: rgba(1.0, 0.1, 0.1, 0.25),
        });
    }
    e
}

/// A flat disc on the ground in the world frame (threats, threat zones, collision marks).
pub fn disc(t_ns: u64, id: String, centre: [f64; 2], radius_m: f64, color: [f64; 4]) -> Entity<'static> {
    let mut e = entity(t_ns, "world", id, false);
    let d = 2.0 * radius_m;
    e.cylinders.push(Cylinder {
        pose: at(centre[0], centre[1], 0.05),
        size: Vec3 { x: d, y: d, z: 0.1 },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: rgba(color[0], color[1], color[2], color[3]),
    });
    e
}

/// A label in the world frame (a collision's place and time).
pub fn label(t_ns: u64, id: String, p: Vec3, text: String) -> Entity<'static> {
    let mut e = entity(t_ns, "world", id, false);
    e.texts.push(Text {
        pose: at(p.x, p.y, p.z),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: RED,
        text,
    });
    e
}

/// Leader `id`'s planned path through `points` (world frame, z up): a green line.
pub fn path_entity(t_ns: u64, id: u32, points: Vec<Vec3>) -> Entity<'static> {
    let mut e = entity(t_ns, "world", format!("path_{id}"), false);
    e.lines.push(Line {
        kind: 0,
        pose: at(0.0, 0.0, 0.0),
        thickness: 2.0,
        scale_invariant: true,
        points,
        color: rgba(0.1, 0.8, 0.2, 1.0),
        colors: [],
        indices: [],
    });
    e
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

    use super::*;

    #[test]
    fn the_drawn_rotation_is_the_reflected_body_to_world_rotation() {
        let mut state = [0.0; 12];
        (state[YAW], state[PITCH], state[ROLL]) = (0.7, 0.4, -0.2);
        let r = attitude::of_state(&state).to_rotation_matrix().into_inner();
        let m = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        let d = drawn_rotation(&state);
        let q = UnitQuaternion::from_quaternion(Quaternion::new(d.w, d.x, d.y, d.z));
        assert!((q.to_rotation_matrix().into_inner() - m * r * m).amax() < 1e-6, "to the rounding of 1e-7");
        // The drawn nose of a vehicle pitched up (γ > 0 tips thrust forward, nose down in z-down
        // terms) points where the reflected body x axis goes.
        let nose = q * Vector3::new(1.0, 0.0, 0.0);
        let want = m * (r * Vector3::new(1.0, 0.0, 0.0));
        assert!((nose - want).amax() < 1e-6);
    }
}
