//! Load benchmark of the collector: `cargo bench --bench collector_load
//! [-- throughput|flood|export|console]` (no argument: all four).
//!
//! - `throughput`: the real `trustaware serve` (the bench build) on loopback with a fresh
//!   database and the rate limits off; `CLIENTS` threads each stream trial records into their
//!   own session in batches, for a bounded count and time. Prints records/s and the latency
//!   distribution of the requests (each answer is sent after the commit is on disk: WAL,
//!   `synchronous = FULL`).
//! - `flood`: the default limits; `PARTICIPANTS` paced participants, each from its own loopback
//!   address (127.0.0.10, .11, ...), first alone, then beside `FLOODERS` clients (127.0.0.2-5)
//!   that create sessions and post 50-record batches as fast as they can, ignoring 429s.
//!   Prints the participants' p50/p99 in both phases and their ratio (speed varies by machine;
//!   the ratio within one invocation is the number to compare), and how much of the flood was
//!   refused.
//! - `export`: a database of about `EXPORT_MB` MB written directly (2000 sessions), then the
//!   server's peak resident memory (`VmHWM`) before and after streaming the JSON and the trials
//!   CSV export.
//!
//! - `console`: a database of 2,000 sessions and 300,000 records written directly (16 events,
//!   every tenth session's first a problem, 131 trials, 3 mission summaries), then each of the
//!   console's requests
//!   (`/api/v1/admin/*`) timed 20 times: p50 and max.
//!
//! - `replay`: `/complete`'s replay of one 3 x 40-site session of the shipped study
//!   (`web/studies/default.json`), played by the engine: first `collector::replay::verify` in
//!   this process, 20 times (CPU per session, one thread); then over HTTP, the served build's
//!   `POST /complete` for 10 such sessions (their records sent one per request, with the
//!   search animation set to 0 so a fast client passes the real-time rule): p50 and max. An
//!   older build (`TRUSTAWARE_BIN`) answers /complete without replaying: the difference is the
//!   replay's cost on the request.
//!
//! `TRUSTAWARE_BIN=path` serves with another build (an older commit's) to compare in one run.
//! Numbers go to `docs/benchmarks.md`; nothing here asserts a time.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    bench::main()
}

#[cfg(not(target_arch = "wasm32"))]
mod bench {
    use std::io::{BufRead, BufReader, Read, Write};
    use std::net::{SocketAddr, TcpStream};
    use std::path::Path;
    use std::process::{Child, Command, Stdio};
    use std::time::{Duration, Instant};

    use serde_json::{Value, json};
    use trustaware::collector::replay::{SessionFacts, StoredRecord, Timing, verify};
    use trustaware::mission::MissionPhase;
    use trustaware::reward::Action;
    use trustaware::strategy::Strategy;
    use trustaware::study::{MissionSlot, StudyMissions};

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

    const TOKEN: &str = "load-benchmark-token-0123";

    /// `trustaware serve` on a free loopback port with `args`; the child and its base URL.
    fn start(dir: &Path, args: &[&str]) -> (Child, String) {
        // TRUSTAWARE_BIN: another build (an older commit's) measured in the same run.
        let bin = std::env::var_os("TRUSTAWARE_BIN")
            .unwrap_or_else(|| env!("CARGO_BIN_EXE_trustaware").into());
        let mut child = Command::new(bin)
            .args(["serve", "--addr", "127.0.0.1:0", "--web"])
            .arg(dir.join("web"))
            .arg("--db")
            .arg(dir.join("load.sqlite"))
            .args(args)
            .env("TRUSTAWARE_ADMIN_TOKEN", TOKEN)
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
        // Keep draining stdout so the server never blocks on a full pipe.
        std::thread::spawn(move || for _ in lines {});
        (child, base)
    }

