//! The network: packets between onboard computers every T_n = p·T_s, with loss, bursts,
//! outages and delay (docs/model-reference.md §6, A20; DESIGN.md "Network").
//!
//! [`NetworkOptions`] holds every knob, units in the names. Each directed link has its own
//! [`LinkChannel`] and random stream (`network/link/{from}/{to}`), so one link's draws never shift
//! another's. A packet sent at t:
//! 1. is lost if the link is in an outage at t;
//! 2. else, the link's loss process decides: Bernoulli, or Gilbert–Elliott, whose state moves
//!    once per packet (good → bad with `p_good_bad`, bad → good with `p_bad_good`) and then loses
//!    the packet with the state's loss probability;
//! 3. else, its delay `fixed + jitter` (jitter uniform on [0, max] or exponential with a mean) is
//!    rounded up to whole ticks, once, at send time, and is at least one tick. A packet sent
//!    during CONTROL can then never arrive in an earlier lane of the same instant;
//! 4. is lost if it would arrive inside an outage, so no delivery ever happens inside one.
//!
//! Packets carry a per-link sequence number; receivers keep the newest and drop stale ones that
//! jitter reordered. A packet is never delivered before it was sent.

use engine::Stream;
use serde::{Deserialize, Serialize};

/// The loss process of a link. Also the schema of a scenario's `loss` fields.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum LossModel {
    /// No random loss.
    None,
    /// Each packet lost with probability `prob`.
    Bernoulli {
        /// Loss probability.
        prob: f64,
    },
    /// Gilbert–Elliott two-state bursts.
    GilbertElliott {
        /// P(good → bad) per packet.
        p_good_bad: f64,
        /// P(bad → good) per packet; mean burst length 1/p_bad_good.
        p_bad_good: f64,
        /// Loss probability in the good state (default 0).
        #[serde(default)]
        loss_good: f64,
        /// Loss probability in the bad state (default 1).
        #[serde(default = "one")]
        loss_bad: f64,
    },
}

fn one() -> f64 {
    1.0
}

/// Random part of the delay. Also the schema of a scenario's `jitter` field.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Jitter {
    /// None.
    None,
    /// Uniform on [0, max_ms].
    Uniform {
        /// Upper bound, ms.
        max_ms: f64,
    },
    /// Exponential with mean `mean_ms`.
    Exponential {
        /// Mean, ms.
        mean_ms: f64,
    },
}

/// A time interval with no link up (all links, or the listed ones by vehicle index).
#[derive(Clone, Debug, PartialEq)]
pub struct Outage {
    /// Start, s.
    pub start_s: f64,
    /// End, s (> start).
    pub end_s: f64,
    /// The affected links (from, to) by vehicle index; `None`: every link.
    pub links: Option<Vec<(u32, u32)>>,
}

impl Outage {
    fn covers(&self, from: u32, to: u32, t_s: f64) -> bool {
        t_s >= self.start_s && t_s < self.end_s && self.links.as_ref().is_none_or(|l| l.contains(&(from, to)))
    }
}

/// Every network knob.
#[derive(Clone, Debug, PartialEq)]
pub struct NetworkOptions {
    /// p in T_n = p·T_s.
    pub period_samples: u32,
    /// Loss process of every link without an override.
    pub loss: LossModel,
    /// Per-link loss processes (from, to by vehicle index).
    pub loss_overrides: Vec<((u32, u32), LossModel)>,
    /// Fixed delay, ms.
    pub delay_ms: f64,
    /// Random delay.
    pub jitter: Jitter,
    /// Delay quantum, ns (> 0).
    pub tick_ns: u64,
    /// Outages.
    pub outages: Vec<Outage>,
}

impl Default for NetworkOptions {
    fn default() -> NetworkOptions {
        NetworkOptions {
            period_samples: 5,
            loss: LossModel::None,
            loss_overrides: Vec::new(),
            delay_ms: 0.0,
            jitter: Jitter::None,
            tick_ns: 1_000_000,
            outages: Vec::new(),
        }
    }
}

