//! `trustaware fit` end to end: an export of simulated participants with known trust
//! parameters, fitted back, the file read as `simulate --participants`' population.
//!
//! The participants are `trustaware::sim::SimulatedHuman`s playing the study's three missions
//! (40 sites, 23 threats; a rating before the first site and after each, 123 ratings in all),
//! judging each outcome with their own health weight, which their mission summaries report
//! as the preference, and the mission's raw costs (5 and 15), which the config the tests give
//! `fit` ([`user_config`]) sets as the decision costs. So the ratings are drawn from exactly the
//! model `fit` inverts, and each estimate should lie within a few of its standard errors of the
//! truth. The last tests fit `trustaware pilot`'s exports of the shipped study, whose people
//! report their preference with noise, against the true parameters the pilot records.

use crate::support::run;
use std::sync::OnceLock;

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde_json::{Value, json};
use trustaware::mission::MissionConfig;
use trustaware::participant_fit::{FitSettings, PARAMETERS};
use trustaware::record::{MissionSummary, SessionMeta};
use trustaware::sim::population::Population;
use trustaware::sim::{ParticipantGroup, RatingNoise, SimulatedHuman, mix_seed, run_mission};
use trustaware::strategy::AgentConfig;
use trustaware::study::LATIN_SQUARE;
use trustaware::threat::{DroneSensor, ThreatSchedule, generate_sites};
use trustaware::trust::TrustParams;

/// The records of one mission played by a fresh human with `theta` and weight `w`.
fn mission_records(theta: TrustParams, w: f64, mission: u32, rng: &mut ChaCha8Rng) -> Vec<Value> {
    let strategy = LATIN_SQUARE[0][mission as usize];
    let agent = AgentConfig::new(strategy, 40, 0.5, 0.575);
    let mut human = SimulatedHuman::new(theta, w, FitSettings::default().costs).unwrap();
    let schedule = ThreatSchedule::Fixed { count: 23 };
    let sites = generate_sites(schedule, 40, &DroneSensor::default(), rng).unwrap();
    let config = MissionConfig::default();
    let trace = run_mission(
        agent,
        &mut human,
        &sites,
        &config,
        true,
        RatingNoise::Beta,
        mission,
        rng,
    )
    .unwrap();
    let agreements = trace.agreements() as u32;
    let mut out: Vec<Value> = trace
        .trials
        .into_iter()
        .map(|mut t| {
            t.mission = mission;
            json!({"kind": "trial", "data": t})
        })
        .collect();
    let summary = MissionSummary {
        mission,
        strategy,
        reported_health_weight: w,
        average_trust: None,
        end_trust: None,
        agreements,
        sites: 40,
        health_left_pct: 50.0,
        time_spent_pct: 50.0,
        performance: 50.0,
        initial_health: None,
        time_limit_s: None,
        initial_trust_rating: trace.initial_rating,
        elapsed_s: None,
        ended_by: None,
        num_sites: None,
        health_loss: None,
        health_scored_pct: None,
        decision_costs: None,
        drone_concentration: None,
        threat_belief: None,
    };
    out.push(json!({"kind": "mission_summary", "data": summary}));
    out
}

/// A session of `missions` of the study's three, by a participant with `theta` and weight `w`.
fn session(id: &str, theta: TrustParams, w: f64, missions: u32, seed: u64) -> Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let meta = SessionMeta {
        platform_ids: Default::default(),
        condition_order: LATIN_SQUARE[0],
        config_hash: None,
        app_version: "test".into(),
        user_agent: None,
        window: None,
        simulated: false,
        speed: None,
        hidden_tab: None,
    };
    let mut records = vec![json!({"kind": "session_meta", "data": meta})];
    for m in 0..missions {
        records.extend(mission_records(theta, w, m, &mut rng));
    }
    for (seq, r) in records.iter_mut().enumerate() {
        r["seq"] = json!(seq);
    }
    json!({"session_id": id, "study_id": "fit-1", "participant": {"id": format!("P-{id}")},
           "completed": true, "records": records})
}

