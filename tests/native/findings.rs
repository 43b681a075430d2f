//! The paper's three simulation findings (docs/reproduction.md), asserted on seeded sweeps.
//!
//! Reference: Bhat, Lyons, Shi, Yang, "Value Alignment and Trust in Human-Robot Interaction"
//! (simulation study). The paper reports these as shapes of figures, not as numbers, so each
//! test asserts the shape with a margin, and the margin is chosen against the Monte Carlo
//! error of the sweep it runs:
//!
//! - one mission's end-of-mission trust has an SD of about 0.10-0.15 within a cell (see the
//!   `end_trust_sd` column of `trustaware simulate`), so a cell mean over `n = 30` humans has a
//!   standard error of at most 0.15 / sqrt(30) ~ 0.03, and a mean over a block of 4 such cells
//!   about 0.015 (cells with different human weights use independent humans);
//! - every margin below is at least 4 such standard errors; the observed gaps (quoted beside each
//!   assertion, seed 2022) are several times larger than the margins;
//! - strategies and robot weights share their humans and threats (common random numbers,
//!   `sim::sweep`), so differences between them are much less noisy than the cell means.
//!
//! Size: about 1,700 40-site missions in all, run across cores with rayon; a few seconds in a
//! debug build. Missions are 40 sites long as in the paper: the regions only separate once
//! trust has had enough sites to move.

use rayon::prelude::*;
use trustaware::sim::sweep::{CellSummary, SweepSpec};
use trustaware::strategy::{AgentConfig, Strategy};

const SEED: u64 = 2022;
const SITES: usize = 40;
const SIMS: usize = 30;

/// A sweep with the paper's defaults (kappa 0.2, gamma 0.9, H = C = 10, humans drawn from all 45
/// fitted participants, a pre-mission rating).
fn spec(strategies: &[Strategy], d: &[f64], w_r: &[f64], w_h: &[f64]) -> SweepSpec {
    SweepSpec {
        strategies: strategies.to_vec(),
        threat_levels: d.to_vec(),
        robot_health_weights: w_r.to_vec(),
        human_health_weights: w_h.to_vec(),
        sims: SIMS,
        num_sites: SITES,
        seed: SEED,
        agent: AgentConfig::new(Strategy::NonAdaptive, SITES, 0.5, 0.5),
        group: Default::default(),
        mission: Default::default(),
        initial_rating: true,
        modelling: Default::default(),
        participants: None,
    }
}

/// Every cell of `spec`, in [`SweepSpec::cells`] order, cells in parallel.
fn run(spec: &SweepSpec) -> Vec<CellSummary> {
    spec.validate().expect("valid sweep");
    spec.cells()
        .par_iter()
        .map(|c| spec.run_cell(c).expect("cell runs"))
        .collect()
}

/// End-of-mission trust of the cell with these coordinates.
fn end_trust(rows: &[CellSummary], strategy: Strategy, d: f64, w_r: f64, w_h: f64) -> f64 {
    rows.iter()
        .find(|r| {
            r.strategy == strategy
                && r.threat_level == d
                && r.robot_health_weight == w_r
                && r.human_health_weight == w_h
        })
        .unwrap_or_else(|| panic!("no cell {strategy:?} d={d} w_r={w_r} w_h={w_h}"))
        .end_trust_mean
}

/// Mean end-of-mission trust over a block of weight pairs (a region of the heatmap).
fn region(rows: &[CellSummary], d: f64, w_r: &[f64], w_h: &[f64]) -> f64 {
    let mut sum = 0.0;
    for &r in w_r {
        for &h in w_h {
            sum += end_trust(rows, Strategy::NonAdaptive, d, r, h);
        }
    }
    sum / (w_r.len() * w_h.len()) as f64
}

