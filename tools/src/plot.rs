//! `idcfd plot FILE --out DIR`: figures from a trace, each as SVG and PNG.
//!
//! A trace is told by its MCAP magic bytes; a sweep or campaign file (JSON) is drawn by
//! `plot_summary.rs` instead.
//!
//! Pure Rust: plotters with its SVG and bitmap backends, text by ab_glyph from the DejaVu Sans
//! font embedded in the binary (`tools/fonts/`), PNG encoded by the `image` crate. No system font
//! or C library is involved. Figures:
//! - `trajectories_2d`: x–y paths of every vehicle, the leaders' planned paths, threat discs,
//!   detections marked where the suspect was (as the paper's Fig. 7(b), Fig. 8), and the closest
//!   approach of two vehicles (ringed, with its distance, pair and time);
//! - `trajectories_3d`: the same in 3D with altitude (Fig. 7(a));
//! - `snapshots`: the formation at chosen times (`--at`, default: just before the first fault,
//!   10 s after it, and 100 s after it; Fig. 8(a)–(b));
//! - `altitude`: altitude of every vehicle against time;
//! - `dafd`: every monitor's evaluated DAFD residual J_r with the threshold and the detections,
//!   over the run and zoomed on the first DAFD detection;
//! - `dnfd`: every monitor's own-test count K with its threshold n_s, and F;
//! - `network`: packets sent, delivered and lost per second, from the event log.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context as _, Result, anyhow};
use clap::Args;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use crate::palette::color;
use crate::stats::upper_median;
use crate::trace::{Trace, load_trace};

/// Arguments of `idcfd plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A trace written by `idcfd run --trace`, or a sweep or campaign file (`--out F.json`).
    pub trace: PathBuf,
    /// Directory for the figures (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Snapshot times, s, comma-separated (default: around the first fault).
    #[arg(long, value_delimiter = ',')]
    pub at: Vec<f64>,
}

/// The first bytes of every MCAP file (its specification, "Magic").
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// What the figures need, from a trace's messages.
#[derive(Debug, Default)]
struct Data {
    /// Per vehicle id: (t, x, y, altitude).
    tracks: BTreeMap<u32, Vec<(f64, f64, f64, f64)>>,
    /// Vehicles that ended healthy (the figures' ranges follow them; the others are clipped).
    healthy: Vec<u32>,
    /// Per vehicle id: (t, J_r), and the threshold.
    residuals: BTreeMap<u32, Vec<(f64, f64)>>,
    threshold: Option<f64>,
    /// Per vehicle id: (t, K, n_s, F).
    dnfd: BTreeMap<u32, Vec<(f64, f64, f64, bool)>>,
    /// (t, message) of /log.
    logs: Vec<(f64, String)>,
    /// The planned paths, and threat discs (x, y, r).
    paths: Vec<Vec<(f64, f64)>>,
    threats: Vec<(f64, f64, f64)>,
    /// Network per second: (sent, delivered).
    network: BTreeMap<u64, (u64, u64)>,
}

fn vehicle_of(topic: &str) -> Option<u32> {
    topic.strip_prefix("/airship/")?.split('/').next()?.parse().ok()
}

