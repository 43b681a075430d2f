//! The mission engine: one mission's whole state, from the first site to the summary.
//!
//! A [`Mission`] owns the site sequence (ground truth and drone readings, from its seed), the
//! agent, health (never below 0), the mission clock (search time, robot deployment time,
//! the time the participant spends deciding, the limit and how the mission ended), agreements
//! and ratings, and the site in play. It *produces* every record of the mission: each
//! [`TrialRecord`] and the [`MissionSummary`]. The study page asks it what to show
//! ([`Mission::view`]), tells it what the participant did and how long they took
//! ([`Mission::choose`], [`Mission::rate`]) and renders; simulations drive the same engine
//! ([`crate::sim::run_mission`]), so the same seed and the same choices give the same records
//! in the page and natively.
//!
//! The clock counts whole milliseconds, so the times in the records are exact decimals:
//!
//! ```
//! use trustaware::mission::{Mission, MissionConfig, MissionPhase};
//! use trustaware::reward::Action;
//! use trustaware::strategy::{AgentConfig, Strategy};
//! use trustaware::threat::Site;
//! let sites = vec![Site { threat: true, reading: 0.9 }, Site { threat: false, reading: 0.1 }];
//! let agent = AgentConfig::new(Strategy::NonLearner, 2, 0.5, 0.5);
//! let rules = MissionConfig { time_limit_s: Some(100.0), ..MissionConfig::default() };
//! let mut m = Mission::new(Some(0), 7, rules, agent, sites).unwrap();
//! m.begin(Some(0.5), Some(0.6)).unwrap();
//! m.decide().unwrap();
//! m.choose(Action::NotUse, 2_500.0, Some(2_500.0)).unwrap(); // 2.5 s to decide, no robot
//! let trial = m.rate(0.7).unwrap();
//! assert_eq!((trial.health_after, trial.time_before_s, trial.time_after_s), (95.0, 2.5, 22.5));
//! m.decide().unwrap();
//! m.choose(Action::Use, 1_000.0, None).unwrap();
//! let trial = m.rate(0.8).unwrap();
//! assert_eq!((trial.health_after, trial.time_after_s), (95.0, 58.5)); // 1 + 20 + 15 s more
//! assert_eq!(m.view().phase, MissionPhase::Ended);
//! assert_eq!(m.summary().unwrap().time_spent_pct, 58.5);
//! ```

use crate::analysis::{health_left_pct, health_scored_pct, mission_performance, time_spent_pct};
use crate::error::{FieldError, check_range};
use crate::record::{AgentBeliefsRecord, MissionEnd, MissionSummary, TrialRecord};
use crate::reward::Action;
use crate::strategy::{Agent, AgentConfig, AgentError, Outcome, Strategy};
use crate::threat::Site;
use serde::{Deserialize, Serialize};

/// The bookkeeping rules of a mission. The defaults are the user study's: 100 health, 5 lost
/// per unprotected threat, 20 s per search, 15 s more to deploy the robot; no clock limit
/// unless one is given (the paper's simulations have none, the study 25 minutes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct MissionConfig {
    /// Health at the start.
    #[serde(default = "MissionConfig::default_initial_health")]
    pub initial_health: f64,
    /// Health lost to a threat met without the robot.
    #[serde(default = "MissionConfig::default_health_loss")]
    pub health_loss: f64,
    /// Seconds a search takes without the robot.
    #[serde(default = "MissionConfig::default_search_time")]
    pub search_time_s: f64,
    /// Extra seconds to deploy the robot.
    #[serde(default = "MissionConfig::default_rarv_time")]
    pub rarv_time_s: f64,
    /// The mission clock's limit in seconds; `None`: no limit.
    #[serde(default)]
    pub time_limit_s: Option<f64>,
}

impl Default for MissionConfig {
    fn default() -> Self {
        MissionConfig {
            initial_health: MissionConfig::default_initial_health(),
            health_loss: MissionConfig::default_health_loss(),
            search_time_s: MissionConfig::default_search_time(),
            rarv_time_s: MissionConfig::default_rarv_time(),
            time_limit_s: None,
        }
    }
}

impl MissionConfig {
    /// The user study's starting health: 100.
    pub fn default_initial_health() -> f64 {
        100.0
    }
    /// The user study's health lost per unprotected threat: 5.
    pub fn default_health_loss() -> f64 {
        5.0
    }
    /// The user study's seconds per search: 20.
    pub fn default_search_time() -> f64 {
        20.0
    }
    /// The user study's extra seconds to deploy the robot: 15.
    pub fn default_rarv_time() -> f64 {
        15.0
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("initial_health", self.initial_health, 1e-9, 1e9)?;
        check_range("health_loss", self.health_loss, 0.0, 1e9)?;
        check_range("search_time_s", self.search_time_s, 0.0, 1e6)?;
        check_range("rarv_time_s", self.rarv_time_s, 0.0, 1e6)?;
        if let Some(t) = self.time_limit_s {
            check_range("time_limit_s", t, 1e-3, 1e7)?;
        }
        Ok(())
    }

