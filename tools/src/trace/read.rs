//! Reading a trace back: every record up to the end of the file or its first damage, checked by
//! CRC and bounded in length, so a truncated or corrupted trace reads as far as it is intact.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Result, bail};
use serde_json::Value;

use super::events::decode_batch;
use super::format::{
    EVENT_TOPIC, LoggedEvent, RECORD_BYTES_MAX, RESULT_METADATA, RUN_METADATA, SCENARIO_ATTACHMENT,
};
use crate::exit::BadInput;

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
            Record::Metadata(m) if m.name == RUN_METADATA => t.run = m.metadata,
            Record::Metadata(m) if m.name == RESULT_METADATA => t.result = Some(m.metadata),
            Record::Attachment { header, data, .. } if header.name == SCENARIO_ATTACHMENT => {
                t.scenario_text = Some(String::from_utf8_lossy(&data).into_owned());
            }
            Record::Channel(c) => {
                topics.insert(c.id, c.topic);
            }
            Record::Message { header, data } => {
                let topic = topics.get(&header.channel_id).map_or("", String::as_str);
                if topic == EVENT_TOPIC {
                    if let Err(e) = decode_batch(&data, &mut t.events) {
                        t.damage = Some(format!("event batch after event {}: {e}", t.events.len()));
                        break;
                    }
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