/// The shipped study's config with the decision costs the test humans judge by (the
/// mission's raw 5 and 15, break-even 0.75), written once; `fit` needs the study's config.
fn user_config() -> &'static str {
    static PATH: OnceLock<String> = OnceLock::new();
    PATH.get_or_init(|| {
        let mut config: Value =
            serde_json::from_str(&std::fs::read_to_string(PAGE).unwrap()).unwrap();
        let costs = FitSettings::default().costs;
        config["agent"]["costs"] = json!({"health": costs.health, "time": costs.time});
        let dir = std::env::temp_dir().join(format!("trustaware-fit-user-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("user-study.json");
        std::fs::write(&path, config.to_string()).unwrap();
        path.to_str().unwrap().to_string()
    })
}

/// The shipped page config.
const PAGE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/studies/default.json");

/// `extra` with `--config` [`user_config`] unless it names a config.
fn with_config<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = extra.to_vec();
    if !args.contains(&"--config") {
        args.extend(["--config", user_config()]);
    }
    args
}

fn fit_json(export: &Value, extra: &[&str]) -> Value {
    let mut args = vec!["fit", "-"];
    args.extend(with_config(extra));
    let (code, out, err) = run(&args, &export.to_string());
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

fn params(v: &Value) -> [f64; 4] {
    PARAMETERS.map(|k| v[k].as_f64().unwrap())
}

/// Fits `truths` (one session each, weights alternating 0.8 / 0.9: above the 0.75 where the
/// robot at a threat starts to be worth its time, so that outcomes are judged both ways; at
/// 0.3 not using the robot is always right and nearly every site a success) and returns every estimate's z-score `(estimate - truth) / SE`, each
/// parameter inside the box; checks the file loads as a population of the fits, in order.
fn z_scores(truths: &[TrustParams], seed: u64) -> Vec<[f64; 4]> {
    let sessions: Vec<Value> = truths
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let w = if k % 2 == 0 { 0.8 } else { 0.9 };
            session(&format!("s{k:02}"), *t, w, 3, mix_seed(seed, &[k as u64]))
        })
        .collect();
    let v = fit_json(&json!({ "sessions": sessions }), &[]);
    let population: Population = serde_json::from_value(v.clone()).unwrap();
    population.validate().unwrap();
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), truths.len());
    assert_eq!(population.members().len(), truths.len());
    fits.iter()
        .zip(truths)
        .enumerate()
        .map(|(k, (f, t))| {
            assert_eq!(f["fitted"], true, "{f}");
            assert_eq!(f["converged"], true, "{f}");
            assert_eq!(f["ratings"], 123, "{f}");
            assert_eq!(f["missions"], json!([0, 1, 2]));
            assert_eq!(f["at_bound"], json!([]), "{f}");
            let est = params(&f["params"]);
            let m = population.members()[f["index"].as_u64().unwrap() as usize];
            assert_eq!(est, [m.alpha0, m.beta0, m.v_s, m.v_f], "participant {k}");
            let se = params(&f["standard_errors"]);
            let truth = [t.alpha0, t.beta0, t.v_s, t.v_f];
            [0, 1, 2, 3].map(|i| (est[i] - truth[i]) / se[i])
        })
        .collect()
}

/// The tolerance of the recovery checks: every estimate within 4.5 standard errors (a normal
/// |z| > 4.5 has probability 7e-6, so among 100-200 estimates a correct fit fails with
/// probability about 1e-3; the seeds are fixed), and the mean of z^2 over all estimates,
/// 1 if the standard errors are right, in [0.5, 2] (with 120+ z-scores its sampling SD is
/// about 0.13, so the band only catches errors off by a factor of 1.4 or more).
fn check_calibrated(z: &[[f64; 4]], skip: &[(usize, usize)]) {
    let mut all = Vec::new();
    for (k, zs) in z.iter().enumerate() {
        for (i, v) in zs.iter().enumerate() {
            if skip.contains(&(k, i)) {
                continue;
            }
            assert!(v.abs() < 4.5, "participant {k}, {}: z = {v}", PARAMETERS[i]);
            all.push(v * v);
        }
    }
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    assert!((0.5..=2.0).contains(&mean), "mean z^2 = {mean}");
}

