//! Threats and drone readings (docs/model.md).
//!
//! A mission's ground truth is either i.i.d. `D_i ~ Bernoulli(d)` (the simulation study) or a
//! fixed number of threats placed in a seeded random order (the user study: 23 of 40). The drone
//! reports a threat level drawn from `Beta(a, b)` when a threat is present and `Beta(b, a)` when
//! not, with the modes at the paper's 0.9 and 0.1 and the spread set by the concentration
//! `k = a + b` ([`SensorParams::from_concentration`]): the paper's `Beta(28, 4)` is `k = 32`.
//!
//! What the agent takes the reading to mean is a named choice, [`ThreatBelief`]: the reading as
//! the threat probability (the paper's model) or the posterior `P(threat | reading, d)` under
//! the sensor model ([`SensorParams::posterior`]).

use rand::Rng;
use rand::RngExt;
use rand::seq::SliceRandom;
use rand_distr::{Beta, Distribution};
use serde::{Deserialize, Serialize};

use crate::error::{FieldError, check_range};

/// One search site as the mission knows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct Site {
    /// `D_i`: whether a threat is present.
    pub threat: bool,
    /// The drone's reported threat level in `[0, 1]`.
    pub reading: f64,
}

/// How the ground truth of a mission is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ThreatSchedule {
    /// `D_i ~ Bernoulli(prior)` independently at every site.
    Bernoulli {
        /// `d`, the prior threat level.
        prior: f64,
    },
    /// Exactly `count` threats, placed in a uniformly random (seeded) order.
    Fixed {
        /// How many of the sites hold a threat.
        count: usize,
    },
}

impl ThreatSchedule {
    /// The prior threat level `d` an agent should assume for this schedule.
    pub fn prior(&self, num_sites: usize) -> f64 {
        match *self {
            ThreatSchedule::Bernoulli { prior } => prior,
            ThreatSchedule::Fixed { count } => count as f64 / num_sites.max(1) as f64,
        }
    }

    /// Checks the schedule against a mission of `num_sites` sites.
    pub fn validate(&self, num_sites: usize) -> Result<(), ThreatError> {
        match *self {
            ThreatSchedule::Bernoulli { prior } if !(0.0..=1.0).contains(&prior) => {
                Err(ThreatError::PriorOutOfRange { prior })
            }
            ThreatSchedule::Fixed { count } if count > num_sites => {
                Err(ThreatError::TooManyThreats { count, num_sites })
            }
            _ => Ok(()),
        }
    }
}

/// What is wrong with a threat schedule or sensor.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ThreatError {
    /// The Bernoulli prior is outside `[0, 1]`.
    #[error("threat prior must be in [0, 1], got {prior}")]
    PriorOutOfRange {
        /// The offending prior.
        prior: f64,
    },
    /// More threats than sites.
    #[error("{count} threats do not fit in {num_sites} sites")]
    TooManyThreats {
        /// Threats asked for.
        count: usize,
        /// Sites in the mission.
        num_sites: usize,
    },
    /// A Beta parameter of the sensor is not positive and finite.
    #[error("drone reading Beta({alpha}, {beta}) needs positive finite parameters")]
    BadSensor {
        /// First shape parameter.
        alpha: f64,
        /// Second shape parameter.
        beta: f64,
    },
}

/// The drone: reading distributions with and without a threat.
#[derive(Clone, Debug)]
pub struct DroneSensor {
    threat: Beta<f64>,
    clear: Beta<f64>,
}

impl DroneSensor {
    /// A sensor reading `Beta(threat.0, threat.1)` over a threat and `Beta(clear.0, clear.1)`
    /// over a clear site.
    pub fn new(threat: (f64, f64), clear: (f64, f64)) -> Result<Self, ThreatError> {
        let beta = |(alpha, beta): (f64, f64)| {
            if alpha.is_finite() && beta.is_finite() && alpha > 0.0 && beta > 0.0 {
                Beta::new(alpha, beta).map_err(|_| ThreatError::BadSensor { alpha, beta })
            } else {
                Err(ThreatError::BadSensor { alpha, beta })
            }
        };
        Ok(DroneSensor {
            threat: beta(threat)?,
            clear: beta(clear)?,
        })
    }

    /// One reading for a site whose ground truth is `threat`.
    pub fn read<R: Rng + ?Sized>(&self, threat: bool, rng: &mut R) -> f64 {
        if threat {
            self.threat.sample(rng)
        } else {
            self.clear.sample(rng)
        }
    }
}

