//! One simulated participant across a study session: who they are and the random streams of
//! each of their missions, drawn from a seed and their arrival index alone (docs/study.md,
//! "Piloting in silico").
//!
//! The one home of these draws: `trustaware pilot` ([`super::pilot`]) and the study page's
//! `?simulate=1` participant (the wasm `SimulatedHuman`, which web/app/simulate.js asks) both
//! take the person from [`SimulatedPerson::draw`], so pilot participant `i` of seed `s` and the
//! page's participant of `sim_seed=s` (index 0) are the same person, mission for mission.
//!
//! Streams of [`mix_seed`]`(seed, [index, stream]) >> 11` (below 2^53, exact as a JavaScript
//! number): 0 the person (their `theta`, true health weight and the three preferences they
//! report, in that order), 1 the practice's human, 2-4 the missions' humans (choices, response
//! times, ratings), 5-7 the missions' fresh site seeds (used when the study fixes none).

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt};
use rand_distr::{Beta, Distribution};

use super::{ParticipantGroup, SimulatedHuman, draw_from, mix_seed, reported_preference};
use crate::error::{FieldError, check_range};
use crate::reward::Costs;
use crate::study::MissionSlot;
use crate::trust::TrustParams;

/// Where the simulated people's true health weights `w^h_h` come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WeightDistribution {
    /// Uniform on `[0, 1]`.
    Uniform,
    /// `Beta(a, b)`.
    Beta {
        /// `a`.
        a: f64,
        /// `b`.
        b: f64,
    },
    /// The same weight for everyone.
    Fixed {
        /// The weight.
        value: f64,
    },
}

impl WeightDistribution {
    /// Parses `uniform`, `beta:A,B` (both positive) or a number in `[0, 1]`.
    ///
    /// ```
    /// use trustaware::sim::person::WeightDistribution;
    /// assert_eq!(WeightDistribution::parse("beta:2,5"), Ok(WeightDistribution::Beta { a: 2.0, b: 5.0 }));
    /// assert_eq!(WeightDistribution::parse("0.3"), Ok(WeightDistribution::Fixed { value: 0.3 }));
    /// assert!(WeightDistribution::parse("beta:0,1").is_err());
    /// assert!(WeightDistribution::parse("1.5").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if t == "uniform" {
            return Ok(WeightDistribution::Uniform);
        }
        if let Some(ab) = t.strip_prefix("beta:") {
            let nums: Vec<Option<f64>> = ab.split(',').map(|x| x.trim().parse().ok()).collect();
            return match nums.as_slice() {
                [Some(a), Some(b)] if *a > 0.0 && *b > 0.0 && a.is_finite() && b.is_finite() => {
                    Ok(WeightDistribution::Beta { a: *a, b: *b })
                }
                _ => Err(format!(
                    "`{t}`: beta needs two positive numbers, `beta:A,B`"
                )),
            };
        }
        match t.parse::<f64>() {
            Ok(value) => {
                check_range("health weight", value, 0.0, 1.0).map_err(|e| e.message())?;
                Ok(WeightDistribution::Fixed { value })
            }
            Err(_) => Err(format!(
                "`{t}` is not `uniform`, `beta:A,B` or a number in [0, 1]"
            )),
        }
    }

    /// The distribution as [`WeightDistribution::parse`] reads it.
    ///
    /// ```
    /// use trustaware::sim::person::WeightDistribution;
    /// for t in ["uniform", "beta:2,5", "0.3"] {
    ///     assert_eq!(WeightDistribution::parse(t).unwrap().text(), t);
    /// }
    /// ```
    pub fn text(self) -> String {
        match self {
            WeightDistribution::Uniform => "uniform".into(),
            WeightDistribution::Beta { a, b } => format!("beta:{a},{b}"),
            WeightDistribution::Fixed { value } => value.to_string(),
        }
    }

    /// One weight.
    pub fn draw<R: Rng + ?Sized>(self, rng: &mut R) -> f64 {
        match self {
            WeightDistribution::Uniform => rng.random::<f64>(),
            // Parameters are checked positive and finite by `parse`.
            WeightDistribution::Beta { a, b } => Beta::new(a, b).map_or(0.5, |d| d.sample(rng)),
            WeightDistribution::Fixed { value } => value,
        }
    }
}

