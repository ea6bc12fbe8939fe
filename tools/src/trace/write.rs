//! Writing a trace: the MCAP writer, a [`Recorder`] of the event log (in compact batches, with
//! its checkpoints and the `/log` lines of notable events), and the state topics written between
//! `run_until` slices by [`TraceWriter::frame`].
//!
//! Writing a trace does not touch the simulation: the recorder only reads what is delivered, and
//! the state topics are written between `run_until` slices, which deliver the same events in the
//! same order as one call. Message order is fixed (per slice: the event batch, then the loss
//! lines, each vehicle's state and detector, `/tf`, `/scene/paths`, `/scene`), so a trace is a
//! function of (scenario, seed, options).

use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

use anyhow::{Context as _, Result};
use engine::{Delivery, Event, Recorder, RunError, SimTime};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use models::plant::Status as PlantStatus;
use models::{Built, Ev, World};
use serde::Serialize;

use super::events::{BATCH_BYTES, BatchEncoder, EVENT_BATCH_DESCRIPTOR, EVENT_BATCH_SCHEMA};
use super::format::{
    CHECKPOINT_EVERY, CHECKPOINT_TOPIC, CHUNK_BYTES, EVENT_ENCODING, EVENT_TOPIC, EventDetail, PATHS_TOPIC,
    RESULT_METADATA, RUN_METADATA, SCENARIO_ATTACHMENT, SCENE_NS, ZSTD_LEVEL,
};
use super::foxglove::{self, Level, Status};
use super::json::HandJson;
use super::log::{self, Line, LogBook};
use super::scene::Scene;

/// Settings of a trace.
#[derive(Clone, Copy, Debug, Default)]
pub struct TraceOptions {
    /// Simulated time between `/tf` messages, ns; `None`: every sample T_s. Frames fall on
    /// samples, so a period below T_s gives one per sample.
    pub tf_period_ns: Option<u64>,
    /// How much of each payload the event log keeps (`--trace-events`).
    pub events: EventDetail,
}

/// Messages held for one chunk of their own: chunks of one kind of content compress better
/// (binary event records beside JSON cost 10 % of the trace) and cost fewer, larger zstd frames.
#[derive(Debug, Default)]
struct Group {
    data: Vec<u8>,
    messages: Vec<(MessageHeader, usize)>,
}

/// The MCAP writer and its buffers; the first error is kept and reported by `finish`. Messages
/// are grouped by content ([`GROUPS`]: the event log, the per-vehicle scalars, the rest), and
/// each group is written as a chunk of its own once it holds [`CHUNK_BYTES`].
struct Out<W: Write + Seek> {
    w: Writer<W>,
    json: Vec<u8>,
    error: Option<anyhow::Error>,
    /// The group of each channel id.
    group_of: Vec<usize>,
    groups: [Group; GROUPS],
}

/// Groups of messages: the event log, the per-vehicle topics, everything else.
const GROUPS: usize = 3;

impl<W: Write + Seek> Out<W> {
    fn put(&mut self, channel: u16, t_ns: u64, sequence: u32, data: &[u8]) {
        let header = MessageHeader { channel_id: channel, sequence, log_time: t_ns, publish_time: t_ns };
        let k = self.group_of.get(channel as usize).copied().unwrap_or(GROUPS - 1);
        let g = &mut self.groups[k];
        g.messages.push((header, data.len()));
        g.data.extend_from_slice(data);
        if g.data.len() as u64 >= CHUNK_BYTES {
            self.write_group(k);
        }
    }

    /// Writes group `k`'s messages as one chunk.
    fn write_group(&mut self, k: usize) {
        let g = &mut self.groups[k];
        if g.messages.is_empty() {
            return;
        }
        let mut result = self.w.flush();
        let mut at = 0;
        for (header, len) in &g.messages {
            if result.is_ok() {
                result = self.w.write_to_known_channel(header, &g.data[at..at + len]);
            }
            at += len;
        }
        let result = result.and_then(|()| self.w.flush());
        g.messages.clear();
        g.data.clear();
        if let Err(e) = result {
            self.error = self.error.take().or(Some(e.into()));
        }
    }

