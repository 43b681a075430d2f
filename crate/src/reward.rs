//! Rewards and the performance rule (docs/model.md).
//!
//! `R(a, D) = -w_h * h(a, D) - (1 - w_h) * c(a)` with `h(0, 1) = H` (the health cost of meeting
//! a threat unprotected) and `c(1) = C` (the time cost of deploying the armored robot).

use serde::{Deserialize, Serialize};

/// What the agent recommends or the human does at a site.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(into = "u8", try_from = "u8")]
#[cfg_attr(not(target_arch = "wasm32"), ts(type = "0 | 1"))]
pub enum Action {
    /// Search the site without the armored robot (0): fast, unprotected.
    NotUse = 0,
    /// Deploy the armored robot (1): protected, costs time.
    Use = 1,
}

impl Action {
    /// Both actions, in index order.
    pub const ALL: [Action; 2] = [Action::NotUse, Action::Use];

    /// `0` or `1`, the index used in Q-value and probability arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The other action.
    pub fn other(self) -> Action {
        match self {
            Action::NotUse => Action::Use,
            Action::Use => Action::NotUse,
        }
    }

    /// The action with index `i` (0 or 1); anything else is `None`.
    pub fn from_index(i: u8) -> Option<Action> {
        match i {
            0 => Some(Action::NotUse),
            1 => Some(Action::Use),
            _ => None,
        }
    }
}

impl From<Action> for u8 {
    fn from(a: Action) -> u8 {
        a as u8
    }
}

impl TryFrom<u8> for Action {
    type Error = String;
    fn try_from(v: u8) -> Result<Self, Self::Error> {
        Action::from_index(v).ok_or_else(|| format!("action must be 0 or 1, got {v}"))
    }
}

/// The costs `H` (health lost to an unprotected threat) and `C` (time to deploy the robot),
/// in reward units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct Costs {
    /// `H`: the cost of meeting a threat without the armored robot.
    pub health: f64,
    /// `C`: the cost of deploying the armored robot.
    pub time: f64,
}

impl Default for Costs {
    /// The simulation defaults `H = C = 10`.
    fn default() -> Self {
        Costs {
            health: 10.0,
            time: 10.0,
        }
    }
}

/// `R(a, D)` for an agent whose health weight is `health_weight` (`w_h`; `w_c = 1 - w_h`).
///
/// ```
/// use trustaware::reward::{reward, Action, Costs};
/// let c = Costs { health: 10.0, time: 10.0 };
/// assert_eq!(reward(Action::NotUse, true, 0.7, c), -7.0);
/// assert!((reward(Action::Use, true, 0.7, c) + 3.0).abs() < 1e-12);
/// assert_eq!(reward(Action::NotUse, false, 0.7, c), 0.0);
/// ```
pub fn reward(action: Action, threat: bool, health_weight: f64, costs: Costs) -> f64 {
    match action {
        Action::NotUse if threat => -health_weight * costs.health,
        Action::NotUse => 0.0,
        Action::Use => -(1.0 - health_weight) * costs.time,
    }
}

/// `[E[R(0)], E[R(1)]]` at threat probability `threat_probability`:
/// `E[R(0)] = -w_h H d`, `E[R(1)] = -(1 - w_h) C`.
pub fn expected_rewards(health_weight: f64, threat_probability: f64, costs: Costs) -> [f64; 2] {
    [
        -health_weight * costs.health * threat_probability,
        -(1.0 - health_weight) * costs.time,
    ]
}

/// How a recommendation's performance `P_i` is judged after a site.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "kebab-case")]
pub enum PerformanceRule {
    /// `P = 1` iff `R(a^r, D) >= R(1 - a^r, D)` with the observed outcome `D` (the paper's rule).
    #[default]
    Observed,
    /// `P = 1` iff `E[R(a^r)] >= E[R(1 - a^r)]` at the drone's reading.
    Expected,
}

impl PerformanceRule {
    /// The name configs use (serde's spelling).
    pub fn name(self) -> &'static str {
        match self {
            PerformanceRule::Observed => "observed",
            PerformanceRule::Expected => "expected",
        }
    }
}

