//! Value stability: one seeded mission trace pinned in `tests/fixtures/seeded-mission.json`.
//! The browser suite checks the wasm build against the same file. Every value must match bit
//! for bit (the core computes with libm on every platform, and serde_json round-trips floats
//! exactly with `float_roundtrip`).
//!
//! To re-pin after a deliberate model change: `TRUSTAWARE_UPDATE_FIXTURES=1 cargo test`.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde_json::Value;

#[path = "../support/json_compare.rs"]
mod json_compare;
use json_compare::assert_same;
use trustaware::sim::person::{PersonModel, SimulatedPerson};
use trustaware::sim::sweep::SweepSpec;
use trustaware::sim::{MissionSpec, ParticipantGroup, RatingNoise, play_mission, simulate_mission};
use trustaware::strategy::{AgentConfig, Strategy};
use trustaware::study::{MissionSlot, StudyMissions};
use trustaware::threat::ThreatSchedule;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/fixtures/seeded-mission.json"
);

/// The pinned scenario; `tests/browser` builds the same one through the JS API.
pub fn pinned_spec() -> MissionSpec {
    MissionSpec {
        agent: AgentConfig::new(Strategy::Adaptive, 40, 0.5, 0.575),
        human_health_weight: 0.8,
        group: ParticipantGroup::All,
        human_params: None,
        schedule: ThreatSchedule::Fixed { count: 23 },
        mission: Default::default(),
        initial_rating: true,
        modelling: Default::default(),
    }
}

#[test]
fn seeded_mission_trace_is_pinned() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let trace = simulate_mission(&pinned_spec(), &mut rng).unwrap();
    let got = serde_json::to_value(&trace).unwrap();
    if std::env::var_os("TRUSTAWARE_UPDATE_FIXTURES").is_some() {
        std::fs::write(FIXTURE, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
    }
    let text = std::fs::read_to_string(FIXTURE).unwrap_or_else(|e| {
        panic!("{FIXTURE}: {e}; run with TRUSTAWARE_UPDATE_FIXTURES=1 to create it")
    });
    let pinned: Value = serde_json::from_str(&text).unwrap();
    assert_same("trace", &got, &pinned);
    // The same seed gives the same trace twice in one process, too.
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    assert_eq!(simulate_mission(&pinned_spec(), &mut rng).unwrap(), trace);
}

const STUDY_FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/fixtures/seeded-study-mission.json"
);

/// The pinned study mission: the default study's mission settings, the adaptive agent, the
/// simulated participant of seed 11 (the page's `?simulate=1&sim_seed=11` person, pilot
/// participant 0 of seed 11) in its second mission, deciding in its own drawn response times. `tests/browser` plays the same through the wasm `Study`,
/// `Mission` and `SimulatedHuman` handles, in the order web/app/simulate.js calls them, and must
/// get these records bit for bit: the page and the native build run one engine.
pub fn pinned_study() -> StudyMissions {
    serde_json::from_str(
        r#"{"mission": {"num_sites": 40, "threats_per_mission": 23, "time_limit_s": 1500,
             "initial_health": 100, "health_loss": 5, "search_time_s": 20, "rarv_deploy_s": 15},
            "practice": {"num_sites": 3, "threats": 2, "seed": 20240601, "strategy": "non-learner"},
            "agent": {"robot_health_weight": 0.7, "costs": {"health": 10, "time": 10}}}"#,
    )
    .unwrap()
}