fn gather(t: &Trace) -> Data {
    let mut d = Data::default();
    let f = |v: &Value, k: &str| v.get(k).and_then(Value::as_f64);
    for (topic, ns, v) in &t.messages {
        let time = *ns as f64 * 1e-9;
        if topic.ends_with("/state") {
            if let (Some(id), Some(x), Some(y), Some(z)) =
                (vehicle_of(topic), f(v, "x_m"), f(v, "y_m"), f(v, "altitude_m"))
            {
                d.tracks.entry(id).or_default().push((time, x, y, z));
                let ok = v.get("status").and_then(Value::as_str) == Some("healthy");
                match (ok, d.healthy.contains(&id)) {
                    (true, false) => d.healthy.push(id),
                    (false, true) => d.healthy.retain(|h| *h != id),
                    (true, true) | (false, false) => {}
                }
            }
        } else if topic.ends_with("/detector") {
            let Some(id) = vehicle_of(topic) else { continue };
            if let Some(j) = f(v, "dafd_residual_m") {
                d.residuals.entry(id).or_default().push((time, j));
            }
            d.threshold = d.threshold.or(f(v, "dafd_threshold_m"));
            if let (Some(k), Some(n), Some(ns)) = (f(v, "own_inside"), f(v, "own_samples"), f(v, "own_ns")) {
                let fv = v.get("f").and_then(Value::as_bool).unwrap_or(false);
                let _ = n;
                d.dnfd.entry(id).or_default().push((time, k, ns, fv));
            }
        } else if topic == "/log" {
            if let Some(m) = v.get("message").and_then(Value::as_str) {
                d.logs.push((time, m.to_owned()));
            }
        } else if topic == "/scene" || topic == crate::trace::PATHS_TOPIC {
            for e in v["entities"].as_array().map_or(&[][..], Vec::as_slice) {
                let id = e["id"].as_str().unwrap_or("");
                if id.starts_with("path_") {
                    for l in e["lines"].as_array().map_or(&[][..], Vec::as_slice) {
                        let pts: Vec<(f64, f64)> = l["points"]
                            .as_array()
                            .map_or(&[][..], Vec::as_slice)
                            .iter()
                            .filter_map(|p| Some((p["x"].as_f64()?, p["y"].as_f64()?)))
                            .collect();
                        if !pts.is_empty() && !d.paths.contains(&pts) {
                            d.paths.push(pts);
                        }
                    }
                } else if id.starts_with("threat_") {
                    for c in e["cylinders"].as_array().map_or(&[][..], Vec::as_slice) {
                        let th = (
                            c["pose"]["position"]["x"].as_f64().unwrap_or(0.0),
                            c["pose"]["position"]["y"].as_f64().unwrap_or(0.0),
                            c["size"]["x"].as_f64().unwrap_or(0.0) / 2.0,
                        );
                        if !d.threats.contains(&th) {
                            d.threats.push(th);
                        }
                    }
                }
            }
        }
    }
    for e in &t.events {
        let sec = e.time_ns() / 1_000_000_000;
        match e.kind.as_str() {
            "Send" => d.network.entry(sec).or_default().0 += 1,
            "Deliver" => {
                // Count a delivery in the second its packet was sent: from, to, seq, sent_ns.
                let p = e.payload();
                let sent = p
                    .get(1 + 16..1 + 24)
                    .map_or(e.time_ns(), |b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
                d.network.entry(sent / 1_000_000_000).or_default().1 += 1;
            }
            _ => {}
        }
    }
    d
}

/// Splits a time series where samples are more than 0.25 s apart (a detector that stopped).
fn segments<T: Copy>(s: &[T], t: impl Fn(&T) -> f64) -> Vec<Vec<T>> {
    let mut out: Vec<Vec<T>> = Vec::new();
    for (k, x) in s.iter().enumerate() {
        if k == 0 || t(x) - t(&s[k - 1]) > 0.25 {
            out.push(Vec::new());
        }
        if let Some(last) = out.last_mut() {
            last.push(*x);
        }
    }
    out
}

fn healthy(d: &Data) -> impl Iterator<Item = &Vec<(f64, f64, f64, f64)>> {
    d.tracks.iter().filter(|(id, _)| d.healthy.contains(id) || d.healthy.is_empty()).map(|(_, t)| t)
}

/// Detections parsed from the log: (t, detector, monitor, suspect).
fn detections(d: &Data) -> Vec<(f64, String, u32, u32)> {
    d.logs
        .iter()
        .filter_map(|(t, m)| {
            let (det, rest) = m.split_once(": vehicle ")?;
            let (mon, sus) = rest.split_once(" flags vehicle ")?;
            // "DAFD: vehicle 3 flags vehicle 2 at 241.9 s" (tools/src/trace/log.rs).
            let sus = sus.split_whitespace().next()?;
            Some((*t, det.to_owned(), mon.parse().ok()?, sus.parse().ok()?))
        })
        .collect()
}

/// The closest approach of two vehicles' centres in the trace (3D, at the samples both were
/// traced): (distance m, vehicle a, vehicle b, time s, where a was, where b was).
type Closest = (f64, u32, u32, f64, (f64, f64), (f64, f64));

fn closest_approach(d: &Data) -> Option<Closest> {
    let mut at = BTreeMap::<i64, Vec<(u32, f64, f64, f64)>>::new();
    for (&id, tr) in &d.tracks {
        for p in tr {
            at.entry(libm::round(p.0 * 1000.0) as i64).or_default().push((id, p.1, p.2, p.3));
        }
    }
    let mut best: Option<Closest> = None;
    for (ms, vs) in &at {
        for (k, a) in vs.iter().enumerate() {
            for b in &vs[k + 1..] {
                let (dx, dy, dz) = (a.1 - b.1, a.2 - b.2, a.3 - b.3);
                let dist = libm::sqrt(dx * dx + dy * dy + dz * dz);
                if best.is_none_or(|x| dist < x.0) {
                    best =
                        Some((dist, a.0.min(b.0), a.0.max(b.0), *ms as f64 / 1000.0, (a.1, a.2), (b.1, b.2)));
                }
            }
        }
    }
    best
}

fn faults(d: &Data) -> Vec<f64> {
    d.logs.iter().filter(|(_, m)| m.starts_with("fault ")).map(|(t, _)| *t).collect()
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if lo.is_finite() && hi > lo { (lo, hi) } else { (0.0, 1.0) }
}

fn pad((lo, hi): (f64, f64), frac: f64) -> std::ops::Range<f64> {
    let m = (hi - lo) * frac;
    (lo - m)..(hi + m)
}

fn e2s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn trajectories_2d<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &Data,
    _: &[f64],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let xs = span(healthy(d).flatten().map(|p| p.1).chain(d.paths.iter().flatten().map(|p| p.0)));
    let ys = span(healthy(d).flatten().map(|p| p.2).chain(d.paths.iter().flatten().map(|p| p.1)));
    let mut c = ChartBuilder::on(root)
        .caption("Trajectories (x–y): paths, planned PH path, detections", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(pad(xs, 0.05), pad(ys, 0.05))
        .map_err(e2s)?;
    c.configure_mesh().x_desc("x, m").y_desc("y, m").draw().map_err(e2s)?;
    for p in &d.paths {
        c.draw_series(LineSeries::new(p.iter().copied(), ShapeStyle::from(&BLACK.mix(0.3)).stroke_width(6)))
            .map_err(e2s)?;
    }
    for &(x, y, r) in &d.threats {
        c.draw_series(std::iter::once(Circle::new((x, y), 3, RED.filled()))).map_err(e2s)?;
        let ring: Vec<(f64, f64)> = (0..=72)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 72.0;
                (x + r * libm::cos(a), y + r * libm::sin(a))
            })
            .collect();
        c.draw_series(LineSeries::new(ring, RED.stroke_width(2))).map_err(e2s)?;
    }
    for (i, (id, tr)) in d.tracks.iter().enumerate() {
        c.draw_series(LineSeries::new(tr.iter().map(|p| (p.1, p.2)), color(i).stroke_width(1)))
            .map_err(e2s)?
            .label(format!("vehicle {id}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color(i).stroke_width(3)));
    }
    for (t, det, _, sus) in detections(d) {
        if let Some(p) = d.tracks.get(&sus).and_then(|tr| tr.iter().find(|p| p.0 >= t)) {
            c.draw_series(std::iter::once(Cross::new((p.1, p.2), 8, RED.stroke_width(3)))).map_err(e2s)?;
            c.draw_series(std::iter::once(Text::new(
                format!("{det} → {sus}"),
                (p.1, p.2),
                ("sans-serif", 16),
            )))
            .map_err(e2s)?;
        }
    }
    if let Some((dist, a, b, t, pa, pb)) = closest_approach(d) {
        for p in [pa, pb] {
            c.draw_series(std::iter::once(Circle::new(p, 7, BLUE.stroke_width(2)))).map_err(e2s)?;
        }
        c.draw_series(std::iter::once(Text::new(
            format!("closest approach {dist:.2} m ({a}–{b} at {t:.1} s)"),
            pa,
            ("sans-serif", 16),
        )))
        .map_err(e2s)?;
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::MiddleMiddle)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(e2s)?;
    root.present().map_err(e2s)
}

fn trajectories_3d<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &Data,
    _: &[f64],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let xs = span(healthy(d).flatten().map(|p| p.1));
    let ys = span(healthy(d).flatten().map(|p| p.2));
    // Vehicles that fly away would flatten the rest: clip altitude at 3× the (upper) median
    // final value.
    let finals: Vec<f64> = d.tracks.values().filter_map(|tr| tr.last().map(|p| p.3)).collect();
    let top = upper_median(&finals).unwrap_or(10.0).max(1.0) * 3.0;
    let mut c = ChartBuilder::on(root)
        .caption("Trajectories in 3D (altitude clipped)", ("sans-serif", 22))
        .margin(12)
        .build_cartesian_3d(pad(xs, 0.05), 0.0..top, pad(ys, 0.05))
        .map_err(e2s)?;
    c.with_projection(|mut p| {
        p.pitch = 0.5;
        p.yaw = 0.6;
        p.scale = 0.85;
        p.into_matrix()
    });
    c.configure_axes().draw().map_err(e2s)?;
    let (xr, yr) = (pad(xs, 0.05), pad(ys, 0.05));
    for (i, tr) in d.tracks.values().enumerate() {
        // Stop a track where it leaves the box (a vehicle flying away).
        let inside = tr.iter().take_while(|p| xr.contains(&p.1) && yr.contains(&p.2));
        c.draw_series(LineSeries::new(inside.map(|p| (p.1, p.3.min(top), p.2)), color(i).stroke_width(1)))
            .map_err(e2s)?;
    }
    root.present().map_err(e2s)
}