    fn fresh_dir(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("trustaware-load-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    pub fn main() {
        let args: Vec<String> = std::env::args()
            .skip(1)
            .filter(|a| !a.starts_with('-'))
            .collect();
        let wants = |name: &str| args.is_empty() || args.iter().any(|a| a == name);
        if wants("throughput") {
            let dir = fresh_dir("throughput");
            let (mut child, base) = start(&dir, &["--session-rate", "0", "--upload-rate", "0"]);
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
        if wants("flood") {
            flood();
        }
        if wants("export") {
            export();
        }
        if wants("console") {
            console();
        }
        if wants("replay") {
            replay();
        }
    }

    /// The shipped default study's page config, with the search animation at `playback`.
    fn default_page(playback: f64) -> Value {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/studies/default.json");
        let mut page: Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        page["mission"]["search_playback"] = json!(playback);
        page
    }

    /// A session of the page config `page` played by the engine on `seeds` in `order`: every
    /// record's kind and data, as the page's flow makes them (no deciding time: the bench client may send as fast as it can).
    fn played(page: &Value, seeds: [u64; 3], order: [Strategy; 3]) -> Vec<(&'static str, Value)> {
        let missions: StudyMissions = serde_json::from_value(json!({
            "mission": page["mission"], "practice": page["practice"], "agent": page["agent"]}))
        .unwrap();
        let mut out = vec![];
        for m in 0..3u32 {
            let mut engine = missions
                .mission(
                    MissionSlot::Position(m),
                    order[m as usize],
                    seeds[m as usize],
                )
                .unwrap();
            let mut start =
                serde_json::to_value(engine.begin(Some(0.6), Some(0.5)).unwrap()).unwrap();
            start["name"] = json!("mission_start");
            out.push(("event", start));
            for site in 0.. {
                let v = engine.decide().unwrap();
                if v.phase == MissionPhase::Ended {
                    break;
                }
                let rec = v.recommendation.unwrap();
                let action = if site % 4 == 3 {
                    Action::from_index(1 - rec.index() as u8).unwrap()
                } else {
                    rec
                };
                engine.choose(action, 0.0, Some(0.0)).unwrap();
                let t = engine.rate(0.4 + 0.01 * f64::from(site % 50)).unwrap();
                out.push(("trial", serde_json::to_value(t).unwrap()));
                if engine.phase() == MissionPhase::Ended {
                    break;
                }
            }
            out.push((
                "mission_summary",
                serde_json::to_value(engine.summary().unwrap()).unwrap(),
            ));
        }
        out
    }

    fn replay() {
        let page = default_page(0.0);
        let missions: StudyMissions = serde_json::from_value(json!({
            "mission": page["mission"], "practice": page["practice"], "agent": page["agent"]}))
        .unwrap();
        let order = trustaware::study::LATIN_SQUARE[0];
        let seeds = [11, 22, 33];
        let records: Vec<StoredRecord> = played(&page, seeds, order)
            .into_iter()
            .enumerate()
            .map(|(i, (kind, data))| StoredRecord {
                seq: i as i64,
                kind: kind.to_string(),
                data: data.to_string(),
                received_ms: 1_000_000 + 1_000 * i as i64,
            })
            .collect();
        let facts = SessionFacts {
            seeds: Some(seeds),
            order,
            pilot: false,
            created_ms: 0,
        };
        let trials = records.iter().filter(|r| r.kind == "trial").count();
        let mut times = vec![];
        for _ in 0..20 {
            let t = Instant::now();
            verify(&missions, &facts, &records, Some(Timing::default()))
                .expect("an honest session replays");
            times.push(t.elapsed());
        }
        times.sort();
        println!(
            "replay: verify() of one session ({trials} trials, 3 missions of the shipped study), 20 runs: \
             p50 {:.1} ms, min {:.1} ms, max {:.1} ms",
            ms(percentile(&times, 0.5)),
            ms(times[0]),
            ms(times[times.len() - 1])
        );

        // Over HTTP: the served build's /complete.
        let dir = fresh_dir("replay");
        std::fs::create_dir_all(dir.join("web")).unwrap();
        std::fs::write(dir.join("page.json"), page.to_string()).unwrap();
        std::fs::write(
            dir.join("study.json"),
            r#"{"study_id": "load", "completion_code": "BENCH", "page_config": "page.json",
                "completion_rule": {"mission_summaries": 3}}"#,
        )
        .unwrap();
        let study = dir.join("study.json");
        let (mut child, base) = start(
            &dir,
            &[
                "--session-rate",
                "0",
                "--upload-rate",
                "0",
                "--record-rate",
                "0",
                "--study",
                study.to_str().unwrap(),
            ],
        );
        let mut client = Client::new("127.0.0.1", &base);
        let mut completes = vec![];
        let mut codes = 0;
        for n in 0..10 {
            let body = json!({"study_id": "load", "participant": {"platform": "bench", "id": format!("r{n}")}});
            let (status, text) = client.post("/api/v1/sessions", &body.to_string());
            assert_eq!(status, 201, "{text}");
            let s: Value = serde_json::from_str(&text).unwrap();
            let (sid, token) = (
                s["session_id"].as_str().unwrap(),
                s["session_token"].as_str().unwrap(),
            );
            // An older build deals no seeds and replays nothing: any seeds do.
            let seeds: [u64; 3] =
                serde_json::from_value(s["mission_seeds"].clone()).unwrap_or([1, 2, 3]);
            let order: Vec<Strategy> = s["condition_order"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| Strategy::from_name(x.as_str().unwrap()).unwrap())
                .collect();
            let order = [order[0], order[1], order[2]];
            for (seq, (kind, data)) in played(&page, seeds, order).into_iter().enumerate() {
                let body = json!({"session_token": token, "records": [{"seq": seq, "kind": kind, "data": data}]});
                let (status, text) = client.post(
                    &format!("/api/v1/sessions/{sid}/records"),
                    &body.to_string(),
                );
                assert_eq!(status, 200, "{text}");
            }
            let body = json!({"session_token": token}).to_string();
            let t = Instant::now();
            let (status, text) = client.post(&format!("/api/v1/sessions/{sid}/complete"), &body);
            completes.push(t.elapsed());
            if status == 200 && text.contains("BENCH") {
                codes += 1;
            } else {
                println!("replay: /complete answered {status}: {text}");
            }
        }
        completes.sort();
        println!(
            "replay: POST /complete of a 3 x 40-site session over HTTP, 10 sessions: p50 {:.1} ms, \
             max {:.1} ms ({codes} of 10 got the code)",
            ms(percentile(&completes, 0.5)),
            ms(completes[completes.len() - 1])
        );
        let _ = child.kill();
        let _ = child.wait();
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn ms(d: Duration) -> f64 {
        d.as_secs_f64() * 1000.0
    }

    /// A keep-alive HTTP/1.1 client from a chosen loopback address.
    struct Client {
        from: String,
        to: SocketAddr,
        conn: Option<BufReader<TcpStream>>,
    }

    impl Client {
        fn new(from: &str, base: &str) -> Client {
            Client {
                from: from.to_string(),
                to: base.trim_start_matches("http://").parse().unwrap(),
                conn: None,
            }
        }

        fn connect(&self) -> std::io::Result<BufReader<TcpStream>> {
            let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None)?;
            let local: SocketAddr = format!("{}:0", self.from).parse().unwrap();
            socket.bind(&local.into())?;
            socket.connect_timeout(&self.to.into(), Duration::from_secs(10))?;
            let stream: TcpStream = socket.into();
            stream.set_read_timeout(Some(Duration::from_secs(30)))?;
            stream.set_nodelay(true)?;
            Ok(BufReader::new(stream))
        }

        /// POSTs `body`; the status and the body. One reconnect if the connection was closed.
        fn post(&mut self, path: &str, body: &str) -> (u16, String) {
            for _ in 0..2 {
                if self.conn.is_none() {
                    self.conn = self.connect().ok();
                }
                let Some(conn) = self.conn.as_mut() else {
                    continue;
                };
                match exchange(conn, path, body) {
                    Ok(r) => return r,
                    Err(_) => self.conn = None,
                }
            }
            (0, String::new())
        }
    }

    fn exchange(
        conn: &mut BufReader<TcpStream>,
        path: &str,
        body: &str,
    ) -> std::io::Result<(u16, String)> {
        write!(
            conn.get_mut(),
            "POST {path} HTTP/1.1\r\nHost: bench\r\nContent-Type: application/json\r\n\
             Content-Length: {}\r\n\r\n{body}",
            body.len()
        )?;
        let mut line = String::new();
        conn.read_line(&mut line)?;
        let status: u16 = line
            .get(9..12)
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| {
                std::io::Error::new(std::io::ErrorKind::InvalidData, "no status line")
            })?;
        let mut length = 0usize;
        loop {
            line.clear();
            conn.read_line(&mut line)?;
            if line == "\r\n" || line.is_empty() {
                break;
            }
            if let Some((k, v)) = line.split_once(':')
                && k.eq_ignore_ascii_case("content-length")
            {
                length = v.trim().parse().unwrap_or(0);
            }
        }
        let mut buf = vec![0u8; length];
        conn.read_exact(&mut buf)?;
        Ok((status, String::from_utf8_lossy(&buf).into_owned()))
    }

