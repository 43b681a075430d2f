//! Finite-horizon value iteration over trust states (docs/model.md).
//!
//! At site `i` with `T = M - i` stages left, the state at future stage `t` is the number `j` of
//! successes among the `t` stages before it, so trust there is
//! `(alpha_i + j v^s) / (alpha_i + j v^s + beta_i + (t - j) v^f)`. The threat probability is the
//! drone reading at stage 0 and the prior `d` after. With `p0, p1` the human's own choice
//! probabilities under the estimated health weight `w^hat_h`:
//!
//! * recommend 0: `P(health loss) = (t + (1 - t) p0) d`, `P(time loss) = (1 - t) p1`;
//! * recommend 1: `P(health loss) = (1 - t) p0 d`, `P(time loss) = t + (1 - t) p1`;
//! * `r_a = -P(health loss) w^r_h H - P(time loss) (1 - w^r_h) C`;
//! * `Q_t(j, a) = r_a + gamma (pi_a V_{t+1}(j + 1) + (1 - pi_a) V_{t+1}(j))`, `V_T = 0`,
//!   `V_t = max_a Q_t`; recommend 1 iff `Q_0(0, 1) > Q_0(0, 0)`.

use crate::human::BehaviorModel;
use crate::reward::{Action, PerformanceRule, success_probability};
use crate::trust::TrustState;
use serde::{Deserialize, Serialize};

/// Everything one planning step needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanInput {
    /// `(alpha_i, beta_i)`, the agent's trust estimate at the current site.
    pub trust: TrustState,
    /// `v^s` of the agent's trust-parameter estimate.
    pub v_s: f64,
    /// `v^f` of the agent's trust-parameter estimate.
    pub v_f: f64,
    /// `T = M - i >= 1`: stages left, the current one included.
    pub horizon: usize,
    /// The threat probability at the current site: the drone's reading, or what the agent's
    /// [`crate::threat::ThreatBelief`] makes of it.
    pub reading: f64,
    /// `d`: the threat probability assumed at later sites.
    pub threat_prior: f64,
    /// `w^r_h`: the health weight the agent optimizes.
    pub robot_health_weight: f64,
    /// `w^hat_h`: the agent's estimate of the human's health weight.
    pub human_health_weight: f64,
    /// The human model the agent assumes (its `kappa` and the costs `H`, `C`).
    pub behavior: BehaviorModel,
    /// `gamma`.
    pub discount: f64,
    /// How success is judged.
    pub rule: PerformanceRule,
}

/// The result of one planning step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// 1 iff `Q_0(0, 1) > Q_0(0, 0)`.
    pub recommendation: Action,
    /// `[Q_0(0, 0), Q_0(0, 1)]`.
    pub q: [f64; 2],
}

/// Per-stage quantities that do not depend on the trust state `j`.
#[derive(Clone, Copy)]
struct StageTerms {
    d: f64,
    p: [f64; 2],
    pi: [f64; 2],
}

impl StageTerms {
    fn new(input: &PlanInput, d: f64) -> Self {
        let p = input
            .behavior
            .action_probabilities(input.human_health_weight, d);
        let pi = Action::ALL.map(|a| {
            success_probability(
                input.rule,
                a,
                d,
                input.human_health_weight,
                input.behavior.costs,
            )
        });
        StageTerms { d, p, pi }
    }

    /// `r_a` at trust `trust`.
    fn rewards(&self, trust: f64, input: &PlanInput) -> [f64; 2] {
        let (w, c) = (input.robot_health_weight, input.behavior.costs);
        let untrust = 1.0 - trust;
        let health0 = (trust + untrust * self.p[0]) * self.d;
        let time0 = untrust * self.p[1];
        let health1 = untrust * self.p[0] * self.d;
        let time1 = trust + untrust * self.p[1];
        let r = |health: f64, time: f64| -health * w * c.health - time * (1.0 - w) * c.time;
        [r(health0, time0), r(health1, time1)]
    }
}

/// A planner with reusable buffers (no allocation per step once warm).
#[derive(Clone, Debug, Default)]
pub struct Planner {
    values: Vec<f64>,
    next: Vec<f64>,
    /// `alpha_i + k v^s` for `k` in `0..=T`.
    alphas: Vec<f64>,
    /// `beta_i + (T - k) v^f` for `k` in `0..=T`: reversed, so that the `betas[t - j]` of a
    /// stage's cells `j = 0..=t` is the forward run `betas_reversed[T - t..=T]`.
    betas_reversed: Vec<f64>,
}

