//! The trust fit against a dense brute-force search of the likelihood, and recovery of known
//! parameters from long synthetic rating sequences.
#![allow(clippy::needless_range_loop)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Beta, Distribution};
use statrs::distribution::Continuous;
use trustaware::estimate::{FitBounds, FitOptions, RatingObservation, fit, ln_likelihood};
use trustaware::trust::TrustParams;

/// Ratings drawn from `theta` along a random success/failure sequence.
fn synthetic(theta: TrustParams, n: usize, p_success: f64, seed: u64) -> Vec<RatingObservation> {
    synthetic_raw(theta, n, p_success, seed)
        .into_iter()
        .map(|r| RatingObservation::new(r.rating, r.successes, r.failures))
        .collect()
}

/// As [`synthetic`], but the ratings as drawn, not clipped to `[0.01, 0.99]`.
fn synthetic_raw(
    theta: TrustParams,
    n: usize,
    p_success: f64,
    seed: u64,
) -> Vec<RatingObservation> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut s, mut f) = (0u32, 0u32);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let state = theta.state_after(s, f);
        let rating: f64 = Beta::new(state.alpha, state.beta).unwrap().sample(&mut rng);
        out.push(RatingObservation {
            rating,
            successes: f64::from(s),
            failures: f64::from(f),
        });
        if rng.random::<f64>() < p_success {
            s += 1;
        } else {
            f += 1;
        }
    }
    out
}

/// A log-spaced grid of `n` points over `[lo, hi]`.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

#[test]
fn fit_beats_every_point_of_a_dense_grid() {
    let bounds = FitBounds::default();
    let truths = [
        TrustParams::new(20.0, 8.0, 4.0, 6.0).unwrap(),
        TrustParams::new(90.0, 40.0, 15.0, 25.0).unwrap(),
        TrustParams::new(3.0, 12.0, 1.0, 2.0).unwrap(),
    ];
    for (k, truth) in truths.into_iter().enumerate() {
        let ratings = synthetic(truth, 12, 0.6, 100 + k as u64);
        let start = TrustParams::new(60.0, 35.0, 13.0, 18.0).unwrap();
        let report = fit(&ratings, start, &bounds, &FitOptions::default());
        assert!(report.converged, "case {k}: {report:?}");
        // The start is none of the truths, so the fit must have moved and improved on it; and
        // the likelihood it reports is the likelihood at the theta it returns.
        assert!(report.iterations > 0, "case {k}: {report:?}");
        assert!(
            report.ln_likelihood > ln_likelihood(&start, &ratings),
            "case {k}: no better than the start"
        );
        assert_eq!(report.ln_likelihood, ln_likelihood(&report.theta, &ratings));
        // Reference: the best of 24^4 = 331,776 log-spaced grid points over the box.
        let g_shape = log_grid(1e-3, 200.0, 24);
        let g_gain = log_grid(0.1, 200.0, 24);
        let mut best = f64::NEG_INFINITY;
        for &a in &g_shape {
            for &b in &g_shape {
                for &s in &g_gain {
                    for &f in &g_gain {
                        let ll = ln_likelihood(&TrustParams::new_unchecked(a, b, s, f), &ratings);
                        best = best.max(ll);
                    }
                }
            }
        }
        // Tolerance: the fit may not be worse than the grid's best by more than 1e-9.
        assert!(
            report.ln_likelihood >= best - 1e-9,
            "case {k}: fit {} < grid {best}",
            report.ln_likelihood
        );
        // And it is a local maximum: no coordinate move of 0.1% inside the box improves it.
        let x = report.theta;
        for i in 0..4 {
            for sign in [-1.0, 1.0] {
                let mut y = [x.alpha0, x.beta0, x.v_s, x.v_f];
                y[i] *= 1.0 + sign * 1e-3;
                let y = bounds.clamp(TrustParams::new_unchecked(y[0], y[1], y[2], y[3]));
                assert!(
                    ln_likelihood(&y, &ratings) <= report.ln_likelihood + 1e-9,
                    "case {k}: coordinate {i} improves"
                );
            }
        }
    }
}

