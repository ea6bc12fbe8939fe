//! Comparing event logs: the first divergent event of two logs, `idcfd replay` (a trace against
//! its re-simulation) and `idcfd diff` (two traces).
//!
//! Events compare by kind and canonical record bytes ([`LoggedEvent::same_as`]); a report names
//! the first index that differs, each side's header fields and the first payload byte that
//! differs. A payload a trace kept as its digest (`--trace-events digest`) compares by length
//! and digest: the first divergent event is found all the same; `replay` prints the bytes of its
//! re-simulation, and `diff` re-simulates a digest side up to that event (a trace of this engine
//! version, from its own scenario and seed) and prints the bytes it gives when they are the
//! trace's (the same length and digest), so a report shows both payloads as between two full
//! traces. A side it cannot re-simulate shows its length and digest, with a note why.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Result, bail};
use engine::{Delivery, Event, Recorder, SimTime};
use models::{Built, Ev, lanes};

use super::format::LoggedEvent;
use super::read::{Trace, load_trace};
use crate::exit::BadInput;

/// The first difference between two event logs: a report and its index, or None.
pub fn first_divergence(
    expected: &[LoggedEvent],
    found: &[LoggedEvent],
    name_of: &dyn Fn(u32) -> String,
) -> Option<String> {
    let n = expected.len().min(found.len());
    match (0..n).find(|&i| !expected[i].same_as(&found[i])) {
        Some(i) => Some(report(i, &expected[i], &found[i], name_of)),
        None if expected.len() != found.len() => {
            let (longer, which) =
                if expected.len() > found.len() { (expected, "missing from") } else { (found, "extra in") };
            Some(format!(
                "first divergent event: index {n} ({} the second log)\n  {}",
                which,
                describe(&longer[n], name_of)
            ))
        }
        None => None,
    }
}

/// An event's header fields and kind, as a report names it.
fn describe(e: &LoggedEvent, name_of: &dyn Fn(u32) -> String) -> String {
    format!(
        "seq {}, t={:.9} s, lane {}, target {} ({}), kind {}",
        e.seq(),
        e.time_ns() as f64 * 1e-9,
        lanes::name(engine::Lane(e.lane())),
        e.target(),
        name_of(e.target()),
        e.kind
    )
}

/// The report of event `i`, `a` expected and `b` found: both sides, the fields that differ and
/// both payloads.
fn report(i: usize, a: &LoggedEvent, b: &LoggedEvent, name_of: &dyn Fn(u32) -> String) -> String {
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
    let (da, db) = (a.payload_digest(), b.payload_digest());
    if a.digest.is_none() && b.digest.is_none() {
        if let Some(k) = (0..pa.len().min(pb.len())).find(|&k| pa[k] != pb[k]) {
            fields.push(format!("payload byte {k}: expected 0x{:02x}, found 0x{:02x}", pa[k], pb[k]));
        } else if pa.len() != pb.len() {
            fields.push(format!("payload length: expected {}, found {}", pa.len(), pb.len()));
        }
    } else if da.len != db.len {
        fields.push(format!("payload length: expected {}, found {}", da.len, db.len));
    } else if da.xxh3 != db.xxh3 {
        fields.push(format!(
            "payload digest: expected {:016x}, found {:016x} (bytes not stored)",
            da.xxh3, db.xxh3
        ));
    }
    format!(
        "first divergent event: index {i}\n  expected: {}\n  found:    {}\n  differs: {}\n  expected payload: {}\n  found payload:    {}",
        describe(a, name_of),
        describe(b, name_of),
        fields.join("; "),
        shown(a),
        shown(b)
    )
}

/// A payload as a report shows it: its bytes in hex, or its length and digest.
fn shown(e: &LoggedEvent) -> String {
    match e.digest {
        Some(d) => {
            format!("{} bytes, digest {:016x} (bytes not stored: --trace-events digest)", d.len, d.xxh3)
        }
        None => hex(e.payload()),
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
            digest: None,
        });
    }
}

/// A trace's run rebuilt from its own metadata and scenario: the built run, its end, the scenario
/// name and the seed. A trace of another engine version is refused unless `force`.
fn rebuild(t: &Trace, name: &str, force: bool) -> Result<(Built, SimTime, String, u64)> {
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
    let built = Built::new(&scenario, seed)?;
    let end = t.run.get("until_ns").and_then(|s| s.parse().ok()).map_or(built.end(), SimTime::from_ns);
    Ok((built, end, scenario_name, seed))
}

