//! Validation of the leaders' references: PH paths, rounded squares, polylines.

use crate::geom::Vec2;
use crate::ph::{C64, PhPath, PhReference, Pose, Tangents, rounded_square};
use crate::reference::{Polyline, Reference};
use crate::scenario::checker::Checker;
use crate::scenario::schema::ReferenceSpec;

/// Builds a PH reference, reporting an unflyable or degenerate path at `p`.
#[allow(clippy::too_many_arguments)] // the fields of two schema variants
pub(super) fn ph_reference(
    c: &mut Checker,
    p: &str,
    poses: &[Pose],
    closed: bool,
    speed_mps: f64,
    start_s: f64,
    tangent_scale: Option<f64>,
    lateral_accel_mps2_max: f64,
) -> Option<Reference> {
    let before = c.error_count();
    c.positive(&format!("{p}.speed_mps"), speed_mps);
    if !(start_s.is_finite() && start_s >= 0.0) {
        c.out_of_range(format!("{p}.start_s"), format!("must be a finite time ≥ 0 s, got {start_s}"));
    }
    c.positive(&format!("{p}.lateral_accel_mps2_max"), lateral_accel_mps2_max);
    if let Some(k) = tangent_scale
        && !(k.is_finite() && k > 0.0)
    {
        c.out_of_range(format!("{p}.tangent_scale"), format!("must be a finite number > 0, got {k}"));
    }
    if c.error_count() > before {
        return None;
    }
    let tangents = match tangent_scale {
        Some(k) => Tangents::Fixed(k),
        None => Tangents::Tuned { kappa_max_per_m: lateral_accel_mps2_max / (speed_mps * speed_mps) },
    };
    match PhPath::through(poses, closed, tangents) {
        Ok(path) => Some(Reference::Ph(PhReference {
            path,
            speed_mps,
            start_s,
            tangents,
            kappa_max_per_m: lateral_accel_mps2_max / (speed_mps * speed_mps),
        })),
        Err(e) => {
            c.fail(p.to_owned(), e.to_string());
            None
        }
    }
}

pub(super) fn reference(c: &mut Checker, path: &str, r: &ReferenceSpec) -> Option<Reference> {
    match r {
        ReferenceSpec::Ph {
            speed_mps,
            start_s,
            waypoints,
            closed,
            tangent_scale,
            lateral_accel_mps2_max,
        } => {
            let p = format!("{path}.Ph");
            if waypoints.len() < 2 {
                c.fail(format!("{p}.waypoints"), format!("needs at least 2 poses, got {}", waypoints.len()));
                return None;
            }
            if let Some((i, w)) = waypoints
                .iter()
                .enumerate()
                .find(|(_, w)| !(w.0.is_finite() && w.1.is_finite() && w.2.is_finite()))
            {
                c.fail(
                    format!("{p}.waypoints[{i}]"),
                    format!("must be finite, got ({}, {}, {})", w.0, w.1, w.2),
                );
                return None;
            }
            let poses: Vec<Pose> = waypoints
                .iter()
                .map(|w| Pose { pos: C64::new(w.0, w.1), heading_rad: w.2.to_radians() })
                .collect();
            ph_reference(
                c,
                &p,
                &poses,
                *closed,
                *speed_mps,
                *start_s,
                *tangent_scale,
                *lateral_accel_mps2_max,
            )
        }
        ReferenceSpec::RoundedSquare {
            speed_mps,
            start_s,
            origin_m,
            straight_m,
            corner_m,
            tangent_scale,
            lateral_accel_mps2_max,
        } => {
            let p = format!("{path}.RoundedSquare");
            let before = c.error_count();
            c.positive(&format!("{p}.straight_m"), *straight_m);
            c.positive(&format!("{p}.corner_m"), *corner_m);
            if !(origin_m.0.is_finite() && origin_m.1.is_finite()) {
                c.fail(
                    format!("{p}.origin_m"),
                    format!("must be finite, got ({}, {})", origin_m.0, origin_m.1),
                );
            }
            if c.error_count() > before {
                return None;
            }
            let poses = rounded_square(C64::new(origin_m.0, origin_m.1), *straight_m, *corner_m);
            ph_reference(c, &p, &poses, true, *speed_mps, *start_s, *tangent_scale, *lateral_accel_mps2_max)
        }
        ReferenceSpec::Polyline { speed_mps, start_s, waypoints, closed } => {
            let p = format!("{path}.Polyline");
            c.positive(&format!("{p}.speed_mps"), *speed_mps);
            if !(start_s.is_finite() && *start_s >= 0.0) {
                c.out_of_range(format!("{p}.start_s"), format!("must be a finite time ≥ 0 s, got {start_s}"));
            }
            if waypoints.len() < 2 {
                c.fail(
                    format!("{p}.waypoints"),
                    format!("needs at least 2 waypoints, got {}", waypoints.len()),
                );
                return None;
            }
            let mut ok = true;
            for (i, w) in waypoints.iter().enumerate() {
                if !(w.0.is_finite() && w.1.is_finite()) {
                    c.out_of_range(
                        format!("{p}.waypoints[{i}]"),
                        format!("must be finite, got ({}, {})", w.0, w.1),
                    );
                    ok = false;
                }
            }
            let n = waypoints.len();
            let segments = if *closed { n } else { n - 1 };
            for i in 0..segments {
                let (a, b) = (waypoints[i], waypoints[(i + 1) % n]);
                if a == b {
                    c.fail(
                        format!("{p}.waypoints[{}]", (i + 1) % n),
                        format!("repeats waypoint {i} ({}, {}): a segment of zero length", a.0, a.1),
                    );
                    ok = false;
                }
            }
            ok.then(|| {
                let points = waypoints.iter().map(|w| Vec2::new(w.0, w.1)).collect();
                Reference::Polyline(Polyline::new(points, *speed_mps, start_s.max(0.0), *closed))
            })
        }
    }
}
