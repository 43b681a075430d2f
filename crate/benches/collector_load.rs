//! Load benchmark of the collector: `cargo bench --bench collector_load`.
//!
//! Starts the real `trustaware serve` (the bench build) on loopback with a fresh database,
//! then `CLIENTS` threads each stream trial records into their own session in batches, for a
//! bounded count and time. Prints records/s and the latency distribution of the requests
//! (each answer is sent after the commit is on disk: WAL, `synchronous = FULL`). Numbers go to
//! `docs/benchmarks.md`; nothing here asserts a time.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    bench::main()
}

#[cfg(not(target_arch = "wasm32"))]
mod bench {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};

    use serde_json::{Value, json};

    const CLIENTS: usize = 8;
    /// Per (batch size) scenario: at most this many records, at most this long.
    const MAX_RECORDS: usize = 40_000;
    const MAX_TIME: Duration = Duration::from_secs(15);

    fn trial(seq: usize) -> Value {
        let site = (seq % 40) as f64;
        json!({"seq": seq, "kind": "trial", "data": {
            "mission": (seq / 40) % 3, "strategy": "adaptive", "site": seq % 40,
            "threat_level": 0.85, "threat": true, "recommendation": 1, "action": 1,
            "followed": true, "health_before": 100.0, "health_after": 100.0,
            "time_before_s": 30.0 * site, "time_after_s": 30.0 * site + 30.0,
            "response_time_ms": 1234.5, "trust_rating": 0.62,
            "agent": {"trust_estimate": 0.6,
                      "theta_hat": {"alpha0": 10.0, "beta0": 5.0, "ws": 20.0, "wf": 30.0},
                      "health_weight_estimate": 0.55,
                      "posterior": vec![1.0 / 21.0; 21],
                      "robot_health_weight": 0.5, "q": [-3.5, -2.25]}}})
    }

    fn percentile(sorted: &[Duration], p: f64) -> Duration {
        let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
        sorted[i]
    }

    pub fn main() {
        let dir = std::env::temp_dir().join(format!("trustaware-load-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_trustaware"))
            .args(["serve", "--addr", "127.0.0.1:0", "--web"])
            .arg(dir.join("web"))
            .arg("--db")
            .arg(dir.join("load.sqlite"))
            .env("TRUSTAWARE_ADMIN_TOKEN", "load-benchmark-token-0123")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting trustaware serve");
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let base = loop {
            let line = lines.next().expect("server exited").unwrap();
            if let Some(i) = line.find("http://") {
                break line[i..]
                    .split_whitespace()
                    .next()
                    .unwrap()
                    .trim_end_matches('/')
                    .to_string();
            }
        };
        println!(
            "collector load: {CLIENTS} clients, loopback, fresh database, WAL + synchronous=FULL"
        );
        for batch in [1usize, 10, 50] {
            run(&base, batch);
        }
        let _ = child.kill();
        let _ = child.wait();
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn run(base: &str, batch: usize) {
        let per_client = MAX_RECORDS / CLIENTS;
        let start = Instant::now();
        let handles: Vec<_> = (0..CLIENTS)
            .map(|c| {
                let base = base.to_string();
                std::thread::spawn(move || {
                    let agent = ureq::AgentBuilder::new()
                        .timeout(Duration::from_secs(30))
                        .build();
                    let s: Value = agent
                        .post(&format!("{base}/api/v1/sessions"))
                        .send_json(json!({"study_id": "load",
                            "participant": {"platform": "bench", "id": format!("b{batch}-c{c}")}}))
                        .unwrap()
                        .into_json()
                        .unwrap();
                    let url = format!(
                        "{base}/api/v1/sessions/{}/records",
                        s["session_id"].as_str().unwrap()
                    );
                    let auth = format!("Bearer {}", s["session_token"].as_str().unwrap());
                    let mut latencies = Vec::new();
                    let mut sent = 0;
                    while sent < per_client && start.elapsed() < MAX_TIME {
                        let n = batch.min(per_client - sent);
                        let body =
                            json!({"records": (sent..sent + n).map(trial).collect::<Vec<_>>()})
                                .to_string();
                        let t = Instant::now();
                        let r: Value = agent
                            .post(&url)
                            .set("Content-Type", "application/json")
                            .set("Authorization", &auth)
                            .send_string(&body)
                            .unwrap()
                            .into_json()
                            .unwrap();
                        latencies.push(t.elapsed());
                        assert_eq!(r["acked_through"].as_u64(), Some((sent + n - 1) as u64));
                        sent += n;
                    }
                    (sent, latencies)
                })
            })
            .collect();
        let mut total = 0;
        let mut lat = Vec::new();
        for h in handles {
            let (n, l) = h.join().unwrap();
            total += n;
            lat.extend(l);
        }
        let elapsed = start.elapsed();
        lat.sort();
        println!(
            "batch {batch:>3}: {total} records in {:.2} s = {:.0} records/s ({:.0} requests/s); \
             request latency p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
            elapsed.as_secs_f64(),
            total as f64 / elapsed.as_secs_f64(),
            lat.len() as f64 / elapsed.as_secs_f64(),
            percentile(&lat, 0.5).as_secs_f64() * 1e3,
            percentile(&lat, 0.99).as_secs_f64() * 1e3,
            lat.last().unwrap().as_secs_f64() * 1e3,
        );
    }
}