    const PARTICIPANTS: usize = 20;
    const FLOODERS: usize = 4;
    /// Per phase; a participant sends one record, then waits `PACE` (a real one waits seconds).
    const PHASE: Duration = Duration::from_secs(8);
    const PACE: Duration = Duration::from_millis(100);

    /// A new session of `id`: its id and its write token.
    fn session(client: &mut Client, id: &str) -> Option<(String, String)> {
        let body = json!({"study_id": "load", "participant": {"platform": "bench", "id": id}});
        let (status, text) = client.post("/api/v1/sessions", &body.to_string());
        let v: Value = serde_json::from_str(&text).ok().filter(|_| status == 201)?;
        Some((
            v["session_id"].as_str()?.to_string(),
            v["session_token"].as_str()?.to_string(),
        ))
    }

    /// One phase: the participants' latencies, and the flood's requests (sessions created,
    /// refused, other, batches accepted).
    fn phase(base: &str, tag: &str, flooders: usize) -> (Vec<Duration>, [usize; 4]) {
        let start = Instant::now();
        let floods: Vec<_> = (0..flooders)
            .map(|f| {
                let base = base.to_string();
                let tag = tag.to_string();
                std::thread::spawn(move || {
                    let mut c = Client::new(&format!("127.0.0.{}", 2 + f), &base);
                    // Accepted session creations, refused, other, accepted batches.
                    let mut counts = [0usize; 4];
                    let mut sid = None;
                    let mut n = 0usize;
                    while start.elapsed() < PHASE && n < 1_000_000 {
                        n += 1;
                        let status = match &sid {
                            Some((id, token)) if !n.is_multiple_of(2) => {
                                // New records each time (seqs 50n..50n+49), as a flood would.
                                let recs: Vec<Value> = (50 * n..50 * n + 50).map(trial).collect();
                                let path = format!("/api/v1/sessions/{id}/records");
                                let body = json!({"session_token": token, "records": recs});
                                c.post(&path, &body.to_string()).0
                            }
                            _ => {
                                let got = session(&mut c, &format!("flood-{tag}-{f}-{n}"));
                                let status = if got.is_some() { 201 } else { 429 };
                                sid = got.or(sid.take());
                                status
                            }
                        };
                        counts[match status {
                            200 => 3,
                            201 => 0,
                            429 | 413 => 1,
                            _ => 2,
                        }] += 1;
                    }
                    counts
                })
            })
            .collect();
        let people: Vec<_> = (0..PARTICIPANTS)
            .map(|p| {
                let base = base.to_string();
                let tag = tag.to_string();
                std::thread::spawn(move || {
                    let mut c = Client::new(&format!("127.0.0.{}", 10 + p), &base);
                    let (sid, token) =
                        session(&mut c, &format!("p-{tag}-{p}")).expect("a participant's session");
                    let path = format!("/api/v1/sessions/{sid}/records");
                    let mut lat = Vec::new();
                    let mut seq = 0;
                    while start.elapsed() < PHASE && seq < 10_000 {
                        let body =
                            json!({"session_token": token, "records": [trial(seq)]}).to_string();
                        let t = Instant::now();
                        let (status, _) = c.post(&path, &body);
                        lat.push(t.elapsed());
                        assert_eq!(status, 200, "a participant was refused");
                        seq += 1;
                        std::thread::sleep(PACE);
                    }
                    lat
                })
            })
            .collect();
        let mut lat: Vec<Duration> = people.into_iter().flat_map(|h| h.join().unwrap()).collect();
        lat.sort();
        let mut flood = [0usize; 4];
        for h in floods {
            for (a, b) in flood.iter_mut().zip(h.join().unwrap()) {
                *a += b;
            }
        }
        (lat, flood)
    }

