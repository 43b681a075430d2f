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
//! // The agent's costs default to the score's own scale: a threat costs 5 of 100 health (5
//! // points), the robot 15 s of the 1,500 s clock (1 point), kept at the paper's magnitude
//! // H + C = 20, so the agent's break-even health weight is the score's, 1/6.
//! let costs = m.agent().config().costs;
//! assert!((costs.health - 50.0 / 3.0).abs() < 1e-12 && (costs.time - 10.0 / 3.0).abs() < 1e-12);
//! assert!((study.scale().score - 1.0 / 6.0).abs() < 1e-12);
//! ```

use crate::analysis::{health_left_pct, mission_performance};
use crate::error::{FieldError, check_range};
use crate::estimate::{FitBounds, FitOptions};
use crate::mission::{Mission, MissionConfig, MissionSnapshot};
use crate::reward::{Costs, PerformanceRule};
use crate::strategy::{AgentConfig, Strategy};
use crate::threat::{
    DroneSensor, PAPER_CONCENTRATION, SensorParams, ThreatBelief, ThreatSchedule, generate_sites,
};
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

/// The Latin-square row the next participant gets, from how many participations each row has
/// so far: the fewest, ties to the lowest row. The collector assigns rows by it, and an
/// in-silico pilot ([`crate::sim::pilot`]) does, so a pilot's sessions are balanced as a real
/// study's are.
///
/// ```
/// use trustaware::study::least_used_row;
/// assert_eq!(least_used_row([0, 0, 0]), 0);
/// assert_eq!(least_used_row([2, 1, 1]), 1);
/// ```
pub fn least_used_row(counts: [i64; 3]) -> usize {
    (0..3).min_by_key(|&r| (counts[r], r)).unwrap_or(0)
}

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
#[cfg_attr(trustaware_size_probe, allow(dead_code))]
fn default_concentration() -> f64 {
    PAPER_CONCENTRATION
}

/// The magnitude `H + C` the study's decision costs are kept at when they are derived from the
/// score (the paper's simulation costs, `H = C = 10`): the rationality `kappa` of the agent's
/// human model (0.2) and of the simulated person (1) were set for costs of this size, and costs
/// enter a choice only through `kappa` times a cost, so the study keeps the magnitude and takes
/// the score's ratio.
pub const DECISION_COST_SUM: f64 = 20.0;

/// Score costs kept at the magnitude [`DECISION_COST_SUM`] (their ratio unchanged; zero costs
/// stay zero): the decision costs of a study that sets none.
///
/// ```
/// use trustaware::reward::Costs;
/// use trustaware::study::on_decision_scale;
/// assert_eq!(on_decision_scale(Costs { health: 2.0, time: 2.0 }), Costs { health: 10.0, time: 10.0 });
/// ```
pub fn on_decision_scale(score: Costs) -> Costs {
    let sum = score.health + score.time;
    if sum > 0.0 {
        Costs {
            health: DECISION_COST_SUM * score.health / sum,
            time: DECISION_COST_SUM * score.time / sum,
        }
    } else {
        score
    }
}

/// `C / (H + C)`: the health weight at which deploying the robot at a threat costs exactly what
/// meeting it unprotected does; above it, protecting pays (0.5 when neither costs anything).
///
/// ```
/// use trustaware::reward::Costs;
/// use trustaware::study::break_even;
/// assert_eq!(break_even(Costs { health: 10.0, time: 10.0 }), 0.5);
/// assert!((break_even(Costs { health: 5.0, time: 1.0 }) - 1.0 / 6.0).abs() < 1e-15);
/// ```
pub fn break_even(costs: Costs) -> f64 {
    let sum = costs.health + costs.time;
    if sum > 0.0 { costs.time / sum } else { 0.5 }
}

/// The break-even health weights ([`break_even`]) of the score a participant is told and shown,
/// and of the costs the agent plans and judges with and the simulated person decides and judges
/// with (one number: both use [`StudyMissions::decision_costs`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct CostScale {
    /// The score's: its cost of a threat met unprotected and of the robot, in score points.
    pub score: f64,
    /// The agent's and the simulated person's.
    pub decisions: f64,
    /// The score's costs in points (at a full health or time weight).
    pub score_costs: Costs,
    /// The decision costs.
    pub decision_costs: Costs,
    /// Whether the config sets `agent.costs` itself.
    pub explicit: bool,
}

