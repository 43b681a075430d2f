//! `/complete` replays every mission (crate/src/collector/replay.rs, docs/collector.md "The
//! replay"): a session played by the real mission engine on the seeds the collector dealt, its
//! records sent as they are made on the manual clock, earns the code; made-up, edited,
//! reordered, borrowed, too fast and all-at-once sessions are rejected with their reason, which
//! the console, the approvals and the export show, and which frees the session's row. A
//! required questionnaire item left unanswered leaves the session incomplete.

use std::path::Path;
use std::time::Duration;

use serde_json::{Value, json};
use trustaware::reward::Action;
use trustaware::strategy::Strategy;
use trustaware::study::{MissionSlot, StudyMissions};

use crate::support::*;

/// The page config the study file names: 10-site missions, a post-mission questionnaire with
/// one required and one optional item.
fn page_config() -> Value {
    json!({
        "mission": {"num_sites": 10, "threats_per_mission": 6, "drone_concentration": 8},
        "practice": {"num_sites": 2, "threats": 1, "seed": 5, "strategy": "non-learner"},
        "agent": {"robot_health_weight": 0.7},
        "post_mission_questionnaires": [{"instrument": "muir_trust", "items": [
            {"id": "muir_1", "type": "slider", "text": "a"},
            {"id": "muir_2", "type": "slider", "text": "b", "required": false}]}]
    })
}

fn missions() -> StudyMissions {
    let c = page_config();
    serde_json::from_value(json!({"mission": c["mission"], "practice": c["practice"],
                                  "agent": c["agent"]}))
    .unwrap()
}

fn collector(dir: &Path) -> InProcess {
    std::fs::write(dir.join("page.json"), page_config().to_string()).unwrap();
    let study = dir.join("study.json");
    std::fs::write(
        &study,
        r#"{"study_id": "s", "completion_code": "LIVE", "page_config": "page.json",
            "allow_simulation": true}"#,
    )
    .unwrap();
    InProcess::start(dir, |c| {
        c.studies = vec![study];
        c.abandon_after = Duration::from_secs(3600);
    })
}

fn open(server: &InProcess, id: &str, simulated: bool) -> Value {
    let mut participant = json!({"platform": "prolific", "id": id});
    if simulated {
        participant["simulated"] = json!(true);
    }
    let r = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": "s", "participant": participant}),
    );
    assert_eq!(r.status, 201, "{}", r.body);
    r.json()
}

/// One record to send and the real milliseconds of play before it exists.
struct Step {
    kind: &'static str,
    data: Value,
    after_ms: i64,
}