#[test]
fn fit_recovers_parameters_drawn_in_the_box() {
    // 30 participants, each parameter log-uniform over a range inside the box where 123
    // ratings can tell it (shapes 2-120, gains 2-30; the box is 0.001-200 and 0.1-200).
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut log_uniform = |lo: f64, hi: f64| (lo.ln() + rng.random::<f64>() * (hi / lo).ln()).exp();
    let truths: Vec<TrustParams> = (0..30)
        .map(|_| {
            let (a, b) = (log_uniform(2.0, 120.0), log_uniform(2.0, 120.0));
            let (s, f) = (log_uniform(2.0, 30.0), log_uniform(2.0, 30.0));
            TrustParams::new(a, b, s, f).unwrap()
        })
        .collect();
    check_calibrated(&z_scores(&truths, 99), &[]);
}

#[test]
fn fit_recovers_the_published_participants_from_a_study_export() {
    // The 45 shipped sets, their ratings regenerated through the study's missions. The two
    // shapes below 1 that clipped ratings cannot show (docs/model.md, "What the fit
    // recovers"; participant 37's beta0 and 41's alpha0) are left out of the check.
    let all = ParticipantGroup::All.members();
    check_calibrated(&z_scores(&all, 2022), &[(37, 1), (41, 0)]);
}

#[test]
fn fit_per_mission_groups_by_strategy_and_reports_who_is_not_fitted() {
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    // s0: three missions; s1: a low weight, so every site is a success (no failure to learn
    // wf from); s2: the pre-mission rating only, its trials' ratings removed.
    let mut short = session("s2", theta, 0.8, 1, 3);
    for r in short["records"].as_array_mut().unwrap() {
        if r["kind"] == "trial" {
            r["data"]["trust_rating"] = Value::Null;
        }
    }
    let export = json!({"sessions": [session("s0", theta, 0.85, 3, 1),
                                      session("s1", theta, 0.3, 1, 2), short]});
    let v = fit_json(&export, &["--per-mission"]);
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 5);
    for (f, strategy) in fits[..3].iter().zip(LATIN_SQUARE[0]) {
        assert_eq!(f["fitted"], true, "{f}");
        assert_eq!(f["ratings"], 41);
        assert_eq!(f["group"], strategy.name());
        assert_eq!(v["groups"][strategy.name()][0], f["params"]);
    }
    assert_eq!(v["groups"].as_object().unwrap().len(), 3);
    assert_eq!(fits[3]["fitted"], false);
    assert!(
        fits[3]["reason"]
            .as_str()
            .unwrap()
            .contains("40 successes and 0 failures"),
        "{}",
        fits[3]
    );
    assert_eq!(
        fits[4]["reason"], "1 trust ratings; the fit needs at least 5",
        "{}",
        fits[4]
    );
    // All missions together: one fit of 123 ratings for s0, and the same two refusals.
    let v = fit_json(&export, &[]);
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 3);
    assert_eq!(fits[0]["ratings"], 123);
    assert_eq!(v["groups"]["fitted"].as_array().unwrap().len(), 1);
    assert_eq!(fits[1]["fitted"], false);
}

#[test]
fn fit_follows_the_export_pipeline_and_skips_simulated_sessions() {
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    // s0's mission 1 plays site 5 twice: the pipeline excludes that mission, and the fit
    // uses the other two (82 ratings) and says why mission 1 is left out.
    let mut s0 = session("s0", theta, 0.85, 3, 1);
    let records = s0["records"].as_array_mut().unwrap();
    let site5 = records
        .iter()
        .position(|r| r["kind"] == "trial" && r["data"]["mission"] == 1 && r["data"]["site"] == 5)
        .unwrap();
    let mut again = records[site5].clone();
    again["seq"] = json!(records.len());
    records.push(again);
    let mut s1 = session("s1", theta, 0.85, 3, 2);
    s1["participant"]["simulated"] = json!(true);
    let export = json!({"sessions": [s0, s1]});
    let v = fit_json(&export, &[]);
    assert_eq!(v["skipped_simulated"], 1);
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 1);
    assert_eq!(fits[0]["missions"], json!([0, 2]));
    assert_eq!(fits[0]["ratings"], 82);
    assert_eq!(fits[0]["left_out"][0]["mission"], 1);
    let reason = fits[0]["left_out"][0]["reason"].as_str().unwrap();
    assert!(
        reason.starts_with("excluded by the export's rules: "),
        "{reason}"
    );
    assert!(reason.contains("site 5"), "{reason}");
    let v = fit_json(&export, &["--include-simulated"]);
    assert_eq!(v["skipped_simulated"], 0);
    assert_eq!(v["fits"][1]["session_id"], "s1");
    assert_eq!(v["fits"][1]["fitted"], true);
}