/// The population simulated people are drawn from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PersonModel<'a> {
    /// The trust parameters people are drawn from, uniformly; `None`: the 45 fitted
    /// participants.
    pub members: Option<&'a [TrustParams]>,
    /// The people's true health weights.
    pub health_weight: WeightDistribution,
    /// Half-width of the uniform noise on the reported preference (`[0, 1]`).
    pub preference_noise: f64,
    /// What fraction of the trust they learned in one mission they carry into the next
    /// (`[0, 1]`, [`crate::trust::TrustParams::carried`]).
    pub trust_memory: f64,
}

impl Default for PersonModel<'_> {
    /// The study page's simulated participant (and the pilot's defaults): one of the 45 fitted
    /// participants, a uniform weight, [`super::PREFERENCE_NOISE`], [`super::TRUST_MEMORY`].
    fn default() -> Self {
        PersonModel {
            members: None,
            health_weight: WeightDistribution::Uniform,
            preference_noise: super::PREFERENCE_NOISE,
            trust_memory: super::TRUST_MEMORY,
        }
    }
}

/// One simulated participant: participant `index` of seed `seed`.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedPerson {
    seed: u64,
    index: usize,
    /// Their `theta`.
    pub params: TrustParams,
    /// Their true health weight.
    pub health_weight: f64,
    /// The preference (`[0, 1]`, on the slider's positions) they report before each mission.
    pub reported_preferences: [f64; 3],
    /// The fraction of a mission's learned trust they carry into the next.
    pub trust_memory: f64,
}

impl SimulatedPerson {
    /// Participant `index` of seed `seed`, drawn from `model` (their stream 0).
    pub fn draw(seed: u64, index: usize, model: &PersonModel) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(seed, index, 0));
        let params = match model.members {
            Some(members) => draw_from(members, &mut rng),
            None => ParticipantGroup::All.draw(&mut rng),
        };
        let w = model.health_weight.draw(&mut rng);
        let reported_preferences =
            [0; 3].map(|_| reported_preference(w, rng.random::<f64>(), model.preference_noise));
        SimulatedPerson {
            seed,
            index,
            params,
            health_weight: w,
            reported_preferences,
            trust_memory: model.trust_memory,
        }
    }

    /// This person's human for mission `slot` (deciding and judging with `costs`, the study's
    /// decision costs), and the random stream it chooses, takes its time and rates from.
    ///
    /// `previous` is the human of the mission played before, if any: a mission after the
    /// first starts from the trust that human ended with, carried with the person's
    /// [`SimulatedPerson::trust_memory`] ([`crate::trust::TrustParams::carried`]). The first
    /// mission and the practice start afresh at the prior, whatever came before: the practice
    /// is played apart (skipping it changes nothing in the missions).
    pub fn human(
        &self,
        slot: MissionSlot,
        costs: Costs,
        previous: Option<&SimulatedHuman>,
    ) -> Result<(SimulatedHuman, ChaCha8Rng), FieldError> {
        let stream = match slot {
            MissionSlot::Practice => 1,
            MissionSlot::Position(k) => 2 + u64::from(k),
        };
        let rng = ChaCha8Rng::seed_from_u64(stream_seed(self.seed, self.index, stream));
        let mut human = SimulatedHuman::new(self.params, self.health_weight, costs)?;
        if let (MissionSlot::Position(1..), Some(previous)) = (slot, previous) {
            human.remember(previous, self.trust_memory)?;
        }
        Ok((human, rng))
    }

    /// The fresh site seed of mission `position` (what a study that fixes no seed plays).
    pub fn mission_seed(&self, position: u32) -> u64 {
        stream_seed(self.seed, self.index, 5 + u64::from(position))
    }
}