#[test]
fn seeded_study_mission_is_pinned() {
    let study = pinned_study();
    study.validate().unwrap();
    let mut mission = study
        .mission(MissionSlot::Position(1), Strategy::Adaptive, 7)
        .unwrap();
    let person = SimulatedPerson::draw(11, 0, &PersonModel::default());
    let (mut human, mut rng) = person
        .human(MissionSlot::Position(1), study.decision_costs(), None)
        .unwrap();
    let initial = human.rate(RatingNoise::Beta, &mut rng);
    let reported = person.reported_preferences[1];
    mission.begin(Some(reported), Some(initial)).unwrap();
    let trials = play_mission(
        &mut mission,
        &mut human,
        true,
        RatingNoise::Beta,
        None,
        &mut rng,
    )
    .unwrap();
    assert!(trials.iter().all(|t| t.response_time_ms.is_some()));
    let got = serde_json::json!({
        "reported_preference": reported,
        "initial_rating": initial,
        "trials": trials,
        "summary": mission.summary().unwrap(),
    });
    if std::env::var_os("TRUSTAWARE_UPDATE_FIXTURES").is_some() {
        std::fs::write(
            STUDY_FIXTURE,
            serde_json::to_string_pretty(&got).unwrap() + "\n",
        )
        .unwrap();
    }
    let text = std::fs::read_to_string(STUDY_FIXTURE).unwrap_or_else(|e| {
        panic!("{STUDY_FIXTURE}: {e}; run with TRUSTAWARE_UPDATE_FIXTURES=1 to create it")
    });
    let pinned: Value = serde_json::from_str(&text).unwrap();
    assert_same("study mission", &got, &pinned);
    // Restored from its snapshot, the mission is the same one.
    let again = study.restore(&mission.snapshot()).unwrap();
    assert_eq!(again.summary().unwrap(), mission.summary().unwrap());
}

const SWEEP_FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/fixtures/seeded-sweep.json"
);

/// A small sweep's cell summaries, pinned: `tests/browser` runs the same spec through the wasm
/// `Simulation` in chunks and must get these numbers bit for bit.
#[test]
fn seeded_sweep_is_pinned() {
    let spec: SweepSpec = serde_json::from_value(serde_json::json!({
        "strategies": ["non-adaptive", "adaptive"], "threat_levels": [0.7],
        "robot_health_weights": [0.5], "human_health_weights": [0.2, 0.9],
        "sims": 3, "num_sites": 12, "seed": 11,
        "agent": {"strategy": "adaptive", "num_sites": 12, "robot_health_weight": 0.5, "threat_prior": 0.5}
    }))
    .unwrap();
    spec.validate().unwrap();
    let rows: Vec<_> = spec
        .cells()
        .iter()
        .map(|c| spec.run_cell(c).unwrap())
        .collect();
    let got = serde_json::to_value(&rows).unwrap();
    if std::env::var_os("TRUSTAWARE_UPDATE_FIXTURES").is_some() {
        std::fs::write(
            SWEEP_FIXTURE,
            serde_json::to_string_pretty(&got).unwrap() + "\n",
        )
        .unwrap();
    }
    let text = std::fs::read_to_string(SWEEP_FIXTURE).unwrap_or_else(|e| {
        panic!("{SWEEP_FIXTURE}: {e}; run with TRUSTAWARE_UPDATE_FIXTURES=1 to create it")
    });
    let pinned: Value = serde_json::from_str(&text).unwrap();
    assert_same("sweep", &got, &pinned);
}

#[test]
fn participants_match_shipped_json() {
    let text = include_str!("../../crate/data/trust-params-bhat2022.json");
    let json: Value = serde_json::from_str(text).unwrap();
    let groups = [
        (
            "bayesian_decision_maker",
            ParticipantGroup::BayesianDecisionMaker,
        ),
        ("disbeliever", ParticipantGroup::Disbeliever),
        ("oscillator", ParticipantGroup::Oscillator),
    ];
    assert_eq!(json["groups"].as_object().unwrap().len(), groups.len());
    for (name, group) in groups {
        let rows = json["groups"][name].as_array().unwrap();
        let members = group.members();
        assert_eq!(rows.len(), members.len(), "{name}");
        for (row, m) in rows.iter().zip(&members) {
            assert_eq!(row["alpha0"].as_f64().unwrap(), m.alpha0);
            assert_eq!(row["beta0"].as_f64().unwrap(), m.beta0);
            assert_eq!(row["ws"].as_f64().unwrap(), m.v_s);
            assert_eq!(row["wf"].as_f64().unwrap(), m.v_f);
        }
    }
    // And the copy is unchanged since it was taken from the project's shared data set: its
    // FNV-1a 64 hash is pinned (checked against the published data set when the file was copied), so
    // the check runs in every clone with nothing outside the repository.
    let fnv1a = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    assert_eq!(
        (fnv1a, text.len()),
        (0x4c60_475b_ea40_d9bb, 5918),
        "crate/data/trust-params-bhat2022.json differs from the shared data set"
    );
}