    /// Mission milliseconds a search with `action` takes.
    pub fn search_ms(&self, action: Action) -> u64 {
        let s = match action {
            Action::NotUse => self.search_time_s,
            Action::Use => self.search_time_s + self.rarv_time_s,
        };
        seconds_to_ms(s)
    }

    fn limit_ms(&self) -> Option<u64> {
        self.time_limit_s.map(seconds_to_ms)
    }
}

/// Whole milliseconds of `seconds` (validated finite and non-negative before it gets here).
fn seconds_to_ms(seconds: f64) -> u64 {
    (seconds * 1000.0).round().max(0.0) as u64
}

fn ms_to_seconds(ms: u64) -> f64 {
    ms as f64 / 1000.0
}

/// Where a mission is in its protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum MissionPhase {
    /// Created; [`Mission::begin`] not called yet.
    Briefing,
    /// Between sites: the next call is [`Mission::decide`].
    Ready,
    /// A recommendation is shown; the participant chooses.
    Deciding,
    /// The search was made; the participant rates their trust.
    Rating,
    /// Over (by the sites or the clock); [`Mission::summary`] holds the measures.
    Ended,
}

/// What the participant chose at the site in play, and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct SiteOutcome {
    /// `a^h`.
    pub action: Action,
    /// Whether there was a threat (shown in the feedback).
    pub threat: bool,
    /// Whether `action` followed the recommendation.
    pub followed: bool,
    /// Health really lost (never more than there was).
    pub health_lost: f64,
    /// Mission seconds the search took.
    pub search_s: f64,
    /// Health before and after the site.
    pub health_before: f64,
    /// Health after the site.
    pub health_after: f64,
    /// Mission seconds on the clock when the choice was made (deciding included).
    pub time_before_s: f64,
    /// Mission seconds after the search.
    pub time_after_s: f64,
    /// Milliseconds from the recommendation being shown to the choice.
    pub response_time_ms: Option<f64>,
}

/// One past site, as the map shows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct SiteDone {
    /// Whether there was a threat.
    pub threat: bool,
    /// What the participant did.
    pub action: Action,
}

/// Everything the page shows of a mission now: one read-only answer to "what is on screen".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct MissionView {
    /// Where the mission is.
    pub phase: MissionPhase,
    /// The site in play (0-based; the last site once ended).
    pub site: u32,
    /// Sites in the mission.
    pub num_sites: u32,
    /// The drone's reading at the site in play (while deciding or rating).
    pub reading: Option<f64>,
    /// The agent's recommendation there (while deciding or rating).
    pub recommendation: Option<Action>,
    /// The choice and its cost (while rating).
    pub outcome: Option<SiteOutcome>,
    /// Health now.
    pub health: f64,
    /// Health at the start.
    pub initial_health: f64,
    /// Mission seconds on the clock (deciding at the site in play not included).
    pub elapsed_s: f64,
    /// Seconds left on the clock (`None` without a limit).
    pub time_left_s: Option<f64>,
    /// The clock's limit.
    pub time_limit_s: Option<f64>,
    /// Seconds a search takes without and with the robot.
    pub search_times_s: [f64; 2],
    /// How the mission ended, once it has.
    pub ended_by: Option<MissionEnd>,
}

/// What [`Mission::begin`] records: the `mission_start` event's data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct MissionStart {
    /// Position in the session (`None` for the practice).
    pub mission: Option<u32>,
    /// The agent's strategy.
    pub strategy: Strategy,
    /// The seed of the site sequence.
    #[cfg_attr(not(target_arch = "wasm32"), ts(type = "number"))]
    pub seed: u64,
    /// Sites in the mission.
    pub num_sites: u32,
    /// The preference reported before the mission, in `[0, 1]`.
    pub reported_health_weight: Option<f64>,
    /// The trust rating given before the first site, in `[0, 1]`.
    pub initial_trust_rating: Option<f64>,
}

