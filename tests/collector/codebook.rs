//! The codebook and the tables it describes: every cell of every CSV table is of the type its
//! codebook column states (empty only where the column may be empty), the wide, sessions and
//! events tables hold what the records say, and `study=` keeps one study's sessions.

use std::collections::BTreeMap;

use serde_json::{Value, json};
use trustaware::collector::columns;

use crate::support::*;

/// Two studies' files (`cb-a`, `cb-b`) and a server serving both.
fn two_studies(dir: &TempDir) -> Server {
    let mut opts = Opts::new();
    for id in ["cb-a", "cb-b"] {
        let path = dir.0.join(format!("{id}.json"));
        std::fs::write(
            &path,
            json!({"study_id": id, "completion_code": "CB0001"}).to_string(),
        )
        .unwrap();
        opts = opts.arg("--study").arg(path.to_str().unwrap());
    }
    Server::start(&dir.0, &opts)
}

fn participant_session(server: &Server, study: &str, id: &str) -> Value {
    let r = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": study, "participant": {"platform": "prolific", "id": id}}),
    );
    assert_eq!(r.status, 201, "{}", r.body);
    r.json()
}

/// A session of every record kind: three missions of three sites (the third mission's
/// second site unrated), a questionnaire per mission, two hidden-tab pauses and a client
/// timestamp on one event.
fn full_records() -> Value {
    let strategies = ["non-learner", "non-adaptive", "adaptive"];
    let mut records = vec![env_rec(0, "session_meta", session_meta(false))];
    let mut pause = env_rec(
        1,
        "event",
        json!({"name": "clock_paused", "phase": "deciding", "mission": 0, "site": 1, "paused_ms": 1200}),
    );
    pause["client_ts"] = json!(1_700_000_000_123i64);
    records.push(pause);
    for (m, s) in strategies.iter().enumerate() {
        let m = m as u32;
        for site in 0..3 {
            let mut t = trial(m, s, site, site != 1, 0.5 + 0.1 * f64::from(site));
            if m == 2 && site == 1 {
                t["trust_rating"] = Value::Null;
            }
            records.push(env_rec(records.len() as i64, "trial", t));
        }
        records.push(env_rec(
            records.len() as i64,
            "questionnaire",
            questionnaire(m),
        ));
        let mut summary = mission_summary(m, s);
        summary["agreements"] = json!(2);
        records.push(env_rec(records.len() as i64, "mission_summary", summary));
    }
    records.push(env_rec(
        records.len() as i64,
        "event",
        json!({"name": "clock_paused", "phase": "searching", "mission": 2, "site": 0, "paused_ms": 1800}),
    ));
    // Problems: a storage failure and two seq conflicts.
    for name in ["storage_unavailable", "seq_conflict", "seq_conflict"] {
        records.push(env_rec(records.len() as i64, "event", event(name)));
    }
    json!({ "records": records })
}

fn table(server: &Server, query: &str) -> (Vec<String>, Vec<csv::StringRecord>) {
    let r = admin_get(server, &format!("/api/v1/export?format=csv&{query}"));
    assert_eq!(r.status, 200, "{query}: {}", r.body);
    let mut rd = csv::Reader::from_reader(r.body.as_bytes());
    let header = rd.headers().unwrap().iter().map(String::from).collect();
    (header, rd.records().map(|r| r.unwrap()).collect())
}