fn snapshot_times(d: &Data, at: &[f64]) -> Vec<f64> {
    if !at.is_empty() {
        return at.to_vec();
    }
    match faults(d).first() {
        Some(&tf) => vec![tf - 1.0, tf + 10.0, tf + 100.0],
        None => {
            let end = d.tracks.values().filter_map(|t| t.last().map(|p| p.0)).fold(0.0, f64::max);
            vec![end / 3.0, 2.0 * end / 3.0, end]
        }
    }
}

fn snapshots<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data, at: &[f64]) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let times = snapshot_times(d, at);
    let panels = root.split_evenly((1, times.len().max(1)));
    for (panel, &t) in panels.iter().zip(&times) {
        let pts: Vec<(u32, f64, f64, f64)> = d
            .tracks
            .iter()
            .filter_map(|(id, tr)| tr.iter().find(|p| p.0 >= t).map(|p| (*id, p.1, p.2, p.3)))
            .collect();
        // Centre on the healthy vehicles near the (upper) median, 50 m across.
        let xs: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let ys: Vec<f64> = pts.iter().map(|p| p.2).collect();
        let (cx, cy) = (upper_median(&xs).unwrap_or(0.0), upper_median(&ys).unwrap_or(0.0));
        let mut c = ChartBuilder::on(panel)
            .caption(format!("t = {t:.1} s"), ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d((cx - 25.0)..(cx + 25.0), (cy - 25.0)..(cy + 25.0))
            .map_err(e2s)?;
        c.configure_mesh().x_desc("x, m").y_desc("y, m").draw().map_err(e2s)?;
        for (i, &(id, x, y, z)) in pts.iter().enumerate() {
            let low = z < 3.0;
            let style = if low { color(i).stroke_width(2) } else { color(i).filled() };
            c.draw_series(std::iter::once(Circle::new((x, y), 6, style))).map_err(e2s)?;
            c.draw_series(std::iter::once(Text::new(
                format!("{id} ({z:.0} m)"),
                (x + 0.8, y + 0.8),
                ("sans-serif", 14),
            )))
            .map_err(e2s)?;
        }
    }
    root.present().map_err(e2s)
}