/// The seed of participant `index`'s stream `stream`, below 2^53.
fn stream_seed(seed: u64, index: usize, stream: u64) -> u64 {
    mix_seed(seed, &[index as u64, stream]) >> 11
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reward::Action;

    /// The person is a function of (seed, index): drawn twice, the same; another index or seed,
    /// another stream. Their reports lie within the noise of their weight (half a slider step
    /// of rounding), and each mission's human and site seed has a stream of its own.
    #[test]
    fn a_person_is_their_seed_and_index() {
        let model = PersonModel::default();
        let p = SimulatedPerson::draw(7, 0, &model);
        assert_eq!(p, SimulatedPerson::draw(7, 0, &model));
        assert!(ParticipantGroup::All.members().contains(&p.params));
        for r in p.reported_preferences {
            assert!((r - p.health_weight).abs() <= 0.05 + 0.005 + 1e-12, "{r}");
        }
        let others = [
            SimulatedPerson::draw(7, 1, &model),
            SimulatedPerson::draw(8, 0, &model),
        ];
        assert!(others.iter().all(|o| o.health_weight != p.health_weight));
        let seeds: Vec<u64> = (0..3).map(|k| p.mission_seed(k)).collect();
        assert!(seeds[0] != seeds[1] && seeds[1] != seeds[2] && seeds[0] < 1 << 53);
        let mut practice = p
            .human(MissionSlot::Practice, Costs::default(), None)
            .unwrap()
            .1;
        let mut first = p
            .human(MissionSlot::Position(0), Costs::default(), None)
            .unwrap()
            .1;
        assert_ne!(practice.random::<u64>(), first.random::<u64>());
    }

    /// A population's members and a fixed weight are what the person is drawn from.
    #[test]
    fn a_person_comes_from_the_model() {
        let members = [ParticipantGroup::Oscillator.members()[2]];
        let model = PersonModel {
            members: Some(&members),
            health_weight: WeightDistribution::Fixed { value: 0.3 },
            preference_noise: 0.0,
            trust_memory: 0.0,
        };
        let p = SimulatedPerson::draw(1, 4, &model);
        assert_eq!((p.params, p.health_weight), (members[0], 0.3));
        assert_eq!(p.reported_preferences, [0.3; 3]);
    }

    /// A mission after the first starts from the last one's end, carried by the memory; the
    /// first mission and the practice start at the prior whatever came before, and memory 0
    /// is a fresh start everywhere.
    #[test]
    fn trust_carries_into_the_next_mission_only() {
        let costs = Costs::default();
        for memory in [0.0, 0.4, 1.0] {
            let model = PersonModel {
                trust_memory: memory,
                ..PersonModel::default()
            };
            let p = SimulatedPerson::draw(3, 2, &model);
            let (mut first, _) = p.human(MissionSlot::Position(0), costs, None).unwrap();
            for (success, threat) in [(Action::Use, true), (Action::NotUse, true)] {
                first.experience(success, threat, 0.9);
            }
            let end = first.trust();
            let prior = p.params.state_after(0, 0);
            assert_ne!(end, prior);
            let (second, _) = p
                .human(MissionSlot::Position(1), costs, Some(&first))
                .unwrap();
            let want = p.params.carried(end, memory);
            assert_eq!(second.trust(), want);
            assert!(
                (second.trust().alpha - (prior.alpha + memory * (end.alpha - prior.alpha))).abs()
                    < 1e-12
            );
            for slot in [MissionSlot::Practice, MissionSlot::Position(0)] {
                let (fresh, _) = p.human(slot, costs, Some(&first)).unwrap();
                assert_eq!(fresh.trust(), prior, "{slot:?}");
            }
        }
    }
}
