//! The event log's compact record: delivered events in batches, each batch one `/idcfd/events`
//! message, encoded without loss so that `replay` and `diff` compare the exact canonical bytes.
//!
//! A message is the protobuf `idcfd.EventBatch { bytes records = 1; }` (so the Foxglove app
//! decodes the channel natively and shows the bytes instead of an "unsupported encoding" error;
//! the schema is the `FileDescriptorSet` [`EVENT_BATCH_DESCRIPTOR`]): the single field's tag
//! `0x0a`, its length as a varint, then `records`, a sequence of events:
//!
//! ```text
//! event   = kind:u8 [name_len:u8 name]   (the name follows the first use of each kind in a batch)
//!           dt:varint lane:u8 dseq:zigzag-varint target:varint payload_len:varint
//!           (payload | digest:u64le)     (digest when the kind byte's top bit is set)
//! ```
//!
//! `kind` is the kind's index among the batch's names (below [`KINDS_MAX`]), its top bit set
//! when the payload is kept as its digest (`--trace-events digest`, format.rs
//! [`payload_digest`]); `dt` is the time in ns since the batch's previous event (the first:
//! since 0), `dseq` the scheduling sequence number minus the previous event's (wrapping,
//! zigzag), `target` the model id; `payload` is the event's own canonical encoding. Each batch
//! stands alone (its own kind names, deltas from zero), so a reader needs nothing from an
//! earlier message. Decoding gives back the record header (time u64, lane u8, seq u64, target
//! u32, little-endian) and payload byte for byte, the fingerprint's record (engine
//! `Fingerprint`), or the header and the payload's length and digest.
//!
//! Why: the old log (one MCAP message per event, the kind's name and the 21-byte header in full)
//! was 74 % of a case B trace's messages and most of its writing time; a batch of about 50 events
//! per sample costs one message record and one index entry (docs/benchmarks.md, "Traces").

use super::format::{
    DIGEST_PAYLOAD_BYTES_MIN, EventDetail, HEADER_BYTES, LoggedEvent, PayloadDigest, payload_digest,
};

/// The schema name of the event channel.
pub const EVENT_BATCH_SCHEMA: &str = "idcfd.EventBatch";

/// A batch is flushed once its records reach this many bytes (and at every sample).
pub const BATCH_BYTES: usize = 64 * 1024;

/// A batch is flushed once it names this many kinds: a kind index then fits in seven bits,
/// the eighth marking a digest.
pub const KINDS_MAX: usize = 127;

/// The kind byte's digest mark.
const DIGEST_BIT: u8 = 0x80;

/// A payload as the log keeps it.
#[derive(Clone, Copy, Debug)]
enum Stored<'a> {
    Bytes(&'a [u8]),
    Digest(PayloadDigest),
}

/// `FileDescriptorSet { file: [FileDescriptorProto { name: "idcfd/EventBatch.proto", package:
/// "idcfd", message_type: [DescriptorProto { name: "EventBatch", field: [FieldDescriptorProto {
/// name: "records", number: 1, label: LABEL_OPTIONAL, type: TYPE_BYTES, json_name: "records" }]
/// }], syntax: "proto3" }] }`, hand-encoded (descriptor.proto field numbers: set.file 1;
/// file.name 1, package 2, message_type 4, syntax 12; message.name 1, field 2; field.name 1,
/// number 3, label 4, type 5, json_name 10). `tools/checks/trace_check.mjs` decodes it with
/// protobufjs, as the app does.
pub const EVENT_BATCH_DESCRIPTOR: &[u8] = &[
    0x0a, 0x4f, // file, 79 bytes
    0x0a, 0x16, b'i', b'd', b'c', b'f', b'd', b'/', b'E', b'v', b'e', b'n', b't', b'B', b'a', b't', b'c',
    b'h', b'.', b'p', b'r', b'o', b't', b'o', // name, 22
    0x12, 0x05, b'i', b'd', b'c', b'f', b'd', // package, 5
    0x22, 0x26, // message_type, 38
    0x0a, 0x0a, b'E', b'v', b'e', b'n', b't', b'B', b'a', b't', b'c', b'h', // name, 10
    0x12, 0x18, // field, 24
    0x0a, 0x07, b'r', b'e', b'c', b'o', b'r', b'd', b's', // name, 7
    0x18, 0x01, // number 1
    0x20, 0x01, // LABEL_OPTIONAL
    0x28, 0x0c, // TYPE_BYTES
    0x52, 0x07, b'r', b'e', b'c', b'o', b'r', b'd', b's', // json_name, 7
    0x62, 0x06, b'p', b'r', b'o', b't', b'o', b'3', // syntax, 6
];

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// Builds one batch of records.
#[derive(Debug, Default)]
pub struct BatchEncoder {
    records: Vec<u8>,
    kinds: Vec<String>,
    events: u64,
    prev_time_ns: u64,
    prev_seq: u64,
    first_time_ns: u64,
    detail: EventDetail,
}

