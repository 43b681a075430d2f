//! SIGKILL while a client streams records: every acknowledged record survives exactly once,
//! and nothing that was not acknowledged is stored half-written.

use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::support::*;

/// The record the client sends at `seq` (deterministic, so a retry sends the same content).
fn record(seq: i64) -> Value {
    if seq % 5 == 4 {
        env_rec(seq, "event", json!({"name": "tick", "n": seq}))
    } else {
        env_rec(
            seq,
            "trial",
            trial(
                (seq / 40) as u32 % 3,
                "adaptive",
                (seq % 40) as u32,
                seq % 2 == 0,
                0.5,
            ),
        )
    }
}

#[test]
fn sigkill_loses_no_acknowledged_record() {
    let dir = TempDir::new("fault");
    let first = Server::start(&dir.0, &unrated());
    let addr = first.addr();
    let s = create_session(&first, "fault", "p");
    let sid = s["session_id"].as_str().unwrap().to_string();
    let url = records_url(&first, &sid);
    let auth = bearer(&s);

    let total: i64 = 3000;
    let client = std::thread::spawn(move || {
        // Streams batches of 8 from the first unacknowledged seq; retries until acknowledged.
        let mut acked: i64 = -1;
        let mut max_acked_seen = -1;
        let mut failures = 0u32;
        let deadline = Instant::now() + Duration::from_secs(40);
        while acked < total - 1 {
            assert!(Instant::now() < deadline, "client gave up at acked {acked}");
            let batch: Vec<Value> = (acked + 1..(acked + 9).min(total)).map(record).collect();
            let body = json!({ "records": batch }).to_string();
            match try_request(
                "POST",
                &url,
                &[
                    ("Content-Type", "application/json"),
                    ("Authorization", &auth),
                ],
                Some(body.as_bytes()),
            ) {
                Ok(r) if r.status == 200 => {
                    let a = r.json()["acked_through"].as_i64().unwrap();
                    assert!(
                        a >= max_acked_seen,
                        "the ack went back from {max_acked_seen} to {a}"
                    );
                    max_acked_seen = a;
                    acked = a;
                    // Pace the stream a little so the kills land mid-stream.
                    std::thread::sleep(Duration::from_millis(1));
                }
                Ok(r) => panic!("unexpected {}: {}", r.status, r.body),
                Err(_) => {
                    failures += 1;
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
        }
        (acked, failures)
    });

    let mut server = Some(first);
    let kills = 5;
    for k in 0..kills {
        // Uneven gaps, so kills land at different points of a request.
        std::thread::sleep(Duration::from_millis(120 + 37 * k));
        server.take().unwrap().kill();
        std::thread::sleep(Duration::from_millis(50));
        server = Some(Server::start(
            &dir.0,
            &Opts {
                addr: Some(addr.clone()),
                ..unrated()
            },
        ));
    }
    let started = Instant::now();
    let (acked, failures) = client.join().unwrap();
    eprintln!(
        "fault test: client finished {:?} after the last restart, {failures} failed requests",
        started.elapsed()
    );
    assert_eq!(acked, total - 1);
    assert!(
        failures > 0,
        "the kills never interrupted the client; the test proved nothing"
    );
    let server = server.unwrap();
    let ex = export_json(&server);
    let recs = ex["sessions"][0]["records"].as_array().unwrap();
    assert_eq!(
        recs.len() as i64,
        total,
        "every acknowledged record, each once"
    );
    for (i, r) in recs.iter().enumerate() {
        let want = record(i as i64);
        assert_eq!(r["seq"], want["seq"]);
        assert_eq!(r["kind"], want["kind"]);
        assert_eq!(
            r["data"], want["data"],
            "seq {i} is stored whole and as sent"
        );
    }
    assert_eq!(ex["sessions"][0]["acked_through"], total - 1);
}

/// A server without the per-address record rate: these tests send far more records from one
/// loopback address than a participant would, to test durability, not the limits.
fn unrated() -> Opts {
    Opts::new().arg("--record-rate").arg("0")
}

/// A clean stop (SIGTERM) leaves everything in the database file: the WAL is checkpointed into
/// it and gone (or empty), and the next start finds what was acknowledged.
#[test]
fn a_clean_stop_checkpoints_the_wal() {
    let dir = TempDir::new("clean-stop");
    let server = Server::start(&dir.0, &unrated());
    let s = create_session(&server, "fault", "clean");
    let sid = s["session_id"].as_str().unwrap().to_string();
    let body = json!({ "records": (0..20).map(record).collect::<Vec<_>>() }).to_string();
    let r = request(
        "POST",
        &records_url(&server, &sid),
        &[
            ("Content-Type", "application/json"),
            ("Authorization", &bearer(&s)),
        ],
        Some(body.as_bytes()),
    );
    assert_eq!(r.status, 200, "{}", r.body);
    let wal = dir.0.join("db").join("t.sqlite-wal");
    assert!(
        std::fs::metadata(&wal).is_ok_and(|m| m.len() > 0),
        "a running collector writes through the WAL"
    );
    let status = server.terminate();
    assert!(status.success(), "{status}");
    assert!(
        std::fs::metadata(&wal).map_or(true, |m| m.len() == 0),
        "the WAL is checkpointed at a clean stop"
    );
    // The file alone holds the session and its records.
    let conn = rusqlite::Connection::open(dir.0.join("db").join("t.sqlite")).unwrap();
    let n: i64 = conn
        .query_row(
            "SELECT COUNT(*) FROM records WHERE session_id = ?1",
            [&sid],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(n, 20);
}
