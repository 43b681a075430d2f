//! Issue 9's findings, each as the attack that found it: stalled connections, floods, oversized
//! sessions, unusable databases, formula injection, files the static server should not hand
//! out, and the small contract holes. Every request loop is bounded in count and time; the only
//! time bounds asserted are generous multiples of a configured short timeout.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::support::*;

/// A configured short timeout, and how long the tests allow for it to act.
const SHORT: Duration = Duration::from_secs(1);
const ALLOW: Duration = Duration::from_secs(10);

fn addr_of(server: &impl Endpoint) -> SocketAddr {
    server.base().trim_start_matches("http://").parse().unwrap()
}

/// Connects from the loopback address `from` (127.0.0.N: another client, as the limits see it).
fn connect_from(from: &str, to: SocketAddr) -> TcpStream {
    let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
    let local: SocketAddr = format!("{from}:0").parse().unwrap();
    socket.bind(&local.into()).unwrap();
    socket.connect(&to.into()).unwrap();
    let stream: TcpStream = socket.into();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    stream
}

/// One request over a fresh connection from `from`; the status and the JSON body.
fn raw_post_from(from: &str, server: &impl Endpoint, path: &str, body: &Value) -> (u16, Value) {
    let mut s = connect_from(from, addr_of(server));
    let body = body.to_string();
    write!(
        s,
        "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    let status = out[9..12].parse().unwrap();
    let body = out.split_once("\r\n\r\n").unwrap().1;
    (status, serde_json::from_str(body).unwrap_or(Value::Null))
}

/// True if the server closed `s` (EOF or reset) before `ALLOW` passed.
fn closed_by_server(s: &mut TcpStream) -> bool {
    s.set_read_timeout(Some(ALLOW)).unwrap();
    let mut buf = [0u8; 4096];
    loop {
        match s.read(&mut buf) {
            Ok(0) => return true,
            Ok(_) => continue, // a 408 or 400 before the close
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return false;
            }
            Err(_) => return true,
        }
    }
}

fn short_timeouts(c: &mut trustaware::collector::Config) {
    c.limits.header_read_timeout = SHORT;
    c.limits.request_timeout = SHORT;
    c.limits.idle_timeout = SHORT * 2;
}

#[test]
fn stalled_connections_are_closed_after_the_header_read_timeout() {
    let dir = TempDir::new("stalled");
    let server = InProcess::start(&dir.0, short_timeouts);
    let mut stalled: Vec<TcpStream> = (0..40)
        .map(|i| {
            let mut s = TcpStream::connect(addr_of(&server)).unwrap();
            // Half the head, never the end of it; or nothing at all.
            if i % 2 == 0 {
                s.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
                    .unwrap();
            }
            s
        })
        .collect();
    let started = Instant::now();
    for s in &mut stalled {
        assert!(closed_by_server(s), "a stalled connection was left open");
    }
    assert!(started.elapsed() < ALLOW);
}

