//! The browser suite of the analysis module (the `analysis` feature, web/pkg-analysis), in
//! headless Chromium (`wasm-pack test --headless --chrome crate --test browser_analysis
//! --features analysis`): a sweep run in chunks gives the native numbers
//! (`tests/fixtures/seeded-sweep.json`), and a power analysis run in ranges of replications and
//! merged writes `trustaware power`'s CSV byte for byte (`tests/fixtures/power-small.csv`);
//! a design check run in ranges is `trustaware check`'s, its JSON bit for bit and its text
//! line for line (`tests/fixtures/check-small.json`, `.txt`), of the config's hypotheses;
//! an export read in chunks (`ExportFile`) is the same report as its whole text.
#![cfg(all(target_arch = "wasm32", feature = "analysis"))]

use serde_json::{Value, json};
use trustaware::wasm_analysis::{CheckPlan, ExportFile, PowerPlan, Simulation, analyze_export};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[path = "../support/js_values.rs"]
mod js_values;
use js_values::{js, message, rs};

#[path = "../support/json_compare.rs"]
mod json_compare;
use json_compare::assert_same as close;

#[wasm_bindgen_test]
fn simulation_runs_in_chunks_with_the_native_numbers() {
    let spec = json!({
        "strategies": ["non-adaptive", "adaptive"], "threat_levels": [0.7],
        "robot_health_weights": [0.5], "human_health_weights": [0.2, 0.9],
        "sims": 3, "num_sites": 12, "seed": 11,
        "agent": {"strategy": "adaptive", "num_sites": 12, "robot_health_weight": 0.5, "threat_prior": 0.5}
    });
    let sim = Simulation::new(js(&spec)).unwrap();
    assert_eq!(sim.num_cells(), 4);
    assert_eq!(sim.total_missions(), 12);
    let first = rs(&sim.run_cells(0, 1).unwrap());
    let rest = rs(&sim.run_cells(1, 4).unwrap());
    let all = rs(&sim.run_cells(0, 4).unwrap());
    // The native numbers: tests/native/stability.rs::seeded_sweep_is_pinned runs this spec.
    let native: Value =
        serde_json::from_str(include_str!("../fixtures/seeded-sweep.json")).unwrap();
    close("sweep", &all, &native);
    assert_eq!(all[0], first[0]);
    assert_eq!(all[3], rest[2]);
    assert_eq!(all[0]["sims"], json!(3));
    assert!(message(sim.run_cells(3, 9).err().unwrap()).contains("range"));
    let mut bad = spec.clone();
    bad["human_health_weights"] = json!([]);
    assert!(message(Simulation::new(js(&bad)).err().unwrap()).contains("human_health_weights"));
}

const STUDY: &str = include_str!("../../web/studies/default.json");

/// `trustaware power --study web/studies/default.json --participants 6,9 --replications 4
/// --seed 2 --effect-participants 30 --format csv` is tests/fixtures/power-small.csv (30
/// people for the effects: the suite's module is a debug build); the plan run in two uneven ranges,
/// merged in the other order, writes it byte for byte; a range twice or a bad grid is refused.
#[wasm_bindgen_test]
fn power_plan_in_ranges_writes_the_clis_csv() {
    let options = json!({
        "participants": "6,9", "replications": 4, "alpha": 0.05, "targets": [0.8, 0.9],
        "seed": 2, "health_weight": "uniform", "preference_noise": 0.05, "null": null,
        "effect_participants": 30
    });
    let mut plan = PowerPlan::new(STUDY, js(&options)).unwrap();
    assert!(plan.csv().is_err(), "nothing counted yet");
    let late = plan.run_replications(1, 4).unwrap();
    let early = plan.run_replications(0, 1).unwrap();
    assert_eq!(
        late.len(),
        2 * 32,
        "4 measures x 4 tests x 2 ways per design"
    );
    plan.add(1, 4, &late).unwrap();
    assert!(message(plan.add(3, 4, &early).err().unwrap()).contains("counted already"));
    plan.add(0, 1, &early).unwrap();
    assert_eq!(plan.done(), 4);
    assert_eq!(
        plan.csv().unwrap(),
        include_str!("../fixtures/power-small.csv")
    );
    let mut bad = options.clone();
    bad["participants"] = json!("2:1:4");
    let e = PowerPlan::new(STUDY, js(&bad)).err().unwrap();
    assert!(message(e).contains("participants"));
    let mut bad = options.clone();
    bad["hypotheses"] = json!(["trust: adaptive > non-learner"]);
    let e = PowerPlan::new(STUDY, js(&bad)).err().unwrap();
    let field = js_sys::Reflect::get(&e, &"field".into())
        .unwrap()
        .as_string();
    assert_eq!(field.as_deref(), Some("hypotheses[0]"));
    assert!(message(e).contains("unknown measure `trust`"));
}

