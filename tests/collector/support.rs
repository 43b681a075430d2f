//! Starting the server (the real binary, or the library's app in-process on a manual clock),
//! talking to it, and valid records to send.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use serde_json::{Value, json};
use trustaware::collector::{self, AdminToken, Config, ManualClock};

pub const TOKEN: &str = "test-admin-token-0123456789";

static DIRS: AtomicUsize = AtomicUsize::new(0);

/// A fresh directory under the system temp dir, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> TempDir {
        let n = DIRS.fetch_add(1, Ordering::SeqCst);
        let p = std::env::temp_dir().join(format!(
            "trustaware-collector-{}-{name}-{n}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A running `trustaware serve`; killed (SIGKILL) on drop.
pub struct Server {
    child: Child,
    pub base: String,
    /// Everything it printed on stdout up to and including the URL line.
    pub banner: Vec<String>,
}

/// Options for [`Server::start`].
#[derive(Clone, Default)]
pub struct Opts {
    /// `None`: `127.0.0.1:0`.
    pub addr: Option<String>,
    pub args: Vec<String>,
    /// Set `TRUSTAWARE_ADMIN_TOKEN` to [`TOKEN`] (default true via [`Opts::new`]).
    pub env_token: bool,
}

impl Opts {
    pub fn new() -> Opts {
        Opts {
            env_token: true,
            ..Opts::default()
        }
    }
    pub fn arg(mut self, a: &str) -> Opts {
        self.args.push(a.to_string());
        self
    }
}

impl Server {
    pub fn start(dir: &Path, opts: &Opts) -> Server {
        let web = dir.join("web");
        std::fs::create_dir_all(&web).unwrap();
        std::fs::write(web.join("index.html"), "<!doctype html><title>t</title>").unwrap();
        std::fs::write(web.join("module.wasm"), b"\0asm\x01\0\0\0").unwrap();
        std::fs::write(web.join("main.js"), "export {};").unwrap();
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_trustaware"));
        cmd.arg("serve")
            .arg("--addr")
            .arg(opts.addr.as_deref().unwrap_or("127.0.0.1:0"))
            .arg("--db")
            .arg(dir.join("db").join("t.sqlite"))
            .arg("--web")
            .arg(&web)
            .args(&opts.args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        cmd.env_remove("TRUSTAWARE_ADMIN_TOKEN");
        if opts.env_token {
            cmd.env("TRUSTAWARE_ADMIN_TOKEN", TOKEN);
        }
        #[allow(clippy::zombie_processes)] // Server's Drop kills and waits.
        let mut child = cmd.spawn().expect("starting trustaware serve");
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                // Keep draining after the receiver is gone, so the server never blocks on a
                // full pipe.
                let _ = tx.send(line);
            }
        });
        let mut banner = Vec::new();
        loop {
            let line = match rx.recv_timeout(Duration::from_secs(20)) {
                Ok(l) => l,
                Err(_) => {
                    let _ = child.kill();
                    let _ = child.wait();
                    panic!("server printed no URL; stdout so far: {banner:?}");
                }
            };
            banner.push(line.clone());
            if let Some(i) = line.find("http://") {
                let url = line[i..].split_whitespace().next().unwrap();
                let base = url.trim_end_matches('/').to_string();
                return Server {
                    child,
                    base,
                    banner,
                };
            }
        }
    }

    /// The `host:port` it listens on.
    pub fn addr(&self) -> String {
        self.base.trim_start_matches("http://").to_string()
    }

    /// SIGTERM (a clean stop, as systemd's) and reap; the exit status.
    pub fn terminate(mut self) -> std::process::ExitStatus {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
        assert!(sent.success(), "kill -TERM {pid}");
        self.child.wait().unwrap()
    }

    /// SIGKILL and reap.
    pub fn kill(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A collector to send requests to: the binary ([`Server`]) or the app in-process
/// ([`InProcess`]).
pub trait Endpoint {
    /// `http://host:port`, no trailing slash.
    fn base(&self) -> &str;
    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base())
    }
}

impl Endpoint for Server {
    fn base(&self) -> &str {
        &self.base
    }
}

/// The reading a fresh [`InProcess`] clock starts at: 2023-11-14T22:13:20Z.
pub const CLOCK_START_MS: i64 = 1_700_000_000_000;