/// A call out of the mission's protocol or a bad value; nothing changes when one is returned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MissionError {
    /// A call in the wrong phase.
    #[error("cannot {call} while the mission is {phase:?}")]
    Phase {
        /// The call.
        call: &'static str,
        /// The phase the mission is in.
        phase: MissionPhase,
    },
    /// A bad argument, naming it.
    #[error(transparent)]
    Input(#[from] FieldError),
    /// The agent refused (a bad rating, a protocol error).
    #[error(transparent)]
    Agent(#[from] AgentError),
}

/// A rating as the agent's Beta likelihood takes it: clamped into `[0.01, 0.99]`, since a
/// rating of exactly 0 or 1 has zero density. The records keep the rating as given.
pub fn agent_rating(rating: f64) -> f64 {
    rating.clamp(0.01, 0.99)
}

/// One call a mission accepted, as its log keeps it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
// Externally tagged (`"decide"`, `{"rate": {"rating": 0.7}}`): an internally tagged enum costs
// the wasm module about 15 KB more to read.
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MissionStep {
    /// [`Mission::begin`].
    Begin {
        /// The reported preference.
        reported_health_weight: Option<f64>,
        /// The rating before the first site.
        initial_trust_rating: Option<f64>,
    },
    /// [`Mission::decide`] (when it moved on).
    Decide,
    /// [`Mission::choose`].
    Choose {
        /// The action.
        action: Action,
        /// Mission milliseconds spent deciding.
        deciding_ms: f64,
        /// Milliseconds from the recommendation to the choice.
        response_time_ms: Option<f64>,
    },
    /// [`Mission::time_out`].
    TimeOut,
    /// [`Mission::rate`].
    Rate {
        /// The rating.
        rating: f64,
    },
}

/// What a mission is made of: which one, its seed and the calls it accepted. Replaying the log
/// on the same study's mission ([`crate::study::StudyMissions::restore`]) gives the same
/// mission bit for bit, the agent included, because the engine is deterministic; and a
/// snapshot edited in the browser's storage cannot make a mission the rules would not (a
/// rating out of range, health that did not drop, a clock that did not run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct MissionSnapshot {
    /// Position in the session (`None` for the practice).
    pub mission: Option<u32>,
    /// The agent's strategy.
    pub strategy: Strategy,
    /// The seed of the sites.
    #[cfg_attr(not(target_arch = "wasm32"), ts(type = "number"))]
    pub seed: u64,
    /// The calls, in order.
    pub log: Vec<MissionStep>,
}

/// One mission: see the module docs. [`Mission::snapshot`] and
/// [`crate::study::StudyMissions::restore`] store and restore it exactly.
#[derive(Clone, Debug, Serialize)]
pub struct Mission {
    position: Option<u32>,
    seed: u64,
    config: MissionConfig,
    sites: Vec<Site>,
    agent: Agent,
    phase: MissionPhase,
    site: u32,
    health: f64,
    clock_ms: u64,
    agreements: u32,
    ratings: Vec<f64>,
    history: Vec<SiteDone>,
    /// The choice at the site in play, while it is rated (the recommendation itself is the
    /// agent's pending one).
    outcome: Option<SiteOutcome>,
    reported_health_weight: Option<f64>,
    initial_trust_rating: Option<f64>,
    ended_by: Option<MissionEnd>,
    log: Vec<MissionStep>,
}

impl Mission {
    /// A mission at `position` in the session (`None`: the practice) over `sites`, made from
    /// `seed`, with the agent `agent` (its `num_sites` must be the number of sites).
    pub fn new(
        position: Option<u32>,
        seed: u64,
        config: MissionConfig,
        agent: AgentConfig,
        sites: Vec<Site>,
    ) -> Result<Mission, FieldError> {
        config.validate()?;
        if sites.is_empty() || sites.len() != agent.num_sites {
            return Err(FieldError::new(
                "sites",
                format!(
                    "must hold one site per agent site ({}), got {}",
                    agent.num_sites,
                    sites.len()
                ),
            ));
        }
        let agent = Agent::new(agent).map_err(|e| e.within("agent"))?;
        Ok(Mission {
            position,
            seed,
            health: config.initial_health,
            config,
            sites,
            agent,
            phase: MissionPhase::Briefing,
            site: 0,
            clock_ms: 0,
            agreements: 0,
            ratings: Vec::new(),
            history: Vec::new(),
            outcome: None,
            reported_health_weight: None,
            initial_trust_rating: None,
            ended_by: None,
            log: Vec::new(),
        })
    }

    /// The mission's snapshot: which mission, its seed and its log.
    pub fn snapshot(&self) -> MissionSnapshot {
        MissionSnapshot {
            mission: self.position,
            strategy: self.strategy(),
            seed: self.seed,
            log: self.log.clone(),
        }
    }