/// What happened to one packet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Delivered at this time, ns.
    Delivered(u64),
    /// Lost to the loss process.
    Lost,
    /// Lost to an outage (at send or at arrival).
    Outage,
}

/// Counters of one link.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct LinkCounters {
    /// Packets sent.
    pub sent: u64,
    /// Packets delivered.
    pub delivered: u64,
    /// Lost to the loss process.
    pub lost_random: u64,
    /// Lost to outages.
    pub lost_outage: u64,
}

/// One directed link's channel state.
#[derive(Clone, Debug)]
pub struct LinkChannel {
    /// Sending vehicle index.
    pub from: u32,
    /// Receiving vehicle index.
    pub to: u32,
    loss: LossModel,
    bad: bool,
    stream: Stream,
    next_seq: u64,
    /// Counters so far.
    pub counters: LinkCounters,
}

impl LinkChannel {
    /// The channel of link from → to, with its own stream named by the vehicles' ids.
    pub fn new(seed: u64, from: u32, to: u32, ids: (u32, u32), options: &NetworkOptions) -> LinkChannel {
        let loss =
            options.loss_overrides.iter().find(|(l, _)| *l == (from, to)).map_or(options.loss, |(_, m)| *m);
        LinkChannel {
            from,
            to,
            loss,
            bad: false,
            stream: Stream::new(seed, &format!("network/link/{}/{}", ids.0, ids.1)),
            next_seq: 0,
            counters: LinkCounters::default(),
        }
    }

    /// Sends one packet at `sent_ns`: its sequence number and what becomes of it.
    pub fn transmit(&mut self, sent_ns: u64, o: &NetworkOptions) -> (u64, Outcome) {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.counters.sent += 1;
        let sent_s = sent_ns as f64 * 1e-9;
        let down = |t: f64| o.outages.iter().any(|w| w.covers(self.from, self.to, t));
        if down(sent_s) {
            self.counters.lost_outage += 1;
            return (seq, Outcome::Outage);
        }
        let lose = match self.loss {
            LossModel::None => false,
            LossModel::Bernoulli { prob } => self.stream.bernoulli(prob),
            LossModel::GilbertElliott { p_good_bad, p_bad_good, loss_good, loss_bad } => {
                let flip = self.stream.uniform();
                self.bad = if self.bad { flip >= p_bad_good } else { flip < p_good_bad };
                self.stream.bernoulli(if self.bad { loss_bad } else { loss_good })
            }
        };
        if lose {
            self.counters.lost_random += 1;
            return (seq, Outcome::Lost);
        }
        let jitter_ms = match o.jitter {
            Jitter::None => 0.0,
            Jitter::Uniform { max_ms } => self.stream.uniform() * max_ms,
            Jitter::Exponential { mean_ms } => self.stream.exponential(1.0) * mean_ms,
        };
        let delay_ns = (o.delay_ms + jitter_ms) * 1e6;
        let ticks = libm::ceil(delay_ns / o.tick_ns as f64).max(1.0) as u64;
        let at = sent_ns + ticks * o.tick_ns;
        if down(at as f64 * 1e-9) {
            self.counters.lost_outage += 1;
            return (seq, Outcome::Outage);
        }
        self.counters.delivered += 1;
        (seq, Outcome::Delivered(at))
    }
}

