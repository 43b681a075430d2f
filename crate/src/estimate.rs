//! Maximum-likelihood fit of the trust parameters to the ratings
//! (docs/model.md).
//!
//! Maximizes `sum_k ln BetaPdf(f_k; alpha_0 + s_k v^s, beta_0 + n_k v^f)` over a box. The Beta
//! log-likelihood is concave in its shape parameters (an exponential family in natural
//! parameters), and the shapes are affine in `theta`, so the objective is concave in `theta`:
//! any point satisfying the box's KKT conditions is a global maximum. The solver is a projected
//! Newton method (Bertsekas 1982) with a backtracking line search along the projection arc,
//! warm-started from the previous fit. The gradient (digamma) and the Hessian (trigamma) are
//! exact, from `crate::special`; convergence is judged on the projected gradient.

// Dense 4x4 linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::special::{Batch, digamma_trigamma_given_ln, ln, ln_gamma};
use crate::trust::TrustParams;
use serde::{Deserialize, Serialize};

/// Ratings are clipped to `[RATING_MIN, RATING_MAX]` before fitting.
pub const RATING_MIN: f64 = 0.01;
/// See [`RATING_MIN`].
pub const RATING_MAX: f64 = 0.99;

/// One trust rating and the success/failure counts before it.
///
/// The agent's counts are whole; a fit of a person who carries trust between missions
/// ([`crate::trust::TrustParams::carried`]) adds a fraction of the last mission's counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RatingObservation {
    /// `f_k`, clipped to `[0.01, 0.99]`.
    pub rating: f64,
    /// `s_k`: successes counted before the rating (non-negative).
    pub successes: f64,
    /// `n_k`: failures counted before the rating (non-negative).
    pub failures: f64,
}

impl RatingObservation {
    /// A rating in `[0, 1]` (clipped for the fit) after `successes` and `failures`.
    pub fn new(rating: f64, successes: impl Into<f64>, failures: impl Into<f64>) -> Self {
        RatingObservation {
            rating: rating.clamp(RATING_MIN, RATING_MAX),
            successes: successes.into(),
            failures: failures.into(),
        }
    }
}

/// The box the fit searches: `[lower, upper]` for each parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct FitBounds {
    /// Bounds on `alpha_0`.
    pub alpha0: [f64; 2],
    /// Bounds on `beta_0`.
    pub beta0: [f64; 2],
    /// Bounds on `v^s`.
    pub ws: [f64; 2],
    /// Bounds on `v^f`.
    pub wf: [f64; 2],
}

impl Default for FitBounds {
    /// `alpha_0, beta_0` in `[0.001, 200]`, `v^s, v^f` in `[0.1, 200]`: every one of the 45
    /// published participants lies inside with a margin (each value at least 3 times its lower
    /// bound and at most 1/1.5 of its upper bound; the smallest shape is `beta_0 = 0.0031`, the
    /// largest `alpha_0 = 124`), so none is fitted against a bound (docs/model.md).
    fn default() -> Self {
        FitBounds {
            alpha0: [1e-3, 200.0],
            beta0: [1e-3, 200.0],
            ws: [0.1, 200.0],
            wf: [0.1, 200.0],
        }
    }
}

/// A bound pair that is not `0 < lower <= upper < inf`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("fit bounds for `{field}` must satisfy 0 < lower <= upper < inf, got [{lower}, {upper}]")]
pub struct BoundsError {
    /// `alpha0`, `beta0`, `ws` or `wf`.
    pub field: &'static str,
    /// The lower bound given.
    pub lower: f64,
    /// The upper bound given.
    pub upper: f64,
}

impl FitBounds {
    fn as_arrays(&self) -> ([f64; 4], [f64; 4]) {
        (
            [self.alpha0[0], self.beta0[0], self.ws[0], self.wf[0]],
            [self.alpha0[1], self.beta0[1], self.ws[1], self.wf[1]],
        )
    }

    /// Checks every pair.
    pub fn validate(&self) -> Result<(), BoundsError> {
        for (field, [lower, upper]) in [
            ("alpha0", self.alpha0),
            ("beta0", self.beta0),
            ("ws", self.ws),
            ("wf", self.wf),
        ] {
            if !(lower > 0.0 && lower <= upper && upper.is_finite()) {
                return Err(BoundsError {
                    field,
                    lower,
                    upper,
                });
            }
        }
        Ok(())
    }

