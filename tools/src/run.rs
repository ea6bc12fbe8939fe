//! `idcfd run` and `idcfd check`: load a scenario, validate it, run it, summarise it.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;
use engine::{NoRecorder, SimTime};
use models::{Built, RunSummary, Scenario};
use serde::Serialize;

use crate::clock::Stopwatch;
use crate::exit::BadInput;

/// Arguments of `idcfd run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (RON). Without it, the built-in default scenario runs.
    pub scenario: Option<PathBuf>,
    /// Master seed; overrides the scenario's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Stop at this simulated time, s, instead of the scenario's duration.
    #[arg(long, value_parser = parse_seconds)]
    pub until: Option<SimTime>,
    /// Print the summary as JSON (the stable contract of DESIGN.md).
    #[arg(long)]
    pub json: bool,
    /// Write the run's trace (MCAP: the event log, Foxglove topics, the scenario) to this file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Rate of the trace's `/tf` (positions and attitude), Hz; default one message per sensor
    /// sample T_s. Messages fall on samples: a rate above 1/T_s gives one per sample.
    #[arg(long, requires = "trace", value_parser = parse_rate_hz)]
    pub trace_rate_hz: Option<f64>,
    /// What the trace's event log keeps of each event: `digest` (payloads over 24 bytes as length
    /// and 64-bit digest: about half the size; `replay` and `diff` find the first divergent event
    /// all the same and re-simulate its bytes from a trace of this version) or `full` (every
    /// byte, for diffs across engine versions that print both payloads).
    #[arg(long, requires = "trace", default_value = "digest", value_parser = parse_event_detail)]
    pub trace_events: crate::trace::EventDetail,
    /// The user detectors a scenario's `detection.custom` may name (none in the `idcfd` binary;
    /// a program's own through [`crate::library`]).
    #[arg(skip)]
    pub registry: models::detect::api::Registry,
}

/// Arguments of `idcfd check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenario file (RON) to validate.
    #[arg(required_unless_present = "explain")]
    pub scenario: Option<PathBuf>,
    /// Print the result and every warning as JSON.
    #[arg(long)]
    pub json: bool,
    /// Exit 3 (bad input) if there is any warning.
    #[arg(long)]
    pub deny_warnings: bool,
    /// Print the docs/scenario.md entry of a field or variant (`threshold_m`,
    /// `DafdSettings.threshold_m`, `LossOfEffectiveness`) instead of checking a file.
    #[arg(long, value_name = "FIELD")]
    pub explain: Option<String>,
}

fn parse_rate_hz(s: &str) -> Result<f64, String> {
    let hz: f64 = s.parse().map_err(|e| format!("`{s}` is not a rate in Hz: {e}"))?;
    if !(hz.is_finite() && hz > 0.0 && 1e9 / hz >= 1.0) {
        return Err(format!("`{s}`: a rate must be positive, finite and at most 1e9 Hz"));
    }
    Ok(hz)
}

/// `--trace-events`: `full` or `digest`.
pub fn parse_event_detail(s: &str) -> Result<crate::trace::EventDetail, String> {
    use crate::trace::EventDetail;
    [EventDetail::Full, EventDetail::Digest]
        .into_iter()
        .find(|d| d.name() == s)
        .ok_or_else(|| format!("`{s}`: the event log is `full` or `digest`"))
}

/// The trace settings of `idcfd run`'s flags.
pub fn trace_options(rate_hz: Option<f64>, events: crate::trace::EventDetail) -> crate::trace::TraceOptions {
    crate::trace::TraceOptions { tf_period_ns: rate_hz.map(|hz| libm::round(1e9 / hz) as u64), events }
}

fn parse_seconds(s: &str) -> Result<SimTime, String> {
    let secs: f64 = s.parse().map_err(|e| format!("`{s}` is not a number of seconds: {e}"))?;
    SimTime::from_secs_f64(secs).map_err(|e| e.to_string())
}

/// Reads a scenario file (or the built-in default) and validates it.
pub fn load(path: Option<&PathBuf>) -> Result<(String, Scenario)> {
    let (name, _, scenario) = load_with_text(path)?;
    Ok((name, scenario))
}

