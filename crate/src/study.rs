//! The user study's design: the counterbalanced mission orders, and the study config's mission,
//! practice and agent settings turned into [`Mission`]s. The study page (through the wasm
//! module), the collector and the analysis use these, so the orders and the missions a
//! participant plays have one definition.
//!
//! ```
//! use trustaware::study::{LATIN_SQUARE, MissionSlot, StudyMissions};
//! let study: StudyMissions = serde_json::from_str(
//!     r#"{"mission": {"num_sites": 40, "threats_per_mission": 23},
//!         "practice": {"num_sites": 3, "threats": 1, "seed": 9, "strategy": "non-learner"},
//!         "agent": {"robot_health_weight": 0.7}}"#,
//! ).unwrap();
//! study.validate().unwrap();
//! let m = study.mission(MissionSlot::Position(0), LATIN_SQUARE[1][0], 42).unwrap();
//! assert_eq!(m.sites().len(), 40);
//! assert_eq!(m.sites().iter().filter(|s| s.threat).count(), 23);
//! // The agent's costs default to the mission's health loss and robot time (5 and 15).
//! assert_eq!(m.agent().config().costs.time, 15.0);
//! ```

use crate::error::{FieldError, check_range};
use crate::estimate::{FitBounds, FitOptions};
use crate::mission::{Mission, MissionConfig, MissionSnapshot};
use crate::reward::{Costs, PerformanceRule};
use crate::strategy::{AgentConfig, Strategy};
use crate::threat::{DroneSensor, ThreatSchedule, generate_sites};
use crate::trust::TrustParams;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The 3x3 Latin square of mission orders (each strategy once per row and once per position):
/// the rows participants are assigned to, balanced across a study.
pub const LATIN_SQUARE: [[Strategy; 3]; 3] = [
    [
        Strategy::NonLearner,
        Strategy::NonAdaptive,
        Strategy::Adaptive,
    ],
    [
        Strategy::NonAdaptive,
        Strategy::Adaptive,
        Strategy::NonLearner,
    ],
    [
        Strategy::Adaptive,
        Strategy::NonLearner,
        Strategy::NonAdaptive,
    ],
];

/// The study's design as the page reads it: the strategy names and the Latin square.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct StudyDesign {
    /// The three strategies.
    pub strategies: [Strategy; 3],
    /// The three counterbalanced mission orders.
    pub latin_square: [[Strategy; 3]; 3],
}

impl StudyDesign {
    /// The design of this study.
    pub fn get() -> Self {
        StudyDesign {
            strategies: Strategy::ALL,
            latin_square: LATIN_SQUARE,
        }
    }
}

/// The order a participant gets when no endpoint assigns one: a Latin-square row from a hash
/// of their id (31-multiplier string hash over the first UTF-16 unit of each character,
/// wrapping at 32 bits), so the same id always gets the same row.
///
/// ```
/// use trustaware::study::{LATIN_SQUARE, fallback_order};
/// assert_eq!(fallback_order("a"), LATIN_SQUARE[97 % 3]);
/// ```
pub fn fallback_order(participant_id: &str) -> [Strategy; 3] {
    let mut h: u32 = 0;
    for ch in participant_id.chars() {
        let mut unit = [0u16; 2];
        let first = ch.encode_utf16(&mut unit)[0];
        h = h.wrapping_mul(31).wrapping_add(u32::from(first));
    }
    LATIN_SQUARE[(h % 3) as usize]
}

fn default_num_sites() -> u32 {
    40
}
fn default_threats() -> u32 {
    23
}
fn default_time_limit() -> f64 {
    1500.0
}
fn default_playback() -> f64 {
    0.1
}

