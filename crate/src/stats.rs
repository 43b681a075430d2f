//! Within-subjects statistics for the user study (docs/analysis.md): mean and SD, the
//! one-way repeated-measures ANOVA with Mauchly's test of sphericity, the Greenhouse-Geisser,
//! Huynh-Feldt and lower-bound corrections, partial and generalized eta squared, and paired
//! t-tests with the Bonferroni correction (p, confidence interval) and Cohen's `d_z`.
//!
//! Data are a matrix with one row per subject and one column per condition (`n x k`), complete
//! (listwise deletion is the caller's). The distribution tails (F, t, chi-square) come from
//! [`statrs`]; everything else is computed here from the formulas in `docs/analysis.md`.
//! Native, and in the browser's separate analysis module (the `analysis` feature); never in
//! the study's wasm module, so `statrs` does not count against its size budget.
//!
//! Degenerate data (no variance where a ratio needs some) give `NaN` statistics rather than an
//! error, and serialize as `null`.
//!
//! ```
//! use trustaware::stats::rm_anova;
//! // Hand-solved (docs/analysis.md): condition means 2, 3, 7; SS = 42, SS_error = 4, F(2, 4) = 21.
//! let data = [vec![1.0, 2.0, 6.0], vec![2.0, 4.0, 6.0], vec![3.0, 3.0, 9.0]];
//! let a = rm_anova(&data).unwrap();
//! assert!((a.f - 21.0).abs() < 1e-12);
//! // For F(2, d2) the tail is (1 + 2F/d2)^(-d2/2) = 11.5^-2.
//! assert!((a.p - 11.5f64.powi(-2)).abs() < 1e-12);
//! ```

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, FisherSnedecor, StudentsT};

/// The confidence level of the pairwise intervals (before the Bonferroni adjustment).
pub const CONFIDENCE: f64 = 0.95;

/// Why a statistic could not be computed from the data given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// Fewer subjects than the test needs.
    #[error("needs at least {min} subjects, got {n}")]
    TooFewSubjects {
        /// Subjects given.
        n: usize,
        /// Subjects needed.
        min: usize,
    },
    /// Fewer than two conditions.
    #[error("needs at least 2 conditions, got {k}")]
    TooFewConditions {
        /// Conditions given.
        k: usize,
    },
    /// A row with a different number of conditions than the first.
    #[error("row {row} has {len} values, expected {expected}")]
    RaggedRow {
        /// 0-based row (subject).
        row: usize,
        /// Its length.
        len: usize,
        /// The first row's length.
        expected: usize,
    },
    /// A value that is NaN or infinite.
    #[error("value at row {row}, column {column} is not finite")]
    NotFinite {
        /// 0-based row (subject).
        row: usize,
        /// 0-based column (condition).
        column: usize,
    },
}

/// The significance level at which Mauchly's test counts as failed.
pub const SPHERICITY_ALPHA: f64 = 0.05;

/// Sample mean and standard deviation (`n - 1` denominator; `NaN` SD for one value).
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let ss: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// The standard error of a mean and its two-sided [`CONFIDENCE`] interval, `mean -+ t se` with
/// `t` the `1 - (1 - CONFIDENCE) / 2` quantile of Student's t with `n - 1` df: `(se, low,
/// high)`, all `NaN` for fewer than two values.
pub fn mean_interval(values: &[f64]) -> (f64, f64, f64) {
    let (mean, sd) = mean_sd(values);
    let n = values.len() as f64;
    let se = sd / n.sqrt();
    let half = t_quantile(1.0 - (1.0 - CONFIDENCE) / 2.0, n - 1.0) * se;
    (se, mean - half, mean + half)
}

/// Upper tail `P(F > f)` of the F distribution; `NaN` if `f` or a df is not usable.
pub fn f_sf(f: f64, df1: f64, df2: f64) -> f64 {
    match FisherSnedecor::new(df1, df2) {
        Ok(d) if !f.is_nan() => d.sf(f),
        _ => f64::NAN,
    }
}

