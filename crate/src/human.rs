//! The bounded-rationality disuse model of the human (docs/model.md).
//!
//! `P(a^h = a | a^r = a) = t + (1 - t) p^a` and `P(a^h = 1 - a | a^r = a) = (1 - t)(1 - p^a)`,
//! with `p^a = softmax(kappa E[R^h(a)])` over the two actions.

use crate::reward::{Action, Costs, expected_rewards};
use serde::{Deserialize, Serialize};

/// The behavior model: rationality `kappa` and the reward costs it judges with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BehaviorModel {
    /// `kappa >= 0`: 0 chooses uniformly at random, large values choose the better action.
    pub kappa: f64,
    /// `H` and `C`.
    pub costs: Costs,
}

impl BehaviorModel {
    /// `[p^0, p^1]`: the probabilities of each action when the human ignores the robot,
    /// `softmax(kappa * E[R(a)])` for health weight `health_weight` at threat probability
    /// `threat_probability`.
    ///
    /// ```
    /// use trustaware::human::BehaviorModel;
    /// use trustaware::reward::Costs;
    /// let uniform = BehaviorModel { kappa: 0.0, costs: Costs::default() };
    /// assert_eq!(uniform.action_probabilities(0.9, 0.8), [0.5, 0.5]);
    /// ```
    pub fn action_probabilities(&self, health_weight: f64, threat_probability: f64) -> [f64; 2] {
        let e = expected_rewards(health_weight, threat_probability, self.costs);
        // softmax of two values: p1 = 1 / (1 + exp(kappa (E0 - E1))), computed stably.
        let z = self.kappa * (e[0] - e[1]);
        let p1 = if z >= 0.0 {
            let q = crate::special::exp(-z);
            q / (1.0 + q)
        } else {
            1.0 / (1.0 + crate::special::exp(z))
        };
        [1.0 - p1, p1]
    }

    /// `[P(a^h = 0), P(a^h = 1)]` given the recommendation, trust `trust` and the weights.
    pub fn choice_probabilities(
        &self,
        trust: f64,
        recommendation: Action,
        health_weight: f64,
        threat_probability: f64,
    ) -> [f64; 2] {
        let p = self.action_probabilities(health_weight, threat_probability);
        let a = recommendation.index();
        let mut out = [0.0; 2];
        out[a] = trust + (1.0 - trust) * p[a];
        out[1 - a] = (1.0 - trust) * p[1 - a];
        out
    }

    /// `P(a^h = a^r)`: the probability the human follows the recommendation.
    pub fn follow_probability(
        &self,
        trust: f64,
        recommendation: Action,
        health_weight: f64,
        threat_probability: f64,
    ) -> f64 {
        self.choice_probabilities(trust, recommendation, health_weight, threat_probability)
            [recommendation.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(kappa: f64) -> BehaviorModel {
        BehaviorModel {
            kappa,
            costs: Costs::default(),
        }
    }

    #[test]
    fn softmax_matches_closed_form() {
        // w = 0.7, d = 0.6: E0 = -4.2, E1 = -3; p1 = e^{-3k} / (e^{-4.2k} + e^{-3k}).
        for kappa in [0.2, 1.0, 5.0] {
            let p = model(kappa).action_probabilities(0.7, 0.6);
            let (e0, e1) = ((-4.2f64 * kappa).exp(), (-3.0f64 * kappa).exp());
            assert!((p[1] - e1 / (e0 + e1)).abs() < 1e-14);
            assert!((p[0] + p[1] - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn extreme_kappa_is_finite() {
        let p = model(1e6).action_probabilities(0.9, 0.9);
        assert_eq!(p, [0.0, 1.0]);
        let p = model(1e6).action_probabilities(0.1, 0.1);
        assert_eq!(p, [1.0, 0.0]);
    }

    #[test]
    fn choice_probabilities_sum_to_one_and_full_trust_follows() {
        let m = model(0.2);
        for a in Action::ALL {
            let c = m.choice_probabilities(0.37, a, 0.4, 0.8);
            assert!((c[0] + c[1] - 1.0).abs() < 1e-15);
            assert_eq!(m.follow_probability(1.0, a, 0.4, 0.8), 1.0);
        }
        // Zero trust: the human acts on its own, p^a.
        let p = m.action_probabilities(0.4, 0.8);
        assert_eq!(m.choice_probabilities(0.0, Action::Use, 0.4, 0.8), p);
    }
}