/// Standard errors from the observed information: the inverse of the negative Hessian of the
/// log-likelihood at `theta`, by central differences (step 1e-4 relative).
fn standard_errors(theta: &TrustParams, ratings: &[RatingObservation]) -> [f64; 4] {
    let x = [theta.alpha0, theta.beta0, theta.v_s, theta.v_f];
    let ll =
        |y: [f64; 4]| ln_likelihood(&TrustParams::new_unchecked(y[0], y[1], y[2], y[3]), ratings);
    let h: Vec<f64> = x.iter().map(|v| 1e-4 * v.abs().max(1.0)).collect();
    let mut info = [[0.0f64; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let at = |di: f64, dj: f64| {
                let mut y = x;
                y[i] += di * h[i];
                y[j] += dj * h[j];
                ll(y)
            };
            info[i][j] = -(at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0))
                / (4.0 * h[i] * h[j]);
        }
    }
    // Gauss-Jordan inverse of the 4x4 information matrix.
    let mut a = info;
    let mut inv = [[0.0f64; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..4 {
        let p = (c..4)
            .max_by(|&r, &s| a[r][c].abs().total_cmp(&a[s][c].abs()))
            .unwrap();
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for k in 0..4 {
            a[c][k] /= d;
            inv[c][k] /= d;
        }
        for r in 0..4 {
            if r != c {
                let f = a[r][c];
                for k in 0..4 {
                    a[r][k] -= f * a[c][k];
                    inv[r][k] -= f * inv[c][k];
                }
            }
        }
    }
    [0, 1, 2, 3].map(|i| inv[i][i].sqrt())
}

#[test]
fn recovers_known_parameters_from_long_sequences() {
    // 400 ratings along one trajectory. Tolerance: each estimate within 4 standard errors of
    // the truth (SEs from the observed information at the estimate), and the SEs themselves
    // small enough (below 25% of the truth) that the check means something.
    let truths = [
        TrustParams::new(40.0, 20.0, 5.0, 8.0).unwrap(),
        TrustParams::new(100.0, 30.0, 20.0, 25.0).unwrap(),
        TrustParams::new(10.0, 60.0, 2.0, 1.0).unwrap(),
    ];
    for (k, truth) in truths.into_iter().enumerate() {
        let ratings = synthetic(truth, 400, 0.55, 7 + k as u64);
        let start = TrustParams::new(60.0, 35.0, 13.0, 18.0).unwrap();
        let r = fit(
            &ratings,
            start,
            &FitBounds::default(),
            &FitOptions::default(),
        );
        assert!(r.converged && r.gradient_norm <= 1e-6, "{r:?}");
        let se = standard_errors(&r.theta, &ratings);
        let t = r.theta;
        let est = [t.alpha0, t.beta0, t.v_s, t.v_f];
        let tru = [truth.alpha0, truth.beta0, truth.v_s, truth.v_f];
        for (i, name) in ["alpha0", "beta0", "ws", "wf"].iter().enumerate() {
            assert!(
                se[i] < 0.25 * tru[i],
                "case {k}: {name} SE {} too large to test",
                se[i]
            );
            assert!(
                (est[i] - tru[i]).abs() < 4.0 * se[i],
                "case {k}: {name} {} vs true {} (SE {})",
                est[i],
                tru[i],
                se[i]
            );
        }
    }
}

#[test]
fn warm_start_converges_in_few_iterations_and_uses_the_latest_rating() {
    let truth = TrustParams::new(30.0, 15.0, 6.0, 9.0).unwrap();
    let ratings = synthetic(truth, 41, 0.6, 11);
    let bounds = FitBounds::default();
    let options = FitOptions::default();
    let mut theta = TrustParams::new(60.0, 35.0, 13.0, 18.0).unwrap();
    let mut total_iterations = 0;
    let mut moved = 0;
    for k in 1..=ratings.len() {
        let r = fit(&ratings[..k], theta, &bounds, &options);
        assert!(r.converged, "after {k} ratings: {r:?}");
        total_iterations += r.iterations;
        // The latest rating counts: the reported likelihood exceeds that of the earlier ratings
        // by exactly the latest rating's log density, here from statrs' Beta (an independent
        // implementation; tolerance 1e-9 absolute on a log density).
        let last = ratings[k - 1];
        let state = r.theta.state_after_counts(last.successes, last.failures);
        let ln_pdf = statrs::distribution::Beta::new(state.alpha, state.beta)
            .unwrap()
            .ln_pdf(last.rating);
        let without_last = ln_likelihood(&r.theta, &ratings[..k - 1]);
        assert!(
            (r.ln_likelihood - without_last - ln_pdf).abs() < 1e-9,
            "after {k} ratings: {} - {without_last} != {ln_pdf}",
            r.ln_likelihood
        );
        if r.theta != theta {
            moved += 1;
        }
        theta = r.theta;
    }
    // And it moves the estimate: a fit that ignored the new rating would stay at its warm
    // start, the previous optimum.
    assert_eq!(
        moved,
        ratings.len(),
        "fits that did not move from the warm start"
    );
    assert!(
        total_iterations < 41 * 30,
        "warm starts should keep fits short, took {total_iterations}"
    );
}

/// The 45 published participants, in the order of `crate/data/trust-params-bhat2022.json`
/// (31 Bayesian decision makers, 9 disbelievers, 5 oscillators).
fn published() -> Vec<TrustParams> {
    use trustaware::sim::ParticipantGroup;
    [
        ParticipantGroup::BayesianDecisionMaker,
        ParticipantGroup::Disbeliever,
        ParticipantGroup::Oscillator,
    ]
    .into_iter()
    .flat_map(|g| g.members())
    .collect()
}

/// Ratings of `missions` missions of 40 sites (a rating before the first site and after each),
/// the counts starting from zero in each, as a participant's study gives them.
fn missions(theta: TrustParams, missions: u64, seed: u64, clip: bool) -> Vec<RatingObservation> {
    (0..missions)
        .flat_map(|m| {
            if clip {
                synthetic(theta, 41, 0.55, seed + m)
            } else {
                synthetic_raw(theta, 41, 0.55, seed + m)
            }
        })
        .collect()
}

/// Participant 37 (disbeliever 7, `beta0 = 0.0031`) and 41 (oscillator 2, `alpha0 = 0.44`) are
/// the two sets outside the earlier box (shapes in [1, 200]); see docs/model.md.
const BELOW_ONE: [(usize, usize); 2] = [(37, 1), (41, 0)];

#[test]
fn the_box_contains_every_published_participant_with_margin() {
    // Margin: every published value at least 3x its lower bound and at most 1/1.5 of its upper
    // bound, so no published participant is fitted against a bound.
    let (lo, hi) = {
        let b = FitBounds::default();
        (
            [b.alpha0[0], b.beta0[0], b.ws[0], b.wf[0]],
            [b.alpha0[1], b.beta0[1], b.ws[1], b.wf[1]],
        )
    };
    let all = published();
    assert_eq!(all.len(), 45);
    for (k, t) in all.iter().enumerate() {
        let x = [t.alpha0, t.beta0, t.v_s, t.v_f];
        for i in 0..4 {
            assert!(
                x[i] >= 3.0 * lo[i] && x[i] <= hi[i] / 1.5,
                "participant {k}, parameter {i}: {} against [{}, {}]",
                x[i],
                lo[i],
                hi[i]
            );
        }
    }
    // And the two below 1 are where docs/model.md says.
    for (k, i) in BELOW_ONE {
        let t = all[k];
        assert!(
            [t.alpha0, t.beta0, t.v_s, t.v_f][i] < 1.0,
            "participant {k}"
        );
    }
}

#[test]
fn recovers_the_published_participants() {
    // Each of the 45 published sets: ratings of 10 simulated 40-site missions (410 ratings,
    // success rate 0.55), fitted from the agent's default start. Tolerance: each estimate within
    // 4 standard errors of the truth (observed information at the estimate), the SEs below 25%
    // of the truth so that the check means something. With 180 comparisons a correct fit fails
    // one by chance with probability about 180 * 6.3e-5 = 1%; the seeds are fixed.
    // Two parameters are not identifiable from clipped ratings and are checked apart below.
    let bounds = FitBounds::default();
    let start = TrustParams::new(60.0, 35.0, 13.0, 18.0).unwrap();
    for (k, truth) in published().into_iter().enumerate() {
        let ratings = missions(truth, 10, 5000 + 100 * k as u64, true);
        let r = fit(&ratings, start, &bounds, &FitOptions::default());
        // Converged by either stopping rule (a fit can stop on the Newton decrement with the
        // gradient's norm just above 1e-6).
        assert!(r.converged, "participant {k}: {r:?}");
        let se = standard_errors(&r.theta, &ratings);
        // The library's standard errors (`estimate::standard_errors`: the exact trigamma
        // Hessian, a Cholesky inverse; what `trustaware fit` reports) against these (central
        // differences of the log-likelihood, Gauss-Jordan), every parameter inside the box
        // here. Tolerance: 1e-4 relative; the finite differences' truncation and rounding
        // error, steps 1e-4 relative, is far below it on these likelihoods.
        let exact = trustaware::estimate::standard_errors(&r.theta, &ratings, &bounds);
        for i in 0..4 {
            let e = exact[i].unwrap_or_else(|| panic!("participant {k}: parameter {i} has none"));
            assert!(
                (e - se[i]).abs() <= 1e-4 * se[i],
                "participant {k}, parameter {i}: {e} vs {}",
                se[i]
            );
        }
        let t = r.theta;
        let est = [t.alpha0, t.beta0, t.v_s, t.v_f];
        let tru = [truth.alpha0, truth.beta0, truth.v_s, truth.v_f];
        for (i, name) in ["alpha0", "beta0", "ws", "wf"].iter().enumerate() {
            if BELOW_ONE.contains(&(k, i)) {
                continue;
            }
            assert!(
                se[i] < 0.25 * tru[i],
                "participant {k}: {name} SE {} too large to test",
                se[i]
            );
            assert!(
                (est[i] - tru[i]).abs() < 4.0 * se[i],
                "participant {k}: {name} {} vs true {} (SE {})",
                est[i],
                tru[i],
                se[i]
            );
        }
    }
}

#[test]
fn shapes_below_one_are_lost_to_clipping_not_to_the_box() {
    // The two parameters below 1, on the data of `recovers_the_published_participants`.
    // Reference numbers (seeded, pinned here and quoted in docs/model.md): participant 37's
    // beta0 = 0.0031 is fitted as 0.99 (SE 0.16), participant 41's alpha0 = 0.44 as 1.50
    // (SE 0.20) from clipped ratings, and as 0.46 (SE 0.08) from the same draws unclipped.
    let all = published();
    let start = TrustParams::new(60.0, 35.0, 13.0, 18.0).unwrap();
    let old = FitBounds {
        alpha0: [1.0, 200.0],
        beta0: [1.0, 200.0],
        ..FitBounds::default()
    };
    let options = FitOptions::default();
    for (k, i) in BELOW_ONE {
        let truth = all[k];
        let tru = [truth.alpha0, truth.beta0][i];
        let seed = 5000 + 100 * k as u64;
        let raw = missions(truth, 10, seed, false);
        // Where the shape acts alone (no success yet for alpha0, no failure yet for beta0) the
        // draws lie past the clipping point (below 0.01, above 0.99) nearly always: a clipped
        // rating there says only "at the end of the scale".
        let alone: Vec<f64> = raw
            .iter()
            .filter(|r| [r.successes, r.failures][i] == 0.0)
            .map(|r| r.rating)
            .collect();
        let past = alone
            .iter()
            .filter(|&&x| if i == 0 { x < 0.01 } else { x > 0.99 })
            .count() as f64
            / alone.len() as f64;
        assert!(
            alone.len() >= 20,
            "participant {k}: {} ratings",
            alone.len()
        );
        assert!(
            past >= 0.9,
            "participant {k}: {past} past the clipping point"
        );
        // So the fit of clipped ratings misses the truth by more than 4 SE (the bias of
        // treating a clipped rating as exact), though inside the box and converged.
        let clipped = missions(truth, 10, seed, true);
        let r = fit(&clipped, start, &FitBounds::default(), &options);
        let se = standard_errors(&r.theta, &clipped)[i];
        let est = [r.theta.alpha0, r.theta.beta0][i];
        assert!(r.converged, "participant {k}: {r:?}");
        assert!(
            est - tru > 4.0 * se && est < 1.6,
            "participant {k}: clipped fit {est} (SE {se}) vs {tru}"
        );
        if i == 0 {
            // Unclipped, the same draws carry the information: the widened box recovers
            // alpha0 within 4 SE, and the earlier box rests on its bound 1, a worse fit.
            let r = fit(&raw, start, &FitBounds::default(), &options);
            let se = standard_errors(&r.theta, &raw)[0];
            assert!(r.converged, "{r:?}");
            assert!(
                (r.theta.alpha0 - tru).abs() < 4.0 * se,
                "participant {k}: unclipped fit {} (SE {se}) vs {tru}",
                r.theta.alpha0
            );
            let r_old = fit(&raw, start, &old, &options);
            assert_eq!(r_old.theta.alpha0, 1.0, "{r_old:?}");
            assert!(r_old.ln_likelihood < r.ln_likelihood, "{r_old:?} vs {r:?}");
        } else {
            // Participant 37's draws are mostly 1 exactly in f64 (1 - x below 1.1e-16), so not
            // even unclipped ratings could be fitted there: beta0 = 0.0031 is below what any
            // rating scale can show.
            let ones = alone.iter().filter(|&&x| x == 1.0).count() as f64 / alone.len() as f64;
            assert!(ones >= 0.5, "participant {k}: {ones} of the draws are 1.0");
        }
    }
}