/// The study config's `mission` object: the three missions' length, threats, clock and costs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct MissionSettings {
    /// Sites per mission (default 40).
    #[serde(default = "default_num_sites")]
    pub num_sites: u32,
    /// Threats per mission, placed in a seeded random order (default 23).
    #[serde(default = "default_threats")]
    pub threats_per_mission: u32,
    /// The mission clock in seconds (default 1500: 25 minutes).
    #[serde(default = "default_time_limit")]
    pub time_limit_s: f64,
    /// Health at the start (default 100).
    #[serde(default = "MissionConfig::default_initial_health")]
    pub initial_health: f64,
    /// Health lost to a threat met without the robot (default 5).
    #[serde(default = "MissionConfig::default_health_loss")]
    pub health_loss: f64,
    /// Mission seconds a search takes (default 20).
    #[serde(default = "MissionConfig::default_search_time")]
    pub search_time_s: f64,
    /// Extra mission seconds to deploy the robot (default 15).
    #[serde(default = "MissionConfig::default_rarv_time")]
    pub rarv_deploy_s: f64,
    /// Real seconds of the search animation per mission second (default 0.1); display only.
    #[serde(default = "default_playback")]
    pub search_playback: f64,
    /// One seed per mission position, or `None` for a fresh seed per participant.
    #[serde(default)]
    #[cfg_attr(
        not(target_arch = "wasm32"),
        ts(type = "[number, number, number] | null")
    )]
    pub seeds: Option<[u64; 3]>,
}

/// The study config's `practice` object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct PracticeSettings {
    /// Practice sites (0: no practice).
    pub num_sites: u32,
    /// Threats among them.
    pub threats: u32,
    /// The practice's seed (the same practice for everyone).
    #[cfg_attr(not(target_arch = "wasm32"), ts(type = "number"))]
    pub seed: u64,
    /// The agent of the practice.
    pub strategy: Strategy,
}

/// The study config's `agent` object: every [`AgentConfig`] field but those the study sets
/// per mission (`strategy`, `num_sites`, `threat_prior`). `costs` defaults to the mission's
/// health loss and robot deployment time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct AgentSettings {
    /// `w^r_h`.
    pub robot_health_weight: f64,
    /// See [`AgentConfig::kappa`].
    #[serde(default)]
    pub kappa: Option<f64>,
    /// See [`AgentConfig::discount`].
    #[serde(default)]
    pub discount: Option<f64>,
    /// See [`AgentConfig::costs`]; default: `{health: mission.health_loss, time:
    /// mission.rarv_deploy_s}`.
    #[serde(default)]
    pub costs: Option<Costs>,
    /// See [`AgentConfig::grid_step`].
    #[serde(default)]
    pub grid_step: Option<f64>,
    /// See [`AgentConfig::health_weight_prior`].
    #[serde(default)]
    pub health_weight_prior: Option<Vec<f64>>,
    /// See [`AgentConfig::initial_trust`].
    #[serde(default)]
    pub initial_trust: Option<TrustParams>,
    /// See [`AgentConfig::fit_bounds`].
    #[serde(default)]
    pub fit_bounds: Option<FitBounds>,
    /// See [`AgentConfig::fit_options`].
    #[serde(default)]
    pub fit_options: Option<FitOptions>,
    /// See [`AgentConfig::performance_rule`].
    #[serde(default)]
    pub performance_rule: Option<PerformanceRule>,
}

/// Which mission of a session.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum MissionSlot {
    /// The practice before the missions.
    Practice,
    /// The mission at this position (0-based).
    Position(u32),
}

/// The missions of a study: its config's `mission`, `practice` and `agent` objects.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct StudyMissions {
    /// The three missions.
    pub mission: MissionSettings,
    /// The practice.
    pub practice: PracticeSettings,
    /// The agent.
    pub agent: AgentSettings,
}

impl StudyMissions {
    /// Checks every field (paths as in the study config: `mission.num_sites`,
    /// `agent.fit_bounds.ws`), including the agent of every strategy.
    pub fn validate(&self) -> Result<(), FieldError> {
        let m = &self.mission;
        check_range("mission.num_sites", f64::from(m.num_sites), 1.0, 200.0)?;
        check_range(
            "mission.threats_per_mission",
            f64::from(m.threats_per_mission),
            0.0,
            f64::from(m.num_sites),
        )?;
        check_range("mission.time_limit_s", m.time_limit_s, 10.0, 86_400.0)?;
        check_range("mission.initial_health", m.initial_health, 1.0, 1e6)?;
        check_range("mission.health_loss", m.health_loss, 0.0, m.initial_health)?;
        check_range("mission.search_time_s", m.search_time_s, 0.0, 3600.0)?;
        check_range("mission.rarv_deploy_s", m.rarv_deploy_s, 0.0, 3600.0)?;
        check_range("mission.search_playback", m.search_playback, 0.0, 1.0)?;
        if let Some(seeds) = m.seeds {
            for (i, s) in seeds.iter().enumerate() {
                check_range(
                    &format!("mission.seeds[{i}]"),
                    *s as f64,
                    0.0,
                    9_007_199_254_740_991.0,
                )?;
            }
        }
        let p = &self.practice;
        check_range("practice.num_sites", f64::from(p.num_sites), 0.0, 20.0)?;
        check_range(
            "practice.threats",
            f64::from(p.threats),
            0.0,
            f64::from(p.num_sites),
        )?;
        check_range("practice.seed", p.seed as f64, 0.0, 9_007_199_254_740_991.0)?;
        for strategy in Strategy::ALL {
            self.agent_config(MissionSlot::Position(0), strategy)
                .validate()
                .map_err(|e| e.within("agent"))?;
        }
        Ok(())
    }