    fn put_json<T: Serialize>(&mut self, channel: u16, t_ns: u64, msg: &T) {
        let mut json = std::mem::take(&mut self.json);
        json.clear();
        match serde_json::to_writer(&mut json, msg) {
            Ok(()) => self.put(channel, t_ns, 0, &json),
            Err(e) => self.error = self.error.take().or(Some(e.into())),
        }
        self.json = json;
    }

    /// [`Self::put_json`] for the per-sample messages, formatted by `json.rs`.
    fn put_hand<T: HandJson>(&mut self, channel: u16, t_ns: u64, msg: &T) {
        let mut json = std::mem::take(&mut self.json);
        json.clear();
        msg.write_json(&mut json);
        self.put(channel, t_ns, 0, &json);
        self.json = json;
    }

    fn log(&mut self, channel: u16, l: &Line) {
        self.put_json(channel, l.t_ns, &foxglove::log_message(l.t_ns, l.level, l.name, &l.message));
    }
}

/// Writes one run's trace: the event log as a [`Recorder`], the state topics by [`Self::frame`].
pub struct TraceWriter<W: Write + Seek> {
    out: Out<W>,
    events: u16,
    checkpoints: u16,
    tf: u16,
    scene_ch: u16,
    paths_ch: u16,
    log_ch: u16,
    state: Vec<u16>,
    detector: Vec<u16>,
    batch: BatchEncoder,
    batch_first_index: u64,
    message: Vec<u8>,
    lines: Vec<Line>,
    /// Vehicle index of each onboard model id.
    onboard_of: BTreeMap<u32, u32>,
    book: LogBook,
    scene: Scene,
    threshold_m: Option<f64>,
    tf_period_ns: u64,
    next_tf_ns: u64,
    next_scene_ns: u64,
}

impl<W: Write + Seek> std::fmt::Debug for TraceWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceWriter").field("vehicles", &self.scene.ids.len()).finish_non_exhaustive()
    }
}