/// The rows of a table as maps from column to cell.
fn named(header: &[String], rows: &[csv::StringRecord]) -> Vec<BTreeMap<String, String>> {
    rows.iter()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn every_cell_of_every_table_is_of_its_codebook_column() {
    let dir = TempDir::new("codebook");
    let server = two_studies(&dir);
    let a = participant_session(&server, "cb-a", "PA");
    assert_eq!(post_records(&server, &a, &full_records()).status, 200);
    let b = participant_session(&server, "cb-b", "PB");
    let one = json!({"records": [env_rec(0, "trial", trial(0, "non-adaptive", 0, true, 0.4))]});
    assert_eq!(post_records(&server, &b, &one).status, 200);

    let tables = columns::tables();
    assert_eq!(
        tables.iter().map(|t| t.name).collect::<Vec<_>>(),
        [
            "trials",
            "questionnaires",
            "missions",
            "wide",
            "sessions",
            "events"
        ]
    );
    for t in &tables {
        let (header, rows) = table(&server, &format!("table={}", t.name));
        assert_eq!(
            header,
            t.header(),
            "{}: the header is the codebook's",
            t.name
        );
        assert!(!rows.is_empty(), "{} has rows", t.name);
        for row in &rows {
            for (cell, c) in row.iter().zip(&t.columns) {
                if cell.is_empty() {
                    assert!(c.optional, "{}.{} is empty in {row:?}", t.name, c.name);
                } else if let Err(e) = c.ty.check(cell) {
                    panic!("{}.{}: {e}", t.name, c.name);
                }
            }
        }
    }

    // The endpoint serves the same codebook, in both formats.
    let csv = admin_get(&server, "/api/v1/codebook?format=csv");
    assert_eq!(csv.status, 200);
    assert!(csv.header("content-type").unwrap().starts_with("text/csv"));
    assert_eq!(csv.body, columns::codebook_csv());
    let md = admin_get(&server, "/api/v1/codebook");
    assert_eq!(md.body, columns::codebook_markdown());
    assert!(
        md.body.contains("| `average_trust_adaptive` |"),
        "the wide table is listed"
    );
}

#[test]
fn the_wide_sessions_and_events_tables_hold_what_the_records_say() {
    let dir = TempDir::new("codebook-tables");
    let server = two_studies(&dir);
    let a = participant_session(&server, "cb-a", "PA");
    assert_eq!(post_records(&server, &a, &full_records()).status, 200);

    // Wide: each strategy's measures are the missions table's row of that strategy.
    let (h, rows) = table(&server, "table=missions");
    let missions = named(&h, &rows);
    assert_eq!(missions.len(), 3);
    let (h, rows) = table(&server, "table=wide");
    let wide = named(&h, &rows);
    assert_eq!(wide.len(), 1, "one row per session");
    for m in &missions {
        let strategy = m["strategy"].replace('-', "_");
        for measure in columns::wide_measures() {
            let cell = &wide[0][&format!("{}_{strategy}", measure.name)];
            assert_eq!(cell, &m[&measure.name], "{} of {strategy}", measure.name);
        }
    }
    // Ratings 0.5, 0.6, 0.7: the average 0.6; the adaptive mission's middle site unrated.
    let avg: f64 = wide[0]["average_trust_non_learner"].parse().unwrap();
    assert!((avg - 0.6).abs() < 1e-12, "{avg}");
    let avg: f64 = wide[0]["average_trust_adaptive"].parse().unwrap();
    assert!((avg - 0.6).abs() < 1e-12, "(0.5 + 0.7) / 2: {avg}");

    // Sessions: the two pauses, the page's window and version.
    let (h, rows) = table(&server, "table=sessions");
    let s = &named(&h, &rows)[0];
    assert_eq!(s["tab_hidden_count"], "2");
    assert_eq!(s["tab_hidden_ms"], "3000");
    assert_eq!(
        (s["problem_events"].as_str(), s["problem_kinds"].as_str()),
        ("3", "seq_conflict|storage_unavailable")
    );
    assert_eq!(s["records"], "21");
    assert_eq!(
        (s["window_width"].as_str(), s["window_height"].as_str()),
        ("1280", "800")
    );
    assert_eq!(s["app_version"], "0.1.0");
    assert_eq!(s["completed_at_ms"], "", "not completed");

    // Events: both pauses, the first with the page's timestamp and mission.
    let (h, rows) = table(&server, "table=events");
    let events = named(&h, &rows);
    assert_eq!(events.len(), 5);
    assert_eq!(events[0]["name"], "clock_paused");
    assert_eq!(events[0]["client_ts"], "1700000000123");
    assert_eq!(events[0]["mission"], "0");
    assert_eq!(events[1]["mission"], "2");
    let data: Value = serde_json::from_str(&events[1]["data"]).unwrap();
    assert_eq!(data["paused_ms"], 1800);
}

#[test]
fn study_keeps_one_studys_sessions_and_names_a_bad_one() {
    let dir = TempDir::new("codebook-study");
    let server = two_studies(&dir);
    for (study, id) in [("cb-a", "PA"), ("cb-b", "PB"), ("cb-b", "PC")] {
        let s = participant_session(&server, study, id);
        let one = json!({"records": [env_rec(0, "trial", trial(0, "non-learner", 0, true, 0.4))]});
        assert_eq!(post_records(&server, &s, &one).status, 200);
    }
    for (query, want) in [
        ("table=trials&study=cb-b", vec!["PB", "PC"]),
        ("table=sessions&study=cb-a", vec!["PA"]),
        ("table=sessions", vec!["PA", "PB", "PC"]),
    ] {
        let (h, rows) = table(&server, query);
        let ids: Vec<String> = named(&h, &rows)
            .iter()
            .map(|r| r["participant_id"].clone())
            .collect();
        assert_eq!(ids, want, "{query}");
    }
    let json = admin_get(&server, "/api/v1/export?format=json&study=cb-a").json();
    let sessions = json["sessions"].as_array().unwrap();
    assert_eq!(sessions.len(), 1);
    assert_eq!(sessions[0]["study_id"], "cb-a");

    let long = "x".repeat(5000);
    // A well-formed id of no study file and no session is a typo (404), not an empty export.
    for (query, status) in [
        ("format=csv&study=cb-c".to_string(), 404),
        ("format=csv&study=".to_string(), 400),
        (format!("format=json&study={long}"), 400),
        ("format=csv&study=%3Cscript%3E".to_string(), 400),
    ] {
        let r = admin_get(&server, &format!("/api/v1/export?{query}"));
        assert_eq!(r.status, status, "{query}: {}", r.body);
        assert_eq!(r.json()["field"], "study", "{query}");
        assert!(
            r.body.len() < 1000,
            "the error does not echo a long id: {}",
            r.body.len()
        );
    }
    let r = admin_get(&server, "/api/v1/export?format=csv&table=codebook");
    assert_eq!(r.status, 400);
    assert!(
        r.body
            .contains("trials, questionnaires, missions, wide, sessions, events"),
        "{}",
        r.body
    );
}

#[test]
fn the_codebook_is_for_the_admin_only_and_names_a_bad_format() {
    let dir = TempDir::new("codebook-auth");
    let server = two_studies(&dir);
    let url = server.url("/api/v1/codebook");
    assert_eq!(request("GET", &url, &[], None).status, 401);
    let wrong = request(
        "GET",
        &url,
        &[("Authorization", "Bearer wrong-token-0123456789")],
        None,
    );
    assert_eq!(wrong.status, 403);
    for (query, field) in [("format=xml", "format"), ("table=trials", "table")] {
        let r = admin_get(&server, &format!("/api/v1/codebook?{query}"));
        assert_eq!(r.status, 400, "{query}");
        assert_eq!(r.json()["field"], field, "{query}");
    }
}
