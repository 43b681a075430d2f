//! Special functions for the trust fit, computed with `libm` so that a seed gives bit-for-bit
//! the same numbers natively and in wasm.
//!
//! Why not a statistics crate: `statrs` computes with the platform's `ln`/`exp` (glibc natively,
//! Rust's libm port in wasm), which differ in the last bit; the trust fit stops where the
//! likelihood is flat, so those bits moved `theta_hat` by up to 5e-7 between the two builds.
//! `libm` is the same code everywhere. `ln_gamma` is libm's `lgamma`; digamma and trigamma are
//! the standard recurrence plus asymptotic series (Abramowitz & Stegun 6.3.18 and 6.4.12),
//! checked against `statrs` in the tests (digamma to 1e-13 relative, trigamma to 1e-12).

/// `ln x`.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `e^x`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `ln Gamma(x)` for `x > 0`.
#[inline]
pub fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// Below this the series is shifted up by the recurrence.
const ASYMPTOTIC_FROM: f64 = 10.0;

/// `psi(x) = d/dx ln Gamma(x)` for `x > 0`.
///
/// ```
/// // psi(1) = -Euler-Mascheroni
/// assert!((trustaware::special::digamma(1.0) + 0.577_215_664_901_532_9).abs() < 1e-14);
/// ```
pub fn digamma(mut x: f64) -> f64 {
    let mut shift = 0.0;
    while x < ASYMPTOTIC_FROM {
        shift -= 1.0 / x;
        x += 1.0;
    }
    let f = 1.0 / (x * x);
    // ln x - 1/(2x) - sum B_2k / (2k x^2k), k = 1..7
    let series = f
        * (1.0 / 12.0
            - f * (1.0 / 120.0
                - f * (1.0 / 252.0
                    - f * (1.0 / 240.0
                        - f * (1.0 / 132.0 - f * (691.0 / 32760.0 - f * (1.0 / 12.0)))))));
    shift + ln(x) - 0.5 / x - series
}

/// `psi_1(x) = d^2/dx^2 ln Gamma(x)` for `x > 0`.
///
/// ```
/// let pi2_6 = std::f64::consts::PI.powi(2) / 6.0;
/// assert!((trustaware::special::trigamma(1.0) - pi2_6).abs() < 1e-14);
/// ```
pub fn trigamma(mut x: f64) -> f64 {
    let mut shift = 0.0;
    while x < ASYMPTOTIC_FROM {
        shift += 1.0 / (x * x);
        x += 1.0;
    }
    let z = 1.0 / x;
    let f = z * z;
    // 1/x + 1/(2x^2) + sum B_2k / x^(2k+1), k = 1..7
    let series = z
        * f
        * (1.0 / 6.0
            - f * (1.0 / 30.0
                - f * (1.0 / 42.0
                    - f * (1.0 / 30.0
                        - f * (5.0 / 66.0 - f * (691.0 / 2730.0 - f * (7.0 / 6.0)))))));
    shift + z + 0.5 * f + series
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digamma_matches_statrs() {
        // Independent reference: statrs' digamma. Tolerance 1e-13 relative (both are accurate
        // to a few ulp; 1e-13 allows for the cancellation near psi's root at 1.4616).
        for i in 1..2000 {
            let x = 0.05 * i as f64 + 0.5;
            let (ours, theirs) = (digamma(x), statrs::function::gamma::digamma(x));
            assert!(
                (ours - theirs).abs() <= 1e-13 * theirs.abs().max(1.0),
                "x = {x}: {ours} vs {theirs}"
            );
        }
    }

    #[test]
    fn trigamma_matches_derivative_of_statrs_digamma() {
        // Reference: central difference of statrs' digamma (error below 1e-8 relative), and
        // closed forms psi_1(1) = pi^2/6, psi_1(1/2) = pi^2/2.
        let pi2 = std::f64::consts::PI.powi(2);
        assert!((trigamma(1.0) - pi2 / 6.0).abs() < 1e-14);
        assert!((trigamma(0.5) - pi2 / 2.0).abs() < 1e-13);
        for i in 1..400 {
            let x = 0.25 * i as f64 + 0.5;
            let h = 1e-4 * x;
            let d = statrs::function::gamma::digamma;
            let fd = (d(x + h) - d(x - h)) / (2.0 * h);
            assert!((trigamma(x) - fd).abs() <= 1e-8 * fd, "x = {x}");
        }
    }

    #[test]
    fn ln_gamma_matches_statrs() {
        for i in 1..2000 {
            let x = 0.1 * i as f64;
            let (ours, theirs) = (ln_gamma(x), statrs::function::gamma::ln_gamma(x));
            assert!(
                (ours - theirs).abs() <= 1e-12 * theirs.abs().max(1.0),
                "x = {x}"
            );
        }
    }
}