    fn flood() {
        println!(
            "collector under flood: {PARTICIPANTS} participants (1 record, then {} ms) for {} s \
             alone, then {} s beside {FLOODERS} flooding addresses",
            PACE.as_millis(),
            PHASE.as_secs(),
            PHASE.as_secs()
        );
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        // The same binary without the record rate stands for the previous defaults (requests
        // counted, not records), so the two are compared on the same machine in one run.
        let mut p99s = Vec::new();
        for (name, args) in [
            (
                "--record-rate 0 (the previous limits)",
                &["--record-rate", "0"][..],
            ),
            ("default limits", &[][..]),
        ] {
            let dir = fresh_dir("flood");
            let (mut child, base) = start(&dir, args);
            let (quiet, _) = phase(&base, "quiet", 0);
            let (flooded, f) = phase(&base, "flood", FLOODERS);
            println!("{name}:");
            for (phase, lat) in [("alone", &quiet), ("with flood", &flooded)] {
                println!(
                    "  participants {phase:>10}: {} requests, p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
                    lat.len(),
                    ms(percentile(lat, 0.5)),
                    ms(percentile(lat, 0.99)),
                    ms(*lat.last().unwrap()),
                );
            }
            p99s.push(ms(percentile(&flooded, 0.99)));
            println!(
                "  p99 with flood / alone: {:.2}; flood: {} requests accepted ({} of them 50-record \
                 batches), {} refused (429/413), {} other",
                ms(percentile(&flooded, 0.99)) / ms(percentile(&quiet, 0.99)),
                f[0] + f[3],
                f[3],
                f[1],
                f[2]
            );
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_dir_all(&dir);
        }
        println!(
            "participants' p99 beside the flood, default limits / previous limits: {:.2}",
            p99s[1] / p99s[0]
        );
    }

