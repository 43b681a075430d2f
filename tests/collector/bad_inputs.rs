//! At least 30 distinct bad inputs, each with the right status and error body, and nothing
//! stored from any of them.

use serde_json::{Value, json};

use crate::support::*;

struct Case {
    name: &'static str,
    method: &'static str,
    /// `{sid}` is replaced by the real session id.
    path: &'static str,
    content_type: Option<&'static str>,
    auth: Option<&'static str>,
    body: Vec<u8>,
    status: u16,
    /// The `field` the error must name, if any.
    field: Option<&'static str>,
}

fn case(
    name: &'static str,
    path: &'static str,
    body: Value,
    status: u16,
    field: Option<&'static str>,
) -> Case {
    Case {
        name,
        method: "POST",
        path,
        content_type: Some("application/json"),
        auth: None,
        body: body.to_string().into_bytes(),
        status,
        field,
    }
}

fn raw(name: &'static str, path: &'static str, body: &str, status: u16) -> Case {
    Case {
        body: body.as_bytes().to_vec(),
        ..case(name, path, Value::Null, status, None)
    }
}

const S: &str = "/api/v1/sessions";
const R: &str = "/api/v1/sessions/{sid}/records";

fn participant(id: Value) -> Value {
    json!({"study_id": "bad", "participant": {"platform": "prolific", "id": id}})
}

fn one(rec: Value) -> Value {
    json!({"records": [rec]})
}

fn with(mut v: Value, key: &str, value: Value) -> Value {
    v[key] = value;
    v
}

fn without(mut v: Value, key: &str) -> Value {
    v.as_object_mut().unwrap().remove(key);
    v
}