/// The session played on the real engine, as the page's flow makes its records: per mission a
/// `mission_start`, each site's trial (1.5 s deciding, following the recommendation but at
/// every third site), the summary and the questionnaire.
fn play(session: &Value) -> Vec<Step> {
    let seeds: Vec<u64> = serde_json::from_value(session["mission_seeds"].clone())
        .expect("the session answer has mission_seeds");
    let order: Vec<Strategy> = session["condition_order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| Strategy::from_name(s.as_str().unwrap()).unwrap())
        .collect();
    let study = missions();
    let mut meta = session_meta(false);
    meta["speed"] = json!(1.0);
    let mut steps = vec![Step {
        kind: "session_meta",
        data: meta,
        after_ms: 20_000,
    }];
    for m in 0..3u32 {
        let mut engine = study
            .mission(
                MissionSlot::Position(m),
                order[m as usize],
                seeds[m as usize],
            )
            .unwrap();
        let start = engine.begin(Some(0.6), Some(0.5)).unwrap();
        let mut data = serde_json::to_value(&start).unwrap();
        data["name"] = json!("mission_start");
        steps.push(Step {
            kind: "event",
            data,
            after_ms: 10_000,
        });
        for site in 0..10u32 {
            let view = engine.decide().unwrap();
            let rec = view.recommendation.unwrap();
            let action = if site % 3 == 2 {
                match rec {
                    Action::Use => Action::NotUse,
                    Action::NotUse => Action::Use,
                }
            } else {
                rec
            };
            let v = engine.choose(action, 1_500.0, Some(1_512.0)).unwrap();
            let search_ms = v.outcome.unwrap().search_s * 1000.0 * 0.1;
            let trial = engine.rate(0.55 + 0.03 * f64::from(site)).unwrap();
            steps.push(Step {
                kind: "trial",
                data: serde_json::to_value(&trial).unwrap(),
                after_ms: 1_500 + search_ms as i64 + 1_000,
            });
        }
        steps.push(Step {
            kind: "mission_summary",
            data: serde_json::to_value(engine.summary().unwrap()).unwrap(),
            after_ms: 3_000,
        });
        steps.push(Step {
            kind: "questionnaire",
            data: json!({"instrument": "muir_trust", "mission": m, "items": [
                {"id": "muir_1", "value": 70, "min": 0, "max": 100},
                {"id": "muir_2", "value": null, "min": 0, "max": 100}]}),
            after_ms: 30_000,
        });
    }
    steps
}

/// Sends each step as the page would: the clock advanced by its play time, then the record
/// alone, numbered in order.
fn send(server: &InProcess, session: &Value, steps: &[Step]) {
    for (seq, s) in steps.iter().enumerate() {
        server
            .clock
            .advance(Duration::from_millis(s.after_ms as u64));
        let r = post_records(
            server,
            session,
            &json!({"records": [env_rec(seq as i64, s.kind, s.data.clone())]}),
        );
        assert_eq!(r.status, 200, "{}", r.body);
    }
}

/// The `n`-th trial step (0-based over the session) of mission `m`, site `site`.
fn trial_step(steps: &mut [Step], m: u32, site: u32) -> &mut Step {
    steps
        .iter_mut()
        .find(|s| s.kind == "trial" && s.data["mission"] == m && s.data["site"] == site)
        .unwrap()
}

/// An edit of a played session's steps.
type Edit = Box<dyn Fn(&Value, &mut Vec<Step>)>;

/// `/complete` refuses with 409 and `reject: <reason>`; returns the reason.
fn rejected(server: &InProcess, session: &Value) -> String {
    let c = complete(server, session);
    assert_eq!(c.status, 409, "{}", c.body);
    let reason = c.json()["error"].as_str().unwrap().to_string();
    assert!(reason.starts_with("reject: "), "{reason}");
    // Judged once: asked again, the same answer.
    let again = complete(server, session);
    assert_eq!(
        (again.status, again.json()["error"].as_str().unwrap()),
        (409, reason.as_str())
    );
    reason
}

#[test]
fn a_session_played_on_the_engine_passes_and_earns_the_code() {
    let dir = TempDir::new("replay-honest");
    let server = collector(&dir.0);
    let s = open(&server, "honest", false);
    assert_eq!(s["mission_seeds"].as_array().map(Vec::len), Some(3), "{s}");
    let steps = play(&s);
    send(&server, &s, &steps);
    let c = complete(&server, &s);
    assert_eq!(c.status, 200, "{}", c.body);
    assert_eq!(c.json()["completion_code"], "LIVE");
    // Resumed with its token, the session says the same seeds.
    let sid = s["session_id"].as_str().unwrap();
    let listed = admin_get(&server, "/api/v1/admin/sessions?study=s").json();
    let row = &listed["sessions"][0];
    assert_eq!(
        (row["state"].as_str(), &row["excluded"]),
        (Some("completed"), &json!(false)),
        "{listed}"
    );
    assert_eq!(row["session_id"], sid);
}

#[test]
fn made_up_edited_reordered_and_borrowed_sessions_are_rejected_with_their_reason() {
    let dir = TempDir::new("replay-forged");
    let server = collector(&dir.0);
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "made-up",
            Box::new(|_, steps: &mut Vec<Step>| {
                for st in steps.iter_mut().filter(|s| s.kind == "trial") {
                    let (m, site) = (
                        st.data["mission"].as_u64().unwrap(),
                        st.data["site"].as_u64().unwrap(),
                    );
                    let strategy = st.data["strategy"].as_str().unwrap().to_string();
                    st.data = trial(m as u32, &strategy, site as u32, true, 0.7);
                }
            }),
            "replay differs at mission 0 site 0",
        ),
        (
            "one choice edited",
            Box::new(|_, steps: &mut Vec<Step>| {
                let t = &mut trial_step(steps, 1, 4).data;
                let flipped = 1 - t["action"].as_u64().unwrap();
                t["action"] = json!(flipped);
                t["followed"] = json!(t["recommendation"] == json!(flipped));
            }),
            "replay differs at mission 1 site 4",
        ),
        (
            "one reading edited",
            Box::new(|_, steps: &mut Vec<Step>| {
                trial_step(steps, 2, 7).data["reading"] = json!(0.5);
            }),
            "replay differs at mission 2 site 7: `reading` is 0.5 in the record",
        ),
        (
            "one rating edited after the fact",
            Box::new(|_, steps: &mut Vec<Step>| {
                // The rating is the participant's to give, but the agent's later beliefs follow
                // from it: the next site's record no longer matches.
                trial_step(steps, 0, 5).data["trust_rating"] = json!(0.99);
            }),
            "replay differs at mission 0 site 6",
        ),
        (
            "reordered",
            Box::new(|_, steps: &mut Vec<Step>| {
                let i = steps
                    .iter()
                    .position(|s| {
                        s.kind == "trial" && s.data["mission"] == 0 && s.data["site"] == 3
                    })
                    .unwrap();
                steps.swap(i, i + 1);
            }),
            "mission 0 site 3: the trial of seq",
        ),
        (
            "from another session",
            Box::new(|_, _| {}),
            "mission 0 was played on seed",
        ),
    ];
    let donor = open(&server, "donor", false);
    let donor_steps = play(&donor);
    for (i, (name, edit, expected)) in cases.iter().enumerate() {
        let s = open(&server, &format!("forger-{i}"), false);
        let mut steps = if *name == "from another session" {
            play(&donor)
        } else {
            play(&s)
        };
        if *name == "from another session" {
            // The donor's records, its order too: only the seed gives them away.
            let mut s2 = s.clone();
            s2["condition_order"] = donor["condition_order"].clone();
            assert_eq!(steps.len(), donor_steps.len());
            if s["condition_order"] != donor["condition_order"] {
                // Another row: the strategy gives it away first; either way it is rejected.
                edit(&s2, &mut steps);
                send(&server, &s, &steps);
                let reason = rejected(&server, &s);
                assert!(
                    reason.contains("strategy") || reason.contains("seed"),
                    "{name}: {reason}"
                );
                continue;
            }
        }
        edit(&s, &mut steps);
        send(&server, &s, &steps);
        let reason = rejected(&server, &s);
        assert!(reason.contains(expected), "{name}: {reason}");
    }
}

