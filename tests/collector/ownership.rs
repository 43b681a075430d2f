//! Issue 9's findings, each as the attack that worked before: the completion code was free,
//! another participant's session could be written by its id, fake completions skewed the
//! balance, repeat checks compared raw strings, a simulated participant got the live code, and
//! two codes could be configured with one silently winning.

use std::path::{Path, PathBuf};
use std::time::Duration;

use serde_json::{Value, json};

use crate::support::*;

fn study_file(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("server-study.json");
    std::fs::write(&p, text).unwrap();
    p
}

fn in_process(dir: &Path, study: &str) -> InProcess {
    let p = study_file(dir, study);
    InProcess::start(dir, |c| {
        c.studies = vec![p];
        c.abandon_after = Duration::from_secs(60);
    })
}

fn open_as(server: &impl Endpoint, study: &str, id: &str, extra: Value) -> Resp {
    let mut participant = json!({"platform": "prolific", "id": id});
    if let Value::Object(m) = extra {
        participant.as_object_mut().unwrap().extend(m);
    }
    post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": study, "participant": participant}),
    )
}

/// `trustaware serve` with these flags: its exit status and stderr (it must refuse to start).
fn serve_refuses(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trustaware"))
        .args(["serve", "--addr", "127.0.0.1:0"])
        .args(args)
        .env("TRUSTAWARE_ADMIN_TOKEN", TOKEN)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    err
}

#[test]
fn the_completion_code_is_earned_not_free() {
    let dir = TempDir::new("own-code");
    let server = in_process(
        &dir.0,
        r#"{"study_id": "s", "completion_code": "LIVE-CODE"}"#,
    );
    // Before: a session created, /complete at once, the code. Now: 409 and no code.
    let s = create_session(&server, "s", "p");
    assert!(!s.to_string().contains("LIVE-CODE"));
    let c = complete(&server, &s);
    assert_eq!(c.status, 409, "{}", c.body);
    assert!(!c.body.contains("LIVE-CODE"), "{}", c.body);
    // Two of three summaries: still not.
    let two: Vec<Value> = three_summaries(0).into_iter().take(2).collect();
    assert_eq!(
        post_records(&server, &s, &json!({"records": two})).status,
        200
    );
    assert_eq!(complete(&server, &s).status, 409);
    let last = three_summaries(0).pop().unwrap();
    assert_eq!(
        post_records(&server, &s, &json!({"records": [last]})).status,
        200
    );
    let c = complete(&server, &s);
    assert_eq!(c.status, 200, "{}", c.body);
    assert_eq!(c.json()["completion_code"], "LIVE-CODE");
}

#[test]
fn the_shipped_files_keep_the_code_off_the_static_site() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let web = root.join("web");
    // The page config the site serves holds no code, and is refused as the collector's file
    // (what scripts/serve used to pass).
    let page: Value =
        serde_json::from_str(&std::fs::read_to_string(web.join("studies/default.json")).unwrap())
            .unwrap();
    assert_eq!(
        page["completion"]["code"], "",
        "the public config must not hold a code"
    );
    let page_path = web.join("studies/default.json");
    let err = serve_refuses(&[
        "--web",
        web.to_str().unwrap(),
        "--study",
        page_path.to_str().unwrap(),
    ]);
    assert!(err.contains("inside the served site"), "{err}");
    let dir = TempDir::new("own-page-as-study");
    let copy = dir.0.join("copy.json");
    std::fs::copy(&page_path, &copy).unwrap();
    let err = serve_refuses(&[
        "--web",
        web.to_str().unwrap(),
        "--study",
        copy.to_str().unwrap(),
    ]);
    assert!(err.contains("the page's public study config"), "{err}");
    // The server-side study file scripts/serve passes loads, its rule from the page config.
    let server_file = root.join("crate/studies/default.json");
    let server = InProcess::start(&dir.0, |c| {
        c.web = web.clone();
        c.studies = vec![server_file.clone()];
    });
    let s = create_session(&server, "value-alignment-trust", "p");
    assert_eq!(
        post_records(&server, &s, &json!({"records": three_summaries(0)})).status,
        200
    );
    let c = complete(&server, &s);
    assert_eq!(
        c.status, 409,
        "the default study's questionnaires are required too"
    );
    let err = c.json()["error"].as_str().unwrap().to_string();
    for q in [
        "demographics",
        "propensity_to_trust",
        "nasa_tlx of mission 2",
    ] {
        assert!(err.contains(q), "{q}: {err}");
    }
    let served = request("GET", &server.url("/crate/studies/default.json"), &[], None);
    assert_eq!(served.status, 404, "the server file is not under the site");
}