fn cases() -> Vec<Case> {
    let t = trial(0, "adaptive", 1, true, 0.5);
    let mut c = vec![
        // Sessions.
        raw("malformed JSON", S, "{\"study_id\": ", 400),
        raw(
            "trailing garbage",
            S,
            r#"{"study_id":"bad","participant":{"platform":"p","id":"1"}} x"#,
            400,
        ),
        case("not an object", S, json!([1, 2]), 422, None),
        case(
            "missing study_id",
            S,
            json!({"participant": {"platform": "p", "id": "1"}}),
            422,
            Some("study_id"),
        ),
        case(
            "study_id a number",
            S,
            json!({"study_id": 7, "participant": {"platform": "p", "id": "1"}}),
            422,
            Some("study_id"),
        ),
        case(
            "empty study_id",
            S,
            json!({"study_id": "", "participant": {"platform": "p", "id": "1"}}),
            422,
            Some("study_id"),
        ),
        case(
            "injection in study_id",
            S,
            json!({"study_id": "x'; DROP TABLE sessions;--", "participant": {"platform": "p", "id": "1"}}),
            422,
            Some("study_id"),
        ),
        case(
            "missing participant",
            S,
            json!({"study_id": "bad"}),
            422,
            Some("participant"),
        ),
        case(
            "missing participant.id",
            S,
            json!({"study_id": "bad", "participant": {"platform": "p"}}),
            422,
            Some("participant.id"),
        ),
        case(
            "participant.id a number",
            S,
            participant(json!(12)),
            422,
            Some("participant.id"),
        ),
        case(
            "huge participant.id",
            S,
            participant(json!("x".repeat(5000))),
            422,
            Some("participant.id"),
        ),
        case(
            "control chars in participant.id",
            S,
            participant(json!("a\u{0}b")),
            422,
            Some("participant.id"),
        ),
        case(
            "unknown top-level field",
            S,
            with(participant(json!("1")), "admin", json!(true)),
            422,
            Some("admin"),
        ),
        case(
            "client not an object",
            S,
            with(participant(json!("1")), "client", json!("ua")),
            422,
            Some("client"),
        ),
        // Records.
        raw("records: malformed JSON", R, "{\"records\": [", 400),
        case("records missing", R, json!({}), 422, Some("records")),
        case(
            "records not an array",
            R,
            json!({"records": {"seq": 0}}),
            422,
            Some("records"),
        ),
        case(
            "record not an object",
            R,
            json!({"records": [5]}),
            422,
            Some("records[0]"),
        ),
        case(
            "negative seq",
            R,
            one(env_rec(-1, "event", event("x"))),
            422,
            Some("records[0].seq"),
        ),
        case(
            "fractional seq",
            R,
            one(json!({"seq": 1.5, "kind": "event", "data": event("x")})),
            422,
            Some("records[0].seq"),
        ),
        case(
            "string seq",
            R,
            one(json!({"seq": "1", "kind": "event", "data": event("x")})),
            422,
            Some("records[0].seq"),
        ),
        case(
            "missing seq",
            R,
            one(json!({"kind": "event", "data": event("x")})),
            422,
            Some("records[0].seq"),
        ),
        case(
            "huge seq",
            R,
            one(env_rec(1 << 60, "event", event("x"))),
            422,
            Some("records[0].seq"),
        ),
        case(
            "duplicate seq in a batch",
            R,
            json!({"records": [env_rec(1, "event", event("a")), env_rec(1, "event", event("a"))]}),
            422,
            Some("records[1].seq"),
        ),
        case(
            "unknown kind",
            R,
            one(env_rec(1, "trail", t.clone())),
            422,
            Some("records[0].kind"),
        ),
        case(
            "missing data",
            R,
            one(json!({"seq": 1, "kind": "trial"})),
            422,
            Some("records[0].data"),
        ),
        case(
            "trial missing field",
            R,
            one(env_rec(1, "trial", without(t.clone(), "site"))),
            422,
            Some("records[0].data.site"),
        ),
        case(
            "trial wrong type",
            R,
            one(env_rec(
                1,
                "trial",
                with(t.clone(), "reading", json!("high")),
            )),
            422,
            Some("records[0].data.reading"),
        ),
        case(
            "trial out of range",
            R,
            one(env_rec(1, "trial", with(t.clone(), "reading", json!(1.5)))),
            422,
            Some("records[0].data.reading"),
        ),
        case(
            "trial unknown field",
            R,
            one(env_rec(1, "trial", with(t.clone(), "bonus", json!(1)))),
            422,
            Some("records[0].data.bonus"),
        ),
        case(
            "trial inconsistent followed",
            R,
            one(env_rec(
                1,
                "trial",
                with(t.clone(), "followed", json!(false)),
            )),
            422,
            Some("records[0].data.followed"),
        ),
        case(
            "trial unknown strategy",
            R,
            one(env_rec(
                1,
                "trial",
                with(t.clone(), "strategy", json!("random")),
            )),
            422,
            Some("records[0].data.strategy"),
        ),
        case(
            "trial nested bad value",
            R,
            one(env_rec(1, "trial", {
                let mut x = t.clone();
                x["agent"]["theta_hat"]["alpha0"] = json!(-1.0);
                x
            })),
            422,
            Some("records[0].data.agent.theta_hat.alpha0"),
        ),
        case(
            "event without name",
            R,
            one(env_rec(1, "event", json!({"visible": true}))),
            422,
            Some("records[0].data.name"),
        ),
        case(
            "event with huge name",
            R,
            one(env_rec(1, "event", json!({"name": "n".repeat(1000)}))),
            422,
            Some("records[0].data.name"),
        ),
        case(
            "event data not an object",
            R,
            one(env_rec(1, "event", json!("hidden"))),
            422,
            Some("records[0].data"),
        ),
        case(
            "questionnaire unknown instrument",
            R,
            one(env_rec(
                1,
                "questionnaire",
                with(questionnaire(0), "instrument", json!("iq")),
            )),
            422,
            Some("records[0].data.instrument"),
        ),
        case(
            "questionnaire value an object",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "demographics", "items": [{"id": "age", "value": {"x": 1}}]}),
            )),
            422,
            Some("records[0].data.items[0].value"),
        ),
        case(
            "questionnaire value out of scale",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "demographics", "items": [{"id": "a", "value": 101, "min": 0, "max": 100}]}),
            )),
            422,
            Some("records[0].data.items[0].value"),
        ),
        case(
            "questionnaire huge text",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "demographics", "items": [{"id": "a", "value": "y".repeat(20_000)}]}),
            )),
            422,
            Some("records[0].data.items[0].value"),
        ),
        case(
            "questionnaire attention check whose passed contradicts the answer",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "custom", "items": [{"id": "attn", "value": 2, "min": 1, "max": 5,
                       "attention": {"expected": 4, "passed": true}}]}),
            )),
            422,
            Some("records[0].data.items[0].attention.passed"),
        ),
        case(
            "questionnaire reverse-keyed item without min and max",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "custom", "items": [{"id": "r", "value": 2, "max": 5, "reverse": true}]}),
            )),
            422,
            Some("records[0].data.items[0].reverse"),
        ),
        case(
            "questionnaire reverse-keyed item with a text answer",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "custom", "items": [{"id": "r", "value": "often", "min": 1, "max": 5, "reverse": true}]}),
            )),
            422,
            Some("records[0].data.items[0].value"),
        ),
        case(
            "questionnaire empty other_text",
            R,
            one(env_rec(
                1,
                "questionnaire",
                json!({"instrument": "demographics", "items": [{"id": "gender", "value": "other", "other_text": ""}]}),
            )),
            422,
            Some("records[0].data.items[0].other_text"),
        ),
        case(
            "muir without mission",
            R,
            one(env_rec(
                1,
                "questionnaire",
                without(questionnaire(0), "mission"),
            )),
            422,
            Some("records[0].data.mission"),
        ),
        case(
            "session_meta bad order",
            R,
            one(env_rec(
                1,
                "session_meta",
                with(
                    session_meta(false),
                    "condition_order",
                    json!(["adaptive", "adaptive", "non-learner"]),
                ),
            )),
            422,
            Some("records[0].data.condition_order[1]"),
        ),
        case(
            "session_meta simulated a string",
            R,
            one(env_rec(
                1,
                "session_meta",
                with(session_meta(false), "simulated", json!("yes")),
            )),
            422,
            Some("records[0].data.simulated"),
        ),
        case(
            "mission_summary weight out of range",
            R,
            one(env_rec(
                1,
                "mission_summary",
                with(
                    mission_summary(0, "adaptive"),
                    "reported_health_weight",
                    json!(1.5),
                ),
            )),
            422,
            Some("records[0].data.reported_health_weight"),
        ),
        case(
            "one good record, one bad",
            R,
            json!({"records": [env_rec(1, "event", event("ok")), env_rec(2, "trial", with(t.clone(), "site", json!(-3)))]}),
            422,
            Some("records[1].data.site"),
        ),
        case(
            "same seq, other content",
            R,
            one(env_rec(0, "event", event("changed"))),
            409,
            Some("records[0].seq"),
        ),
        case(
            "unknown session",
            "/api/v1/sessions/0123456789abcdef0123456789abcdef/records",
            one(env_rec(0, "event", event("x"))),
            404,
            None,
        ),
        case(
            "injection in session id",
            "/api/v1/sessions/x'%20OR%20'1'='1/records",
            one(env_rec(0, "event", event("x"))),
            404,
            None,
        ),
        Case {
            auth: Some("-"),
            ..case(
                "records without a session token",
                R,
                one(env_rec(1, "event", event("x"))),
                401,
                None,
            )
        },
        Case {
            auth: Some("Bearer 0000000000000000000000000000000000000000000000000000000000000000"),
            ..case(
                "records with a guessed session token",
                R,
                one(env_rec(1, "event", event("x"))),
                403,
                None,
            )
        },
        Case {
            auth: Some("Bearer {other_token}"),
            ..case(
                "records with another session's token",
                R,
                one(env_rec(1, "event", event("x"))),
                403,
                None,
            )
        },
        Case {
            auth: Some("-"),
            ..case(
                "complete without a session token",
                "/api/v1/sessions/{sid}/complete",
                json!({}),
                401,
                None,
            )
        },
        case(
            "complete before the records meet the rule",
            "/api/v1/sessions/{sid}/complete",
            json!({}),
            409,
            Some("records"),
        ),
        case(
            "a simulated participant where simulation is off",
            S,
            json!({"study_id": "bad", "participant": {"platform": "prolific", "id": "sim", "simulated": true}}),
            422,
            Some("participant.simulated"),
        ),
        case(
            "an id of invisible characters only",
            S,
            participant(json!("\u{200B}\u{FEFF}")),
            422,
            Some("participant.id"),
        ),
        case(
            "complete unknown session",
            "/api/v1/sessions/nope/complete",
            json!({}),
            404,
            None,
        ),
        case(
            "body over the limit",
            R,
            json!({"records": [env_rec(1, "event", json!({"name": "big", "pad": "z".repeat(70_000)}))]}),
            413,
            None,
        ),
    ];
    // Content types, methods and auth.
    c.push(Case {
        content_type: Some("text/plain"),
        ..case(
            "text/plain body",
            R,
            one(env_rec(1, "event", event("x"))),
            415,
            None,
        )
    });
    c.push(Case {
        content_type: None,
        ..case("no content type", S, participant(json!("nct")), 415, None)
    });
    c.push(Case {
        content_type: Some("application/x-www-form-urlencoded"),
        ..raw("form body", S, "study_id=bad", 415)
    });
    c.push(Case {
        method: "GET",
        content_type: None,
        body: vec![],
        ..case("GET records", R, Value::Null, 405, None)
    });
    c.push(Case {
        method: "DELETE",
        content_type: None,
        body: vec![],
        ..case("DELETE sessions", S, Value::Null, 405, None)
    });
    c.push(Case {
        method: "POST",
        ..case(
            "POST export",
            "/api/v1/export?format=json",
            json!({}),
            405,
            None,
        )
    });
    let get = |name, path, auth, status, field| Case {
        method: "GET",
        content_type: None,
        body: vec![],
        auth,
        field,
        ..case(name, path, Value::Null, status, None)
    };
    c.push(get(
        "export without token",
        "/api/v1/export?format=json",
        None,
        401,
        None,
    ));
    c.push(get(
        "export with wrong token",
        "/api/v1/export?format=json",
        Some("Bearer wrong-token-wrong-token"),
        403,
        None,
    ));
    c.push(get(
        "export with Basic auth",
        "/api/v1/export?format=csv",
        Some("Basic dXNlcjpwYXNz"),
        401,
        None,
    ));
    c.push(get(
        "status without token",
        "/api/v1/status",
        None,
        401,
        None,
    ));
    c.push(get(
        "export bad format",
        "/api/v1/export?format=xlsx",
        Some("Bearer {token}"),
        400,
        Some("format"),
    ));
    c.push(get(
        "export bad table",
        "/api/v1/export?format=csv&table=users",
        Some("Bearer {token}"),
        400,
        Some("table"),
    ));
    c
}