impl Default for DroneSensor {
    /// The paper's sensor: `Beta(28, 4)` over a threat, `Beta(4, 28)` over a clear site.
    fn default() -> Self {
        DroneSensor::from_params(SensorParams::default()).expect("constant parameters are valid")
    }
}

/// The drone's reading distributions as numbers: `Beta(threat[0], threat[1])` over a threat,
/// `Beta(clear[0], clear[1])` over a clear site.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// `Beta` parameters of a reading over a threat.
    pub threat: (f64, f64),
    /// `Beta` parameters of a reading over a clear site.
    pub clear: (f64, f64),
}

impl Default for SensorParams {
    /// The paper's: `Beta(28, 4)` and `Beta(4, 28)`.
    fn default() -> Self {
        SensorParams {
            threat: (28.0, 4.0),
            clear: (4.0, 28.0),
        }
    }
}

/// The paper's drone: the concentration `a + b` of `Beta(28, 4)`.
pub const PAPER_CONCENTRATION: f64 = 32.0;

/// The mode of a reading over a threat (the paper's 0.9; over a clear site, `1 - 0.9`).
pub const THREAT_MODE: f64 = 0.9;

impl SensorParams {
    /// The symmetric sensor with modes [`THREAT_MODE`] and `1 - THREAT_MODE` and concentration
    /// `k = a + b` (above 2, so that the mode exists): `a = 0.9 (k - 2) + 1`, `b = k - a`. The
    /// lower `k`, the wider the readings and the more often one falls on the wrong side of 0.5
    /// ([`SensorParams::wrong_side_rate`]).
    ///
    /// ```
    /// use trustaware::threat::SensorParams;
    /// let paper = SensorParams::from_concentration(32.0).unwrap();
    /// assert_eq!(paper, SensorParams::default());
    /// assert!(SensorParams::from_concentration(2.0).is_err());
    /// ```
    pub fn from_concentration(k: f64) -> Result<Self, FieldError> {
        check_range(
            "drone_concentration",
            k,
            MIN_CONCENTRATION,
            MAX_CONCENTRATION,
        )?;
        let a = THREAT_MODE * (k - 2.0) + 1.0;
        // Rounded to 12 decimals so that k = 32 gives exactly the paper's 28 and 4.
        let round = |x: f64| (x * 1e12).round() / 1e12;
        let (a, b) = (round(a), round(k - a));
        Ok(SensorParams {
            threat: (a, b),
            clear: (b, a),
        })
    }

    /// `P(threat | reading)` for a site whose prior threat probability is `prior`, by Bayes'
    /// rule under this sensor: `d f_T(r) / (d f_T(r) + (1 - d) f_C(r))`, computed on the log
    /// odds. A reading of exactly 0 or 1 is taken as `1e-12` from the end (the densities' ratio
    /// is then finite).
    ///
    /// ```
    /// use trustaware::threat::SensorParams;
    /// let s = SensorParams::default();
    /// // Symmetric sensor, even prior, reading 0.5: no evidence either way.
    /// assert!((s.posterior(0.5, 0.5) - 0.5).abs() < 1e-12);
    /// assert!(s.posterior(0.125, 0.575) < 1e-15);
    /// ```
    pub fn posterior(&self, reading: f64, prior: f64) -> f64 {
        if prior <= 0.0 || prior >= 1.0 {
            return prior.clamp(0.0, 1.0);
        }
        let r = reading.clamp(1e-12, 1.0 - 1e-12);
        let ln_density = |(a, b): (f64, f64)| {
            (a - 1.0) * libm::log(r) + (b - 1.0) * libm::log1p(-r)
                - (libm::lgamma(a) + libm::lgamma(b) - libm::lgamma(a + b))
        };
        let log_odds = libm::log(prior) - libm::log1p(-prior) + ln_density(self.threat)
            - ln_density(self.clear);
        if log_odds >= 0.0 {
            1.0 / (1.0 + libm::exp(-log_odds))
        } else {
            let e = libm::exp(log_odds);
            e / (1.0 + e)
        }
    }
}

/// The smallest drone concentration a study may set (a little above 2, where the mode exists).
pub const MIN_CONCENTRATION: f64 = 2.5;
/// The largest drone concentration a study may set.
pub const MAX_CONCENTRATION: f64 = 1000.0;

/// What the agent takes a drone reading to mean at the site in play.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "kebab-case", try_from = "String")]
pub enum ThreatBelief {
    /// The reading is the threat probability (the paper's model, the default). An assumption:
    /// under the sensor model a reading of 0.125 over a site is far stronger evidence of a
    /// clear site than a 12.5% chance of a threat (docs/model.md).
    #[default]
    Reading,
    /// The posterior `P(threat | reading, d)` under the study's sensor and the mission's share
    /// of threats ([`SensorParams::posterior`]).
    Posterior,
}

