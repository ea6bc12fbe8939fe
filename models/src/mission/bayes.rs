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