fn altitude<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data, _: &[f64]) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let ts = span(d.tracks.values().flatten().map(|p| p.0));
    let mut c = ChartBuilder::on(root)
        .caption("Altitude of every vehicle (clipped at 15 m)", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(ts.0..ts.1, 0.0..15.0)
        .map_err(e2s)?;
    c.configure_mesh().x_desc("t, s").y_desc("altitude, m").draw().map_err(e2s)?;
    for (i, (id, tr)) in d.tracks.iter().enumerate() {
        c.draw_series(LineSeries::new(tr.iter().map(|p| (p.0, p.3.min(15.0))), color(i)))
            .map_err(e2s)?
            .label(format!("vehicle {id}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color(i).stroke_width(3)));
    }
    c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(e2s)?;
    root.present().map_err(e2s)
}

fn residual_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &Data,
    range: std::ops::Range<f64>,
    title: &str,
) -> Result<(), String> {
    let top = d.threshold.unwrap_or(0.3) * 3.0;
    let mut c = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(range.clone(), 0.0..top)
        .map_err(e2s)?;
    c.configure_mesh().x_desc("t, s").y_desc("J_r, m").draw().map_err(e2s)?;
    for (i, (id, r)) in d.residuals.iter().enumerate() {
        let inside: Vec<(f64, f64)> = r.iter().filter(|p| range.contains(&p.0)).copied().collect();
        for (k, seg) in segments(&inside, |p| p.0).into_iter().enumerate() {
            let s = c
                .draw_series(LineSeries::new(seg.into_iter().map(|p| (p.0, p.1.min(top))), color(i)))
                .map_err(e2s)?;
            if k == 0 {
                s.label(format!("monitor {id}")).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color(i).stroke_width(3))
                });
            }
        }
    }
    if let Some(th) = d.threshold {
        c.draw_series(LineSeries::new([(range.start, th), (range.end, th)], BLACK.stroke_width(2)))
            .map_err(e2s)?
            .label("J_th")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(2)));
    }
    for (t, det, mon, sus) in detections(d).into_iter().filter(|x| x.1 == "DAFD" && range.contains(&x.0)) {
        c.draw_series(LineSeries::new([(t, 0.0), (t, top)], RED.stroke_width(2))).map_err(e2s)?;
        c.draw_series(std::iter::once(Text::new(
            format!("{det} {mon}→{sus}"),
            (t, top * 0.9),
            ("sans-serif", 15),
        )))
        .map_err(e2s)?;
    }
    c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(e2s)
}

