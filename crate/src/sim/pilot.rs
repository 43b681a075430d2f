//! The in-silico pilot: simulated participants played through a study's missions as the study
//! page plays them, written as the collector's JSON export (docs/study.md, "Piloting in
//! silico"; `trustaware pilot`).
//!
//! Everything a participant meets comes from the page's study config and the engine the page
//! drives: the missions of [`StudyMissions::mission`] (practice included), the seeds of
//! [`StudyMissions::seed`], the agent of [`StudyMissions::agent_config`], the Latin-square row
//! the collector would assign ([`least_used_row`]), or the config's fixed order; the records
//! are the engine's ([`Mission::begin`], [`Mission::rate`], [`Mission::summary`]) and pushed
//! in the page's order under the page's record kinds and event names.
//!
//! Each person is one simulated human across the session, as the page's `?simulate=1`
//! participant: a `theta` drawn from the 45 fitted participants and a true health weight drawn
//! from [`WeightDistribution`], both once; each mission a new [`SimulatedHuman`] with them
//! (fresh trust), deciding and judging with the study's decision costs; a reported preference
//! of the true weight plus uniform noise ([`reported_preference`]); ratings set on the page's
//! step-2 sliders ([`on_slider`]). Questionnaires, comprehension answers, breaks and paradata
//! are not simulated.
//!
//! Seeds: participant `i` draws everything from streams of [`mix_seed`]`(seed, [i, ...])`, so
//! the export is the same whatever order or thread the participants run in.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt};
use rand_distr::{Beta, Distribution};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::{
    ParticipantGroup, RatingNoise, SimulatedHuman, TRUST_SLIDER_STEP, mix_seed, on_slider,
    play_mission,
};
use crate::collector::{RecordRow, SessionRow};
use crate::error::{FieldError, check_range, deserialize_at};
use crate::mission::Mission;
use crate::record::{MissionSummary, RecordKind, SessionMeta, TrialRecord};
use crate::strategy::Strategy;
use crate::study::{
    AgentSettings, LATIN_SQUARE, MissionSettings, MissionSlot, PracticeSettings, StudyMissions,
    least_used_row,
};
use crate::trust::TrustParams;

/// How the study orders its three conditions (the page config's `conditions.counterbalance`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Counterbalance {
    /// The collector's Latin-square rows, balanced across participants.
    #[default]
    LatinSquare,
    /// Everyone plays `conditions.strategies` in that order.
    Fixed,
}

/// The page config's `conditions` object.
#[derive(Clone, Debug, PartialEq, Deserialize)]
struct Conditions {
    strategies: [Strategy; 3],
    #[serde(default)]
    counterbalance: Counterbalance,
}

/// The parts of the page's study config (`web/studies/*.json`) a pilot reads; the rest
/// (texts, questionnaires, endpoint) is ignored.
#[derive(Deserialize)]
struct PageConfig {
    study_id: String,
    mission: MissionSettings,
    practice: PracticeSettings,
    agent: AgentSettings,
    #[serde(default)]
    conditions: Option<Conditions>,
}

/// A study as a pilot plays it.
#[derive(Clone, Debug, PartialEq)]
pub struct PilotStudy {
    /// The config's `study_id`.
    pub study_id: String,
    /// Its missions, practice and agent.
    pub missions: StudyMissions,
    /// How it orders the conditions.
    pub counterbalance: Counterbalance,
    /// The fixed order (`conditions.strategies`), used with [`Counterbalance::Fixed`].
    pub fixed_order: [Strategy; 3],
}

impl PilotStudy {
    /// Reads the page's study config; the error names the field by its path in it
    /// (`mission.num_sites`, `agent.kappa`).
    pub fn parse(text: &str) -> Result<Self, FieldError> {
        let value: Value = serde_json::from_str(text)
            .map_err(|e| FieldError::new("", format!("invalid JSON: {e}")))?;
        let c: PageConfig = deserialize_at(&value, "")?;
        let missions = StudyMissions {
            mission: c.mission,
            practice: c.practice,
            agent: c.agent,
        };
        missions.validate()?;
        let conditions = c.conditions.unwrap_or(Conditions {
            strategies: Strategy::ALL,
            counterbalance: Counterbalance::LatinSquare,
        });
        if Strategy::ALL
            .iter()
            .any(|s| !conditions.strategies.contains(s))
        {
            return Err(FieldError::new(
                "conditions.strategies",
                "must be a permutation of non-learner, non-adaptive, adaptive",
            ));
        }
        Ok(PilotStudy {
            study_id: c.study_id,
            missions,
            counterbalance: conditions.counterbalance,
            fixed_order: conditions.strategies,
        })
    }