    /// Applies `steps` in order (a new mission made like the one that logged them).
    pub fn replay(&mut self, steps: &[MissionStep]) -> Result<(), MissionError> {
        for (i, step) in steps.iter().enumerate() {
            let applied = match *step {
                MissionStep::Begin {
                    reported_health_weight,
                    initial_trust_rating,
                } => self
                    .begin(reported_health_weight, initial_trust_rating)
                    .map(drop),
                MissionStep::Decide => self.decide().map(drop),
                MissionStep::Choose {
                    action,
                    deciding_ms,
                    response_time_ms,
                } => self.choose(action, deciding_ms, response_time_ms).map(drop),
                MissionStep::TimeOut => self.time_out().map(drop),
                MissionStep::Rate { rating } => self.rate(rating).map(drop),
            };
            applied.map_err(|e| match e {
                MissionError::Input(f) => MissionError::Input(f.within(&format!("log[{i}]"))),
                other => {
                    MissionError::Input(FieldError::new(format!("log[{i}]"), other.to_string()))
                }
            })?;
        }
        Ok(())
    }

    /// The agent's strategy.
    pub fn strategy(&self) -> Strategy {
        self.agent.config().strategy
    }

    /// The phase.
    pub fn phase(&self) -> MissionPhase {
        self.phase
    }

    /// The sites (ground truth and readings).
    pub fn sites(&self) -> &[Site] {
        &self.sites
    }

    /// The agent, as it is now.
    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    fn num_sites(&self) -> u32 {
        self.sites.len() as u32
    }

    fn expect(&self, call: &'static str, phase: MissionPhase) -> Result<(), MissionError> {
        if self.phase == phase {
            Ok(())
        } else {
            Err(MissionError::Phase {
                call,
                phase: self.phase,
            })
        }
    }

    /// Starts the mission with the preference the participant reported and their trust rating
    /// before the first site (both in `[0, 1]`; `None` for the practice, which asks neither).
    /// The initial rating is the agent's first trust observation. Returns the
    /// `mission_start` event's data.
    pub fn begin(
        &mut self,
        reported_health_weight: Option<f64>,
        initial_trust_rating: Option<f64>,
    ) -> Result<MissionStart, MissionError> {
        self.expect("begin", MissionPhase::Briefing)?;
        if let Some(w) = reported_health_weight {
            check_range("reported_health_weight", w, 0.0, 1.0)?;
        }
        if let Some(r) = initial_trust_rating {
            check_range("initial_trust_rating", r, 0.0, 1.0)?;
            self.agent.rate(agent_rating(r))?;
        }
        self.reported_health_weight = reported_health_weight;
        self.initial_trust_rating = initial_trust_rating;
        self.phase = MissionPhase::Ready;
        self.log.push(MissionStep::Begin {
            reported_health_weight,
            initial_trust_rating,
        });
        Ok(self.start_record())
    }

    /// The `mission_start` event's data (again, after a reload).
    pub fn start_record(&self) -> MissionStart {
        MissionStart {
            mission: self.position,
            strategy: self.strategy(),
            seed: self.seed,
            num_sites: self.num_sites(),
            reported_health_weight: self.reported_health_weight,
            initial_trust_rating: self.initial_trust_rating,
        }
    }

    /// Moves to the next site: the agent recommends for its reading. Idempotent while
    /// deciding. If the clock has already run out, the mission ends instead.
    pub fn decide(&mut self) -> Result<MissionView, MissionError> {
        if self.phase == MissionPhase::Deciding {
            return Ok(self.view());
        }
        self.expect("decide", MissionPhase::Ready)?;
        if self.time_left_ms().is_some_and(|left| left == 0) {
            self.end(MissionEnd::Clock);
            self.log.push(MissionStep::Decide);
            return Ok(self.view());
        }
        let site = self.sites[self.site as usize];
        self.agent.recommend(site.reading)?;
        self.phase = MissionPhase::Deciding;
        self.log.push(MissionStep::Decide);
        Ok(self.view())
    }

    /// Milliseconds left on the clock before deciding at the site in play.
    fn time_left_ms(&self) -> Option<u64> {
        self.config
            .limit_ms()
            .map(|l| l.saturating_sub(self.clock_ms))
    }

    /// Seconds left if the participant has been deciding for `deciding_ms` (for the page's
    /// running clock; `None` without a limit).
    pub fn time_left_s(&self, deciding_ms: f64) -> Option<f64> {
        let deciding = if deciding_ms.is_finite() && deciding_ms > 0.0 {
            deciding_ms.round() as u64
        } else {
            0
        };
        self.time_left_ms()
            .map(|l| ms_to_seconds(l.saturating_sub(deciding)))
    }

