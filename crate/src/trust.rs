//! The Beta trust model (docs/model.md).
//!
//! Trust `t_i ~ Beta(alpha_i, beta_i)` with `alpha_i = alpha_{i-1} + P_i v^s` and
//! `beta_i = beta_{i-1} + (1 - P_i) v^f`, from `(alpha_0, beta_0)`.

use serde::{Deserialize, Serialize};

/// `theta = (alpha_0, beta_0, v^s, v^f)`: a person's trust dynamics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct TrustParams {
    /// `alpha_0`, the initial success pseudo-count.
    pub alpha0: f64,
    /// `beta_0`, the initial failure pseudo-count.
    pub beta0: f64,
    /// `v^s`, the gain in `alpha` after a success.
    #[serde(rename = "ws")]
    pub v_s: f64,
    /// `v^f`, the gain in `beta` after a failure.
    #[serde(rename = "wf")]
    pub v_f: f64,
}

/// A trust parameter that is not positive and finite.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("trust parameter `{field}` must be positive and finite, got {value}")]
pub struct TrustParamError {
    /// `alpha0`, `beta0`, `ws` or `wf`.
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
}

impl TrustParams {
    /// Validated parameters: each must be positive and finite.
    pub fn new(alpha0: f64, beta0: f64, v_s: f64, v_f: f64) -> Result<Self, TrustParamError> {
        for (field, value) in [
            ("alpha0", alpha0),
            ("beta0", beta0),
            ("ws", v_s),
            ("wf", v_f),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(TrustParamError { field, value });
            }
        }
        Ok(Self::new_unchecked(alpha0, beta0, v_s, v_f))
    }

    /// Parameters without validation, for constants and hot loops.
    pub const fn new_unchecked(alpha0: f64, beta0: f64, v_s: f64, v_f: f64) -> Self {
        TrustParams {
            alpha0,
            beta0,
            v_s,
            v_f,
        }
    }

    /// Checks a value that came from outside (deserialized): see [`TrustParams::new`].
    pub fn validate(&self) -> Result<(), TrustParamError> {
        TrustParams::new(self.alpha0, self.beta0, self.v_s, self.v_f).map(|_| ())
    }

    /// The trust state after `successes` and `failures`:
    /// `Beta(alpha_0 + s v^s, beta_0 + f v^f)`.
    pub fn state_after(&self, successes: u32, failures: u32) -> TrustState {
        self.state_after_counts(f64::from(successes), f64::from(failures))
    }

    /// The trust state after (possibly fractional) counts: `Beta(alpha_0 + s v^s, beta_0 + f
    /// v^f)`, where a count carried over from an earlier mission weighs its memory (see
    /// [`TrustParams::carried`]).
    pub fn state_after_counts(&self, successes: f64, failures: f64) -> TrustState {
        TrustState {
            alpha: self.alpha0 + successes * self.v_s,
            beta: self.beta0 + failures * self.v_f,
        }
    }

    /// The trust a person starts the next mission with, after ending one at `end`, when they
    /// keep the fraction `memory` (in `[0, 1]`) of what they learned: `alpha_0 + memory
    /// (alpha_end - alpha_0)` and the same for `beta`. Memory 0 restarts at the prior (a new
    /// agent each mission); memory 1 carries everything (the Beta model's own assumption for
    /// one agent met throughout: it forgets nothing between sites either). In counts: the
    /// next mission starts from `memory` times the counts the last one ended with.
    ///
    /// ```
    /// use trustaware::trust::{TrustParams, TrustState};
    /// let p = TrustParams::new(10.0, 5.0, 2.0, 3.0).unwrap();
    /// let end = p.state_after(4, 2); // Beta(18, 11)
    /// assert_eq!(p.carried(end, 0.0), p.state_after(0, 0));
    /// assert_eq!(p.carried(end, 1.0), end);
    /// assert_eq!(p.carried(end, 0.5), p.state_after(2, 1));
    /// ```
    pub fn carried(&self, end: TrustState, memory: f64) -> TrustState {
        TrustState {
            alpha: self.alpha0 + memory * (end.alpha - self.alpha0),
            beta: self.beta0 + memory * (end.beta - self.beta0),
        }
    }
}

/// `Beta(alpha, beta)`: the current trust distribution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct TrustState {
    /// `alpha_i`.
    pub alpha: f64,
    /// `beta_i`.
    pub beta: f64,
}

impl TrustState {
    /// The expected trust `alpha / (alpha + beta)`.
    ///
    /// ```
    /// use trustaware::trust::TrustState;
    /// assert_eq!(TrustState { alpha: 3.0, beta: 1.0 }.mean(), 0.75);
    /// ```
    pub fn mean(&self) -> f64 {
        self.alpha / (self.alpha + self.beta)
    }

    /// The state after one site with performance `success`.
    ///
    /// ```
    /// use trustaware::trust::{TrustParams, TrustState};
    /// let p = TrustParams::new(10.0, 5.0, 20.0, 30.0).unwrap();
    /// let s = TrustState { alpha: 10.0, beta: 5.0 }.updated(true, &p);
    /// assert_eq!((s.alpha, s.beta), (30.0, 5.0));
    /// ```
    pub fn updated(self, success: bool, params: &TrustParams) -> TrustState {
        if success {
            TrustState {
                alpha: self.alpha + params.v_s,
                beta: self.beta,
            }
        } else {
            TrustState {
                alpha: self.alpha,
                beta: self.beta + params.v_f,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn updates_accumulate_like_counts() {
        let p = TrustParams::new(2.0, 3.0, 0.5, 1.5).unwrap();
        let mut s = p.state_after(0, 0);
        for success in [true, false, true, true, false] {
            s = s.updated(success, &p);
        }
        let direct = p.state_after(3, 2);
        assert!((s.alpha - direct.alpha).abs() < 1e-12);
        assert!((s.beta - direct.beta).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_field() {
        let e = TrustParams::new(1.0, 1.0, -2.0, 1.0).unwrap_err();
        assert_eq!(e.field, "ws");
        assert!(e.to_string().contains("ws"));
        assert!(TrustParams::new(1.0, f64::INFINITY, 1.0, 1.0).is_err());
    }
}
