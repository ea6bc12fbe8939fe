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
//! The files, by concern, each using only those above it: `format` (constants and the event
//! record's layout), `foxglove` (the JSON messages), `write` (the writer and `run_traced`),
//! `read` (the reader that stops at damage), `compare` (`replay`, `diff`).

mod compare;
mod format;
mod foxglove;
mod read;
mod write;

pub use compare::{diff, first_divergence, replay};
pub use format::{
    CHECKPOINT_EVERY, CHUNK_BYTES, EVENT_ENCODING, EVENT_TOPIC, FRAME_NS, LoggedEvent, RECORD_BYTES_MAX,
};
pub use read::{Trace, check_section_crcs, load_trace, read_trace};
pub use write::{TraceWriter, run_traced};
