//! Traces: one MCAP file per run (DESIGN.md, "Traces"), and what reads them back.
//!
//! Layout of a trace, in file order:
//! - metadata `idcfd.run`: `seed`, `engine_version`, `scenario_name`, `until_ns`; the attachment
//!   `scenario.ron` (the scenario text): enough to replay the run from the trace alone;
//! - in zstd chunks of [`CHUNK_BYTES`], flushed to the file as they fill:
//!   - `/idcfd/events` (encoding `idcfd-event-v1`, no schema): one message per delivered event,
//!     `[kind length u8][kind][record]`, the record being exactly the canonical bytes the
//!     fingerprint hashes (time ns u64, lane u8, seq u64, target u32, then the event's own
//!     encoding, little-endian); log time = event time, sequence = event index (mod 2³²);
//!   - `/idcfd/checkpoints` (JSON): `{index, time_s, fingerprint}` every [`CHECKPOINT_EVERY`] events;
//!   - Foxglove topics (JSON, `jsonschema` schemas with the well-known names, copied in
//!     `tools/schemas/foxglove/`): `/tf` (`foxglove.FrameTransforms`, world → `airship_{id}`),
//!     `/scene` (`foxglove.SceneUpdate`: airships, threat discs, the leaders' planned paths),
//!     `/log` (`foxglove.Log`: faults, detections, re-attachments, losses, re-plans);
//!   - per vehicle `/airship/{id}/state` (`idcfd.AirshipState`) and `/airship/{id}/detector`
//!     (`idcfd.DetectorState`): scalar fields for plots, every T_s;
//! - metadata `idcfd.result`: `events`, `sim_time_s`, `fingerprint`, `status` (`ok` or
//!   `aborted: reason`), then the summary section.
//!
//! Frames: Foxglove's `world` has z up; a vehicle at (x, y, z down) is drawn at (x, y, −z) (a
//! reflection, so that the top view matches the x–y plots). Writing a trace does not touch the
//! simulation: the recorder only reads what is delivered, and the state topics are written between
//! `run_until` slices, which deliver the same events in the same order as one call.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{Seek, Write};
use std::path::Path;

use anyhow::{Context as _, Result, bail};
use engine::{Delivery, Event, Recorder, RunError, SimTime};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use models::plant::Status;
use models::{Built, Ev, World, lanes};
use serde_json::{Value, json};

use crate::exit::BadInput;

/// The private event log's topic.
pub const EVENT_TOPIC: &str = "/idcfd/events";
/// Its message encoding.
pub const EVENT_ENCODING: &str = "idcfd-event-v1";
/// Uncompressed bytes per chunk: a truncated trace loses at most the chunk being written.
pub const CHUNK_BYTES: u64 = 512 * 1024;
/// Events between fingerprint checkpoints.
pub const CHECKPOINT_EVERY: u64 = 10_000;
/// Simulated time between `/tf` and `/scene` frames, ns.
pub const FRAME_NS: u64 = 500_000_000;

const FRAME_TRANSFORMS: &str = include_str!("../schemas/foxglove/FrameTransforms.json");
const SCENE_UPDATE: &str = include_str!("../schemas/foxglove/SceneUpdate.json");
const LOG: &str = include_str!("../schemas/foxglove/Log.json");
const AIRSHIP_STATE: &str = include_str!("../schemas/idcfd/AirshipState.json");
const DETECTOR_STATE: &str = include_str!("../schemas/idcfd/DetectorState.json");