/// Two-sided `P(|T| > |t|)` of Student's t with `df` degrees of freedom.
pub fn t_two_sided_p(t: f64, df: f64) -> f64 {
    match StudentsT::new(0.0, 1.0, df) {
        // sf(|t|) is the incomplete beta directly, accurate for small p.
        Ok(d) if !t.is_nan() => (2.0 * d.sf(t.abs())).min(1.0),
        _ => f64::NAN,
    }
}

/// Upper tail `P(X > x)` of the chi-square distribution with `df` degrees of freedom.
pub fn chi_square_sf(x: f64, df: f64) -> f64 {
    match ChiSquared::new(df) {
        Ok(d) if !x.is_nan() => d.sf(x),
        _ => f64::NAN,
    }
}

/// `min(1, p * m)`; an undefined `p` stays undefined (`f64::min` would turn NaN into 1).
///
/// ```
/// use trustaware::stats::bonferroni;
/// assert_eq!(bonferroni(0.02, 3), 0.06);
/// assert_eq!(bonferroni(0.5, 3), 1.0);
/// assert!(bonferroni(f64::NAN, 3).is_nan());
/// ```
pub fn bonferroni(p: f64, m: usize) -> f64 {
    let corrected = p * m as f64;
    if corrected.is_nan() {
        corrected
    } else {
        corrected.min(1.0)
    }
}

fn check(data: &[Vec<f64>], min_n: usize) -> Result<(usize, usize), StatsError> {
    let n = data.len();
    if n < min_n {
        return Err(StatsError::TooFewSubjects { n, min: min_n });
    }
    let k = data[0].len();
    if k < 2 {
        return Err(StatsError::TooFewConditions { k });
    }
    for (row, r) in data.iter().enumerate() {
        if r.len() != k {
            return Err(StatsError::RaggedRow {
                row,
                len: r.len(),
                expected: k,
            });
        }
        if let Some(column) = r.iter().position(|x| !x.is_finite()) {
            return Err(StatsError::NotFinite { row, column });
        }
    }
    Ok((n, k))
}

/// Mauchly's test of sphericity.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mauchly {
    /// `W = det(T) / (tr(T) / p)^p`, `T` the covariance of orthonormal contrasts, `p = k - 1`.
    pub w: f64,
    /// `-(n - 1) (1 - (2p^2 + p + 2) / (6p(n - 1))) ln W`.
    pub chi_square: f64,
    /// `p(p + 1)/2 - 1`.
    pub df: f64,
    /// Upper chi-square tail with Anderson's second-order term, as R's `mauchly.test` (the term
    /// is zero for three conditions); `1` when `df = 0` (two conditions: sphericity holds
    /// trivially); `0` when `W = 0`.
    pub p: f64,
}

/// A sphericity correction: the F test at `epsilon` times the degrees of freedom.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Corrected {
    /// Greenhouse-Geisser: `tr(T)^2 / (p tr(T^2))`, in `[1/p, 1]`; Huynh-Feldt:
    /// `(n p eps_GG - 2) / (p (n - 1 - p eps_GG))` capped at 1; lower bound: `1/p`.
    pub epsilon: f64,
    /// `epsilon (k - 1)`.
    pub df_condition: f64,
    /// `epsilon (k - 1)(n - 1)`.
    pub df_error: f64,
    /// `P(F > f)` at the corrected degrees of freedom.
    pub p: f64,
}

/// A one-way repeated-measures ANOVA over the `k` conditions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RmAnova {
    /// Subjects.
    pub n: usize,
    /// Conditions.
    pub k: usize,
    /// `n sum_j (mean_j - mean)^2`.
    pub ss_condition: f64,
    /// `k sum_i (mean_i - mean)^2`.
    pub ss_subjects: f64,
    /// `SS_total - SS_condition - SS_subjects`.
    pub ss_error: f64,
    /// `k - 1`.
    pub df_condition: f64,
    /// `(k - 1)(n - 1)`.
    pub df_error: f64,
    /// `(SS_condition / df_condition) / (SS_error / df_error)`.
    pub f: f64,
    /// Uncorrected `P(F > f)`.
    pub p: f64,
    /// `SS_condition / (SS_condition + SS_error)`.
    pub partial_eta_squared: f64,
    /// `SS_condition / (SS_condition + SS_subjects + SS_error)` (Olejnik & Algina 2003; for a
    /// one-way within-subjects design the denominator is `SS_total`).
    pub generalized_eta_squared: f64,
    /// Mauchly's test.
    pub mauchly: Mauchly,
    /// The Greenhouse-Geisser corrected test (reported whether or not it is applied).
    pub greenhouse_geisser: Corrected,
    /// The Huynh-Feldt corrected test (the original 1976 epsilon, capped at 1).
    pub huynh_feldt: Corrected,
    /// The lower-bound corrected test (`epsilon = 1/(k - 1)`).
    pub lower_bound: Corrected,
    /// Mauchly's `p < 0.05`: the corrected test is the one to report.
    pub sphericity_violated: bool,
}

