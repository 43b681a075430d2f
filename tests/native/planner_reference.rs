//! The planner against brute-force expectimax over every outcome sequence (horizons 1 to 6),
//! written independently of `planner.rs`: trust is recomputed from each history, the softmax
//! and rewards straight from the model as docs/model.md states it. Tolerance 1e-9 (absolute,
//! on Q-values of order 10-100).

#![allow(clippy::needless_range_loop)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use trustaware::human::BehaviorModel;
use trustaware::planner::{PlanInput, Planner};
use trustaware::reward::{Action, Costs, PerformanceRule};
use trustaware::trust::TrustState;

struct Problem {
    alpha: f64,
    beta: f64,
    ws: f64,
    wf: f64,
    horizon: usize,
    reading: f64,
    prior: f64,
    w_r: f64,
    w_hat: f64,
    kappa: f64,
    gamma: f64,
    h: f64,
    c: f64,
    rule: PerformanceRule,
}

impl Problem {
    fn p1(&self, d: f64) -> f64 {
        let e0 = -self.w_hat * self.h * d;
        let e1 = -(1.0 - self.w_hat) * self.c;
        (self.kappa * e1).exp() / ((self.kappa * e0).exp() + (self.kappa * e1).exp())
    }

    /// P(success | a) from the rule, enumerating D.
    fn pi(&self, a: usize, d: f64) -> f64 {
        let r = |act: usize, threat: bool| -> f64 {
            if act == 1 {
                -(1.0 - self.w_hat) * self.c
            } else if threat {
                -self.w_hat * self.h
            } else {
                0.0
            }
        };
        match self.rule {
            PerformanceRule::Observed => {
                let ok = |threat| (r(a, threat) >= r(1 - a, threat)) as u8 as f64;
                d * ok(true) + (1.0 - d) * ok(false)
            }
            PerformanceRule::ObservedStrict => {
                let ok = |threat| (r(a, threat) > r(1 - a, threat)) as u8 as f64;
                d * ok(true) + (1.0 - d) * ok(false)
            }
            PerformanceRule::Expected => {
                let e = |act: usize| {
                    if act == 1 {
                        r(1, false)
                    } else {
                        -self.w_hat * self.h * d
                    }
                };
                (e(a) >= e(1 - a)) as u8 as f64
            }
        }
    }

    /// Expected value of the best policy from a history of outcomes (true = success).
    fn value(&self, history: &mut Vec<bool>) -> f64 {
        if history.len() == self.horizon {
            return 0.0;
        }
        let q = self.q(history);
        q[0].max(q[1])
    }

    fn q(&self, history: &mut Vec<bool>) -> [f64; 2] {
        let t = history.len();
        let successes = history.iter().filter(|s| **s).count() as f64;
        let failures = t as f64 - successes;
        let a = self.alpha + successes * self.ws;
        let b = self.beta + failures * self.wf;
        let trust = a / (a + b);
        let d = if t == 0 { self.reading } else { self.prior };
        let p1 = self.p1(d);
        let p0 = 1.0 - p1;
        let mut out = [0.0; 2];
        for (act, slot) in out.iter_mut().enumerate() {
            let (health, time) = if act == 0 {
                ((trust + (1.0 - trust) * p0) * d, (1.0 - trust) * p1)
            } else {
                ((1.0 - trust) * p0 * d, trust + (1.0 - trust) * p1)
            };
            let reward = -health * self.w_r * self.h - time * (1.0 - self.w_r) * self.c;
            let pi = self.pi(act, d);
            history.push(true);
            let v_success = self.value(history);
            history.pop();
            history.push(false);
            let v_failure = self.value(history);
            history.pop();
            *slot = reward + self.gamma * (pi * v_success + (1.0 - pi) * v_failure);
        }
        out
    }

    fn input(&self) -> PlanInput {
        PlanInput {
            trust: TrustState {
                alpha: self.alpha,
                beta: self.beta,
            },
            v_s: self.ws,
            v_f: self.wf,
            horizon: self.horizon,
            reading: self.reading,
            threat_prior: self.prior,
            robot_health_weight: self.w_r,
            human_health_weight: self.w_hat,
            behavior: BehaviorModel {
                kappa: self.kappa,
                costs: Costs {
                    health: self.h,
                    time: self.c,
                },
            },
            discount: self.gamma,
            rule: self.rule,
        }
    }
}

#[test]
fn planner_matches_brute_force_expectimax() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut planner = Planner::new();
    let mut checked = 0;
    for case in 0..600 {
        let p = Problem {
            alpha: rng.random_range(0.5..150.0),
            beta: rng.random_range(0.5..150.0),
            ws: rng.random_range(0.1..40.0),
            wf: rng.random_range(0.1..40.0),
            horizon: 1 + case % 6,
            reading: rng.random(),
            prior: rng.random(),
            // Include the exact weights where the performance rule ties.
            w_r: if case % 7 == 0 { 0.5 } else { rng.random() },
            w_hat: if case % 5 == 0 { 0.5 } else { rng.random() },
            kappa: [0.0, 0.2, 1.0, 5.0][case % 4],
            gamma: [0.9, 1.0, 0.5][case % 3],
            h: rng.random_range(0.0..20.0),
            c: rng.random_range(0.0..20.0),
            // Not case % 3, which would tie each rule to one discount.
            rule: PerformanceRule::ALL[(case / 4) % 3],
        };
        let plan = planner.plan(&p.input());
        let q = p.q(&mut Vec::new());
        for a in 0..2 {
            assert!(
                (plan.q[a] - q[a]).abs() < 1e-9,
                "case {case}: Q{a} {} vs brute force {}",
                plan.q[a],
                q[a]
            );
        }
        let expected = if q[1] > q[0] {
            Action::Use
        } else {
            Action::NotUse
        };
        if (q[1] - q[0]).abs() > 1e-9 {
            assert_eq!(plan.recommendation, expected, "case {case}");
            checked += 1;
        }
    }
    assert!(checked > 500, "most cases must have a clear best action");
}

#[test]
fn recommendations_follow_the_weights_at_the_extremes() {
    // At the last site (no future trust to earn) a robot that only cares about health
    // recommends the robot at a high reading, and one that only cares about time does not.
    // (With sites left, the time-only robot may recommend the robot to build trust: correct.)
    let base = Problem {
        alpha: 10.0,
        beta: 5.0,
        ws: 20.0,
        wf: 30.0,
        horizon: 1,
        reading: 0.9,
        prior: 0.7,
        w_r: 1.0,
        w_hat: 0.7,
        kappa: 0.2,
        gamma: 0.9,
        h: 10.0,
        c: 10.0,
        rule: PerformanceRule::Observed,
    };
    let mut planner = Planner::new();
    assert_eq!(planner.plan(&base.input()).recommendation, Action::Use);
    let careless = Problem { w_r: 0.0, ..base };
    assert_eq!(
        planner.plan(&careless.input()).recommendation,
        Action::NotUse
    );
}
