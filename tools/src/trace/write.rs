//! Writing a trace: the MCAP writer, a [`Recorder`] of the event log (with its checkpoints and
//! the `/log` lines of notable events), and the state topics written between `run_until`
//! slices by [`TraceWriter::frame`].
//!
//! Writing a trace does not touch the simulation: the recorder only reads what is delivered, and
//! the state topics are written between `run_until` slices, which deliver the same events in the
//! same order as one call. Message order within an instant is fixed (per vehicle: its log line,
//! state, detector; then `/tf`, then `/scene`), so a trace is a function of (scenario, seed).

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

use anyhow::{Context as _, Result};
use engine::{Delivery, Event, Recorder, RunError, SimTime};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use models::formation::Role;
use models::plant::{PlantCore, Status};
use models::reference::Reference;
use models::{Built, Ev, World};
use serde_json::{Value, json};

use super::format::{
    CHECKPOINT_EVERY, CHECKPOINT_TOPIC, CHUNK_BYTES, EVENT_ENCODING, EVENT_TOPIC, FRAME_NS, RESULT_METADATA,
    RUN_METADATA, SCENARIO_ATTACHMENT,
};
use super::foxglove::{self, Level};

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
        w.write_metadata(&Metadata { name: RUN_METADATA.to_owned(), metadata: meta })?;
        w.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: SCENARIO_ATTACHMENT.to_owned(),
            media_type: "text/plain".to_owned(),
            data: std::borrow::Cow::Borrowed(scenario_text.as_bytes()),
        })?;
        let none = BTreeMap::new();
        let events = w.add_channel(0, EVENT_TOPIC, EVENT_ENCODING, &none)?;
        let checkpoints = w.add_channel(0, CHECKPOINT_TOPIC, "json", &none)?;
        let schema =
            |w: &mut Writer<W>, name: &str, text: &str| w.add_schema(name, "jsonschema", text.as_bytes());
        let tf_s = schema(&mut w, "foxglove.FrameTransforms", foxglove::FRAME_TRANSFORMS)?;
        let scene_s = schema(&mut w, "foxglove.SceneUpdate", foxglove::SCENE_UPDATE)?;
        let log_s = schema(&mut w, "foxglove.Log", foxglove::LOG)?;
        let tf = w.add_channel(tf_s, "/tf", "json", &none)?;
        let scene = w.add_channel(scene_s, "/scene", "json", &none)?;
        let log = w.add_channel(log_s, "/log", "json", &none)?;
        let (mut state, mut detector, mut ids) = (Vec::new(), Vec::new(), Vec::new());
        let mut onboard_of = BTreeMap::new();
        if let Some(p) = built.plant() {
            let state_s = schema(&mut w, "idcfd.AirshipState", foxglove::AIRSHIP_STATE)?;
            let detector_s = schema(&mut w, "idcfd.DetectorState", foxglove::DETECTOR_STATE)?;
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
        self.put_json(self.log, t_ns, &foxglove::log_message(t_ns, level, name, message));
    }

    fn id(&self, i: u32) -> u32 {
        self.ids.get(i as usize).copied().unwrap_or(i + 1)
    }

    /// Writes the state topics of `built` at its current time (every T_s for the scalars, every
    /// [`FRAME_NS`] for `/tf` and `/scene`).
    pub fn frame(&mut self, built: &Built) {
        let t = built.sim.now().as_ns();
        let Some(plant) = built.plant() else { return };
        self.vehicle_topics(built, plant, t);
        if t < self.next_frame_ns {
            return;
        }
        self.next_frame_ns = t + FRAME_NS;
        self.put_json(self.tf, t, &foxglove::frame_transforms(t, &plant.vehicles));
        let mut entities: Vec<Value> =
            plant.vehicles.iter().zip(&self.status).map(|(v, s)| foxglove::airship_entity(t, v, s)).collect();
        entities.extend(threat_entities(built, t));
        entities.extend(zone_entities(built, t));
        if self.paths_changed(built, plant) {
            entities.extend(path_entities(built, plant, t));
        }
        self.put_json(self.scene, t, &foxglove::scene_update(entities));
    }

    /// Each vehicle's `/airship/{id}/state` and `/airship/{id}/detector`, and a `/log` line when
    /// it is lost.
    fn vehicle_topics(&mut self, built: &Built, plant: &PlantCore, t: u64) {
        let threshold = dafd_threshold_m(built);
        for (i, v) in plant.vehicles.iter().enumerate() {
            let status = match v.status {
                Status::Lost { .. } => "lost",
                Status::Healthy if plant.is_faulty(i) => "faulty",
                Status::Healthy => "healthy",
            };
            if status != self.status[i] {
                if status == "lost" {
                    self.log(t, Level::Error, "plant", format!("vehicle {} lost", v.id));
                }
                self.status[i] = status;
            }
            self.put_json(self.state[i], t, &foxglove::airship_state(t, v, status));
            if let Some(d) = built.onboard(i).and_then(|o| o.detectors.as_ref()) {
                self.put_json(self.detector[i], t, &foxglove::detector_state(t, &d.telemetry, threshold));
            }
        }
    }

    /// Whether the leaders' planned paths are to be drawn: at the first frame and after every
    /// re-plan or mission decision.
    fn paths_changed(&mut self, built: &Built, plant: &PlantCore) -> bool {
        let replans: usize = (0..plant.vehicles.len())
            .filter_map(|i| built.onboard(i))
            .map(|o| o.replans.len())
            .sum::<usize>()
            + built.mission().map_or(0, |m| m.decisions.len());
        let changed = self.paths_sent == 0 || replans + 1 != self.paths_sent;
        if changed {
            self.paths_sent = replans + 1;
        }
        changed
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
        self.w.write_metadata(&Metadata { name: RESULT_METADATA.to_owned(), metadata: meta })?;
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
        if let Some((level, name, message)) = self.log_line(d) {
            self.log(t, level, name, message);
        }
    }
}