impl RmAnova {
    /// The degrees of freedom and p of the test to report: Greenhouse-Geisser corrected when
    /// sphericity is violated, uncorrected otherwise.
    pub fn reported(&self) -> (f64, f64, f64) {
        if self.sphericity_violated {
            let gg = &self.greenhouse_geisser;
            (gg.df_condition, gg.df_error, gg.p)
        } else {
            (self.df_condition, self.df_error, self.p)
        }
    }
}

/// The covariance matrix (`p x p`, `p = k - 1`) of the data projected on orthonormal Helmert
/// contrasts. Mauchly's W and epsilon do not depend on which orthonormal contrasts are used.
fn contrast_covariance(data: &[Vec<f64>], k: usize) -> Vec<Vec<f64>> {
    let p = k - 1;
    // Column c (1-based j = c + 1): (1, ..., 1, -j, 0, ...) / sqrt(j (j + 1)).
    let project = |row: &[f64]| -> Vec<f64> {
        (1..=p)
            .map(|j| {
                let s: f64 = row[..j].iter().sum::<f64>() - j as f64 * row[j];
                s / ((j * (j + 1)) as f64).sqrt()
            })
            .collect()
    };
    let y: Vec<Vec<f64>> = data.iter().map(|r| project(r)).collect();
    let n = y.len() as f64;
    let means: Vec<f64> = (0..p)
        .map(|c| y.iter().map(|r| r[c]).sum::<f64>() / n)
        .collect();
    let mut t = vec![vec![0.0; p]; p];
    for (a, row) in t.iter_mut().enumerate() {
        for (b, cell) in row.iter_mut().enumerate() {
            *cell = y
                .iter()
                .map(|r| (r[a] - means[a]) * (r[b] - means[b]))
                .sum::<f64>()
                / (n - 1.0);
        }
    }
    t
}

/// Determinant by Gaussian elimination with partial pivoting.
fn determinant(mut m: Vec<Vec<f64>>) -> f64 {
    let n = m.len();
    let mut det = 1.0;
    for c in 0..n {
        let pivot = (c..n)
            .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            .unwrap_or(c);
        if m[pivot][c] == 0.0 {
            return 0.0;
        }
        if pivot != c {
            m.swap(pivot, c);
            det = -det;
        }
        det *= m[c][c];
        let (upper, lower) = m.split_at_mut(c + 1);
        let pivot_row = &upper[c];
        for row in lower {
            let factor = row[c] / pivot_row[c];
            for (x, p) in row[c..].iter_mut().zip(&pivot_row[c..]) {
                *x -= factor * p;
            }
        }
    }
    det
}