    /// `theta` clamped into the box.
    pub fn clamp(&self, theta: TrustParams) -> TrustParams {
        let (lo, hi) = self.as_arrays();
        from_array(clamp4(to_array(&theta), &lo, &hi))
    }
}

/// Stopping rules.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct FitOptions {
    /// Most Newton iterations per fit.
    pub max_iterations: u32,
    /// Converged when the projected gradient's Euclidean norm is at most this, or when half the
    /// squared Newton decrement is below `1e-12` (the objective cannot improve by more).
    pub gradient_tolerance: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_iterations: 100,
            gradient_tolerance: 1e-6,
        }
    }
}

/// The outcome of one fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct FitReport {
    /// `theta^hat`.
    pub theta: TrustParams,
    /// The log-likelihood at `theta^hat`.
    pub ln_likelihood: f64,
    /// Newton iterations taken.
    pub iterations: u32,
    /// Euclidean norm of the projected gradient at `theta^hat` (0 in every direction a bound
    /// blocks).
    pub gradient_norm: f64,
    /// Whether a stopping rule was met (rather than the iteration limit).
    pub converged: bool,
}

fn to_array(t: &TrustParams) -> [f64; 4] {
    [t.alpha0, t.beta0, t.v_s, t.v_f]
}

fn from_array(x: [f64; 4]) -> TrustParams {
    TrustParams::new_unchecked(x[0], x[1], x[2], x[3])
}

fn clamp4(x: [f64; 4], lo: &[f64; 4], hi: &[f64; 4]) -> [f64; 4] {
    [0, 1, 2, 3].map(|i| x[i].clamp(lo[i], hi[i]))
}

/// `sum_k ln BetaPdf(f_k; alpha_0 + s_k v^s, beta_0 + n_k v^f)`.
///
/// ```
/// use trustaware::estimate::{ln_likelihood, RatingObservation};
/// use trustaware::trust::TrustParams;
/// // Beta(2, 2) has density 6 x (1 - x): at 0.5 that is 1.5.
/// let theta = TrustParams::new(2.0, 2.0, 1.0, 1.0).unwrap();
/// let ll = ln_likelihood(&theta, &[RatingObservation::new(0.5, 0, 0)]);
/// assert!((ll - 1.5f64.ln()).abs() < 1e-12);
/// ```
pub fn ln_likelihood(theta: &TrustParams, ratings: &[RatingObservation]) -> f64 {
    Fitter::new(ratings).ln_likelihood(&to_array(theta))
}

/// A rating with what the fit needs of it that does not depend on `theta`: its counts as
/// `f64`, the logarithms of the rating and its complement (computed once per rating instead of
/// at every evaluation: the same values, so the same sums bit for bit), and where its counts
/// sit in its fitter's [`Counts`].
#[derive(Clone, Copy, Debug)]
struct Prepared {
    s: f64,
    n: f64,
    ln_f: f64,
    ln_1f: f64,
    /// Index of `Count::Successes(s)` in [`Counts`].
    s_slot: usize,
    /// Index of `Count::Failures(n)` in [`Counts`].
    n_slot: usize,
}

/// The shapes of one rating at `x`: `a = alpha_0 + s v^s`, `b = beta_0 + n v^f`.
fn shapes(x: &[f64; 4], s: f64, n: f64) -> (f64, f64) {
    (shape_a(x, s), shape_b(x, n))
}

/// `a = alpha_0 + s v^s`.
fn shape_a(x: &[f64; 4], s: f64) -> f64 {
    x[0] + s * x[2]
}

/// `b = beta_0 + n v^f`.
fn shape_b(x: &[f64; 4], n: f64) -> f64 {
    x[1] + n * x[3]
}

/// A special function at a rating's three shapes `a`, `b` and `a + b`.
#[derive(Clone, Copy, Debug)]
struct AtShapes<T> {
    a: T,
    b: T,
    ab: T,
}

impl Prepared {
    /// `ln BetaPdf(f; a, b)` given `ln Gamma` at the shapes.
    fn ln_pdf(&self, x: &[f64; 4], ln_gammas: AtShapes<f64>) -> f64 {
        let (a, b) = shapes(x, self.s, self.n);
        let ln_beta = ln_gammas.a + ln_gammas.b - ln_gammas.ab;
        (a - 1.0) * self.ln_f + (b - 1.0) * self.ln_1f - ln_beta
    }

