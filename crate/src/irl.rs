//! Bayesian inverse reinforcement learning of the human's health weight
//! (docs/model.md).
//!
//! A grid belief over `w_h` in `[0, 1]`. After the human follows the recommendation the belief is
//! multiplied by `t + (1 - t) p^{a^r}(w)`, after not following by `(1 - t)(1 - p^{a^r}(w))`,
//! then normalized. The estimate `w^hat_h` is the posterior mean.

use crate::human::BehaviorModel;
use crate::reward::Action;
use serde::{Deserialize, Serialize};

/// What is wrong with a grid or prior.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BeliefError {
    /// The step does not divide `[0, 1]` into a whole number of intervals.
    #[error("grid step must be in (0, 1] and divide 1 evenly, got {step}")]
    BadStep {
        /// The offending step.
        step: f64,
    },
    /// The prior has the wrong number of points.
    #[error("prior has {got} points but the grid has {expected}")]
    PriorLength {
        /// Grid points.
        expected: usize,
        /// Prior points given.
        got: usize,
    },
    /// A prior weight is negative or not finite, or all are zero.
    #[error("prior weights must be finite, non-negative and not all zero")]
    BadPrior,
}

/// The grid posterior over the human's health weight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HealthWeightBelief {
    /// Grid points `0, step, ..., 1`.
    pub grid: Vec<f64>,
    /// Posterior probability of each grid point (sums to 1).
    pub posterior: Vec<f64>,
}

impl HealthWeightBelief {
    /// A belief on the grid of step `step`, uniform or proportional to `prior`.
    ///
    /// ```
    /// use trustaware::irl::HealthWeightBelief;
    /// let b = HealthWeightBelief::new(0.05, None).unwrap();
    /// assert_eq!(b.grid.len(), 21);
    /// assert!((b.mean() - 0.5).abs() < 1e-12);
    /// ```
    pub fn new(step: f64, prior: Option<&[f64]>) -> Result<Self, BeliefError> {
        if !(step.is_finite() && step > 0.0 && step <= 1.0) {
            return Err(BeliefError::BadStep { step });
        }
        let intervals = (1.0 / step).round();
        if ((1.0 / step) - intervals).abs() > 1e-9 * intervals.max(1.0) {
            return Err(BeliefError::BadStep { step });
        }
        let n = intervals as usize + 1;
        let grid: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let posterior = match prior {
            None => vec![1.0 / n as f64; n],
            Some(p) => {
                if p.len() != n {
                    return Err(BeliefError::PriorLength {
                        expected: n,
                        got: p.len(),
                    });
                }
                if p.iter().any(|x| !x.is_finite() || *x < 0.0) {
                    return Err(BeliefError::BadPrior);
                }
                let total: f64 = p.iter().sum();
                if total <= 0.0 || !total.is_finite() {
                    return Err(BeliefError::BadPrior);
                }
                p.iter().map(|x| x / total).collect()
            }
        };
        Ok(HealthWeightBelief { grid, posterior })
    }

    /// `w^hat_h`: the posterior mean.
    pub fn mean(&self) -> f64 {
        self.grid
            .iter()
            .zip(&self.posterior)
            .map(|(w, p)| w * p)
            .sum()
    }