/// Read from its name ([`ThreatBelief::name`]): the study module's config parser through a
/// `String` it already has, not a derived enum visitor of its own (361 B of the module's 300 KB
/// budget, docs/benchmarks.md); the message is serde's own for an unknown variant.
impl TryFrom<String> for ThreatBelief {
    type Error = String;
    fn try_from(name: String) -> Result<Self, String> {
        ThreatBelief::from_name(&name)
            .ok_or_else(|| format!("unknown variant `{name}`, expected `reading` or `posterior`"))
    }
}

impl ThreatBelief {
    /// Both, in the order their names are listed.
    pub const ALL: [ThreatBelief; 2] = [ThreatBelief::Reading, ThreatBelief::Posterior];

    /// The name configs and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            ThreatBelief::Reading => "reading",
            ThreatBelief::Posterior => "posterior",
        }
    }

    /// Parses [`ThreatBelief::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        ThreatBelief::ALL.into_iter().find(|b| b.name() == name)
    }

    /// The threat probability this belief gives `reading` at a site of prior `prior` under
    /// `sensor`.
    pub fn threat_probability(self, reading: f64, prior: f64, sensor: &SensorParams) -> f64 {
        match self {
            ThreatBelief::Reading => reading,
            ThreatBelief::Posterior => sensor.posterior(reading, prior),
        }
    }
}

impl SensorParams {
    /// How often a reading falls on the wrong side of 0.5: `P(reading < 0.5 | threat)`, the
    /// regularized incomplete beta `I_0.5(a, b)` of the threat's distribution
    /// ([`crate::special::beta_reg`]; for this project's symmetric sensors also
    /// `P(reading > 0.5 | clear)`). The paper's `Beta(28, 4)`: about 2e-6, a drone that is
    /// practically never wrong. In the study module too (the study's warnings).
    pub fn wrong_side_rate(&self) -> f64 {
        let (a, b) = self.threat;
        crate::special::beta_reg(a, b, 0.5)
    }
}

impl DroneSensor {
    /// The sensor `params` describe.
    pub fn from_params(params: SensorParams) -> Result<Self, ThreatError> {
        DroneSensor::new(params.threat, params.clear)
    }
}