impl<W: Write + Seek> TraceWriter<W> {
    /// The `/log` line of a delivered event worth one (faults, detections seen by their monitor,
    /// re-attachments, re-plans, hits, sub-formations, engagements, aborts): level, name, text.
    fn log_line(&self, d: &Delivery<'_, Ev>) -> Option<(Level, &'static str, String)> {
        match d.event {
            Ev::Alarm(a) if self.onboard_of.get(&d.to.0) == Some(&a.monitor) => {
                let msg = format!(
                    "{}: vehicle {} flags vehicle {}",
                    a.detector.name(),
                    self.id(a.monitor),
                    self.id(a.suspect)
                );
                Some((Level::Warning, "detection", msg))
            }
            Ev::Reattached(r) => {
                let to = r.to.map_or("leads the formation".to_owned(), |l| {
                    format!("follows vehicle {} at {:.1} m", self.id(l), r.range_m)
                });
                let msg = format!("vehicle {} {to}", self.id(r.vehicle));
                Some((Level::Info, "reconfiguration", msg))
            }
            Ev::FaultOnset { fault } => Some((Level::Warning, "fault", format!("fault {fault} begins"))),
            Ev::Replanned { vehicle, threat, detoured, ok } => {
                let msg = format!(
                    "vehicle {} re-planned around threat {threat} (detour: {detoured}, flyable: {ok})",
                    self.id(*vehicle)
                );
                Some((Level::Info, "decision", msg))
            }
            Ev::RunAborted(c) => {
                let msg = format!("run aborted: vehicle {}: non-finite {}", c.vehicle_id, c.field);
                Some((Level::Error, "engine", msg))
            }
            Ev::Hit { vehicle } => {
                let msg = format!("vehicle {} hit: body damage, buoyancy lost", self.id(*vehicle));
                Some((Level::Warning, "mission", msg))
            }
            Ev::Route(r) if r.lead => {
                let msg = format!("vehicle {} leads a sub-formation", self.id(r.vehicle));
                Some((Level::Info, "mission", msg))
            }
            Ev::Engage { group, lost } => {
                let msg = format!("group {group} engaged: {lost} vehicle(s) hit");
                Some((Level::Warning, "mission", msg))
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
            | Ev::ThreatAppears { .. } => None,
        }
    }
}

/// DAFD's threshold in the scenario, if it sets one.
fn dafd_threshold_m(built: &Built) -> Option<f64> {
    match &built.scenario.world {
        World::Airships(w) => w.detection.as_ref().and_then(|(s, _)| s.dafd.and_then(|a| a.threshold_m)),
        World::Phold(_) => None,
    }
}

/// The scenario's threats that have appeared by `t_ns`.
fn threat_entities(built: &Built, t_ns: u64) -> Vec<Value> {
    let World::Airships(w) = &built.scenario.world else { return Vec::new() };
    w.threats
        .iter()
        .enumerate()
        .filter(|(_, th)| th.at.as_ns() <= t_ns)
        .map(|(k, th)| {
            foxglove::threat_entity(t_ns, k, [th.threat.centre.re, th.threat.centre.im], th.threat.radius_m)
        })
        .collect()
}

/// The mission's threat zones, with what each holds in truth.
fn zone_entities(built: &Built, t_ns: u64) -> Vec<Value> {
    let Some(m) = built.mission() else { return Vec::new() };
    m.world
        .zones
        .iter()
        .enumerate()
        .map(|(k, (c, r))| foxglove::zone_entity(t_ns, k, *c, *r, m.world.game.configs[m.truth][k]))
        .collect()
}

/// Every leader's planned path (a PH path sampled every 2 m; a polyline reference draws none).
fn path_entities(built: &Built, plant: &PlantCore, t_ns: u64) -> Vec<Value> {
    plant
        .vehicles
        .iter()
        .enumerate()
        .filter_map(|(i, v)| {
            let Some(Role::Leader(r)) = built.onboard(i).map(|o| &o.role) else { return None };
            let points: Vec<[f64; 2]> = match r {
                Reference::Ph(ph) => ph.path.sample(2.0).iter().map(|c| [c.re, c.im]).collect(),
                Reference::Polyline(_) => Vec::new(),
            };
            Some(foxglove::path_entity(t_ns, v, &points))
        })
        .collect()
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