/// The library's `collector::app` served in this process on a loopback port, reading time from
/// a [`ManualClock`] the test advances: abandonment and reassignment without sleeping. Stopped
/// (gracefully) on drop.
pub struct InProcess {
    pub base: String,
    pub clock: Arc<ManualClock>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl InProcess {
    /// Serves a fresh database in `dir`, with the admin token [`TOKEN`] and the settings
    /// `configure` makes on top of the defaults of `trustaware serve`.
    pub fn start(dir: &Path, configure: impl FnOnce(&mut Config)) -> InProcess {
        let web = dir.join("web");
        std::fs::create_dir_all(&web).unwrap();
        std::fs::write(web.join("index.html"), "<!doctype html><title>t</title>").unwrap();
        let mut config = Config::new(dir.join("db").join("t.sqlite"));
        config.web = web;
        config.admin_token = AdminToken::Given {
            token: TOKEN.to_string(),
            source: "the test".to_string(),
        };
        configure(&mut config);
        let clock = Arc::new(ManualClock::new(CLOCK_START_MS));
        let app = collector::app(&config, clock.clone()).expect("building the collector app");
        let limits = config.limits.clone();
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        listener.set_nonblocking(true).unwrap();
        let base = format!("http://{}", listener.local_addr().unwrap());
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let thread = std::thread::spawn(move || {
            let runtime = tokio::runtime::Builder::new_multi_thread()
                .worker_threads(2)
                .enable_all()
                .build()
                .unwrap();
            runtime.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(listener).unwrap();
                collector::serve(listener, app, &limits, async {
                    let _ = stopped.await;
                })
                .await;
            });
        });
        InProcess {
            base,
            clock,
            stop: Some(stop),
            thread: Some(thread),
        }
    }
}

impl Endpoint for InProcess {
    fn base(&self) -> &str {
        &self.base
    }
}

