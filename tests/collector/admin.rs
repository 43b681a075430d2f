//! The console's API (`/api/v1/admin/*`, docs/api.md): the token on every endpoint, hostile
//! parameters, the overview, sessions and problems following sessions on a manual clock, and
//! an exclusion that reaches the export, the approvals and the next assignment.

use std::path::Path;
use std::time::Duration;

use serde_json::{Value, json};

use crate::support::*;

/// `sha256:` of the text `{}`, computed apart (`printf '{}' | sha256sum`): the page config the
/// study file below names.
const EMPTY_CONFIG_HASH: &str =
    "sha256:44136fa355b3678a1146ad16f7e8649e94fb4fc21fe77e8310c060f61caaff8a";

/// A collector with study `s` (code `LIVE`, page config `{}`), abandonment after 60 s.
fn console(dir: &Path) -> InProcess {
    std::fs::write(dir.join("page.json"), "{}").unwrap();
    let study = dir.join("study.json");
    std::fs::write(
        &study,
        r#"{"study_id": "s", "completion_code": "LIVE", "page_config": "page.json",
            "allow_simulation": true}"#,
    )
    .unwrap();
    InProcess::start(dir, |c| {
        c.studies = vec![study];
        c.abandon_after = Duration::from_secs(60);
    })
}

fn open(server: &impl Endpoint, id: &str, config_hash: &str) -> Value {
    let r = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "s", "participant": {"platform": "prolific", "id": id},
                "config_hash": config_hash}),
    );
    assert_eq!(r.status, 201, "{}", r.body);
    r.json()
}

fn sid(session: &Value) -> &str {
    session["session_id"].as_str().unwrap()
}

fn admin(server: &impl Endpoint, method: &str, path: &str, body: Option<&Value>) -> Resp {
    let auth = format!("Bearer {TOKEN}");
    let text = body.map(Value::to_string);
    request(
        method,
        &server.url(path),
        &[
            ("Authorization", &auth),
            ("Content-Type", "application/json"),
        ],
        text.as_deref().map(str::as_bytes),
    )
}

/// The three summaries, mission `m` lasting `elapsed[m]` s over 3 sites.
fn summaries(seq: i64, elapsed: [f64; 3]) -> Vec<Value> {
    let mut out = three_summaries(seq);
    for (r, e) in out.iter_mut().zip(elapsed) {
        r["data"]["elapsed_s"] = json!(e);
    }
    out
}

#[test]
fn every_console_endpoint_refuses_a_missing_or_wrong_token() {
    let dir = TempDir::new("admin-token");
    let server = console(&dir.0);
    let s = open(&server, "p1", EMPTY_CONFIG_HASH);
    let id = sid(&s);
    let records = format!("/api/v1/admin/sessions/{id}/records");
    let exclusion = format!("/api/v1/admin/sessions/{id}/exclusion");
    let endpoints = [
        ("GET", "/api/v1/admin/overview"),
        ("GET", "/api/v1/admin/sessions?study=s"),
        ("GET", "/api/v1/admin/events"),
        ("GET", "/api/v1/admin/approvals"),
        ("GET", records.as_str()),
        ("POST", exclusion.as_str()),
        ("DELETE", exclusion.as_str()),
        ("DELETE", &records[..records.len() - "/records".len()]),
        (
            "DELETE",
            "/api/v1/admin/participants?study=s&platform=prolific&id=p1",
        ),
        ("GET", "/api/v1/admin/audit"),
    ];
    let body = br#"{"reason": "x"}"#;
    for (method, path) in endpoints {
        let r = request(
            method,
            &server.url(path),
            &[("Content-Type", "application/json")],
            Some(body),
        );
        assert_eq!(r.status, 401, "{method} {path}: {}", r.body);
        assert_eq!(
            r.header("www-authenticate"),
            Some("Bearer"),
            "{method} {path}"
        );
        assert_eq!(
            r.json()["error"],
            "admin token required: Authorization: Bearer <token>"
        );
        let r = request(
            method,
            &server.url(path),
            &[
                ("Authorization", "Bearer not-the-admin-token-at-all"),
                ("Content-Type", "application/json"),
            ],
            Some(body),
        );
        assert_eq!(r.status, 403, "{method} {path}: {}", r.body);
        assert_eq!(r.json()["error"], "wrong admin token");
    }
    // Nothing was excluded or deleted by the refused requests.
    let listed = admin(&server, "GET", "/api/v1/admin/sessions", None).json();
    assert_eq!(listed["sessions"][0]["excluded"], false);
    assert_eq!(listed["sessions"].as_array().unwrap().len(), 1);
}

