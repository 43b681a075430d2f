//! `trustaware fit`: each participant's trust parameters fitted from the collector's JSON
//! export ([`trustaware::participant_fit`]), written as a population file that `trustaware
//! simulate --participants` reads (docs/analysis.md, "Fitting participants' trust
//! parameters").
//!
//! The export is read as `analyze` reads it ([`super::analyze::input`]): the same validation,
//! and the same pipeline decides which attempt and which missions count. A participant is a
//! session. Sessions a simulated participant drove are skipped unless asked for; incomplete
//! sessions are fitted from the missions they have.

use std::collections::BTreeMap;
use std::io::Write;

use clap::Args;
use serde_json::{Value, json};
use trustaware::error::deserialize_at;
use trustaware::participant_fit::{
    FitSettings, MissionObservation, NotFitted, PARAMETERS, ParticipantFit, fit_participant,
    mission_ratings, weight_range,
};
use trustaware::record::{Record, TrialRecord};
use trustaware::session::{SessionData, record_attempts};
use trustaware::study::StudyMissions;

use super::CliError;
use super::analyze::read_input;
use trustaware::report::input;

#[derive(Args)]
pub struct FitArgs {
    /// The collector's JSON export (GET /api/v1/export?format=json), or `-` for stdin.
    export: String,
    /// Fit each mission on its own (one parameter set per participant and mission, grouped by
    /// strategy) instead of all of a participant's missions together.
    #[arg(long)]
    per_mission: bool,
    /// The page's study config the sessions ran with (e.g. web/studies/default.json), needed:
    /// its decision costs are the ones the person judges outcomes with, its agent's
    /// performance rule, start, box and stopping rules the fit's. A session that ran another
    /// config (its `config_hash`) is left out, with the reason.
    #[arg(long, value_name = "FILE")]
    config: Option<String>,
    /// Half-width of the noise between the preference a person reports and the weight they
    /// judge outcomes with (0-1 scale; the pilot's default).
    #[arg(long, allow_negative_numbers = true, default_value_t = trustaware::sim::PREFERENCE_NOISE)]
    preference_noise: f64,
    /// The fraction (0-1) of one mission's trust the person is taken to carry into the next
    /// (as `pilot --trust-memory` simulates it): a mission after the first starts from that
    /// fraction of the counts the one before ended with.
    #[arg(long, allow_negative_numbers = true, default_value_t = trustaware::sim::TRUST_MEMORY)]
    trust_memory: f64,
    /// Fit only this study_id's sessions.
    #[arg(long)]
    study: Option<String>,
    /// Include sessions a simulated participant drove (`?simulate=1`).
    #[arg(long)]
    include_simulated: bool,
}

/// One mission of a session: what its ratings are read from, or why the pipeline excluded it.
struct MissionInput {
    mission: u32,
    strategy: Option<&'static str>,
    data: Result<MissionData, String>,
}

/// A kept mission's trials, and from its summary the pre-mission rating and the preference.
struct MissionData {
    trials: Vec<TrialRecord>,
    initial_rating: Option<f64>,
    reported_health_weight: Option<f64>,
}

/// What the fit needs of one session.
struct SessionInput {
    session_id: String,
    participant_id: Option<String>,
    study_id: String,
    simulated: bool,
    config_hash: Option<String>,
    missions: Vec<MissionInput>,
}

/// The trials of the missions the pipeline kept, from the attempt it analyzed.
fn session_input(s: input::Session, records: Vec<Record<SessionData>>) -> SessionInput {
    let attempts = record_attempts(&records);
    let mut trials: BTreeMap<u32, Vec<TrialRecord>> = BTreeMap::new();
    for (r, a) in records.into_iter().zip(attempts) {
        if let (SessionData::Trial(t), true) = (r.data, a == s.missions.attempt) {
            trials.entry(t.mission).or_default().push(t);
        }
    }
    let missions = s
        .missions
        .missions
        .iter()
        .map(|m| MissionInput {
            mission: m.mission,
            strategy: m.strategy.map(|s| s.name()),
            data: match &m.measures {
                Ok(_) => Ok(MissionData {
                    trials: trials.remove(&m.mission).unwrap_or_default(),
                    initial_rating: m.summary.as_ref().and_then(|x| x.initial_trust_rating),
                    reported_health_weight: m.reported_health_weight(),
                }),
                Err(e) => Err(format!("excluded by the export's rules: {e}")),
            },
        })
        .collect();
    SessionInput {
        session_id: s.session_id,
        participant_id: s.participant_id,
        study_id: s.study_id,
        simulated: s.simulated,
        config_hash: s.config_hash,
        missions,
    }
}