fn fit_fails(input: &str, extra: &[&str], needle: &str) {
    let mut args = vec!["fit", "-"];
    args.extend(with_config(extra));
    let (code, out, err) = run(&args, input);
    assert_eq!(code, 2, "{input:.200}: stdout {out:.200} stderr {err}");
    assert!(out.is_empty());
    assert!(err.contains(needle), "`{err}` should name `{needle}`");
}

#[test]
fn fit_rejects_bad_input_naming_it() {
    fit_fails("", &[], "the input is empty");
    fit_fails("{", &[], "invalid JSON input");
    fit_fails(r#"{"groups": {}}"#, &[], "sessions");
    fit_fails(r#"{"sessions": []}"#, &[], "the export holds no session");
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    let mut bad = json!({"sessions": [session("s0", theta, 0.85, 1, 1)]});
    bad["sessions"][0]["records"][3]["data"]["trust_rating"] = json!(1.5);
    fit_fails(
        &bad.to_string(),
        &[],
        "sessions[0].records[3].data.trust_rating",
    );
    // Nobody fitted: exit 2, each session named with its reason.
    let few = json!({"sessions": [session("s9", theta, 0.3, 1, 1)]});
    fit_fails(&few.to_string(), &[], "session s9: the ratings cannot tell");
    let good = json!({"sessions": [session("s0", theta, 0.85, 1, 1)]}).to_string();
    fit_fails(&good, &["--study", "nope"], "--study");
    let (code, _, err) = run(
        &["fit", "/nonexistent/export.json", "--config", user_config()],
        "",
    );
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/export.json"), "{err}");
    fit_fails(&good, &["--preference-noise", "-0.1"], "--preference-noise");
    fit_fails(&good, &["--trust-memory", "1.5"], "--trust-memory");
    // Without the study's config the fit would judge with costs nobody ran: refused.
    let (code, out, err) = run(&["fit", "-"], &good);
    assert_eq!((code, out.as_str()), (2, ""), "{err}");
    assert!(err.contains("fit needs --config FILE"), "{err}");
}

#[test]
fn fit_reads_the_study_config_for_the_costs() {
    // The shipped page config's decision costs (the score's, break-even 0.5) judge s0's weight
    // 0.85 as the test's config (the mission's raw 5 and 15, break-even 0.75) does: deploying
    // at a threat is the success either way. With a health cost of 1, deploying
    // the robot (cost 10 of time) at a threat is worth it only for a weight of 10/11 or more, so
    // for 0.85 every outcome at a threat flips: searching alone becomes the success, deploying
    // the robot the failure.
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    let export = json!({"sessions": [session("s0", theta, 0.85, 3, 1)]});
    let default = fit_json(&export, &[]);
    let page = PAGE;
    assert_eq!(
        fit_json(&export, &["--config", page])["fits"],
        default["fits"]
    );
    let mut config: Value = serde_json::from_str(&std::fs::read_to_string(page).unwrap()).unwrap();
    config["agent"]["costs"] = json!({"health": 1, "time": 10});
    let dir = std::env::temp_dir().join(format!("trustaware-fit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cheap-health.json");
    std::fs::write(&path, config.to_string()).unwrap();
    let cheap = fit_json(&export, &["--config", path.to_str().unwrap()]);
    let successes = |v: &Value| v["fits"][0]["successes"].as_u64().unwrap();
    assert_ne!(
        successes(&cheap),
        successes(&default),
        "{cheap} vs {default}"
    );
    config["mission"]["health_loss"] = json!(-1);
    std::fs::write(&path, config.to_string()).unwrap();
    // The export from a file: the config is refused before stdin would be read.
    let export_path = dir.join("export.json");
    std::fs::write(&export_path, export.to_string()).unwrap();
    let (code, _, err) = run(
        &[
            "fit",
            export_path.to_str().unwrap(),
            "--config",
            path.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 2);
    assert!(err.contains("mission.health_loss"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn simulate(args: &[&str]) -> (i32, String, String) {
    let base = [
        "simulate", "--quiet", "--sims", "4", "--sites", "10", "--seed", "3",
    ];
    run(&[&base[..], args].concat(), "")
}

#[test]
fn simulate_draws_from_a_population_file() {
    // The shipped file as a population gives the shipped sets in their order, so exactly the
    // missions of the default (`--group all`).
    let shipped = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/trust-params-bhat2022.json"
    );
    let (code, default, err) = simulate(&[]);
    assert_eq!(code, 0, "{err}");
    let (code, from_file, err) = simulate(&["--participants", shipped]);
    assert_eq!(code, 0, "{err}");
    // The same rows; the provenance lines say where the humans came from.
    let rows = |csv: &str| -> String { csv.lines().filter(|l| !l.starts_with('#')).collect() };
    assert_eq!(rows(&from_file), rows(&default));
    assert!(from_file.contains("# participants: 45 parameter sets of a population file"));
    assert!(default.contains("# participants: all of the 45 fitted participants"));
    // A fitted file: one participant, so every mission meets that one.
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    let export = json!({"sessions": [session("s0", theta, 0.85, 3, 1)]});
    let fitted = fit_json(&export, &[]);
    let dir = std::env::temp_dir().join(format!("trustaware-pop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fitted.json");
    std::fs::write(&path, fitted.to_string()).unwrap();
    let (code, own, err) = simulate(&["--participants", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(own, default);
    // Bad files exit 2 naming the file and the member.
    let mut bad = fitted.clone();
    bad["groups"]["fitted"][0]["ws"] = json!(-1.0);
    std::fs::write(&path, bad.to_string()).unwrap();
    let (code, _, err) = simulate(&["--participants", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("groups.fitted[0].ws") && err.contains("fitted.json"),
        "{err}"
    );
    std::fs::write(&path, r#"{"groups": {"fitted": []}}"#).unwrap();
    let (code, _, err) = simulate(&["--participants", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("no parameter set"), "{err}");
    let (code, _, err) = simulate(&["--participants", shipped, "--group", "oscillator"]);
    assert_eq!(code, 2);
    assert!(err.contains("--group"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `trustaware pilot` of the shipped study: `participants` people, `extra` options.
fn pilot_export(participants: usize, extra: &[&str]) -> Value {
    let n = participants.to_string();
    let mut args = vec!["pilot", "--study", PAGE, "--participants", &n];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args, "");
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// Each pilot session's true parameters and health weight, from its `simulated_participant`
/// events.
fn truths(export: &Value) -> std::collections::BTreeMap<String, ([f64; 4], f64)> {
    export["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let event = s["records"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["data"]["name"] == "simulated_participant")
                .unwrap();
            let d = &event["data"];
            let id = s["session_id"].as_str().unwrap().to_string();
            (
                id,
                (
                    params(&d["trust_params"]),
                    d["health_weight"].as_f64().unwrap(),
                ),
            )
        })
        .collect()
}

/// What a fit of a pilot export shows against the truth.
struct Recovery {
    /// Participants fitted.
    fitted: usize,
    /// Of them, flagged.
    flagged: usize,
    /// Fitted participants whose weight range had pieces with different outcomes.
    straddling: usize,
    /// Of them, those whose kept piece holds the true weight.
    straddling_right: usize,
    /// The mean z^2 over the unflagged fits' estimates with a standard error.
    mean_z2_unflagged: f64,
    /// The largest |z| of an unflagged fit.
    max_z_unflagged: f64,
}

fn recovery(export: &Value, extra: &[&str]) -> Recovery {
    let truth = truths(export);
    let mut args = vec!["--include-simulated", "--config", PAGE];
    args.extend_from_slice(extra);
    let v = fit_json(export, &args);
    let mut z2_unflagged = Vec::new();
    let mut r = Recovery {
        fitted: 0,
        flagged: 0,
        straddling: 0,
        straddling_right: 0,
        mean_z2_unflagged: 0.0,
        max_z_unflagged: 0.0,
    };
    for f in v["fits"].as_array().unwrap() {
        if f["fitted"] != true {
            continue;
        }
        r.fitted += 1;
        let flagged = !f["flags"].as_array().unwrap().is_empty();
        assert_eq!(f["trusted"], !flagged, "{f}");
        for flag in f["flags"].as_array().unwrap() {
            assert!(
                flag["reason"].as_str().is_some_and(|t| t.len() > 20),
                "{flag}"
            );
        }
        r.flagged += usize::from(flagged);
        let (theta, w) = truth[f["session_id"].as_str().unwrap()];
        let judged = &f["judged_weight"];
        if judged["pieces"].as_u64().unwrap() > 1 {
            r.straddling += 1;
            let kept = [
                judged["kept"][0].as_f64().unwrap(),
                judged["kept"][1].as_f64().unwrap(),
            ];
            r.straddling_right += usize::from(kept[0] <= w && w <= kept[1]);
        }
        let est = params(&f["params"]);
        for (i, k) in PARAMETERS.iter().enumerate() {
            let Some(se) = f["standard_errors"][k].as_f64() else {
                continue;
            };
            let z = (est[i] - theta[i]) / se;
            if !flagged {
                z2_unflagged.push(z * z);
                r.max_z_unflagged = r.max_z_unflagged.max(z.abs());
            }
        }
    }
    r.mean_z2_unflagged = z2_unflagged.iter().sum::<f64>() / z2_unflagged.len() as f64;
    r
}

/// The tolerance of the pilot recovery checks: over 100+ fitted participants (400+ z-scores,
/// correlated within a participant, so the mean's sampling SD is some 0.1-0.2), the mean z^2 of
/// the fits `fit` does not flag lies in [0.5, 2] (the band of [`check_calibrated`]), no
/// unflagged estimate is more than 6 standard errors off (a normal's 2e-9; the seeds are
/// fixed), and at most a tenth of the fits are flagged, so that flags cannot hide a broken
/// fit.
fn check_pilot_recovery(r: &Recovery) {
    assert!(r.fitted >= 100, "{} fitted", r.fitted);
    assert!(
        (0.5..=2.0).contains(&r.mean_z2_unflagged),
        "mean z^2 {}",
        r.mean_z2_unflagged
    );
    assert!(r.max_z_unflagged < 6.0, "max |z| {}", r.max_z_unflagged);
    assert!(
        r.flagged * 10 <= r.fitted,
        "{} of {} flagged",
        r.flagged,
        r.fitted
    );
}

#[test]
fn fit_is_calibrated_under_the_pilots_preference_noise() {
    // The pilot's people report their preference within 0.05 of the weight they judge by, so
    // a report near the break-even (0.5) leaves each threat site's outcome open: the fit must
    // find the side from the ratings. Seen in the pilot: people straddling it, nearly all put
    // on their true side.
    let export = pilot_export(240, &["--seed", "1"]);
    let r = recovery(&export, &[]);
    check_pilot_recovery(&r);
    assert!(r.straddling >= 5, "{} straddling", r.straddling);
    assert!(
        r.straddling_right + 1 >= r.straddling,
        "{} of {} straddling on their side",
        r.straddling_right,
        r.straddling
    );
    // Told the reports are exact (`--preference-noise 0`), the fit finds them differing by more
    // than rounding for most people and flags them so (the range it then takes, from the
    // lowest report to the highest, still holds the weight).
    let exact = recovery(&export, &["--preference-noise", "0"]);
    assert!(
        exact.flagged * 2 > exact.fitted,
        "{} of {}",
        exact.flagged,
        exact.fitted
    );
}

#[test]
fn fit_is_calibrated_when_the_report_is_the_weight() {
    // No preference noise: the report is the weight to the slider's hundredth. The fit, still
    // allowing 0.05, is calibrated; so it is for a population of weights near the break-even.
    let exact = pilot_export(240, &["--seed", "2", "--preference-noise", "0"]);
    check_pilot_recovery(&recovery(&exact, &[]));
    let middle = pilot_export(200, &["--seed", "3", "--health-weight", "beta:2,2"]);
    check_pilot_recovery(&recovery(&middle, &[]));
}

#[test]
fn fit_is_calibrated_when_people_carry_trust_between_missions() {
    // People who carry half of a mission's trust into the next: fitted as such (the counts a
    // mission carries in added), the fit is calibrated. Fitted as if each mission started
    // afresh, the same ratings are fitted worse (a lower likelihood for nearly everyone): the
    // carried trust is real signal the memory-free model cannot place.
    let export = pilot_export(200, &["--seed", "5", "--trust-memory", "0.5"]);
    check_pilot_recovery(&recovery(&export, &["--trust-memory", "0.5"]));
    let ll = |extra: &[&str]| -> std::collections::BTreeMap<String, f64> {
        let mut args = vec!["--include-simulated", "--config", PAGE];
        args.extend_from_slice(extra);
        fit_json(&export, &args)["fits"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|f| f["fitted"] == true)
            .map(|f| {
                let id = f["session_id"].as_str().unwrap().to_string();
                (id, f["ln_likelihood"].as_f64().unwrap())
            })
            .collect()
    };
    let (with, without) = (ll(&["--trust-memory", "0.5"]), ll(&[]));
    let both: Vec<(&f64, &f64)> = with
        .iter()
        .filter_map(|(id, a)| without.get(id).map(|b| (a, b)))
        .collect();
    let better = both.iter().filter(|(a, b)| a > b).count();
    assert!(
        both.len() >= 100 && better * 10 >= both.len() * 8,
        "{better} of {}",
        both.len()
    );
}

#[test]
fn fit_leaves_out_sessions_of_another_config() {
    // A pilot's sessions carry their config's hash as the page's do. Fitted with another
    // config, each is left out naming both hashes, and with nobody left the command exits 2
    // naming them; a session whose hash was forged does not stop the others' fit.
    let export = pilot_export(3, &["--seed", "4"]);
    let hash = export["sessions"][0]["config_hash"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(hash.starts_with("sha256:"), "{hash}");
    fit_fails(
        &export.to_string(),
        &["--include-simulated", "--config", user_config()],
        &format!("session pilot-4-00000: ran another study config (config_hash {hash}"),
    );
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    let mut forged = session("s1", theta, 0.85, 3, 2);
    forged["config_hash"] = json!("sha256:forged");
    let export = json!({"sessions": [session("s0", theta, 0.85, 3, 1), forged]});
    let v = fit_json(&export, &[]);
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits[0]["fitted"], true, "{}", fits[0]);
    assert_eq!(fits[1]["fitted"], false);
    let reason = fits[1]["reason"].as_str().unwrap();
    assert!(
        reason.starts_with(
            "ran another study config (config_hash sha256:forged; --config's is sha256:"
        ),
        "{reason}"
    );
    assert_eq!(v["groups"]["fitted"].as_array().unwrap().len(), 1);
}

#[test]
fn a_population_plays_only_studies_that_judge_as_it_was_fitted() {
    // fit writes how outcomes were judged; pilot and power refuse the file for a study that
    // judges otherwise (the test config's break-even 0.75 against the shipped 0.5), naming
    // the field, and take it for the study it was fitted with.
    let theta = TrustParams::new(40.0, 20.0, 10.0, 12.0).unwrap();
    let export = json!({"sessions": [session("s0", theta, 0.85, 3, 1)]});
    let fitted = fit_json(&export, &[]);
    assert_eq!(
        fitted["judged_with"]["decision_costs"],
        json!({"health": 5.0, "time": 15.0})
    );
    assert_eq!(fitted["judged_with"]["performance_rule"], "observed");
    let dir = std::env::temp_dir().join(format!("trustaware-judged-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fitted.json");
    std::fs::write(&path, fitted.to_string()).unwrap();
    let file = path.to_str().unwrap();
    let (code, out, err) = run(
        &[
            "pilot",
            "--study",
            user_config(),
            "--participants",
            "2",
            "--participants-file",
            file,
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(&format!("{}", theta.alpha0)),
        "the member plays"
    );
    for command in [
        &["pilot", "--study", PAGE, "--participants", "2"][..],
        &[
            "power",
            "--study",
            PAGE,
            "--participants",
            "6",
            "--replications",
            "2",
            "--quiet",
        ][..],
    ] {
        let args = [command, &["--participants-file", file][..]].concat();
        let (code, out, err) = run(&args, "");
        assert_eq!((code, out.as_str()), (2, ""), "{err}");
        assert!(
            err.contains("invalid `judged_with`") && err.contains("fitted.json"),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