#[test]
fn hostile_parameters_are_refused_naming_what_is_wrong() {
    let dir = TempDir::new("admin-bad");
    let server = console(&dir.0);
    let s = open(&server, "p1", EMPTY_CONFIG_HASH);
    let huge = "a".repeat(10_000);
    let cases: Vec<(String, u16, &str)> = vec![
        ("/api/v1/admin/overview?study=nope".into(), 404, "study"),
        ("/api/v1/admin/sessions?study=..%2Fetc".into(), 400, "study"),
        (format!("/api/v1/admin/events?study={huge}"), 400, "study"),
        (
            "/api/v1/admin/overview?study=s&limit=9".into(),
            400,
            "limit",
        ),
        ("/api/v1/admin/sessions/not-an-id/records".into(), 400, "id"),
        (
            format!("/api/v1/admin/sessions/{}/records", "0".repeat(32)),
            404,
            "",
        ),
    ];
    for (path, status, field) in cases {
        let r = admin(&server, "GET", &path, None);
        assert_eq!(
            r.status,
            status,
            "{}: {}",
            &path[..path.len().min(80)],
            r.body
        );
        let v = r.json();
        assert!(v["error"].as_str().is_some_and(|e| !e.is_empty()), "{v}");
        if field.is_empty() {
            assert!(v.get("field").is_none(), "{v}");
        } else {
            assert_eq!(v["field"], field, "{v}");
        }
    }
    let exclusion = format!("/api/v1/admin/sessions/{}/exclusion", sid(&s));
    for (body, status, field) in [
        (json!({"reason": ""}), 422, "reason"),
        (json!({"reason": "a\u{0007}b"}), 422, "reason"),
        (json!({"reason": "x".repeat(501)}), 422, "reason"),
        (json!({"reason": "ok", "by": "me"}), 422, "by"),
        (json!({}), 422, "reason"),
    ] {
        let r = admin(&server, "POST", &exclusion, Some(&body));
        assert_eq!(r.status, status, "{body}: {}", r.body);
        assert_eq!(r.json()["field"], field, "{body}: {}", r.body);
    }
    let auth = format!("Bearer {TOKEN}");
    let r = request(
        "POST",
        &server.url(&exclusion),
        &[("Authorization", &auth)],
        Some(b"reason"),
    );
    assert_eq!(r.status, 415, "{}", r.body);
    let r = admin(
        &server,
        "DELETE",
        &format!("/api/v1/admin/sessions/{}/exclusion", "f".repeat(32)),
        None,
    );
    assert_eq!(r.status, 404, "{}", r.body);
}