impl Drop for InProcess {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// A response: status, headers (lower-case names) and body.
#[derive(Debug)]
pub struct Resp {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Resp {
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {:?}", self.body))
    }
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
}

fn agent() -> ureq::Agent {
    ureq::AgentBuilder::new()
        .timeout(Duration::from_secs(20))
        .build()
}

/// Any request; `Err` only for transport errors (connection refused, reset).
pub fn try_request(
    method: &str,
    url: &str,
    headers: &[(&str, &str)],
    body: Option<&[u8]>,
) -> Result<Resp, String> {
    let mut req = agent().request(method, url);
    for (k, v) in headers {
        req = req.set(k, v);
    }
    let result = match body {
        Some(b) => req.send_bytes(b),
        None => req.call(),
    };
    let resp = match result {
        Ok(r) => r,
        Err(ureq::Error::Status(_, r)) => r,
        Err(e) => return Err(e.to_string()),
    };
    let status = resp.status();
    let headers = resp
        .headers_names()
        .into_iter()
        .filter_map(|n| resp.header(&n).map(|v| (n.clone(), v.to_string())))
        .collect();
    let body = resp.into_string().map_err(|e| e.to_string())?;
    Ok(Resp {
        status,
        headers,
        body,
    })
}

pub fn request(method: &str, url: &str, headers: &[(&str, &str)], body: Option<&[u8]>) -> Resp {
    try_request(method, url, headers, body).unwrap_or_else(|e| panic!("{method} {url}: {e}"))
}

pub fn post_json(url: &str, body: &Value) -> Resp {
    request(
        "POST",
        url,
        &[("Content-Type", "application/json")],
        Some(body.to_string().as_bytes()),
    )
}

pub fn admin_get(server: &impl Endpoint, path: &str) -> Resp {
    let auth = format!("Bearer {TOKEN}");
    request("GET", &server.url(path), &[("Authorization", &auth)], None)
}

pub fn export_json(server: &impl Endpoint) -> Value {
    let r = admin_get(server, "/api/v1/export?format=json");
    assert_eq!(r.status, 200, "{}", r.body);
    r.json()
}

/// Creates a session; returns the answer.
pub fn create_session(server: &impl Endpoint, study: &str, participant: &str) -> Value {
    let r = post_json(
        &server.url("/api/v1/sessions"),
        &json!({"study_id": study, "participant": {"platform": "prolific", "id": participant}}),
    );
    assert!(
        r.status == 201 || r.status == 200,
        "{} {}",
        r.status,
        r.body
    );
    r.json()
}

pub fn records_url(server: &impl Endpoint, session: &str) -> String {
    server.url(&format!("/api/v1/sessions/{session}/records"))
}

/// `Bearer <session_token>` of a session's creation answer.
pub fn bearer(session: &Value) -> String {
    format!(
        "Bearer {}",
        session["session_token"].as_str().expect("a session token")
    )
}

/// POSTs JSON to `url` with the session's token.
pub fn post_as(url: &str, session: &Value, body: &Value) -> Resp {
    request(
        "POST",
        url,
        &[
            ("Content-Type", "application/json"),
            ("Authorization", &bearer(session)),
        ],
        Some(body.to_string().as_bytes()),
    )
}

/// POSTs a batch to the session (`session`: its creation answer), with its token.
pub fn post_records(server: &impl Endpoint, session: &Value, body: &Value) -> Resp {
    let sid = session["session_id"].as_str().unwrap();
    post_as(&records_url(server, sid), session, body)
}

/// `POST /complete` for the session, with its token.
pub fn complete(server: &impl Endpoint, session: &Value) -> Resp {
    let sid = session["session_id"].as_str().unwrap();
    request(
        "POST",
        &server.url(&format!("/api/v1/sessions/{sid}/complete")),
        &[("Authorization", &bearer(session))],
        None,
    )
}

/// The three missions' summaries, from `seq`: what the default completion rule asks for.
pub fn three_summaries(seq: i64) -> Vec<Value> {
    ["non-learner", "non-adaptive", "adaptive"]
        .iter()
        .enumerate()
        .map(|(m, s)| {
            env_rec(
                seq + m as i64,
                "mission_summary",
                mission_summary(m as u32, s),
            )
        })
        .collect()
}

/// A valid trial record's data.
pub fn trial(mission: u32, strategy: &str, site: u32, followed: bool, rating: f64) -> Value {
    let recommendation = 1;
    let action = if followed { 1 } else { 0 };
    let health_before = 100.0 - 5.0 * f64::from(site % 20);
    json!({
        "mission": mission,
        "strategy": strategy,
        "site": site,
        "reading": 0.85,
        "threat": true,
        "recommendation": recommendation,
        "action": action,
        "followed": followed,
        "health_before": health_before,
        "health_after": if followed { health_before } else { health_before - 5.0 },
        "time_before_s": 30.0 * f64::from(site),
        "time_after_s": 30.0 * f64::from(site + 1),
        "response_time_ms": 1234.5,
        "trust_rating": rating,
        "agent": {
            "trust_estimate": 0.6,
            "theta_hat": {"alpha0": 10.0, "beta0": 5.0, "ws": 20.0, "wf": 30.0},
            "health_weight_estimate": 0.55,
            "posterior": [0.25, 0.5, 0.25],
            "robot_health_weight": 0.5,
            "q": [-3.5, -2.25]
        }
    })
}

pub fn session_meta(simulated: bool) -> Value {
    json!({
        "platform_ids": {"PROLIFIC_PID": "abc", "STUDY_ID": "s", "SESSION_ID": "x"},
        "condition_order": ["non-learner", "non-adaptive", "adaptive"],
        "config_hash": "sha256:00ff",
        "app_version": "0.1.0",
        "user_agent": "test",
        "window": {"width": 1280, "height": 800},
        "simulated": simulated,
        "speed": 1.0
    })
}

pub fn questionnaire(mission: u32) -> Value {
    json!({
        "instrument": "muir_trust",
        "mission": mission,
        "items": [
            {"id": "muir_1", "value": 70, "min": 0, "max": 100},
            {"id": "muir_2", "value": 55.5, "min": 0, "max": 100, "response_time_ms": 900,
             "reverse": true, "subscale": "reliability"},
            {"id": "comment", "value": "fine, \"quoted\"\nnewline"},
            {"id": "skipped", "value": null}
        ]
    })
}

pub fn mission_summary(mission: u32, strategy: &str) -> Value {
    json!({
        "mission": mission, "strategy": strategy, "reported_health_weight": 0.7,
        "average_trust": 0.75, "end_trust": 0.9, "agreements": 2, "sites": 3,
        "health_left_pct": 95.0, "time_spent_pct": 6.0, "performance": 94.7,
        "time_limit_s": 1500.0
    })
}

pub fn event(name: &str) -> Value {
    json!({"name": name, "visible": false, "t_ms": 12})
}

pub fn env_rec(seq: i64, kind: &str, data: Value) -> Value {
    json!({"seq": seq, "kind": kind, "data": data})
}

/// Seqs and kinds of a session's records in the JSON export.
pub fn stored_seqs(export: &Value, session: &str) -> Vec<i64> {
    export["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["session_id"] == session)
        .map(|s| {
            s["records"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r["seq"].as_i64().unwrap())
                .collect()
        })
        .unwrap_or_default()
}