impl CostScale {
    /// Whether the two break-even weights differ (by more than rounding).
    pub fn disagrees(&self) -> bool {
        (self.score - self.decisions).abs() > 1e-9
    }
}

/// Something in a study config that is valid but works against the study: the field it
/// concerns and what it does, in plain words.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct StudyWarning {
    /// The field, by its path in the config (`agent.costs`).
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

/// Below this share of sites with a reading on the wrong side of 0.5, the drone is practically
/// never wrong and [`StudyMissions::warnings`] says so (the paper's drone: about 2e-6).
pub const DRONE_NEVER_WRONG_RATE: f64 = 1e-3;

/// `x` with at most three decimals, trailing zeros dropped (`0.167`, `10`, `1500`), written
/// with integer formatting only: `f64`'s own `Display` would add some 10 KB of float
/// formatting to the study's wasm module, which reads warnings through [`StudyMissions::warnings`].
///
/// ```
/// use trustaware::study::decimal;
/// assert_eq!(decimal(1.0 / 6.0), "0.167");
/// assert_eq!(decimal(1500.0), "1500");
/// assert_eq!(decimal(-2.5), "-2.5");
/// assert_eq!(decimal(f64::NAN), "NaN");
/// ```
pub fn decimal(x: f64) -> String {
    if !x.is_finite() || x.abs() >= 1e15 {
        return if x.is_nan() {
            "NaN".into()
        } else {
            "a huge number".into()
        };
    }
    let thousandths = (x * 1000.0).round() as i64;
    let sign = if thousandths < 0 { "-" } else { "" };
    let (whole, frac) = (thousandths.abs() / 1000, thousandths.abs() % 1000);
    if frac == 0 {
        return format!("{sign}{whole}");
    }
    let digits = format!("{frac:03}");
    format!("{sign}{whole}.{}", digits.trim_end_matches('0'))
}

/// What the mission clock does while the study's tab is hidden (the participant switched tabs
/// or windows, or minimised the browser). The engine's clock is charged only what the page
/// measures; this says what the page measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum HiddenTab {
    /// The deciding clock stops and a search's playback waits until the tab is shown again
    /// (the default: an online participant is interrupted in ways a lab participant is not).
    #[default]
    Pause,
    /// The clock runs on in real time, as if the participant were still looking.
    Run,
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
    /// What the clock does while the page is hidden (default `pause`).
    #[serde(default)]
    pub hidden_tab: HiddenTab,
    /// The spread of the drone's readings: the concentration `a + b` of `Beta(a, b)` over a
    /// threat (mode 0.9) and `Beta(b, a)` over a clear site (mode 0.1), in [2.5, 1000]; the
    /// lower, the more often a reading falls on the wrong side of 0.5 (default 32, the paper's
    /// `Beta(28, 4)`, practically never wrong).
    #[cfg_attr(not(trustaware_size_probe), serde(default = "default_concentration"))]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub drone_concentration: f64,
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
    /// See [`AgentConfig::threat_belief`]: `reading` (default) or `posterior`.
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub threat_belief: Option<ThreatBelief>,
}