/// Draws the ground truth and the drone readings of a whole mission.
pub fn generate_sites<R: Rng + ?Sized>(
    schedule: ThreatSchedule,
    num_sites: usize,
    sensor: &DroneSensor,
    rng: &mut R,
) -> Result<Vec<Site>, ThreatError> {
    schedule.validate(num_sites)?;
    let threats: Vec<bool> = match schedule {
        ThreatSchedule::Bernoulli { prior } => (0..num_sites)
            .map(|_| rng.random::<f64>() < prior)
            .collect(),
        ThreatSchedule::Fixed { count } => {
            let mut t: Vec<bool> = (0..num_sites).map(|i| i < count).collect();
            t.shuffle(rng);
            t
        }
    };
    Ok(threats
        .into_iter()
        .map(|threat| Site {
            threat,
            reading: sensor.read(threat, rng),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    #[test]
    fn threat_belief_reads_and_writes_its_names_only() {
        for b in ThreatBelief::ALL {
            let json = serde_json::to_string(&b).unwrap();
            assert_eq!(json, format!("\"{}\"", b.name()));
            assert_eq!(serde_json::from_str::<ThreatBelief>(&json).unwrap(), b);
        }
        let e = serde_json::from_str::<ThreatBelief>("\"bayes\"").unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown variant `bayes`, expected `reading` or `posterior`"
        );
        assert!(serde_json::from_str::<ThreatBelief>("3").is_err());
    }

    #[test]
    fn fixed_schedule_has_exact_count() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let s = DroneSensor::default();
        for _ in 0..20 {
            let sites =
                generate_sites(ThreatSchedule::Fixed { count: 23 }, 40, &s, &mut rng).unwrap();
            assert_eq!(sites.len(), 40);
            assert_eq!(sites.iter().filter(|s| s.threat).count(), 23);
        }
    }

    #[test]
    fn rejects_bad_schedules() {
        assert_eq!(
            ThreatSchedule::Fixed { count: 41 }.validate(40),
            Err(ThreatError::TooManyThreats {
                count: 41,
                num_sites: 40
            })
        );
        assert!(
            ThreatSchedule::Bernoulli { prior: 1.5 }
                .validate(40)
                .is_err()
        );
        assert!(DroneSensor::new((0.0, 1.0), (1.0, 1.0)).is_err());
        assert!(DroneSensor::new((f64::NAN, 1.0), (1.0, 1.0)).is_err());
    }

    /// The concentration's sensors have their modes at 0.9 and 0.1, mirror each other and sum
    /// to `k`; outside the range they are refused by name.
    #[test]
    fn concentration_keeps_the_modes() {
        for k in [2.5, 4.0, 8.0, 12.0, 32.0, 100.0] {
            let s = SensorParams::from_concentration(k).unwrap();
            let (a, b) = s.threat;
            assert!((a + b - k).abs() < 1e-9, "k = {k}");
            assert!(
                ((a - 1.0) / (a + b - 2.0) - THREAT_MODE).abs() < 1e-9,
                "k = {k}"
            );
            assert_eq!(s.clear, (b, a));
        }
        for bad in [2.0, 0.0, -4.0, f64::NAN, 1e9] {
            let e = SensorParams::from_concentration(bad).unwrap_err();
            assert_eq!(e.field, "drone_concentration");
        }
    }

    /// The posterior against a brute-force reference: readings drawn from the sensor over a
    /// mission of prior `d`, binned by reading; in each bin with enough sites the share of
    /// threats is the posterior at the bin's middle within 4 binomial standard errors plus the
    /// posterior's change across the bin.
    #[test]
    fn posterior_matches_the_share_of_threats_by_reading() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for (k, d) in [(8.0, 0.575), (12.0, 0.3)] {
            let params = SensorParams::from_concentration(k).unwrap();
            let sensor = DroneSensor::from_params(params).unwrap();
            let bins = 20;
            let mut n = vec![0u32; bins];
            let mut t = vec![0u32; bins];
            for _ in 0..400_000 {
                let threat = rng.random::<f64>() < d;
                let r = sensor.read(threat, &mut rng);
                let i = ((r * bins as f64) as usize).min(bins - 1);
                n[i] += 1;
                t[i] += u32::from(threat);
            }
            for i in 0..bins {
                if n[i] < 2000 {
                    continue;
                }
                let lo = i as f64 / bins as f64;
                let hi = lo + 1.0 / bins as f64;
                let p = params.posterior((lo + hi) / 2.0, d);
                let share = f64::from(t[i]) / f64::from(n[i]);
                let spread = (params.posterior(lo, d) - params.posterior(hi, d)).abs();
                let se = (p * (1.0 - p) / f64::from(n[i])).sqrt();
                assert!(
                    (share - p).abs() <= 4.0 * se + spread,
                    "k = {k}, d = {d}, bin {i}: share {share}, posterior {p}"
                );
            }
        }
        // The belief's two choices.
        let s = SensorParams::default();
        assert_eq!(ThreatBelief::Reading.threat_probability(0.3, 0.5, &s), 0.3);
        assert!(ThreatBelief::Posterior.threat_probability(0.3, 0.5, &s) < 1e-6);
        assert_eq!(s.posterior(0.9, 0.0), 0.0);
        assert_eq!(s.posterior(0.1, 1.0), 1.0);
        assert!(s.posterior(0.0, 0.5).is_finite() && s.posterior(1.0, 0.5) > 0.999);
        for b in ThreatBelief::ALL {
            assert_eq!(ThreatBelief::from_name(b.name()), Some(b));
        }
    }

    /// The wrong-side rate against a brute-force count of draws (4 standard errors), and the
    /// paper's sensor practically never wrong.
    #[test]
    #[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
    fn wrong_side_rate_by_counting() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for k in [4.0, 8.0, 12.0] {
            let params = SensorParams::from_concentration(k).unwrap();
            let sensor = DroneSensor::from_params(params).unwrap();
            let n = 200_000;
            let wrong = (0..n).filter(|_| sensor.read(true, &mut rng) < 0.5).count();
            let share = wrong as f64 / n as f64;
            let p = params.wrong_side_rate();
            let se = (p * (1.0 - p) / n as f64).sqrt();
            assert!(
                (share - p).abs() <= 4.0 * se,
                "k = {k}: {share} against {p}"
            );
            let clear_wrong = (0..n)
                .filter(|_| sensor.read(false, &mut rng) > 0.5)
                .count();
            assert!(
                (clear_wrong as f64 / n as f64 - p).abs() <= 4.0 * se,
                "k = {k}"
            );
        }
        let paper = SensorParams::default().wrong_side_rate();
        assert!(paper > 1e-7 && paper < 1e-5, "{paper}");
    }

    #[test]
    fn fixed_prior_is_fraction() {
        assert!((ThreatSchedule::Fixed { count: 23 }.prior(40) - 0.575).abs() < 1e-15);
    }
}
