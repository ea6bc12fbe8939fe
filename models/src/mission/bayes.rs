//! The recursive Bayesian filter over red configurations (docs/model-reference.md §2.3, A18).
//!
//! Red hides its units in one of K configurations. Blue starts from a prior and, after every
//! report r (a detection/classification of some zone), updates
//! `π_{k+1}(c) ∝ π_k(c) · P(r | c)`. With perfect information the likelihood is an indicator and
//! the posterior collapses on the true configuration at the first report.
//!
//! When red moves (issue 17), its configuration follows a Markov chain between decision epochs,
//! `P(c_{k+1} = c' | c_k = c) = T(c, c')` ([`Transition`]), and the filter predicts before each
//! update: `π⁻_{k+1}(c') = Σ_c π_k(c) T(c, c')` ([`Belief::predict`]), then weighs the reports
//! as above (the prediction–correction recursion of a hidden Markov model's forward filter).

/// The likelihood table of one kind of report: `p[c][r]` = P(report r | configuration c); every
/// row sums to 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Likelihood {
    rows: Vec<Vec<f64>>,
}

/// Why a likelihood table or a prior is unusable.
#[derive(Clone, Debug, PartialEq)]
pub enum BayesError {
    /// A probability outside [0, 1] (or not finite), at (row, column).
    OutOfRange(usize, usize, f64),
    /// A row that does not sum to 1 (within 1e-9).
    RowSum(usize, f64),
    /// Rows of different lengths, or none.
    Shape,
    /// A report that every configuration gives probability 0.
    Impossible(usize),
}

impl std::fmt::Display for BayesError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BayesError::OutOfRange(r, c, p) => {
                write!(f, "row {r}, column {c}: {p} is not a probability in [0, 1]")
            }
            BayesError::RowSum(r, s) => write!(f, "row {r} sums to {s}, not 1"),
            BayesError::Shape => f.write_str("rows must be non-empty and of equal length"),
            BayesError::Impossible(r) => write!(f, "report {r} has probability 0 under every configuration"),
        }
    }
}

impl std::error::Error for BayesError {}

fn check_rows(rows: &[Vec<f64>]) -> Result<(), BayesError> {
    let width = rows.first().map_or(0, Vec::len);
    if width == 0 || rows.iter().any(|r| r.len() != width) {
        return Err(BayesError::Shape);
    }
    for (i, row) in rows.iter().enumerate() {
        for (j, &p) in row.iter().enumerate() {
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(BayesError::OutOfRange(i, j, p));
            }
        }
        let s: f64 = row.iter().sum();
        if (s - 1.0).abs() > 1e-9 {
            return Err(BayesError::RowSum(i, s));
        }
    }
    Ok(())
}

/// A Markov transition of red configurations between decision epochs: `T(c, c')` = P(red is in
/// c' at the next epoch | it is in c now); square, every row sums to 1 (within 1e-9), every
/// entry a probability.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// The nonzero entries of each row, (c', T(c, c')), in increasing c'.
    rows: Vec<Vec<(usize, f64)>>,
}

impl Transition {
    /// A checked transition: one row per configuration, one column per configuration.
    pub fn new(rows: Vec<Vec<f64>>) -> Result<Transition, BayesError> {
        check_rows(&rows)?;
        if rows.iter().any(|r| r.len() != rows.len()) {
            return Err(BayesError::Shape);
        }
        let sparse =
            rows.iter().map(|r| r.iter().copied().enumerate().filter(|(_, p)| *p > 0.0).collect()).collect();
        Ok(Transition { rows: sparse })
    }

    /// Number of configurations.
    pub fn configurations(&self) -> usize {
        self.rows.len()
    }

    /// The nonzero entries of row `c`: (c', T(c, c')), in increasing c'.
    pub fn row(&self, c: usize) -> &[(usize, f64)] {
        &self.rows[c]
    }

    /// The next configuration from `c` for a uniform draw `u` in [0, 1): the first c' whose
    /// cumulative probability exceeds u (the last nonzero entry if rounding leaves u above
    /// the row's sum).
    pub fn draw(&self, c: usize, u: f64) -> usize {
        let row = &self.rows[c];
        let mut acc = 0.0;
        for &(next, p) in row {
            acc += p;
            if u < acc {
                return next;
            }
        }
        row.last().map_or(c, |&(next, _)| next)
    }
}

impl Likelihood {
    /// A checked table: one row per configuration, one column per report.
    pub fn new(rows: Vec<Vec<f64>>) -> Result<Likelihood, BayesError> {
        check_rows(&rows)?;
        Ok(Likelihood { rows })
    }

