//! The trace format's constants and the event record's layout, shared by the writer and the
//! reader (a leaf: it uses nothing else of `trace`).
//!
//! An event's record is the canonical bytes the fingerprint hashes: time ns u64, lane u8, seq
//! u64, target u32 (little-endian), then the event's own encoding; `events.rs` packs them into
//! the `/idcfd/events` messages. A trace written with `--trace-events digest` (the default)
//! keeps, for each payload longer than [`DIGEST_PAYLOAD_BYTES_MIN`], its length and its 64-bit
//! digest ([`payload_digest`]) instead of its bytes ([`PayloadDigest`]).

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

/// How much of each event's payload the event log keeps (`--trace-events`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EventDetail {
    /// Every payload byte for byte.
    Full,
    /// Payloads longer than [`DIGEST_PAYLOAD_BYTES_MIN`] as their length and 64-bit digest;
    /// headers and shorter payloads byte for byte. The default (docs/benchmarks.md, "Traces":
    /// why replay and diff stay exact).
    #[default]
    Digest,
}

impl EventDetail {
    /// Its name in `--trace-events` and in the `idcfd.run` metadata `events_detail`.
    pub fn name(self) -> &'static str {
        match self {
            EventDetail::Full => "full",
            EventDetail::Digest => "digest",
        }
    }
}

/// In [`EventDetail::Digest`], payloads of more bytes than this are kept as a digest: the noisy
/// floats of `Measured` (109-169 bytes), `Command` (37) and the packets of `Send` and
/// `Deliver` (58, 90), while the one-byte ticks, `FaultOnset` (5) and `Alarm` (18) stay whole.
pub const DIGEST_PAYLOAD_BYTES_MIN: usize = 24;

/// The digest of a payload: xxh3-64 with a fixed seed, the hash the engine's fingerprint
/// chains (engine `Fingerprint`), so a digest is as strong as the fingerprint `replay` checks.
pub fn payload_digest(payload: &[u8]) -> u64 {
    xxhash_rust::xxh3::xxh3_64_with_seed(payload, DIGEST_SEED)
}

/// The seed of [`payload_digest`] (the bytes "idcfd pd" as a little-endian u64).
const DIGEST_SEED: u64 = u64::from_le_bytes(*b"idcfd pd");

/// A payload kept as its length and digest only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PayloadDigest {
    /// The payload's length, bytes.
    pub len: u64,
    /// [`payload_digest`] of its bytes.
    pub xxh3: u64,
}

/// One logged event.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoggedEvent {
    /// Index among the run's delivered events.
    pub index: u64,
    /// Kind (the `Event::kind` name).
    pub kind: String,
    /// The canonical record (header, then payload; the header alone when `digest` is set).
    pub record: Vec<u8>,
    /// The payload's digest, when the log kept it instead of the payload.
    pub digest: Option<PayloadDigest>,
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
    /// The event's own bytes as stored (none when only its digest is).
    pub fn payload(&self) -> &[u8] {
        self.record.get(HEADER_BYTES..).unwrap_or(&[])
    }
    /// The record's header bytes.
    pub fn header(&self) -> &[u8] {
        &self.record[..HEADER_BYTES.min(self.record.len())]
    }
    /// The payload's length and digest, computed when the bytes are stored.
    pub fn payload_digest(&self) -> PayloadDigest {
        self.digest.unwrap_or_else(|| PayloadDigest {
            len: self.payload().len() as u64,
            xxh3: payload_digest(self.payload()),
        })
    }
    /// Whether two logged events are the same event: the same kind and header, and the same
    /// payload, compared byte for byte when both hold it, by length and digest otherwise.
    pub fn same_as(&self, other: &LoggedEvent) -> bool {
        if self.kind != other.kind || self.header() != other.header() {
            return false;
        }
        match (self.digest, other.digest) {
            (None, None) => self.payload() == other.payload(),
            _ => self.payload_digest() == other.payload_digest(),
        }
    }
}