fn stamp(t_ns: u64) -> Value {
    json!({ "sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000 })
}

fn pose(x: f64, y: f64, z: f64) -> Value {
    json!({ "position": { "x": x, "y": y, "z": z }, "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

fn entity(t_ns: u64, id: &str) -> Value {
    json!({
        "timestamp": stamp(t_ns), "frame_id": "world", "id": id, "lifetime": { "sec": 0, "nsec": 0 },
        "frame_locked": false, "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
    })
}

/// Foxglove's log levels.
#[derive(Clone, Copy, Debug)]
enum Level {
    Info = 2,
    Warning = 3,
    Error = 4,
}

/// Writes one run's trace: the event log as a [`Recorder`], the state topics by [`Self::frame`].
pub struct TraceWriter<W: Write + Seek> {
    w: Writer<W>,
    events: u16,
    checkpoints: u16,
    tf: u16,
    scene: u16,
    log: u16,
    state: Vec<u16>,
    detector: Vec<u16>,
    buf: Vec<u8>,
    error: Option<mcap::McapError>,
    /// Vehicle index of each onboard model id, and the paper's ids.
    onboard_of: BTreeMap<u32, u32>,
    ids: Vec<u32>,
    status: Vec<&'static str>,
    next_frame_ns: u64,
    paths_sent: usize,
}

impl<W: Write + Seek> std::fmt::Debug for TraceWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceWriter").field("vehicles", &self.ids.len()).finish_non_exhaustive()
    }
}

impl<W: Write + Seek> TraceWriter<W> {
    /// Starts a trace of `built` (already initialised) from `scenario_text`.
    pub fn start(out: W, built: &Built, scenario_text: &str, until: SimTime) -> Result<TraceWriter<W>> {
        let opts = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(1)
            .chunk_size(Some(CHUNK_BYTES))
            .library(format!("idcfd {}", env!("CARGO_PKG_VERSION")))
            .profile("");
        let mut w = opts.create(out).context("starting the trace")?;
        let meta = BTreeMap::from([
            ("seed".to_owned(), built.seed.to_string()),
            ("engine_version".to_owned(), crate::VERSION.to_owned()),
            ("scenario_name".to_owned(), built.scenario.name.clone()),
            ("until_ns".to_owned(), until.as_ns().to_string()),
        ]);
        w.write_metadata(&Metadata { name: "idcfd.run".to_owned(), metadata: meta })?;
        w.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: "scenario.ron".to_owned(),
            media_type: "text/plain".to_owned(),
            data: std::borrow::Cow::Borrowed(scenario_text.as_bytes()),
        })?;
        let none = BTreeMap::new();
        let events = w.add_channel(0, EVENT_TOPIC, EVENT_ENCODING, &none)?;
        let checkpoints = w.add_channel(0, "/idcfd/checkpoints", "json", &none)?;
        let schema =
            |w: &mut Writer<W>, name: &str, text: &str| w.add_schema(name, "jsonschema", text.as_bytes());
        let tf_s = schema(&mut w, "foxglove.FrameTransforms", FRAME_TRANSFORMS)?;
        let scene_s = schema(&mut w, "foxglove.SceneUpdate", SCENE_UPDATE)?;
        let log_s = schema(&mut w, "foxglove.Log", LOG)?;
        let tf = w.add_channel(tf_s, "/tf", "json", &none)?;
        let scene = w.add_channel(scene_s, "/scene", "json", &none)?;
        let log = w.add_channel(log_s, "/log", "json", &none)?;
        let (mut state, mut detector, mut ids) = (Vec::new(), Vec::new(), Vec::new());
        let mut onboard_of = BTreeMap::new();
        if let Some(p) = built.plant() {
            let state_s = schema(&mut w, "idcfd.AirshipState", AIRSHIP_STATE)?;
            let detector_s = schema(&mut w, "idcfd.DetectorState", DETECTOR_STATE)?;
            for (i, v) in p.vehicles.iter().enumerate() {
                ids.push(v.id);
                state.push(w.add_channel(state_s, &format!("/airship/{}/state", v.id), "json", &none)?);
                detector.push(w.add_channel(
                    detector_s,
                    &format!("/airship/{}/detector", v.id),
                    "json",
                    &none,
                )?);
                if let Some(m) = built.onboard_model_id(i) {
                    onboard_of.insert(m, i as u32);
                }
            }
        }
        let status = vec!["healthy"; ids.len()];
        Ok(TraceWriter {
            w,
            events,
            checkpoints,
            tf,
            scene,
            log,
            state,
            detector,
            buf: Vec::new(),
            error: None,
            onboard_of,
            ids,
            status,
            next_frame_ns: 0,
            paths_sent: 0,
        })
    }

    fn put(&mut self, channel: u16, t_ns: u64, sequence: u32, data: &[u8]) {
        if self.error.is_some() {
            return;
        }
        let header = MessageHeader { channel_id: channel, sequence, log_time: t_ns, publish_time: t_ns };
        if let Err(e) = self.w.write_to_known_channel(&header, data) {
            self.error = Some(e);
        }
    }

    fn put_json(&mut self, channel: u16, t_ns: u64, v: &Value) {
        let text = v.to_string();
        self.put(channel, t_ns, 0, text.as_bytes());
    }

    fn log(&mut self, t_ns: u64, level: Level, name: &str, message: String) {
        let v = json!({ "timestamp": stamp(t_ns), "level": level as u8, "message": message, "name": name, "file": "", "line": 0 });
        self.put_json(self.log, t_ns, &v);
    }

    fn id(&self, i: u32) -> u32 {
        self.ids.get(i as usize).copied().unwrap_or(i + 1)
    }

    /// Writes the state topics of `built` at its current time (every T_s for the scalars, every
    /// [`FRAME_NS`] for `/tf` and `/scene`).
    pub fn frame(&mut self, built: &Built) {
        let t = built.sim.now().as_ns();
        let Some(p) = built.plant() else { return };
        for (i, v) in p.vehicles.iter().enumerate() {
            let s = &v.state;
            let status = match v.status {
                Status::Lost { .. } => "lost",
                Status::Healthy if p.is_faulty(i) => "faulty",
                Status::Healthy => "healthy",
            };
            if status != self.status[i] {
                if status == "lost" {
                    self.log(t, Level::Error, "plant", format!("vehicle {} lost", v.id));
                }
                self.status[i] = status;
            }
            use models::airship::dynamics::{PITCH, ROLL, VX, VY, X, Y, Z};
            let state = json!({
                "timestamp": stamp(t), "x_m": s[X], "y_m": s[Y], "altitude_m": -s[Z],
                "speed_mps": libm::hypot(s[VX], s[VY]), "pitch_deg": s[PITCH].to_degrees(),
                "roll_deg": s[ROLL].to_degrees(), "status": status,
            });
            self.put_json(self.state[i], t, &state);
            if let Some(d) = built.onboard(i).and_then(|o| o.detectors.as_ref()) {
                let tm = d.telemetry;
                let threshold = match &built.scenario.world {
                    World::Airships(w) => {
                        w.detection.as_ref().and_then(|(s, _)| s.dafd.and_then(|a| a.threshold_m))
                    }
                    World::Phold(_) => None,
                };
                let det = json!({
                    "timestamp": stamp(t),
                    "dafd_residual_m": tm.dafd_residual_m, "dafd_threshold_m": threshold,
                    "own_inside": tm.own_test.map(|e| e.k), "own_samples": tm.own_test.map(|e| e.n),
                    "own_ns": tm.own_test.map(|e| e.ns), "own_nu_deg": tm.own_test.map(|e| e.nu_rad.to_degrees()),
                    "own_changed": tm.own_test.map(|e| e.changed),
                    "k_inside": tm.k_test.map(|e| e.k), "k_samples": tm.k_test.map(|e| e.n),
                    "k_ns": tm.k_test.map(|e| e.ns), "k_changed": tm.k_test.map(|e| e.changed),
                    "f": tm.f,
                });
                self.put_json(self.detector[i], t, &det);
            }
        }
        if t < self.next_frame_ns {
            return;
        }
        self.next_frame_ns = t + FRAME_NS;
        use models::airship::dynamics::{X, Y, Z};
        let transforms: Vec<Value> = p
            .vehicles
            .iter()
            .map(|v| {
                json!({
                    "timestamp": stamp(t), "parent_frame_id": "world", "child_frame_id": format!("airship_{}", v.id),
                    "translation": { "x": v.state[X], "y": v.state[Y], "z": -v.state[Z] },
                    "rotation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 },
                })
            })
            .collect();
        self.put_json(self.tf, t, &json!({ "transforms": transforms }));
        let mut entities = Vec::new();
        for (i, v) in p.vehicles.iter().enumerate() {
            let color = match self.status[i] {
                "lost" => json!({ "r": 0.5, "g": 0.5, "b": 0.5, "a": 1.0 }),
                "faulty" => json!({ "r": 1.0, "g": 0.5, "b": 0.0, "a": 1.0 }),
                _ => json!({ "r": 0.2, "g": 0.4, "b": 1.0, "a": 1.0 }),
            };
            let mut e = entity(t, &format!("airship_{}", v.id));
            e["spheres"] = json!([{ "pose": pose(v.state[X], v.state[Y], -v.state[Z]), "size": { "x": 1.2, "y": 1.2, "z": 0.6 }, "color": color }]);
            e["texts"] = json!([{ "pose": pose(v.state[X], v.state[Y], -v.state[Z] + 1.0), "billboard": true, "font_size": 14.0, "scale_invariant": true, "color": { "r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0 }, "text": v.id.to_string() }]);
            entities.push(e);
        }
        if let World::Airships(w) = &built.scenario.world {
            for (k, th) in w.threats.iter().enumerate() {
                if th.at.as_ns() <= t {
                    let mut e = entity(t, &format!("threat_{k}"));
                    let d = 2.0 * th.threat.radius_m;
                    e["cylinders"] = json!([{ "pose": pose(th.threat.centre.re, th.threat.centre.im, 0.05), "size": { "x": d, "y": d, "z": 0.1 }, "bottom_scale": 1.0, "top_scale": 1.0, "color": { "r": 1.0, "g": 0.1, "b": 0.1, "a": 0.4 } }]);
                    entities.push(e);
                }
            }
        }
        // The mission's threat zones, coloured by what they hold (red: unit, orange: decoy,
        // grey: empty).
        if let Some(m) = built.mission() {
            for (k, (c, r)) in m.world.zones.iter().enumerate() {
                let color = match m.world.game.configs[m.truth][k] {
                    models::mission::game::Content::Unit => json!({ "r": 1.0, "g": 0.1, "b": 0.1, "a": 0.4 }),
                    models::mission::game::Content::Decoy => {
                        json!({ "r": 1.0, "g": 0.6, "b": 0.0, "a": 0.4 })
                    }
                    models::mission::game::Content::Empty => {
                        json!({ "r": 0.6, "g": 0.6, "b": 0.6, "a": 0.3 })
                    }
                };
                let mut e = entity(t, &format!("threat_zone_{k}"));
                e["cylinders"] = json!([{ "pose": pose(c[0], c[1], 0.05), "size": { "x": 2.0 * r, "y": 2.0 * r, "z": 0.1 }, "bottom_scale": 1.0, "top_scale": 1.0, "color": color }]);
                entities.push(e);
            }
        }
        // The leaders' planned paths: at the first frame and after every re-plan or mission
        // decision.
        let replans: usize =
            (0..p.vehicles.len()).filter_map(|i| built.onboard(i)).map(|o| o.replans.len()).sum::<usize>()
                + built.mission().map_or(0, |m| m.decisions.len());
        if self.paths_sent == 0 || replans + 1 != self.paths_sent {
            self.paths_sent = replans + 1;
            for (i, v) in p.vehicles.iter().enumerate() {
                let Some(models::formation::Role::Leader(r)) = built.onboard(i).map(|o| &o.role) else {
                    continue;
                };
                let points: Vec<Value> = match r {
                    models::reference::Reference::Ph(ph) => ph
                        .path
                        .sample(2.0)
                        .iter()
                        .map(|c| json!({ "x": c.re, "y": c.im, "z": -v.z_ref_m }))
                        .collect(),
                    models::reference::Reference::Polyline(_) => Vec::new(),
                };
                let mut e = entity(t, &format!("path_{}", v.id));
                e["lines"] = json!([{ "type": 0, "pose": pose(0.0, 0.0, 0.0), "thickness": 2.0, "scale_invariant": true, "points": points, "color": { "r": 0.1, "g": 0.8, "b": 0.2, "a": 1.0 }, "colors": [], "indices": [] }]);
                entities.push(e);
            }
        }
        self.put_json(self.scene, t, &json!({ "deletions": [], "entities": entities }));
    }

    /// Closes the trace with the run's outcome.
    pub fn finish(mut self, built: &Built, outcome: &Result<(), RunError>) -> Result<()> {
        let t = built.sim.now().as_ns();
        let status = match outcome {
            Ok(()) => "ok".to_owned(),
            Err(e) => {
                self.log(t, Level::Error, "engine", format!("run aborted: {e}"));
                format!("aborted: {e}")
            }
        };
        if let Some(e) = self.error.take() {
            return Err(e).context("writing the trace");
        }
        let stats = built.sim.stats();
        let meta = BTreeMap::from([
            ("events".to_owned(), stats.delivered.to_string()),
            ("sim_time_s".to_owned(), stats.now.as_secs_f64().to_string()),
            ("fingerprint".to_owned(), built.sim.fingerprint().to_string()),
            ("status".to_owned(), status),
        ]);
        self.w.write_metadata(&Metadata { name: "idcfd.result".to_owned(), metadata: meta })?;
        self.w.finish().context("finishing the trace")?;
        Ok(())
    }
}

impl<W: Write + Seek> Recorder<Ev> for TraceWriter<W> {
    fn record(&mut self, d: &Delivery<'_, Ev>) {
        let kind = d.event.kind();
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        buf.push(kind.len() as u8);
        buf.extend_from_slice(kind.as_bytes());
        buf.extend_from_slice(d.record);
        let t = d.at.as_ns();
        self.put(self.events, t, d.index as u32, &buf);
        self.buf = buf;
        if d.index.is_multiple_of(CHECKPOINT_EVERY) {
            let v = json!({ "index": d.index, "time_s": d.at.as_secs_f64(), "fingerprint": d.fingerprint.to_string() });
            self.put_json(self.checkpoints, t, &v);
        }
        match d.event {
            Ev::Alarm(a) if self.onboard_of.get(&d.to.0) == Some(&a.monitor) => {
                let msg = format!(
                    "{}: vehicle {} flags vehicle {}",
                    a.detector.name(),
                    self.id(a.monitor),
                    self.id(a.suspect)
                );
                self.log(t, Level::Warning, "detection", msg);
            }
            Ev::Reattached(r) => {
                let to = r.to.map_or("leads the formation".to_owned(), |l| {
                    format!("follows vehicle {} at {:.1} m", self.id(l), r.range_m)
                });
                let msg = format!("vehicle {} {to}", self.id(r.vehicle));
                self.log(t, Level::Info, "reconfiguration", msg);
            }
            Ev::FaultOnset { fault } => self.log(t, Level::Warning, "fault", format!("fault {fault} begins")),
            Ev::Replanned { vehicle, threat, detoured, ok } => {
                let msg = format!(
                    "vehicle {} re-planned around threat {threat} (detour: {detoured}, flyable: {ok})",
                    self.id(*vehicle)
                );
                self.log(t, Level::Info, "decision", msg);
            }
            Ev::RunAborted(c) => {
                let msg = format!("run aborted: vehicle {}: non-finite {}", c.vehicle, c.field);
                self.log(t, Level::Error, "engine", msg);
            }
            Ev::Hit { vehicle } => {
                let msg = format!("vehicle {} hit: body damage, buoyancy lost", self.id(*vehicle));
                self.log(t, Level::Warning, "mission", msg);
            }
            Ev::Route(r) if r.lead => {
                let msg = format!("vehicle {} leads a sub-formation", self.id(r.vehicle));
                self.log(t, Level::Info, "mission", msg);
            }
            Ev::Engage { group, lost } => {
                let msg = format!("group {group} engaged: {lost} vehicle(s) hit");
                self.log(t, Level::Warning, "mission", msg);
            }
            Ev::Alarm(_)
            | Ev::Route(_)
            | Ev::Epoch { .. }
            | Ev::ScriptedHit { .. }
            | Ev::Detached { .. }
            | Ev::Phold
            | Ev::Step
            | Ev::Sample
            | Ev::Measured(_)
            | Ev::ControlTick
            | Ev::DetectTick
            | Ev::Command { .. }
            | Ev::Send(_)
            | Ev::Deliver(_)
            | Ev::ThreatAppears { .. } => {}
        }
    }
}

/// Runs `built` to `end`, writing its trace to `path`. The run's own error (an abort) is returned
/// beside the trace's: the trace is closed cleanly either way.
pub fn run_traced(
    built: &mut Built,
    scenario_text: &str,
    end: SimTime,
    path: &Path,
) -> Result<Result<(), RunError>> {
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut tw = TraceWriter::start(std::io::BufWriter::new(file), built, scenario_text, end)?;
    let step = match &built.scenario.world {
        World::Airships(w) => w.sample,
        World::Phold(_) => engine::SimDuration::from_ns(FRAME_NS),
    };
    tw.frame(built);
    let mut outcome = Ok(());
    while built.sim.now() < end {
        let next = built.sim.now().checked_add(step).map_or(end, |t| t.min(end));
        match built.sim.run_until(next, &mut tw) {
            Ok(_) => tw.frame(built),
            Err(e) => {
                outcome = Err(e);
                break;
            }
        }
        if built.sim.stats().stopped {
            break;
        }
    }
    tw.finish(built, &outcome)?;
    Ok(outcome)
}

/// One logged event.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoggedEvent {
    /// Index among the run's delivered events.
    pub index: u64,
    /// Kind (the `Event::kind` name).
    pub kind: String,
    /// The canonical record (header, then payload).
    pub record: Vec<u8>,
}

const HEADER_BYTES: usize = 8 + 1 + 8 + 4;

impl LoggedEvent {
    fn u64_at(&self, at: usize) -> u64 {
        self.record.get(at..at + 8).map_or(0, |b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8])))
    }
    /// Delivery time, ns.
    pub fn time_ns(&self) -> u64 {
        self.u64_at(0)
    }
    /// Lane.
    pub fn lane(&self) -> u8 {
        self.record.get(8).copied().unwrap_or(0)
    }
    /// Global sequence number.
    pub fn seq(&self) -> u64 {
        self.u64_at(9)
    }
    /// Target model id.
    pub fn target(&self) -> u32 {
        self.record.get(17..21).map_or(0, |b| u32::from_le_bytes(b.try_into().unwrap_or([0; 4])))
    }
    /// The event's own bytes.
    pub fn payload(&self) -> &[u8] {
        self.record.get(HEADER_BYTES..).unwrap_or(&[])
    }
}

/// What a trace holds, read up to its end or its first damage.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// `idcfd.run` metadata.
    pub run: BTreeMap<String, String>,
    /// `idcfd.result` metadata, if the trace was finished.
    pub result: Option<BTreeMap<String, String>>,
    /// The scenario text.
    pub scenario_text: Option<String>,
    /// The event log, in order.
    pub events: Vec<LoggedEvent>,
    /// JSON messages of the other topics: (topic, log time ns, value).
    pub messages: Vec<(String, u64, Value)>,
    /// Why reading stopped early, if it did.
    pub damage: Option<String>,
}