#[test]
fn a_body_that_stops_coming_is_answered_408_and_closed() {
    let dir = TempDir::new("slow-body");
    let server = InProcess::start(&dir.0, short_timeouts);
    let mut s = TcpStream::connect(addr_of(&server)).unwrap();
    s.write_all(
        b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
          Content-Length: 1000\r\n\r\n{\"study_id\":",
    )
    .unwrap();
    s.set_read_timeout(Some(ALLOW)).unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let out = String::from_utf8_lossy(&out);
    assert!(out.starts_with("HTTP/1.1 408"), "{out}");
    assert!(out.contains("application/json"), "{out}");
}

#[test]
fn more_stalled_sockets_than_the_cap_do_not_lock_out_healthz() {
    let dir = TempDir::new("cap");
    let server = InProcess::start(&dir.0, |c| {
        short_timeouts(c);
        c.limits.max_connections = 16;
    });
    // Three times the cap, all silent: the cap keeps the server's descriptors, the timeout
    // frees the slots, and a real request gets through behind them.
    let _stalled: Vec<TcpStream> = (0..48)
        .map(|_| TcpStream::connect(addr_of(&server)).unwrap())
        .collect();
    let r = request("GET", &server.url("/healthz"), &[], None);
    assert_eq!(r.status, 200, "{}", r.body);
}

fn session_body(participant: &str) -> Value {
    json!({"study_id": "s", "participant": {"platform": "prolific", "id": participant}})
}

#[test]
fn a_session_flood_from_one_address_gets_429_with_retry_after_and_others_are_served() {
    let dir = TempDir::new("session-rate");
    let server = InProcess::start(&dir.0, |c| c.limits.session_rate_per_min = 3);
    let url = server.url("/api/v1/sessions");
    for i in 0..3 {
        assert_eq!(post_json(&url, &session_body(&format!("p{i}"))).status, 201);
    }
    let refused = post_json(&url, &session_body("p3"));
    assert_eq!(refused.status, 429, "{}", refused.body);
    assert!(
        refused.json()["error"]
            .as_str()
            .unwrap()
            .contains("retry after")
    );
    let wait: u64 = refused.header("retry-after").unwrap().parse().unwrap();
    assert_eq!(wait, 20, "3 a minute: one every 20 s");
    // Another client address is not held up by this one.
    let (status, _) = raw_post_from("127.0.0.2", &server, "/api/v1/sessions", &session_body("q"));
    assert_eq!(status, 201);
    // After Retry-After (on the collector's clock) the first address may create again.
    server.clock.advance(Duration::from_secs(wait));
    assert_eq!(post_json(&url, &session_body("p3")).status, 201);
}

#[test]
fn an_upload_flood_gets_429_and_the_page_s_retry_is_accepted_later() {
    let dir = TempDir::new("upload-rate");
    let server = InProcess::start(&dir.0, |c| c.limits.upload_rate_per_min = 2);
    let s = create_session(&server, "s", "p");
    let url = records_url(&server, s["session_id"].as_str().unwrap());
    let batch = |seq| json!({"records": [env_rec(seq, "event", event("x"))]});
    assert_eq!(post_as(&url, &s, &batch(0)).status, 200);
    assert_eq!(post_as(&url, &s, &batch(1)).status, 200);
    let r = post_as(&url, &s, &batch(2));
    assert_eq!(r.status, 429);
    assert_eq!(r.header("retry-after"), Some("30"));
    server.clock.advance(Duration::from_secs(30));
    assert_eq!(post_as(&url, &s, &batch(2)).json()["acked_through"], 2);
}

#[test]
fn an_upload_flood_is_counted_in_records_not_requests() {
    let dir = TempDir::new("record-rate");
    // 6 records a minute: one every 10 s.
    let server = InProcess::start(&dir.0, |c| c.limits.record_rate_per_min = 6);
    let s = create_session(&server, "s", "p");
    let url = records_url(&server, s["session_id"].as_str().unwrap());
    let recs = |seqs: std::ops::Range<i64>| json!({"records": seqs.map(|i| env_rec(i, "event", event("x"))).collect::<Vec<_>>()});
    assert_eq!(post_as(&url, &s, &recs(0..4)).json()["acked_through"], 3);
    // Two requests were made, but the bucket lost four records: three more do not fit.
    let r = post_as(&url, &s, &recs(4..7));
    assert_eq!(r.status, 429, "{}", r.body);
    assert_eq!(r.header("retry-after"), Some("10"));
    assert_eq!(r.json()["retry_after_s"], 10);
    assert!(stored_seqs(&export_json(&server), s["session_id"].as_str().unwrap()).len() == 4);
    // The page waits as told and sends the same batch again.
    server.clock.advance(Duration::from_secs(10));
    assert_eq!(post_as(&url, &s, &recs(4..7)).json()["acked_through"], 6);
    // A batch larger than the bucket costs the whole bucket, so it can still be sent.
    server.clock.advance(Duration::from_secs(60));
    assert_eq!(post_as(&url, &s, &recs(7..17)).json()["acked_through"], 16);
    assert_eq!(post_as(&url, &s, &recs(17..18)).status, 429);
}

#[test]
fn a_session_s_cap_counts_what_it_stored_before_a_restart() {
    let dir = TempDir::new("session-cap-restart");
    let caps = |c: &mut trustaware::collector::Config| c.limits.max_session_records = 3;
    let recs = |seqs: std::ops::Range<i64>| json!({"records": seqs.map(|i| env_rec(i, "event", event("x"))).collect::<Vec<_>>()});
    let s = {
        let server = InProcess::start(&dir.0, caps);
        let s = create_session(&server, "s", "p");
        let url = records_url(&server, s["session_id"].as_str().unwrap());
        assert_eq!(post_as(&url, &s, &recs(0..2)).json()["acked_through"], 1);
        s
    };
    let server = InProcess::start(&dir.0, caps);
    let url = records_url(&server, s["session_id"].as_str().unwrap());
    assert_eq!(post_as(&url, &s, &recs(2..3)).json()["acked_through"], 2);
    let r = post_as(&url, &s, &recs(3..4));
    assert_eq!(r.status, 413, "{}", r.body);
    // A refused batch is not counted: a batch sent again that is all stored still fits.
    assert_eq!(post_as(&url, &s, &recs(0..3)).status, 200);
}

#[test]
fn a_session_stops_at_its_record_and_byte_caps() {
    let dir = TempDir::new("session-cap");
    let server = InProcess::start(&dir.0, |c| {
        c.limits.max_session_records = 3;
        c.limits.max_session_bytes = 4096;
    });
    let s = create_session(&server, "s", "p");
    let url = records_url(&server, s["session_id"].as_str().unwrap());
    let recs = |seqs: std::ops::Range<i64>| json!({"records": seqs.map(|i| env_rec(i, "event", event("x"))).collect::<Vec<_>>()});
    assert_eq!(post_as(&url, &s, &recs(0..3)).json()["acked_through"], 2);
    // Sending the same records again is no growth: still acknowledged.
    assert_eq!(post_as(&url, &s, &recs(0..3)).status, 200);
    let r = post_as(&url, &s, &recs(3..4));
    assert_eq!(r.status, 413, "{}", r.body);
    assert_eq!(r.json()["field"], "records");
    // Bytes: one big record in a fresh session.
    let t = create_session(&server, "s", "big");
    let url = records_url(&server, t["session_id"].as_str().unwrap());
    let big = json!({"name": "x", "pad": "y".repeat(5000)});
    let r = post_as(&url, &t, &json!({"records": [env_rec(0, "event", big)]}));
    assert_eq!(r.status, 413, "{}", r.body);
    let stored = stored_seqs(&export_json(&server), t["session_id"].as_str().unwrap());
    assert!(stored.is_empty(), "{stored:?}");
}

#[test]
fn duplicate_keys_and_inexact_integers_are_refused_naming_the_field() {
    let dir = TempDir::new("exact-json");
    let server = InProcess::start(&dir.0, |_| {});
    let post_text = |path: &str, text: &str| {
        request(
            "POST",
            &server.url(path),
            &[("Content-Type", "application/json")],
            Some(text.as_bytes()),
        )
    };
    let r = post_text(
        "/api/v1/sessions",
        r#"{"study_id": "s", "study_id": "t", "participant": {"platform": "p", "id": "a"}}"#,
    );
    assert_eq!(r.status, 422, "{}", r.body);
    assert_eq!(r.json()["field"], "study_id");
    let s = create_session(&server, "s", "p");
    let path = format!(
        "/api/v1/sessions/{}/records",
        s["session_id"].as_str().unwrap()
    );
    let r = post_text(
        &path,
        r#"{"records": [{"seq": 0, "kind": "event", "data": {"name": "x", "n": 18446744073709551616}}]}"#,
    );
    assert_eq!(r.status, 422, "{}", r.body);
    assert_eq!(r.json()["field"], "records[0].data.n");
    assert!(
        r.json()["error"]
            .as_str()
            .unwrap()
            .contains("too large to store exactly")
    );
}

#[test]
fn every_4xx_is_the_json_error_and_the_bearer_scheme_is_case_insensitive() {
    let dir = TempDir::new("contract-holes");
    let server = InProcess::start(&dir.0, |_| {});
    let r = post_json(
        &server.url("/api/v1/sessions/%ff/records"),
        &json!({"records": []}),
    );
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].is_string(), "{}", r.body);
    let r = request(
        "GET",
        &server.url("/api/v1/export?format=%ff%fe"),
        &[],
        None,
    );
    assert!(r.json()["error"].is_string());
    let r = request("GET", &server.url("/no-such-file.js"), &[], None);
    assert_eq!(r.status, 404);
    assert_eq!(r.json()["error"], "not found");
    for scheme in ["bearer", "BEARER", "Bearer"] {
        let auth = format!("{scheme} {TOKEN}");
        let r = request(
            "GET",
            &server.url("/api/v1/status"),
            &[("Authorization", &auth)],
            None,
        );
        assert_eq!(r.status, 200, "{scheme}: {}", r.body);
    }
}

