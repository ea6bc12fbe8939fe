//! Traces (`idcfd run --trace`, `replay`, `diff`): exact replay, divergence reports, damaged
//! files, the MCAP project's own reader, Foxglove messages against their JSON schemas, every
//! schema against the Foxglove app's parser rules, and what the 3D and Log panels are given.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::idcfd;

pub(crate) fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("idcfd-trace-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// case_b to 250 s with the exact event log (`--trace-events full`): both faults and the DAFD
/// detection happen; written once per test binary.
pub(crate) fn case_b_trace() -> PathBuf {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let p = dir().join("case_b.mcap");
        let scenario = format!("{}/../scenarios/case_b.ron", env!("CARGO_MANIFEST_DIR"));
        let (code, out, err) = idcfd(&[
            "run",
            &scenario,
            "--until",
            "250",
            "--trace",
            p.to_str().unwrap(),
            "--trace-events",
            "full",
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        let traced: Value = serde_json::from_str(&out).unwrap();
        let (_, plain, _) = idcfd(&["run", &scenario, "--until", "250", "--json"]);
        let plain: Value = serde_json::from_str(&plain).unwrap();
        assert_eq!(traced["fingerprint"], plain["fingerprint"], "writing a trace changed the run");
        p
    })
    .clone()
}

/// Copies a trace record by record through the MCAP writer, letting `edit` change the event log
/// (event by event; the batches keep their bounds).
fn rewrite(from: &Path, to: &Path, edit: impl FnMut(&mut tools::trace::LoggedEvent)) {
    rewrite_with(from, to, |_| {}, edit);
}

/// [`rewrite`], also letting `meta` change the `idcfd.run` metadata.
fn rewrite_with(
    from: &Path,
    to: &Path,
    meta: impl FnOnce(&mut BTreeMap<String, String>),
    mut edit: impl FnMut(&mut tools::trace::LoggedEvent),
) {
    let bytes = std::fs::read(from).unwrap();
    let mut t = tools::trace::read_trace(&bytes, false);
    meta(&mut t.run);
    let mut w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(1)
        .create(std::io::BufWriter::new(std::fs::File::create(to).unwrap()))
        .unwrap();
    w.write_metadata(&mcap::records::Metadata { name: "idcfd.run".into(), metadata: t.run.clone() }).unwrap();
    w.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: "scenario.ron".into(),
        media_type: "text/plain".into(),
        data: Cow::Owned(t.scenario_text.clone().unwrap().into_bytes()),
    })
    .unwrap();
    let mut channels = BTreeMap::new();
    let mut index = 0u64;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let id = *channels.entry(m.channel.topic.clone()).or_insert_with(|| {
            w.add_channel(0, &m.channel.topic, &m.channel.message_encoding, &BTreeMap::new()).unwrap()
        });
        let mut data = m.data.into_owned();
        if m.channel.topic == tools::trace::EVENT_TOPIC {
            let mut batch = Vec::new();
            tools::trace::decode_batch(&data, &mut batch).unwrap();
            for e in &mut batch {
                e.index = index;
                edit(e);
                index += 1;
            }
            data = tools::trace::encode_batch(&batch);
        }
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        w.write_to_known_channel(&header, &data).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn a_trace_replays_identically_and_keeps_the_fingerprint() {
    let p = case_b_trace();
    let (code, out, err) = idcfd(&["replay", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("replay identical: events="), "{out}");
    let (code, out, _) = idcfd(&["diff", p.to_str().unwrap(), p.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(out.starts_with("diff identical: events="), "{out}");
}

#[test]
fn one_changed_payload_byte_is_named_by_replay_and_diff() {
    let p = case_b_trace();
    let bad = dir().join("one_byte.mcap");
    let target = 50_000u64;
    let mut what = String::new();
    rewrite(&p, &bad, |e| {
        if e.index == target {
            what = e.kind.clone();
            let last = e.record.len() - 1;
            e.record[last] ^= 0x01;
        }
    });
    let (code, _, err) = idcfd(&["replay", bad.to_str().unwrap()]);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains(&format!("first divergent event: index {target}")), "{err}");
    assert!(err.contains(&format!("kind {what}")), "{err}");
    assert!(err.contains("differs: payload byte"), "{err}");
    let (code, _, err) = idcfd(&["diff", p.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains(&format!("first divergent event: index {target}")), "{err}");
}

/// case_b to 250 s as [`case_b_trace`], with the default event log (`--trace-events digest`).
fn case_b_digest_trace() -> PathBuf {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let p = dir().join("case_b_digest.mcap");
        let scenario = format!("{}/../scenarios/case_b.ron", env!("CARGO_MANIFEST_DIR"));
        let args = ["run", &scenario, "--until", "250", "--trace", p.to_str().unwrap()];
        let (code, _, err) = idcfd(&args);
        assert_eq!(code, 0, "{err}");
        p
    })
    .clone()
}

#[test]
fn a_digest_trace_replays_and_diffs_as_exactly_as_a_full_one() {
    let (full, digest) = (case_b_trace(), case_b_digest_trace());
    let (f, d) = (
        tools::trace::read_trace(&std::fs::read(&full).unwrap(), false),
        tools::trace::read_trace(&std::fs::read(&digest).unwrap(), false),
    );
    assert_eq!((f.run["events_detail"].as_str(), d.run["events_detail"].as_str()), ("full", "digest"));
    assert_eq!(f.result.as_ref().unwrap()["fingerprint"], d.result.as_ref().unwrap()["fingerprint"]);
    assert_eq!(f.events.len(), d.events.len());
    let kept = d.events.iter().filter(|e| e.digest.is_some()).count();
    assert!(kept > d.events.len() / 3, "{kept} of {} payloads as digests", d.events.len());
    assert!(f.events.iter().zip(&d.events).all(|(a, b)| a.same_as(b)));
    let size = |p: &Path| std::fs::metadata(p).unwrap().len();
    assert!(size(&digest) * 3 < size(&full) * 2, "{} against {}", size(&digest), size(&full));
    let (code, out, err) = idcfd(&["replay", digest.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("replay identical: events="), "{out}");
    let (code, out, err) = idcfd(&["diff", full.to_str().unwrap(), digest.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("diff identical: events="), "{out}");
    // One bit of a payload kept only as its digest: replay and diff name that event.
    let target = d.events.iter().position(|e| e.digest.is_some() && e.index > 40_000).unwrap() as u64;
    let bad = dir().join("one_bit_full.mcap");
    rewrite(&full, &bad, |e| {
        if e.index == target {
            *e.record.last_mut().unwrap() ^= 0x01;
        }
    });
    let (code, _, err) = idcfd(&["diff", digest.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains(&format!("first divergent event: index {target}\n")), "{err}");
    // The digest side's bytes are re-simulated: the report is the one between two full traces.
    let len = f.events[target as usize].payload().len();
    assert!(err.contains(&format!("differs: payload byte {}: expected", len - 1)), "{err}");
    assert!(!err.contains("bytes not stored") && !err.contains("note:"), "{err}");
    let (_, _, full_err) = idcfd(&["diff", full.to_str().unwrap(), bad.to_str().unwrap()]);
    let from = |r: &str| r[r.find("first divergent").unwrap()..].to_owned();
    assert_eq!(from(&err), from(&full_err), "the same report as from the full trace");
    // A changed digest in the digest trace itself: replay finds it against the re-simulation.
    let bad = dir().join("one_bit_digest.mcap");
    rewrite(&digest, &bad, |e| {
        if let Some(d) = e.digest.as_mut().filter(|_| e.index == target) {
            d.xxh3 ^= 1;
        }
    });
    let (code, _, err) = idcfd(&["replay", bad.to_str().unwrap()]);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains(&format!("first divergent event: index {target}\n")), "{err}");
    // diff names it too; that digest is not what the run gives, so it stays a digest, and says so.
    let (code, _, err) = idcfd(&["diff", full.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains(&format!("first divergent event: index {target}\n")), "{err}");
    assert!(err.contains("payload digest: expected") && err.contains("bytes not stored"), "{err}");
    assert!(err.contains("note: ") && err.contains("does not give its event"), "{err}");
}

#[test]
fn a_trace_cut_in_half_reads_to_its_last_chunk_and_fails_clearly() {
    let p = case_b_trace();
    let bytes = std::fs::read(&p).unwrap();
    let half = dir().join("half.mcap");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    let t = tools::trace::read_trace(&bytes[..bytes.len() / 2], false);
    let whole = tools::trace::read_trace(&bytes, false);
    assert!(t.damage.is_some());
    assert!(t.events.len() > whole.events.len() / 4 && t.events.len() < whole.events.len());
    assert_eq!(t.events[..], whole.events[..t.events.len()], "what was read is the prefix");
    let (code, _, err) = idcfd(&["replay", half.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains(&format!(
            "read {} events, identical to the re-simulation, then the trace is damaged",
            t.events.len()
        )),
        "{err}"
    );
    let (code, _, _) = idcfd(&["diff", p.to_str().unwrap(), half.to_str().unwrap()]);
    assert_eq!(code, 3);
}

#[test]
fn a_trace_of_another_engine_version_needs_force() {
    let p = case_b_trace();
    let other = dir().join("other_version.mcap");
    // Same events, another version stamp.
    rewrite_with(
        &p,
        &other,
        |run| {
            run.insert("engine_version".into(), "0.0.1 (commit 0000000)".into());
        },
        |_| {},
    );
    let (code, _, err) = idcfd(&["replay", other.to_str().unwrap()]);
    assert_eq!(code, 3);
    assert!(err.contains("recorded by idcfd 0.0.1 (commit 0000000)") && err.contains("--force"), "{err}");
    let (code, out, err) = idcfd(&["replay", other.to_str().unwrap(), "--force"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("replay identical"), "{out}");
}

#[test]
fn the_mcap_reader_opens_the_trace_and_every_json_message_fits_its_schema() {
    let p = case_b_trace();
    let bytes = std::fs::read(&p).unwrap();
    // The MCAP project's Rust reader, strict (magic at both ends, summary, chunk CRCs).
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    let stats = summary.stats.expect("statistics");
    // 250 s: 2 × 9 vehicle topics and /tf every 100 ms, the event log in one batch per sample.
    assert!(stats.message_count > 45_000, "{}", stats.message_count);
    let mut by_schema: BTreeMap<String, (usize, Vec<String>)> = BTreeMap::new();
    // One validator per schema (the `jsonschema` crate, draft 2020-12, no `$ref` fetched).
    let mut validators: BTreeMap<String, jsonschema::Validator> = BTreeMap::new();
    let mut validator_caught = false;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let Some(schema) = m.channel.schema.as_ref() else { continue };
        if m.channel.topic == tools::trace::EVENT_TOPIC {
            assert_eq!(
                (schema.encoding.as_str(), m.channel.message_encoding.as_str()),
                ("protobuf", "protobuf")
            );
            continue;
        }
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(m.channel.message_encoding, "json");
        let s: Value = serde_json::from_slice(&schema.data).unwrap();
        let validator = validators.entry(schema.name.clone()).or_insert_with(|| {
            assert_eq!(s["title"], schema.name.as_str(), "schema name = its title");
            jsonschema::validator_for(&s)
                .unwrap_or_else(|e| panic!("{}: not a valid schema: {e}", schema.name))
        });
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        let entry = by_schema.entry(schema.name.clone()).or_default();
        entry.0 += 1;
        entry.1.extend(validator.iter_errors(&v).map(|e| format!("{}: {e}", m.channel.topic)));
        if !validator_caught {
            // The validator can fail: a message with a field removed does not pass.
            let mut broken = v.clone();
            let first_required = s["required"][0].as_str().unwrap();
            broken.as_object_mut().unwrap().remove(first_required);
            validator_caught = !validator.is_valid(&broken);
        }
    }
    assert!(validator_caught);
    for name in [
        "foxglove.FrameTransforms",
        "foxglove.SceneUpdate",
        "foxglove.Log",
        "idcfd.AirshipState",
        "idcfd.DetectorState",
        "idcfd.Checkpoint",
    ] {
        let (n, errors) = by_schema.get(name).unwrap_or_else(|| panic!("no {name} messages"));
        assert!(*n > 0);
        assert!(errors.is_empty(), "{name}: {:?}", &errors[..errors.len().min(5)]);
    }
    // The detections and re-attachments are in the log.
    let t = tools::trace::read_trace(&bytes, true);
    let logs: Vec<&str> = t
        .messages
        .iter()
        .filter(|(topic, _, _)| topic == "/log")
        .filter_map(|(_, _, v)| v["message"].as_str())
        .collect();
    assert!(logs.iter().any(|l| l.starts_with("DAFD: vehicle 3 flags vehicle 2 at 241.")), "{logs:?}");
    assert!(logs.iter().any(|l| l.starts_with("vehicle 3 follows vehicle 1 at 6.0 m from ")), "{logs:?}");
}

#[test]
fn plot_writes_every_figure_as_svg_and_png() {
    let p = case_b_trace();
    let out = dir().join("figures");
    let (code, text, err) =
        idcfd(&["plot", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--at", "239,245"]);
    assert_eq!(code, 0, "{err}");
    for name in ["trajectories_2d", "trajectories_3d", "snapshots", "altitude", "dafd", "dnfd", "network"] {
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{name}.svg");
        let png = std::fs::read(out.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        assert!(png.len() > 10_000, "{name}.png is nearly empty");
        assert!(text.contains(&format!("{name}.png")));
    }
    let snap = std::fs::read_to_string(out.join("snapshots.svg")).unwrap();
    assert!(snap.contains("t = 239.0 s") && snap.contains("t = 245.0 s"), "the --at times are the panels");
    // The x–y figure marks case B's detections (parsed back from /log) and the closest approach.
    let xy = std::fs::read_to_string(out.join("trajectories_2d.svg")).unwrap();
    assert!(xy.contains("DAFD → 2") && xy.contains("→ 6"), "detections marked");
    assert!(xy.contains("closest approach ") && xy.contains(" m ("), "closest approach marked");
    // Not a trace: exit 3.
    let scenario = format!("{}/../scenarios/case_b.ron", env!("CARGO_MANIFEST_DIR"));
    let (code, _, err) = idcfd(&["plot", &scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("not an idcfd trace"), "{err}");
}

#[test]
fn a_run_driven_to_a_non_finite_state_aborts_with_exit_4_and_a_readable_trace() {
    let text =
        std::fs::read_to_string(format!("{}/../scenarios/string9.ron", env!("CARGO_MANIFEST_DIR"))).unwrap();
    // A vertical drag so large that explicit RK4 at h = 10 ms is unstable: the state overflows.
    assert!(text.contains("        formations: ["));
    let text = text.replacen(
        "        formations: [",
        "        plant: (drag_z_ns_per_m: 1.0e6),\n        formations: [",
        1,
    );
    let scenario = dir().join("blow_up.ron");
    std::fs::write(&scenario, text).unwrap();
    let trace = dir().join("blow_up.mcap");
    let (code, _, err) = idcfd(&["run", scenario.to_str().unwrap(), "--trace", trace.to_str().unwrap()]);
    assert_eq!(code, 4, "{err}");
    assert!(err.contains("vehicle 1: non-finite z at t = 0.24 s"), "{err}");
    let t = tools::trace::read_trace(&std::fs::read(&trace).unwrap(), true);
    assert!(t.damage.is_none(), "{:?}", t.damage);
    assert_eq!(t.events.last().map(|e| e.kind.as_str()), Some("RunAborted"), "the cause is the last event");
    assert!(t.result.as_ref().unwrap()["status"].starts_with("aborted: "));
    assert!(
        t.messages.iter().any(|(topic, _, v)| topic == "/log"
            && v["message"] == "run aborted: vehicle 1: non-finite z at 0.24 s")
    );
    let (code, out, err) = idcfd(&["replay", trace.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("replay identical"), "{out}");
}