/// The plan's hypotheses: given, they replace the paper's; the estimate gives each its verdict
/// and counts the named pair in its direction only.
#[wasm_bindgen_test]
fn power_plan_counts_its_hypotheses_direction() {
    let options = json!({
        "participants": "6", "replications": 3, "alpha": 0.05, "targets": [0.8],
        "seed": 2, "health_weight": "uniform", "preference_noise": 0.05, "null": null,
        "hypotheses": ["agreements: non-learner > adaptive"], "effect_participants": 30
    });
    let mut plan = PowerPlan::new(STUDY, js(&options)).unwrap();
    let counts = plan.run_replications(0, 3).unwrap();
    plan.add(0, 3, &counts).unwrap();
    let estimate = rs(&plan.estimate().unwrap());
    let hypotheses = estimate["hypotheses"].as_array().unwrap();
    assert_eq!(hypotheses.len(), 1);
    assert_eq!(
        hypotheses[0]["hypothesis"],
        json!("agreements: non-learner > adaptive")
    );
    assert_eq!(hypotheses[0]["test"], json!("non-learner_vs_adaptive"));
    assert!(
        hypotheses[0]["verdict"]
            .as_str()
            .unwrap()
            .starts_with("the simulated effect runs the other way")
    );
    let agreements = &estimate["measures"][2]["tests"];
    assert_eq!(
        agreements[2]["hypothesis"],
        json!("agreements: non-learner > adaptive")
    );
    assert_eq!(agreements[3]["hypothesis"], Value::Null);
}