/// The largest record, or chunk once decompressed, a trace may hold, bytes: a corrupt length
/// field then fails as a typed error instead of asking for an impossible allocation.
pub const RECORD_BYTES_MAX: usize = 64 << 20;

/// Reads a trace's bytes; `with_messages` also keeps the JSON topics (for plots). Reading stops
/// at the first damaged record (`damage` says why): chunk CRCs are checked before their records
/// are used, record and chunk lengths are bounded by [`RECORD_BYTES_MAX`], and a file that reads
/// to its end has its data and summary CRCs checked too.
pub fn read_trace(bytes: &[u8], with_messages: bool) -> Trace {
    use mcap::records::Record;
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let mut t = Trace::default();
    let options = LinearReaderOptions::default()
        .with_skip_end_magic(true)
        .with_validate_chunk_crcs(true)
        .with_prevalidate_chunk_crcs(true)
        .with_record_length_limit(RECORD_BYTES_MAX);
    let mut reader = LinearReader::new_with_options(options);
    let mut rest = bytes;
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let len = need.min(rest.len());
                reader.insert(len).copy_from_slice(&rest[..len]);
                reader.notify_read(len);
                rest = &rest[len..];
                continue;
            }
            Ok(LinearReadEvent::Record { data, opcode }) => (opcode, data),
            Err(e) => {
                t.damage = Some(e.to_string());
                break;
            }
        };
        // mcap 0.26's attachment parser slices before checking the record is long enough (found
        // by tools/fuzz.sh): check that first.
        if opcode == 0x09 && !attachment_fits(data) {
            t.damage = Some("an attachment record shorter than its own fields".to_owned());
            break;
        }
        let rec = match mcap::parse_record(opcode, data) {
            Ok(r) => r,
            Err(e) => {
                t.damage = Some(e.to_string());
                break;
            }
        };
        match rec {
            Record::Metadata(m) if m.name == "idcfd.run" => t.run = m.metadata,
            Record::Metadata(m) if m.name == "idcfd.result" => t.result = Some(m.metadata),
            Record::Attachment { header, data, .. } if header.name == "scenario.ron" => {
                t.scenario_text = Some(String::from_utf8_lossy(&data).into_owned());
            }
            Record::Channel(c) => {
                topics.insert(c.id, c.topic);
            }
            Record::Message { header, data } => {
                let topic = topics.get(&header.channel_id).map_or("", String::as_str);
                if topic == EVENT_TOPIC {
                    let k = data.first().copied().unwrap_or(0) as usize;
                    let (Some(kind), Some(record)) = (data.get(1..1 + k), data.get(1 + k..)) else {
                        t.damage = Some(format!("event {} is malformed", t.events.len()));
                        break;
                    };
                    if record.len() < HEADER_BYTES {
                        t.damage = Some(format!("event {} is shorter than its header", t.events.len()));
                        break;
                    }
                    t.events.push(LoggedEvent {
                        index: t.events.len() as u64,
                        kind: String::from_utf8_lossy(kind).into_owned(),
                        record: record.to_vec(),
                    });
                } else if with_messages
                    && !topic.is_empty()
                    && let Ok(v) = serde_json::from_slice::<Value>(&data)
                {
                    t.messages.push((topic.to_owned(), header.log_time, v));
                }
            }
            Record::Metadata(_)
            | Record::Attachment { .. }
            | Record::Header(_)
            | Record::Footer(_)
            | Record::Schema { .. }
            | Record::Chunk { .. }
            | Record::MessageIndex(_)
            | Record::ChunkIndex(_)
            | Record::AttachmentIndex(_)
            | Record::Statistics(_)
            | Record::MetadataIndex(_)
            | Record::SummaryOffset(_)
            | Record::DataEnd(_)
            | Record::Unknown { .. } => {}
        }
    }
    if t.damage.is_none() {
        t.damage = check_section_crcs(bytes);
    }
    t
}

