//! `idcfd path`: plan a PH path through waypoint poses, optionally around threats; print its
//! figures (text or JSON) and draw it as SVG (nominal blue, re-planned green, threats red,
//! safety circles dashed, as in the paper's Fig. 2).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;
use models::formation::Role;
use models::ph::{Avoidance, C64, PhPath, PhQuintic, Pose, Tangents, Threat, avoid_path, clearance};
use models::reference::Reference;
use serde::Serialize;

use crate::exit::BadInput;

/// Arguments of `idcfd path`.
#[derive(Debug, Args)]
pub struct PathArgs {
    /// Poses "x,y,heading_deg;x,y,heading_deg;..." (m, m, degrees).
    #[arg(long, value_parser = parse_poses, required_unless_present_any = ["rounded_square", "scenario"], conflicts_with_all = ["rounded_square", "scenario"])]
    pub waypoints: Option<PoseList>,
    /// A closed rounded square "origin_x,origin_y,straight_m,corner_m" (m), as a scenario's
    /// `RoundedSquare` reference: counter-clockwise from the origin heading +x.
    #[arg(long, value_parser = parse_square, conflicts_with = "scenario")]
    pub rounded_square: Option<PoseList>,
    /// The reference of a scenario's formation (`--formation`, default the first): its poses,
    /// closure, tangent rule, speed and lateral acceleration (a `Ph` or `RoundedSquare`
    /// reference; a `Polyline` has no PH path: `idcfd where` gives its legs).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// The formation id of `--scenario`.
    #[arg(long, requires = "scenario")]
    pub formation: Option<u32>,
    /// Close the path back to the first pose.
    #[arg(long)]
    pub closed: bool,
    /// Tangent scale k (|r'| = k·chord at both ends of every segment); omitted: tuned per
    /// segment to the smallest max |κ|, which must meet κ_max = lateral-accel / speed².
    #[arg(long)]
    pub tangent_scale: Option<f64>,
    /// A threat disc "cx,cy,radius" (m); repeat for several.
    #[arg(long = "threat", value_parser = parse_threat)]
    pub threats: Vec<ThreatArg>,
    /// Speed along the path, m/s (sets κ_max).
    #[arg(long, default_value_t = 0.8)]
    pub speed: f64,
    /// Lateral acceleration the formation can fly, m/s² (sets κ_max).
    #[arg(long, default_value_t = 0.36)]
    pub lateral_accel: f64,
    /// Safety margin around each threat, m.
    #[arg(long, default_value_t = 2.0)]
    pub margin: f64,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Draw the path to this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

/// Parsed `--waypoints`.
#[derive(Debug, Clone)]
pub struct PoseList(pub Vec<Pose>);

/// Parsed `--threat`.
#[derive(Debug, Clone, Copy)]
pub struct ThreatArg(pub Threat);

fn numbers(s: &str, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|e| format!("`{x}` in {what} `{s}`: {e}")))
        .collect::<Result<_, _>>()?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        return Err(format!("{what} `{s}` needs {n} finite comma-separated numbers"));
    }
    Ok(v)
}