    /// The costs a simulated participant judges outcomes with: the mission's own health loss
    /// and robot deployment time (what the person sees), whatever the agent assumes.
    pub fn human_costs(&self) -> Costs {
        Costs {
            health: self.mission.health_loss,
            time: self.mission.rarv_deploy_s,
        }
    }

    /// The mission rules (health, clock, costs) every mission of the study plays by.
    pub fn rules(&self) -> MissionConfig {
        let m = &self.mission;
        MissionConfig {
            initial_health: m.initial_health,
            health_loss: m.health_loss,
            search_time_s: m.search_time_s,
            rarv_time_s: m.rarv_deploy_s,
            time_limit_s: Some(m.time_limit_s),
        }
    }

    fn shape(&self, slot: MissionSlot) -> (u32, u32) {
        match slot {
            MissionSlot::Practice => (self.practice.num_sites, self.practice.threats),
            MissionSlot::Position(_) => (self.mission.num_sites, self.mission.threats_per_mission),
        }
    }

    /// The agent of `strategy` in `slot`: the study's settings, the mission's length and its
    /// share of threats as the prior.
    pub fn agent_config(&self, slot: MissionSlot, strategy: Strategy) -> AgentConfig {
        let (num_sites, threats) = self.shape(slot);
        let a = &self.agent;
        let mut c = AgentConfig::new(
            strategy,
            num_sites as usize,
            a.robot_health_weight,
            ThreatSchedule::Fixed {
                count: threats as usize,
            }
            .prior(num_sites as usize),
        );
        c.costs = a.costs.unwrap_or(Costs {
            health: self.mission.health_loss,
            time: self.mission.rarv_deploy_s,
        });
        if let Some(v) = a.kappa {
            c.kappa = v;
        }
        if let Some(v) = a.discount {
            c.discount = v;
        }
        if let Some(v) = a.grid_step {
            c.grid_step = v;
        }
        if let Some(v) = &a.health_weight_prior {
            c.health_weight_prior = Some(v.clone());
        }
        if let Some(v) = a.initial_trust {
            c.initial_trust = v;
        }
        if let Some(v) = a.fit_bounds {
            c.fit_bounds = v;
        }
        if let Some(v) = a.fit_options {
            c.fit_options = v;
        }
        if let Some(v) = a.performance_rule {
            c.performance_rule = v;
        }
        c
    }

    /// The seed of the mission in `slot`: the practice's, the study's for the position, or
    /// `fresh` (a participant's own random seed) when the study gives none.
    pub fn seed(&self, slot: MissionSlot, fresh: u64) -> u64 {
        match (slot, self.mission.seeds) {
            (MissionSlot::Practice, _) => self.practice.seed,
            (MissionSlot::Position(i), Some(seeds)) => seeds[(i as usize).min(2)],
            (MissionSlot::Position(_), None) => fresh,
        }
    }