#[test]
fn the_static_server_serves_no_dotfiles_and_no_symlinks_out_and_says_how_to_cache() {
    let dir = TempDir::new("static");
    let outside = dir.0.join("outside.txt");
    std::fs::write(&outside, "secret").unwrap();
    let server = InProcess::start(&dir.0, |c| {
        let web = &c.web;
        std::fs::create_dir_all(web.join("app")).unwrap();
        std::fs::write(web.join("app/main.js"), "export {};").unwrap();
        std::fs::write(web.join(".admin-token"), "x").unwrap();
        std::fs::create_dir_all(web.join(".git")).unwrap();
        std::fs::write(web.join(".git/config"), "x").unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&outside, web.join("out.txt")).unwrap();
            std::os::unix::fs::symlink(web.join("app/main.js"), web.join("in.js")).unwrap();
            std::os::unix::fs::symlink(web.join(".admin-token"), web.join("token.txt")).unwrap();
        }
    });
    let ok = request("GET", &server.url("/app/main.js"), &[], None);
    assert_eq!(ok.status, 200);
    assert_eq!(ok.header("cache-control"), Some("no-cache"));
    assert_eq!(request("GET", &server.url("/"), &[], None).status, 200);
    for refused in [
        "/.admin-token",
        "/%2eadmin-token",
        "/.git/config",
        "/app/../.admin-token",
        "/out.txt",
        "/token.txt",
    ] {
        let r = request("GET", &server.url(refused), &[], None);
        assert_eq!(r.status, 404, "{refused}: {}", r.body);
        assert!(!r.body.contains("secret"));
    }
    #[cfg(unix)]
    assert_eq!(request("GET", &server.url("/in.js"), &[], None).status, 200);
    // API answers are never cached.
    let r = request("GET", &server.url("/healthz"), &[], None);
    assert_eq!(r.header("cache-control"), Some("no-store"));
}