/// Whether an attachment record's body holds its fixed fields, two strings, the data length and
/// the CRC (what `mcap::parse_record` assumes without checking).
fn attachment_fits(body: &[u8]) -> bool {
    let u32_at =
        |at: usize| body.get(at..at + 4).map(|b| u32::from_le_bytes(b.try_into().unwrap_or([0; 4])) as usize);
    let Some(name) = u32_at(16) else { return false };
    let Some(media_at) = 20usize.checked_add(name) else { return false };
    let Some(media) = u32_at(media_at) else { return false };
    let header = media_at.saturating_add(4).saturating_add(media).saturating_add(8);
    body.len() >= header.saturating_add(4)
}

/// Checks the CRCs of the data section (the `DataEnd` record) and of the summary section (the
/// footer): the chunk CRCs cover the events, these cover everything else, so that no single-bit
/// flip anywhere goes unnoticed. Returns what is wrong, if anything.
pub fn check_section_crcs(bytes: &[u8]) -> Option<String> {
    const MAGIC: usize = 8;
    const FOOTER: usize = 1 + 8 + 20;
    const DATA_END: usize = 1 + 8 + 4;
    let u64_at =
        |at: usize| bytes.get(at..at + 8).map(|b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
    let u32_at =
        |at: usize| bytes.get(at..at + 4).map(|b| u32::from_le_bytes(b.try_into().unwrap_or([0; 4])));
    let Some(foot) = bytes.len().checked_sub(MAGIC + FOOTER) else { return Some("no footer".to_owned()) };
    if bytes[foot] != 0x02 {
        return Some(format!("no footer record at byte {foot}"));
    }
    let (Some(summary_start), Some(summary_crc)) = (u64_at(foot + 9), u32_at(foot + 25)) else {
        return Some("a truncated footer".to_owned());
    };
    let data_end_stop = if summary_start == 0 { foot } else { summary_start as usize };
    let Some(de) = data_end_stop.checked_sub(DATA_END).filter(|&d| d < bytes.len() && bytes[d] == 0x0F)
    else {
        return Some(format!("no data end record before byte {data_end_stop}"));
    };
    let data_crc = u32_at(de + 9).unwrap_or(0);
    if data_crc != 0 && crc32fast::hash(&bytes[..de]) != data_crc {
        return Some("the data section's CRC does not match".to_owned());
    }
    if summary_start != 0 && summary_crc != 0 {
        let end = foot + 1 + 8 + 16;
        let Some(section) = bytes.get(summary_start as usize..end) else {
            return Some(format!("the summary start {summary_start} lies outside the file"));
        };
        if crc32fast::hash(section) != summary_crc {
            return Some("the summary section's CRC does not match".to_owned());
        }
    }
    None
}

/// Reads a trace file, refusing what is not one.
pub fn load_trace(path: &Path, with_messages: bool) -> Result<Trace> {
    let bytes = std::fs::read(path).map_err(|e| BadInput(format!("{}: cannot read: {e}", path.display())))?;
    let t = read_trace(&bytes, with_messages);
    if t.run.is_empty() && t.events.is_empty() {
        let why = t.damage.unwrap_or_else(|| "no idcfd run metadata".to_owned());
        bail!(BadInput(format!("{}: not an idcfd trace: {why}", path.display())));
    }
    Ok(t)
}

/// The first difference between two event logs: a report and its index, or None.
pub fn first_divergence(
    expected: &[LoggedEvent],
    found: &[LoggedEvent],
    name_of: &dyn Fn(u32) -> String,
) -> Option<String> {
    let n = expected.len().min(found.len());
    let i = (0..n).find(|&i| expected[i].record != found[i].record || expected[i].kind != found[i].kind);
    let describe = |e: &LoggedEvent| {
        format!(
            "seq {}, t={:.9} s, lane {}, target {} ({}), kind {}",
            e.seq(),
            e.time_ns() as f64 * 1e-9,
            lanes::name(engine::Lane(e.lane())),
            e.target(),
            name_of(e.target()),
            e.kind
        )
    };
    match i {
        Some(i) => {
            let (a, b) = (&expected[i], &found[i]);
            let mut fields = Vec::new();
            for (name, x, y) in [
                ("time_ns", a.time_ns(), b.time_ns()),
                ("lane", u64::from(a.lane()), u64::from(b.lane())),
                ("seq", a.seq(), b.seq()),
                ("target", u64::from(a.target()), u64::from(b.target())),
            ] {
                if x != y {
                    fields.push(format!("{name}: expected {x}, found {y}"));
                }
            }
            if a.kind != b.kind {
                fields.push(format!("kind: expected {}, found {}", a.kind, b.kind));
            }
            let (pa, pb) = (a.payload(), b.payload());
            if let Some(k) = (0..pa.len().min(pb.len())).find(|&k| pa[k] != pb[k]) {
                fields.push(format!("payload byte {k}: expected 0x{:02x}, found 0x{:02x}", pa[k], pb[k]));
            } else if pa.len() != pb.len() {
                fields.push(format!("payload length: expected {}, found {}", pa.len(), pb.len()));
            }
            Some(format!(
                "first divergent event: index {i}\n  expected: {}\n  found:    {}\n  differs: {}\n  expected payload: {}\n  found payload:    {}",
                describe(a),
                describe(b),
                fields.join("; "),
                hex(pa),
                hex(pb)
            ))
        }
        None if expected.len() != found.len() => {
            let (longer, which) =
                if expected.len() > found.len() { (expected, "missing from") } else { (found, "extra in") };
            Some(format!(
                "first divergent event: index {n} ({} the second log)\n  {}",
                which,
                describe(&longer[n])
            ))
        }
        None => None,
    }
}

fn hex(b: &[u8]) -> String {
    let mut s = String::new();
    for x in b.iter().take(64) {
        let _ = write!(s, "{x:02x}");
    }
    if b.len() > 64 {
        s.push('…');
    }
    s
}

/// Records every delivered event of a re-simulation.
#[derive(Debug, Default)]
struct Collect(Vec<LoggedEvent>);

impl Recorder<Ev> for Collect {
    fn record(&mut self, d: &Delivery<'_, Ev>) {
        self.0.push(LoggedEvent {
            index: d.index,
            kind: d.event.kind().to_owned(),
            record: d.record.to_vec(),
        });
    }
}

/// `idcfd replay`: re-simulates a trace and compares event by event. Ok(report) when identical;
/// an error with the divergence (exit 5) or the damage (exit 3) otherwise.
pub fn replay(path: &Path, force: bool) -> Result<String> {
    let t = load_trace(path, false)?;
    let name = path.display().to_string();
    let version = t.run.get("engine_version").cloned().unwrap_or_default();
    if version != crate::VERSION && !force {
        bail!(BadInput(format!(
            "{name}: recorded by idcfd {version}, this is idcfd {}: its events may differ for that reason alone (--force replays anyway)",
            crate::VERSION
        )));
    }
    let text =
        t.scenario_text.clone().ok_or_else(|| BadInput(format!("{name}: no scenario.ron attachment")))?;
    let seed: u64 = t
        .run
        .get("seed")
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| BadInput(format!("{name}: idcfd.run metadata has no seed")))?;
    let scenario_name = t.run.get("scenario_name").cloned().unwrap_or_default();
    let scenario = models::Scenario::parse(&text, &format!("{name}:scenario.ron"))?;
    let mut built = Built::new(&scenario, seed)?;
    let end = t.run.get("until_ns").and_then(|s| s.parse().ok()).map_or(built.end(), SimTime::from_ns);
    let mut found = Collect::default();
    // The run may end in an abort: that is part of what is compared.
    let _ = built.sim.run_until(end, &mut found);
    let names = |id: u32| built.sim.name(engine::ModelId(id)).unwrap_or("?").to_owned();
    if let Some(d) = &t.damage {
        // Compare what could be read, then report the damage.
        if let Some(report) =
            first_divergence(&t.events, &found.0[..t.events.len().min(found.0.len())], &names)
        {
            bail!(crate::exit::Diverged(format!("replay diverged ({scenario_name}, seed {seed})\n{report}")));
        }
        bail!(BadInput(format!(
            "{name}: read {} events, identical to the re-simulation, then the trace is damaged: {d}",
            t.events.len()
        )));
    }
    if let Some(report) = first_divergence(&t.events, &found.0, &names) {
        bail!(crate::exit::Diverged(format!("replay diverged ({scenario_name}, seed {seed})\n{report}")));
    }
    let fp = built.sim.fingerprint().to_string();
    if let Some(recorded) = t.result.as_ref().and_then(|r| r.get("fingerprint"))
        && *recorded != fp
    {
        bail!(crate::exit::Diverged(format!(
            "replay diverged: every event matches but the final fingerprint is {fp}, the trace says {recorded}"
        )));
    }
    Ok(format!("replay identical: events={} fingerprint={fp}", found.0.len()))
}

/// `idcfd diff`: the first divergent event of two traces.
pub fn diff(a: &Path, b: &Path) -> Result<String> {
    let (ta, tb) = (load_trace(a, false)?, load_trace(b, false)?);
    for (p, t) in [(a, &ta), (b, &tb)] {
        if let Some(d) = &t.damage {
            bail!(BadInput(format!(
                "{}: read {} events, then the trace is damaged: {d}",
                p.display(),
                t.events.len()
            )));
        }
    }
    let names = |id: u32| format!("model {id}");
    match first_divergence(&ta.events, &tb.events, &names) {
        Some(report) => {
            bail!(crate::exit::Diverged(format!("{} and {} diverge\n{report}", a.display(), b.display())))
        }
        None => Ok(format!("diff identical: events={}", ta.events.len())),
    }
}