/// `trustaware check --study ../web/studies/default.json --participants 9 --grid 9,15
/// --replications 4 --pilot-participants 30 --seed 2` (from `crate/`; tests/native/check.rs
/// re-makes both fixtures with the binary) is tests/fixtures/check-small.json and `.txt`: the
/// plan run in two uneven ranges, merged in the other order, gives that check bit for bit and
/// that text line for line; before the last range it refuses to report, and a range twice is
/// refused.
#[wasm_bindgen_test]
fn check_plan_in_ranges_is_the_clis_check() {
    let options = json!({
        "participants": 9, "grid": "9,15", "replications": 4, "alpha": 0.05, "target": 0.8,
        "seed": 2, "health_weight": "uniform", "pilot_participants": 30
    });
    let mut plan = CheckPlan::new(STUDY, js(&options)).unwrap();
    let late = plan.run_replications(1, 4).unwrap();
    let early = plan.run_replications(0, 1).unwrap();
    assert_eq!(late.len(), 2 * 40, "two designs, 40 counts each");
    plan.add(1, 4, &late).unwrap();
    assert!(message(plan.report("x").err().unwrap()).contains("3 of 4"));
    assert!(message(plan.add(3, 4, &early).err().unwrap()).contains("counted already"));
    plan.add(0, 1, &early).unwrap();
    assert_eq!(plan.done(), 4);
    let report = rs(&plan.report("../web/studies/default.json").unwrap());
    let native: Value = serde_json::from_str(include_str!("../fixtures/check-small.json")).unwrap();
    close("check", &report["check"], &native);
    let lines: Vec<&str> = report["text"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    let cli: Vec<&str> = include_str!("../fixtures/check-small.txt")
        .lines()
        .collect();
    assert_eq!(lines, cli);
    assert!(!report["check"]["warnings"].as_array().unwrap().is_empty());
}

/// A config's own hypotheses are the ones the plan checks; a bad one throws naming its entry
/// under `study`, a bad grid names `grid`.
#[wasm_bindgen_test]
fn check_plan_checks_the_config_hypotheses() {
    let options = json!({
        "participants": 6, "grid": "6", "replications": 1, "alpha": 0.05, "target": 0.8,
        "seed": 2, "health_weight": "uniform", "pilot_participants": 12
    });
    let mut config: Value = serde_json::from_str(STUDY).unwrap();
    config["hypotheses"] = json!(["agreements: non-learner > adaptive"]);
    let mut plan = CheckPlan::new(&config.to_string(), js(&options)).unwrap();
    let counts = plan.run_replications(0, 1).unwrap();
    plan.add(0, 1, &counts).unwrap();
    let report = rs(&plan.report("mine.json").unwrap());
    let check = &report["check"];
    assert_eq!(check["hypotheses_source"], json!("config"));
    let hypotheses = check["hypotheses"].as_array().unwrap();
    assert_eq!(hypotheses.len(), 1);
    assert_eq!(
        hypotheses[0]["hypothesis"],
        json!("agreements: non-learner > adaptive")
    );
    assert_eq!(
        report["text"][0],
        json!(
            "Design check of mine.json (health weights uniform, trust memory between missions 0):"
        )
    );
    // The options' trust memory reaches the check (the CLI's `--trust-memory`).
    let mut remembering = options.clone();
    remembering["trust_memory"] = json!(0.5);
    let mut plan = CheckPlan::new(&config.to_string(), js(&remembering)).unwrap();
    let counts = plan.run_replications(0, 1).unwrap();
    plan.add(0, 1, &counts).unwrap();
    let report = rs(&plan.report("mine.json").unwrap());
    assert_eq!(report["check"]["trust_memory"], json!(0.5));
    remembering["trust_memory"] = json!(2.0);
    let err = CheckPlan::new(&config.to_string(), js(&remembering))
        .err()
        .unwrap();
    assert!(message(err).contains("trust_memory"));
    config["hypotheses"] = json!([
        "agreements: adaptive > non-learner",
        "trust: adaptive > non-learner"
    ]);
    let e = CheckPlan::new(&config.to_string(), js(&options))
        .err()
        .unwrap();
    let field = js_sys::Reflect::get(&e, &"field".into())
        .unwrap()
        .as_string();
    assert_eq!(field.as_deref(), Some("study.hypotheses[1]"));
    assert!(message(e).contains("unknown measure `trust`"));
    let mut bad = options.clone();
    bad["grid"] = json!("12,6");
    let e = CheckPlan::new(STUDY, js(&bad)).err().unwrap();
    let field = js_sys::Reflect::get(&e, &"field".into())
        .unwrap()
        .as_string();
    assert_eq!(field.as_deref(), Some("grid"));
}

/// A one-session export whose participant id has multi-byte UTF-8 characters.
fn small_export() -> String {
    json!({"sessions": [{
        "session_id": "s-1", "study_id": "value-alignment-trust", "attempt": 0, "attempt_of": null,
        "completed": true, "completed_at_ms": 5, "created_at_ms": 0, "last_seen_at_ms": 5,
        "order_row": 0, "condition_order": ["non-learner", "non-adaptive", "adaptive"],
        "participant": {"id": "pü-łø-☃", "platform": "lab"}, "pilot": false,
        "excluded": false, "exclusion_reason": null, "records": []
    }]})
    .to_string()
}

#[wasm_bindgen_test]
fn an_export_read_in_chunks_is_the_report_of_its_text() {
    let text = small_export();
    let whole = analyze_export(&text, JsValue::UNDEFINED).map_err(message);
    assert!(
        whole
            .as_ref()
            .is_ok_and(|h| h.starts_with("<!doctype html>")),
        "{whole:?}"
    );
    let bytes = text.as_bytes();
    // Every chunk size, so some chunks end inside a multi-byte character.
    for chunk in 1..=7 {
        let mut file = ExportFile::new(0.0).unwrap();
        for piece in bytes.chunks(chunk) {
            file.push(piece).unwrap();
        }
        assert_eq!(file.size(), bytes.len() as f64);
        let got = file.analyze(JsValue::UNDEFINED).map_err(message);
        assert_eq!(got, whole, "chunks of {chunk} bytes");
    }
    // With the size known up front, and the CLI's options.
    let mut file = ExportFile::new(bytes.len() as f64).unwrap();
    file.push(bytes).unwrap();
    let options = js(&json!({"include_incomplete": true}));
    assert_eq!(
        file.analyze(options.clone()).map_err(message),
        analyze_export(&text, options).map_err(message)
    );
}

#[wasm_bindgen_test]
fn an_export_that_is_not_text_or_too_large_is_refused_by_name() {
    let mut file = ExportFile::new(0.0).unwrap();
    file.push(b"{\"sessions\": [\xff]}").unwrap();
    assert_eq!(
        message(file.analyze(JsValue::UNDEFINED).unwrap_err()),
        "the export is not UTF-8 text: byte 14 is not"
    );
    let too_big = message(ExportFile::new(2e9).err().unwrap());
    assert!(
        too_big.starts_with("the export is 2000000000 bytes, more than the browser can analyze"),
        "{too_big}"
    );
    assert!(
        too_big.ends_with("use `trustaware analyze` on it"),
        "{too_big}"
    );
}