fn parse_poses(s: &str) -> Result<PoseList, String> {
    let poses = s
        .split(';')
        .filter(|p| !p.trim().is_empty())
        .map(|p| {
            numbers(p, 3, "pose").map(|v| Pose { pos: C64::new(v[0], v[1]), heading_rad: v[2].to_radians() })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if poses.len() < 2 {
        return Err(format!("at least 2 poses are needed, got {}", poses.len()));
    }
    Ok(PoseList(poses))
}

fn parse_square(s: &str) -> Result<PoseList, String> {
    let v = numbers(s, 4, "rounded square")?;
    if !(v[2] > 0.0 && v[3] > 0.0) {
        return Err(format!("rounded square `{s}`: straight_m and corner_m must be > 0"));
    }
    Ok(PoseList(models::ph::rounded_square(C64::new(v[0], v[1]), v[2], v[3])))
}

/// The poses, closure, tangent rule and κ bound of a scenario formation's PH reference.
fn scenario_path(file: &PathBuf, formation: Option<u32>) -> Result<(PhPath, f64)> {
    let (name, scenario) = crate::run::load(Some(file))?;
    let models::World::Airships(w) = &scenario.world else {
        return Err(BadInput(format!("{name}: not an airship scenario")).into());
    };
    let leader = w
        .vehicles
        .iter()
        .find(|v| matches!(v.role, Role::Leader(_)) && formation.is_none_or(|f| v.formation == f))
        .ok_or_else(|| {
            BadInput(format!(
                "{name}: no formation {}",
                formation.map_or("at all".to_owned(), |f| f.to_string())
            ))
        })?;
    match &leader.role {
        Role::Leader(Reference::Ph(p)) => Ok((p.path.clone(), p.kappa_max_per_m)),
        Role::Leader(Reference::Polyline(_)) => Err(BadInput(format!(
            "{name}: formation {} flies a Polyline, straight legs with no PH path (`idcfd where` gives its legs)",
            leader.formation
        ))
        .into()),
        Role::Follower(_) => Err(BadInput(format!("{name}: formation {} has no leader", leader.formation)).into()),
    }
}

fn parse_threat(s: &str) -> Result<ThreatArg, String> {
    let v = numbers(s, 3, "threat")?;
    if v[2] <= 0.0 {
        return Err(format!("threat `{s}`: the radius must be > 0"));
    }
    Ok(ThreatArg(Threat { centre: C64::new(v[0], v[1]), radius_m: v[2] }))
}

/// One segment in the JSON report.
#[derive(Debug, Serialize)]
pub struct SegmentReport {
    /// Start (x, y, heading_deg).
    pub from: [f64; 3],
    /// End (x, y, heading_deg).
    pub to: [f64; 3],
    /// Arc length, m.
    pub length_m: f64,
    /// The largest |κ| found along the segment, 1/m (a measured peak; `*_max_per_m` elsewhere
    /// is a bound).
    pub kappa_peak_per_m: f64,
    /// Absolute rotation index.
    pub abs_rotation_index: f64,
    /// |r'(0)| / chord.
    pub tangent_scale: f64,
}

/// The JSON report of `idcfd path`.
#[derive(Debug, Serialize)]
pub struct PathReport {
    /// Total length, m.
    pub length_m: f64,
    /// The largest |κ| found along the path, 1/m (a measured peak, against
    /// `kappa_bound_per_m`).
    pub kappa_peak_per_m: f64,
    /// The bound the path was planned against, 1/m.
    pub kappa_bound_per_m: f64,
    /// Σ of the segments' absolute rotation indices.
    pub abs_rotation_index: f64,
    /// The segments, in order.
    pub segments: Vec<SegmentReport>,
    /// Smallest distance from the path to any threat disc (distance to centre − radius), m;
    /// null without threats.
    pub min_clearance_m: Option<f64>,
    /// Whether any segment was re-planned around a threat.
    pub replanned: bool,
}

fn pose_of(q: &PhQuintic, t: f64) -> [f64; 3] {
    let p = q.position(t);
    [p.re, p.im, q.tangent(t).arg().to_degrees()]
}

fn report(segments: &[PhQuintic], threats: &[Threat], bound: f64, replanned: bool) -> PathReport {
    let segs: Vec<SegmentReport> = segments
        .iter()
        .map(|q| SegmentReport {
            from: pose_of(q, 0.0),
            to: pose_of(q, 1.0),
            length_m: q.length(),
            kappa_peak_per_m: q.curvature_max(),
            abs_rotation_index: q.abs_rotation_index(),
            tangent_scale: q.speed(0.0) / (q.position(1.0) - q.position(0.0)).abs(),
        })
        .collect();
    let min_clearance_m = (!threats.is_empty()).then(|| {
        threats
            .iter()
            .flat_map(|t| segments.iter().map(move |q| clearance(q, t)))
            .fold(f64::INFINITY, f64::min)
    });
    PathReport {
        length_m: segs.iter().map(|s| s.length_m).sum(),
        kappa_peak_per_m: segs.iter().map(|s| s.kappa_peak_per_m).fold(0.0, f64::max),
        kappa_bound_per_m: bound,
        abs_rotation_index: segs.iter().map(|s| s.abs_rotation_index).sum(),
        segments: segs,
        min_clearance_m,
        replanned,
    }
}

/// `idcfd path`.
pub fn path(a: &PathArgs, out: &mut dyn Write) -> Result<()> {
    if !(a.speed > 0.0 && a.lateral_accel > 0.0 && a.margin >= 0.0) {
        return Err(BadInput("--speed and --lateral-accel must be > 0 and --margin ≥ 0".into()).into());
    }
    let mut bound = a.lateral_accel / (a.speed * a.speed);
    let tangents = match a.tangent_scale {
        Some(k) if k > 0.0 && k.is_finite() => Tangents::Fixed(k),
        Some(k) => return Err(BadInput(format!("--tangent-scale must be > 0, got {k}")).into()),
        None => Tangents::Tuned { kappa_max_per_m: bound },
    };
    let (nominal, poses, closed, tangents) = match (&a.scenario, &a.rounded_square, &a.waypoints) {
        (Some(file), _, _) => {
            let (path, kappa) = scenario_path(file, a.formation)?;
            bound = kappa;
            let poses: Vec<Pose> = path
                .segments
                .iter()
                .map(|q| Pose { pos: q.position(0.0), heading_rad: q.tangent(0.0).arg() })
                .collect();
            let closed = path.closed;
            let rule = match a.tangent_scale {
                Some(_) => tangents,
                None => Tangents::Tuned { kappa_max_per_m: kappa },
            };
            (path, poses, closed, rule)
        }
        (None, square, waypoints) => {
            let (poses, closed) = match (square, waypoints) {
                (Some(sq), _) => (sq.0.clone(), true),
                (None, Some(w)) => (w.0.clone(), a.closed),
                (None, None) => {
                    return Err(BadInput("give --waypoints, --rounded-square or --scenario".into()).into());
                }
            };
            let nominal =
                PhPath::through(&poses, closed, tangents).map_err(|e| BadInput(format!("path: {e}")))?;
            (nominal, poses, closed, tangents)
        }
    };
    let poses = &poses;
    let a_closed = closed;
    let threats: Vec<Threat> = a.threats.iter().map(|t| t.0).collect();
    let (segments, replanned) = if threats.is_empty() {
        (nominal.segments.clone(), false)
    } else {
        let s = Avoidance { margin_m: a.margin, kappa_max_per_m: bound, tangents };
        avoid_path(poses, a_closed, &threats, &s).map_err(|e| BadInput(format!("path: {e}")))?
    };
    let r = report(&segments, &threats, bound, replanned);
    if a.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&r).context("serialising the report")?)?;
    } else {
        writeln!(
            out,
            "length {:.4} m, max |κ| {:.4} 1/m (bound {:.4}), absolute rotation index {:.3}, {} segments{}",
            r.length_m,
            r.kappa_peak_per_m,
            bound,
            r.abs_rotation_index,
            r.segments.len(),
            if replanned { ", re-planned around threats" } else { "" }
        )?;
        for (i, t) in threats.iter().enumerate() {
            let c = segments.iter().map(|q| clearance(q, t)).fold(f64::INFINITY, f64::min);
            writeln!(
                out,
                "threat {i} at ({}, {}) r {}: min clearance {c:.3} m",
                t.centre.re, t.centre.im, t.radius_m
            )?;
        }
        for (i, s) in r.segments.iter().enumerate() {
            writeln!(
                out,
                "segment {i}: ({:.2}, {:.2}, {:.1}°) -> ({:.2}, {:.2}, {:.1}°) length {:.4} m, max |κ| {:.4}, k {:.2}",
                s.from[0],
                s.from[1],
                s.from[2],
                s.to[0],
                s.to[1],
                s.to[2],
                s.length_m,
                s.kappa_peak_per_m,
                s.tangent_scale
            )?;
        }
    }
    if let Some(file) = &a.svg {
        let svg = draw(&nominal, replanned.then_some(&segments[..]), &threats, a.margin);
        std::fs::write(file, svg).with_context(|| format!("writing {}", file.display()))?;
    }
    Ok(())
}