impl<W: Write + Seek> TraceWriter<W> {
    /// Starts a trace of `built` (already initialised) from `scenario_text`.
    pub fn start(
        out: W,
        built: &Built,
        scenario_text: &str,
        until: SimTime,
        options: TraceOptions,
    ) -> Result<TraceWriter<W>> {
        let opts = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            // zstd on this thread: a worker (1) only overlaps within a chunk, since each chunk's
            // frame is closed before the next starts, and costs its hand-offs (3.5 % more CPU,
            // docs/benchmarks.md, "Traces"); no thread, no question of ordering.
            .compression_threads(0)
            .compression_level(ZSTD_LEVEL)
            // Chunks are cut by `Out::write_group`, one group's messages each.
            .chunk_size(None)
            .library(format!("idcfd {}", env!("CARGO_PKG_VERSION")))
            .profile("");
        let mut w = opts.create(out).context("starting the trace")?;
        let meta = BTreeMap::from([
            ("seed".to_owned(), built.seed.to_string()),
            ("engine_version".to_owned(), crate::VERSION.to_owned()),
            ("scenario_name".to_owned(), built.scenario.name.clone()),
            ("until_ns".to_owned(), until.as_ns().to_string()),
            ("events_detail".to_owned(), options.events.name().to_owned()),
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
        let events_s = w.add_schema(EVENT_BATCH_SCHEMA, "protobuf", EVENT_BATCH_DESCRIPTOR)?;
        let events = w.add_channel(events_s, EVENT_TOPIC, EVENT_ENCODING, &none)?;
        let schema =
            |w: &mut Writer<W>, name: &str, text: &str| w.add_schema(name, "jsonschema", text.as_bytes());
        let checkpoint_s = schema(&mut w, "idcfd.Checkpoint", foxglove::CHECKPOINT)?;
        let checkpoints = w.add_channel(checkpoint_s, CHECKPOINT_TOPIC, "json", &none)?;
        let tf_s = schema(&mut w, "foxglove.FrameTransforms", foxglove::FRAME_TRANSFORMS)?;
        let scene_s = schema(&mut w, "foxglove.SceneUpdate", foxglove::SCENE_UPDATE)?;
        let log_s = schema(&mut w, "foxglove.Log", foxglove::LOG)?;
        let tf = w.add_channel(tf_s, "/tf", "json", &none)?;
        let scene_ch = w.add_channel(scene_s, "/scene", "json", &none)?;
        let paths_ch = w.add_channel(scene_s, PATHS_TOPIC, "json", &none)?;
        let log_ch = w.add_channel(log_s, "/log", "json", &none)?;
        let (mut state, mut detector) = (Vec::new(), Vec::new());
        let mut onboard_of = BTreeMap::new();
        if let Some(p) = built.plant() {
            let state_s = schema(&mut w, "idcfd.AirshipState", foxglove::AIRSHIP_STATE)?;
            let detector_s = schema(&mut w, "idcfd.DetectorState", foxglove::DETECTOR_STATE)?;
            for (i, v) in p.vehicles.iter().enumerate() {
                state.push(w.add_channel(state_s, &format!("/airship/{}/state", v.id), "json", &none)?);
                let topic = format!("/airship/{}/detector", v.id);
                detector.push(w.add_channel(detector_s, &topic, "json", &none)?);
                if let Some(m) = built.onboard_model_id(i) {
                    onboard_of.insert(m, i as u32);
                }
            }
        }
        let mut group_of = vec![GROUPS - 1; usize::from(log_ch) + 1];
        group_of[usize::from(events)] = 0;
        for &c in state.iter().chain(&detector) {
            group_of.resize(group_of.len().max(usize::from(c) + 1), GROUPS - 1);
            group_of[usize::from(c)] = 1;
        }
        let sample_ns = match &built.scenario.world {
            World::Airships(w) => w.sample.as_ns(),
            World::Phold(_) => SCENE_NS,
        };
        Ok(TraceWriter {
            out: Out { w, json: Vec::with_capacity(4096), error: None, group_of, groups: Default::default() },
            events,
            checkpoints,
            tf,
            scene_ch,
            paths_ch,
            log_ch,
            state,
            detector,
            batch: BatchEncoder::new(options.events),
            batch_first_index: 0,
            message: Vec::with_capacity(BATCH_BYTES + 16),
            lines: Vec::new(),
            onboard_of,
            book: LogBook::new(built.plant()),
            scene: Scene::new(built.plant()),
            threshold_m: dafd_threshold_m(built),
            tf_period_ns: options.tf_period_ns.unwrap_or(sample_ns).max(1),
            next_tf_ns: 0,
            next_scene_ns: 0,
        })
    }

    /// Writes the batch of events delivered since the last one, if any.
    fn flush_events(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let t = self.batch.first_time_ns();
        self.batch.finish_into(&mut self.message);
        self.out.put(self.events, t, self.batch_first_index as u32, &self.message);
    }

    /// Writes the state topics of `built` at its current time: each vehicle's state and detector
    /// every T_s, `/tf` every `tf_period_ns`, `/scene` every [`SCENE_NS`], `/scene/paths` when
    /// the paths change, and a `/log` line for each vehicle lost since the last call.
    pub fn frame(&mut self, built: &Built) {
        self.flush_events();
        let t = built.sim.now().as_ns();
        let Some(plant) = built.plant() else { return };
        for (i, s) in Scene::statuses(plant).enumerate() {
            if s != self.scene.status[i] {
                if let (Status::Lost, PlantStatus::Lost { at_s }) = (s, plant.vehicles[i].status) {
                    self.out.log(self.log_ch, &LogBook::loss(&self.scene, i as u32, at_s));
                    self.scene.path_events += 1;
                }
                self.scene.status[i] = s;
            }
        }
        for (i, v) in plant.vehicles.iter().enumerate() {
            let status = self.scene.status[i].name();
            self.out.put_hand(self.state[i], t, &foxglove::airship_state(t, v, status));
            if let Some(d) = built.onboard(i).and_then(|o| o.detectors.as_ref()) {
                let msg = foxglove::detector_state(t, &d.evidence.telemetry, self.threshold_m);
                self.out.put_hand(self.detector[i], t, &msg);
            }
        }
        if t >= self.next_tf_ns {
            self.next_tf_ns = t.saturating_add(self.tf_period_ns);
            let transforms: Vec<foxglove::FrameTransform<'_>> = plant
                .vehicles
                .iter()
                .zip(&self.scene.frames)
                .map(|(v, frame)| foxglove::frame_transform(t, v, frame))
                .collect();
            self.out.put_hand(self.tf, t, &foxglove::frame_transforms(&transforms));
        }
        self.scene.place_collisions(plant);
        if let Some(paths) = self.scene.paths_if_changed(built, plant, t) {
            self.out.put_hand(self.paths_ch, t, &foxglove::scene_update(t, &paths));
        }
        if t >= self.next_scene_ns {
            self.next_scene_ns = t.saturating_add(SCENE_NS);
            let entities = self.scene.entities(built, t);
            self.out.put_hand(self.scene_ch, t, &foxglove::scene_update(t, &entities));
        }
    }

    /// Closes the trace with the run's outcome.
    pub fn finish(mut self, built: &Built, outcome: &Result<(), RunError>) -> Result<()> {
        self.flush_events();
        let t = built.sim.now().as_ns();
        let status = match outcome {
            Ok(()) => "ok".to_owned(),
            Err(e) => {
                let line = Line {
                    t_ns: t,
                    level: Level::Error,
                    name: "engine",
                    message: format!("run aborted: {e}"),
                };
                self.out.log(self.log_ch, &line);
                format!("aborted: {e}")
            }
        };
        for k in 0..GROUPS {
            self.out.write_group(k);
        }
        if let Some(e) = self.out.error.take() {
            return Err(e).context("writing the trace");
        }
        let stats = built.sim.stats();
        let meta = BTreeMap::from([
            ("events".to_owned(), stats.delivered.to_string()),
            ("sim_time_s".to_owned(), stats.now.as_secs_f64().to_string()),
            ("fingerprint".to_owned(), built.sim.fingerprint().to_string()),
            ("status".to_owned(), status),
        ]);
        self.out.w.write_metadata(&Metadata { name: RESULT_METADATA.to_owned(), metadata: meta })?;
        self.out.w.finish().context("finishing the trace")?;
        Ok(())
    }
}

impl<W: Write + Seek> Recorder<Ev> for TraceWriter<W> {
    fn record(&mut self, d: &Delivery<'_, Ev>) {
        if self.batch.is_empty() {
            self.batch_first_index = d.index;
        }
        self.batch.push(d.event.kind(), d.record);
        if self.batch.is_full() {
            self.flush_events();
        }
        let t = d.at.as_ns();
        if d.index.is_multiple_of(CHECKPOINT_EVERY) {
            let c = foxglove::Checkpoint {
                index: d.index,
                time_s: d.at.as_secs_f64(),
                fingerprint: d.fingerprint.to_string(),
            };
            self.out.put_json(self.checkpoints, t, &c);
        }
        if log::moves_paths(d.event) {
            self.scene.path_events += 1;
        }
        let onboard = self.onboard_of.get(&d.to.0).copied();
        self.book.lines(d, onboard, &mut self.scene, &mut self.lines);
        for l in self.lines.drain(..) {
            self.out.log(self.log_ch, &l);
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

/// Runs `built` to `end`, writing its trace to `path`. The run's own error (an abort) is returned
/// beside the trace's: the trace is closed cleanly either way.
pub fn run_traced(
    built: &mut Built,
    scenario_text: &str,
    end: SimTime,
    path: &Path,
    options: TraceOptions,
) -> Result<Result<(), RunError>> {
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut tw = TraceWriter::start(std::io::BufWriter::new(file), built, scenario_text, end, options)?;
    let step = match &built.scenario.world {
        World::Airships(w) => w.sample,
        World::Phold(_) => engine::SimDuration::from_ns(SCENE_NS),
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