#[test]
fn two_codes_are_refused_not_silently_merged() {
    let dir = TempDir::new("own-two-codes");
    let web = dir.0.join("web");
    std::fs::create_dir_all(&web).unwrap();
    std::fs::write(
        web.join("page.json"),
        r#"{"endpoint": {"type": "collector"}, "completion": {"code": "PAGE-CODE"}}"#,
    )
    .unwrap();
    let p = study_file(
        &dir.0,
        r#"{"study_id": "s", "completion_code": "SERVER-CODE", "page_config": "web/page.json"}"#,
    );
    let err = serve_refuses(&[
        "--web",
        web.to_str().unwrap(),
        "--study",
        p.to_str().unwrap(),
    ]);
    assert!(err.contains("sets completion.code"), "{err}");
}

/// A page config whose hypotheses `power` would refuse does not go live: `serve` names the
/// entry and what is wrong with it.
#[test]
fn a_bad_hypothesis_is_refused_at_start_up() {
    let dir = TempDir::new("own-hypothesis");
    let web = dir.0.join("web");
    std::fs::create_dir_all(&web).unwrap();
    std::fs::write(
        web.join("page.json"),
        r#"{"hypotheses": ["agreements: adaptive > non-learner", "trust: adaptive > non-learner"]}"#,
    )
    .unwrap();
    let p = study_file(
        &dir.0,
        r#"{"study_id": "s", "completion_code": "C", "page_config": "web/page.json"}"#,
    );
    let err = serve_refuses(&[
        "--web",
        web.to_str().unwrap(),
        "--study",
        p.to_str().unwrap(),
    ]);
    assert!(
        err.contains("hypotheses[1]") && err.contains("unknown measure `trust`"),
        "{err}"
    );
}

