//! The trace format's constants and the event record's layout, shared by the writer and the
//! reader (a leaf: it uses nothing else of `trace`).
//!
//! An event's record is the canonical bytes the fingerprint hashes: time ns u64, lane u8, seq
//! u64, target u32 (little-endian), then the event's own encoding; `events.rs` packs them into
//! the `/idcfd/events` messages.

/// The private event log's topic.
pub const EVENT_TOPIC: &str = "/idcfd/events";
/// Its message encoding: each message is an `idcfd.EventBatch` (`events.rs`).
pub const EVENT_ENCODING: &str = "protobuf";
/// The planned paths' scene topic.
pub const PATHS_TOPIC: &str = "/scene/paths";
/// Uncompressed bytes per chunk, each of one group of topics (`write.rs`): a truncated trace
/// loses at most what the groups held, a chunk of each.
pub const CHUNK_BYTES: u64 = 1024 * 1024;
/// The chunks' zstd level (docs/benchmarks.md, "Traces": level 1 against the default 3).
pub const ZSTD_LEVEL: u32 = 1;
/// Events between fingerprint checkpoints.
pub const CHECKPOINT_EVERY: u64 = 10_000;
/// Simulated time between `/scene` messages, ns (the airships move with `/tf`, every T_s by
/// default; `/scene` only redraws their status).
pub const SCENE_NS: u64 = 500_000_000;
/// The fingerprint checkpoints' topic (JSON).
pub const CHECKPOINT_TOPIC: &str = "/idcfd/checkpoints";
/// The metadata record written first: seed, engine version, scenario name, end time.
pub const RUN_METADATA: &str = "idcfd.run";
/// The metadata record written last: events, simulated time, fingerprint, status.
pub const RESULT_METADATA: &str = "idcfd.result";
/// The attachment holding the scenario text.
pub const SCENARIO_ATTACHMENT: &str = "scenario.ron";

/// The largest record, or chunk once decompressed, a trace may hold, bytes: a corrupt length
/// field then fails as a typed error instead of asking for an impossible allocation.
pub const RECORD_BYTES_MAX: usize = 64 << 20;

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

/// Bytes of the record header: time ns u64, lane u8, seq u64, target u32.
pub const HEADER_BYTES: usize = 8 + 1 + 8 + 4;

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