    /// The mission in `slot` played with `strategy` over the sites drawn from `seed` (exactly
    /// the configured number of threats in a seeded order, readings from the drone's sensor).
    pub fn mission(
        &self,
        slot: MissionSlot,
        strategy: Strategy,
        seed: u64,
    ) -> Result<Mission, FieldError> {
        let (num_sites, threats) = self.shape(slot);
        if num_sites == 0 {
            return Err(FieldError::new(
                "practice.num_sites",
                "is 0: the study has no practice",
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let sites = generate_sites(
            ThreatSchedule::Fixed {
                count: threats as usize,
            },
            num_sites as usize,
            &DroneSensor::default(),
            &mut rng,
        )
        .map_err(|e| FieldError::new("mission.threats_per_mission", e.to_string()))?;
        let position = match slot {
            MissionSlot::Practice => None,
            MissionSlot::Position(i) => Some(i),
        };
        Mission::new(
            position,
            seed,
            self.rules(),
            self.agent_config(slot, strategy),
            sites,
        )
    }
}

impl StudyMissions {
    /// The mission a [`MissionSnapshot`] was taken of: made again from its slot, strategy and
    /// seed, its log replayed. The error names the first step the rules refuse (`log[3]`).
    pub fn restore(&self, snapshot: &MissionSnapshot) -> Result<Mission, FieldError> {
        let slot = match snapshot.mission {
            None => MissionSlot::Practice,
            Some(p) if p < 3 => MissionSlot::Position(p),
            Some(p) => {
                return Err(FieldError::new(
                    "mission",
                    format!("must be 0, 1 or 2 (or null for the practice), got {p}"),
                ));
            }
        };
        let mut mission = self.mission(slot, snapshot.strategy, snapshot.seed)?;
        mission.replay(&snapshot.log).map_err(|e| match e {
            crate::mission::MissionError::Input(f) => f,
            other => FieldError::new("log", other.to_string()),
        })?;
        Ok(mission)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_square_is_one() {
        for i in 0..3 {
            for s in Strategy::ALL {
                assert_eq!(LATIN_SQUARE[i].iter().filter(|x| **x == s).count(), 1);
                assert_eq!(LATIN_SQUARE.iter().filter(|r| r[i] == s).count(), 1);
            }
        }
    }

    /// The hash by hand: "ab" = 97 * 31 + 98 = 3105, 3105 % 3 = 0; a character outside the
    /// BMP counts its first UTF-16 unit (U+1F600 -> 0xD83D = 55357, 55357 % 3 = 1).
    #[test]
    fn fallback_order_by_hand() {
        assert_eq!(fallback_order("ab"), LATIN_SQUARE[0]);
        assert_eq!(fallback_order("\u{1F600}"), LATIN_SQUARE[1]);
        assert_eq!(fallback_order(""), LATIN_SQUARE[0]);
    }

    fn study() -> StudyMissions {
        serde_json::from_str(
            r#"{"mission": {"num_sites": 10, "threats_per_mission": 4, "seeds": [1, 2, 3]},
                "practice": {"num_sites": 2, "threats": 1, "seed": 5, "strategy": "adaptive"},
                "agent": {"robot_health_weight": 0.5, "kappa": 0.3}}"#,
        )
        .unwrap()
    }

    #[test]
    fn settings_errors_name_the_study_field() {
        let mut s = study();
        s.mission.threats_per_mission = 11;
        assert_eq!(
            s.validate().unwrap_err().field,
            "mission.threats_per_mission"
        );
        let mut s = study();
        s.agent.kappa = Some(-1.0);
        assert_eq!(s.validate().unwrap_err().field, "agent.kappa");
        let e = serde_json::from_str::<StudyMissions>(
            r#"{"mission": {"num_site": 3}, "practice": {"num_sites": 0, "threats": 0,
                "seed": 0, "strategy": "adaptive"}, "agent": {"robot_health_weight": 0.5}}"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("unknown field `num_site`"), "{e}");
    }

    #[test]
    fn missions_follow_the_settings() {
        let s = study();
        s.validate().unwrap();
        assert_eq!(s.seed(MissionSlot::Position(2), 99), 3);
        assert_eq!(s.seed(MissionSlot::Practice, 99), 5);
        let practice = s
            .mission(MissionSlot::Practice, Strategy::Adaptive, 5)
            .unwrap();
        assert_eq!(practice.sites().len(), 2);
        let m = s
            .mission(MissionSlot::Position(1), Strategy::NonLearner, 2)
            .unwrap();
        assert_eq!(m.sites().iter().filter(|x| x.threat).count(), 4);
        let c = m.agent().config();
        assert_eq!((c.kappa, c.threat_prior, c.costs.health), (0.3, 0.4, 5.0));
        // The same seed gives the same sites.
        let again = s
            .mission(MissionSlot::Position(1), Strategy::Adaptive, 2)
            .unwrap();
        assert_eq!(m.sites(), again.sites());
    }
}
