//! Traces: one MCAP file per run (DESIGN.md, "Traces"), and what reads them back.
//!
//! Layout of a trace, in file order:
//! - metadata `idcfd.run`: `seed`, `engine_version`, `scenario_name`, `until_ns`,
//!   `events_detail` (`full` or `digest`, `--trace-events`); the attachment
//!   `scenario.ron` (the scenario text): enough to replay the run from the trace alone;
//! - in zstd chunks of [`CHUNK_BYTES`], flushed to the file as they fill:
//!   - `/idcfd/events` (for `replay` and `diff`; encoding `protobuf`, schema
//!     `idcfd.EventBatch`, `events.rs`): the delivered events in batches, one message per
//!     sample T_s (or per 64 KiB): by default (`--trace-events digest`) each event's header byte
//!     for byte and a payload over 24 bytes as its length and xxh3-64 digest, shorter payloads
//!     byte for byte; with `--trace-events full` each event's canonical record (the bytes the
//!     fingerprint hashes) byte for byte; log time = the batch's first event time, sequence =
//!     its index (mod 2³²);
//!   - `/idcfd/checkpoints` (JSON, `idcfd.Checkpoint`): `{index, time_s, fingerprint}` every
//!     [`CHECKPOINT_EVERY`] events;
//!   - Foxglove topics (JSON, `jsonschema` schemas with the well-known names, copied in
//!     `tools/schemas/foxglove/`): `/tf` (`foxglove.FrameTransforms`, world → `airship_{id}`
//!     with position and attitude, every T_s or at `--trace-rate-hz`), `/scene`
//!     (`foxglove.SceneUpdate`: the airships locked to their frames, threat discs, zones,
//!     collision marks; every [`SCENE_NS`]), `/scene/paths` (`foxglove.SceneUpdate`: the flying
//!     leaders' planned paths, on every change), `/log` (`foxglove.Log`: faults, detections,
//!     expulsions, re-attachments, losses, re-plans, at their exact times);
//!   - per vehicle `/airship/{id}/state` (`idcfd.AirshipState`) and `/airship/{id}/detector`
//!     (`idcfd.DetectorState`): scalar fields for plots, every T_s;
//! - metadata `idcfd.result`: `events`, `sim_time_s`, `fingerprint`, `status` (`ok` or
//!   `aborted: reason`), then the summary section.
//!
//! The files, by concern, each using only those above it: `format` (constants and the event
//! record's layout), `events` (the compact event batches), `foxglove` (the JSON messages),
//! `json` (the frequent messages' JSON written by hand: state, detector, `/tf`, `/scene`),
//! `scene` (what the 3D panel shows), `log` (the `/log` lines), `write` (the writer and
//! `run_traced`), `read` (the reader that stops at damage), `compare` (`replay`, `diff`).

mod compare;
mod events;
mod format;
mod foxglove;
mod json;
mod log;
mod read;
mod scene;
mod write;

pub use compare::{diff, first_divergence, replay};
pub use events::{EVENT_BATCH_DESCRIPTOR, EVENT_BATCH_SCHEMA, decode_batch, encode_batch};
pub use format::{
    CHECKPOINT_EVERY, CHUNK_BYTES, DIGEST_PAYLOAD_BYTES_MIN, EVENT_ENCODING, EVENT_TOPIC, EventDetail,
    LoggedEvent, PATHS_TOPIC, PayloadDigest, RECORD_BYTES_MAX, SCENE_NS, payload_digest,
};
pub use foxglove::SCHEMAS;
pub use read::{Trace, check_section_crcs, load_trace, read_trace};
pub use write::{TraceOptions, TraceWriter, run_traced};