fn dafd<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data, _: &[f64]) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 / 2);
    let ts = span(d.residuals.values().flatten().map(|p| p.0));
    residual_panel(&top, d, ts.0..ts.1, "DAFD residual J_r of every monitor, threshold, detections")?;
    let first = detections(d).into_iter().find(|x| x.1 == "DAFD").map_or(ts.0 + 10.0, |x| x.0);
    residual_panel(&bottom, d, (first - 15.0)..(first + 15.0), "zoom on the first DAFD detection")?;
    root.present().map_err(e2s)
}

fn dnfd<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data, _: &[f64]) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let ts = span(d.dnfd.values().flatten().map(|p| p.0));
    let areas = root.split_evenly((d.dnfd.len().clamp(1, 8), 1));
    for (area, (id, s)) in areas.iter().zip(&d.dnfd) {
        let mut c = ChartBuilder::on(area)
            .caption(
                format!("DNFD on vehicle {id}: K (inside the band) and n_s; F = 1 in red"),
                ("sans-serif", 14),
            )
            .margin(4)
            .x_label_area_size(20)
            .y_label_area_size(40)
            .build_cartesian_2d(ts.0..ts.1, 0.0..11.0)
            .map_err(e2s)?;
        c.configure_mesh().y_labels(3).x_labels(10).draw().map_err(e2s)?;
        for seg in segments(s, |p| p.0) {
            c.draw_series(LineSeries::new(seg.iter().map(|p| (p.0, p.1)), BLUE)).map_err(e2s)?;
            c.draw_series(LineSeries::new(seg.iter().map(|p| (p.0, p.2)), BLACK.stroke_width(1)))
                .map_err(e2s)?;
        }
        c.draw_series(s.iter().filter(|p| p.3).map(|p| Circle::new((p.0, 10.5), 2, RED.filled())))
            .map_err(e2s)?;
    }
    root.present().map_err(e2s)
}