    /// `ln BetaPdf(f; a, b)`, every special function computed here.
    fn ln_pdf_alone(&self, x: &[f64; 4]) -> f64 {
        let (a, b) = shapes(x, self.s, self.n);
        let ln_gammas = AtShapes {
            a: ln_gamma(a),
            b: ln_gamma(b),
            ab: ln_gamma(a + b),
        };
        self.ln_pdf(x, ln_gammas)
    }

    /// Adds this rating's gradient and Hessian of `F = -ll` to `g` and `h`, given
    /// `[digamma, trigamma]` at the shapes.
    ///
    /// The shapes are `a = (1, 0, s, 0) . x` and `b = (0, 1, 0, n) . x`, so the Hessian is
    /// `haa ja ja^T + hbb jb jb^T + hab (ja jb^T + jb ja^T)`; only its nonzero entries are
    /// added, each as the product the dense sum would give (the dense sum's other terms are
    /// exact zeros, because the trigamma terms are finite for positive shapes).
    fn add_derivatives(&self, psi: AtShapes<[f64; 2]>, g: &mut [f64; 4], h: &mut [[f64; 4]; 4]) {
        let (s, n) = (self.s, self.n);
        let [psi_a, t_a] = psi.a;
        let [psi_b, t_b] = psi.b;
        let [psi_ab, t_ab] = psi.ab;
        // dF/da, dF/db (negated d ll)
        let ga = -(self.ln_f - psi_a + psi_ab);
        let gb = -(self.ln_1f - psi_b + psi_ab);
        // The gradient as a dense sum: an infinite `gb` (a rating of exactly 1) makes NaNs
        // through its zero Jacobian entries, as it always has.
        let ja = [1.0, 0.0, s, 0.0];
        let jb = [0.0, 1.0, 0.0, n];
        for i in 0..4 {
            g[i] += ga * ja[i] + gb * jb[i];
        }
        let haa = t_a - t_ab;
        let hbb = t_b - t_ab;
        let hab = -t_ab;
        let upper = [
            (0, 0, haa),
            (0, 1, hab),
            (0, 2, haa * s),
            (0, 3, hab * n),
            (1, 1, hbb),
            (1, 2, hab * s),
            (1, 3, hbb * n),
            (2, 2, haa * s * s),
            (2, 3, hab * (s * n)),
            (3, 3, hbb * n * n),
        ];
        for (i, j, v) in upper {
            h[i][j] += v;
            if i != j {
                h[j][i] += v;
            }
        }
    }

    /// [`Prepared::add_derivatives`], every special function computed here.
    fn add_derivatives_alone(&self, x: &[f64; 4], g: &mut [f64; 4], h: &mut [[f64; 4]; 4]) {
        let (a, b) = shapes(x, self.s, self.n);
        let psi = AtShapes {
            a: digamma_trigamma_given_ln(a, None),
            b: digamma_trigamma_given_ln(b, None),
            ab: digamma_trigamma_given_ln(a + b, None),
        };
        self.add_derivatives(psi, g, h);
    }
}

/// A success count `s` (whose shape is `a`) or a failure count `n` (shape `b`), as `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Count {
    Successes(f64),
    Failures(f64),
}

impl Count {
    /// Its shape at `x`.
    fn shape(self, x: &[f64; 4]) -> f64 {
        match self {
            Count::Successes(s) => shape_a(x, s),
            Count::Failures(n) => shape_b(x, n),
        }
    }
}

/// The distinct success and failure counts of a fitter's ratings, in the order first seen.
///
/// The counts only grow by one per rating, so a mission's 40 ratings have some 40 distinct
/// counts between them, not 80: a special function of `a` (or `b`) is computed once per
/// distinct count and evaluation, and every rating with that count reads it. A function at the
/// same argument gives the same value, so the sums are unchanged bit for bit; only the
/// function at `a + b`, different for every rating, is computed per rating.
#[derive(Clone, Debug, Default)]
struct Counts(Vec<Count>);

impl Counts {
    /// The index of `count`, added at the end if new. A count mostly repeats one of the last
    /// two, so the search runs from the end.
    fn slot(&mut self, count: Count) -> usize {
        self.0.iter().rposition(|&c| c == count).unwrap_or_else(|| {
            self.0.push(count);
            self.0.len() - 1
        })
    }
}

