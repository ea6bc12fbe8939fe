//! `idcfd plot` of a sweep or a campaign file: detection curves with their intervals, as SVG and PNG.
//!
//! A sweep file (`idcfd sweep --out`, keys `vary` and `cells`) gives curves against its first varied
//! path, one line per value of the second (more than two varied paths are refused, exit 3):
//! - `sweep_detection`: the probability that a begun fault is detected, per detector name (the
//!   faulty vehicles it named, `detection.by_detector.NAME.named_faulty`: DAFD, DNFD, PROXIMITY or
//!   a user's) and by any detector (`detection.faults.detected`), with exact 95 % intervals;
//! - `sweep_delay`: the delay of the first detections, and of each detector's first naming, s,
//!   median with p10–p90 bars;
//! - `sweep_healthy`: the fraction of runs naming, and of runs expelling, a healthy vehicle, and
//!   of runs each detector named a healthy vehicle in, with their intervals.
//!
//! The per-detector lines are drawn against one varied path only.
//!
//! A campaign file (`idcfd campaign --out`, keys `aggregate` and `runs`) gives:
//! - `campaign_false_alarms`: the change test's changed windows per window of each monitor
//!   (`detection.change_test.by_monitor`), for the scenario's test and the paper's, with intervals;
//! - `campaign_healthy_expelled`: runs by the number of healthy vehicles they expelled;
//! - `campaign_closest_approach`: each run's closest approach of two vehicles against its seed, the
//!   campaign's closest (`aggregate.closest_approach`: distance, seed, time and pair) in the title.
//!
//! Fields are those of docs/aggregate.md; a missing field draws nothing rather than failing, so that
//! a sweep of a scenario without detectors still plots (empty axes, the legend says so).

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, anyhow, bail};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use crate::exit::BadInput;
use crate::stats::clopper_pearson_95;

/// One point of a curve: x, y and an optional interval [lo, hi] of y.
type Point = (f64, f64, Option<(f64, f64)>);

/// One curve of a figure.
struct Series {
    label: String,
    points: Vec<Point>,
}

/// A figure of curves against one axis: titles and axis descriptions with units.
struct Curves {
    title: String,
    x_desc: String,
    y_desc: String,
    /// Tick labels of x when the varied values are not numbers (x is then their index).
    x_names: Option<Vec<String>>,
    /// y range; `None`: from the points.
    y_range: Option<(f64, f64)>,
    series: Vec<Series>,
    /// Said in the legend area when no series has a point.
    empty: &'static str,
}

/// What a JSON summary file holds.
#[derive(Debug)]
pub enum Summary {
    /// A sweep (`vary`, `cells`).
    Sweep(Value),
    /// A campaign (`aggregate`, `runs`).
    Campaign(Value),
    /// The `--json` output of `idcfd calibrate --thresholds` (`thresholds.rows`).
    Calibration(Value),
}

/// Reads a sweep or campaign file, told apart by its keys; anything else is bad input (exit 3).
pub fn read(path: &Path, bytes: &[u8]) -> Result<Summary> {
    let kinds = "not an idcfd trace (no MCAP magic), sweep file (keys vary, cells), campaign file (keys aggregate, runs) or calibration file (calibrate --thresholds --json: key thresholds.rows)";
    let Ok(v) = serde_json::from_slice::<Value>(bytes) else {
        bail!(BadInput(format!("{}: {kinds}", path.display())));
    };
    let has = |k: &str| v.get(k).is_some();
    if has("vary") && has("cells") {
        Ok(Summary::Sweep(v))
    } else if has("aggregate") && has("runs") {
        Ok(Summary::Campaign(v))
    } else if v.get("thresholds").and_then(|t| t.get("rows")).is_some_and(Value::is_array) {
        Ok(Summary::Calibration(v))
    } else {
        bail!(BadInput(format!("{}: {kinds}", path.display())))
    }
}