/// Mauchly's test of sphericity for `n x k` data (`n >= 2`).
pub fn mauchly(data: &[Vec<f64>]) -> Result<Mauchly, StatsError> {
    let (n, k) = check(data, 2)?;
    let p = (k - 1) as f64;
    let t = contrast_covariance(data, k);
    let trace: f64 = (0..k - 1).map(|i| t[i][i]).sum();
    // Rounding can leave a singular matrix a hair below zero; W is in [0, 1].
    let w = (determinant(t) / (trace / p).powf(p)).clamp(0.0, 1.0);
    let df = p * (p + 1.0) / 2.0 - 1.0;
    if df == 0.0 {
        return Ok(Mauchly {
            w,
            chi_square: 0.0,
            df,
            p: 1.0,
        });
    }
    let nm1 = (n - 1) as f64;
    let rho = 1.0 - (2.0 * p * p + p + 2.0) / (6.0 * p * nm1);
    let chi_square = -nm1 * rho * w.ln();
    // R's `mauchly.test` (and pingouin) add Anderson's second-order term, which is zero for
    // three conditions (p = 2); `3k` (not `3p`) follows R.
    let kf = k as f64;
    let w2 = (p + 2.0) * (p - 1.0) * (p - 2.0) * (2.0 * p.powi(3) + 6.0 * p * p + 3.0 * kf + 2.0)
        / (288.0 * (nm1 * p * rho).powi(2));
    let p_value = if w == 0.0 {
        // A singular contrast covariance (n - 1 < p, or collinear data): W = 0, chi-square
        // infinite, sphericity rejected.
        0.0
    } else {
        let p1 = chi_square_sf(chi_square, df);
        p1 + w2 * (chi_square_sf(chi_square, df + 4.0) - p1)
    };
    Ok(Mauchly {
        w,
        chi_square,
        df,
        p: p_value,
    })
}

/// The Greenhouse-Geisser epsilon for `n x k` data (`n >= 2`).
pub fn greenhouse_geisser_epsilon(data: &[Vec<f64>]) -> Result<f64, StatsError> {
    let (_, k) = check(data, 2)?;
    let t = contrast_covariance(data, k);
    let trace: f64 = (0..k - 1).map(|i| t[i][i]).sum();
    let trace_sq: f64 = t.iter().flatten().map(|x| x * x).sum();
    Ok(trace * trace / ((k - 1) as f64 * trace_sq))
}

/// The Huynh-Feldt epsilon from the Greenhouse-Geisser one for `n` subjects and `k`
/// conditions: `(n p eps - 2) / (p (n - 1 - p eps))`, `p = k - 1`, capped at 1 (Huynh & Feldt
/// 1976, as SPSS and pingouin compute it). R's `car` uses Lecoutre's (1991) variant, `N - g + 1`
/// for `N`; with one group of subjects (`g = 1`, this design) the two are the same number.
/// `NaN` stays `NaN`; a non-positive denominator (`n - 1 <= p eps`) gives 1.
///
/// ```
/// use trustaware::stats::huynh_feldt_epsilon;
/// // n = 10, k = 3, eps_GG = 0.8: (10*2*0.8 - 2) / (2 * (9 - 1.6)) = 14 / 14.8.
/// assert!((huynh_feldt_epsilon(0.8, 10, 3) - 14.0 / 14.8).abs() < 1e-15);
/// assert_eq!(huynh_feldt_epsilon(0.99, 10, 3), 1.0);
/// ```
pub fn huynh_feldt_epsilon(gg: f64, n: usize, k: usize) -> f64 {
    let (nf, p) = (n as f64, (k - 1) as f64);
    let den = p * (nf - 1.0 - p * gg);
    if gg.is_nan() {
        gg
    } else if den <= 0.0 {
        1.0
    } else {
        ((nf * p * gg - 2.0) / den).min(1.0)
    }
}

/// One-way repeated-measures ANOVA on `n x k` data (rows subjects, columns conditions;
/// `n >= 2`, `k >= 2`), with Mauchly's test and the three sphericity corrections.
pub fn rm_anova(data: &[Vec<f64>]) -> Result<RmAnova, StatsError> {
    let (n, k) = check(data, 2)?;
    let (nf, kf) = (n as f64, k as f64);
    let grand = data.iter().flatten().sum::<f64>() / (nf * kf);
    let ss_total: f64 = data.iter().flatten().map(|x| (x - grand).powi(2)).sum();
    let ss_condition: f64 = (0..k)
        .map(|j| (data.iter().map(|r| r[j]).sum::<f64>() / nf - grand).powi(2))
        .sum::<f64>()
        * nf;
    let ss_subjects: f64 = data
        .iter()
        .map(|r| (r.iter().sum::<f64>() / kf - grand).powi(2))
        .sum::<f64>()
        * kf;
    // Floating-point cancellation can give a tiny negative error term for exact fits.
    let ss_error = (ss_total - ss_condition - ss_subjects).max(0.0);
    let df_condition = kf - 1.0;
    let df_error = (kf - 1.0) * (nf - 1.0);
    let f = (ss_condition / df_condition) / (ss_error / df_error);
    let p = f_sf(f, df_condition, df_error);
    let mauchly = mauchly(data)?;
    let gg = greenhouse_geisser_epsilon(data)?;
    let corrected = |epsilon: f64| Corrected {
        epsilon,
        df_condition: epsilon * df_condition,
        df_error: epsilon * df_error,
        p: f_sf(f, epsilon * df_condition, epsilon * df_error),
    };
    Ok(RmAnova {
        n,
        k,
        ss_condition,
        ss_subjects,
        ss_error,
        df_condition,
        df_error,
        f,
        p,
        partial_eta_squared: ss_condition / (ss_condition + ss_error),
        generalized_eta_squared: ss_condition / (ss_condition + ss_subjects + ss_error),
        sphericity_violated: mauchly.p < SPHERICITY_ALPHA,
        mauchly,
        greenhouse_geisser: corrected(gg),
        huynh_feldt: corrected(huynh_feldt_epsilon(gg, n, k)),
        lower_bound: corrected(1.0 / df_condition),
    })
}

