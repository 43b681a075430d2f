//! Threats and drone readings (docs/model.md).
//!
//! A mission's ground truth is either i.i.d. `D_i ~ Bernoulli(d)` (the simulation study) or a
//! fixed number of threats placed in a seeded random order (the user study: 23 of 40). The drone
//! reports a threat level drawn from `Beta(28, 4)` when a threat is present and `Beta(4, 28)`
//! when not.

use rand::Rng;
use rand::RngExt;
use rand::seq::SliceRandom;
use rand_distr::{Beta, Distribution};
use serde::{Deserialize, Serialize};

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
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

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

    #[test]
    fn fixed_prior_is_fraction() {
        assert!((ThreatSchedule::Fixed { count: 23 }.prior(40) - 0.575).abs() < 1e-15);
    }
}