/// The study config's `mission`, `practice` and `agent` objects, validated, and the config's
/// hash as the page sends it.
fn study_settings(path: &str) -> Result<(FitSettings, String), CliError> {
    let bad = |e: String| CliError::Input(format!("invalid --config `{path}`: {e}"));
    let text = read_input(path)?;
    let value: Value = super::parse_json(&text).map_err(bad)?;
    let mut parts = serde_json::Map::new();
    for key in ["mission", "practice", "agent"] {
        if let Some(v) = value.get(key) {
            parts.insert(key.into(), v.clone());
        }
    }
    let study: StudyMissions =
        deserialize_at(&Value::Object(parts), "").map_err(|e| bad(e.message()))?;
    study.validate().map_err(|e| bad(e.message()))?;
    Ok((
        FitSettings::from_study(&study),
        trustaware::collector::sha256(&text),
    ))
}

/// A mission's observations and its reported preference, or why it cannot be fitted.
type Usable<'a> = Result<(MissionObservation<'a>, f64), String>;

/// A mission's observations and its reported preference, or why it cannot be fitted.
fn observation_of<'a>(m: &'a MissionInput, settings: &FitSettings) -> Usable<'a> {
    let d = m.data.as_ref().map_err(Clone::clone)?;
    let trials: Vec<&TrialRecord> = d.trials.iter().collect();
    // Judged at the reported weight only to find what keeps the mission out (no preference, a
    // missing site); the fit judges by the weights the reports allow.
    mission_ratings(
        m.mission,
        &trials,
        d.initial_rating,
        d.reported_health_weight,
        settings,
    )
    .map_err(|e| e.to_string())?;
    let reported = d.reported_health_weight.unwrap_or_default();
    Ok((
        MissionObservation {
            position: m.mission,
            trials,
            initial_rating: d.initial_rating,
        },
        reported,
    ))
}

/// `{"alpha0": .., "beta0": .., "ws": .., "wf": ..}`.
fn named<T: serde::Serialize>(values: [T; 4]) -> Value {
    Value::Object(
        PARAMETERS
            .iter()
            .zip(values)
            .map(|(k, v)| (k.to_string(), json!(v)))
            .collect(),
    )
}

/// The entry of one fit (or of a participant not fitted) in the file's `fits`.
fn entry(
    s: &SessionInput,
    missions: &[&MissionInput],
    left_out: Vec<Value>,
    result: Result<ParticipantFit, String>,
) -> Value {
    let mut e = json!({
        "session_id": s.session_id,
        "participant_id": s.participant_id,
        "study_id": s.study_id,
        "missions": missions.iter().map(|m| m.mission).collect::<Vec<_>>(),
        "strategies": missions.iter().map(|m| m.strategy).collect::<Vec<_>>(),
        "left_out": left_out,
    });
    match result {
        Ok(f) => {
            e["fitted"] = json!(true);
            e["params"] = json!(f.params);
            e["standard_errors"] = named(f.standard_errors);
            e["at_bound"] = json!(f.at_bound);
            e["ratings"] = json!(f.ratings);
            e["successes"] = json!(f.successes);
            e["failures"] = json!(f.failures);
            e["ln_likelihood"] = json!(f.report.ln_likelihood);
            e["iterations"] = json!(f.report.iterations);
            e["gradient_norm"] = json!(f.report.gradient_norm);
            e["converged"] = json!(f.report.converged);
            e["judged_weight"] = json!(f.judged);
            e["trusted"] = json!(f.flags.is_empty());
            e["flags"] = Value::Array(
                f.flags
                    .iter()
                    .map(|flag| {
                        let mut v = json!(flag);
                        v["reason"] = json!(flag.reason());
                        v
                    })
                    .collect(),
            );
        }
        Err(reason) => {
            e["fitted"] = json!(false);
            e["reason"] = json!(reason);
        }
    }
    e
}

/// The fits of one session: one over all its usable missions, or one per mission.
fn fit_session(s: &SessionInput, per_mission: bool, settings: &FitSettings) -> Vec<Value> {
    let usable: Vec<(&MissionInput, Usable)> = s
        .missions
        .iter()
        .map(|m| (m, observation_of(m, settings)))
        .collect();
    if per_mission {
        return usable
            .into_iter()
            .map(|(m, r)| {
                let fit = r.and_then(|(o, w)| fitted(&[o], &[w], settings));
                entry(s, &[m], vec![], fit)
            })
            .collect();
    }
    let mut missions = Vec::new();
    let mut observations = Vec::new();
    let mut reports = Vec::new();
    let mut left_out = Vec::new();
    for (m, r) in usable {
        match r {
            Ok((o, w)) => {
                missions.push(m);
                observations.push(o);
                reports.push(w);
            }
            Err(reason) => left_out.push(json!({"mission": m.mission, "reason": reason})),
        }
    }
    let fit = fitted(&observations, &reports, settings);
    vec![entry(s, &missions, left_out, fit)]
}

