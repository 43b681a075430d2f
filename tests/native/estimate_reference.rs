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
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut s, mut f) = (0u32, 0u32);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let state = theta.state_after(s, f);
        let rating: f64 = Beta::new(state.alpha, state.beta).unwrap().sample(&mut rng);
        out.push(RatingObservation::new(rating, s, f));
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
        let g_shape = log_grid(1.0, 200.0, 24);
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
        let state = r.theta.state_after(last.successes, last.failures);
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