fn network<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data, _: &[f64]) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let ts = span(d.network.keys().map(|k| *k as f64));
    let top = d.network.values().map(|v| v.0).max().unwrap_or(1) as f64 * 1.2;
    let mut c = ChartBuilder::on(root)
        .caption("Network: packets per second (by send time)", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(ts.0..ts.1 + 1.0, 0.0..top.max(1.0))
        .map_err(e2s)?;
    c.configure_mesh().x_desc("t, s").y_desc("packets / s").draw().map_err(e2s)?;
    let series =
        |f: fn(&(u64, u64)) -> f64| d.network.iter().map(move |(k, v)| (*k as f64, f(v))).collect::<Vec<_>>();
    c.draw_series(LineSeries::new(series(|v| v.0 as f64), BLACK))
        .map_err(e2s)?
        .label("sent")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(3)));
    c.draw_series(LineSeries::new(series(|v| v.1 as f64), GREEN))
        .map_err(e2s)?
        .label("delivered")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], GREEN.stroke_width(3)));
    c.draw_series(LineSeries::new(series(|v| v.0.saturating_sub(v.1) as f64), RED))
        .map_err(e2s)?
        .label("lost")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RED.stroke_width(3)));
    c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(e2s)?;
    root.present().map_err(e2s)
}

/// Draws one figure as SVG and as PNG.
macro_rules! both {
    ($out:expr, $name:expr, $size:expr, $f:ident, $d:expr, $at:expr) => {{
        let (s, p) = ($out.join(format!("{}.svg", $name)), $out.join(format!("{}.png", $name)));
        {
            let root = SVGBackend::new(&s, $size).into_drawing_area();
            $f(&root, $d, $at).map_err(|e| anyhow!("drawing {}: {e}", s.display()))?;
        }
        {
            let root = BitMapBackend::new(&p, $size).into_drawing_area();
            $f(&root, $d, $at).map_err(|e| anyhow!("drawing {}: {e}", p.display()))?;
        }
        [s, p]
    }};
}

/// `idcfd plot`: the figures written, in order.
pub fn plot(a: &PlotArgs) -> Result<Vec<PathBuf>> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the embedded font does not load"))?;
    let bytes = std::fs::read(&a.trace)
        .map_err(|e| crate::exit::BadInput(format!("{}: cannot read: {e}", a.trace.display())))?;
    if !bytes.starts_with(MCAP_MAGIC) {
        let summary = crate::plot_summary::read(&a.trace, &bytes)?;
        return crate::plot_summary::plot(&a.trace, &summary, &a.out);
    }
    let t = load_trace(&a.trace, true)?;
    let d = gather(&t);
    if d.tracks.is_empty() {
        anyhow::bail!(crate::exit::BadInput(format!(
            "{}: no airship state topics to plot",
            a.trace.display()
        )));
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut files = Vec::new();
    files.extend(both!(a.out, "trajectories_2d", (1100, 1000), trajectories_2d, &d, &a.at));
    files.extend(both!(a.out, "trajectories_3d", (1100, 900), trajectories_3d, &d, &a.at));
    files.extend(both!(a.out, "snapshots", (1500, 540), snapshots, &d, &a.at));
    files.extend(both!(a.out, "altitude", (1100, 600), altitude, &d, &a.at));
    files.extend(both!(a.out, "dafd", (1100, 900), dafd, &d, &a.at));
    files.extend(both!(a.out, "dnfd", (1100, 1200), dnfd, &d, &a.at));
    files.extend(both!(a.out, "network", (1100, 500), network, &d, &a.at));
    if let Some(dmg) = &t.damage {
        anyhow::bail!(crate::exit::BadInput(format!(
            "{}: plotted what was read ({} events), then the trace is damaged: {dmg}",
            a.trace.display(),
            t.events.len()
        )));
    }
    Ok(files)
}