fn fitted(
    observations: &[MissionObservation],
    reports: &[f64],
    settings: &FitSettings,
) -> Result<ParticipantFit, String> {
    let Some(range) = weight_range(reports, settings.preference_noise) else {
        return Err(NotFitted::TooFewRatings { ratings: 0 }.to_string());
    };
    fit_participant(observations, range, settings).map_err(|e: NotFitted| e.to_string())
}

/// Why a session that ran another study config than `hash`'s is not fitted; `None` if it ran
/// that one or sent no hash. A session's hash is the page's word, so one that disagrees is
/// left out with its reason, never fatal: one forged session cannot stop a study's fit.
fn other_config(s: &SessionInput, hash: &str) -> Option<String> {
    let h = s.config_hash.as_deref().filter(|h| *h != hash)?;
    Some(format!(
        "ran another study config (config_hash {h}; --config's is {hash}): not fitted with \
         settings it did not run"
    ))
}

pub fn run(args: FitArgs) -> Result<(), CliError> {
    let Some(config) = &args.config else {
        return Err(CliError::Input(
            "fit needs --config FILE, the study config the sessions ran: the costs the people \
             judged outcomes with and the fit's settings are the study's, and a fit with any \
             others would be wrong without saying so"
                .into(),
        ));
    };
    if !(0.0..=1.0).contains(&args.preference_noise) {
        return Err(CliError::Input(format!(
            "invalid --preference-noise: {} is not in [0, 1]",
            args.preference_noise
        )));
    }
    if !(0.0..=1.0).contains(&args.trust_memory) {
        return Err(CliError::Input(format!(
            "invalid --trust-memory: {} is not in [0, 1]",
            args.trust_memory
        )));
    }
    let (mut settings, hash) = study_settings(config)?;
    settings.preference_noise = args.preference_noise;
    settings.trust_memory = args.trust_memory;
    let text = read_input(&args.export)?;
    let sessions =
        input::parse_each(&text, session_input).map_err(|e| CliError::Input(e.message()))?;
    drop(text);
    if let Some(id) = &args.study
        && !sessions.iter().any(|s| &s.study_id == id)
    {
        return Err(CliError::Input(format!(
            "invalid --study: `{id}` is not in the export"
        )));
    }
    let mut skipped_simulated = 0;
    let mut fits = Vec::new();
    for s in &sessions {
        if args.study.as_ref().is_some_and(|id| id != &s.study_id) {
            continue;
        }
        if s.simulated && !args.include_simulated {
            skipped_simulated += 1;
            continue;
        }
        if let Some(reason) = other_config(s, &hash) {
            let missions: Vec<&MissionInput> = s.missions.iter().collect();
            fits.push(entry(s, &missions, vec![], Err(reason)));
            continue;
        }
        fits.extend(fit_session(s, args.per_mission, &settings));
    }
    let mut groups: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    for f in fits.iter_mut().filter(|f| f["fitted"] == json!(true)) {
        let group = if args.per_mission {
            f["strategies"][0].as_str().unwrap_or("unknown").to_string()
        } else {
            "fitted".to_string()
        };
        let members = groups.entry(group.clone()).or_default();
        f["group"] = json!(group);
        f["index"] = json!(members.len());
        members.push(f["params"].clone());
    }
    if groups.is_empty() {
        let mut reasons: Vec<String> = fits
            .iter()
            .map(|f| {
                let text = |key: &str| f[key].as_str().unwrap_or_default().to_string();
                format!("session {}: {}", text("session_id"), text("reason"))
            })
            .collect();
        if skipped_simulated > 0 {
            reasons.push(format!(
                "{skipped_simulated} simulated sessions skipped (--include-simulated)"
            ));
        }
        if reasons.is_empty() {
            reasons.push("the export holds no session".into());
        }
        return Err(CliError::Input(format!(
            "no participant could be fitted: {}",
            reasons.join("; ")
        )));
    }
    let out = json!({
        "source": format!(
            "Trust-dynamics parameters (alpha0, beta0, ws = v^s, wf = v^f) fitted by `trustaware \
             fit{}` from `{}` with `--config {}` (preference noise {}): maximum likelihood of \
             each participant's trust ratings, {} (docs/analysis.md). `fits` lists every \
             participant, fitted or not, and flags a fit not to be taken at its word.",
            if args.per_mission { " --per-mission" } else { "" },
            args.export,
            config,
            args.preference_noise,
            if args.per_mission { "each mission on its own" } else { "all missions together" },
        ),
        "groups": groups,
        "judged_with": trustaware::sim::population::JudgedWith {
            decision_costs: settings.costs,
            performance_rule: settings.rule,
            config_hash: Some(hash),
        },
        "skipped_simulated": skipped_simulated,
        "fits": fits,
    });
    let mut s = serde_json::to_string_pretty(&out).map_err(|e| CliError::Runtime(e.to_string()))?;
    s.push('\n');
    std::io::stdout()
        .write_all(s.as_bytes())
        .map_err(|e| CliError::Runtime(e.to_string()))
}