    /// Perfect information: report c exactly when the configuration is c.
    pub fn perfect(configurations: usize) -> Likelihood {
        let rows = (0..configurations)
            .map(|c| (0..configurations).map(|r| f64::from(u8::from(r == c))).collect())
            .collect();
        Likelihood { rows }
    }

    /// Number of configurations.
    pub fn configurations(&self) -> usize {
        self.rows.len()
    }

    /// P(report r | configuration c).
    pub fn p(&self, c: usize, r: usize) -> f64 {
        self.rows[c][r]
    }
}

/// The posterior over red configurations.
#[derive(Clone, Debug, PartialEq)]
pub struct Belief {
    p: Vec<f64>,
}

impl Belief {
    /// A checked prior.
    pub fn new(prior: Vec<f64>) -> Result<Belief, BayesError> {
        check_rows(std::slice::from_ref(&prior))?;
        Ok(Belief { p: prior })
    }

    /// The uniform prior over `k` configurations.
    pub fn uniform(k: usize) -> Belief {
        Belief { p: vec![1.0 / k as f64; k] }
    }

    /// Perfect information: all mass on `truth` among `k` configurations.
    pub fn point_mass(k: usize, truth: usize) -> Belief {
        let mut p = vec![0.0; k];
        p[truth] = 1.0;
        Belief { p }
    }

    /// The probabilities, by configuration.
    pub fn probabilities(&self) -> &[f64] {
        &self.p
    }

    /// One report: π(c) ← π(c) P(r | c) / Σ. A report impossible under the belief is an error
    /// and leaves it unchanged.
    pub fn update(&mut self, l: &Likelihood, r: usize) -> Result<(), BayesError> {
        let post: Vec<f64> = self.p.iter().enumerate().map(|(c, &pc)| pc * l.p(c, r)).collect();
        let z: f64 = post.iter().sum();
        if z <= 0.0 {
            return Err(BayesError::Impossible(r));
        }
        self.p = post.into_iter().map(|x| x / z).collect();
        Ok(())
    }

    /// The predict step of a moving red: π(c') ← Σ_c π(c) T(c, c') (renormalised, so that
    /// rounding never lets the mass drift from 1).
    pub fn predict(&mut self, t: &Transition) {
        let mut next = vec![0.0; self.p.len()];
        for (c, &pc) in self.p.iter().enumerate() {
            if pc > 0.0 {
                for &(n, q) in t.row(c) {
                    next[n] += pc * q;
                }
            }
        }
        let z: f64 = next.iter().sum();
        if z > 0.0 {
            self.p = next.into_iter().map(|x| x / z).collect();
        }
    }

    /// The most probable configuration (the lowest index on ties).
    pub fn map(&self) -> usize {
        let mut best = 0;
        for (c, &x) in self.p.iter().enumerate() {
            if x > self.p[best] {
                best = c;
            }
        }
        best
    }
}

/// One step of a [`Filter`]'s record.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    /// A report r weighed by its likelihood table.
    Update(Likelihood, usize),
    /// Red moved: the predict step.
    Predict,
}

/// The forward filter of a moving red that accepts a late observation: a report on the
/// configuration of an earlier epoch (an engagement drawn at an epoch and seen at the crossing,
/// after red has moved on) is weighed against the belief of that epoch, and the predict and update
/// steps after it are replayed, so the belief is the exact posterior of every report received,
/// each on the epoch it is about (an out-of-sequence measurement in an HMM's forward recursion).
/// Weighing it against the belief predicted since would take "zone z holds a unit now" for
/// "zone z held one at the epoch": it zeroes the configuration red has moved to when the unit
/// left. Epochs are counted by predict steps: epoch k is what lies between the k-th and the
/// (k+1)-th.
#[derive(Clone, Debug, PartialEq)]
pub struct Filter {
    prior: Belief,
    steps: Vec<Step>,
    belief: Belief,
}

impl Filter {
    /// A filter from `prior`, at epoch 0.
    pub fn new(prior: Belief) -> Filter {
        Filter { belief: prior.clone(), prior, steps: Vec::new() }
    }

    /// The posterior now.
    pub fn belief(&self) -> &Belief {
        &self.belief
    }

    /// The current epoch: predict steps so far.
    pub fn epoch(&self) -> usize {
        self.steps.iter().filter(|s| matches!(s, Step::Predict)).count()
    }