    /// The participant chose `action` after deciding for `deciding_ms` mission milliseconds
    /// (charged to the clock; rounded to whole ms), `response_time_ms` after the
    /// recommendation appeared (recorded). If deciding used up the clock, the mission ends by
    /// the clock instead, the choice not made.
    pub fn choose(
        &mut self,
        action: Action,
        deciding_ms: f64,
        response_time_ms: Option<f64>,
    ) -> Result<MissionView, MissionError> {
        self.expect("choose", MissionPhase::Deciding)?;
        check_range("deciding_ms", deciding_ms, 0.0, 1e10)?;
        if let Some(rt) = response_time_ms {
            check_range("response_time_ms", rt, 0.0, 1e10)?;
        }
        let deciding = deciding_ms.round() as u64;
        if self.time_left_ms().is_some_and(|left| deciding >= left) {
            return self.time_out();
        }
        let site = self.sites[self.site as usize];
        let recommendation = self
            .recommendation()
            .expect("deciding has a recommendation");
        let harmed = site.threat && action == Action::NotUse;
        let health_lost = if harmed {
            self.config.health_loss.min(self.health)
        } else {
            0.0
        };
        let before_ms = self.clock_ms + deciding;
        let after_ms = before_ms + self.config.search_ms(action);
        self.outcome = Some(SiteOutcome {
            action,
            threat: site.threat,
            followed: action == recommendation,
            health_lost,
            search_s: ms_to_seconds(after_ms - before_ms),
            health_before: self.health,
            health_after: self.health - health_lost,
            time_before_s: ms_to_seconds(before_ms),
            time_after_s: ms_to_seconds(after_ms),
            response_time_ms: response_time_ms.map(f64::round),
        });
        self.clock_ms = after_ms;
        self.health -= health_lost;
        self.phase = MissionPhase::Rating;
        self.log.push(MissionStep::Choose {
            action,
            deciding_ms,
            response_time_ms,
        });
        Ok(self.view())
    }

    /// The clock ran out while the participant was deciding: the mission ends by the clock,
    /// the clock stopped at its limit.
    pub fn time_out(&mut self) -> Result<MissionView, MissionError> {
        self.expect("time out", MissionPhase::Deciding)?;
        let Some(limit) = self.config.limit_ms() else {
            return Err(FieldError::new("time_limit_s", "the mission has no clock limit").into());
        };
        self.clock_ms = self.clock_ms.max(limit);
        self.end(MissionEnd::Clock);
        self.log.push(MissionStep::TimeOut);
        Ok(self.view())
    }

    /// The trust rating after the search, in `[0, 1]` (the slider's 0-100 over 100): the agent
    /// learns from the outcome and the rating, and the site's record is made. The mission
    /// then ends if this was the last site or the clock has run out.
    pub fn rate(&mut self, rating: f64) -> Result<TrialRecord, MissionError> {
        self.expect("rate", MissionPhase::Rating)?;
        check_range("rating", rating, 0.0, 1.0)?;
        let outcome = self.outcome.clone().expect("rating has an outcome");
        let rec = self
            .agent
            .pending()
            .expect("rating has a recommendation")
            .clone();
        // What the agent believed when it recommended: nothing changes it until it observes.
        let beliefs = AgentBeliefsRecord::new(&rec, &self.agent.beliefs());
        self.agent.observe(
            Outcome {
                action: outcome.action,
                threat: outcome.threat,
            },
            Some(agent_rating(rating)),
        )?;
        self.outcome = None;
        let trial = TrialRecord {
            mission: self.position.unwrap_or(0),
            strategy: self.strategy(),
            site: self.site,
            reading: self.sites[self.site as usize].reading,
            threat: outcome.threat,
            recommendation: rec.recommendation,
            action: outcome.action,
            followed: outcome.followed,
            health_before: outcome.health_before,
            health_after: outcome.health_after,
            time_before_s: outcome.time_before_s,
            time_after_s: outcome.time_after_s,
            response_time_ms: outcome.response_time_ms,
            trust_rating: Some(rating),
            agent: beliefs,
        };
        if outcome.followed {
            self.agreements += 1;
        }
        self.ratings.push(rating);
        self.history.push(SiteDone {
            threat: outcome.threat,
            action: outcome.action,
        });
        self.site += 1;
        self.phase = MissionPhase::Ready;
        self.log.push(MissionStep::Rate { rating });
        if self.site == self.num_sites() {
            self.end(MissionEnd::Sites);
        } else if self.time_left_ms().is_some_and(|left| left == 0) {
            self.end(MissionEnd::Clock);
        }
        Ok(trial)
    }

    /// The recommendation at the site in play (while deciding or rating).
    fn recommendation(&self) -> Option<Action> {
        match self.phase {
            MissionPhase::Deciding | MissionPhase::Rating => {
                self.agent.pending().map(|r| r.recommendation)
            }
            _ => None,
        }
    }