/// `P_i`: was `recommendation` at least as good as the alternative for an agent with
/// `health_weight`? Ties count as success.
///
/// ```
/// use trustaware::reward::{performance, Action, Costs, PerformanceRule};
/// let c = Costs::default();
/// // Recommending the robot when there was no threat only succeeds for w_h = 1.
/// assert!(!performance(PerformanceRule::Observed, Action::Use, false, 0.9, 0.5, c));
/// assert!(performance(PerformanceRule::Observed, Action::Use, false, 0.5, 1.0, c));
/// // Not using it when there was no threat always succeeds.
/// assert!(performance(PerformanceRule::Observed, Action::NotUse, false, 0.9, 0.9, c));
/// ```
pub fn performance(
    rule: PerformanceRule,
    recommendation: Action,
    threat: bool,
    reading: f64,
    health_weight: f64,
    costs: Costs,
) -> bool {
    let (chosen, other) = match rule {
        PerformanceRule::Observed => (
            reward(recommendation, threat, health_weight, costs),
            reward(recommendation.other(), threat, health_weight, costs),
        ),
        PerformanceRule::Expected => {
            let e = expected_rewards(health_weight, reading, costs);
            (e[recommendation.index()], e[recommendation.other().index()])
        }
    };
    chosen >= other
}

/// `P(P = 1 | a)` when the threat is present with probability `threat_probability`:
/// the probability-weighted performance rule, used by the planner.
pub fn success_probability(
    rule: PerformanceRule,
    recommendation: Action,
    threat_probability: f64,
    health_weight: f64,
    costs: Costs,
) -> f64 {
    match rule {
        PerformanceRule::Observed => {
            let s = |threat| {
                if performance(rule, recommendation, threat, 0.0, health_weight, costs) {
                    1.0
                } else {
                    0.0
                }
            };
            threat_probability * s(true) + (1.0 - threat_probability) * s(false)
        }
        PerformanceRule::Expected => {
            if performance(
                rule,
                recommendation,
                false,
                threat_probability,
                health_weight,
                costs,
            ) {
                1.0
            } else {
                0.0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: Costs = Costs {
        health: 10.0,
        time: 10.0,
    };

    #[test]
    fn observed_rule_table() {
        // Hand-derived: with a threat, Use succeeds iff w H >= (1 - w) C, i.e. w >= 0.5 here.
        let r = PerformanceRule::Observed;
        assert!(performance(r, Action::Use, true, 0.0, 0.5, C)); // tie counts
        assert!(!performance(r, Action::Use, true, 0.0, 0.49, C));
        assert!(performance(r, Action::NotUse, true, 0.0, 0.5, C)); // tie counts
        assert!(!performance(r, Action::NotUse, true, 0.0, 0.51, C));
    }

    #[test]
    fn success_probability_mixes_outcomes() {
        let r = PerformanceRule::Observed;
        // w = 0.8: Use succeeds only with a threat; NotUse only without.
        assert!((success_probability(r, Action::Use, 0.3, 0.8, C) - 0.3).abs() < 1e-15);
        assert!((success_probability(r, Action::NotUse, 0.3, 0.8, C) - 0.7).abs() < 1e-15);
        // w = 0.2: NotUse always succeeds, Use never does.
        assert_eq!(success_probability(r, Action::NotUse, 0.3, 0.2, C), 1.0);
        assert_eq!(success_probability(r, Action::Use, 0.3, 0.2, C), 0.0);
    }

    #[test]
    fn expected_rule_compares_expectations() {
        let r = PerformanceRule::Expected;
        // w = 0.6, d = 0.5: E[R(0)] = -3, E[R(1)] = -4, so NotUse is the better one.
        assert_eq!(success_probability(r, Action::NotUse, 0.5, 0.6, C), 1.0);
        assert_eq!(success_probability(r, Action::Use, 0.5, 0.6, C), 0.0);
        assert!(performance(r, Action::Use, false, 0.9, 0.6, C));
    }

    #[test]
    fn action_serializes_as_number() {
        assert_eq!(u8::from(Action::Use), 1);
        assert_eq!(Action::try_from(0u8), Ok(Action::NotUse));
        assert!(Action::try_from(2u8).is_err());
    }
}