/// Finding 1: four regions over (w^r_h, w^h_h); aligned pairs keep trust, a risk-averse human
/// with a risk-taking robot loses it, and that contrast is much larger at d = 0.7 than at 0.3.
#[test]
fn finding_1_four_regions_and_the_contrast_grows_with_risk() {
    // Risk-taking and risk-averse halves of the weight axis, away from the 0.5 boundary and
    // from the "extremely risk-averse" corner (w = 1), which finding 2 treats on its own.
    let taking = [0.2, 0.35];
    let averse = [0.65, 0.8];
    let weights = [0.2, 0.35, 0.65, 0.8];
    let rows = run(&spec(
        &[Strategy::NonAdaptive],
        &[0.3, 0.7],
        &weights,
        &weights,
    ));
    let mut contrast = Vec::new();
    for d in [0.3, 0.7] {
        let aligned_taking = region(&rows, d, &taking, &taking);
        let aligned_averse = region(&rows, d, &averse, &averse);
        let human_averse_robot_taking = region(&rows, d, &taking, &averse);
        let human_taking_robot_averse = region(&rows, d, &averse, &taking);
        let aligned = (aligned_taking + aligned_averse) / 2.0;
        // Seed 2022, d = 0.3: aligned ~0.92 vs 0.61 / 0.62; d = 0.7: ~0.93 vs 0.32 / 0.29.
        assert!(
            aligned_taking > 0.8 && aligned_averse > 0.8,
            "d={d}: aligned regions should keep trust: {aligned_taking:.3}, {aligned_averse:.3}"
        );
        for (name, misaligned) in [
            (
                "risk-averse human, risk-taking robot",
                human_averse_robot_taking,
            ),
            (
                "risk-taking human, risk-averse robot",
                human_taking_robot_averse,
            ),
        ] {
            assert!(
                aligned - misaligned > 0.15,
                "d={d}: {name} should end well below aligned: {misaligned:.3} vs {aligned:.3}"
            );
        }
        contrast.push(aligned - human_averse_robot_taking);
    }
    // The contrast (seed 2022): ~0.32 at d = 0.3, ~0.62 at d = 0.7. Margin 0.15 (> 6 standard errors of a
    // difference of block means).
    assert!(
        contrast[1] > contrast[0] + 0.15,
        "contrast should be clearly larger at d = 0.7: {:.3} (d=0.3) vs {:.3} (d=0.7)",
        contrast[0],
        contrast[1]
    );
    // And at d = 0.7 the risk-averse human with the risk-taking robot ends with very low trust.
    let low = region(&rows, 0.7, &taking, &averse);
    assert!(
        low < 0.45,
        "very low trust expected at d = 0.7, got {low:.3}"
    );
}