/// A paired t-test of condition `a` against condition `b`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairedT {
    /// Pairs.
    pub n: usize,
    /// `mean(a - b)`.
    pub mean_difference: f64,
    /// `sd(a - b)`.
    pub sd_difference: f64,
    /// `sd_difference / sqrt(n)`, the standard error of the mean difference.
    pub se: f64,
    /// `mean_difference / se`.
    pub t: f64,
    /// `n - 1`.
    pub df: f64,
    /// Two-sided p, uncorrected.
    pub p: f64,
    /// Cohen's `d_z = mean_difference / sd_difference`.
    pub d_z: f64,
}

/// A paired t-test on `a - b` (equal lengths, `n >= 2`).
pub fn paired_t(a: &[f64], b: &[f64]) -> Result<PairedT, StatsError> {
    if a.len() != b.len() {
        return Err(StatsError::RaggedRow {
            row: 1,
            len: b.len(),
            expected: a.len(),
        });
    }
    let n = a.len();
    if n < 2 {
        return Err(StatsError::TooFewSubjects { n, min: 2 });
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    if let Some(column) = d.iter().position(|x| !x.is_finite()) {
        return Err(StatsError::NotFinite { row: 0, column });
    }
    let (mean_difference, sd_difference) = mean_sd(&d);
    let se = sd_difference / (n as f64).sqrt();
    let t = mean_difference / se;
    let df = (n - 1) as f64;
    Ok(PairedT {
        n,
        mean_difference,
        sd_difference,
        se,
        t,
        df,
        p: t_two_sided_p(t, df),
        d_z: mean_difference / sd_difference,
    })
}

/// A pairwise comparison of two conditions, Bonferroni-corrected over all pairs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pairwise {
    /// Column of the first condition.
    pub a: usize,
    /// Column of the second condition.
    pub b: usize,
    /// The test of `a - b`.
    pub test: PairedT,
    /// `min(1, p * m)`, `m = k(k-1)/2` pairs.
    pub p_bonferroni: f64,
    /// `mean_difference - t_crit se`, `t_crit` the `1 - (1 - CONFIDENCE) / (2m)` quantile of t
    /// with `n - 1` df: the Bonferroni-adjusted [`CONFIDENCE`] interval.
    pub ci_low: f64,
    /// `mean_difference + t_crit se`.
    pub ci_high: f64,
}

/// The `q` quantile of Student's t with `df` degrees of freedom (`NaN` if `df` is not usable).
pub fn t_quantile(q: f64, df: f64) -> f64 {
    match StudentsT::new(0.0, 1.0, df) {
        Ok(d) => d.inverse_cdf(q),
        Err(_) => f64::NAN,
    }
}

