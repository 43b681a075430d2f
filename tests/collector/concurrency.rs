//! Concurrent retries of one batch, and concurrent session creation.

use std::sync::{Arc, Barrier};

use serde_json::json;

use crate::support::*;

#[test]
fn concurrent_retries_of_one_batch_store_it_once() {
    let dir = TempDir::new("idem");
    let server = Server::start(&dir.0, &unrated());
    let s = create_session(&server, "idem", "p");
    let sid = s["session_id"].as_str().unwrap().to_string();
    let batch = json!({"records": (0..50)
        .map(|i| env_rec(i, "trial", trial(0, "adaptive", i as u32, i % 3 != 0, 0.5)))
        .collect::<Vec<_>>()});
    let url = records_url(&server, &sid);
    let threads = 8;
    let barrier = Arc::new(Barrier::new(threads));
    let handles: Vec<_> = (0..threads)
        .map(|_| {
            let (url, batch, barrier, s) = (url.clone(), batch.clone(), barrier.clone(), s.clone());
            std::thread::spawn(move || {
                barrier.wait();
                (0..3)
                    .map(|_| post_as(&url, &s, &batch))
                    .collect::<Vec<_>>()
            })
        })
        .collect();
    for h in handles {
        for r in h.join().unwrap() {
            assert_eq!(r.status, 200, "{}", r.body);
            assert_eq!(r.json()["acked_through"], 49);
        }
    }
    let ex = export_json(&server);
    assert_eq!(stored_seqs(&ex, &sid), (0..50).collect::<Vec<i64>>());
    // And a conflicting retry racing the same ones is refused, leaving the first content.
    let mut changed = batch.clone();
    changed["records"][7]["data"]["trust_rating"] = json!(0.01);
    assert_eq!(post_as(&url, &s, &changed).status, 409);
    let ex = export_json(&server);
    assert_eq!(ex["sessions"][0]["records"][7]["data"]["trust_rating"], 0.5);
}

#[test]
fn sixty_concurrent_sessions_fill_each_order_row_with_twenty() {
    let dir = TempDir::new("balance");
    let server = Server::start(&dir.0, &unrated());
    let n = 60;
    let barrier = Arc::new(Barrier::new(n));
    let url = server.url("/api/v1/sessions");
    let handles: Vec<_> = (0..n)
        .map(|i| {
            let (url, barrier) = (url.clone(), barrier.clone());
            std::thread::spawn(move || {
                barrier.wait();
                post_json(&url, &json!({"study_id": "bal", "participant": {"platform": "sona", "id": format!("p{i}")}}))
            })
        })
        .collect();
    let mut counts = [0; 3];
    let mut ids = std::collections::BTreeSet::new();
    for h in handles {
        let r = h.join().unwrap();
        assert_eq!(r.status, 201, "{}", r.body);
        let j = r.json();
        counts[j["order_row"].as_u64().unwrap() as usize] += 1;
        let order = j["condition_order"].as_array().unwrap();
        let mut names: Vec<_> = order.iter().map(|v| v.as_str().unwrap()).collect();
        names.sort();
        assert_eq!(names, ["adaptive", "non-adaptive", "non-learner"]);
        assert!(ids.insert(j["session_id"].as_str().unwrap().to_string()));
    }
    assert_eq!(counts, [20, 20, 20]);
    let st = admin_get(&server, "/api/v1/status").json();
    for row in st["studies"][0]["condition_orders"].as_array().unwrap() {
        assert_eq!(row["active"], 20, "{st}");
    }
}

/// A server without the per-address record rate: these tests send far more records from one
/// loopback address than a participant would, to test durability, not the limits.
fn unrated() -> Opts {
    Opts::new().arg("--record-rate").arg("0")
}