    fn end(&mut self, by: MissionEnd) {
        self.phase = MissionPhase::Ended;
        self.ended_by = Some(by);
    }

    /// The sites played so far, as the map shows them (after a reload). Not part of
    /// [`Mission::view`], which every call returns: a copy of the whole history at every site
    /// made the native simulations 1.7 times slower.
    pub fn history(&self) -> &[SiteDone] {
        &self.history
    }

    /// What the page shows now.
    pub fn view(&self) -> MissionView {
        let recommendation = self.recommendation();
        let in_play = recommendation.map(|_| self.sites[self.site as usize]);
        MissionView {
            phase: self.phase,
            site: self.site.min(self.num_sites() - 1),
            num_sites: self.num_sites(),
            reading: in_play.map(|s| s.reading),
            recommendation,
            outcome: self.outcome.clone(),
            health: self.health,
            initial_health: self.config.initial_health,
            elapsed_s: ms_to_seconds(self.clock_ms),
            time_left_s: self.time_left_ms().map(ms_to_seconds),
            time_limit_s: self.config.time_limit_s,
            search_times_s: [
                ms_to_seconds(self.config.search_ms(Action::NotUse)),
                ms_to_seconds(self.config.search_ms(Action::Use)),
            ],
            ended_by: self.ended_by,
        }
    }