    const EXPORT_MB: usize = 200;

    /// Peak and current resident memory of `pid`, in MB.
    fn memory(pid: u32) -> (f64, f64) {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        let kb = |key: &str| {
            status
                .lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
                / 1024.0
        };
        (kb("VmHWM:"), kb("VmRSS:"))
    }

    fn export() {
        let dir = fresh_dir("export");
        // The schema from a first start, then rows written directly (no limits in the way).
        let (mut child, _) = start(&dir, &[]);
        let _ = child.kill();
        let _ = child.wait();
        let db = dir.join("load.sqlite");
        {
            let mut conn = rusqlite::Connection::open(&db).unwrap();
            let tx = conn.transaction().unwrap();
            let sessions = 2000;
            let per = EXPORT_MB * 1024 * 1024 / sessions / trial(0)["data"].to_string().len();
            for s in 0..sessions {
                let id = format!("{s:032x}");
                tx.execute(
                    "INSERT INTO sessions (id, study_id, platform, participant_id, participant,
                         order_row, created_ms, last_seen_ms) VALUES (?1, 'load', 'bench', ?1,
                         '{}', ?2, ?3, ?3)",
                    rusqlite::params![id, (s % 3) as i64, s as i64],
                )
                .unwrap();
                for seq in 0..per {
                    tx.execute(
                        "INSERT INTO records (session_id, seq, kind, data, received_ms)
                         VALUES (?1, ?2, 'trial', ?3, 0)",
                        rusqlite::params![id, seq as i64, trial(seq)["data"].to_string()],
                    )
                    .unwrap();
                }
            }
            tx.commit().unwrap();
            conn.execute_batch("PRAGMA wal_checkpoint(TRUNCATE)")
                .unwrap();
        }
        let size = std::fs::metadata(&db).unwrap().len() as f64 / 1e6;
        let (mut child, base) = start(&dir, &[]);
        let pid = child.id();
        let agent = ureq::AgentBuilder::new()
            .timeout(Duration::from_secs(600))
            .build();
        let _ = agent.get(&format!("{base}/healthz")).call();
        let (peak0, rss0) = memory(pid);
        println!(
            "export of a {size:.0} MB database: server at start VmHWM {peak0:.1} MB (VmRSS {rss0:.1} MB)"
        );
        for query in ["format=json", "format=csv&table=trials"] {
            let t = Instant::now();
            let res = agent
                .get(&format!("{base}/api/v1/export?{query}"))
                .set("Authorization", &format!("Bearer {TOKEN}"))
                .call()
                .unwrap();
            let mut body = res.into_reader();
            let mut buf = vec![0u8; 1 << 16];
            let mut bytes = 0usize;
            loop {
                let n = body.read(&mut buf).unwrap();
                if n == 0 {
                    break;
                }
                bytes += n;
            }
            let (peak, rss) = memory(pid);
            println!(
                "  {query:<24} {:.0} MB in {:.1} s; server VmHWM {peak:.1} MB (VmRSS {rss:.1} MB)",
                bytes as f64 / 1e6,
                t.elapsed().as_secs_f64()
            );
        }
        let _ = child.kill();
        let _ = child.wait();
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Sessions and records per session of the `console` scenario.
    const CONSOLE_SESSIONS: usize = 2000;
    const CONSOLE_RECORDS: usize = 150;
    /// Of those, the events (the first ones; every tenth session's first is a problem).
    const CONSOLE_EVENTS: usize = 16;