/// How long an alarm takes to reach every vehicle: one network period T_n = p·T_s (the paper
/// exchanges information at T_n, eq. before Fig. 4: an alarm waits at most that long for the
/// next broadcast; the worst case is taken) plus the network's fixed delay rounded up to whole
/// ticks, at least one tick (what a packet without jitter takes). The channel itself is reliable
/// (acknowledged): it is outside the loss model (ARCHITECTURE.md, departures).
pub fn alarm_latency(
    sample: engine::SimDuration,
    network_period_samples: u32,
    delay_ms: f64,
    tick_ns: u64,
) -> engine::SimDuration {
    let ticks = libm::ceil(delay_ms * 1e6 / tick_ns as f64).max(1.0) as u64;
    engine::SimDuration::from_ns(
        sample
            .as_ns()
            .saturating_mul(u64::from(network_period_samples))
            .saturating_add(ticks.saturating_mul(tick_ns)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn options(loss: LossModel) -> NetworkOptions {
        NetworkOptions { loss, ..NetworkOptions::default() }
    }

    #[test]
    fn bernoulli_loss_matches_its_probability_within_the_999_interval() {
        let o = options(LossModel::Bernoulli { prob: 0.3 });
        let mut link = LinkChannel::new(7, 0, 1, (1, 2), &o);
        let n = 20_000u64;
        for k in 0..n {
            link.transmit(k * 500_000_000, &o);
        }
        let lost = link.counters.lost_random as f64;
        // 99.9 % two-sided normal interval of Binomial(n, 0.3): z = 3.29.
        let (mean, sd) = (0.3 * n as f64, (n as f64 * 0.3 * 0.7).sqrt());
        assert!((lost - mean).abs() <= 3.29 * sd, "{lost} lost of {n}, expected {mean} ± {}", 3.29 * sd);
        assert_eq!(link.counters.sent, n);
        assert_eq!(link.counters.delivered + link.counters.lost_random, n);
    }

    #[test]
    fn gilbert_elliott_bursts_last_1_over_p_bad_good_on_average() {
        let p_bg = 0.25;
        let o = options(LossModel::GilbertElliott {
            p_good_bad: 0.05,
            p_bad_good: p_bg,
            loss_good: 0.0,
            loss_bad: 1.0,
        });
        let mut link = LinkChannel::new(7, 0, 1, (1, 2), &o);
        let (mut bursts, mut run) = (Vec::new(), 0u64);
        for k in 0..200_000u64 {
            match link.transmit(k * 500_000_000, &o).1 {
                Outcome::Lost => run += 1,
                Outcome::Delivered(_) | Outcome::Outage => {
                    if run > 0 {
                        bursts.push(run as f64);
                    }
                    run = 0;
                }
            }
        }
        let n = bursts.len() as f64;
        let mean = bursts.iter().sum::<f64>() / n;
        // Burst lengths are Geometric(p_bg): mean 1/p, variance (1 − p)/p²; 99.9 % interval.
        let (mu, sd) = (1.0 / p_bg, ((1.0 - p_bg) / (p_bg * p_bg) / n).sqrt());
        assert!(n > 1000.0, "only {n} bursts");
        assert!((mean - mu).abs() <= 3.29 * sd, "mean burst {mean} vs {mu} ± {}", 3.29 * sd);
    }

    #[test]
    fn nothing_is_delivered_inside_an_outage() {
        let o = NetworkOptions {
            jitter: Jitter::Exponential { mean_ms: 300.0 },
            outages: vec![Outage { start_s: 10.0, end_s: 20.0, links: None }],
            ..NetworkOptions::default()
        };
        let mut link = LinkChannel::new(3, 0, 1, (1, 2), &o);
        let mut outage = 0;
        for k in 0..600u64 {
            match link.transmit(k * 50_000_000, &o).1 {
                Outcome::Delivered(at) => {
                    assert!(!(10e9 as u64..20e9 as u64).contains(&at), "delivered at {at} ns")
                }
                Outcome::Outage => outage += 1,
                Outcome::Lost => panic!("no random loss configured"),
            }
        }
        assert!(outage >= 200, "{outage} packets lost to the outage");
        // A named outage spares the other links.
        let named = NetworkOptions {
            outages: vec![Outage { start_s: 0.0, end_s: 100.0, links: Some(vec![(0, 1)]) }],
            ..NetworkOptions::default()
        };
        assert_eq!(LinkChannel::new(3, 0, 1, (1, 2), &named).transmit(1, &named).1, Outcome::Outage);
        assert!(matches!(
            LinkChannel::new(3, 1, 2, (2, 3), &named).transmit(1, &named).1,
            Outcome::Delivered(_)
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(5),
            ..ProptestConfig::default()
        })]

        /// Every delivery comes at or after send time + the fixed delay, at least one tick later,
        /// on the tick grid; sequence numbers count up from 0.
        #[test]
        fn deliveries_never_precede_send_plus_fixed_delay(
            delay_ms in 0.0..500.0f64, jitter_ms in 0.0..500.0f64, expo in any::<bool>(),
            tick_us in 1u64..100_000, prob in 0.0..0.9f64, seed in any::<u64>(),
        ) {
            let o = NetworkOptions {
                loss: LossModel::Bernoulli { prob },
                delay_ms,
                jitter: if expo { Jitter::Exponential { mean_ms: jitter_ms } } else { Jitter::Uniform { max_ms: jitter_ms } },
                tick_ns: tick_us * 1000,
                ..NetworkOptions::default()
            };
            let mut link = LinkChannel::new(seed, 0, 1, (1, 2), &o);
            for k in 0..200u64 {
                let sent = k * 100_000_000 + 123;
                let (seq, out) = link.transmit(sent, &o);
                prop_assert_eq!(seq, k);
                if let Outcome::Delivered(at) = out {
                    prop_assert!(at as f64 >= sent as f64 + delay_ms * 1e6 - 1e-3);
                    prop_assert!(at >= sent + o.tick_ns);
                    prop_assert_eq!((at - sent) % o.tick_ns, 0);
                }
            }
        }
    }
}

/// The network as an event-handling model: `Send` (from an onboard, lane CONTROL) becomes a
/// `Deliver` to the receiving onboard (lane NETWORK) later, or nothing.
#[derive(Debug)]
pub struct NetworkModel {
    options: NetworkOptions,
    seed: u64,
    ids: Vec<u32>,
    onboards: Vec<engine::ModelId>,
    /// The links used so far, by (from, to).
    pub links: std::collections::BTreeMap<(u32, u32), LinkChannel>,
}

impl NetworkModel {
    /// A network between the onboards (by vehicle index), vehicle ids naming the link streams.
    pub fn new(
        options: NetworkOptions,
        seed: u64,
        ids: Vec<u32>,
        onboards: Vec<engine::ModelId>,
    ) -> NetworkModel {
        NetworkModel { options, seed, ids, onboards, links: std::collections::BTreeMap::new() }
    }

    /// Totals over every link.
    pub fn totals(&self) -> LinkCounters {
        let mut t = LinkCounters::default();
        for l in self.links.values() {
            t.sent += l.counters.sent;
            t.delivered += l.counters.delivered;
            t.lost_random += l.counters.lost_random;
            t.lost_outage += l.counters.lost_outage;
        }
        t
    }
}

impl engine::Model<crate::event::Ev> for NetworkModel {
    fn handle(&mut self, event: crate::event::Ev, cx: &mut engine::Context<'_, crate::event::Ev>) {
        use crate::event::Ev;
        match event {
            Ev::Send(mut packet) => {
                let (from, to) = (packet.from, packet.to);
                let (seed, ids, options) = (self.seed, &self.ids, &self.options);
                let link = self.links.entry((from, to)).or_insert_with(|| {
                    LinkChannel::new(seed, from, to, (ids[from as usize], ids[to as usize]), options)
                });
                let now = cx.now().as_ns();
                let (seq, outcome) = link.transmit(now, &self.options);
                packet.seq = seq;
                packet.sent_ns = now;
                if let Outcome::Delivered(at) = outcome {
                    let _ = cx.schedule_at(
                        engine::SimTime::from_ns(at),
                        self.onboards[to as usize],
                        Ev::Deliver(packet),
                    );
                }
            }
            Ev::Phold
            | Ev::Step
            | Ev::Sample
            | Ev::Measured(_)
            | Ev::ControlTick
            | Ev::Command { .. }
            | Ev::FaultOnset { .. }
            | Ev::ThreatAppears { .. }
            | Ev::Replanned { .. }
            | Ev::Deliver(_)
            | Ev::DetectTick
            | Ev::Alarm(_)
            | Ev::Reattached(_)
            | Ev::Epoch { .. }
            | Ev::Engage { .. }
            | Ev::ScriptedHit { .. }
            | Ev::Hit { .. }
            | Ev::Route(_)
            | Ev::Detached { .. }
            | Ev::RunAborted(_)
            | Ev::Collision(_) => panic!("network: unexpected event {event:?}"),
        }
    }
}