#[test]
fn too_fast_and_all_at_once_sessions_are_rejected() {
    let dir = TempDir::new("replay-timing");
    let server = collector(&dir.0);
    // Every record 100 ms after the one before: a 10-site mission is not played in a second.
    let s = open(&server, "fast", false);
    let mut steps = play(&s);
    for st in &mut steps {
        st.after_ms = 100;
    }
    send(&server, &s, &steps);
    let reason = rejected(&server, &s);
    assert!(reason.starts_with("reject: too fast: mission 0 site 0 arrived 0.3 s after the session opened, but playing the sites up to it takes at least 5.0 s"), "{reason}");

    // Waiting out the whole play, then everything in one batch.
    let s = open(&server, "batch", false);
    let steps = play(&s);
    server.clock.advance(Duration::from_millis(
        steps.iter().map(|s| s.after_ms as u64).sum(),
    ));
    let all: Vec<Value> = steps
        .iter()
        .enumerate()
        .map(|(i, st)| env_rec(i as i64, st.kind, st.data.clone()))
        .collect();
    let r = post_records(&server, &s, &json!({ "records": all }));
    assert_eq!(r.status, 200, "{}", r.body);
    let reason = rejected(&server, &s);
    assert!(
        reason.starts_with("reject: all at once: mission 0's 10 trials arrived within 0.0 s"),
        "{reason}"
    );
}

