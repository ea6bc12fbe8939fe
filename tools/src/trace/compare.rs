//! Comparing event logs: the first divergent event of two logs, `idcfd replay` (a trace against
//! its re-simulation) and `idcfd diff` (two traces).
//!
//! Events compare by kind and canonical record bytes ([`LoggedEvent::same_as`]); a report names
//! the first index that differs, each side's header fields and the first payload byte that
//! differs. A payload a trace kept as its digest (`--trace-events digest`) compares by length
//! and digest: the first divergent event is found all the same, but its bytes can be printed
//! only from a side that holds them (a full trace, or `replay`'s re-simulation); the other side
//! shows its length and digest.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Result, bail};
use engine::{Delivery, Event, Recorder, SimTime};
use models::{Built, Ev, lanes};

use super::format::LoggedEvent;
use super::read::load_trace;
use crate::exit::BadInput;

/// The first difference between two event logs: a report and its index, or None.
pub fn first_divergence(
    expected: &[LoggedEvent],
    found: &[LoggedEvent],
    name_of: &dyn Fn(u32) -> String,
) -> Option<String> {
    let n = expected.len().min(found.len());
    let i = (0..n).find(|&i| !expected[i].same_as(&found[i]));
    let describe = |e: &LoggedEvent| {
        format!(
            "seq {}, t={:.9} s, lane {}, target {} ({}), kind {}",
            e.seq(),
            e.time_ns() as f64 * 1e-9,
            lanes::name(engine::Lane(e.lane())),
            e.target(),
            name_of(e.target()),
            e.kind
        )
    };
    match i {
        Some(i) => {
            let (a, b) = (&expected[i], &found[i]);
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
            Some(format!(
                "first divergent event: index {i}\n  expected: {}\n  found:    {}\n  differs: {}\n  expected payload: {}\n  found payload:    {}",
                describe(a),
                describe(b),
                fields.join("; "),
                shown(a),
                shown(b)
            ))
        }
        None if expected.len() != found.len() => {
            let (longer, which) =
                if expected.len() > found.len() { (expected, "missing from") } else { (found, "extra in") };
            Some(format!(
                "first divergent event: index {n} ({} the second log)\n  {}",
                which,
                describe(&longer[n])
            ))
        }
        None => None,
    }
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

/// `idcfd replay`: re-simulates a trace and compares event by event. Ok(report) when identical;
/// an error with the divergence (exit 5) or the damage (exit 3) otherwise.
pub fn replay(path: &Path, force: bool) -> Result<String> {
    let t = load_trace(path, false)?;
    let name = path.display().to_string();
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
    let mut built = Built::new(&scenario, seed)?;
    let end = t.run.get("until_ns").and_then(|s| s.parse().ok()).map_or(built.end(), SimTime::from_ns);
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

/// `idcfd diff`: the first divergent event of two traces.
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
    match first_divergence(&ta.events, &tb.events, &names) {
        Some(report) => {
            bail!(crate::exit::Diverged(format!("{} and {} diverge\n{report}", a.display(), b.display())))
        }
        None => Ok(format!("diff identical: events={}", ta.events.len())),
    }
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