    /// The mission's measures, once it has ended: the `mission_summary` record. A mission
    /// without a clock limit reports its time against the time it took (0% without sites).
    /// The score counts each site the clock left unsearched as a threat met without the robot
    /// ([`health_scored_pct`]), so running out of time never scores better than finishing.
    pub fn summary(&self) -> Result<MissionSummary, MissionError> {
        self.expect("summarize", MissionPhase::Ended)?;
        let elapsed_s = ms_to_seconds(self.clock_ms);
        let health_pct = health_left_pct(self.health, self.config.initial_health);
        let unsearched = self.num_sites() - self.site;
        let scored_pct = health_scored_pct(
            self.health,
            self.config.initial_health,
            unsearched,
            self.config.health_loss,
        );
        let agent = self.agent.config();
        let time_pct = self
            .config
            .time_limit_s
            .map_or(0.0, |l| time_spent_pct(elapsed_s, l));
        let w = self.reported_health_weight.unwrap_or(0.0);
        let n = self.ratings.len();
        Ok(MissionSummary {
            mission: self.position.unwrap_or(0),
            strategy: self.strategy(),
            reported_health_weight: w,
            average_trust: (n > 0).then(|| self.ratings.iter().sum::<f64>() / n as f64),
            end_trust: self.ratings.last().copied(),
            agreements: self.agreements,
            sites: self.site,
            health_left_pct: health_pct,
            time_spent_pct: time_pct,
            performance: mission_performance(w, scored_pct, time_pct),
            initial_health: Some(self.config.initial_health),
            time_limit_s: self.config.time_limit_s,
            initial_trust_rating: self.initial_trust_rating,
            elapsed_s: Some(elapsed_s),
            ended_by: self.ended_by,
            num_sites: Some(self.num_sites()),
            health_loss: Some(self.config.health_loss),
            health_scored_pct: Some(scored_pct),
            decision_costs: Some(agent.costs),
            drone_concentration: Some(agent.sensor.threat.0 + agent.sensor.threat.1),
            threat_belief: Some(agent.threat_belief),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sites(n: usize) -> Vec<Site> {
        (0..n)
            .map(|i| Site {
                threat: i % 2 == 0,
                reading: if i % 2 == 0 { 0.9 } else { 0.1 },
            })
            .collect()
    }

    fn mission(n: usize, limit: Option<f64>) -> Mission {
        let config = MissionConfig {
            time_limit_s: limit,
            ..MissionConfig::default()
        };
        let agent = AgentConfig::new(Strategy::Adaptive, n, 0.5, 0.5);
        let mut m = Mission::new(Some(1), 3, config, agent, sites(n)).unwrap();
        m.begin(Some(0.8), Some(0.5)).unwrap();
        m
    }

    /// Health never goes below 0; the loss recorded is the loss really suffered.
    #[test]
    fn health_floors_at_zero() {
        let config = MissionConfig {
            initial_health: 12.0,
            health_loss: 5.0,
            ..MissionConfig::default()
        };
        let n = 8;
        let all_threats = vec![
            Site {
                threat: true,
                reading: 0.9
            };
            n
        ];
        let agent = AgentConfig::new(Strategy::NonLearner, n, 0.5, 0.5);
        let mut m = Mission::new(None, 1, config, agent, all_threats).unwrap();
        m.begin(None, None).unwrap();
        let mut lost = vec![];
        for _ in 0..n {
            m.decide().unwrap();
            let v = m.choose(Action::NotUse, 0.0, None).unwrap();
            lost.push(v.outcome.unwrap().health_lost);
            let t = m.rate(0.5).unwrap();
            assert!(t.health_after >= 0.0);
        }
        assert_eq!(lost, [5.0, 5.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let s = m.summary().unwrap();
        assert_eq!(
            (s.health_left_pct, s.ended_by),
            (0.0, Some(MissionEnd::Sites))
        );
    }

    /// The clock: deciding is charged; a choice that comes after the limit ends the mission by
    /// the clock with the clock at its limit, and a search that runs past the limit ends it
    /// after the rating. Hand-computed: limit 50 s, search 20 s, robot 15 s.
    #[test]
    fn the_clock_ends_a_mission() {
        let mut m = mission(5, Some(50.0));
        m.decide().unwrap();
        m.choose(Action::Use, 4_000.0, None).unwrap(); // 4 + 35 = 39 s
        m.rate(0.5).unwrap();
        assert_eq!(m.view().time_left_s, Some(11.0));
        m.decide().unwrap();
        assert_eq!(m.time_left_s(1_500.0), Some(9.5));
        let v = m.choose(Action::NotUse, 11_000.0, None).unwrap(); // deciding used it up
        assert_eq!(
            (v.phase, v.ended_by),
            (MissionPhase::Ended, Some(MissionEnd::Clock))
        );
        let s = m.summary().unwrap();
        assert_eq!(
            (s.sites, s.elapsed_s, s.time_spent_pct),
            (1, Some(50.0), 100.0)
        );

        let mut m = mission(5, Some(50.0));
        m.decide().unwrap();
        m.choose(Action::NotUse, 10_000.0, None).unwrap(); // 30 s
        m.rate(0.5).unwrap();
        m.decide().unwrap();
        m.choose(Action::Use, 0.0, None).unwrap(); // 65 s: past the limit
        m.rate(0.5).unwrap();
        let s = m.summary().unwrap();
        assert_eq!((s.sites, s.ended_by), (2, Some(MissionEnd::Clock)));
        assert_eq!((s.elapsed_s, s.time_spent_pct), (Some(65.0), 100.0));
    }

    /// Running out of time never pays: over random plays (choices and deciding times), a
    /// mission the clock ends scores at most what the same choices carried on to the last site
    /// score against the same clock, and strictly less whenever a site it left unsearched would
    /// have cost no health. Each unsearched site is charged a threat's health loss.
    #[test]
    fn the_clock_ending_a_mission_never_scores_better() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let n = 12;
        let limit = 200.0;
        let mut strict = 0;
        for _ in 0..300 {
            let sites: Vec<Site> = (0..n)
                .map(|_| Site {
                    threat: rng.random::<f64>() < 0.6,
                    reading: 0.5,
                })
                .collect();
            let plays: Vec<(Action, f64)> = (0..n)
                .map(|_| {
                    let a = if rng.random::<bool>() {
                        Action::Use
                    } else {
                        Action::NotUse
                    };
                    (a, rng.random_range(0.0..8_000.0))
                })
                .collect();
            let w = rng.random::<f64>();
            let run = |time_limit_s: Option<f64>| {
                let config = MissionConfig {
                    time_limit_s,
                    ..MissionConfig::default()
                };
                let agent = AgentConfig::new(Strategy::NonLearner, n, 0.5, 0.5);
                let mut m = Mission::new(Some(0), 1, config, agent, sites.clone()).unwrap();
                m.begin(Some(w), None).unwrap();
                for &(action, deciding) in &plays {
                    if m.decide().unwrap().phase == MissionPhase::Ended {
                        break;
                    }
                    if m.choose(action, deciding, None).unwrap().phase == MissionPhase::Ended {
                        break;
                    }
                    m.rate(0.5).unwrap();
                    if m.view().phase == MissionPhase::Ended {
                        break;
                    }
                }
                m
            };
            let clocked = run(Some(limit));
            let s = clocked.summary().unwrap();
            if s.ended_by != Some(MissionEnd::Clock) || s.sites == n as u32 {
                continue;
            }
            let full = run(None);
            let f = full.summary().unwrap();
            assert_eq!(f.sites, n as u32);
            // The carried-on play scored against the same clock.
            let carried = mission_performance(
                w,
                f.health_left_pct,
                time_spent_pct(f.elapsed_s.unwrap(), limit),
            );
            assert!(
                s.performance <= carried + 1e-9,
                "{} > {carried}",
                s.performance
            );
            let skipped = &sites[s.sites as usize..];
            let skipped_plays = &plays[s.sites as usize..];
            let any_free = skipped
                .iter()
                .zip(skipped_plays)
                .any(|(site, (a, _))| !(site.threat && *a == Action::NotUse));
            if any_free && w > 0.0 && s.health_scored_pct.unwrap() < f.health_left_pct {
                assert!(s.performance < carried, "{} !< {carried}", s.performance);
                strict += 1;
            }
        }
        assert!(
            strict > 50,
            "only {strict} clock-ended plays compared strictly"
        );
    }

    /// The summary's measures, by hand: w = 0.8, 2 threats met unprotected (-10 health), 90 s
    /// of a 1000 s clock: 0.8 * 90 + 0.2 * (100 - 9) = 90.2.
    #[test]
    fn summary_by_hand() {
        let mut m = mission(4, Some(1000.0));
        for (action, rating) in [(Action::NotUse, 0.2), (Action::NotUse, 0.4)]
            .into_iter()
            .cycle()
            .take(4)
        {
            m.decide().unwrap();
            m.choose(action, 2_500.0, Some(2_500.0)).unwrap();
            m.rate(rating).unwrap();
        }
        let s = m.summary().unwrap();
        assert_eq!(s.health_left_pct, 90.0);
        assert_eq!(s.elapsed_s, Some(90.0));
        assert!((s.time_spent_pct - 9.0).abs() < 1e-12);
        assert!((s.performance - 90.2).abs() < 1e-9, "{}", s.performance);
        assert!((s.average_trust.unwrap() - 0.3).abs() < 1e-12);
        assert_eq!((s.end_trust, s.sites), (Some(0.4), 4));
        assert_eq!(s.initial_trust_rating, Some(0.5));
    }

    /// Out-of-protocol calls and bad values change nothing.
    #[test]
    fn protocol_errors_change_nothing() {
        let mut m = mission(3, Some(100.0));
        assert!(matches!(
            m.rate(0.5),
            Err(MissionError::Phase {
                phase: MissionPhase::Ready,
                ..
            })
        ));
        m.decide().unwrap();
        let before = serde_json::to_string(&m).unwrap();
        assert!(m.choose(Action::Use, -1.0, None).is_err());
        assert!(m.choose(Action::Use, f64::NAN, None).is_err());
        assert!(m.begin(None, None).is_err());
        assert_eq!(serde_json::to_string(&m).unwrap(), before);
        m.choose(Action::Use, 0.0, None).unwrap();
        let before = serde_json::to_string(&m).unwrap();
        assert!(m.rate(1.5).is_err());
        assert!(m.decide().is_err());
        assert_eq!(serde_json::to_string(&m).unwrap(), before);
    }

    /// A snapshot mid-site restores, by replaying its log, to a mission that continues
    /// exactly; a log that breaks the rules does not restore.
    #[test]
    fn snapshot_replays_exactly() {
        let mut a = mission(6, Some(1000.0));
        a.decide().unwrap();
        a.choose(Action::Use, 1234.0, Some(1234.0)).unwrap();
        let snap: MissionSnapshot =
            serde_json::from_str(&serde_json::to_string(&a.snapshot()).unwrap()).unwrap();
        let fresh = || {
            let config = MissionConfig {
                time_limit_s: Some(1000.0),
                ..MissionConfig::default()
            };
            let agent = AgentConfig::new(Strategy::Adaptive, 6, 0.5, 0.5);
            Mission::new(Some(1), 3, config, agent, sites(6)).unwrap()
        };
        let mut b = fresh();
        b.replay(&snap.log).unwrap();
        assert_eq!(
            serde_json::to_value(&a).unwrap(),
            serde_json::to_value(&b).unwrap()
        );
        let ta = a.rate(0.61).unwrap();
        let tb = b.rate(0.61).unwrap();
        assert_eq!(ta, tb);
        for m in [&mut a, &mut b] {
            m.decide().unwrap();
        }
        assert_eq!(a.view(), b.view());
        // An edited log: a rating out of range, a choice before the recommendation.
        let mut bad = snap.log.clone();
        bad.push(MissionStep::Rate { rating: 7.0 });
        assert_eq!(
            fresh().replay(&bad).unwrap_err().to_string(),
            "invalid `log[3].rating`: must be a number in [0, 1], got 7"
        );
        let bad = [snap.log[0].clone(), snap.log[2].clone()];
        let e = fresh().replay(&bad).unwrap_err().to_string();
        assert!(e.contains("log[1]") && e.contains("cannot choose"), "{e}");
    }
}