/// Draws the figures of a summary into `out`: the files written, in order.
pub fn plot(path: &Path, s: &Summary, out: &Path) -> Result<Vec<PathBuf>> {
    let figures = match s {
        Summary::Sweep(v) => sweep_figures(path, v)?,
        Summary::Campaign(v) => {
            let mut f = campaign_figures(&v["aggregate"]);
            f.push(("campaign_closest_approach", closest_approach_figure(v)));
            f
        }
        Summary::Calibration(v) => calibration_figures(&v["thresholds"]),
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut files = Vec::new();
    for (name, fig) in &figures {
        let (svg, png) = (out.join(format!("{name}.svg")), out.join(format!("{name}.png")));
        draw(&SVGBackend::new(&svg, (1000, 650)).into_drawing_area(), fig)
            .map_err(|e| anyhow!("drawing {}: {e}", svg.display()))?;
        draw(&BitMapBackend::new(&png, (1000, 650)).into_drawing_area(), fig)
            .map_err(|e| anyhow!("drawing {}: {e}", png.display()))?;
        files.extend([svg, png]);
    }
    Ok(files)
}

/// A rate `{count, of, rate, ci95}` as (rate, [lo, hi]); `None` when it has no trials.
fn rate(v: &Value) -> Option<(f64, (f64, f64))> {
    let ci = v.get("ci95")?.as_array()?;
    Some((v.get("rate")?.as_f64()?, (ci.first()?.as_f64()?, ci.get(1)?.as_f64()?)))
}

/// The short text of a varied value: numbers and strings as written.
fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null | Value::Bool(_) | Value::Number(_) | Value::Array(_) | Value::Object(_) => v.to_string(),
    }
}