    /// The Latin-square row and mission order of each of `n` participants in arrival order:
    /// the row the collector would assign (every earlier participant completed), or the
    /// fixed order with the row it is in the square (0 if it is none).
    pub fn orders(&self, n: usize) -> Vec<(usize, [Strategy; 3])> {
        let mut counts = [0i64; 3];
        (0..n)
            .map(|_| match self.counterbalance {
                Counterbalance::LatinSquare => {
                    let row = least_used_row(counts);
                    counts[row] += 1;
                    (row, LATIN_SQUARE[row])
                }
                Counterbalance::Fixed => {
                    let row = LATIN_SQUARE.iter().position(|r| *r == self.fixed_order);
                    (row.unwrap_or(0), self.fixed_order)
                }
            })
            .collect()
    }
}

/// Where the simulated people's true health weights `w^h_h` come from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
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
    /// use trustaware::sim::pilot::WeightDistribution;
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

/// The reported preference (in `[0, 1]`, on the slider's 0-100 positions) of a person of true
/// weight `w`, with a uniform draw `u` in `[0, 1)` and noise of half-width `noise`: the page's
/// simulated participant's rule (`web/app/simulate.js`, `reportedPreference`).
///
/// ```
/// use trustaware::sim::pilot::reported_preference;
/// assert_eq!(reported_preference(0.5, 0.75, 0.05), 0.53); // 0.5 + 0.5 * 0.05 = 0.525 -> 53
/// assert_eq!(reported_preference(0.99, 0.99, 0.05), 1.0);
/// ```
pub fn reported_preference(w: f64, u: f64, noise: f64) -> f64 {
    (100.0 * (w + (2.0 * u - 1.0) * noise)).round().clamp(0.0, 100.0) / 100.0
}

/// What a pilot simulates besides the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PilotOptions {
    /// Simulated participants (at least 1).
    pub participants: usize,
    /// The master seed.
    pub seed: u64,
    /// The people's true health weights.
    pub health_weight: WeightDistribution,
    /// Half-width of the uniform noise on the reported preference (`[0, 1]`).
    pub preference_noise: f64,
}

impl PilotOptions {
    /// Checks the numbers; the error names the option (`participants`, `preference_noise`).
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.participants == 0 {
            return Err(FieldError::new("participants", "must be at least 1"));
        }
        check_range("participants", self.participants as f64, 1.0, 100_000.0)?;
        check_range("preference_noise", self.preference_noise, 0.0, 1.0)
    }
}

/// One simulated session: who the person was and the records the page would have sent.
#[derive(Clone, Debug, PartialEq)]
pub struct PilotSession {
    /// Arrival order, from 0.
    pub index: usize,
    /// The Latin-square row assigned.
    pub order_row: usize,
    /// The person's `theta`.
    pub params: TrustParams,
    /// The person's true health weight.
    pub health_weight: f64,
    /// The records, in `seq` order: kind and data.
    pub records: Vec<(RecordKind, Value)>,
}

/// The seed of participant `index`'s stream `stream` (0: the person, 1: the practice's human,
/// 2-4: the missions' humans, 5-7: the missions' fresh site seeds), below 2^53 so it is exact
/// as a JavaScript number.
fn stream_seed(seed: u64, index: usize, stream: u64) -> u64 {
    mix_seed(seed, &[index as u64, stream]) >> 11
}

fn data<T: Serialize>(value: &T) -> Value {
    serde_json::to_value(value).expect("records serialize")
}

/// An event record's data: `name` and the fields of `fields` (an object).
fn event(name: &str, fields: Value) -> Value {
    let mut e = json!({ "name": name });
    if let (Some(e), Value::Object(f)) = (e.as_object_mut(), fields) {
        e.extend(f);
    }
    e
}