#[test]
fn bad_inputs_are_refused_and_nothing_is_stored() {
    let dir = TempDir::new("bad");
    let server = Server::start(
        &dir.0,
        &Opts::new()
            .arg("--max-body-bytes")
            .arg("65536")
            .arg("--study")
            .arg(&{
                let p = dir.0.join("study.json");
                std::fs::write(
                    &p,
                    r#"{"study_id": "bad", "completion_code": "X", "allow_repeats": false}"#,
                )
                .unwrap();
                p.to_str().unwrap().to_string()
            }),
    );
    let s = create_session(&server, "bad", "baseline");
    let sid = s["session_id"].as_str().unwrap().to_string();
    let r = post_records(&server, &s, &one(env_rec(0, "event", event("first"))));
    assert_eq!(r.status, 200);
    let other = create_session(&server, "bad", "other");
    let other_sid = other["session_id"].as_str().unwrap().to_string();
    let before = export_json(&server);

    let cases = cases();
    assert!(cases.len() >= 30, "{} cases", cases.len());
    let mut names = std::collections::BTreeSet::new();
    for c in &cases {
        assert!(names.insert(c.name), "duplicate case name {}", c.name);
        let path = c.path.replace("{sid}", &sid);
        // Session paths carry the session's token unless the case says otherwise ("-": none).
        let session_path = c.path.starts_with("/api/v1/sessions/");
        let auth = match c.auth {
            Some("-") => None,
            Some(a) => Some(
                a.replace("{token}", TOKEN)
                    .replace("{other_token}", other["session_token"].as_str().unwrap()),
            ),
            None if session_path => Some(bearer(&s)),
            None => None,
        };
        let mut headers: Vec<(&str, &str)> = Vec::new();
        if let Some(ct) = c.content_type {
            headers.push(("Content-Type", ct));
        }
        if let Some(a) = &auth {
            headers.push(("Authorization", a));
        }
        let body = (!c.body.is_empty() || c.method == "POST").then_some(c.body.as_slice());
        let r = request(c.method, &server.url(&path), &headers, body);
        assert_eq!(r.status, c.status, "{}: {}", c.name, r.body);
        let j: Value = serde_json::from_str(&r.body)
            .unwrap_or_else(|_| panic!("{}: error body is not JSON: {:?}", c.name, r.body));
        assert!(
            j["error"].as_str().is_some_and(|e| !e.is_empty()),
            "{}: {j}",
            c.name
        );
        if let Some(f) = c.field {
            assert_eq!(j["field"], f, "{}: {j}", c.name);
        }
        if c.status == 401 {
            assert_eq!(r.header("www-authenticate"), Some("Bearer"), "{}", c.name);
        }
    }
    let after = export_json(&server);
    assert_eq!(before, after, "a rejected request stored something");
    assert_eq!(after["sessions"].as_array().unwrap().len(), 2);
    assert_eq!(stored_seqs(&after, &sid), vec![0]);
    assert_eq!(stored_seqs(&after, &other_sid), Vec::<i64>::new());
    assert!(
        after["sessions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["completed"] == false)
    );
    // An injection-looking participant id is data, stored verbatim, and breaks nothing.
    let evil = "Robert'); DROP TABLE records;-- <script>";
    let s2 = create_session(&server, "bad", evil);
    let ex = export_json(&server);
    let found = ex["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["session_id"] == s2["session_id"])
        .unwrap();
    assert_eq!(found["participant"]["id"], evil);
    assert_eq!(stored_seqs(&ex, &sid), vec![0]);
}