impl BatchEncoder {
    /// An encoder keeping payloads as `detail` says.
    pub fn new(detail: EventDetail) -> BatchEncoder {
        BatchEncoder { detail, ..BatchEncoder::default() }
    }

    /// Appends one delivered event: its kind and its canonical record (header, then payload).
    pub fn push(&mut self, kind: &str, record: &[u8]) {
        let payload = record.get(HEADER_BYTES..).unwrap_or(&[]);
        let stored = match self.detail {
            EventDetail::Digest if payload.len() > DIGEST_PAYLOAD_BYTES_MIN => {
                Stored::Digest(PayloadDigest { len: payload.len() as u64, xxh3: payload_digest(payload) })
            }
            EventDetail::Digest | EventDetail::Full => Stored::Bytes(payload),
        };
        self.put(kind, record, stored);
    }

    /// Appends one logged event as it is kept (a digest stays a digest).
    pub fn push_logged(&mut self, e: &LoggedEvent) {
        let stored = match e.digest {
            Some(d) => Stored::Digest(d),
            None => Stored::Bytes(e.payload()),
        };
        self.put(&e.kind, &e.record, stored);
    }

    fn put(&mut self, kind: &str, record: &[u8], stored: Stored<'_>) {
        let (time, lane, seq, target) = split_header(record);
        let mark = if matches!(stored, Stored::Digest(_)) { DIGEST_BIT } else { 0 };
        match self.kinds.iter().position(|x| x == kind) {
            Some(k) => self.records.push(k as u8 | mark),
            None => {
                assert!(self.kinds.len() < KINDS_MAX, "a batch names more than {KINDS_MAX} kinds");
                self.kinds.push(kind.to_owned());
                self.records.push((self.kinds.len() - 1) as u8 | mark);
                self.records.push(kind.len() as u8);
                self.records.extend_from_slice(kind.as_bytes());
            }
        }
        if self.events == 0 {
            self.first_time_ns = time;
        }
        put_varint(&mut self.records, time.wrapping_sub(self.prev_time_ns));
        self.records.push(lane);
        put_varint(&mut self.records, zigzag(seq.wrapping_sub(self.prev_seq) as i64));
        put_varint(&mut self.records, u64::from(target));
        match stored {
            Stored::Bytes(payload) => {
                put_varint(&mut self.records, payload.len() as u64);
                self.records.extend_from_slice(payload);
            }
            Stored::Digest(d) => {
                put_varint(&mut self.records, d.len);
                self.records.extend_from_slice(&d.xxh3.to_le_bytes());
            }
        }
        self.prev_time_ns = time;
        self.prev_seq = seq;
        self.events += 1;
    }

    /// Whether the batch must be written before the next event: it holds [`BATCH_BYTES`] or
    /// names [`KINDS_MAX`] kinds.
    pub fn is_full(&self) -> bool {
        self.records.len() >= BATCH_BYTES || self.kinds.len() >= KINDS_MAX
    }

    /// Whether the batch holds no event.
    pub fn is_empty(&self) -> bool {
        self.events == 0
    }

    /// The time of the batch's first event, ns.
    pub fn first_time_ns(&self) -> u64 {
        self.first_time_ns
    }

    /// Writes the batch as one message into `out` (cleared first) and starts a new batch.
    pub fn finish_into(&mut self, out: &mut Vec<u8>) {
        out.clear();
        out.push(0x0a);
        put_varint(out, self.records.len() as u64);
        out.extend_from_slice(&self.records);
        self.records.clear();
        self.kinds.clear();
        self.events = 0;
        self.prev_time_ns = 0;
        self.prev_seq = 0;
    }
}