/// Solves `(H + lambda I) d = -g` on the free coordinates by Cholesky, increasing `lambda` until
/// the matrix is positive definite. Fixed coordinates get `d = 0`.
fn newton_direction(g: &[f64; 4], h: &[[f64; 4]; 4], free: &[bool; 4]) -> [f64; 4] {
    // The free coordinates, in order (a fixed array: this runs at every Newton iteration).
    let mut idx = [0; 4];
    let mut m = 0;
    for i in (0..4).filter(|&i| free[i]) {
        idx[m] = i;
        m += 1;
    }
    let idx = &idx[..m];
    let mut d = [0.0; 4];
    if m == 0 {
        return d;
    }
    let scale = idx
        .iter()
        .map(|&i| h[i][i].abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    let mut lambda = 1e-12 * scale;
    for _ in 0..60 {
        // Cholesky of the reduced matrix.
        let mut l = [[0.0; 4]; 4];
        let mut ok = true;
        'outer: for r in 0..m {
            for c in 0..=r {
                let mut sum = h[idx[r]][idx[c]] + if r == c { lambda } else { 0.0 };
                for k in 0..c {
                    sum -= l[r][k] * l[c][k];
                }
                if r == c {
                    if !(sum > 0.0 && sum.is_finite()) {
                        ok = false;
                        break 'outer;
                    }
                    l[r][r] = sum.sqrt();
                } else {
                    l[r][c] = sum / l[c][c];
                }
            }
        }
        if ok {
            // Forward then back substitution for L L^T y = -g_F.
            let mut y = [0.0; 4];
            for r in 0..m {
                let mut sum = -g[idx[r]];
                for k in 0..r {
                    sum -= l[r][k] * y[k];
                }
                y[r] = sum / l[r][r];
            }
            for r in (0..m).rev() {
                let mut sum = y[r];
                for k in r + 1..m {
                    sum -= l[k][r] * y[k];
                }
                y[r] = sum / l[r][r];
            }
            for (r, &i) in idx.iter().enumerate() {
                d[i] = y[r];
            }
            return d;
        }
        lambda = (lambda * 10.0).max(1e-10 * scale);
    }
    // Fall back to steepest descent.
    for &i in idx {
        d[i] = -g[i];
    }
    d
}

/// Fits `theta` to `ratings` by maximum likelihood within `bounds`, starting from `start`.
///
/// With no ratings the (clamped) start is returned unchanged, converged, in zero iterations.
pub fn fit(
    ratings: &[RatingObservation],
    start: TrustParams,
    bounds: &FitBounds,
    options: &FitOptions,
) -> FitReport {
    Fitter::new(ratings).fit(start, bounds, options)
}

/// The trust fit of a rating sequence that grows one rating at a time, as the agent's does
/// (it refits after every rating, starting from the previous optimum).
///
/// [`Fitter::fit`] gives exactly what [`fit`] gives for the same ratings and start. It is
/// faster for reasons that change no number (docs/model.md): each rating's logarithms are
/// computed once, when it is pushed; the special functions of `a` and `b` are computed once per
/// distinct count, not per rating, each in one pass over all the shapes that the compiler
/// computes several at a time ([`Batch`]), and digamma reuses the logarithms `lgamma` computed
/// at the same point; and the likelihood, gradient and Hessian at the previous optimum are kept, so a
/// pushed rating adds its own terms to them (the sums run over the ratings in order either way)
/// instead of the next fit summing every rating again at its start.
#[derive(Clone, Debug, Default)]
pub struct Fitter {
    ratings: Vec<Prepared>,
    counts: Counts,
    /// Every shape at one point: the counts', then each rating's `a + b`.
    shapes: Vec<f64>,
    /// `ln Gamma` at each of `shapes`, for the likelihood.
    ln_gammas: Vec<f64>,
    /// `[digamma, trigamma]` at each of `shapes`, for the derivatives.
    psis: Vec<[f64; 2]>,
    batch: Batch,
    last: Option<Point>,
}

/// The sums over a fitter's ratings at one point `x`: `ln L`, and the gradient and Hessian of
/// `-ln L`.
#[derive(Clone, Copy, Debug)]
struct Point {
    x: [f64; 4],
    ln_likelihood: f64,
    g: [f64; 4],
    h: [[f64; 4]; 4],
}

impl Fitter {
    /// A fitter of `ratings`, in order.
    pub fn new(ratings: &[RatingObservation]) -> Self {
        let mut fitter = Fitter::default();
        for r in ratings {
            fitter.push(r);
        }
        fitter
    }

    /// How many ratings it fits.
    pub fn len(&self) -> usize {
        self.ratings.len()
    }

    /// Whether it has no ratings.
    pub fn is_empty(&self) -> bool {
        self.ratings.is_empty()
    }

