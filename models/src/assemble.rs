//! Assembly: a validated [`Scenario`] becomes a wired [`Simulation`].
//!
//! PHOLD wiring (every LP may send to every LP, itself included):
//!
//! ```text
//!   phold/lp/0 ──┐      ┌──▶ phold/lp/0
//!   phold/lp/1 ──┼─ Ev::Phold ─┼──▶ phold/lp/1
//!      ...       │      │      ...
//!   phold/lp/N-1 ┘      └──▶ phold/lp/N-1
//! ```

use engine::{InitError, ModelId, SimInit, SimTime, Simulation};

use crate::event::Ev;
use crate::phold::{PholdLp, lp_name};
use crate::scenario::{Scenario, World};
use crate::summary::RunSummary;

/// A wired simulation and the ids needed to read its results.
#[derive(Debug)]
pub struct Built {
    /// The simulation, initialised at t = 0.
    pub sim: Simulation<Ev>,
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// The master seed used.
    pub seed: u64,
    lp_ids: Vec<ModelId>,
}

impl Built {
    /// Wires `scenario` under the master seed `seed`.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Built, InitError> {
        let mut init = SimInit::new(seed);
        let mut lp_ids = Vec::new();
        match &scenario.world {
            World::Phold(p) => {
                for i in 0..p.lps {
                    lp_ids.push(init.declare(lp_name(i))?);
                }
                let first = lp_ids[0];
                for (i, id) in lp_ids.iter().enumerate() {
                    init.install(*id, PholdLp::new(i as u32, first, *p))?;
                }
            }
        }
        let sim = init.init(SimTime::ZERO)?;
        Ok(Built { sim, scenario: scenario.clone(), seed, lp_ids })
    }

    /// The end time of the scenario.
    pub fn end(&self) -> SimTime {
        SimTime::ZERO + self.scenario.duration
    }

    /// Events handled by each PHOLD LP, in LP order.
    pub fn phold_handled(&self) -> Vec<u64> {
        self.lp_ids.iter().filter_map(|id| self.sim.model::<PholdLp>(*id).map(PholdLp::handled)).collect()
    }

    /// The summary of the run so far (the deterministic part of `idcfd run --json`).
    pub fn summary(&self) -> RunSummary {
        let stats = self.sim.stats();
        RunSummary {
            scenario: self.scenario.name.clone(),
            seed: self.seed,
            sim_time_s: stats.now.as_secs_f64(),
            events: stats.delivered,
            fingerprint: self.sim.fingerprint().to_string(),
            world: match self.scenario.world {
                World::Phold(_) => "phold",
            },
        }
    }
}