/// A copy of the binary that the unprivileged user can run: the build's own may sit under a
/// directory only its owner can enter (a clone in `mktemp -d`, mode 0700).
fn binary_for_nobody() -> std::path::PathBuf {
    static COPY: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    COPY.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("trustaware-bin-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bin = dir.join("trustaware");
        std::fs::copy(env!("CARGO_BIN_EXE_trustaware"), &bin).unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
            std::fs::set_permissions(&bin, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        bin
    })
    .clone()
}

/// `trustaware serve` with `args` that must refuse to start: its exit code and stderr.
fn refused(args: &[&std::ffi::OsStr], as_nobody: bool) -> (Option<i32>, String) {
    let mut cmd = Command::new(if as_nobody {
        binary_for_nobody()
    } else {
        env!("CARGO_BIN_EXE_trustaware").into()
    });
    cmd.arg("serve")
        .args(["--addr", "127.0.0.1:0"])
        .args(args)
        .env("TRUSTAWARE_ADMIN_TOKEN", TOKEN)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    #[cfg(unix)]
    if as_nobody {
        use std::os::unix::process::CommandExt;
        cmd.uid(65534).gid(65534);
    }
    #[allow(clippy::zombie_processes)] // waited for below, or killed
    let mut child = cmd.spawn().unwrap();
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(20) {
        if child.try_wait().unwrap().is_some() {
            let out = child.wait_with_output().unwrap();
            return (
                out.status.code(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("serve {args:?} did not refuse to start");
}

/// A database with one session, checkpointed so the main file holds everything.
fn make_db(dir: &Path) -> std::path::PathBuf {
    let server = Server::start(dir, &Opts::new());
    create_session(&server, "s", "p");
    server.kill();
    let db = dir.join("db").join("t.sqlite");
    let conn = rusqlite::Connection::open(&db).unwrap();
    conn.execute_batch("PRAGMA wal_checkpoint(TRUNCATE);")
        .unwrap();
    drop(conn);
    db
}

#[test]
fn serve_refuses_a_database_with_garbage_pages() {
    let dir = TempDir::new("garbage");
    let db = make_db(&dir.0);
    let mut bytes = std::fs::read(&db).unwrap();
    let page = 4096;
    assert!(bytes.len() >= 3 * page, "{} bytes", bytes.len());
    // Keep the header page; garble the rest.
    for (i, b) in bytes[page..].iter_mut().enumerate() {
        *b = (i * 7 + 13) as u8;
    }
    std::fs::write(&db, bytes).unwrap();
    let web = dir.0.join("web");
    let (code, err) = refused(
        &[
            "--db".as_ref(),
            db.as_os_str(),
            "--web".as_ref(),
            web.as_os_str(),
        ],
        false,
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&db.display().to_string()), "{err}");
    assert!(
        err.contains("integrity check failed") || err.contains("malformed"),
        "{err}"
    );
}

#[test]
fn serve_refuses_a_database_it_cannot_write() {
    let dir = TempDir::new("readonly");
    let db = make_db(&dir.0);
    let db_dir = db.parent().unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // The file read-only, its directory open (SQLite then opens the file read-only, makes
        // its WAL index beside it, and would serve reads). Root writes anyway: as root, the
        // server runs as nobody.
        std::fs::set_permissions(&dir.0, std::fs::Permissions::from_mode(0o755)).unwrap();
        std::fs::set_permissions(db_dir, std::fs::Permissions::from_mode(0o777)).unwrap();
        std::fs::set_permissions(&db, std::fs::Permissions::from_mode(0o444)).unwrap();
    }
    let root = {
        let probe = dir.0.join("whoami");
        std::fs::write(&probe, "").unwrap();
        #[cfg(unix)]
        let uid = std::os::unix::fs::MetadataExt::uid(&std::fs::metadata(&probe).unwrap());
        #[cfg(not(unix))]
        let uid = 1;
        uid == 0
    };
    let web = dir.0.join("web");
    let (code, err) = refused(
        &[
            "--db".as_ref(),
            db.as_os_str(),
            "--web".as_ref(),
            web.as_os_str(),
        ],
        root,
    );
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(db_dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&db.display().to_string()), "{err}");
    assert!(
        err.contains("cannot write to it") && err.contains("readonly"),
        "{err}"
    );
}

#[test]
fn serve_refuses_a_database_or_token_file_inside_the_site() {
    let dir = TempDir::new("db-in-web");
    let web = dir.0.join("web");
    std::fs::create_dir_all(web.join("data")).unwrap();
    let db = web.join("data").join("study.sqlite");
    let (code, err) = refused(
        &[
            "--web".as_ref(),
            web.as_os_str(),
            "--db".as_ref(),
            db.as_os_str(),
        ],
        false,
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--db") && err.contains("inside --web"),
        "{err}"
    );
    assert!(!db.exists(), "refused before creating anything");
    let token = web.join("token");
    std::fs::write(&token, "a-token-of-twenty-chars").unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trustaware"));
    let out = cmd
        .args(["serve", "--addr", "127.0.0.1:0", "--web"])
        .arg(&web)
        .arg("--db")
        .arg(dir.0.join("outside.sqlite"))
        .arg("--admin-token-file")
        .arg(&token)
        .env_remove("TRUSTAWARE_ADMIN_TOKEN")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--admin-token-file"));
}

#[test]
fn csv_cells_a_spreadsheet_would_run_are_neutralized_and_numbers_stay_numbers() {
    let dir = TempDir::new("formulas");
    let server = InProcess::start(&dir.0, |_| {});
    let evil = "=HYPERLINK(\"http://evil.example\",\"x\")";
    let s = create_session(&server, "s", evil);
    let url = records_url(&server, s["session_id"].as_str().unwrap());
    let answers = json!({
        "instrument": "muir_trust", "mission": 0,
        "items": [
            {"id": "@cmd", "value": "+1+1", "subscale": "-2"},
            {"id": "ctl", "value": "a\u{1b}[31m\u{0}b\tc\nd"},
            {"id": "neg", "value": -3.5, "min": -10, "max": 10}
        ]
    });
    let r = post_as(
        &url,
        &s,
        &json!({"records": [env_rec(0, "questionnaire", answers)]}),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let table = |query: &str| {
        let r = admin_get(
            &server,
            &format!("/api/v1/export?format=csv&table=questionnaires{query}"),
        );
        assert_eq!(r.status, 200, "{}", r.body);
        let mut rdr = csv::Reader::from_reader(r.body.as_bytes());
        let header = rdr.headers().unwrap().clone();
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (pid, id, value, sub, min) = (
            col("participant_id"),
            col("item_id"),
            col("value"),
            col("subscale"),
            col("min"),
        );
        rdr.records()
            .map(|r| {
                let r = r.unwrap();
                [&r[pid], &r[id], &r[value], &r[sub], &r[min]].map(str::to_string)
            })
            .collect::<Vec<_>>()
    };
    let safe = table("");
    assert_eq!(safe[0][0], format!("'{evil}"));
    assert_eq!(safe[0][1..4], ["'@cmd", "'+1+1", "'-2"]);
    assert_eq!(safe[1][2], "a\\u001b[31m\\u0000b\\u0009c\nd");
    assert_eq!(safe[2][2], "-3.5", "a numeric answer stays a number");
    assert_eq!(safe[2][4], "-10");
    let raw = table("&raw=true");
    assert_eq!(raw[0][0], evil);
    assert_eq!(raw[0][1..4], ["@cmd", "+1+1", "-2"]);
    assert_eq!(raw[1][2], "a\u{1b}[31m\u{0}b\tc\nd");
    // The JSON export holds the text as sent.
    assert_eq!(
        export_json(&server)["sessions"][0]["participant"]["id"],
        evil
    );
}

#[test]
fn the_export_is_streamed() {
    let dir = TempDir::new("streamed");
    let server = InProcess::start(&dir.0, |_| {});
    create_session(&server, "s", "p");
    let r = admin_get(&server, "/api/v1/export?format=json");
    assert_eq!(r.header("transfer-encoding"), Some("chunked"));
    assert_eq!(r.header("content-length"), None);
    assert_eq!(r.json()["sessions"].as_array().unwrap().len(), 1);
}