    /// Adds a rating after the others.
    pub fn push(&mut self, rating: &RatingObservation) {
        let (s, n) = (rating.successes, rating.failures);
        let r = Prepared {
            s,
            n,
            ln_f: ln(rating.rating),
            ln_1f: ln(1.0 - rating.rating),
            s_slot: self.counts.slot(Count::Successes(s)),
            n_slot: self.counts.slot(Count::Failures(n)),
        };
        if let Some(p) = &mut self.last {
            p.ln_likelihood += r.ln_pdf_alone(&p.x);
            r.add_derivatives_alone(&p.x, &mut p.g, &mut p.h);
        }
        self.ratings.push(r);
    }

    /// Every shape at `x` into `self.shapes`: each distinct count's (by slot), then each
    /// rating's `a + b`, so that a special function runs over all of them in one pass
    /// ([`Batch`]).
    fn shapes_at(&mut self, x: &[f64; 4]) {
        self.shapes.clear();
        self.shapes.extend(self.counts.0.iter().map(|c| c.shape(x)));
        self.shapes.extend(self.ratings.iter().map(|r| {
            let (a, b) = shapes(x, r.s, r.n);
            a + b
        }));
    }

    /// `sum_k ln BetaPdf(...)` over the ratings, in order.
    fn ln_likelihood(&mut self, x: &[f64; 4]) -> f64 {
        self.shapes_at(x);
        self.batch.ln_gamma(&self.shapes, &mut self.ln_gammas);
        let (at_counts, at_sums) = self.ln_gammas.split_at(self.counts.0.len());
        self.ratings
            .iter()
            .zip(at_sums)
            .map(|(r, &ab)| {
                let ln_gammas = AtShapes {
                    a: at_counts[r.s_slot],
                    b: at_counts[r.n_slot],
                    ab,
                };
                r.ln_pdf(x, ln_gammas)
            })
            .sum()
    }