/// [`load`], also returning the scenario's text.
pub fn load_with_text(path: Option<&PathBuf>) -> Result<(String, String, Scenario)> {
    load_registered(path, &models::detect::api::Registry::new())
}

/// [`load_with_text`] with user detectors: `detection.custom` may name those in `registry`.
pub fn load_registered(
    path: Option<&PathBuf>,
    registry: &models::detect::api::Registry,
) -> Result<(String, String, Scenario)> {
    let (name, text) = match path {
        Some(p) => {
            let name = p.display().to_string();
            let bytes = std::fs::read(p).map_err(|e| BadInput(format!("{name}: cannot read: {e}")))?;
            if bytes.len() > models::scenario::FILE_BYTES_MAX {
                return Err(BadInput(format!(
                    "{name}: {} bytes, more than the {} accepted",
                    bytes.len(),
                    models::scenario::FILE_BYTES_MAX
                ))
                .into());
            }
            let text = String::from_utf8(bytes).map_err(|e| {
                BadInput(format!(
                    "{name}: not UTF-8 (first bad byte at offset {})",
                    e.utf8_error().valid_up_to()
                ))
            })?;
            (name, text)
        }
        None => (crate::DEFAULT_SCENARIO.0.to_owned(), crate::DEFAULT_SCENARIO.1.to_owned()),
    };
    let scenario = Scenario::parse_with(&text, &name, registry)?;
    Ok((name, text, scenario))
}

/// The `--json` summary: the deterministic part plus wall-clock figures.
#[derive(Debug, Serialize)]
pub struct JsonSummary {
    #[serde(flatten)]
    run: RunSummary,
    wall_s: f64,
    realtime_factor: f64,
}

/// `idcfd run`.
pub fn run(a: &RunArgs, out: &mut dyn Write, err: &mut dyn Write) -> Result<()> {
    let (_, text, scenario) = load_registered(a.scenario.as_ref(), &a.registry)?;
    let seed = a.seed.unwrap_or(scenario.seed);
    let mut built = Built::new(&scenario, seed)?;
    let end = a.until.unwrap_or_else(|| built.end());
    let watch = Stopwatch::start();
    let result = match &a.trace {
        Some(path) => crate::trace::run_traced(
            &mut built,
            &text,
            end,
            path,
            trace_options(a.trace_rate_hz, a.trace_events),
        )?,
        None => built.sim.run_until(end, &mut NoRecorder).map(|_| ()),
    };
    let wall_s = watch.seconds();
    let summary = built.summary();
    if let Err(e) = result {
        writeln!(
            err,
            "run aborted after {} events at {}; fingerprint so far {}",
            summary.events,
            built.sim.now(),
            summary.fingerprint
        )?;
        return Err(e.into());
    }
    let realtime_factor = if wall_s > 0.0 { summary.sim_time_s / wall_s } else { f64::INFINITY };
    if a.json {
        let json = JsonSummary { run: summary, wall_s, realtime_factor };
        writeln!(out, "{}", serde_json::to_string_pretty(&json).context("serialising the summary")?)?;
    } else {
        writeln!(out, "scenario {}  seed {}  world {}", summary.scenario, summary.seed, summary.world)?;
        writeln!(
            out,
            "simulated {:.3} s, {} events, in {:.3} s wall ({:.0}x real time)",
            summary.sim_time_s, summary.events, wall_s, realtime_factor
        )?;
        writeln!(out, "fingerprint {}", summary.fingerprint)?;
        human_details(&summary, out)?;
    }
    Ok(())
}