fn sweep_figures(path: &Path, doc: &Value) -> Result<Vec<(&'static str, Curves)>> {
    let bad = |m: String| anyhow!(BadInput(format!("{}: {m}", path.display())));
    let vary = doc["vary"].as_array().ok_or_else(|| bad("vary: not a list".to_owned()))?;
    let cells = doc["cells"].as_array().ok_or_else(|| bad("cells: not a list".to_owned()))?;
    let paths: Vec<&str> = vary.iter().filter_map(|v| v["path"].as_str()).collect();
    if paths.len() != vary.len() || paths.is_empty() {
        return Err(bad("vary: every entry needs a path, and one at least".to_owned()));
    }
    if paths.len() > 2 {
        return Err(bad(format!(
            "vary: {} varied paths; plot draws one (x) or two (one line per value of the second)",
            paths.len()
        )));
    }
    let xs: Vec<Value> = vary[0]["values"].as_array().cloned().unwrap_or_default();
    let numeric = xs.iter().all(Value::is_number);
    let x_of = |v: &Value| -> Option<f64> {
        if numeric { v.as_f64() } else { xs.iter().position(|x| x == v).map(|i| i as f64) }
    };
    let groups: Vec<Value> = match vary.get(1) {
        Some(g) => g["values"].as_array().cloned().unwrap_or_default(),
        None => vec![Value::Null],
    };
    // Per group (a value of the second path, or the one group), the cells in x order.
    let group_cells = |g: &Value| -> Vec<(f64, &Value)> {
        let mut v: Vec<(f64, &Value)> = cells
            .iter()
            .filter(|c| paths.get(1).is_none_or(|p| &c["values"][*p] == g))
            .filter_map(|c| Some((x_of(&c["values"][paths[0]])?, &c["aggregate"])))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let suffix = |g: &Value| match paths.get(1) {
        Some(p) => format!(", {p} = {}", text(g)),
        None => String::new(),
    };
    let mut detectors: Vec<String> = cells
        .iter()
        .filter_map(|c| c["aggregate"]["detection"]["by_detector"].as_object())
        .flat_map(|m| m.keys().cloned())
        .collect();
    detectors.sort();
    detectors.dedup();
    let (mut det, mut delay, mut healthy) = (Vec::new(), Vec::new(), Vec::new());
    for g in &groups {
        let cs = group_cells(g);
        let faults = |a: &Value| a["detection"]["faults"].clone();
        // Per-detector lines only against one varied path: with a second one, one line per
        // detector and value would bury the figure (4 × 6 lines for a 3 × 6 grid).
        for d in detectors.iter().filter(|_| paths.len() == 1) {
            let of = |a: &Value| a["detection"]["by_detector"][d].clone();
            // A detector of the sweep that raised no alarm in a cell named nobody there: 0 of
            // the cell's trials (faulty vehicles, runs), not a gap in its line.
            let none = |a: &Value, n: Option<u64>| {
                if of(a).is_null() {
                    n.and_then(|n| Some((0.0, (0.0, clopper_pearson_95(0, n)?[1]))))
                } else {
                    None
                }
            };
            let points = cs.iter().filter_map(|(x, a)| {
                rate(&of(a)["named_faulty"])
                    .or_else(|| none(a, faults(a)["faulty"].as_u64()))
                    .map(|(r, ci)| (*x, r, Some(ci)))
            });
            det.push(Series { label: format!("{d} named the faulty vehicle"), points: points.collect() });
            let points = cs.iter().filter_map(|(x, a)| {
                let q = |k: &str| of(a)[k].as_f64();
                Some((*x, q("delay_s_median")?, Some((q("delay_s_p10")?, q("delay_s_p90")?))))
            });
            delay.push(Series { label: format!("{d}'s first naming"), points: points.collect() });
            let points = cs.iter().filter_map(|(x, a)| {
                rate(&of(a)["runs_naming_healthy"])
                    .or_else(|| none(a, a["runs"].as_u64()))
                    .map(|(r, ci)| (*x, r, Some(ci)))
            });
            healthy.push(Series {
                label: format!("runs {d} named a healthy vehicle in"),
                points: points.collect(),
            });
        }
        let points = cs
            .iter()
            .filter_map(|(x, a)| rate(&faults(a)["detected"]).map(|(r, ci)| (*x, r, Some(ci))))
            .collect();
        det.push(Series { label: format!("any detector{}", suffix(g)), points });
        let points = cs
            .iter()
            .filter_map(|(x, a)| {
                let f = faults(a);
                let q = |k: &str| f[k].as_f64();
                Some((*x, q("delay_s_median")?, Some((q("delay_s_p10")?, q("delay_s_p90")?))))
            })
            .collect();
        delay.push(Series { label: format!("first detection{}", suffix(g)), points });
        for (field, what) in [("runs_naming_healthy", "naming"), ("runs_expelling_healthy", "expelling")] {
            let points = cs
                .iter()
                .filter_map(|(x, a)| rate(&a["detection"][field]).map(|(r, ci)| (*x, r, Some(ci))))
                .collect();
            healthy.push(Series { label: format!("runs {what} a healthy vehicle{}", suffix(g)), points });
        }
    }
    let x_names = (!numeric).then(|| xs.iter().map(text).collect::<Vec<_>>());
    let curves = |title: &str, y_desc: &str, y_range, series, empty| Curves {
        title: title.to_owned(),
        x_desc: paths[0].to_owned(),
        y_desc: y_desc.to_owned(),
        x_names: x_names.clone(),
        y_range,
        series,
        empty,
    };
    Ok(vec![
        (
            "sweep_detection",
            curves(
                "Faults detected (of faulty vehicles), 95 % intervals",
                "detection probability",
                Some((0.0, 1.0)),
                det,
                "no faulty vehicle in any cell",
            ),
        ),
        (
            "sweep_delay",
            curves(
                "Delay of the first detection: median, p10–p90",
                "delay from onset, s",
                None,
                delay,
                "no detection in any cell",
            ),
        ),
        (
            "sweep_healthy",
            curves(
                "Runs naming or expelling a healthy vehicle, 95 % intervals",
                "fraction of runs",
                Some((0.0, 1.0)),
                healthy,
                "no runs",
            ),
        ),
    ])
}

fn campaign_figures(a: &Value) -> Vec<(&'static str, Curves)> {
    let by_monitor = a["detection"]["change_test"]["by_monitor"].as_array().cloned().unwrap_or_default();
    let series = |field: &str, label: &str| Series {
        label: label.to_owned(),
        points: by_monitor
            .iter()
            .filter_map(|m| {
                let ci = m[format!("{field}_ci95")].as_array()?;
                Some((
                    m["vehicle"].as_f64()?,
                    m[field].as_f64()?,
                    Some((ci.first()?.as_f64()?, ci.get(1)?.as_f64()?)),
                ))
            })
            .collect(),
    };
    let expelled = a["detection"]["healthy_expelled_runs"].as_array().cloned().unwrap_or_default();
    let bars = Series {
        label: "runs".to_owned(),
        points: expelled
            .iter()
            .enumerate()
            .filter_map(|(k, n)| Some((k as f64, n.as_f64()?, None)))
            .collect(),
    };
    vec![
        (
            "campaign_false_alarms",
            Curves {
                title: "Change test: changed windows per window by monitor, 95 % intervals".to_owned(),
                x_desc: "monitor (vehicle id)".to_owned(),
                y_desc: "changed per 15 s window".to_owned(),
                x_names: None,
                y_range: None,
                series: vec![
                    series("changed_per_window", "scenario's test"),
                    series("paper_changed_per_window", "paper's test"),
                ],
                empty: "no change-test window (no DNFD, or every vehicle faulty)",
            },
        ),
        (
            "campaign_healthy_expelled",
            Curves {
                title: "Healthy vehicles expelled per run".to_owned(),
                x_desc: "healthy vehicles expelled in the run".to_owned(),
                y_desc: "runs".to_owned(),
                x_names: None,
                y_range: None,
                series: vec![bars],
                empty: "no runs",
            },
        ),
    ]
}

/// Each run's closest approach (`runs[].formation.min_separation_m`) against its seed; the title
/// names the campaign's closest, with its seed, time and pair.
fn closest_approach_figure(doc: &Value) -> Curves {
    let runs = doc["runs"].as_array().cloned().unwrap_or_default();
    let points: Vec<Point> = runs
        .iter()
        .filter_map(|r| Some((r["seed"].as_f64()?, r["formation"]["min_separation_m"].as_f64()?, None)))
        .collect();
    let c = &doc["aggregate"]["closest_approach"];
    let pair = c["vehicles"].as_array().map(|v| v.iter().map(text).collect::<Vec<_>>().join("–"));
    let title = match (c["min_separation_m"].as_f64(), c["seed"].as_u64(), c["time_s"].as_f64(), pair) {
        (Some(d), Some(seed), Some(t), Some(pair)) => {
            format!("Closest approach per run: {d:.3} m at least (seed {seed}, vehicles {pair} at {t:.1} s)")
        }
        _ => "Closest approach per run".to_owned(),
    };
    Curves {
        title,
        x_desc: "seed".to_owned(),
        y_desc: "closest approach of two vehicles, m".to_owned(),
        x_names: None,
        y_range: None,
        series: {
            // The campaign's closest as a level line (a second series also draws the runs as
            // points rather than labelled bars).
            let low = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let level = points.iter().map(|p| (p.0, low, None)).collect();
            vec![
                Series { label: "closest approach of the run".to_owned(), points },
                Series { label: format!("the campaign's closest, {low:.3} m"), points: level },
            ]
        },
        empty: "no run with two vehicles",
    }
}

/// The threshold trade-off of `idcfd calibrate --thresholds`: the ROC (detection rate of the
/// faulty runs against the false-alarm rate of the fault-free runs, one point per threshold, in
/// threshold order, with the interval of the detection rate), and both rates against the
/// threshold with their intervals.
fn calibration_figures(t: &Value) -> Vec<(&'static str, Curves)> {
    let rows = t["rows"].as_array().cloned().unwrap_or_default();
    let point = |x: Option<f64>, y: &Value| Some((x?, rate(y)?.0, Some(rate(y)?.1)));
    let roc = Series {
        label: "one point per threshold".to_owned(),
        points: rows
            .iter()
            .filter_map(|r| {
                point(rate(&r["fault_free"]["false_alarm"]).map(|f| f.0), &r["faulty"]["detected"])
            })
            .collect(),
    };
    let against = |who: &str, field: &str, label: &str| Series {
        label: label.to_owned(),
        points: rows.iter().filter_map(|r| point(r["threshold_m"].as_f64(), &r[who][field])).collect(),
    };
    vec![
        (
            "calibrate_roc",
            Curves {
                title: "DAFD threshold trade-off (ROC), 95 % intervals of the detection rate".to_owned(),
                x_desc: "fault-free runs with a false alarm (fraction)".to_owned(),
                y_desc: "faulty runs detected (fraction)".to_owned(),
                x_names: None,
                y_range: Some((0.0, 1.05)),
                series: vec![roc],
                empty: "no faulty runs (calibrate --faulty SCENARIO)",
            },
        ),
        (
            "calibrate_thresholds",
            Curves {
                title: "False alarms and detections against the DAFD threshold, 95 % intervals".to_owned(),
                x_desc: "threshold J_th, m".to_owned(),
                y_desc: "fraction of runs".to_owned(),
                x_names: None,
                y_range: Some((0.0, 1.05)),
                series: vec![
                    against("fault_free", "false_alarm", "fault-free runs with a false alarm"),
                    against("faulty", "false_alarm", "faulty runs with a false alarm"),
                    against("faulty", "detected", "faulty runs detected"),
                ],
                empty: "no thresholds",
            },
        ),
    ]
}

fn e2s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Draws a figure: lines with markers and interval bars, or bars for a series without intervals
/// whose figure has one series (a distribution). Curves at the same x are shifted apart a little
/// so that their bars do not hide each other.
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Curves) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let pts = || f.series.iter().flat_map(|s| s.points.iter());
    let (x_lo, x_hi) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let n = f.series.len();
    let bars = n == 1 && pts().all(|p| p.2.is_none());
    let (x_lo, x_hi) = match (x_lo.is_finite(), bars || x_hi <= x_lo) {
        (false, _) => (0.0, 1.0),
        (true, true) => (x_lo - 0.5, x_hi + 0.5),
        (true, false) => (x_lo - (x_hi - x_lo) * 0.06, x_hi + (x_hi - x_lo) * 0.06),
    };
    let y_top = pts().map(|p| p.2.map_or(p.1, |c| c.1).max(p.1)).fold(0.0, f64::max);
    // Headroom above the data for the legend (upper right), one line per series.
    let room = 1.08 + 0.07 * n as f64;
    let (y_lo, y_hi) = match f.y_range {
        Some((lo, hi)) => (lo, lo + (hi - lo) * room),
        None => (0.0, if y_top > 0.0 { y_top * room } else { 1.0 }),
    };
    let mut c = ChartBuilder::on(root)
        .caption(&f.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
        .map_err(e2s)?;
    let names = f.x_names.clone();
    let label = move |x: &f64| match &names {
        Some(n) if (x - x.round()).abs() < 1e-9 && *x >= 0.0 => {
            n.get(x.round() as usize).cloned().unwrap_or_default()
        }
        Some(_) => String::new(),
        // Ticks fall between binary fractions: six decimals say 0.3 rather than 0.30000000000000004.
        None => format!("{}", (x * 1e6).round() / 1e6),
    };
    let mut mesh = c.configure_mesh();
    mesh.x_desc(&f.x_desc).y_desc(&f.y_desc).x_label_formatter(&label).axis_desc_style(("sans-serif", 18));
    if bars || f.x_names.is_some() {
        // Integer ticks only: a count or an index has no values between.
        mesh.x_labels((x_hi - x_lo).ceil() as usize + 1);
    }
    mesh.draw().map_err(e2s)?;
    let shift = (x_hi - x_lo) * 0.006;
    for (i, s) in f.series.iter().enumerate() {
        let col = crate::palette::color(i);
        let dx = (i as f64 - (n as f64 - 1.0) / 2.0) * shift;
        if bars {
            c.draw_series(
                s.points.iter().map(|p| Rectangle::new([(p.0 - 0.35, 0.0), (p.0 + 0.35, p.1)], col.filled())),
            )
            .map_err(e2s)?;
            c.draw_series(s.points.iter().map(|p| {
                Text::new(format!("{}", p.1), (p.0 - 0.05, p.1 + (y_hi - y_lo) * 0.02), ("sans-serif", 16))
            }))
            .map_err(e2s)?;
            continue;
        }
        c.draw_series(LineSeries::new(s.points.iter().map(|p| (p.0 + dx, p.1)), col.stroke_width(2)))
            .map_err(e2s)?
            .label(&s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(3)));
        c.draw_series(s.points.iter().map(|p| Circle::new((p.0 + dx, p.1), 4, col.filled()))).map_err(e2s)?;
        // Interval bars with caps, in data units (the error-bar element is a plotters feature not built).
        let cap = (x_hi - x_lo) * 0.008;
        for (x, lo, hi) in s.points.iter().filter_map(|p| p.2.map(|(lo, hi)| (p.0 + dx, lo, hi))) {
            for seg in [[(x, lo), (x, hi)], [(x - cap, lo), (x + cap, lo)], [(x - cap, hi), (x + cap, hi)]] {
                c.draw_series(std::iter::once(PathElement::new(seg.to_vec(), col.stroke_width(1))))
                    .map_err(e2s)?;
            }
        }
    }
    if pts().next().is_none() {
        c.draw_series(std::iter::once(Text::new(
            f.empty,
            (x_lo + (x_hi - x_lo) * 0.05, y_lo + (y_hi - y_lo) * 0.9),
            ("sans-serif", 18),
        )))
        .map_err(e2s)?;
    } else if !bars {
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(e2s)?;
    }
    root.present().map_err(e2s)
}
