//! The API contract of docs/api.md, end to end on one server.

use std::time::Duration;

use serde_json::json;

use crate::support::{self, *};

#[test]
fn a_whole_session() {
    let dir = TempDir::new("contract");
    let study = dir.0.join("study.json");
    std::fs::write(
        &study,
        r#"{"study_id": "trust-1", "completion_code": "C0DE42", "allow_repeats": false}"#,
    )
    .unwrap();
    let server = Server::start(
        &dir.0,
        &Opts::new().arg("--study").arg(study.to_str().unwrap()),
    );

    let h = request("GET", &server.url("/healthz"), &[], None);
    assert_eq!(h.status, 200);
    assert_eq!(h.json()["status"], "ok");

    let r = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "trust-1",
                "participant": {"platform": "prolific", "id": "P1", "study": "S", "session": "X"},
                "config_hash": "sha256:abc", "client": {"ua": "test", "w": 1280}}),
    );
    assert_eq!(r.status, 201, "{}", r.body);
    let s = r.json();
    let sid = s["session_id"].as_str().unwrap().to_string();
    assert!(sid.len() >= 32);
    assert_eq!(
        s["condition_order"],
        json!(["non-learner", "non-adaptive", "adaptive"])
    );
    assert_eq!(s["acked_through"], -1);
    assert_eq!(s["resumed"], false);
    assert_eq!(s["attempt"], 0);
    let token = s["session_token"].as_str().unwrap().to_string();
    assert_eq!(token.len(), 64);

    let url = records_url(&server, &sid);
    let post_json = |url: &str, body: &serde_json::Value| post_as(url, &s, body);
    // seq 0..=4 in two batches, the second with a gap first.
    let r = post_json(
        &url,
        &json!({"records": [
            {"seq": 0, "kind": "session_meta", "data": session_meta(false), "client_ts": 1},
            env_rec(1, "trial", trial(0, "non-learner", 0, true, 0.6)),
            env_rec(3, "trial", trial(0, "non-learner", 2, true, 0.9)),
        ]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(
        r.json(),
        json!({"acked_through": 1}),
        "a gap at 2 holds the ack at 1"
    );
    let r = post_json(
        &url,
        &json!({"records": [
            env_rec(2, "trial", trial(0, "non-learner", 1, false, 0.6)),
            env_rec(4, "questionnaire", questionnaire(0)),
            env_rec(5, "mission_summary", mission_summary(0, "non-learner")),
            env_rec(6, "event", event("visibility_hidden")),
        ]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(r.json()["acked_through"], 6);
    // A repeat is acknowledged and not stored twice; an empty batch reports the ack.
    let again = post_json(
        &url,
        &json!({"records": [env_rec(4, "questionnaire", questionnaire(0))]}),
    );
    assert_eq!(again.status, 200);
    assert_eq!(again.json()["acked_through"], 6);
    assert_eq!(
        post_json(&url, &json!({"records": []})).json()["acked_through"],
        6
    );

    // Resume before completion, with the token this browser kept: same session, same order.
    let r = support::post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "trust-1", "participant": {"platform": "prolific", "id": "P1"},
                "resume": {"session_id": sid, "session_token": token}}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(r.json()["session_id"], sid.as_str());
    assert_eq!(r.json()["resumed"], true);
    assert_eq!(r.json()["acked_through"], 6);
    assert!(
        r.json().get("session_token").is_none(),
        "the token is given once"
    );

    // One mission's summary of three: not complete yet, and no code.
    let c = complete(&server, &s);
    assert_eq!(c.status, 409, "{}", c.body);
    assert_eq!(c.json()["field"], "records");
    assert!(
        c.json()["error"]
            .as_str()
            .unwrap()
            .contains("mission_summary of mission 1")
    );
    assert!(!c.body.contains("C0DE42"));
    let r = post_json(
        &url,
        &json!({"records": [env_rec(7, "mission_summary", mission_summary(1, "non-adaptive")),
                            env_rec(8, "mission_summary", mission_summary(2, "adaptive"))]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let c = complete(&server, &s);
    assert_eq!(c.status, 200, "{}", c.body);
    assert_eq!(c.json()["completion_code"], "C0DE42");
    assert_eq!(c.json()["completed"], true);
    assert_eq!(c.json()["pilot"], false);
    // Whoever comes back with the id is told it completed: no session, no code.
    let r = support::post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "trust-1", "participant": {"platform": "prolific", "id": "P1"}}),
    );
    assert_eq!(r.status, 200);
    assert_eq!(r.json(), json!({"completed": true, "session_id": null}));

    // A second participant gets the next row.
    let s2 = create_session(&server, "trust-1", "P2");
    assert_eq!(
        s2["condition_order"],
        json!(["non-adaptive", "adaptive", "non-learner"])
    );

    let st = admin_get(&server, "/api/v1/status");
    assert_eq!(st.status, 200);
    let st = st.json();
    assert_eq!(st["sessions"]["total"], 2);
    assert_eq!(st["sessions"]["completed"], 1);
    assert_eq!(st["sessions"]["active"], 1);
    assert_eq!(st["studies"][0]["condition_orders"][0]["completed"], 1);
    assert_eq!(st["studies"][0]["condition_orders"][1]["active"], 1);

    let ex = export_json(&server);
    let sess = &ex["sessions"][0];
    assert_eq!(sess["session_id"], sid.as_str());
    assert_eq!(sess["study_id"], "trust-1");
    assert_eq!(sess["participant"]["id"], "P1");
    assert_eq!(sess["participant"]["study"], "S");
    assert_eq!(sess["client"]["w"], 1280);
    assert_eq!(sess["completed"], true);
    assert_eq!(sess["condition_order"][2], "adaptive");
    assert_eq!(stored_seqs(&ex, &sid), vec![0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let recs = sess["records"].as_array().unwrap();
    assert_eq!(recs[0]["kind"], "session_meta");
    assert_eq!(
        recs[0]["extra"]["client_ts"], 1,
        "extra envelope fields are kept"
    );
    assert_eq!(recs[2]["data"], trial(0, "non-learner", 1, false, 0.6));
    assert_eq!(
        recs[6]["data"]["visible"], false,
        "event fields are kept as sent"
    );
}

#[test]
fn static_files_and_security_headers() {
    let dir = TempDir::new("static");
    let server = Server::start(&dir.0, &Opts::new());
    let r = request("GET", &server.url("/module.wasm"), &[], None);
    assert_eq!(r.status, 200);
    assert_eq!(r.header("content-type"), Some("application/wasm"));
    let csp = r.header("content-security-policy").unwrap().to_string();
    assert!(
        csp.contains("script-src 'self' 'wasm-unsafe-eval'"),
        "{csp}"
    );
    assert!(csp.contains("default-src 'self'"), "{csp}");
    assert!(csp.contains("connect-src 'self';"), "{csp}");
    assert!(!csp.contains("unsafe-inline"), "{csp}");
    assert_eq!(r.header("x-content-type-options"), Some("nosniff"));
    let js = request("GET", &server.url("/main.js"), &[], None);
    assert!(
        js.header("content-type")
            .unwrap()
            .starts_with("text/javascript"),
        "{js:?}"
    );
    let index = request("GET", &server.url("/"), &[], None);
    assert_eq!(index.status, 200);
    assert!(
        index
            .header("content-type")
            .unwrap()
            .starts_with("text/html")
    );
    assert!(index.body.contains("<title>t</title>"));
    assert_eq!(
        request("GET", &server.url("/nope.html"), &[], None).status,
        404
    );
    let api = request("GET", &server.url("/api/v1/nope"), &[], None);
    assert_eq!(api.status, 404);
    assert!(api.json()["error"].is_string());
}

#[test]
fn connect_src_lets_the_page_post_to_another_endpoint() {
    let dir = TempDir::new("connect-src");
    let server = Server::start(
        &dir.0,
        &Opts::new()
            .arg("--connect-src")
            .arg("https://pipe.jspsych.org"),
    );
    let r = request("GET", &server.url("/"), &[], None);
    let csp = r.header("content-security-policy").unwrap().to_string();
    assert!(
        csp.contains("connect-src 'self' https://pipe.jspsych.org;"),
        "{csp}"
    );
    // Not an origin: refused at start, naming the flag.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trustaware"))
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--connect-src",
            "pipe.jspsych.org; script-src *",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--connect-src"));
}

#[test]
fn repeats_when_the_study_allows_them() {
    let dir = TempDir::new("repeats");
    let study = dir.0.join("study.json");
    std::fs::write(
        &study,
        r#"{"study_id": "rep", "allow_repeats": true, "completion_code": "REP"}"#,
    )
    .unwrap();
    let server = Server::start(
        &dir.0,
        &Opts::new().arg("--study").arg(study.to_str().unwrap()),
    );
    let a = create_session(&server, "rep", "same");
    let b = create_session(&server, "rep", "same");
    assert_ne!(a["session_id"], b["session_id"]);
    assert_eq!(b["resumed"], false);
    assert_ne!(a["condition_order"], b["condition_order"]);
    // Each participation completes with its own records and gets the code.
    for s in [&a, &b] {
        let r = post_records(&server, s, &json!({"records": three_summaries(0)}));
        assert_eq!(r.status, 200, "{}", r.body);
        let c = complete(&server, s);
        assert_eq!(c.json()["completion_code"], "REP", "{}", c.body);
    }
    let again = create_session(&server, "rep", "same");
    assert_eq!(
        (again["resumed"].clone(), again["attempt"].clone()),
        (false.into(), 0.into())
    );
}

#[test]
fn abandoned_sessions_stop_counting() {
    // In-process on a manual clock: the window is exact to the millisecond, no sleeps.
    let dir = TempDir::new("abandon");
    let server = InProcess::start(&dir.0, |c| c.abandon_after = Duration::from_secs(3));
    let a = create_session(&server, "s", "a");
    assert_eq!(a["order_row"], 0);
    let b = create_session(&server, "s", "b");
    assert_eq!(b["order_row"], 1);
    // Keep b alive, let a go silent.
    server.clock.advance(Duration::from_millis(1500));
    let r = post_records(
        &server,
        &b,
        &json!({"records": [env_rec(0, "event", event("ping"))]}),
    );
    assert_eq!(r.status, 200);
    // a has been silent exactly 3 s: still active (the window is inclusive).
    server.clock.advance(Duration::from_millis(1500));
    let st = admin_get(&server, "/api/v1/status").json();
    assert_eq!(st["sessions"]["active"], 2, "{st}");
    assert_eq!(st["sessions"]["abandoned"], 0, "{st}");
    // One millisecond later it is abandoned; b (silent 1.5 s) is not.
    server.clock.advance(Duration::from_millis(1));
    let st = admin_get(&server, "/api/v1/status").json();
    assert_eq!(st["sessions"]["abandoned"], 1, "{st}");
    assert_eq!(st["sessions"]["active"], 1, "{st}");
    assert_eq!(st["abandon_after_s"], 3);
    assert_eq!(
        st["studies"][0]["condition_orders"][0]["abandoned"], 1,
        "{st}"
    );
    // Row 0's only session is abandoned, so row 0 is the emptiest again.
    let c = create_session(&server, "s", "c");
    assert_eq!(c["order_row"], 0, "{c}");
    // An abandoned participant who comes back (with its token) resumes and is active again; a
    // new participant then gets row 2, the only row without a live session.
    let back = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "s", "participant": {"platform": "prolific", "id": "a"},
                "resume": {"session_id": a["session_id"], "session_token": a["session_token"]}}),
    )
    .json();
    assert_eq!(back["resumed"], true);
    assert_eq!(back["session_id"], a["session_id"]);
    let d = create_session(&server, "s", "d");
    assert_eq!(d["order_row"], 2, "{d}");
    let st = admin_get(&server, "/api/v1/status").json();
    assert_eq!(st["sessions"]["abandoned"], 0, "{st}");
    assert_eq!(st["sessions"]["active"], 4, "{st}");
}

#[test]
fn completed_sessions_keep_counting_after_the_window() {
    // A completed session is never abandoned: its row stays taken however long ago it ended.
    let dir = TempDir::new("abandon-completed");
    let server = InProcess::start(&dir.0, |c| c.abandon_after = Duration::from_secs(60));
    let a = create_session(&server, "s", "a");
    let r = post_records(&server, &a, &json!({"records": three_summaries(0)}));
    assert_eq!(r.status, 200, "{}", r.body);
    let c = complete(&server, &a);
    assert_eq!(c.status, 200, "{}", c.body);
    server.clock.advance(Duration::from_secs(24 * 3600));
    let st = admin_get(&server, "/api/v1/status").json();
    assert_eq!(st["sessions"]["completed"], 1, "{st}");
    assert_eq!(st["sessions"]["abandoned"], 0, "{st}");
    let b = create_session(&server, "s", "b");
    assert_eq!(b["order_row"], 1, "row 0 is still taken: {b}");
}

#[test]
fn timestamps_are_the_clock_s() {
    // Every stored time is read from the injected clock, in milliseconds.
    let dir = TempDir::new("timestamps");
    let server = InProcess::start(&dir.0, |_| {});
    let s = create_session(&server, "s", "p");
    server.clock.advance(Duration::from_millis(250));
    let r = post_records(&server, &s, &json!({"records": three_summaries(0)}));
    assert_eq!(r.status, 200, "{}", r.body);
    server.clock.advance(Duration::from_millis(750));
    let c = complete(&server, &s);
    assert_eq!(c.status, 200, "{}", c.body);
    let ex = export_json(&server);
    let sess = &ex["sessions"][0];
    assert_eq!(sess["created_at_ms"], CLOCK_START_MS);
    assert_eq!(sess["records"][0]["received_at_ms"], CLOCK_START_MS + 250);
    assert_eq!(sess["completed_at_ms"], CLOCK_START_MS + 1000);
    assert_eq!(sess["last_seen_at_ms"], CLOCK_START_MS + 1000);
}

#[test]
fn a_resumed_session_says_where_numbering_continues() {
    // A participant back with its token but without its local queue (a crash before it was
    // saved): `next_seq` tells it where to continue so its records never collide.
    let dir = TempDir::new("next-seq");
    let server = Server::start(&dir.0, &Opts::new());
    let s = create_session(&server, "s", "p");
    assert_eq!(s["next_seq"], 0);
    let r = post_records(
        &server,
        &s,
        &json!({"records": [env_rec(0, "event", event("a")), env_rec(1, "event", event("b")),
                            env_rec(5, "event", event("c"))]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let again = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "s", "participant": {"platform": "prolific", "id": "p"},
                "resume": {"session_id": s["session_id"], "session_token": s["session_token"]}}),
    )
    .json();
    assert_eq!(again["resumed"], true);
    assert_eq!(again["acked_through"], 1);
    assert_eq!(
        again["next_seq"], 6,
        "after the highest stored seq, gaps included"
    );
}

#[test]
fn absurd_abandon_after_is_refused() {
    for bad in ["99999999999999999h", "2y", "-1s"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_trustaware"))
            .args([
                "serve",
                "--addr",
                "127.0.0.1:0",
                &format!("--abandon-after={bad}"),
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("abandon-after"), "{bad}: {err}");
        assert!(!err.contains("panicked"), "{bad}: {err}");
    }
}

#[test]
fn cors_only_for_configured_origins() {
    let dir = TempDir::new("cors");
    let server = Server::start(
        &dir.0,
        &Opts::new()
            .arg("--allow-origin")
            .arg("https://study.example.org"),
    );
    let pre = |origin: &str| {
        request(
            "OPTIONS",
            &server.url("/api/v1/sessions"),
            &[
                ("Origin", origin),
                ("Access-Control-Request-Method", "POST"),
                ("Access-Control-Request-Headers", "content-type"),
            ],
            None,
        )
    };
    let ok = pre("https://study.example.org");
    assert_eq!(
        ok.header("access-control-allow-origin"),
        Some("https://study.example.org")
    );
    // sendBeacon uses credentials mode "include": the browser drops the beacon without this.
    assert_eq!(ok.header("access-control-allow-credentials"), Some("true"));
    // The page's methods only: a withdrawal (DELETE, the admin's) is not allowed cross-origin.
    let methods = ok
        .header("access-control-allow-methods")
        .unwrap_or_default();
    assert!(
        methods.contains("POST") && !methods.contains("DELETE"),
        "{methods}"
    );
    let bad = pre("https://evil.example.com");
    assert_eq!(bad.header("access-control-allow-origin"), None);
    let r = request(
        "POST",
        &server.url("/api/v1/sessions"),
        &[
            ("Content-Type", "application/json"),
            ("Origin", "https://study.example.org"),
        ],
        Some(br#"{"study_id":"s","participant":{"platform":"p","id":"1"}}"#),
    );
    assert_eq!(r.status, 201);
    assert_eq!(
        r.header("access-control-allow-origin"),
        Some("https://study.example.org")
    );
}

#[test]
fn generated_admin_token_is_printed_once_and_kept() {
    let dir = TempDir::new("token");
    let opts = Opts::default(); // no TRUSTAWARE_ADMIN_TOKEN
    let server = Server::start(&dir.0, &opts);
    let line = server
        .banner
        .iter()
        .find(|l| l.contains("generated"))
        .expect("token line")
        .clone();
    let token = line.rsplit(' ').next().unwrap().to_string();
    assert!(token.len() >= 32, "{line}");
    let auth = format!("Bearer {token}");
    let ok = request(
        "GET",
        &server.url("/api/v1/status"),
        &[("Authorization", &auth)],
        None,
    );
    assert_eq!(ok.status, 200);
    let addr = server.addr();
    server.kill();
    let again = Server::start(
        &dir.0,
        &Opts {
            addr: Some(addr),
            ..Opts::default()
        },
    );
    assert!(
        again.banner.iter().all(|l| !l.contains(&token)),
        "printed once: {:?}",
        again.banner
    );
    let ok = request(
        "GET",
        &again.url("/api/v1/status"),
        &[("Authorization", &auth)],
        None,
    );
    assert_eq!(ok.status, 200, "the same token after a restart");
    // A token file is used when the environment has none.
    let file = dir.0.join("token.txt");
    std::fs::write(&file, "from-a-file-0123456789\n").unwrap();
    again.kill();
    let third = Server::start(
        &dir.0,
        &Opts::default()
            .arg("--admin-token-file")
            .arg(file.to_str().unwrap()),
    );
    let r = request(
        "GET",
        &third.url("/api/v1/status"),
        &[("Authorization", "Bearer from-a-file-0123456789")],
        None,
    );
    assert_eq!(r.status, 200);
}