/// Plays participant `index` (Latin-square row `row`, missions in `order`).
fn play_participant(
    study: &PilotStudy,
    options: &PilotOptions,
    index: usize,
    (row, order): (usize, [Strategy; 3]),
) -> Result<PilotSession, FieldError> {
    let s = &study.missions;
    let mut person = ChaCha8Rng::seed_from_u64(stream_seed(options.seed, index, 0));
    let params = ParticipantGroup::All.draw(&mut person);
    let w = options.health_weight.draw(&mut person);
    let mut records = vec![(
        RecordKind::SessionMeta,
        data(&SessionMeta {
            platform_ids: Default::default(),
            condition_order: order,
            config_hash: None,
            app_version: concat!("trustaware-pilot ", env!("CARGO_PKG_VERSION")).into(),
            user_agent: None,
            window: None,
            simulated: true,
            speed: None,
            hidden_tab: Some(s.mission.hidden_tab),
        }),
    )];
    let human = |stream: u64, reported: Option<f64>, records: &mut Vec<(RecordKind, Value)>| {
        records.push((
            RecordKind::Event,
            event(
                "simulated_participant",
                json!({"health_weight": w, "trust_params": params, "reported_preference": reported}),
            ),
        ));
        let rng = ChaCha8Rng::seed_from_u64(stream_seed(options.seed, index, stream));
        SimulatedHuman::new(params, w, s.decision_costs()).map(|h| (h, rng))
    };
    if s.practice.num_sites > 0 {
        let (mut h, mut rng) = human(1, None, &mut records)?;
        let mut m = s.mission(MissionSlot::Practice, s.practice.strategy, s.practice.seed)?;
        m.begin(None, None).map_err(engine)?;
        for trial in play(&mut m, &mut h, &mut rng)? {
            let mut t = data(&trial);
            t["mission"] = Value::Null;
            records.push((RecordKind::Event, event("practice_trial", t)));
        }
        let summary = m.summary().map_err(engine)?;
        records.push((
            RecordKind::Event,
            json!({"name": "practice_done", "sites": summary.sites, "time_spent_s": summary.elapsed_s}),
        ));
    }
    for (k, strategy) in order.into_iter().enumerate() {
        let slot = MissionSlot::Position(k as u32);
        let reported = reported_preference(w, person.random::<f64>(), options.preference_noise);
        let (mut h, mut rng) = human(2 + k as u64, Some(reported), &mut records)?;
        let seed = s.seed(slot, stream_seed(options.seed, index, 5 + k as u64));
        let mut m = s.mission(slot, strategy, seed)?;
        let initial = on_slider(h.rate(RatingNoise::Beta, &mut rng), TRUST_SLIDER_STEP);
        let start = m.begin(Some(reported), Some(initial)).map_err(engine)?;
        records.push((RecordKind::Event, event("mission_start", data(&start))));
        let trials: Vec<TrialRecord> = play(&mut m, &mut h, &mut rng)?;
        records.extend(trials.iter().map(|t| (RecordKind::Trial, data(t))));
        let summary: MissionSummary = m.summary().map_err(engine)?;
        records.push((RecordKind::MissionSummary, data(&summary)));
    }
    Ok(PilotSession {
        index,
        order_row: row,
        params,
        health_weight: w,
        records,
    })
}

/// The page's simulated participant at the sites: response times drawn and charged, ratings
/// on the trust slider.
fn play(
    m: &mut Mission,
    h: &mut SimulatedHuman,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<TrialRecord>, FieldError> {
    play_mission(m, h, true, RatingNoise::Beta, Some(TRUST_SLIDER_STEP), rng).map_err(engine)
}

fn engine(e: crate::mission::MissionError) -> FieldError {
    FieldError::new("mission", e.to_string())
}

/// Plays `options.participants` people through `study`, in parallel (rayon's current pool);
/// the sessions in arrival order, the same whatever the number of threads.
pub fn run(study: &PilotStudy, options: &PilotOptions) -> Result<Vec<PilotSession>, FieldError> {
    options.validate()?;
    study
        .orders(options.participants)
        .into_par_iter()
        .enumerate()
        .map(|(i, order)| play_participant(study, options, i, order))
        .collect()
}

/// The sessions as the collector stores them, for its JSON export
/// ([`crate::collector::write_json_sessions`]): participant `pilot-<i>` on platform `pilot`,
/// `simulated: true`, marked a pilot session and completed; every time stamp 0 (nothing was
/// received), so the file depends on the seed only.
pub fn session_rows(study: &PilotStudy, options: &PilotOptions, sessions: &[PilotSession]) -> Vec<SessionRow> {
    sessions
        .iter()
        .map(|p| {
            let id = format!("pilot-{:05}", p.index);
            let participant = json!({"id": id, "platform": "pilot", "simulated": true});
            SessionRow {
                id: format!("pilot-{}-{:05}", options.seed, p.index),
                study_id: study.study_id.clone(),
                platform: "pilot".into(),
                participant_id: id.clone(),
                participant: participant.to_string(),
                config_hash: None,
                client: None,
                order_row: p.order_row,
                created_ms: 0,
                last_seen_ms: 0,
                completed_ms: Some(0),
                acked_through: p.records.len() as i64 - 1,
                participant_key: id,
                attempt: 0,
                attempt_of: None,
                pilot: true,
                records: p
                    .records
                    .iter()
                    .enumerate()
                    .map(|(seq, (kind, data))| RecordRow {
                        seq: seq as i64,
                        kind: kind.name().into(),
                        data: data.to_string(),
                        extra: None,
                        received_ms: 0,
                    })
                    .collect(),
            }
        })
        .collect()
}
