//! Validation of the network section: loss processes, delays, outages.

use super::physics::period;
use super::world::AirshipWorld;
use crate::network::{Jitter, LossModel, NetworkOptions, Outage};
use crate::scenario::checker::Checker;
use crate::scenario::schema::NetworkSpec;

/// Checks a loss process's probabilities.
pub(super) fn loss(c: &mut Checker, p: &str, l: &LossModel) -> LossModel {
    match l {
        LossModel::None => {}
        LossModel::Bernoulli { prob } => c.probability(&format!("{p}.prob"), *prob),
        LossModel::GilbertElliott { p_good_bad, p_bad_good, loss_good, loss_bad } => {
            for (n, v) in [
                ("p_good_bad", p_good_bad),
                ("p_bad_good", p_bad_good),
                ("loss_good", loss_good),
                ("loss_bad", loss_bad),
            ] {
                c.probability(&format!("{p}.{n}"), *v);
            }
        }
    }
    *l
}

/// Validates the network section; `None` when the network is disabled.
pub(crate) fn network(c: &mut Checker, n: &NetworkSpec, w: &AirshipWorld) -> Option<NetworkOptions> {
    let base = "world.Airships.network";
    let index = |c: &mut Checker, path: String, id: u32| -> u32 {
        match w.vehicle_index(id) {
            Some(i) => i as u32,
            None => {
                if !w.set_aside(id) {
                    c.fail(path, format!("no vehicle {id} in the scenario"));
                }
                0
            }
        }
    };
    let default_loss = loss(c, &format!("{base}.loss"), &n.loss);
    let mut loss_overrides = Vec::new();
    for (i, (from, to, l)) in n.loss_links.iter().enumerate() {
        let p = format!("{base}.loss_links[{i}]");
        let f = index(c, format!("{p}.0"), *from);
        let t = index(c, format!("{p}.1"), *to);
        loss_overrides.push(((f, t), loss(c, &format!("{p}.2"), l)));
    }
    if !(n.delay_ms.is_finite() && n.delay_ms >= 0.0) {
        c.out_of_range(
            format!("{base}.delay_ms"),
            format!("must be a finite number ≥ 0, got {}", n.delay_ms),
        );
    }
    let jitter = n.jitter;
    let (field, ms) = match jitter {
        Jitter::None => ("", 0.0),
        Jitter::Uniform { max_ms } => ("max_ms", max_ms),
        Jitter::Exponential { mean_ms } => ("mean_ms", mean_ms),
    };
    if !(ms.is_finite() && ms >= 0.0) {
        c.out_of_range(format!("{base}.jitter.{field}"), format!("must be a finite number ≥ 0, got {ms}"));
    }
    let tick = period(c, &format!("{base}.tick_ms"), n.tick_ms);
    let mut outages = Vec::new();
    for (i, o) in n.outages.iter().enumerate() {
        let p = format!("{base}.outages[{i}]");
        if !(o.start_s.is_finite() && o.end_s.is_finite() && o.start_s >= 0.0) {
            c.fail(p.clone(), format!("times must be finite and ≥ 0, got {} .. {} s", o.start_s, o.end_s));
        } else if o.end_s <= o.start_s {
            c.fail(
                format!("{p}.end_s"),
                format!("the outage ends ({} s) before it starts ({} s)", o.end_s, o.start_s),
            );
        }
        let links = o.links.as_ref().map(|ls| {
            ls.iter()
                .enumerate()
                .map(|(k, (f, t))| {
                    (index(c, format!("{p}.links[{k}].0"), *f), index(c, format!("{p}.links[{k}].1"), *t))
                })
                .collect()
        });
        outages.push(Outage { start_s: o.start_s, end_s: o.end_s, links });
    }
    n.enabled.then(|| NetworkOptions {
        period_samples: w.network_period_samples,
        loss: default_loss,
        loss_overrides,
        delay_ms: n.delay_ms,
        jitter,
        tick_ns: tick.as_ns().max(1),
        outages,
    })
}