    /// Gradient and Hessian of the negative log-likelihood `F = -ll` in
    /// `(alpha0, beta0, ws, wf)`.
    fn derivatives(&mut self, x: &[f64; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
        self.shapes_at(x);
        self.batch.digamma_trigamma(&self.shapes, &mut self.psis);
        let (at_counts, at_sums) = self.psis.split_at(self.counts.0.len());
        let mut g = [0.0; 4];
        let mut h = [[0.0; 4]; 4];
        for (r, &ab) in self.ratings.iter().zip(at_sums) {
            let psi = AtShapes {
                a: at_counts[r.s_slot],
                b: at_counts[r.n_slot],
                ab,
            };
            r.add_derivatives(psi, &mut g, &mut h);
        }
        (g, h)
    }

    /// Fits `theta` to the ratings by maximum likelihood within `bounds`, starting from
    /// `start`: see [`fit`].
    pub fn fit(
        &mut self,
        start: TrustParams,
        bounds: &FitBounds,
        options: &FitOptions,
    ) -> FitReport {
        let (lo, hi) = bounds.as_arrays();
        let mut x = clamp4(to_array(&start), &lo, &hi);
        let cached = self.last.filter(|p| p.x == x);
        let mut f = cached.map_or_else(|| -self.ln_likelihood(&x), |p| -p.ln_likelihood);
        let mut at_x = cached.map(|p| (p.g, p.h));
        let mut iterations = 0;
        let mut converged = self.ratings.is_empty();
        let mut gradient_norm = 0.0;
        let (mut g, mut h) = ([0.0; 4], [[0.0; 4]; 4]);
        if !converged {
            loop {
                (g, h) = at_x.take().unwrap_or_else(|| self.derivatives(&x));
                gradient_norm = projected_norm(&x, &g, &lo, &hi);
                if gradient_norm <= options.gradient_tolerance {
                    converged = true;
                    break;
                }
                if iterations >= options.max_iterations {
                    break;
                }
                // Coordinates within a hair of a bound with an outward gradient are held fixed
                // (Bertsekas' epsilon-active set), so the reduced Hessian stays meaningful.
                let eps = [0, 1, 2, 3].map(|i| (1e-10 * (hi[i] - lo[i])).max(1e-12));
                let free: [bool; 4] = [0, 1, 2, 3].map(|i| {
                    !((x[i] <= lo[i] + eps[i] && g[i] > 0.0)
                        || (x[i] >= hi[i] - eps[i] && g[i] < 0.0))
                });
                let d = newton_direction(&g, &h, &free);
                let decrement: f64 = -(0..4).map(|i| g[i] * d[i]).sum::<f64>();
                iterations += 1;
                if decrement >= 0.0 && decrement / 2.0 <= 1e-12 {
                    converged = true;
                    break;
                }
                // Backtracking along the projection arc with an Armijo condition.
                let mut step = 1.0;
                let mut accepted = false;
                for _ in 0..50 {
                    let trial = clamp4([0, 1, 2, 3].map(|i| x[i] + step * d[i]), &lo, &hi);
                    let ft = -self.ln_likelihood(&trial);
                    let predicted: f64 = (0..4).map(|i| g[i] * (trial[i] - x[i])).sum();
                    if ft.is_finite() && ft <= f + 1e-4 * predicted.min(0.0) && ft <= f {
                        let moved = (0..4).any(|i| trial[i] != x[i]);
                        x = trial;
                        f = ft;
                        accepted = moved;
                        break;
                    }
                    step *= 0.5;
                }
                if !accepted {
                    // No representable improvement along the Newton arc: at machine precision.
                    // `x` has not moved, so `g` is still its gradient.
                    converged =
                        gradient_norm <= options.gradient_tolerance.max(1e-6 * f.abs().max(1.0));
                    break;
                }
            }
        }
        // Every exit leaves `g` and `h` computed at the final `x` (or zero, with no ratings).
        self.last = Some(Point {
            x,
            ln_likelihood: -f,
            g,
            h,
        });
        FitReport {
            theta: from_array(x),
            ln_likelihood: -f,
            iterations,
            gradient_norm,
            converged,
        }
    }
}

/// The Euclidean norm of the gradient `g` at `x` over the coordinates not blocked by a bound
/// (at a bound, with the gradient pushing outward).
fn projected_norm(x: &[f64; 4], g: &[f64; 4], lo: &[f64; 4], hi: &[f64; 4]) -> f64 {
    (0..4)
        .filter(|&i| !((x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0)))
        .map(|i| g[i] * g[i])
        .sum::<f64>()
        .sqrt()
}

/// Standard errors of a fit: the square roots of the diagonal of the inverse observed
/// information, the exact Hessian of `-ln L` (trigamma, as the fit uses) at `theta`.
///
/// A parameter on a bound of `bounds` gets `None`: the estimate is the box's edge, not an
/// interior maximum, so no normal approximation holds there. The others' errors come from the
/// information over the free parameters alone, i.e. with those on a bound held fixed. If that
/// matrix is not positive definite (too few ratings, or all of one kind, to tell the
/// parameters apart) every free parameter gets `None` too.
pub fn standard_errors(
    theta: &TrustParams,
    ratings: &[RatingObservation],
    bounds: &FitBounds,
) -> [Option<f64>; 4] {
    let (lo, hi) = bounds.as_arrays();
    let x = to_array(theta);
    let free = [0, 1, 2, 3].map(|i| x[i] > lo[i] && x[i] < hi[i]);
    let (_, h) = Fitter::new(ratings).derivatives(&x);
    let idx: Vec<usize> = (0..4).filter(|&i| free[i]).collect();
    let reduced: Vec<Vec<f64>> = idx
        .iter()
        .map(|&i| idx.iter().map(|&j| h[i][j]).collect())
        .collect();
    let mut out = [None; 4];
    if let Some(inverse) = invert_positive_definite(&reduced) {
        for (r, &i) in idx.iter().enumerate() {
            out[i] = Some(inverse[r][r].sqrt());
        }
    }
    out
}

/// The inverse of a symmetric positive definite matrix by Cholesky (`A = L L^T`, then
/// `A^-1 = L^-T L^-1`), or `None` if it is not positive definite.
fn invert_positive_definite(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let m = a.len();
    let mut l = vec![vec![0.0; m]; m];
    for r in 0..m {
        for c in 0..=r {
            let sum = a[r][c] - (0..c).map(|k| l[r][k] * l[c][k]).sum::<f64>();
            if r == c {
                if !(sum > 0.0 && sum.is_finite()) {
                    return None;
                }
                l[r][r] = sum.sqrt();
            } else {
                l[r][c] = sum / l[c][c];
            }
        }
    }
    // Columns of L^-1 by forward substitution, then A^-1 = (L^-1)^T L^-1.
    let mut li = vec![vec![0.0; m]; m];
    for c in 0..m {
        for r in c..m {
            let rhs = if r == c { 1.0 } else { 0.0 };
            let sum = rhs - (c..r).map(|k| l[r][k] * li[k][c]).sum::<f64>();
            li[r][c] = sum / l[r][r];
        }
    }
    Some(
        (0..m)
            .map(|i| {
                (0..m)
                    .map(|j| (0..m).map(|k| li[k][i] * li[k][j]).sum())
                    .collect()
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::special::trigamma;

    fn numeric_gradient(x: &[f64; 4], ratings: &[RatingObservation]) -> [f64; 4] {
        [0, 1, 2, 3].map(|i| {
            let h = 1e-6 * x[i].max(1.0);
            let (mut xp, mut xm) = (*x, *x);
            xp[i] += h;
            xm[i] -= h;
            let f = |y: &[f64; 4]| -ln_likelihood(&from_array(*y), ratings);
            (f(&xp) - f(&xm)) / (2.0 * h)
        })
    }

    fn sample_ratings() -> Vec<RatingObservation> {
        vec![
            RatingObservation::new(0.62, 0, 0),
            RatingObservation::new(0.70, 1, 0),
            RatingObservation::new(0.55, 1, 1),
            RatingObservation::new(0.66, 2, 1),
            RatingObservation::new(0.74, 3, 1),
        ]
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let r = sample_ratings();
        let x = [12.0, 7.0, 3.0, 9.0];
        let (g, _) = Fitter::new(&r).derivatives(&x);
        let n = numeric_gradient(&x, &r);
        for i in 0..4 {
            assert!(
                (g[i] - n[i]).abs() < 1e-6 * g[i].abs().max(1.0),
                "{i}: {} vs {}",
                g[i],
                n[i]
            );
        }
    }

    /// The Hessian as the dense sum it was written as before only its nonzero entries were
    /// added: `sum_k haa ja ja^T + hbb jb jb^T + hab (ja jb^T + jb ja^T)`.
    fn dense_hessian(x: &[f64; 4], ratings: &[RatingObservation]) -> [[f64; 4]; 4] {
        let mut h = [[0.0; 4]; 4];
        for r in ratings {
            let (s, n) = (r.successes, r.failures);
            let a = x[0] + s * x[2];
            let b = x[1] + n * x[3];
            let t_ab = trigamma(a + b);
            let (haa, hbb, hab) = (trigamma(a) - t_ab, trigamma(b) - t_ab, -t_ab);
            let ja = [1.0, 0.0, s, 0.0];
            let jb = [0.0, 1.0, 0.0, n];
            for i in 0..4 {
                for j in 0..4 {
                    h[i][j] += haa * ja[i] * ja[j]
                        + hbb * jb[i] * jb[j]
                        + hab * (ja[i] * jb[j] + jb[i] * ja[j]);
                }
            }
        }
        h
    }

    #[test]
    fn hessian_is_the_dense_sum_bit_for_bit() {
        // Counts of zero too (the first ratings), where the dense sum's zeros carry signs.
        let r = sample_ratings();
        for x in [
            [12.0, 7.0, 3.0, 9.0],
            [1e-3, 200.0, 0.1, 57.5],
            [60.0, 37.0, 13.0, 18.0],
        ] {
            let (_, h) = Fitter::new(&r).derivatives(&x);
            assert_eq!(h, dense_hessian(&x, &r), "at {x:?}");
        }
    }

    #[test]
    fn values_shared_by_counts_are_each_ratings_own_bit_for_bit() {
        // Reference: every rating's special functions computed for it alone, summed in order.
        // Counts that repeat, come back and skip (a fit of arbitrary ratings), not only a
        // mission's counts that grow by one.
        let mut r = sample_ratings();
        r.extend(
            [
                (0.4, 0, 3),
                (0.8, 7, 1),
                (0.3, 3, 1),
                (0.5, 0, 0),
                (0.9, 7, 2),
            ]
            .map(|(f, s, n)| RatingObservation::new(f, s, n)),
        );
        let mut fitter = Fitter::new(&r);
        for x in [
            [12.0, 7.0, 3.0, 9.0],
            [1e-3, 200.0, 0.1, 57.5],
            [60.0, 37.0, 13.0, 18.0],
        ] {
            let alone: f64 = fitter.ratings.iter().map(|p| p.ln_pdf_alone(&x)).sum();
            assert_eq!(fitter.ln_likelihood(&x), alone, "at {x:?}");
            let (mut g, mut h) = ([0.0; 4], [[0.0; 4]; 4]);
            for p in &fitter.ratings {
                p.add_derivatives_alone(&x, &mut g, &mut h);
            }
            // Right after the likelihood at `x`, with the logarithms it kept ...
            assert_eq!(fitter.derivatives(&x), (g, h), "at {x:?}");
            // ... and without them.
            assert_eq!(Fitter::new(&r).derivatives(&x), (g, h), "at {x:?}");
        }
        // Ten ratings, but only the distinct counts have a slot each.
        let counts = |kind: fn(f64) -> Count| {
            let of_kind = fitter
                .counts
                .0
                .iter()
                .filter(|&&c| std::mem::discriminant(&c) == std::mem::discriminant(&kind(0.0)));
            of_kind.copied().collect::<Vec<_>>()
        };
        assert_eq!(
            counts(Count::Successes),
            [0.0, 1.0, 2.0, 3.0, 7.0].map(Count::Successes)
        );
        assert_eq!(
            counts(Count::Failures),
            [0.0, 1.0, 3.0, 2.0].map(Count::Failures)
        );
    }

    #[test]
    fn a_growing_fitter_gives_the_fits_of_its_prefixes_bit_for_bit() {
        // As the agent uses it: a rating, a fit from the previous optimum, again. Each fit must
        // equal a fresh `fit` of the same prefix from the same start, in every field.
        let r = sample_ratings();
        let (bounds, options) = (FitBounds::default(), FitOptions::default());
        let mut fitter = Fitter::default();
        let mut theta = TrustParams::new(60.0, 37.0, 13.0, 18.0).unwrap();
        let mut cached_starts = 0;
        for k in 1..=r.len() {
            let reused = fitter.last.is_some_and(|p| p.x == to_array(&theta));
            cached_starts += usize::from(reused);
            fitter.push(&r[k - 1]);
            let report = fitter.fit(theta, &bounds, &options);
            assert_eq!(
                report,
                fit(&r[..k], theta, &bounds, &options),
                "{k} ratings"
            );
            theta = report.theta;
        }
        // Every fit after the first started where the previous one ended: the cache was used.
        assert_eq!(cached_starts, r.len() - 1);
        // Another start is not the cached point: it is summed afresh, with the same result.
        let other = TrustParams::new(5.0, 5.0, 5.0, 5.0).unwrap();
        assert_eq!(
            fitter.fit(other, &bounds, &options),
            fit(&r, other, &bounds, &options)
        );
    }

    #[test]
    fn clipping_applies() {
        assert_eq!(RatingObservation::new(1.0, 0, 0).rating, 0.99);
        assert_eq!(RatingObservation::new(0.0, 0, 0).rating, 0.01);
    }

    #[test]
    fn bounds_are_validated() {
        let mut b = FitBounds::default();
        assert!(b.validate().is_ok());
        b.ws = [0.0, 1.0];
        assert_eq!(b.validate().unwrap_err().field, "ws");
        b.ws = [2.0, 1.0];
        assert!(b.validate().is_err());
    }

    #[test]
    fn empty_fit_returns_start() {
        let s = TrustParams::new(5.0, 5.0, 5.0, 5.0).unwrap();
        let r = fit(&[], s, &FitBounds::default(), &FitOptions::default());
        assert!(r.converged);
        assert_eq!(r.iterations, 0);
        assert_eq!(r.theta, s);
    }

    #[test]
    fn inverse_of_a_hand_solved_matrix() {
        // [[4, 2], [2, 3]]^-1 = [[3, -2], [-2, 4]] / 8.
        let inv = invert_positive_definite(&[vec![4.0, 2.0], vec![2.0, 3.0]]).unwrap();
        let want = [[0.375, -0.25], [-0.25, 0.5]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((inv[i][j] - want[i][j]).abs() < 1e-15, "{inv:?}");
            }
        }
        assert!(invert_positive_definite(&[vec![1.0, 2.0], vec![2.0, 1.0]]).is_none());
    }

    #[test]
    fn a_parameter_on_a_bound_has_no_standard_error() {
        let r = sample_ratings();
        let bounds = FitBounds::default();
        let theta = TrustParams::new_unchecked(200.0, 7.0, 3.0, 9.0);
        let se = standard_errors(&theta, &r, &bounds);
        assert_eq!(se[0], None);
        // Five ratings, never more than three successes: the other three are still told apart
        // or not, but never silently given the bound's error.
        let inside = standard_errors(
            &TrustParams::new_unchecked(12.0, 7.0, 3.0, 9.0),
            &r,
            &bounds,
        );
        assert!(inside.iter().all(|s| s.is_none_or(|v| v > 0.0)));
        // No ratings: no information at all.
        assert_eq!(standard_errors(&theta, &[], &bounds), [None; 4]);
    }
}