/// Paired t-tests of every pair of columns `a < b` of `n x k` data, Bonferroni-corrected (p
/// and interval).
pub fn pairwise_paired_t(data: &[Vec<f64>]) -> Result<Vec<Pairwise>, StatsError> {
    let (_, k) = check(data, 2)?;
    let m = k * (k - 1) / 2;
    let column = |j: usize| data.iter().map(|r| r[j]).collect::<Vec<f64>>();
    let mut out = Vec::with_capacity(m);
    for a in 0..k {
        for b in a + 1..k {
            let test = paired_t(&column(a), &column(b))?;
            let half = t_quantile(1.0 - (1.0 - CONFIDENCE) / (2.0 * m as f64), test.df) * test.se;
            out.push(Pairwise {
                a,
                b,
                p_bonferroni: bonferroni(test.p, m),
                ci_low: test.mean_difference - half,
                ci_high: test.mean_difference + half,
                test,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn determinant_by_hand() {
        assert_eq!(determinant(vec![vec![2.0, 1.0], vec![1.0, 3.0]]), 5.0);
        let m = vec![
            vec![0.0, 2.0, 1.0],
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 4.0],
        ];
        // Expanding along the second row: -1 * (2*4 - 1*1) = -7.
        assert!((determinant(m) + 7.0).abs() < 1e-12);
    }

    /// With two conditions the rmANOVA is the paired t-test: F = t^2, the same p, and
    /// sphericity holds trivially (W = 1, epsilon = 1).
    #[test]
    fn two_conditions_match_the_paired_t_test() {
        let data = vec![
            vec![1.0, 2.5],
            vec![2.0, 2.0],
            vec![3.0, 4.5],
            vec![0.5, 2.0],
        ];
        let a = rm_anova(&data).unwrap();
        let t = paired_t(&[1.0, 2.0, 3.0, 0.5], &[2.5, 2.0, 4.5, 2.0]).unwrap();
        assert!((a.f - t.t * t.t).abs() < 1e-10);
        assert!((a.p - t.p).abs() < 1e-12);
        assert!((a.mauchly.w - 1.0).abs() < 1e-12);
        assert_eq!(a.mauchly.p, 1.0);
        assert!((a.greenhouse_geisser.epsilon - 1.0).abs() < 1e-12);
        assert!(!a.sphericity_violated);
    }

    /// 1..=5: mean 3, SD sqrt(2.5), SE sqrt(0.5); scipy's `t.ppf(0.975, 4)` is
    /// 2.7764451051977987. Tolerance 1e-9 (statrs' inverse t against cephes).
    #[test]
    fn mean_interval_by_hand() {
        let (se, low, high) = mean_interval(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        let half = 2.7764451051977987 * 0.5f64.sqrt();
        assert!((se - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((low - (3.0 - half)).abs() < 1e-9, "{low}");
        assert!((high - (3.0 + half)).abs() < 1e-9, "{high}");
        let (se, low, high) = mean_interval(&[1.0]);
        assert!(se.is_nan() && low.is_nan() && high.is_nan());
    }

    #[test]
    fn rejects_bad_shapes() {
        assert_eq!(
            rm_anova(&[vec![1.0, 2.0, 3.0]]).unwrap_err(),
            StatsError::TooFewSubjects { n: 1, min: 2 }
        );
        assert_eq!(
            rm_anova(&[vec![1.0], vec![2.0]]).unwrap_err(),
            StatsError::TooFewConditions { k: 1 }
        );
        assert_eq!(
            rm_anova(&[vec![1.0, 2.0], vec![2.0]]).unwrap_err(),
            StatsError::RaggedRow {
                row: 1,
                len: 1,
                expected: 2
            }
        );
        assert_eq!(
            rm_anova(&[vec![1.0, 2.0], vec![2.0, f64::NAN]]).unwrap_err(),
            StatsError::NotFinite { row: 1, column: 1 }
        );
    }

    /// No variance at all: the ratios are undefined and come out NaN, not a panic.
    #[test]
    fn constant_data_gives_nan_not_panic() {
        let data = vec![vec![1.0, 1.0, 1.0]; 4];
        let a = rm_anova(&data).unwrap();
        assert!(a.f.is_nan() && a.p.is_nan());
        assert!(a.greenhouse_geisser.epsilon.is_nan() && a.greenhouse_geisser.p.is_nan());
        let t = paired_t(&[1.0, 1.0], &[1.0, 1.0]).unwrap();
        assert!(t.t.is_nan() && t.p.is_nan());
    }
}