#[test]
fn the_overview_sessions_and_problems_follow_the_sessions() {
    let dir = TempDir::new("admin-live");
    let server = console(&dir.0);
    let done = open(&server, "done", EMPTY_CONFIG_HASH);
    let playing = open(&server, "playing", EMPTY_CONFIG_HASH);
    let mut batch = vec![env_rec(
        0,
        "event",
        json!({"name": "storage_unavailable", "reason": "private mode"}),
    )];
    batch.extend(summaries(1, [100.0, 200.0, 400.0]));
    assert_eq!(
        post_records(&server, &done, &json!({"records": batch})).status,
        200
    );
    assert_eq!(complete(&server, &done).status, 200);
    server.clock.advance(Duration::from_secs(1));
    let gone = open(&server, "gone", "sha256:other");
    server.clock.advance(Duration::from_secs(49));
    let r = post_records(
        &server,
        &playing,
        &json!({"records": [
            env_rec(0, "trial", trial(0, "non-adaptive", 0, true, 0.5)),
            env_rec(1, "trial", trial(1, "adaptive", 2, false, 0.4)),
            env_rec(2, "event", json!({"name": "seq_conflict", "refused_first_seq": 7})),
            env_rec(3, "event", json!({"name": "hidden"})),
        ]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    server.clock.advance(Duration::from_secs(20)); // `gone`: 69 s silent, over the 60 s window

    let o = admin(&server, "GET", "/api/v1/admin/overview?study=s", None);
    assert_eq!(o.status, 200, "{}", o.body);
    let o = o.json();
    assert_eq!(o["abandon_after_s"], 60);
    let study = &o["studies"][0];
    assert_eq!(study["study_id"], "s");
    assert_eq!(
        study["sessions"],
        json!({"started": 3, "in_progress": 1, "completed": 1, "abandoned": 1,
               "rejected": 0, "excluded": 0, "simulated": 0})
    );
    // Rows: done in 0, playing in 1 (active), gone in 2 but abandoned: it holds nothing.
    let rows = study["condition_orders"].as_array().unwrap();
    let held: Vec<(i64, i64, i64)> = rows
        .iter()
        .map(|r| {
            (
                r["participants"].as_i64().unwrap(),
                r["completed"].as_i64().unwrap(),
                r["active"].as_i64().unwrap(),
            )
        })
        .collect();
    assert_eq!(held, [(1, 1, 0), (1, 0, 1), (0, 0, 0)]);
    assert!(
        rows.iter()
            .all(|r| r["target"] == 1 && r["uneven"] == false),
        "{rows:?}"
    );
    // Medians by hand: missions 100, 200, 400 s -> 200; per site (3 sites) 33.3, 66.7, 133.3.
    assert_eq!(study["median_mission_s"], 200.0);
    assert!((study["median_site_s"].as_f64().unwrap() - 200.0 / 3.0).abs() < 1e-12);
    assert_eq!(study["missions_measured"], 3);
    assert_eq!(
        study["problems"],
        json!({"seq_conflict": 1, "storage_unavailable": 1, "restarted_without_local_state": 0,
               "speed_ignored": 0, "config_hash_mismatch": 1, "completed_missing_data": 0})
    );

    let list = admin(&server, "GET", "/api/v1/admin/sessions?study=s", None).json();
    let by = |id: &str| {
        list["sessions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["participant_id"] == id)
            .unwrap()
            .clone()
    };
    let (d, p, g) = (by("done"), by("playing"), by("gone"));
    assert_eq!(
        (
            d["state"].clone(),
            d["completion_code"].clone(),
            d["records"].clone()
        ),
        (json!("completed"), json!("LIVE"), json!(4))
    );
    assert_eq!(
        (
            p["state"].clone(),
            p["mission"].clone(),
            p["site"].clone(),
            p["problems"].clone()
        ),
        (json!("active"), json!(1), json!(2), json!(1))
    );
    assert_eq!(
        (
            g["state"].clone(),
            g["completion_code"].clone(),
            g["problems"].clone()
        ),
        (json!("abandoned"), Value::Null, json!(1))
    );
    assert_eq!(p["last_seen_at_ms"], CLOCK_START_MS + 50_000);
    assert_eq!(p["platform"], "prolific");

    let events = admin(&server, "GET", "/api/v1/admin/events?study=s", None).json();
    let kinds: Vec<(String, String)> = events["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["kind"].as_str().unwrap().into(),
                e["session_id"].as_str().unwrap().into(),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("storage_unavailable", sid(&done)),
            ("config_hash_mismatch", sid(&gone)),
            ("seq_conflict", sid(&playing)),
        ]
        .map(|(k, s)| (k.to_string(), s.to_string()))
    );
    let conflict = &events["events"][2];
    assert_eq!(conflict["detail"], json!({"refused_first_seq": 7}));
    assert_eq!(conflict["seq"], 2);
    assert_eq!(conflict["participant_id"], "playing");
    assert_eq!(
        events["events"][1]["detail"],
        json!({"session": "sha256:other", "study_file": EMPTY_CONFIG_HASH})
    );

    // The record stream: the session as the export has it.
    let r = admin(
        &server,
        "GET",
        &format!("/api/v1/admin/sessions/{}/records", sid(&playing)),
        None,
    )
    .json();
    assert_eq!(r["session_id"], sid(&playing));
    assert_eq!(r["records"].as_array().unwrap().len(), 4);
    assert_eq!(r["records"][1]["data"]["site"], 2);
}

#[test]
fn an_exclusion_frees_the_row_and_reaches_the_export_and_the_approvals() {
    let dir = TempDir::new("admin-exclude");
    let server = console(&dir.0);
    let a = open(&server, "a", EMPTY_CONFIG_HASH);
    assert_eq!(
        post_records(&server, &a, &json!({"records": three_summaries(0)})).status,
        200
    );
    assert_eq!(complete(&server, &a).status, 200);
    let b = open(&server, "b", EMPTY_CONFIG_HASH);
    let c = open(&server, "c", EMPTY_CONFIG_HASH);
    assert_eq!(
        [&a, &b, &c].map(|s| s["order_row"].as_i64().unwrap()),
        [0, 1, 2]
    );

    let path = format!("/api/v1/admin/sessions/{}/exclusion", sid(&a));
    let r = admin(
        &server,
        "POST",
        &path,
        Some(&json!({"reason": "  answered at random  "})),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(
        r.json(),
        json!({"session_id": sid(&a), "excluded": true, "exclusion_reason": "answered at random"})
    );
    // Row 0 is free again: the next participant gets it.
    let d = open(&server, "d", EMPTY_CONFIG_HASH);
    assert_eq!(d["order_row"], 0);

    let export = export_json(&server);
    let ex = export["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["session_id"] == sid(&a))
        .unwrap();
    assert_eq!(
        (ex["excluded"].clone(), ex["exclusion_reason"].clone()),
        (json!(true), json!("answered at random"))
    );
    let csv = admin(
        &server,
        "GET",
        "/api/v1/export?format=csv&table=missions",
        None,
    )
    .body;
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let h = rows.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let first = rows.records().next().unwrap().unwrap();
    assert_eq!(
        (
            &first[col("session_excluded")],
            &first[col("session_exclusion_reason")]
        ),
        ("true", "answered at random")
    );

    let approvals = admin(&server, "GET", "/api/v1/admin/approvals?study=s", None);
    assert_eq!(
        approvals.header("content-type"),
        Some("text/csv; charset=utf-8")
    );
    assert_eq!(
        approvals.body.lines().collect::<Vec<_>>(),
        [
            "participant_id,platform,study_id,session_id,completion_code,completed_at_ms,excluded,exclusion_reason".to_string(),
            format!("a,prolific,s,{},LIVE,{CLOCK_START_MS},true,answered at random", sid(&a)),
        ]
    );
    let o = admin(&server, "GET", "/api/v1/admin/overview", None).json();
    assert_eq!(o["studies"][0]["sessions"]["excluded"], 1);
    assert_eq!(o["studies"][0]["condition_orders"][0]["completed"], 0);

    // Lifted: it holds row 0 again (with d), so row 0 now has two.
    let r = admin(&server, "DELETE", &path, None);
    assert_eq!(
        r.json(),
        json!({"session_id": sid(&a), "excluded": false, "exclusion_reason": null})
    );
    let o = admin(&server, "GET", "/api/v1/admin/overview", None).json();
    let rows = &o["studies"][0]["condition_orders"];
    assert_eq!(rows[0]["participants"], 2);
    assert_eq!(export_json(&server)["sessions"][0]["excluded"], false);
}

#[test]
fn a_withdrawal_deletes_every_attempt_of_the_participant_and_audits_only_counts() {
    let dir = TempDir::new("admin-withdraw");
    let server = console(&dir.0);
    let first = open(&server, "5F8E-WITHDRAWS", EMPTY_CONFIG_HASH);
    assert_eq!(
        post_records(&server, &first, &json!({"records": three_summaries(0)})).status,
        200
    );
    // The same participant without the token: a second attempt, with a record of its own.
    let second = open(&server, "5f8e-withdraws", EMPTY_CONFIG_HASH);
    assert_eq!(second["attempt"], 1);
    assert_eq!(
        post_records(
            &server,
            &second,
            &json!({"records": [env_rec(0, "event", event("x"))]})
        )
        .status,
        200
    );
    let stays = open(&server, "stays", EMPTY_CONFIG_HASH);
    assert_eq!(
        post_records(
            &server,
            &stays,
            &json!({"records": [env_rec(0, "event", event("y"))]})
        )
        .status,
        200
    );

    for (path, status, field) in [
        (
            "/api/v1/admin/participants?study=s&platform=prolific",
            400,
            Some("id"),
        ),
        (
            "/api/v1/admin/participants?study=s&id=x",
            400,
            Some("platform"),
        ),
        (
            "/api/v1/admin/participants?platform=p&id=x",
            400,
            Some("study"),
        ),
        (
            "/api/v1/admin/participants?study=s&platform=prolific&id=x&extra=1",
            400,
            Some("extra"),
        ),
        (
            "/api/v1/admin/participants?study=a%2Fb&platform=prolific&id=x",
            400,
            Some("study"),
        ),
        (
            "/api/v1/admin/participants?study=s&platform=prolific&id=nobody",
            404,
            None,
        ),
        ("/api/v1/admin/sessions/xyz", 400, Some("id")),
    ] {
        let r = admin(&server, "DELETE", path, None);
        assert_eq!(r.status, status, "{path}: {}", r.body);
        assert_eq!(
            r.json().get("field").and_then(Value::as_str),
            field,
            "{path}: {}",
            r.body
        );
    }
    // By participant id, as typed by the researcher (spaces, case): both attempts go.
    let r = admin(
        &server,
        "DELETE",
        "/api/v1/admin/participants?study=s&platform=prolific&id=%205f8e-WITHDRAWS",
        None,
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(
        r.json(),
        json!({"study_id": "s", "sessions": 2, "records": 4})
    );
    let export = export_json(&server);
    let ids: Vec<&str> = export["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["session_id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, [sid(&stays)]);
    let r = admin(
        &server,
        "DELETE",
        &format!("/api/v1/admin/sessions/{}", sid(&first)),
        None,
    );
    assert_eq!(r.status, 404, "already gone: {}", r.body);
    // By session: its participant's data go.
    let r = admin(
        &server,
        "DELETE",
        &format!("/api/v1/admin/sessions/{}", sid(&stays)),
        None,
    );
    assert_eq!(
        r.json(),
        json!({"study_id": "s", "sessions": 1, "records": 1})
    );
    assert_eq!(export_json(&server)["sessions"], json!([]));
    let audit = admin(&server, "GET", "/api/v1/admin/audit", None);
    assert_eq!(
        audit.json(),
        json!({"audit": [
            {"at_ms": CLOCK_START_MS, "action": "withdrawal", "study_id": "s", "sessions": 2, "records": 4},
            {"at_ms": CLOCK_START_MS, "action": "withdrawal", "study_id": "s", "sessions": 1, "records": 1},
        ]})
    );
    for personal in ["5f8e", "5F8E", "stays", sid(&first), sid(&stays)] {
        assert!(
            !audit.body.contains(personal),
            "{personal} in the audit: {}",
            audit.body
        );
    }
    // The overview no longer counts them.
    let overview = admin(&server, "GET", "/api/v1/admin/overview", None).json();
    assert_eq!(overview["studies"][0]["sessions"]["started"], 0);
}