/// The airship part of the human summary: vehicles, formation figures, faults and the values
/// drawn for them, network, re-plans.
fn human_details(s: &RunSummary, out: &mut dyn Write) -> Result<()> {
    if s.vehicles.is_empty() {
        return Ok(());
    }
    let count = |status: &str| s.vehicles.iter().filter(|v| v.status == status).count();
    writeln!(
        out,
        "vehicles: {} healthy, {} faulty, {} lost",
        count("healthy"),
        count("faulty"),
        count("lost")
    )?;
    for v in s.vehicles.iter().filter(|v| v.status != "healthy") {
        let lost = v.lost_at_s.map_or(String::new(), |t| format!(" at {t:.2} s"));
        writeln!(out, "  vehicle {}: {}{lost}, altitude {:.2} m", v.id, v.status, v.final_altitude_m)?;
    }
    if let Some(f) = &s.formation {
        let show = |x: Option<f64>| x.map_or("n/a".to_owned(), |x| format!("{x:.3} m"));
        let at = match (f.min_separation_time_s, f.min_separation_pair) {
            (Some(t), Some([a, b])) => format!(" (vehicles {a} and {b} at {t:.1} s)"),
            _ => String::new(),
        };
        writeln!(
            out,
            "formation: spacing error {} RMS, closest approach {}{at}",
            show(f.spacing_error_rms_m),
            show(f.min_separation_m)
        )?;
    }
    for c in &s.collisions {
        writeln!(
            out,
            "collision: vehicles {} and {} at {:.2} s ({:.2} m/s){}",
            c.vehicles[0],
            c.vehicles[1],
            c.time_s,
            c.relative_speed_mps,
            if c.faulty.is_empty() { String::new() } else { format!(", faulty: {:?}", c.faulty) }
        )?;
    }
    for f in &s.faults {
        let motor = f.motor.map_or(String::new(), |m| format!(" motor {m}"));
        let size = f.magnitude.map_or(String::new(), |m| format!(", magnitude {m:.3}"));
        writeln!(out, "fault: vehicle {}{motor} {} at {:.2} s{size}", f.vehicle, f.kind, f.onset_s)?;
    }
    for d in &s.drawn {
        writeln!(out, "drawn: {} = {}", d.path, d.value)?;
    }
    for d in &s.detections {
        let onset = s.faults.iter().filter(|f| f.vehicle == d.suspect).map(|f| f.onset_s).reduce(f64::min);
        let lost_at = s.vehicles.iter().find(|v| v.id == d.suspect).and_then(|v| v.lost_at_s);
        let delay = match (onset, lost_at) {
            (Some(t0), _) if d.time_s >= t0 => format!(", {:.2} s after its fault", d.time_s - t0),
            (_, Some(t)) if d.time_s >= t => format!(", {:.2} s after it was lost", d.time_s - t),
            _ => ", a vehicle with no fault: false alarm".to_owned(),
        };
        writeln!(
            out,
            "detection: {} on vehicle {} flags vehicle {} at {:.2} s{delay}",
            d.detector, d.monitor, d.suspect, d.time_s
        )?;
    }
    for r in &s.reconfigurations {
        let to =
            r.to.map_or("leads the formation".to_owned(), |t| format!("follows {t} at {:.1} m", r.range_m));
        let settled =
            r.settled_after_s.map_or("not settled".to_owned(), |t| format!("settled after {t:.1} s"));
        writeln!(out, "re-attachment: vehicle {} {to} from {:.2} s ({settled})", r.vehicle, r.time_s)?;
    }
    for r in &s.replans {
        writeln!(
            out,
            "re-plan: vehicle {} at {:.2} s around threat {}{}",
            r.vehicle,
            r.time_s,
            r.threat,
            if r.ok { "" } else { " failed: kept the old path" }
        )?;
    }
    if let Some(n) = &s.network {
        writeln!(
            out,
            "network: {} sent, {} delivered, {} lost ({} to outages)",
            n.sent, n.delivered, n.lost, n.lost_outage
        )?;
    }
    if let Some(m) = &s.mission {
        let moved =
            m.red_relocations.map_or(String::new(), |k| format!(" at the start, red moved {k} times"));
        writeln!(
            out,
            "mission: {} policy, {} information, zones hold [{}]{moved}",
            m.policy,
            m.info,
            m.truth.join(", ")
        )?;
        for f in &m.formations {
            let reached =
                f.reached_target_at_s.map_or("not reached".to_owned(), |t| format!("reached at {t:.1} s"));
            writeln!(
                out,
                "  formation {}: {} {reached}, {} survivors",
                f.id,
                f.route.join(" -> "),
                f.survivors
            )?;
            for r in &f.split_routes {
                writeln!(out, "    split off: {}", r.join(" -> "))?;
            }
        }
        for e in &m.engagements {
            writeln!(
                out,
                "  engagement: zone {} on formation {} at {:.1} s, {} hit",
                e.zone, e.formation, e.time_s, e.hit
            )?;
        }
        // What told the mission of each loss (issue 17): the decisions know of no other.
        for k in &m.known_losses {
            let lost =
                k.lost_at_s.map_or("not lost (a false alarm)".to_owned(), |t| format!("lost at {t:.2} s"));
            let known = match (k.known_at_s, k.by, k.monitor) {
                (Some(t), Some(by), Some(monitor)) => format!("known at {t:.3} s ({by} by {monitor})"),
                _ => "never known".to_owned(),
            };
            let replan =
                k.replan_delay_s.map_or(String::new(), |d| format!(", re-plan {d:.3} s after the loss"));
            writeln!(out, "  vehicle {} {lost}: {known}{replan}", k.vehicle)?;
        }
        for f in &m.known_faults {
            writeln!(
                out,
                "  vehicle {} flagged {} by {} at {:.2} s, known at {:.3} s: {}",
                f.vehicle, f.by, f.monitor, f.raised_at_s, f.known_at_s, f.action
            )?;
        }
        writeln!(
            out,
            "  munitions delivered {} ({} fired), {} vehicles lost, {} decisions",
            m.munitions_delivered,
            m.munitions_fired,
            m.vehicles_lost,
            m.decisions.len()
        )?;
    }
    Ok(())
}