/// Finding 2: trust against d for fixed weight pairs; misaligned pairs lose trust as d grows,
/// aligned pairs do not; both extremely risk-averse end low when threats are rare (the human
/// judges by the observed outcome, the robot by the expected one).
#[test]
fn finding_2_misaligned_pairs_lose_trust_as_risk_grows() {
    let ds = [0.1, 0.5, 0.9];
    // (w^r_h, w^h_h): each pair its own single-cell sweep, so the pairs are exactly these.
    let pairs = [
        ("aligned, risk-taking", 0.2, 0.2, true),
        ("aligned, risk-averse", 0.8, 0.8, true),
        ("risk-averse human, risk-taking robot", 0.2, 0.8, false),
        ("risk-taking human, risk-averse robot", 0.8, 0.2, false),
    ];
    for (name, w_r, w_h, aligned) in pairs {
        let rows = run(&spec(&[Strategy::NonAdaptive], &ds, &[w_r], &[w_h]));
        let t: Vec<f64> = ds
            .iter()
            .map(|&d| end_trust(&rows, Strategy::NonAdaptive, d, w_r, w_h))
            .collect();
        if aligned {
            // Seed 2022, d = 0.1 / 0.5 / 0.9: ~0.92 / 0.91 / 0.91 and ~0.88 / 0.91 / 0.91.
            for (d, v) in ds.iter().zip(&t) {
                assert!(
                    *v > 0.8,
                    "{name}: trust at d={d} should stay high, got {v:.3}"
                );
            }
            assert!(
                (t[2] - t[0]).abs() < 0.1,
                "{name}: trust should not depend much on d: {t:.3?}"
            );
        } else {
            // Seed 2022, d = 0.1 / 0.5 / 0.9: ~0.79 / 0.44 / 0.17 and ~0.77 / 0.41 / 0.17.
            assert!(
                t[0] > t[1] + 0.12 && t[1] > t[2] + 0.12,
                "{name}: trust should fall as d grows: {t:.3?}"
            );
            assert!(
                t[2] < 0.4,
                "{name}: trust should be low at d = 0.9: {t:.3?}"
            );
        }
    }
    // Both extremely risk-averse (w^r_h = 1, w^h_h = 0.9): the robot always recommends the RARV;
    // when no threat shows up the human counts that a failure, so with rare threats trust ends
    // low, well below the aligned moderate pair (0.8, 0.8). Seed 2022: ~0.16 vs ~0.88 at d = 0.1.
    let rows = run(&spec(
        &[Strategy::NonAdaptive],
        &[0.1],
        &[1.0, 0.8],
        &[0.9, 0.8],
    ));
    let extreme = end_trust(&rows, Strategy::NonAdaptive, 0.1, 1.0, 0.9);
    let moderate = end_trust(&rows, Strategy::NonAdaptive, 0.1, 0.8, 0.8);
    assert!(
        extreme < 0.4 && moderate - extreme > 0.3,
        "both extremely risk-averse should end low at d = 0.1: {extreme:.3} vs {moderate:.3}"
    );
}

/// Finding 3: adaptive against non-adaptive learner, w^r_h = 0.5: no material difference for
/// human weights below 0.5; above 0.5 the adaptive learner keeps trust high and the non-adaptive
/// one loses it, more so at d = 0.7.
#[test]
fn finding_3_the_adaptive_learner_keeps_trust_of_risk_averse_humans() {
    let below = [0.1, 0.3];
    let above = [0.7, 0.9];
    let w_h = [0.1, 0.3, 0.7, 0.9];
    let both = [Strategy::NonAdaptive, Strategy::Adaptive];
    let rows = run(&spec(&both, &[0.3, 0.7], &[0.5], &w_h));
    let gap = |d: f64, h: f64| {
        end_trust(&rows, Strategy::Adaptive, d, 0.5, h)
            - end_trust(&rows, Strategy::NonAdaptive, d, 0.5, h)
    };
    for d in [0.3, 0.7] {
        for h in below {
            // Same humans and threats; the two agents only part once the IRL estimate moves the
            // adaptive one's weight across a decision boundary. Seed 2022: gap exactly 0 here.
            let g = gap(d, h);
            assert!(
                g.abs() < 0.05,
                "d={d}, w_h={h}: no material difference expected, gap {g:.3}"
            );
        }
    }
    for h in above {
        // Seed 2022, d = 0.7: adaptive ~0.85 vs non-adaptive ~0.40 / 0.41.
        let g = gap(0.7, h);
        let adaptive = end_trust(&rows, Strategy::Adaptive, 0.7, 0.5, h);
        assert!(
            g > 0.25 && adaptive > 0.7,
            "d=0.7, w_h={h}: adaptive should keep trust high: {adaptive:.3}, gap {g:.3}"
        );
    }
    // More so at high d: the mean gap above 0.5 is larger at d = 0.7 (~0.44) than at 0.3 (~0.11).
    let mean_gap = |d: f64| above.iter().map(|&h| gap(d, h)).sum::<f64>() / above.len() as f64;
    assert!(
        mean_gap(0.7) > mean_gap(0.3) + 0.1,
        "the adaptive learner's advantage should grow with d: {:.3} (d=0.3) vs {:.3} (d=0.7)",
        mean_gap(0.3),
        mean_gap(0.7)
    );
}
