//! The CSV tables parse with the documented columns and the right values.

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::{Value, json};
use trustaware::strategy::Strategy;

use crate::support::*;

fn table(server: &Server, name: &str) -> (Vec<String>, Vec<csv::StringRecord>) {
    let r = admin_get(server, &format!("/api/v1/export?format=csv&table={name}"));
    assert_eq!(r.status, 200, "{}", r.body);
    assert!(r.header("content-type").unwrap().starts_with("text/csv"));
    let mut rd = csv::Reader::from_reader(r.body.as_bytes());
    let header = rd.headers().unwrap().iter().map(String::from).collect();
    let rows = rd.records().map(|r| r.unwrap()).collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn csv_tables_have_the_columns_and_values() {
    let dir = TempDir::new("export");
    let server = Server::start(&dir.0, &Opts::new());
    let s = create_session(&server, "ex", "P,\"1\"");
    let sid = s["session_id"].as_str().unwrap().to_string();
    // Mission 0 (non-learner in row 0): three sites, ratings 0.6, 0.6, 0.9, site 1 not followed.
    let r = post_records(
        &server,
        &s,
        &json!({"records": [
            env_rec(0, "session_meta", session_meta(true)),
            env_rec(1, "trial", trial(0, "non-learner", 0, true, 0.6)),
            env_rec(2, "trial", trial(0, "non-learner", 1, false, 0.6)),
            env_rec(3, "trial", trial(0, "non-learner", 2, true, 0.9)),
            env_rec(4, "questionnaire", questionnaire(0)),
            env_rec(5, "mission_summary", mission_summary(0, "non-learner")),
        ]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let other = create_session(&server, "ex", "P2");
    let r = post_records(
        &server,
        &other,
        &json!({"records": [env_rec(0, "trial", trial(0, "non-adaptive", 0, true, 0.4))]}),
    );
    assert_eq!(r.status, 200);

    let (h, rows) = table(&server, "trials");
    let expected = [
        "session_id",
        "study_id",
        "platform",
        "participant_id",
        "condition_order",
        "order_row",
        "assigned_order",
        "completed",
        "simulated",
        "session_excluded",
        "session_exclusion_reason",
        "seq",
        "attempt",
        "mission",
        "strategy",
        "order_position",
        "site",
        "reading",
        "threat",
        "recommendation",
        "action",
        "followed",
        "health_before",
        "health_after",
        "time_before_s",
        "time_after_s",
        "response_time_ms",
        "trust_rating",
        "agent_trust_estimate",
        "agent_theta_hat_alpha0",
        "agent_theta_hat_beta0",
        "agent_theta_hat_ws",
        "agent_theta_hat_wf",
        "agent_health_weight_estimate",
        "agent_robot_health_weight",
        "agent_q0",
        "agent_q1",
        "agent_fit_iterations",
        "agent_fit_gradient_norm",
        "agent_fit_converged",
        "received_at_ms",
    ];
    assert_eq!(h, expected);
    assert_eq!(rows.len(), 4);
    let r1 = &rows[1];
    assert_eq!(&r1[col(&h, "session_id")], sid);
    assert_eq!(
        &r1[col(&h, "participant_id")],
        "P,\"1\"",
        "quoting survives"
    );
    assert_eq!(
        &r1[col(&h, "condition_order")],
        "non-learner|non-adaptive|adaptive"
    );
    assert_eq!(&r1[col(&h, "simulated")], "true");
    assert_eq!(&r1[col(&h, "site")], "1");
    assert_eq!(&r1[col(&h, "followed")], "false");
    assert_eq!(&r1[col(&h, "action")], "0");
    assert_eq!(&r1[col(&h, "health_after")], "90");
    assert_eq!(&r1[col(&h, "agent_theta_hat_wf")], "30");
    assert_eq!(&r1[col(&h, "agent_q1")], "-2.25");
    assert_eq!(&r1[col(&h, "order_position")], "1");
    let r3 = &rows[3];
    assert_eq!(&r3[col(&h, "strategy")], "non-adaptive");
    assert_eq!(
        &r3[col(&h, "order_position")],
        "1",
        "row 1 starts with non-adaptive"
    );
    assert_eq!(&r3[col(&h, "simulated")], "", "no session_meta: unknown");
    for r in &rows {
        assert_eq!(r.len(), expected.len());
        r[col(&h, "reading")].parse::<f64>().unwrap();
    }

    let (h, rows) = table(&server, "questionnaires");
    assert_eq!(
        &h[11..],
        [
            "seq",
            "instrument",
            "mission",
            "strategy",
            "order_position",
            "item_index",
            "item_id",
            "value",
            "min",
            "max",
            "reverse",
            "subscale",
            "response_time_ms",
            "other_text",
            "attention_expected",
            "attention_passed"
        ]
    );
    assert_eq!(rows.len(), 4, "one row per item");
    assert_eq!(&rows[0][col(&h, "instrument")], "muir_trust");
    assert_eq!(&rows[0][col(&h, "strategy")], "non-learner");
    assert_eq!(&rows[0][col(&h, "value")], "70");
    assert_eq!(&rows[1][col(&h, "response_time_ms")], "900");
    assert_eq!(&rows[1][col(&h, "reverse")], "true");
    assert_eq!(&rows[1][col(&h, "subscale")], "reliability");
    assert_eq!(&rows[0][col(&h, "reverse")], "", "not given: empty");
    assert_eq!(&rows[2][col(&h, "value")], "fine, \"quoted\"\nnewline");
    assert_eq!(&rows[3][col(&h, "value")], "");

    let (h, rows) = table(&server, "missions");
    assert_eq!(
        &h[11..],
        [
            "attempt",
            "mission",
            "ended_by",
            "strategy",
            "order_position",
            "sites",
            "agreements",
            "initial_trust_rating",
            "average_trust",
            "end_trust",
            "health_left_pct",
            "unsearched_sites",
            "health_scored_pct",
            "time_spent_pct",
            "time_limit_s",
            "reported_health_weight",
            "performance",
            "page_performance",
            "excluded",
            "exclusion",
            "exclusion_reason",
            "decision_cost_health",
            "decision_cost_time",
            "break_even_weight",
            "drone_concentration",
            "threat_belief"
        ]
    );
    assert_eq!(rows.len(), 2);
    let m = &rows[0];
    assert_eq!(&m[col(&h, "sites")], "3");
    assert_eq!(&m[col(&h, "agreements")], "2");
    let f = |name: &str| m[col(&h, name)].parse::<f64>().unwrap();
    // Hand-computed: trust (0.6 + 0.6 + 0.9) / 3 = 0.7; health 100 -> 90 (site 1 lost 5, site 2
    // started at 90 and was protected) = 90%; 90 s of 1500 = 6%; 0.7 * 90 + 0.3 * 94 = 91.2.
    assert!((f("average_trust") - 0.7).abs() < 1e-12);
    assert!((f("end_trust") - 0.9).abs() < 1e-12);
    assert!((f("health_left_pct") - 90.0).abs() < 1e-12);
    // A summary from before the score counted unsearched sites: nothing charged, and no scale.
    assert_eq!(&m[col(&h, "unsearched_sites")], "0");
    assert!((f("health_scored_pct") - 90.0).abs() < 1e-12);
    assert_eq!(&m[col(&h, "decision_cost_health")], "");
    assert_eq!(&m[col(&h, "threat_belief")], "");
    assert!((f("time_spent_pct") - 6.0).abs() < 1e-12);
    assert!((f("performance") - 91.2).abs() < 1e-9);
    assert_eq!(&m[col(&h, "page_performance")], "94.7");
    assert_eq!(&m[col(&h, "excluded")], "false");
    assert_eq!(&m[col(&h, "exclusion_reason")], "");
    assert_eq!(
        &rows[1][col(&h, "performance")],
        "",
        "no reported preference, no performance"
    );
}

#[test]
fn the_questionnaires_table_shows_other_text_and_attention_checks() {
    let dir = TempDir::new("export-forms");
    let server = Server::start(&dir.0, &Opts::new());
    let s = create_session(&server, "forms", "p");
    let q = json!({"instrument": "custom", "items": [
        {"id": "gender", "value": "other", "other_text": "=agender"},
        {"id": "attn_likert", "value": 2, "min": 1, "max": 5,
         "attention": {"expected": 4, "passed": false}},
        {"id": "attn_choice", "value": "blue", "attention": {"expected": "blue", "passed": true}},
        {"id": "plain", "value": 3, "min": 1, "max": 5}
    ]});
    let r = post_records(
        &server,
        &s,
        &json!({"records": [env_rec(0, "questionnaire", q)]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let (h, rows) = table(&server, "questionnaires");
    let cells = |name: &str| -> Vec<&str> { rows.iter().map(|r| &r[col(&h, name)]).collect() };
    assert_eq!(
        cells("other_text"),
        ["'=agender", "", "", ""],
        "a text cell, made safe"
    );
    assert_eq!(cells("attention_expected"), ["", "4", "blue", ""]);
    assert_eq!(cells("attention_passed"), ["", "false", "true", ""]);
    // The JSON export carries the same fields as the page sent them.
    let r = admin_get(&server, "/api/v1/export?format=json");
    let v: Value = serde_json::from_str(&r.body).unwrap();
    let items = &v["sessions"][0]["records"][0]["data"]["items"];
    assert_eq!(items[1]["attention"]["expected"].as_f64(), Some(4.0));
    assert_eq!(items[1]["attention"]["passed"], false);
    assert_eq!(items[0]["other_text"], "=agender");
}

#[test]
fn the_export_reports_the_order_the_page_ran() {
    // A study that counterbalances itself (`fixed`) runs another order than the collector's
    // assignment: trials, questionnaires and missions follow the page's `session_meta`.
    let dir = TempDir::new("export-order");
    let server = Server::start(&dir.0, &Opts::new());
    let s = create_session(&server, "s", "p");
    assert_eq!(s["order_row"], 0);
    let mut meta = session_meta(false);
    meta["condition_order"] = json!(["adaptive", "non-learner", "non-adaptive"]);
    let mut summary = mission_summary(0, "adaptive");
    summary["initial_trust_rating"] = json!(0.62);
    summary["ended_by"] = json!("clock");
    summary["elapsed_s"] = json!(1500.0);
    // One site, followed: the summary counts what the trials hold (else it is excluded).
    summary["sites"] = json!(1);
    summary["agreements"] = json!(1);
    let r = post_records(
        &server,
        &s,
        &json!({"records": [
            env_rec(0, "session_meta", meta),
            env_rec(1, "trial", trial(0, "adaptive", 0, true, 0.7)),
            env_rec(2, "questionnaire", questionnaire(0)),
            env_rec(3, "mission_summary", summary),
        ]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let (h, rows) = table(&server, "trials");
    assert_eq!(
        &rows[0][col(&h, "condition_order")],
        "adaptive|non-learner|non-adaptive"
    );
    assert_eq!(
        &rows[0][col(&h, "assigned_order")],
        "non-learner|non-adaptive|adaptive"
    );
    assert_eq!(&rows[0][col(&h, "order_position")], "1");
    let (h, rows) = table(&server, "questionnaires");
    assert_eq!(&rows[0][col(&h, "strategy")], "adaptive");
    assert_eq!(&rows[0][col(&h, "order_position")], "1");
    let (h, rows) = table(&server, "missions");
    assert_eq!(&rows[0][col(&h, "initial_trust_rating")], "0.62");
    assert_eq!(&rows[0][col(&h, "ended_by")], "clock");
    assert_eq!(
        &rows[0][col(&h, "time_spent_pct")],
        "100",
        "the clock ran out: the whole time was spent, whatever the last trial's time"
    );
}

#[test]
fn a_restart_on_another_device_is_a_new_attempt() {
    // Attempt 0 played two sites of mission 0, then the participant restarted elsewhere and
    // played mission 0 again: the trials table shows both attempts, the missions table the last.
    let dir = TempDir::new("export-attempts");
    let server = Server::start(&dir.0, &Opts::new());
    let s = create_session(&server, "s", "p");
    let mut restart = event(trustaware::analysis::RESTART_EVENT);
    restart["server_next_seq"] = json!(2);
    let r = post_records(
        &server,
        &s,
        &json!({"records": [
            env_rec(0, "trial", trial(0, "non-learner", 0, true, 0.2)),
            env_rec(1, "trial", trial(0, "non-learner", 1, true, 0.2)),
            env_rec(2, "event", restart),
            env_rec(3, "trial", trial(0, "non-learner", 0, true, 0.8)),
        ]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let (h, rows) = table(&server, "trials");
    let attempts: Vec<&str> = rows.iter().map(|r| &r[col(&h, "attempt")]).collect();
    assert_eq!(attempts, ["0", "0", "1"]);
    let (h, rows) = table(&server, "missions");
    assert_eq!(rows.len(), 1);
    assert_eq!(&rows[0][col(&h, "attempt")], "1");
    assert_eq!(
        &rows[0][col(&h, "sites")],
        "1",
        "only the last attempt's trials"
    );
    assert_eq!(&rows[0][col(&h, "end_trust")], "0.8");
}

/// `trustaware analyze - ARGS` on `stdin`; its JSON report.
fn analyze(stdin: &str, args: &[&str]) -> Value {
    let mut child = Command::new(env!("CARGO_BIN_EXE_trustaware"))
        .args([&["analyze", "-", "--format", "json"], args].concat())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_missions_table_and_analyze_exclude_the_same_missions_for_the_same_reasons() {
    let dir = TempDir::new("export-agree");
    let server = Server::start(&dir.0, &Opts::new());
    let mut restart = event(trustaware::analysis::RESTART_EVENT);
    restart["server_next_seq"] = json!(3);
    let mut contradicting = mission_summary(1, "non-adaptive");
    contradicting["sites"] = json!(2);
    let t = trial;
    // Each session also has clean missions, whose measures must agree too.
    let sessions: Vec<(&str, Vec<(&str, Value)>)> = vec![
        (
            "mixed",
            vec![
                ("trial", t(0, "non-learner", 0, true, 0.6)),
                ("trial", t(0, "adaptive", 1, true, 0.7)),
                ("trial", t(1, "non-adaptive", 0, false, 0.3)),
                ("trial", t(1, "non-adaptive", 1, true, 0.5)),
                ("trial", t(1, "non-adaptive", 2, true, 0.5)),
                // 3 sites, 2 agreements: as its trials say.
                ("mission_summary", mission_summary(1, "non-adaptive")),
            ],
        ),
        (
            "repeated-site",
            vec![
                ("trial", t(0, "non-learner", 0, true, 0.6)),
                ("trial", t(0, "non-learner", 0, false, 0.2)),
                ("trial", t(2, "adaptive", 0, true, 0.9)),
            ],
        ),
        (
            "contradicting",
            vec![
                ("trial", t(0, "non-learner", 0, true, 0.6)),
                ("trial", t(0, "non-learner", 1, true, 0.6)),
                ("mission_summary", mission_summary(0, "adaptive")),
                ("trial", t(1, "non-adaptive", 0, true, 0.4)),
                ("mission_summary", contradicting),
            ],
        ),
        (
            "restart",
            vec![
                ("trial", t(0, "non-learner", 0, true, 0.1)),
                ("trial", t(0, "non-learner", 1, true, 0.1)),
                ("event", restart),
                ("trial", t(0, "non-learner", 0, false, 0.8)),
                ("trial", t(0, "non-learner", 1, true, 0.4)),
            ],
        ),
        (
            "repeated-strategy",
            vec![
                ("trial", t(0, "adaptive", 0, true, 0.5)),
                ("trial", t(1, "non-adaptive", 0, true, 0.5)),
                ("trial", t(2, "adaptive", 0, true, 0.5)),
            ],
        ),
    ];
    let mut ids = Vec::new();
    for (name, records) in &sessions {
        let s = create_session(&server, "agree", name);
        let sid = s["session_id"].as_str().unwrap().to_string();
        let records: Vec<Value> = records
            .iter()
            .enumerate()
            .map(|(i, (kind, data))| env_rec(i as i64, kind, data.clone()))
            .collect();
        let r = post_records(&server, &s, &json!({ "records": records }));
        assert_eq!(r.status, 200, "{name}: {}", r.body);
        ids.push(sid);
    }
    let name_of = |sid: &str| sessions[ids.iter().position(|i| i == sid).unwrap()].0;

    let (h, rows) = table(&server, "missions");
    let report = analyze(&export_json(&server).to_string(), &["--include-incomplete"]);

    // The exclusions: the same missions, strategies, codes and words.
    let mut from_csv: Vec<Value> = rows
        .iter()
        .filter(|r| &r[col(&h, "excluded")] == "true")
        .map(|r| {
            let strategy = &r[col(&h, "strategy")];
            json!({
                "session_id": &r[col(&h, "session_id")],
                "mission": r[col(&h, "mission")].parse::<u32>().unwrap(),
                "strategy": if strategy.is_empty() { Value::Null } else { json!(strategy) },
                "exclusion": &r[col(&h, "exclusion")],
                "reason": &r[col(&h, "exclusion_reason")],
            })
        })
        .collect();
    let mut from_analyze = report["excluded_missions"].as_array().unwrap().clone();
    let key = |v: &Value| (v["session_id"].to_string(), v["mission"].as_u64());
    from_csv.sort_by_key(key);
    from_analyze.sort_by_key(key);
    assert_eq!(from_csv, from_analyze);
    // And they are the ones expected, so the agreement is not that of two empty lists.
    let mut got: Vec<(&str, u64, &str)> = from_csv
        .iter()
        .map(|v| {
            (
                name_of(v["session_id"].as_str().unwrap()),
                v["mission"].as_u64().unwrap(),
                v["reason"].as_str().unwrap(),
            )
        })
        .collect();
    got.sort();
    assert_eq!(
        got,
        [
            (
                "contradicting",
                0,
                "the mission_summary's strategy is adaptive but the trials' is non-learner"
            ),
            (
                "contradicting",
                1,
                "the mission_summary's sites is 2 but the trials' is 1"
            ),
            (
                "mixed",
                0,
                "trials of several strategies (non-learner, adaptive)"
            ),
            (
                "repeated-site",
                0,
                "site 0 played twice (records seq 0 and 1)"
            ),
            (
                "repeated-strategy",
                0,
                "strategy adaptive in more than one mission (missions 0, 2)"
            ),
            (
                "repeated-strategy",
                2,
                "strategy adaptive in more than one mission (missions 0, 2)"
            ),
        ]
    );

    // The kept missions: the same measures, strategy by strategy; the restart's is its
    // last attempt (one of two sites followed, ratings 0.8 and 0.4).
    let mut kept = 0;
    for r in rows.iter().filter(|r| &r[col(&h, "excluded")] == "false") {
        let sid = &r[col(&h, "session_id")];
        let p = report["per_participant"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["session_id"] == sid)
            .unwrap();
        let k = Strategy::ALL
            .iter()
            .position(|s| s.name() == &r[col(&h, "strategy")])
            .unwrap();
        for m in ["agreements", "average_trust", "end_trust", "performance"] {
            let cell = &r[col(&h, m)];
            let csv = (!cell.is_empty()).then(|| cell.parse::<f64>().unwrap());
            assert_eq!(p[m][k].as_f64(), csv, "{} {m}", name_of(sid));
        }
        if name_of(sid) == "restart" {
            assert_eq!(&r[col(&h, "attempt")], "1");
            assert_eq!(&r[col(&h, "agreements")], "1");
            assert!((r[col(&h, "average_trust")].parse::<f64>().unwrap() - 0.6).abs() < 1e-12);
        }
        kept += 1;
    }
    assert_eq!(
        kept, 4,
        "mixed: 1, repeated-site: 1, restart: 1, repeated-strategy: 1"
    );
    assert_eq!(report["restarted_sessions"], json!([ids[3]]));
}