    /// A report on the configuration now ([`Belief::update`]; an impossible one is an error and
    /// changes nothing, and is not kept).
    pub fn update(&mut self, l: &Likelihood, r: usize) -> Result<(), BayesError> {
        self.belief.update(l, r)?;
        self.steps.push(Step::Update(l.clone(), r));
        Ok(())
    }

    /// Red moved ([`Belief::predict`]).
    pub fn predict(&mut self, t: &Transition) {
        self.belief.predict(t);
        self.steps.push(Step::Predict);
    }

    /// A report on the configuration of epoch `epoch` (≤ the current one): kept at the end of
    /// that epoch's steps, and every step after it replayed from the prior. An update that is
    /// impossible where it falls changes nothing (and is not kept), as in [`Filter::update`].
    pub fn update_at(
        &mut self,
        epoch: usize,
        l: &Likelihood,
        r: usize,
        t: &Transition,
    ) -> Result<(), BayesError> {
        let mut predicts = 0;
        let at = self
            .steps
            .iter()
            .position(|s| {
                predicts += usize::from(matches!(s, Step::Predict));
                predicts > epoch
            })
            .unwrap_or(self.steps.len());
        let mut steps = self.steps.clone();
        steps.insert(at, Step::Update(l.clone(), r));
        let mut b = self.prior.clone();
        let mut kept = Vec::with_capacity(steps.len());
        for (i, s) in steps.into_iter().enumerate() {
            let ok = match &s {
                Step::Update(l, r) => b.update(l, *r),
                Step::Predict => {
                    b.predict(t);
                    Ok(())
                }
            };
            match ok {
                Ok(()) => kept.push(s),
                Err(e) if i == at => return Err(e),
                Err(_) => {}
            }
        }
        (self.steps, self.belief) = (kept, b);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_posterior_equals_a_hand_computation_on_three_configurations() {
        // Prior (0.5, 0.3, 0.2); report 0 with P = (0.8, 0.1, 0.3).
        // Unnormalised: 0.40, 0.03, 0.06; Σ = 0.49; posterior 0.816327, 0.061224, 0.122449.
        let l = Likelihood::new(vec![vec![0.8, 0.2], vec![0.1, 0.9], vec![0.3, 0.7]]).unwrap();
        let mut b = Belief::new(vec![0.5, 0.3, 0.2]).unwrap();
        b.update(&l, 0).unwrap();
        let want = [0.40 / 0.49, 0.03 / 0.49, 0.06 / 0.49];
        for (got, want) in b.probabilities().iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // Then report 1: 0.816327·0.2, 0.061224·0.9, 0.122449·0.7 → 0.163265, 0.055102, 0.085714.
        b.update(&l, 1).unwrap();
        let z = 0.40 / 0.49 * 0.2 + 0.03 / 0.49 * 0.9 + 0.06 / 0.49 * 0.7;
        assert!((b.probabilities()[0] - 0.40 / 0.49 * 0.2 / z).abs() < 1e-12);
    }

    #[test]
    fn repeated_noisy_reports_concentrate_on_the_true_configuration() {
        // Twelve configurations, reports right with probability 0.6, else uniform over the rest.
        let k = 12;
        let rows = (0..k)
            .map(|c| (0..k).map(|r| if r == c { 0.6 } else { 0.4 / (k - 1) as f64 }).collect())
            .collect();
        let l = Likelihood::new(rows).unwrap();
        let truth = 7;
        let mut rng = engine::Stream::new(3, "bayes-test");
        let mut b = Belief::uniform(k);
        for _ in 0..60 {
            let r = if rng.bernoulli(0.6) {
                truth
            } else {
                let other = rng.below(k as u64 - 1) as usize;
                if other >= truth { other + 1 } else { other }
            };
            b.update(&l, r).unwrap();
        }
        assert_eq!(b.map(), truth);
        assert!(b.probabilities()[truth] > 0.999, "{:?}", b.probabilities());
    }

    #[test]
    fn perfect_information_collapses_at_once_and_bad_tables_are_refused() {
        let mut b = Belief::uniform(4);
        b.update(&Likelihood::perfect(4), 2).unwrap();
        assert_eq!(b.probabilities(), &[0.0, 0.0, 1.0, 0.0]);
        assert_eq!(b.update(&Likelihood::perfect(4), 1), Err(BayesError::Impossible(1)));
        assert_eq!(b.probabilities()[2], 1.0, "an impossible report leaves the belief alone");
        assert!(matches!(Likelihood::new(vec![vec![0.5, 0.6]]), Err(BayesError::RowSum(0, _))));
        assert!(matches!(Likelihood::new(vec![vec![1.2, -0.2]]), Err(BayesError::OutOfRange(0, 0, _))));
        assert_eq!(Likelihood::new(vec![vec![0.5, 0.5], vec![1.0]]), Err(BayesError::Shape));
        assert!(Belief::new(vec![0.5, 0.4]).is_err());
    }

    #[test]
    fn a_late_engagement_is_weighed_at_its_own_epoch_as_a_hand_computation() {
        // Two configurations: A (a unit in the zone) and B (none). Red moves A→B with 0.2 and
        // stays in B. The zone engaged at epoch 0 (A then, for certain); blue learns it after
        // red's move and a report r (P(r | A) = 0.5, P(r | B) = 0.25) at epoch 1.
        let t = Transition::new(vec![vec![0.8, 0.2], vec![0.0, 1.0]]).unwrap();
        let engaged = Likelihood::new(vec![vec![1.0, 0.0], vec![0.0, 1.0]]).unwrap();
        let report = Likelihood::new(vec![vec![0.5, 0.5], vec![0.25, 0.75]]).unwrap();
        let mut f = Filter::new(Belief::uniform(2));
        f.predict(&t);
        f.update(&report, 0).unwrap();
        assert_eq!(f.epoch(), 1);
        f.update_at(0, &engaged, 0, &t).unwrap();
        // Epoch 0: (1, 0); predicted: (0.8, 0.2); the report: (0.4, 0.05) / 0.45.
        let want = [0.4 / 0.45, 0.05 / 0.45];
        for (got, want) in f.belief().probabilities().iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // Weighed against the belief now instead, it would rule out B, where red may be.
        let mut now = Belief::uniform(2);
        now.predict(&t);
        now.update(&report, 0).unwrap();
        now.update(&engaged, 0).unwrap();
        assert_eq!(now.probabilities(), &[1.0, 0.0]);
        // At the current epoch it is an ordinary update; an impossible one changes nothing.
        let mut g = f.clone();
        g.update_at(1, &engaged, 0, &t).unwrap();
        assert_eq!(g.belief().probabilities(), &[1.0, 0.0]);
        assert_eq!(g.update_at(1, &engaged, 1, &t), Err(BayesError::Impossible(1)));
        assert_eq!(g.belief().probabilities(), &[1.0, 0.0]);
    }

    #[test]
    fn the_predict_step_equals_a_hand_computation_and_bad_transitions_are_refused() {
        // π = (0.5, 0.3, 0.2), T rows (0.8, 0.2, 0), (0.1, 0.9, 0), (0, 0.5, 0.5):
        // π⁻ = (0.5·0.8 + 0.3·0.1, 0.5·0.2 + 0.3·0.9 + 0.2·0.5, 0.2·0.5) = (0.43, 0.47, 0.10).
        let t = Transition::new(vec![vec![0.8, 0.2, 0.0], vec![0.1, 0.9, 0.0], vec![0.0, 0.5, 0.5]]).unwrap();
        let mut b = Belief::new(vec![0.5, 0.3, 0.2]).unwrap();
        b.predict(&t);
        for (got, want) in b.probabilities().iter().zip([0.43, 0.47, 0.10]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // Then an update weighs the predicted belief, not the old one.
        let l = Likelihood::new(vec![vec![1.0, 0.0], vec![0.5, 0.5], vec![0.0, 1.0]]).unwrap();
        b.update(&l, 0).unwrap();
        let z = 0.43 + 0.47 * 0.5;
        assert!((b.probabilities()[0] - 0.43 / z).abs() < 1e-12);
        assert_eq!(t.draw(0, 0.79), 0);
        assert_eq!(t.draw(0, 0.81), 1);
        assert_eq!(t.draw(2, 0.99), 2);
        assert!(matches!(
            Transition::new(vec![vec![0.5, 0.4], vec![0.0, 1.0]]),
            Err(BayesError::RowSum(0, _))
        ));
        assert!(matches!(
            Transition::new(vec![vec![1.0, 0.0], vec![1.1, -0.1]]),
            Err(BayesError::OutOfRange(1, 0, _))
        ));
        assert!(matches!(
            Transition::new(vec![vec![f64::NAN, 1.0], vec![0.0, 1.0]]),
            Err(BayesError::OutOfRange(0, 0, _))
        ));
        assert_eq!(Transition::new(vec![vec![1.0, 0.0]]), Err(BayesError::Shape));
    }
}