/// The `--json` result of `idcfd check`.
#[derive(Debug, Serialize)]
struct CheckReport<'a> {
    file: &'a str,
    name: &'a str,
    duration_s: f64,
    warnings: &'a [models::scenario::Warning],
}

/// `idcfd check`.
pub fn check(a: &CheckArgs, out: &mut dyn Write) -> Result<()> {
    if let Some(field) = &a.explain {
        return explain(field, out);
    }
    let (name, scenario) = load(a.scenario.as_ref())?;
    let warnings = models::scenario::warnings(&scenario);
    if a.json {
        let report = CheckReport {
            file: &name,
            name: &scenario.name,
            duration_s: scenario.duration.as_secs_f64(),
            warnings: &warnings,
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&report).context("serialising the check")?)?;
    } else {
        writeln!(out, "{name}: ok ({}, {} simulated)", scenario.name, scenario.duration)?;
        for w in &warnings {
            writeln!(out, "{name}: warning: {}: {}", w.path, w.message)?;
        }
    }
    if a.deny_warnings && !warnings.is_empty() {
        return Err(
            BadInput(format!("{name}: {} warning(s), denied by --deny-warnings", warnings.len())).into()
        );
    }
    Ok(())
}

/// The scenario reference, for `--explain`.
const SCENARIO_DOC: &str = include_str!("../../docs/scenario.md");

/// `idcfd check --explain FIELD`: the rows of docs/scenario.md whose first cell names `field`
/// (a bare field or variant name, or `Section.field`), each under its section's heading.
fn explain(field: &str, out: &mut dyn Write) -> Result<()> {
    let (section, name) = match field.split_once('.') {
        Some((s, n)) if s.chars().next().is_some_and(char::is_uppercase) => (Some(s), n),
        _ => (None, field),
    };
    let mut heading = "";
    let mut header = "";
    let mut found = 0;
    for line in SCENARIO_DOC.lines() {
        if line.starts_with("### ") {
            heading = line;
            header = "";
        } else if line.starts_with("| field") || line.starts_with("| variant") {
            header = line;
        } else if let Some(rest) = line.strip_prefix("| `") {
            let cell = rest.split('`').next().unwrap_or("");
            let last = cell.rsplit('.').next().unwrap_or(cell);
            let in_section = section.is_none_or(|s| heading.contains(&format!("`{s}`")));
            if in_section && (cell == name || last == name) {
                writeln!(out, "{heading}\n{header}\n{line}\n")?;
                found += 1;
            }
        }
    }
    if found == 0 {
        return Err(BadInput(format!("no field or variant `{field}` in docs/scenario.md")).into());
    }
    Ok(())
}
