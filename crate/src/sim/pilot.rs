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
//! Each person is the page's `?simulate=1` participant: [`SimulatedPerson`] (the one home of
//! the person's draws: `theta`, true health weight from [`WeightDistribution`], reported
//! preferences, each mission's human and fresh site seed, all from streams of the seed and the
//! arrival index, so the export is the same whatever order or thread the participants run in).
//! Each mission a new [`SimulatedHuman`] of that person (fresh trust), deciding and judging
//! with the study's decision costs; ratings set on the page's step-2 sliders ([`on_slider`]).
//! Questionnaires, comprehension answers, breaks and paradata are not simulated.

use rand::rngs::ChaCha8Rng;
#[cfg(not(target_arch = "wasm32"))]
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::sync::Arc;

pub use super::person::WeightDistribution;
use super::person::{PersonModel, SimulatedPerson};
use super::{RatingNoise, SimulatedHuman, TRUST_SLIDER_STEP, on_slider, play_mission};
#[cfg(not(target_arch = "wasm32"))]
use crate::collector::{RecordRow, SessionRow};
use crate::error::{FieldError, check_range, deserialize_at};
use crate::mission::{Mission, MissionStart};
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
    #[serde(default)]
    trust_rating: TrustRating,
    /// The study's hypotheses ([`crate::hypothesis`]), as written.
    #[serde(default)]
    hypotheses: Option<Vec<String>>,
}