/// `start + k step` for `k` in `0..=horizon`, into `out`.
fn pseudo_counts(out: &mut Vec<f64>, start: f64, step: f64, horizon: usize) {
    out.clear();
    out.extend((0..=horizon).map(|k| start + k as f64 * step));
}

/// [`pseudo_counts`] in reverse order: `start + (horizon - k) step` for `k` in `0..=horizon`.
fn pseudo_counts_reversed(out: &mut Vec<f64>, start: f64, step: f64, horizon: usize) {
    out.clear();
    out.extend((0..=horizon).rev().map(|k| start + k as f64 * step));
}

impl Planner {
    /// An empty planner.
    pub fn new() -> Self {
        Self::default()
    }

    /// Solves the finite-horizon problem and returns the recommendation at stage 0.
    ///
    /// `horizon` must be at least 1 (the caller validates); a zero horizon is treated as 1.
    pub fn plan(&mut self, input: &PlanInput) -> Plan {
        let horizon = input.horizon.max(1);
        let later = StageTerms::new(input, input.threat_prior);
        let now = StageTerms::new(input, input.reading);
        self.values.clear();
        self.values.resize(horizon + 1, 0.0); // V_T(j) = 0 for j in 0..=T
        self.next.clear();
        self.next.resize(horizon + 1, 0.0);
        // Trust at stage `t`, state `j` is `alpha / (alpha + beta)` with `alpha = alphas[j]`
        // (`j` successes) and `beta = betas[t - j]`: each pseudo-count computed once per step
        // rather than once per cell (the same expression, so the same value).
        pseudo_counts(&mut self.alphas, input.trust.alpha, input.v_s, horizon);
        pseudo_counts_reversed(
            &mut self.betas_reversed,
            input.trust.beta,
            input.v_f,
            horizon,
        );
        let trust = |alpha: f64, beta: f64| alpha / (alpha + beta);
        // Stages T-1 down to 1: V_t(j) for j in 0..=t from V_{t+1}(j) and V_{t+1}(j + 1). Two
        // buffers rather than one updated in place, and every operand a forward run of a slice
        // (no index to check), so the cells of a stage are independent and the compiler
        // computes several at once (each cell's arithmetic is unchanged, so are its bits).
        let pi = later.pi;
        let stay = pi.map(|p| 1.0 - p);
        for t in (1..horizon).rev() {
            let cells = self.next[..=t]
                .iter_mut()
                .zip(&self.alphas[..=t])
                .zip(&self.betas_reversed[horizon - t..])
                .zip(self.values[..=t].iter().zip(&self.values[1..=t + 1]));
            for (((slot, &alpha), &beta), (&v_same, &v_up)) in cells {
                let r = later.rewards(trust(alpha, beta), input);
                let q0 = r[0] + input.discount * (pi[0] * v_up + stay[0] * v_same);
                let q1 = r[1] + input.discount * (pi[1] * v_up + stay[1] * v_same);
                *slot = q0.max(q1);
            }
            std::mem::swap(&mut self.values, &mut self.next);
        }
        let v = &self.values;
        let r = now.rewards(trust(self.alphas[0], self.betas_reversed[horizon]), input);
        let q =
            [0, 1].map(|a| r[a] + input.discount * (now.pi[a] * v[1] + (1.0 - now.pi[a]) * v[0]));
        let recommendation = if q[1] > q[0] {
            Action::Use
        } else {
            Action::NotUse
        };
        Plan { recommendation, q }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reward::Costs;

    fn input(horizon: usize) -> PlanInput {
        PlanInput {
            trust: TrustState {
                alpha: 10.0,
                beta: 5.0,
            },
            v_s: 20.0,
            v_f: 30.0,
            horizon,
            reading: 0.85,
            threat_prior: 0.7,
            robot_health_weight: 0.5,
            human_health_weight: 0.7,
            behavior: BehaviorModel {
                kappa: 0.2,
                costs: Costs::default(),
            },
            discount: 0.9,
            rule: PerformanceRule::Observed,
        }
    }

    #[test]
    fn one_stage_is_the_immediate_reward() {
        // Hand-solved: T = 1, t = 2/3, w^hat = 0.7, d = 0.85, kappa = 0.2, H = C = 10.
        // E0 = -5.95, E1 = -3, p1 = 1 / (1 + e^{0.2 (E0 - E1)}) = 1 / (1 + e^{-0.59}).
        let p1 = 1.0 / (1.0 + (-0.59f64).exp());
        let p0 = 1.0 - p1;
        let t = 10.0 / 15.0;
        let q0 = -((t + (1.0 - t) * p0) * 0.85) * 5.0 - ((1.0 - t) * p1) * 5.0;
        let q1 = -((1.0 - t) * p0 * 0.85) * 5.0 - (t + (1.0 - t) * p1) * 5.0;
        let plan = Planner::new().plan(&input(1));
        assert!((plan.q[0] - q0).abs() < 1e-12, "{} vs {q0}", plan.q[0]);
        assert!((plan.q[1] - q1).abs() < 1e-12, "{} vs {q1}", plan.q[1]);
    }

    #[test]
    fn ties_recommend_not_using() {
        // kappa = 0, w^r = 0.5 and d = 1 give r_0 = r_1 at trust 0.5 ... any exact tie goes to 0.
        let mut i = input(1);
        i.trust = TrustState {
            alpha: 1.0,
            beta: 1.0,
        };
        i.behavior.kappa = 0.0;
        i.reading = 1.0;
        i.robot_health_weight = 0.5;
        let plan = Planner::new().plan(&i);
        assert_eq!(plan.q[0], plan.q[1]);
        assert_eq!(plan.recommendation, Action::NotUse);
    }

    /// The module's recursion transcribed cell by cell from its documentation, one `V` per
    /// stage as a fresh vector, every pseudo-count and trust computed in its cell: the
    /// reference for the planner's buffers, reversed runs and vectorized cells.
    fn direct(input: &PlanInput) -> Plan {
        let big_t = input.horizon.max(1);
        let stage = |d: f64| StageTerms::new(input, d);
        let trust_at = |t: usize, j: usize| {
            let alpha = input.trust.alpha + j as f64 * input.v_s;
            let beta = input.trust.beta + (t - j) as f64 * input.v_f;
            alpha / (alpha + beta)
        };
        let q_at = |terms: &StageTerms, trust: f64, next: &[f64], j: usize| {
            let r = terms.rewards(trust, input);
            [0, 1].map(|a| {
                r[a] + input.discount * (terms.pi[a] * next[j + 1] + (1.0 - terms.pi[a]) * next[j])
            })
        };
        let later = stage(input.threat_prior);
        let mut next = vec![0.0; big_t + 1];
        for t in (1..big_t).rev() {
            next = (0..=t)
                .map(|j| {
                    let [q0, q1] = q_at(&later, trust_at(t, j), &next, j);
                    q0.max(q1)
                })
                .collect();
        }
        let q = q_at(&stage(input.reading), trust_at(0, 0), &next, 0);
        let recommendation = if q[1] > q[0] {
            Action::Use
        } else {
            Action::NotUse
        };
        Plan { recommendation, q }
    }

    #[test]
    fn matches_a_direct_transcription_bit_for_bit() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(13);
        let mut planner = Planner::new();
        for case in 0..400 {
            let mut i = input(1 + case % 45);
            i.trust = TrustState {
                alpha: rng.random_range(0.001..150.0),
                beta: rng.random_range(0.001..150.0),
            };
            i.v_s = rng.random_range(0.1..100.0);
            i.v_f = rng.random_range(0.1..100.0);
            i.reading = rng.random_range(0.0..1.0);
            i.threat_prior = rng.random_range(0.0..1.0);
            i.robot_health_weight = rng.random_range(0.0..1.0);
            i.human_health_weight = rng.random_range(0.0..1.0);
            let (got, want) = (planner.plan(&i), direct(&i));
            assert_eq!(got.recommendation, want.recommendation, "case {case}");
            assert_eq!(
                got.q.map(f64::to_bits),
                want.q.map(f64::to_bits),
                "case {case}"
            );
        }
    }

    #[test]
    fn buffer_reuse_gives_same_answer() {
        let mut p = Planner::new();
        let long = p.plan(&input(40));
        let short = p.plan(&input(3));
        assert_eq!(Planner::new().plan(&input(3)), short);
        assert_eq!(Planner::new().plan(&input(40)), long);
    }
}