/// The header fields of a canonical record (zeros where it is short, which the engine never
/// delivers).
fn split_header(record: &[u8]) -> (u64, u8, u64, u32) {
    let u64_at =
        |at: usize| record.get(at..at + 8).map_or(0, |b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
    let target = record.get(17..21).map_or(0, |b| u32::from_le_bytes(b.try_into().unwrap_or([0; 4])));
    (u64_at(0), record.get(8).copied().unwrap_or(0), u64_at(9), target)
}

/// A cursor over a batch's bytes.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn byte(&mut self) -> Result<u8, String> {
        let x = *self.b.get(self.at).ok_or("a record cut short")?;
        self.at += 1;
        Ok(x)
    }
    fn varint(&mut self) -> Result<u64, String> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let x = self.byte()?;
            v |= u64::from(x & 0x7f) << shift;
            if x & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err("a varint longer than 10 bytes".to_owned())
    }
    fn bytes(&mut self, n: u64) -> Result<&'a [u8], String> {
        let n = usize::try_from(n).map_err(|_| "a length beyond memory")?;
        let end =
            self.at.checked_add(n).filter(|&e| e <= self.b.len()).ok_or("a length past the batch's end")?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
}

/// Decodes one `/idcfd/events` message, appending its events to `out` (indices continuing from
/// `out.len()`). On malformed bytes, the events before the fault are kept and the error says what
/// is wrong.
pub fn decode_batch(data: &[u8], out: &mut Vec<LoggedEvent>) -> Result<(), String> {
    if data.is_empty() {
        return Ok(());
    }
    let mut c = Cursor { b: data, at: 0 };
    if c.byte()? != 0x0a {
        return Err("not an idcfd.EventBatch (no field 1 of type bytes)".to_owned());
    }
    let n = c.varint()?;
    let records = c.bytes(n)?;
    if c.at != data.len() {
        return Err("bytes after the batch's records".to_owned());
    }
    let mut c = Cursor { b: records, at: 0 };
    let mut kinds: Vec<String> = Vec::new();
    let (mut time, mut seq) = (0u64, 0u64);
    while c.at < records.len() {
        let byte = c.byte()?;
        let k = usize::from(byte & !DIGEST_BIT);
        if k == kinds.len() {
            let len = c.byte()?;
            let name = c.bytes(u64::from(len))?;
            kinds.push(String::from_utf8_lossy(name).into_owned());
        }
        let kind = kinds.get(k).ok_or_else(|| format!("kind {k} used before it is named"))?.clone();
        time = time.wrapping_add(c.varint()?);
        let lane = c.byte()?;
        seq = seq.wrapping_add(unzigzag(c.varint()?) as u64);
        let target = u32::try_from(c.varint()?).map_err(|_| "a target beyond u32")?;
        let plen = c.varint()?;
        let (payload, digest) = if byte & DIGEST_BIT != 0 {
            let b = c.bytes(8)?;
            let xxh3 = u64::from_le_bytes(b.try_into().map_err(|_| "a digest cut short")?);
            (&[][..], Some(PayloadDigest { len: plen, xxh3 }))
        } else {
            (c.bytes(plen)?, None)
        };
        let mut record = Vec::with_capacity(HEADER_BYTES + payload.len());
        record.extend_from_slice(&time.to_le_bytes());
        record.push(lane);
        record.extend_from_slice(&seq.to_le_bytes());
        record.extend_from_slice(&target.to_le_bytes());
        record.extend_from_slice(payload);
        out.push(LoggedEvent { index: out.len() as u64, kind, record, digest });
    }
    Ok(())
}