#[test]
fn a_rejected_session_shows_in_the_console_the_approvals_and_the_export_and_holds_no_row() {
    let dir = TempDir::new("replay-shown");
    let server = collector(&dir.0);
    let s = open(&server, "forger", false);
    let row = s["order_row"].as_u64().unwrap();
    let mut steps = play(&s);
    trial_step(&mut steps, 2, 7).data["reading"] = json!(0.5);
    send(&server, &s, &steps);
    let reason = rejected(&server, &s);
    assert!(reason.contains("mission 2 site 7"), "{reason}");

    let listed = admin_get(&server, "/api/v1/admin/sessions?study=s").json();
    let shown = &listed["sessions"][0];
    assert_eq!(shown["state"], "rejected", "{listed}");
    assert_eq!(shown["exclusion_reason"], json!(reason));
    assert_eq!(shown["completion_code"], Value::Null);

    let csv = admin_get(&server, "/api/v1/admin/approvals?study=s").body;
    let line = csv.lines().nth(1).expect("the rejected session is listed");
    assert!(line.starts_with("forger,prolific,s,"), "{csv}");
    assert!(
        line.contains(",,,true,\"reject: replay differs at mission 2 site 7"),
        "{csv}"
    );

    let export = export_json(&server);
    let e = &export["sessions"][0];
    assert_eq!(
        (&e["excluded"], &e["exclusion_reason"]),
        (&json!(true), &json!(reason)),
        "{e}"
    );

    // It holds no Latin-square row (it is not active, not completed: rejected).
    let overview = admin_get(&server, "/api/v1/admin/overview?study=s").json();
    let rows = overview["studies"][0]["condition_orders"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(rows.len(), 3, "{overview}");
    for r in rows {
        assert_eq!(r["participants"], 0, "row {row}: {overview}");
    }
}

#[test]
fn a_required_item_unanswered_leaves_the_session_incomplete() {
    let dir = TempDir::new("replay-items");
    let server = collector(&dir.0);
    let s = open(&server, "skipper", false);
    let mut steps = play(&s);
    let q = steps
        .iter_mut()
        .find(|s| s.kind == "questionnaire" && s.data["mission"] == 1)
        .unwrap();
    q.data["items"][0]["value"] = Value::Null;
    send(&server, &s, &steps);
    let c = complete(&server, &s);
    assert_eq!(c.status, 409, "{}", c.body);
    let error = c.json()["error"].as_str().unwrap().to_string();
    assert!(
        error.contains("questionnaire muir_trust of mission 1 (required items unanswered: muir_1)"),
        "{error}"
    );
    // Not a rejection: answered later (a new record), the session completes.
    let r = post_records(
        &server,
        &s,
        &json!({"records": [env_rec(steps.len() as i64, "questionnaire", json!({
            "instrument": "muir_trust", "mission": 1,
            "items": [{"id": "muir_1", "value": 40, "min": 0, "max": 100}]}))]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    assert_eq!(complete(&server, &s).status, 200);
}

/// A simulated (pilot) session plays its own seeds at `?speed=`: the timing rule is not
/// applied to it, but its records must replay.
#[test]
fn a_pilot_session_is_replayed_without_the_timing_rule() {
    let dir = TempDir::new("replay-pilot");
    let server = collector(&dir.0);
    for (id, edit) in [("pilot-ok", false), ("pilot-edited", true)] {
        let s = open(&server, id, true);
        let mut steps = play(&s);
        for st in &mut steps {
            st.after_ms = 5;
        }
        if edit {
            trial_step(&mut steps, 1, 2).data["health_after"] = json!(0.0);
        }
        send(&server, &s, &steps);
        let c = complete(&server, &s);
        if edit {
            assert_eq!(c.status, 409, "{}", c.body);
            assert!(
                c.body.contains("replay differs at mission 1 site 2"),
                "{}",
                c.body
            );
        } else {
            assert_eq!(c.status, 200, "{}", c.body);
            assert_eq!(
                (c.json()["pilot"].as_bool(), &c.json()["completion_code"]),
                (Some(true), &Value::Null)
            );
        }
    }
}

/// A page sped up without the simulated participant (`?speed=20` under `allow_speed`, a
/// researcher trying the study) is a pilot: its records replay, its clock is not held to real
/// time, and it gets no live code.
#[test]
fn a_sped_up_page_is_a_pilot() {
    let dir = TempDir::new("replay-speed");
    let server = collector(&dir.0);
    let s = open(&server, "researcher", false);
    let mut steps = play(&s);
    steps[0].data["speed"] = json!(20.0);
    for st in &mut steps {
        st.after_ms = 5;
    }
    send(&server, &s, &steps);
    let c = complete(&server, &s);
    assert_eq!(c.status, 200, "{}", c.body);
    assert_eq!(
        (c.json()["pilot"].as_bool(), &c.json()["completion_code"]),
        (Some(true), &Value::Null)
    );
}