#[test]
fn another_participants_session_cannot_be_taken_over_by_their_id() {
    let dir = TempDir::new("own-takeover");
    let server = in_process(&dir.0, r#"{"study_id": "s", "completion_code": "LIVE"}"#);
    let victim = create_session(&server, "s", "1");
    let meta = session_meta(false);
    let r = post_records(
        &server,
        &victim,
        &json!({"records": [env_rec(0, "session_meta", meta),
        env_rec(1, "trial", trial(0, "non-learner", 0, true, 0.6)),
        env_rec(2, "mission_summary", {
            let mut m = mission_summary(0, "non-learner");
            m["sites"] = 1.into(); m["agreements"] = 1.into(); m
        })]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    // The attacker knows the id (sequential SONA ids: 1, 2, ...), not the token.
    let attacker = open_as(&server, "s", "1", json!({})).json();
    assert_ne!(
        attacker["session_id"], victim["session_id"],
        "a new attempt, not theirs"
    );
    assert_eq!(attacker["attempt"], 1);
    assert_eq!(attacker["next_seq"], 0);
    let victim_url = records_url(&server, victim["session_id"].as_str().unwrap());
    let mut other_order = session_meta(false);
    other_order["condition_order"] = json!(["adaptive", "non-learner", "non-adaptive"]);
    let mut restart = event(trustaware::analysis::RESTART_EVENT);
    restart["server_next_seq"] = 3.into();
    let hijack = json!({"records": [env_rec(3, "session_meta", other_order),
                                    env_rec(4, "event", restart)]});
    assert_eq!(post_json(&victim_url, &hijack).status, 401, "no token");
    assert_eq!(
        post_as(&victim_url, &attacker, &hijack).status,
        403,
        "its own token"
    );
    let mut beacon = hijack.clone();
    beacon["session_token"] = attacker["session_token"].clone();
    assert_eq!(
        post_json(&victim_url, &beacon).status,
        403,
        "a beacon's token"
    );
    let victim_done = request(
        "POST",
        &server.url(&format!(
            "/api/v1/sessions/{}/complete",
            victim["session_id"].as_str().unwrap()
        )),
        &[("Authorization", &bearer(&attacker))],
        None,
    );
    assert_eq!(victim_done.status, 403);
    // The attacker's own attempt writes only to itself.
    assert_eq!(post_records(&server, &attacker, &hijack).status, 200);
    let ex = export_json(&server);
    let v = ex["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["session_id"] == victim["session_id"])
        .unwrap();
    assert_eq!(
        stored_seqs(&ex, victim["session_id"].as_str().unwrap()),
        vec![0, 1, 2]
    );
    assert_eq!(v["completed"], false);
    assert_eq!(v["records"][0]["data"]["condition_order"][0], "non-learner");
    // The victim's mission is still in missions.csv, as attempt 0.
    let csv = admin_get(&server, "/api/v1/export?format=csv&table=missions");
    let mut reader = csv::Reader::from_reader(csv.body.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_string)
        .collect();
    let at = |n: &str| header.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let mine: Vec<_> = rows
        .iter()
        .filter(|r| r[at("session_id")] == *victim["session_id"].as_str().unwrap())
        .collect();
    assert_eq!(mine.len(), 1, "{}", csv.body);
    assert_eq!(
        (&mine[0][at("attempt")], &mine[0][at("excluded")]),
        ("0", "false")
    );
    let theirs = ex["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["session_id"] == attacker["session_id"])
        .unwrap();
    assert_eq!(
        (theirs["attempt"].clone(), theirs["attempt_of"].clone()),
        (1.into(), victim["session_id"].clone())
    );
}

#[test]
fn fake_completions_do_not_hold_a_latin_square_row() {
    let dir = TempDir::new("own-balance");
    let server = in_process(&dir.0, r#"{"study_id": "s"}"#);
    // Two fakes (rows 0 and 1) ask to complete with nothing stored: before, both rows were
    // held forever and every later participant went to row 2.
    for i in 0..2 {
        let f = create_session(&server, "s", &format!("fake{i}"));
        assert_eq!(f["order_row"], i);
        assert_eq!(complete(&server, &f).status, 409);
    }
    server.clock.advance(Duration::from_secs(61));
    let real = create_session(&server, "s", "real");
    assert_eq!(
        real["order_row"], 0,
        "the fakes are abandoned, not completed: {real}"
    );
    assert_eq!(
        post_records(&server, &real, &json!({"records": three_summaries(0)})).status,
        200
    );
    assert_eq!(complete(&server, &real).status, 200);
    server.clock.advance(Duration::from_secs(3600));
    let next = create_session(&server, "s", "next");
    assert_eq!(
        next["order_row"], 1,
        "only the real completion holds its row: {next}"
    );
    let st = admin_get(&server, "/api/v1/status").json();
    assert_eq!(st["sessions"]["completed"], 1, "{st}");
}

#[test]
fn repeat_participation_compares_normalized_ids_and_keeps_the_original() {
    let dir = TempDir::new("own-repeat");
    let server = in_process(&dir.0, r#"{"study_id": "s", "completion_code": "LIVE"}"#);
    let first = create_session(&server, "s", "5F8E1");
    assert_eq!(
        post_records(&server, &first, &json!({"records": three_summaries(0)})).status,
        200
    );
    assert_eq!(complete(&server, &first).json()["completion_code"], "LIVE");
    for again in ["5f8e1", "5f8e1\u{200B}", " 5f8e1", "\u{FEFF}5F8E1 "] {
        let r = open_as(&server, "s", again, json!({}));
        assert_eq!(r.status, 200, "{again:?}: {}", r.body);
        assert_eq!(
            r.json(),
            json!({"completed": true, "session_id": null}),
            "{again:?}"
        );
    }
    let ex = export_json(&server);
    assert_eq!(ex["sessions"].as_array().unwrap().len(), 1);
    assert_eq!(
        ex["sessions"][0]["participant"]["id"], "5F8E1",
        "the id as sent"
    );
    assert_eq!(ex["sessions"][0]["participant_key"], "5f8e1");
}

#[test]
fn a_returning_participant_can_be_told_they_completed_before_consent_and_nothing_else() {
    let dir = TempDir::new("own-status");
    let server = in_process(&dir.0, r#"{"study_id": "s", "completion_code": "LIVE"}"#);
    let status = |id: &str| {
        post_json(
            &server.url("/api/v1/participants/status"),
            &json!({"study_id": "s", "participant": {"platform": "prolific", "id": id}}),
        )
    };
    assert_eq!(status("5F8E1").json(), json!({"completed": false}));
    let first = create_session(&server, "s", "5F8E1");
    // A session begun is not a completion.
    assert_eq!(status("5F8E1").json(), json!({"completed": false}));
    post_records(&server, &first, &json!({"records": three_summaries(0)}));
    assert_eq!(complete(&server, &first).status, 200);
    // The id as the repeat check compares it; and only that: no session, no code, no order.
    for again in ["5F8E1", "5f8e1\u{200B}", " 5f8e1"] {
        assert_eq!(
            status(again).json(),
            json!({"completed": true}),
            "{again:?}"
        );
    }
    assert_eq!(status("5F8E2").json(), json!({"completed": false}));
    let other_study = post_json(
        &server.url("/api/v1/participants/status"),
        &json!({"study_id": "t", "participant": {"platform": "prolific", "id": "5F8E1"}}),
    );
    assert_eq!(
        (other_study.status, other_study.json()["field"].clone()),
        (422, json!("study_id"))
    );
    // Bad input names its field; unknown fields are refused.
    let bad = post_json(
        &server.url("/api/v1/participants/status"),
        &json!({"study_id": "s", "participant": {"platform": "prolific", "id": ""}}),
    );
    assert_eq!(
        (bad.status, bad.json()["field"].clone()),
        (422, json!("participant.id"))
    );
    let extra = post_json(
        &server.url("/api/v1/participants/status"),
        &json!({"study_id": "s", "participant": {"platform": "prolific", "id": "a", "simulated": true}}),
    );
    assert_eq!(extra.status, 422, "{}", extra.body);
    assert_eq!(
        export_json(&server)["sessions"].as_array().unwrap().len(),
        1
    );
}

#[test]
fn guessing_ids_at_the_status_query_is_rated_like_creating_sessions() {
    let dir = TempDir::new("own-status-rate");
    let p = study_file(&dir.0, r#"{"study_id": "s", "completion_code": "LIVE"}"#);
    let server = InProcess::start(&dir.0, |c| {
        c.studies = vec![p];
        c.limits.session_rate_per_min = 3;
    });
    let status = |id: &str| {
        post_json(
            &server.url("/api/v1/participants/status"),
            &json!({"study_id": "s", "participant": {"platform": "sona", "id": id}}),
        )
    };
    for id in ["1", "2", "3"] {
        assert_eq!(status(id).status, 200);
    }
    let r = status("4");
    assert_eq!(r.status, 429, "{}", r.body);
    assert_eq!(r.header("retry-after"), Some("20"));
}

#[test]
fn a_simulated_participant_gets_no_live_code_and_no_row() {
    let dir = TempDir::new("own-sim-off");
    let off = in_process(&dir.0, r#"{"study_id": "s", "completion_code": "LIVE"}"#);
    let r = open_as(&off, "s", "bot", json!({"simulated": true}));
    assert_eq!(r.status, 422, "{}", r.body);
    assert_eq!(r.json()["field"], "participant.simulated");
    drop(off);
    let dir = TempDir::new("own-sim-on");
    let pilot = in_process(
        &dir.0,
        r#"{"study_id": "s", "completion_code": "LIVE", "allow_simulation": true}"#,
    );
    let sim = open_as(&pilot, "s", "bot", json!({"simulated": true})).json();
    assert_eq!(
        (sim["pilot"].clone(), sim["order_row"].clone()),
        (true.into(), 0.into())
    );
    assert_eq!(
        post_records(&pilot, &sim, &json!({"records": three_summaries(0)})).status,
        200
    );
    let c = complete(&pilot, &sim);
    assert_eq!(c.status, 200, "{}", c.body);
    assert_eq!(
        c.json()["completion_code"],
        Value::Null,
        "never the live code"
    );
    assert_eq!(c.json()["pilot"], true);
    // A session whose page says simulated in its session_meta is a pilot one too.
    let quiet = create_session(&pilot, "s", "quiet-bot");
    assert_eq!(
        quiet["order_row"], 0,
        "the simulated session does not hold row 0"
    );
    let mut records = vec![env_rec(0, "session_meta", session_meta(true))];
    records.extend(three_summaries(1));
    assert_eq!(
        post_records(&pilot, &quiet, &json!({"records": records})).status,
        200
    );
    assert_eq!(
        complete(&pilot, &quiet).json()["completion_code"],
        Value::Null
    );
    let real = create_session(&pilot, "s", "person");
    assert_eq!(real["order_row"], 0, "neither pilot counts: {real}");
    let st = admin_get(&pilot, "/api/v1/status").json();
    assert_eq!(
        (
            st["sessions"]["pilot"].clone(),
            st["sessions"]["completed"].clone()
        ),
        (2.into(), 0.into()),
        "{st}"
    );
    drop(pilot);
    // A pilot code, if the study file has one, is what a pilot sees instead.
    let dir = TempDir::new("own-sim-code");
    let pilot = in_process(
        &dir.0,
        r#"{"study_id": "s", "completion_code": "LIVE", "allow_simulation": true,
            "pilot_completion_code": "PILOT"}"#,
    );
    let sim = open_as(&pilot, "s", "bot", json!({"simulated": true})).json();
    let r = post_records(&pilot, &sim, &json!({"records": three_summaries(0)}));
    assert_eq!(r.status, 200);
    assert_eq!(complete(&pilot, &sim).json()["completion_code"], "PILOT");
}

/// The repeat check normalizes the platform's name as it does the id (issue 27, item 3): a
/// participant who completed on `prolific` is the same participant on `Prolific` or
/// `PROLIFIC`, and with the id typed in fullwidth forms (`５Ｆ８Ｅ１`); none of them gets a second
/// session (or code), and the status says completed for each. A platform name in fullwidth
/// forms or with invisible characters is refused by name (it is an identifier).
#[test]
fn the_repeat_check_normalizes_the_platform_name_and_fullwidth_ids() {
    let dir = TempDir::new("own-platform-case");
    let server = in_process(&dir.0, r#"{"study_id": "s", "completion_code": "LIVE"}"#);
    let first = create_session(&server, "s", "5F8E1");
    assert_eq!(
        post_records(&server, &first, &json!({"records": three_summaries(0)})).status,
        200
    );
    assert_eq!(complete(&server, &first).json()["completion_code"], "LIVE");
    for (platform, id) in [
        ("Prolific", "5F8E1"),
        ("PROLIFIC", "5f8e1"),
        ("ProLiFiC", "\u{FF15}\u{FF26}\u{FF18}\u{FF25}\u{FF11}"),
        ("prolific", "\u{FF15}f8e\u{FF11}\u{3000}"),
    ] {
        let r = post_json(
            &server.url("/api/v1/sessions"),
            &json!({"study_id": "s", "participant": {"platform": platform, "id": id}}),
        );
        assert_eq!(
            (r.status, r.json()),
            (200, json!({"completed": true, "session_id": null})),
            "{platform:?} {id:?}"
        );
        let st = post_json(
            &server.url("/api/v1/participants/status"),
            &json!({"study_id": "s", "participant": {"platform": platform, "id": id}}),
        );
        assert_eq!(st.json(), json!({"completed": true}), "{platform:?} {id:?}");
    }
    for platform in [
        "\u{FF50}\u{FF52}\u{FF4F}\u{FF4C}\u{FF49}\u{FF46}\u{FF49}\u{FF43}",
        "prolific\u{200B}",
    ] {
        let r = post_json(
            &server.url("/api/v1/sessions"),
            &json!({"study_id": "s", "participant": {"platform": platform, "id": "x"}}),
        );
        assert_eq!(r.status, 422, "{}", r.body);
        assert_eq!(r.json()["field"], "participant.platform");
    }
    let ex = export_json(&server);
    assert_eq!(ex["sessions"].as_array().unwrap().len(), 1);
}