/// The numbers a study's instructions and comprehension check state, from its settings (the
/// page fills their `{placeholders}` from this and nothing else, so the texts cannot disagree
/// with the missions played). Times are mission seconds unless named `_real_s`; derived values
/// are computed here, by the rules the engine plays by ([`StudyMissions::rules`],
/// [`mission_performance`]).
///
/// How a mission is scored (the `mission_summary` record's `performance`, computed by
/// [`mission_performance`]): `w * health_left_pct + (1 - w) * (100 - time_spent_pct)`, where
/// `w` is the participant's own answer on the preference slider before the mission (0 = only
/// time matters, 1 = only health), `health_left_pct` the health left as a percent of the
/// starting health (health never goes below 0) and `time_spent_pct` the clock used as a percent
/// of the limit (at most 100: a mission that runs out of time scores 0 on time). The
/// `example_*` fields work one case through that function.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct Briefing {
    /// Sites per mission.
    pub num_sites: u32,
    /// Sites in the practice.
    pub practice_sites: u32,
    /// The mission clock.
    pub time_limit_s: f64,
    /// The mission clock in minutes.
    pub time_limit_min: f64,
    /// Health at the start of a mission.
    pub initial_health: f64,
    /// Health lost to a threat met without the robot.
    pub health_loss: f64,
    /// `health_loss` as a percent of the starting health.
    pub health_loss_pct: f64,
    /// Mission seconds a search takes without the robot.
    pub search_time_s: f64,
    /// Extra mission seconds the robot adds to a search.
    pub rarv_deploy_s: f64,
    /// Mission seconds a search takes with the robot.
    pub search_with_rarv_s: f64,
    /// Real seconds a search without the robot plays on screen (`search_playback` applied).
    pub search_real_s: f64,
    /// Real seconds a search with the robot plays on screen.
    pub search_with_rarv_real_s: f64,
    /// The searches of every site without the robot.
    pub all_sites_without_rarv_s: f64,
    /// The same in minutes.
    pub all_sites_without_rarv_min: f64,
    /// The searches of every site with the robot.
    pub all_sites_with_rarv_s: f64,
    /// The same in minutes.
    pub all_sites_with_rarv_min: f64,
    /// The clock left for deciding if the robot is used at every site (negative: the clock
    /// runs out before the last site even with instant decisions).
    pub spare_with_rarv_s: f64,
    /// `spare_with_rarv_s` per site: the deciding time a site can take with the robot
    /// everywhere.
    pub spare_per_site_with_rarv_s: f64,
    /// The deciding time a site can take if the robot is never used.
    pub spare_per_site_without_rarv_s: f64,
    /// What the clock does while the page is hidden.
    pub hidden_tab: HiddenTab,
    /// The worked example: the preference slider at this value (0-100, `w` * 100)...
    pub example_preference: f64,
    /// ...two threats met without the robot: this much health left...
    pub example_health: f64,
    /// ...which is this percent of the starting health...
    pub example_health_pct: f64,
    /// ...and this much of the clock left at the end...
    pub example_time_left_s: f64,
    /// ...in minutes...
    pub example_time_left_min: f64,
    /// ...which is this percent of the clock...
    pub example_time_left_pct: f64,
    /// ...score this performance (0-100).
    pub example_score: f64,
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
        SensorParams::from_concentration(m.drone_concentration).map_err(|e| e.within("mission"))?;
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

    /// The score's costs in points of the 0-100 score at a full weight: a threat met
    /// unprotected costs `100 health_loss / initial_health` points of health, deploying the
    /// robot `100 rarv_deploy_s / time_limit_s` points of time (5 and 1 with 5 of 100 health and
    /// 15 of 1,500 s).
    pub fn score_costs(&self) -> Costs {
        let m = &self.mission;
        Costs {
            health: 100.0 * m.health_loss / m.initial_health,
            time: 100.0 * m.rarv_deploy_s / m.time_limit_s,
        }
    }

    /// The study's decision costs, one scale for the agent and the simulated person: the
    /// score's costs ([`StudyMissions::score_costs`]) kept at the magnitude
    /// [`DECISION_COST_SUM`], so their break-even health weight is the score's; or `agent.costs`
    /// when the config sets them (then [`StudyMissions::warnings`] says so if the scales
    /// differ). The agent assumes the person weighs these, and a simulated participant decides
    /// and judges with them, so a pilot's true and estimated health weights and the preference
    /// slider are on the score's scale.
    pub fn decision_costs(&self) -> Costs {
        self.agent
            .costs
            .unwrap_or_else(|| on_decision_scale(self.score_costs()))
    }

    /// The break-even health weights of the score and of the decisions ([`CostScale`]).
    pub fn scale(&self) -> CostScale {
        let (score_costs, decision_costs) = (self.score_costs(), self.decision_costs());
        CostScale {
            score: break_even(score_costs),
            decisions: break_even(decision_costs),
            score_costs,
            decision_costs,
            explicit: self.agent.costs.is_some(),
        }
    }

    /// The drone's reading distributions ([`MissionSettings::drone_concentration`]).
    pub fn sensor(&self) -> SensorParams {
        SensorParams::from_concentration(self.mission.drone_concentration).unwrap_or_default()
    }

    /// What in a valid config works against the study, in plain words: a decision scale set
    /// apart from the score's (each break-even weight named), and a drone that is practically
    /// never wrong (a reading on the wrong side of 0.5 at fewer than
    /// [`DRONE_NEVER_WRONG_RATE`] of sites). Computed from the settings alone, in microseconds:
    /// the study page lists them in the researcher's "Not ready to go live" flag, the cheap
    /// part of the design check (`trustaware check` adds what needs a simulation).
    pub fn warnings(&self) -> Vec<StudyWarning> {
        let mut out = Vec::new();
        let rate = self.sensor().wrong_side_rate();
        if rate < DRONE_NEVER_WRONG_RATE {
            let one_in = |r: f64| {
                if r > 0.0 {
                    format!("about 1 site in {}", (1.0 / r).round() as u64)
                } else {
                    "no site".to_string()
                }
            };
            let eight = SensorParams::from_concentration(8.0)
                .unwrap_or_default()
                .wrong_side_rate();
            out.push(StudyWarning {
                field: "mission.drone_concentration".into(),
                message: format!(
                    "the drone is practically never wrong: a reading falls on the wrong side of \
                     0.5 at {} (concentration {}), so instructions saying it can be wrong are \
                     not true in practice; lower mission.drone_concentration (8 gives {})",
                    one_in(rate),
                    decimal(self.mission.drone_concentration),
                    one_in(eight),
                ),
            });
        }
        let s = self.scale();
        if s.disagrees() {
            let m = &self.mission;
            out.push(StudyWarning {
                field: "agent.costs".into(),
                message: format!(
                    "agent.costs {{health: {}, time: {}}} put the break-even health weight of the \
                     agent and of the simulated participants at {}, but the score participants are \
                     told and shown breaks even at {} (a threat met without the RARV costs {} of \
                     {} health, {} points; deploying it costs {} of {} s, {} points): the agent \
                     would learn and judge by another scale than the one participants are scored \
                     on. Remove agent.costs to use the score's scale, or keep it on purpose and \
                     report it.",
                    decimal(s.decision_costs.health),
                    decimal(s.decision_costs.time),
                    decimal(s.decisions),
                    decimal(s.score),
                    decimal(m.health_loss),
                    decimal(m.initial_health),
                    decimal(s.score_costs.health),
                    decimal(m.rarv_deploy_s),
                    decimal(m.time_limit_s),
                    decimal(s.score_costs.time),
                ),
            });
        }
        out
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

    /// The numbers the instructions state ([`Briefing`]).
    pub fn briefing(&self) -> Briefing {
        let m = &self.mission;
        let n = f64::from(m.num_sites);
        let with_rarv = m.search_time_s + m.rarv_deploy_s;
        let all_without = n * m.search_time_s;
        let all_with = n * with_rarv;
        let spare_with = m.time_limit_s - all_with;
        let example_health = (m.initial_health - 2.0 * m.health_loss).max(0.0);
        let example_health_pct = health_left_pct(example_health, m.initial_health);
        let example_time_left_pct = 20.0;
        Briefing {
            num_sites: m.num_sites,
            practice_sites: self.practice.num_sites,
            time_limit_s: m.time_limit_s,
            time_limit_min: m.time_limit_s / 60.0,
            initial_health: m.initial_health,
            health_loss: m.health_loss,
            health_loss_pct: health_left_pct(m.health_loss, m.initial_health),
            search_time_s: m.search_time_s,
            rarv_deploy_s: m.rarv_deploy_s,
            search_with_rarv_s: with_rarv,
            search_real_s: m.search_time_s * m.search_playback,
            search_with_rarv_real_s: with_rarv * m.search_playback,
            all_sites_without_rarv_s: all_without,
            all_sites_without_rarv_min: all_without / 60.0,
            all_sites_with_rarv_s: all_with,
            all_sites_with_rarv_min: all_with / 60.0,
            spare_with_rarv_s: spare_with,
            spare_per_site_with_rarv_s: spare_with / n,
            spare_per_site_without_rarv_s: (m.time_limit_s - all_without) / n,
            hidden_tab: m.hidden_tab,
            example_preference: 50.0,
            example_health,
            example_health_pct,
            example_time_left_s: m.time_limit_s * example_time_left_pct / 100.0,
            example_time_left_min: m.time_limit_s * example_time_left_pct / 100.0 / 60.0,
            example_time_left_pct,
            example_score: mission_performance(
                0.5,
                example_health_pct,
                100.0 - example_time_left_pct,
            ),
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
        c.costs = self.decision_costs();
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
        if let Some(v) = a.threat_belief {
            c.threat_belief = v;
        }
        c.sensor = self.sensor();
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
            &DroneSensor::from_params(self.sensor())
                .map_err(|e| FieldError::new("mission.drone_concentration", e.to_string()))?,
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

    /// The default study's numbers by hand: 40 sites, 1500 s, 20 s per search, 15 s more with
    /// the robot, 5 of 100 health per unprotected threat, playback 0.1.
    #[test]
    fn briefing_by_hand() {
        let s: StudyMissions = serde_json::from_str(
            r#"{"mission": {}, "practice": {"num_sites": 3, "threats": 2, "seed": 1,
                "strategy": "non-learner"}, "agent": {"robot_health_weight": 0.7}}"#,
        )
        .unwrap();
        let b = s.briefing();
        assert_eq!((b.num_sites, b.practice_sites), (40, 3));
        assert_eq!((b.time_limit_s, b.time_limit_min), (1500.0, 25.0));
        assert_eq!((b.health_loss, b.health_loss_pct), (5.0, 5.0));
        assert_eq!((b.search_time_s, b.search_with_rarv_s), (20.0, 35.0));
        assert!((b.search_real_s - 2.0).abs() < 1e-12);
        assert!((b.search_with_rarv_real_s - 3.5).abs() < 1e-12);
        // 40 x 20 = 800 s; 40 x 35 = 1400 s, 100 s to spare: 2.5 s per site.
        assert_eq!(
            (b.all_sites_without_rarv_s, b.all_sites_with_rarv_s),
            (800.0, 1400.0)
        );
        assert!((b.all_sites_with_rarv_min - 70.0 / 3.0).abs() < 1e-12);
        assert_eq!(
            (b.spare_with_rarv_s, b.spare_per_site_with_rarv_s),
            (100.0, 2.5)
        );
        assert_eq!(b.spare_per_site_without_rarv_s, 17.5);
        assert_eq!(b.hidden_tab, HiddenTab::Pause);
        // Slider 50, 90 health of 100, 300 s (20%) of the clock left: 0.5 * 90 + 0.5 * 20 = 55.
        assert_eq!((b.example_health, b.example_health_pct), (90.0, 90.0));
        assert_eq!(
            (b.example_time_left_s, b.example_time_left_min),
            (300.0, 5.0)
        );
        assert_eq!(b.example_score, 55.0);
    }

    /// Another study's numbers follow its settings: 10 sites, 600 s, 30 + 30 s, 20 of 80
    /// health, a hidden tab running on; the robot everywhere overruns the clock.
    #[test]
    fn briefing_follows_the_settings() {
        let mut s = study();
        s.mission.time_limit_s = 600.0;
        s.mission.search_time_s = 30.0;
        s.mission.rarv_deploy_s = 30.0;
        s.mission.initial_health = 80.0;
        s.mission.health_loss = 20.0;
        s.mission.hidden_tab = HiddenTab::Run;
        let b = s.briefing();
        assert_eq!(
            (b.all_sites_without_rarv_s, b.all_sites_with_rarv_s),
            (300.0, 600.0)
        );
        assert_eq!(
            (b.spare_with_rarv_s, b.spare_per_site_without_rarv_s),
            (0.0, 30.0)
        );
        assert_eq!(b.health_loss_pct, 25.0);
        // 80 - 40 = 40 health, 50%: 0.5 * 50 + 0.5 * 20 = 35.
        assert_eq!((b.example_health_pct, b.example_score), (50.0, 35.0));
        assert_eq!(b.hidden_tab, HiddenTab::Run);
        let json = serde_json::to_value(&b).unwrap();
        assert_eq!(json["hidden_tab"], "run");
        let e = serde_json::from_str::<MissionSettings>(r#"{"hidden_tab": "stop"}"#).unwrap_err();
        assert!(e.to_string().contains("unknown variant `stop`"), "{e}");
    }

    /// The drone's warning: the paper's concentration (32, about 2e-6 on the wrong side) is
    /// practically never wrong and warned about, with its rate and concentration 8's in words;
    /// 8 (3.1%, about 1 site in 32) is not.
    #[test]
    fn a_drone_never_wrong_is_warned_about() {
        let mut s = study();
        s.mission.drone_concentration = 32.0;
        let rate = s.sensor().wrong_side_rate();
        assert!(rate > 1e-7 && rate < 1e-5, "{rate}");
        let w = s.warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].field, "mission.drone_concentration");
        let want = format!(
            "at about 1 site in {} (concentration 32)",
            (1.0 / rate).round()
        );
        assert!(
            w[0].message.contains(&want),
            "{} lacks {want}",
            w[0].message
        );
        assert!(
            w[0].message.contains("(8 gives about 1 site in 32)"),
            "{}",
            w[0].message
        );
        s.mission.drone_concentration = 8.0;
        assert!(s.warnings().is_empty());
    }

    /// One scale, by hand: 5 of 100 health is 5 points, 15 of 1,500 s is 1 point, so the score
    /// breaks even at 1/6; the decision costs keep that ratio at H + C = 20 (50/3 and 10/3).
    /// With 2 of 100 health and 30 of 1,500 s both cost 2 points: 10 and 10, break-even 0.5.
    /// A config's own `agent.costs` on another scale is kept, and warned about by name.
    #[test]
    fn one_cost_scale_by_hand() {
        // A drone that can be wrong, so that only the scale is warned about.
        let study = || {
            let mut s = study();
            s.mission.drone_concentration = 8.0;
            s
        };
        let mut s = study();
        let c = s.score_costs();
        assert!((c.health - 5.0).abs() < 1e-12 && (c.time - 1.0).abs() < 1e-12);
        let d = s.decision_costs();
        assert!((d.health - 50.0 / 3.0).abs() < 1e-12 && (d.time - 10.0 / 3.0).abs() < 1e-12);
        let scale = s.scale();
        assert!((scale.score - 1.0 / 6.0).abs() < 1e-12);
        assert!(!scale.disagrees() && !scale.explicit);
        assert!(s.warnings().is_empty());
        s.mission.health_loss = 2.0;
        s.mission.rarv_deploy_s = 30.0;
        let d = s.decision_costs();
        assert!((d.health - 10.0).abs() < 1e-12 && (d.time - 10.0).abs() < 1e-12);
        assert!((s.scale().score - 0.5).abs() < 1e-12);
        // Set apart on purpose: kept, and said in plain words with both break-even weights.
        let mut s = study();
        s.agent.costs = Some(Costs {
            health: 10.0,
            time: 10.0,
        });
        assert_eq!(s.decision_costs().health, 10.0);
        let w = s.warnings();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].field, "agent.costs");
        assert!(
            w[0].message.contains("at 0.5") && w[0].message.contains("breaks even at 0.167"),
            "{}",
            w[0].message
        );
        // Set apart but on the same scale: no warning.
        s.agent.costs = Some(Costs {
            health: 25.0,
            time: 5.0,
        });
        assert!(s.warnings().is_empty());
        // Neither costs anything: break-even 0.5 and no division by zero.
        let mut s = study();
        s.mission.health_loss = 0.0;
        s.mission.rarv_deploy_s = 0.0;
        assert_eq!(
            s.decision_costs(),
            Costs {
                health: 0.0,
                time: 0.0
            }
        );
        assert_eq!(s.scale().decisions, 0.5);
    }

    /// The drone's spread is a study setting: the sites' readings come from it, the agent is
    /// told it, and a bad one is refused naming the field.
    #[test]
    fn the_drone_follows_the_settings() {
        let mut s = study();
        s.mission.drone_concentration = 6.0;
        s.agent.threat_belief = Some(ThreatBelief::Posterior);
        s.validate().unwrap();
        let m = s
            .mission(MissionSlot::Position(0), Strategy::NonLearner, 1)
            .unwrap();
        let c = m.agent().config();
        assert_eq!(c.sensor, SensorParams::from_concentration(6.0).unwrap());
        assert_eq!(c.threat_belief, ThreatBelief::Posterior);
        // Wider readings than the paper's drone: over many sites some fall on the wrong side.
        let wrong = (0..40u64)
            .flat_map(|seed| {
                s.mission(MissionSlot::Position(0), Strategy::NonLearner, seed)
                    .unwrap()
                    .sites()
                    .to_vec()
            })
            .filter(|x| x.threat != (x.reading > 0.5))
            .count();
        assert!(wrong > 0);
        s.mission.drone_concentration = 1.0;
        assert_eq!(
            s.validate().unwrap_err().field,
            "mission.drone_concentration"
        );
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
        assert_eq!((c.kappa, c.threat_prior), (0.3, 0.4));
        assert_eq!(c.costs, s.decision_costs());
        assert_eq!(
            (c.threat_belief, c.sensor),
            (ThreatBelief::Reading, SensorParams::default())
        );
        // The same seed gives the same sites.
        let again = s
            .mission(MissionSlot::Position(1), Strategy::Adaptive, 2)
            .unwrap();
        assert_eq!(m.sites(), again.sites());
    }
}
