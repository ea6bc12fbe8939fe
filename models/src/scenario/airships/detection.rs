//! Validation of the detection settings and the DNFD monitors.

use super::world::AirshipWorld;
use crate::detect::api::Registry;
use crate::detect::config::DetectionSpec;
use crate::formation::Role;
use crate::scenario::checker::Checker;

/// Checks the detection settings; the DNFD monitors by vehicle index.
pub(crate) fn detection(
    c: &mut Checker,
    d: &DetectionSpec,
    w: &AirshipWorld,
    registry: &Registry,
) -> Option<(DetectionSpec, Vec<bool>)> {
    let base = "world.Airships.detection";
    let before = c.error_count();
    for (i, u) in d.custom.iter().enumerate() {
        let p = format!("{base}.custom[{i}]");
        if registry.get(&u.name).is_none() {
            let known = match registry.names() {
                names if names.is_empty() => "none (the idcfd binary has only DAFD, DNFD and PROXIMITY; a program registers its own through tools::library)".to_owned(),
                names => names.join(", "),
            };
            c.fail(
                format!("{p}.name"),
                format!("no detector registered as \"{}\"; registered: {known}", u.name),
            );
        }
        if d.custom[..i].iter().any(|v| v.name == u.name) {
            c.fail(format!("{p}.name"), format!("detector \"{}\" named twice", u.name));
        }
        for (k, v) in &u.params {
            if !v.is_finite() {
                c.out_of_range(format!("{p}.params.{k}"), format!("must be finite, got {v}"));
            }
        }
    }
    for (f, v) in [("start_s", d.start_s), ("hold_s", d.hold_s)] {
        if !(v.is_finite() && v >= 0.0) {
            c.out_of_range(format!("{base}.{f}"), format!("must be a finite time ≥ 0 s, got {v}"));
        }
    }
    c.positive(&format!("{base}.proximity.range_factor"), d.proximity.range_factor);
    if d.proximity.missing_samples == 0 {
        c.out_of_range(format!("{base}.proximity.missing_samples"), "must be at least 1");
    }
    if let Some(a) = &d.dafd {
        let p = format!("{base}.dafd");
        for (f, v) in
            [("tau_f_s", a.tau_f_s), ("tau_d_s", a.tau_d_s), ("window_s", a.window_s), ("poles.0", a.poles.0)]
        {
            c.positive(&format!("{p}.{f}"), v);
        }
        for (f, v) in [
            ("poles.1", a.poles.1),
            ("residual_tau_s", a.residual_tau_s),
            ("confirm_s", a.confirm_s),
            ("polytope_spread", a.polytope_spread),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                c.out_of_range(format!("{p}.{f}"), format!("must be finite and ≥ 0, got {v}"));
            }
        }
        if a.polytope_spread >= 1.0 {
            c.out_of_range(
                format!("{p}.polytope_spread"),
                format!("must be below 1, got {}", a.polytope_spread),
            );
        }
        c.positive(&format!("{p}.attitude_gate_deg"), a.attitude_gate_deg);
        if let Some(th) = a.threshold_m {
            c.positive(&format!("{p}.threshold_m"), th);
        }
    }
    let mut monitors = vec![false; w.vehicles.len()];
    if let Some(n) = &d.dnfd {
        let p = format!("{base}.dnfd");
        if n.n1 == 0 || n.n2 <= n.n1 {
            c.fail(format!("{p}.n2"), format!("needs 0 < n1 < n2, got n1 = {}, n2 = {}", n.n1, n.n2));
        }
        let stride = n.stride_samples.max(1);
        if n.stride_samples == 0 || n.n1 % stride != 0 || n.n2 % stride != 0 {
            c.fail(
                format!("{p}.stride_samples"),
                format!("must be ≥ 1 and divide n1 = {} and n2 = {}, got {}", n.n1, n.n2, n.stride_samples),
            );
        }
        let pn = w.network_period_samples.max(1);
        if n.n1 % pn != 0 || n.n2 % pn != 0 {
            c.fail(format!("{p}.n1"), format!("n1 = {} and n2 = {} must be multiples of network_period_samples = {pn} (equal window durations for k's sequence)", n.n1, n.n2));
        }
        if n.n2 > 100_000 {
            c.fail(format!("{p}.n2"), format!("at most 100000 samples, got {}", n.n2));
        }
        let window_p_f = n.k_window_p_f.unwrap_or(n.p_f);
        for (f, v) in [("alpha", n.alpha), ("p_f", n.p_f), ("k_window_p_f", window_p_f)] {
            if !(v > 0.0 && v < 1.0) {
                c.fail(format!("{p}.{f}"), format!("must lie strictly between 0 and 1, got {v}"));
            }
        }
        if !(n.nu_floor_deg.is_finite() && n.nu_floor_deg >= 0.0) {
            c.out_of_range(
                format!("{p}.nu_floor_deg"),
                format!("must be finite and ≥ 0, got {}", n.nu_floor_deg),
            );
        }
        if n.confirm == 0 {
            c.out_of_range(format!("{p}.confirm"), "must be at least 1");
        }
        if n.k_confirm == 0 {
            c.out_of_range(format!("{p}.k_confirm"), "must be at least 1");
        }
        if let Some(t) = n.t_dc_s {
            c.positive(&format!("{p}.t_dc_s"), t);
        }
        for (f, v) in [
            ("t_dc_margin_s", n.t_dc_margin_s),
            ("speed_min_mps", n.speed_min_mps),
            ("k_explains_ratio", n.k_explains_ratio),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                c.out_of_range(format!("{p}.{f}"), format!("must be finite and ≥ 0, got {v}"));
            }
        }
        c.positive(&format!("{p}.slot_error_m"), n.slot_error_m);
        c.non_negative(&format!("{p}.slot_margin_m"), n.slot_margin_m);
        // G_DNFD: monitor i needs indegree ≥ 2, its own heading and k's over the network.
        let asked: Vec<(String, u32)> = match &n.monitors {
            Some(ids) => ids.iter().enumerate().map(|(k, id)| (format!("{p}.monitors[{k}]"), *id)).collect(),
            None => w
                .vehicles
                .iter()
                .filter(|v| matches!(v.role, Role::Follower(_)))
                .map(|v| (format!("{p}.monitors"), v.id))
                .collect(),
        };
        for (path, id) in asked {
            let Some(i) = w.vehicle_index(id) else {
                if !w.set_aside(id) {
                    c.fail(path, format!("no vehicle {id} in the scenario"));
                }
                continue;
            };
            match &w.vehicles[i].role {
                Role::Leader(_) => c.fail(
                    path,
                    format!("vehicle {id} leads formation {} and has no leader to monitor", w.vehicles[i].formation),
                ),
                Role::Follower(_) if w.network.is_none() => c.fail(
                    path,
                    format!("vehicle {id} has indegree 1 in G_DNFD: without a network it never receives k's heading"),
                ),
                Role::Follower(_) => monitors[i] = true,
            }
        }
    }
    let spread = d.dafd.map_or(0.0, |a| a.polytope_spread);
    if let Some(a) = d.dafd.filter(|_| c.error_count() == before) {
        let spec = crate::detect::dafd::DafdParams {
            period_s: w.sample.as_secs_f64(),
            drag_per_s: w.plant.drag_ns_per_m[0] / w.plant.mass_kg,
            gain_mps2: w.plant.hover_thrust_n() / w.plant.mass_kg,
            tau_f_s: a.tau_f_s,
            tau_d_s: a.tau_d_s,
            poles: a.poles,
            window_s: a.window_s,
            residual_tau_s: a.residual_tau_s,
        };
        if !spec.vertices_stable(spread) {
            c.fail(
                format!("{base}.dafd.poles"),
                format!("the observer is unstable at a vertex of the ±{spread} polytope"),
            );
        }
    }
    (c.error_count() == before).then(|| (d.clone(), monitors))
}