    /// Bayes' rule after one site: the human `followed` (or not) `recommendation` while the
    /// agent estimated trust `trust`, the drone reading was `reading`, under `behavior`.
    ///
    /// Returns `false` and leaves the belief unchanged if the observation had zero
    /// likelihood under every grid point (possible only at trust exactly 1 or infinite kappa).
    pub fn update(
        &mut self,
        followed: bool,
        recommendation: Action,
        trust: f64,
        reading: f64,
        behavior: &BehaviorModel,
    ) -> bool {
        let a = recommendation.index();
        let mut total = 0.0;
        let updated: Vec<f64> = self
            .grid
            .iter()
            .zip(&self.posterior)
            .map(|(&w, &prior)| {
                let p = behavior.action_probabilities(w, reading)[a];
                let likelihood = if followed {
                    trust + (1.0 - trust) * p
                } else {
                    (1.0 - trust) * (1.0 - p)
                };
                let x = prior * likelihood;
                total += x;
                x
            })
            .collect();
        if !(total > 0.0 && total.is_finite()) {
            return false;
        }
        for (slot, x) in self.posterior.iter_mut().zip(updated) {
            *slot = x / total;
        }
        true
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::reward::Costs;

    fn behavior(kappa: f64) -> BehaviorModel {
        BehaviorModel {
            kappa,
            costs: Costs::default(),
        }
    }

    #[test]
    fn hand_computed_three_point_posterior() {
        // Grid {0, 0.5, 1}, uniform prior, kappa = 1, H = C = 10, reading d = 0.8, trust 0.6.
        // E0(w) = -8w, E1(w) = -10(1 - w); p^1(w) = 1 / (1 + e^{E0 - E1}).
        //   w = 0:   E0 = 0,  E1 = -10, p1 = 1 / (1 + e^{10})
        //   w = 0.5: E0 = -4, E1 = -5,  p1 = 1 / (1 + e^{1})
        //   w = 1:   E0 = -8, E1 = 0,   p1 = 1 / (1 + e^{-8})
        // The human followed a recommendation to use the robot: likelihood 0.6 + 0.4 p1.
        let p1 = [
            1.0 / (1.0 + 10f64.exp()),
            1.0 / (1.0 + 1f64.exp()),
            1.0 / (1.0 + (-8f64).exp()),
        ];
        let l: Vec<f64> = p1.iter().map(|p| 0.6 + 0.4 * p).collect();
        let z: f64 = l.iter().sum();
        let mut b = HealthWeightBelief::new(0.5, None).unwrap();
        assert!(b.update(true, Action::Use, 0.6, 0.8, &behavior(1.0)));
        for k in 0..3 {
            assert!((b.posterior[k] - l[k] / z).abs() < 1e-14);
        }
        // Numbers written out: l = (0.6000182, 0.7075766, 0.9998659), z = 2.3074606.
        assert!((b.posterior[0] - 0.260033).abs() < 1e-6);
        assert!((b.posterior[2] - 0.433319).abs() < 1e-6);
        // Then the human did not follow a recommendation not to use it: (1 - t)(1 - p0).
        assert!(b.update(false, Action::NotUse, 0.6, 0.8, &behavior(1.0)));
        let l2: Vec<f64> = p1.iter().map(|p| 0.4 * p).collect();
        let post: Vec<f64> = (0..3).map(|k| l[k] * l2[k]).collect();
        let z2: f64 = post.iter().sum();
        for k in 0..3 {
            assert!((b.posterior[k] - post[k] / z2).abs() < 1e-14);
        }
    }

    #[test]
    fn uniform_chooser_teaches_nothing() {
        let mut b = HealthWeightBelief::new(0.05, None).unwrap();
        let before = b.clone();
        b.update(false, Action::Use, 0.3, 0.9, &behavior(0.0));
        for (x, y) in b.posterior.iter().zip(&before.posterior) {
            assert!((x - y).abs() < 1e-15);
        }
    }

    #[test]
    fn rejects_bad_grids_and_priors() {
        assert!(matches!(
            HealthWeightBelief::new(0.3, None),
            Err(BeliefError::BadStep { .. })
        ));
        assert!(HealthWeightBelief::new(0.0, None).is_err());
        assert_eq!(
            HealthWeightBelief::new(0.5, Some(&[1.0, 1.0])),
            Err(BeliefError::PriorLength {
                expected: 3,
                got: 2
            })
        );
        assert_eq!(
            HealthWeightBelief::new(0.5, Some(&[1.0, -1.0, 1.0])),
            Err(BeliefError::BadPrior)
        );
        let b = HealthWeightBelief::new(0.5, Some(&[0.0, 1.0, 3.0])).unwrap();
        assert!((b.mean() - 0.875).abs() < 1e-15);
    }

    #[test]
    fn impossible_observation_leaves_belief() {
        let mut b = HealthWeightBelief::new(0.5, None).unwrap();
        let before = b.clone();
        assert!(!b.update(false, Action::Use, 1.0, 0.5, &behavior(1.0)));
        assert_eq!(b, before);
    }
}