/// `idcfd replay`: re-simulates a trace and compares event by event. Ok(report) when identical;
/// an error with the divergence (exit 5) or the damage (exit 3) otherwise.
pub fn replay(path: &Path, force: bool) -> Result<String> {
    let t = load_trace(path, false)?;
    let name = path.display().to_string();
    let (mut built, end, scenario_name, seed) = rebuild(&t, &name, force)?;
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

/// Keeps the delivered event of one index.
#[derive(Debug)]
struct KeepOne {
    index: u64,
    kept: Option<LoggedEvent>,
}

impl Recorder<Ev> for KeepOne {
    fn record(&mut self, d: &Delivery<'_, Ev>) {
        if d.index == self.index {
            self.kept = Some(LoggedEvent {
                index: d.index,
                kind: d.event.kind().to_owned(),
                record: d.record.to_vec(),
                digest: None,
            });
        }
    }
}

/// Event `i` of trace `t` with its payload bytes when the trace kept only their digest: the run
/// re-simulated from the trace's scenario and seed up to that event's time (this engine version
/// only), and its bytes taken if they are the trace's event (the same kind and header, bytes of
/// the recorded length and digest). Otherwise the event as the trace has it, and why.
fn with_bytes(t: &Trace, i: usize, name: &str) -> (LoggedEvent, Option<String>) {
    let e = t.events[i].clone();
    if e.digest.is_none() {
        return (e, None);
    }
    let Ok((mut built, _, _, _)) = rebuild(t, name, false) else {
        let why = "its bytes are not re-simulated: another engine version, or no scenario or seed";
        return (e, Some(format!("{name}: {why}")));
    };
    let mut keep = KeepOne { index: i as u64, kept: None };
    let _ = built.sim.run_until(SimTime::from_ns(e.time_ns()), &mut keep);
    match keep.kept {
        Some(k) if k.same_as(&e) => (k, None),
        _ => (e, Some(format!("{name}: its re-simulation does not give its event {i} (replay it)"))),
    }
}

/// `idcfd diff`: the first divergent event of two traces. A side that kept the divergent event's
/// payload as its digest has its bytes re-simulated ([`with_bytes`]), so the report prints both
/// payloads and their first differing byte as between two full traces.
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
    let n = ta.events.len().min(tb.events.len());
    let Some(i) = (0..n).find(|&i| !ta.events[i].same_as(&tb.events[i])) else {
        return match first_divergence(&ta.events, &tb.events, &names) {
            Some(report) => {
                bail!(crate::exit::Diverged(format!("{} and {} diverge\n{report}", a.display(), b.display())))
            }
            None => Ok(format!("diff identical: events={}", ta.events.len())),
        };
    };
    let (ea, why_a) = with_bytes(&ta, i, &a.display().to_string());
    let (eb, why_b) = with_bytes(&tb, i, &b.display().to_string());
    let mut report = report(i, &ea, &eb, &names);
    for why in [why_a, why_b].into_iter().flatten() {
        report.push_str(&format!("\n  note: {why}"));
    }
    bail!(crate::exit::Diverged(format!("{} and {} diverge\n{report}", a.display(), b.display())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::format::{HEADER_BYTES, PayloadDigest, payload_digest};

    fn event(index: u64, payload: &[u8], digest: bool) -> LoggedEvent {
        let mut record = vec![0u8; HEADER_BYTES];
        record[0] = index as u8;
        let d = PayloadDigest { len: payload.len() as u64, xxh3: payload_digest(payload) };
        if !digest {
            record.extend_from_slice(payload);
        }
        LoggedEvent { index, kind: "Measured".to_owned(), record, digest: digest.then_some(d) }
    }

    #[test]
    fn a_digest_log_diverges_at_the_same_event_as_the_full_one_and_says_what_it_lacks() {
        let names = |_| "m".to_owned();
        let payloads: Vec<Vec<u8>> = (0..5u8).map(|i| vec![i; 40]).collect();
        let full: Vec<LoggedEvent> =
            payloads.iter().enumerate().map(|(i, p)| event(i as u64, p, false)).collect();
        let digest: Vec<LoggedEvent> =
            payloads.iter().enumerate().map(|(i, p)| event(i as u64, p, true)).collect();
        assert_eq!(first_divergence(&full, &digest, &names), None);
        let mut found = full.clone();
        found[3] = event(3, &[9; 40], false);
        for expected in [&full, &digest] {
            let report = first_divergence(expected, &found, &names).unwrap();
            assert!(report.starts_with("first divergent event: index 3\n"), "{report}");
        }
        let report = first_divergence(&digest, &found, &names).unwrap();
        assert!(report.contains("payload digest: expected"), "{report}");
        assert!(report.contains("40 bytes, digest"), "{report}");
        assert!(report.contains(&hex(&[9; 40])), "the side with bytes prints them: {report}");
        let report = first_divergence(&full, &found, &names).unwrap();
        assert!(report.contains("payload byte 0: expected 0x03, found 0x09"), "{report}");
    }
}