/// Encodes `events` as one message, each payload kept as it is (bytes or digest), for tools
/// that rewrite a trace, and the tests.
pub fn encode_batch(events: &[LoggedEvent]) -> Vec<u8> {
    let mut e = BatchEncoder::default();
    for ev in events {
        e.push_logged(ev);
    }
    let mut out = Vec::new();
    e.finish_into(&mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(time: u64, lane: u8, seq: u64, target: u32, payload: &[u8]) -> Vec<u8> {
        let mut r = Vec::new();
        r.extend_from_slice(&time.to_le_bytes());
        r.push(lane);
        r.extend_from_slice(&seq.to_le_bytes());
        r.extend_from_slice(&target.to_le_bytes());
        r.extend_from_slice(payload);
        r
    }

    #[test]
    fn a_batch_decodes_to_the_same_records_byte_for_byte() {
        let events = [
            ("Step", record(100, 0, 7, 0, &[1])),
            ("Sample", record(100, 2, 3, 0, &[3])),
            ("Measured", record(u64::MAX, 2, u64::MAX, u32::MAX, &[9; 300])),
            ("Step", record(5, 0, 0, 1, &[])),
        ];
        let mut e = BatchEncoder::new(EventDetail::Full);
        for (k, r) in &events {
            e.push(k, r);
        }
        assert_eq!(e.events, 4);
        let mut msg = Vec::new();
        e.finish_into(&mut msg);
        assert!(e.is_empty() && e.records.is_empty());
        let mut out = Vec::new();
        decode_batch(&msg, &mut out).unwrap();
        assert_eq!(out.len(), 4);
        for (i, ((k, r), got)) in events.iter().zip(&out).enumerate() {
            assert_eq!((got.index, got.kind.as_str(), &got.record), (i as u64, *k, r));
        }
        // Each cut of the message is an error, with the events before it kept.
        for cut in 1..msg.len() {
            let mut part = Vec::new();
            assert!(decode_batch(&msg[..cut], &mut part).is_err(), "cut at {cut}");
        }
        // A kind index never named is an error.
        let mut bad = msg.clone();
        // The first kind byte follows the tag and the length varint.
        let first = 2 + msg[1..].iter().position(|b| b & 0x80 == 0).unwrap();
        bad[first] = 5;
        assert!(decode_batch(&bad, &mut Vec::new()).unwrap_err().contains("before it is named"));
    }

    #[test]
    fn a_digest_batch_keeps_long_payloads_as_digests_that_still_tell_events_apart() {
        let long: Vec<u8> = (0..=DIGEST_PAYLOAD_BYTES_MIN as u8).collect();
        let short = [7u8; DIGEST_PAYLOAD_BYTES_MIN];
        let events = [
            ("Measured", record(100, 2, 7, 3, &long)),
            ("Alarm", record(100, 4, 8, 3, &short)),
            ("Measured", record(200, 2, 9, 4, &long[1..])),
        ];
        let encode = |detail: EventDetail| {
            let mut e = BatchEncoder::new(detail);
            for (k, r) in &events {
                e.push(k, r);
            }
            let mut msg = Vec::new();
            e.finish_into(&mut msg);
            let mut out = Vec::new();
            decode_batch(&msg, &mut out).unwrap();
            (msg.len(), out)
        };
        let (full_len, full) = encode(EventDetail::Full);
        let (digest_len, digest) = encode(EventDetail::Digest);
        assert!(digest_len < full_len);
        // Over the limit: header and digest; at it: byte for byte.
        assert_eq!(digest[0].record, events[0].1[..HEADER_BYTES]);
        assert_eq!(
            digest[0].digest,
            Some(PayloadDigest { len: long.len() as u64, xxh3: payload_digest(&long) })
        );
        assert_eq!((digest[1].digest, &digest[1].record), (None, &events[1].1));
        assert_eq!((digest[2].digest, &digest[2].record), (None, &events[2].1), "exactly at the limit");
        for (f, d) in full.iter().zip(&digest) {
            assert!(f.same_as(d) && d.same_as(f) && d.same_as(d));
        }
        // One changed payload bit, or a changed header field, is a different event.
        let mut changed = full[0].clone();
        *changed.record.last_mut().unwrap() ^= 1;
        assert!(!changed.same_as(&digest[0]) && !digest[0].same_as(&changed));
        let mut later = digest[0].clone();
        later.record[0] ^= 1;
        assert!(!later.same_as(&full[0]));
        let mut longer = digest[0].clone();
        longer.digest = longer.digest.map(|d| PayloadDigest { len: d.len + 1, ..d });
        assert!(!longer.same_as(&digest[0]) && !longer.same_as(&full[0]), "another length");
        // A digest batch re-encodes to the same bytes (rewrites keep what they read).
        let mut again = Vec::new();
        decode_batch(&encode_batch(&digest), &mut again).unwrap();
        assert_eq!(again, digest);
    }

    #[test]
    fn the_descriptor_lengths_add_up() {
        // Outer field: 0x0a then the file's length, which is the rest.
        assert_eq!(EVENT_BATCH_DESCRIPTOR[1] as usize, EVENT_BATCH_DESCRIPTOR.len() - 2);
        let file = &EVENT_BATCH_DESCRIPTOR[2..];
        // Walk the file's fields: each length-delimited, lengths inside the file.
        let mut at = 0;
        let mut tags = Vec::new();
        while at < file.len() {
            tags.push(file[at]);
            let len = file[at + 1] as usize;
            at += 2 + len;
        }
        assert_eq!(at, file.len());
        assert_eq!(tags, [0x0a, 0x12, 0x22, 0x62]);
    }
}