/// The page config's `trust_rating` object, as far as a pilot plays it.
#[derive(Default, Deserialize)]
struct TrustRating {
    /// `false`: no rating before each mission (the paper's way); absent or `true`: one.
    pre_mission: Option<bool>,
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
    /// Whether each mission starts with a trust rating given to the agent
    /// (`trust_rating.pre_mission`, default true), as the page asks it.
    pub pre_mission_rating: bool,
    /// The config's `hypotheses` (`None`: it declares none; the paper's then apply).
    pub hypotheses: Option<Vec<crate::hypothesis::Hypothesis>>,
    /// The config text's hash as the page sends it (`sha256:<hex>`, the collector's
    /// [`crate::collector::sha256`]), so that a pilot's sessions carry it as the page's do
    /// (`trustaware fit` checks it); `None` in wasm, which has no SHA-256.
    pub config_hash: Option<String>,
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
        let hypotheses = c
            .hypotheses
            .map(|h| crate::hypothesis::parse_list("hypotheses", &h))
            .transpose()?;
        #[cfg(not(target_arch = "wasm32"))]
        let config_hash = Some(crate::collector::sha256(text));
        #[cfg(target_arch = "wasm32")]
        let config_hash = None;
        Ok(PilotStudy {
            hypotheses,
            config_hash,
            study_id: c.study_id,
            missions,
            counterbalance: conditions.counterbalance,
            fixed_order: conditions.strategies,
            pre_mission_rating: c.trust_rating.pre_mission != Some(false),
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

/// What a pilot simulates besides the study.
#[derive(Clone, Debug, PartialEq)]
pub struct PilotOptions {
    /// Simulated participants (at least 1).
    pub participants: usize,
    /// The master seed.
    pub seed: u64,
    /// The people's true health weights.
    pub health_weight: WeightDistribution,
    /// Half-width of the uniform noise on the reported preference (`[0, 1]`).
    pub preference_noise: f64,
    /// The fraction of a mission's learned trust people carry into the next (`[0, 1]`,
    /// [`crate::trust::TrustParams::carried`]).
    pub trust_memory: f64,
    /// The trust parameters people are drawn from, uniformly (a population file's members,
    /// `trustaware fit`'s output); `None`: the 45 fitted participants.
    pub population: Option<Arc<[TrustParams]>>,
}

impl PilotOptions {
    /// Checks the numbers; the error names the option (`participants`, `preference_noise`).
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.participants == 0 {
            return Err(FieldError::new("participants", "must be at least 1"));
        }
        check_range("participants", self.participants as f64, 1.0, 100_000.0)?;
        if self.population.as_ref().is_some_and(|m| m.is_empty()) {
            return Err(FieldError::new("participants_file", "has no members"));
        }
        check_range("preference_noise", self.preference_noise, 0.0, 1.0)?;
        check_range("trust_memory", self.trust_memory, 0.0, 1.0)
    }

    /// Participant `index` ([`SimulatedPerson::draw`], the page's simulated participant's draws).
    pub fn person(&self, index: usize) -> SimulatedPerson {
        let model = PersonModel {
            members: self.population.as_deref(),
            health_weight: self.health_weight,
            preference_noise: self.preference_noise,
            trust_memory: self.trust_memory,
        };
        SimulatedPerson::draw(self.seed, index, &model)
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

/// One mission of a simulated person as the engine returned it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayedMission {
    /// The preference reported on the slider before it.
    pub reported_preference: f64,
    /// The engine's start (slot, strategy, seed, initial rating).
    pub start: MissionStart,
    /// Its trial records, in site order.
    pub trials: Vec<TrialRecord>,
    /// Its summary.
    pub summary: MissionSummary,
}

/// One simulated person's three missions (the practice apart), typed: what the export's
/// records are made from, and what a power analysis measures without serializing them.
#[derive(Clone, Debug, PartialEq)]
pub struct PlayedPerson {
    /// The person's `theta`.
    pub params: TrustParams,
    /// The person's true health weight.
    pub health_weight: f64,
    /// The missions in the order played.
    pub missions: Vec<PlayedMission>,
}

/// Plays participant `index`'s three missions in `order`. The practice is played apart
/// (`play_practice`) from its own streams, so skipping it changes nothing here.
pub fn play_person(
    study: &PilotStudy,
    options: &PilotOptions,
    index: usize,
    order: [Strategy; 3],
) -> Result<PlayedPerson, FieldError> {
    let s = &study.missions;
    let person = options.person(index);
    let mut missions = Vec::with_capacity(3);
    let mut previous = None;
    for (k, strategy) in order.into_iter().enumerate() {
        let position = k as u32;
        let slot = MissionSlot::Position(position);
        let reported = person.reported_preferences[k];
        let (mut h, mut rng) = person.human(slot, s.decision_costs(), previous.as_ref())?;
        let mut m = s.mission(slot, strategy, s.seed(slot, person.mission_seed(position)))?;
        // The page's initial slider, when it shows one (the first draw of the mission's human).
        let initial = study
            .pre_mission_rating
            .then(|| on_slider(h.rate(RatingNoise::Beta, &mut rng), TRUST_SLIDER_STEP));
        let start = m.begin(Some(reported), initial).map_err(engine)?;
        let trials = play(&mut m, &mut h, &mut rng)?;
        let summary = m.summary().map_err(engine)?;
        previous = Some(h);
        missions.push(PlayedMission {
            reported_preference: reported,
            start,
            trials,
            summary,
        });
    }
    Ok(PlayedPerson {
        params: person.params,
        health_weight: person.health_weight,
        missions,
    })
}

/// Participant `index`'s practice mission (`None` when the study has none): its trials and
/// summary.
fn play_practice(
    study: &PilotStudy,
    options: &PilotOptions,
    index: usize,
) -> Result<Option<(Vec<TrialRecord>, MissionSummary)>, FieldError> {
    let s = &study.missions;
    if s.practice.num_sites == 0 {
        return Ok(None);
    }
    let person = options.person(index);
    let (mut h, mut rng) = person.human(MissionSlot::Practice, s.decision_costs(), None)?;
    let mut m = s.mission(MissionSlot::Practice, s.practice.strategy, s.practice.seed)?;
    m.begin(None, None).map_err(engine)?;
    let trials = play(&mut m, &mut h, &mut rng)?;
    Ok(Some((trials, m.summary().map_err(engine)?)))
}

/// Plays participant `index` (Latin-square row `row`, missions in `order`) and writes the
/// records the page would have sent, in its order.
fn play_participant(
    study: &PilotStudy,
    options: &PilotOptions,
    index: usize,
    (row, order): (usize, [Strategy; 3]),
) -> Result<PilotSession, FieldError> {
    let played = play_person(study, options, index, order)?;
    let (params, w) = (played.params, played.health_weight);
    let practice = play_practice(study, options, index)?;
    let mut records = vec![(
        RecordKind::SessionMeta,
        data(&SessionMeta {
            platform_ids: Default::default(),
            condition_order: order,
            config_hash: study.config_hash.clone(),
            app_version: concat!("trustaware-pilot ", env!("CARGO_PKG_VERSION")).into(),
            user_agent: None,
            window: None,
            simulated: true,
            speed: None,
            hidden_tab: Some(study.missions.mission.hidden_tab),
        }),
    )];
    let person_event = |reported: Option<f64>| {
        (
            RecordKind::Event,
            event(
                "simulated_participant",
                json!({
                    "health_weight": w,
                    "trust_params": params,
                    "reported_preference": reported,
                    "trust_memory": options.trust_memory,
                }),
            ),
        )
    };
    if let Some((trials, summary)) = practice {
        records.push(person_event(None));
        for trial in trials {
            let mut t = data(&trial);
            t["mission"] = Value::Null;
            records.push((RecordKind::Event, event("practice_trial", t)));
        }
        records.push((
            RecordKind::Event,
            json!({"name": "practice_done", "sites": summary.sites, "time_spent_s": summary.elapsed_s}),
        ));
    }
    for m in &played.missions {
        records.push(person_event(Some(m.reported_preference)));
        records.push((RecordKind::Event, event("mission_start", data(&m.start))));
        records.extend(m.trials.iter().map(|t| (RecordKind::Trial, data(t))));
        records.push((RecordKind::MissionSummary, data(&m.summary)));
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

/// Plays `options.participants` people through `study`, natively in parallel (rayon's current
/// pool), in wasm one after another; the sessions in arrival order, the same whatever the
/// number of threads.
pub fn run(study: &PilotStudy, options: &PilotOptions) -> Result<Vec<PilotSession>, FieldError> {
    options.validate()?;
    let orders = study.orders(options.participants);
    #[cfg(not(target_arch = "wasm32"))]
    let orders = orders.into_par_iter();
    #[cfg(target_arch = "wasm32")]
    let orders = orders.into_iter();
    orders
        .enumerate()
        .map(|(i, order)| play_participant(study, options, i, order))
        .collect()
}

/// The sessions as the collector stores them, for its JSON export
/// ([`crate::collector::write_json_sessions`]): participant `pilot-<i>` on platform `pilot`,
/// `simulated: true`, marked a pilot session and completed; every time stamp 0 (nothing was
/// received), so the file depends on the seed only. Native only, as the collector.
#[cfg(not(target_arch = "wasm32"))]
pub fn session_rows(
    study: &PilotStudy,
    options: &PilotOptions,
    sessions: &[PilotSession],
) -> Vec<SessionRow> {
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
                config_hash: study.config_hash.clone(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reward::Action;
    use crate::sim::ParticipantGroup;
    use rand::SeedableRng;

    const DEFAULT: &str = include_str!("../../../web/studies/default.json");

    fn study() -> PilotStudy {
        PilotStudy::parse(DEFAULT).unwrap()
    }

    fn options(n: usize, health_weight: WeightDistribution) -> PilotOptions {
        PilotOptions {
            participants: n,
            seed: 3,
            health_weight,
            preference_noise: 0.05,
            trust_memory: 0.0,
            population: None,
        }
    }

    fn of_kind<T: serde::de::DeserializeOwned>(s: &PilotSession, kind: RecordKind) -> Vec<T> {
        s.records
            .iter()
            .filter(|(k, _)| *k == kind)
            .map(|(_, d)| serde_json::from_value(d.clone()).unwrap())
            .collect()
    }

    fn events(s: &PilotSession, name: &str) -> Vec<Value> {
        s.records
            .iter()
            .filter(|(k, d)| *k == RecordKind::Event && d["name"] == name)
            .map(|(_, d)| d.clone())
            .collect()
    }

    /// The records are the engine's for the choices recorded: a fresh mission of the study,
    /// made from the `mission_start` event's slot, strategy and seed and given the recorded
    /// preference, ratings, actions and response times, makes the same trial records and the
    /// same summary. The practice is the study's (its seed and strategy), marked as practice.
    #[test]
    fn records_are_the_engines_for_the_recorded_choices() {
        let study = study();
        let sessions = run(&study, &options(3, WeightDistribution::Uniform)).unwrap();
        for s in &sessions {
            let starts: Vec<MissionStart> = events(s, "mission_start")
                .into_iter()
                .map(|e| serde_json::from_value(e).unwrap())
                .collect();
            let trials: Vec<TrialRecord> = of_kind(s, RecordKind::Trial);
            let summaries: Vec<MissionSummary> = of_kind(s, RecordKind::MissionSummary);
            let meta: Vec<SessionMeta> = of_kind(s, RecordKind::SessionMeta);
            assert_eq!((starts.len(), summaries.len(), meta.len()), (3, 3, 1));
            assert!(meta[0].simulated);
            for (k, start) in starts.iter().enumerate() {
                assert_eq!(start.mission, Some(k as u32));
                assert_eq!(start.strategy, meta[0].condition_order[k]);
                let mine: Vec<&TrialRecord> =
                    trials.iter().filter(|t| t.mission == k as u32).collect();
                let mut m = study
                    .missions
                    .mission(MissionSlot::Position(k as u32), start.strategy, start.seed)
                    .unwrap();
                m.begin(start.reported_health_weight, start.initial_trust_rating)
                    .unwrap();
                for t in &mine {
                    m.decide().unwrap();
                    let rt = t.response_time_ms.unwrap();
                    m.choose(t.action, rt, Some(rt)).unwrap();
                    assert_eq!(m.rate(t.trust_rating.unwrap()).unwrap(), **t);
                }
                assert_eq!(m.summary().unwrap(), summaries[k]);
            }
            let practice = events(s, "practice_trial");
            assert_eq!(practice.len(), study.missions.practice.num_sites as usize);
            let mut m = study
                .missions
                .mission(
                    MissionSlot::Practice,
                    study.missions.practice.strategy,
                    study.missions.practice.seed,
                )
                .unwrap();
            m.begin(None, None).unwrap();
            for p in &practice {
                assert_eq!(p["mission"], Value::Null);
                m.decide().unwrap();
                let action = Action::from_index(p["action"].as_u64().unwrap() as u8).unwrap();
                let rt = p["response_time_ms"].as_f64().unwrap();
                m.choose(action, rt, Some(rt)).unwrap();
                let t = m.rate(p["trust_rating"].as_f64().unwrap()).unwrap();
                assert_eq!(t.reading, p["reading"].as_f64().unwrap());
            }
        }
    }

    /// One person per session: the `theta` of the 45 fitted participants and the true weight
    /// of every `simulated_participant` event are the session's; a fixed weight is that weight;
    /// the reported preference is within the noise of it (half a slider step of rounding);
    /// every rating is a position of the step-2 slider.
    #[test]
    fn one_person_reports_and_rates_as_the_page_does() {
        let fixed = WeightDistribution::Fixed { value: 0.3 };
        let sessions = run(&study(), &options(4, fixed)).unwrap();
        let all = ParticipantGroup::All.members();
        for s in &sessions {
            assert_eq!(s.health_weight, 0.3);
            assert!(all.contains(&s.params));
            let people = events(s, "simulated_participant");
            assert_eq!(people.len(), 4, "practice and three missions");
            for p in &people {
                assert_eq!(p["health_weight"], 0.3);
                assert_eq!(p["trust_params"], data(&s.params));
            }
            assert_eq!(people[0]["reported_preference"], Value::Null);
            for m in of_kind::<MissionSummary>(s, RecordKind::MissionSummary) {
                assert!((m.reported_health_weight - 0.3).abs() <= 0.05 + 0.005 + 1e-12);
            }
            for t in of_kind::<TrialRecord>(s, RecordKind::Trial) {
                let r = t.trust_rating.unwrap() * 50.0;
                assert!((r - r.round()).abs() < 1e-9, "{r}");
            }
        }
    }

    /// `trust_rating.pre_mission: false` (the paper's study): no initial rating, as on the page;
    /// the default study has one, on the slider.
    #[test]
    fn the_pre_mission_rating_is_the_configs() {
        let starts = |text: &str| -> Vec<MissionStart> {
            let study = PilotStudy::parse(text).unwrap();
            let s = run(&study, &options(1, WeightDistribution::Uniform)).unwrap();
            events(&s[0], "mission_start")
                .into_iter()
                .map(|e| serde_json::from_value(e).unwrap())
                .collect()
        };
        let paper = include_str!("../../../web/studies/paper.json");
        assert!(!PilotStudy::parse(paper).unwrap().pre_mission_rating);
        assert!(
            starts(paper)
                .iter()
                .all(|s| s.initial_trust_rating.is_none())
        );
        assert!(study().pre_mission_rating);
        assert!(
            starts(DEFAULT)
                .iter()
                .all(|s| s.initial_trust_rating.is_some())
        );
    }

    /// The collector's rows: each row once per three arrivals, 24 people 8 per row; a fixed
    /// order is everyone's.
    #[test]
    fn orders_are_the_collectors_rows() {
        let mut study = study();
        let orders = study.orders(24);
        for row in 0..3 {
            assert_eq!(orders.iter().filter(|(r, _)| *r == row).count(), 8);
        }
        assert_eq!(orders[4], (1, LATIN_SQUARE[1]));
        study.counterbalance = Counterbalance::Fixed;
        study.fixed_order = LATIN_SQUARE[2];
        assert!(study.orders(5).iter().all(|o| *o == (2, LATIN_SQUARE[2])));
    }

    /// Beta(2, 5) draws: mean 2/7, SD sqrt(10 / (49 * 8)) = 0.160; the mean of 4,000 draws is
    /// within 4 standard errors (0.010) of 2/7. Uniform draws lie in [0, 1).
    #[test]
    fn weight_distributions_draw_as_stated() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let beta = WeightDistribution::parse("beta:2,5").unwrap();
        let mean = (0..4000).map(|_| beta.draw(&mut rng)).sum::<f64>() / 4000.0;
        assert!((mean - 2.0 / 7.0).abs() < 0.010, "{mean}");
        let u = WeightDistribution::Uniform;
        assert!((0..1000).all(|_| (0.0..1.0).contains(&u.draw(&mut rng))));
        for bad in ["beta:1", "beta:-1,2", "beta:a,b", "normal", "-0.1", "NaN"] {
            assert!(WeightDistribution::parse(bad).is_err(), "{bad}");
        }
    }

    /// The study file's errors name the field; the options' errors name the option.
    #[test]
    fn bad_study_and_options_name_the_field() {
        let mut v: Value = serde_json::from_str(DEFAULT).unwrap();
        v["mission"]["num_sites"] = json!(0);
        let e = PilotStudy::parse(&v.to_string()).unwrap_err();
        assert_eq!(e.field, "mission.num_sites");
        let mut v: Value = serde_json::from_str(DEFAULT).unwrap();
        v["conditions"]["strategies"] = json!(["adaptive", "adaptive", "non-learner"]);
        let e = PilotStudy::parse(&v.to_string()).unwrap_err();
        assert_eq!(e.field, "conditions.strategies");
        let mut v: Value = serde_json::from_str(DEFAULT).unwrap();
        v.as_object_mut().unwrap().remove("agent");
        assert_eq!(
            PilotStudy::parse(&v.to_string()).unwrap_err().field,
            "agent"
        );
        let mut o = options(0, WeightDistribution::Uniform);
        assert_eq!(o.validate().unwrap_err().field, "participants");
        o.participants = 1;
        o.preference_noise = -0.1;
        assert_eq!(o.validate().unwrap_err().field, "preference_noise");
    }
}