    fn console() {
        let dir = fresh_dir("console");
        let (mut child, _) = start(&dir, &[]);
        let _ = child.kill();
        let _ = child.wait();
        {
            let mut conn = rusqlite::Connection::open(dir.join("load.sqlite")).unwrap();
            let tx = conn.transaction().unwrap();
            {
                let mut session = tx
                    .prepare(
                        "INSERT INTO sessions (id, study_id, platform, participant_id, participant,
                             order_row, created_ms, last_seen_ms, completed_ms, rule_met,
                             participant_key, config_hash)
                         VALUES (?1, 'load', 'prolific', ?2, '{}', ?3, ?4, ?4, ?5, ?6, ?2,
                                 'sha256:x')",
                    )
                    .unwrap();
                let mut record = tx
                    .prepare(
                        "INSERT INTO records (session_id, seq, kind, data, received_ms)
                         VALUES (?1, ?2, ?3, ?4, 0)",
                    )
                    .unwrap();
                let summary = |m: usize| {
                    json!({"mission": m, "strategy": "adaptive", "reported_health_weight": 0.5,
                           "agreements": 30, "sites": 49, "health_left_pct": 80.0,
                           "time_spent_pct": 50.0, "performance": 65.0, "elapsed_s": 700.0 + m as f64})
                    .to_string()
                };
                for s in 0..CONSOLE_SESSIONS {
                    let id = format!("{s:032x}");
                    let done = s % 2 == 0;
                    session
                        .execute(rusqlite::params![
                            id,
                            format!("P{s}"),
                            (s % 3) as i64,
                            s as i64,
                            done.then_some(s as i64 + 1),
                            done.then_some(1)
                        ])
                        .unwrap();
                    for seq in 0..CONSOLE_RECORDS {
                        let (kind, data) = match seq {
                            0 if s % 10 == 0 => (
                                "event",
                                json!({"name": "storage_unavailable", "reason": "x"}).to_string(),
                            ),
                            // A session's ordinary events, as many as the study page writes
                            // (the practice's trials, the missions' starts, the interface).
                            n if n < CONSOLE_EVENTS => (
                                "event",
                                json!({"name": "practice_trial", "site": n, "mission": null})
                                    .to_string(),
                            ),
                            n if n >= CONSOLE_RECORDS - 3 => {
                                ("mission_summary", summary(n + 3 - CONSOLE_RECORDS))
                            }
                            n => ("trial", trial(n)["data"].to_string()),
                        };
                        record
                            .execute(rusqlite::params![id, seq as i64, kind, data])
                            .unwrap();
                    }
                }
            }
            tx.commit().unwrap();
            conn.execute_batch("PRAGMA wal_checkpoint(TRUNCATE)")
                .unwrap();
        }
        let (mut child, base) = start(&dir, &[]);
        let agent = ureq::AgentBuilder::new()
            .timeout(Duration::from_secs(120))
            .build();
        println!(
            "console requests: {CONSOLE_SESSIONS} sessions, {} records, 20 requests each",
            CONSOLE_SESSIONS * CONSOLE_RECORDS
        );
        let one = format!("/api/v1/admin/sessions/{:032x}/records", 7);
        for path in [
            "/api/v1/admin/overview",
            "/api/v1/admin/overview?study=load",
            "/api/v1/admin/sessions?study=load",
            "/api/v1/admin/events?study=load",
            "/api/v1/admin/approvals?study=load",
            one.as_str(),
        ] {
            let mut times = Vec::new();
            let mut bytes = 0;
            for _ in 0..20 {
                let t = Instant::now();
                let res = agent
                    .get(&format!("{base}{path}"))
                    .set("Authorization", &format!("Bearer {TOKEN}"))
                    .call()
                    .unwrap();
                bytes = res.into_string().unwrap().len();
                times.push(t.elapsed());
            }
            times.sort();
            let ms = |d: Duration| d.as_secs_f64() * 1000.0;
            println!(
                "  {path:<48} {bytes:>8} B  p50 {:6.1} ms  max {:6.1} ms",
                ms(percentile(&times, 0.5)),
                ms(times[times.len() - 1])
            );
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