fn polyline(points: &[C64], colour: &str, width: f64) -> String {
    let pts: Vec<String> = points.iter().map(|p| format!("{:.3},{:.3}", p.re, -p.im)).collect();
    format!(
        "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"{width:.3}\" points=\"{}\"/>\n",
        pts.join(" ")
    )
}

fn segment_points(segments: &[PhQuintic]) -> Vec<C64> {
    segments.iter().flat_map(|q| (0..=100).map(move |i| q.position(i as f64 / 100.0))).collect()
}

/// The SVG drawing: y up, 1 unit = 1 m, a margin of 10 % around everything.
pub fn draw(nominal: &PhPath, replanned: Option<&[PhQuintic]>, threats: &[Threat], margin_m: f64) -> String {
    let nom = segment_points(&nominal.segments);
    let re = replanned.map(segment_points).unwrap_or_default();
    let mut all: Vec<C64> = nom.iter().chain(&re).copied().collect();
    for t in threats {
        let r = t.radius_m + margin_m;
        all.push(t.centre + C64::new(r, r));
        all.push(t.centre - C64::new(r, r));
    }
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &all {
        x0 = x0.min(p.re);
        x1 = x1.max(p.re);
        y0 = y0.min(p.im);
        y1 = y1.max(p.im);
    }
    let extent = (x1 - x0).max(y1 - y0).max(1.0);
    let pad = 0.1 * extent;
    let (w, h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    // Line widths in metres, scaled to the drawing so that they read at any size.
    let line = 0.006 * extent;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{:.3} {:.3} {w:.3} {h:.3}\" width=\"800\" height=\"{:.0}\">",
        x0 - pad,
        -y1 - pad,
        800.0 * h / w
    );
    let _ = writeln!(
        s,
        "<rect x=\"{:.3}\" y=\"{:.3}\" width=\"{w:.3}\" height=\"{h:.3}\" fill=\"white\"/>",
        x0 - pad,
        -y1 - pad
    );
    for t in threats {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.3}\" cy=\"{:.3}\" r=\"{:.3}\" fill=\"red\" fill-opacity=\"0.25\" stroke=\"red\" stroke-width=\"{:.3}\"/>",
            t.centre.re,
            -t.centre.im,
            t.radius_m,
            0.5 * line
        );
        let _ = writeln!(
            s,
            "<circle cx=\"{:.3}\" cy=\"{:.3}\" r=\"{:.3}\" fill=\"none\" stroke=\"red\" stroke-width=\"{:.3}\" stroke-dasharray=\"{:.3},{:.3}\"/>",
            t.centre.re,
            -t.centre.im,
            t.radius_m + margin_m,
            0.5 * line,
            2.0 * line,
            2.0 * line
        );
    }
    s.push_str(&polyline(&nom, "blue", line));
    if !re.is_empty() {
        s.push_str(&polyline(&re, "green", line));
    }
    s.push_str("</svg>\n");
    s
}
