//! The collector behind `trustaware serve`: it serves the study page (`web/`) and the
//! collection API from one origin, storing everything in an embedded SQLite database.
//!
//! | module | what |
//! |---|---|
//! | `api` | the handlers of `/api/v1/*` (contract: `docs/api.md`) |
//! | `admin` | the researcher's console API, `/api/v1/admin/*` (`docs/api.md`, `docs/collector.md`) |
//! | `db` | schema, migrations, and the single writer thread |
//! | `export` | JSON and the long-format CSV tables, streamed from the database |
//! | `health` | the start-up checks of the database and `/healthz` |
//! | `limits` | [`Limits`]: timeouts, connection cap, per-address rates, per-session caps |
//! | `conn` | the accept loop ([`serve`]) that enforces the connection-level limits |
//! | `web` | the static site: no dotfiles, no symlinks out, `Cache-Control` |
//! | `study` | the `--study FILE` settings (completion code and rule, repeats, simulation) |
//! | `json` / `error` | JSON in with field paths; `{"error", "field"}` out |
//! | `clock` | the only source of time: [`Clock`], [`SystemClock`], [`ManualClock`] |
//!
//! It depends on the core only for the record schema ([`crate::record`]), the Latin square
//! ([`crate::study::LATIN_SQUARE`]), the per-mission measures of the export
//! ([`crate::analysis`]) and the field-path errors ([`crate::error`]). Native only.
//!
//! ## Entry points
//!
//! - [`app`] checks a [`Config`], opens the database, resolves the admin token and returns the
//!   whole HTTP application (API, static files, security headers) as an axum [`Router`].
//! - [`serve`] serves an app on a listener within [`Limits`] (connection cap, header-read and
//!   idle timeouts, the client address for the rate limits) until a shutdown future completes.
//! - [`run`] [`serve`]s [`app`] on [`Config::addr`] until SIGINT or SIGTERM: `trustaware serve`
//!   (`src/cli/serve.rs` turns its flags into a [`Config`] and a [`ServeError`] into the exit
//!   status).
//!
//! ## Time is the caller's
//!
//! Nothing here reads the system clock: every stored timestamp, the `--abandon-after` window that
//! frees a Latin-square row, and the status view's active/abandoned split read the [`Clock`]
//! given to [`app`]. `trustaware serve` passes [`SystemClock`]. The scenario tests in
//! `tests/collector/` serve [`app`] in-process on a loopback listener with a [`ManualClock`] and
//! advance it, so abandonment and reassignment are tested without sleeping; tests of the binary
//! itself (flags, exit codes, the admin token file, SIGKILL) still spawn `trustaware serve`.
//! Session ids, session tokens and a generated admin token come from the OS's randomness:
//! they must be unguessable, not reproducible.

mod admin;
mod api;
mod clock;
pub mod columns;
mod conn;
mod db;
mod error;
mod export;
mod health;
mod json;
mod limits;
pub mod replay;
mod study;
mod web;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{any, get, post};
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::set_header::SetResponseHeaderLayer;
use tower_http::timeout::TimeoutLayer;

pub use clock::{Clock, ManualClock, SystemClock};
pub use conn::serve;
pub use db::{RecordRow, SessionRow};
pub use export::write_json_sessions;
pub use limits::Limits;
pub use study::{CompletionRule, sha256};

/// What the collector serves, where, and with which settings. Each field is one flag of
/// `trustaware serve` (named in its error messages); [`Config::new`] gives the flags' defaults.
#[derive(Clone)]
pub struct Config {
    /// Address to listen on (port 0 picks a free one); only [`run`] uses it. `--addr`.
    pub addr: SocketAddr,
    /// The SQLite database file, created with its directory if missing. `--db`.
    pub db: PathBuf,
    /// The static site served at `/`. `--web`.
    pub web: PathBuf,
    /// Origins allowed to call the API cross-origin (`https://host[:port]`). `--allow-origin`.
    pub allow_origins: Vec<String>,
    /// Origins allowed to embed the page in a frame. `--frame-ancestor`.
    pub frame_ancestors: Vec<String>,
    /// Origins the served page may send data to besides this server (the CSP's connect-src).
    /// `--connect-src`.
    pub connect_src: Vec<String>,
    /// Study files, server-side (`{"study_id", "completion_code", "allow_repeats",
    /// "allow_simulation", "page_config", "completion_rule"}`; `study` module); none: any
    /// study id is accepted, with no completion code, no repeats and no simulation. `--study`.
    pub studies: Vec<PathBuf>,
    /// Where the admin token (export, status) comes from.
    pub admin_token: AdminToken,
    /// Sessions silent this long stop counting for assignment. `--abandon-after`.
    pub abandon_after: Duration,
    /// The largest request body accepted, in bytes (larger: 413). `--max-body-bytes`.
    pub max_body_bytes: usize,
    /// Timeouts, the connection cap, rates per client address, per-session caps.
    pub limits: Limits,
}

impl Config {
    /// The defaults of `trustaware serve` with the database at `db`: `127.0.0.1:8080`, the site
    /// in `web`, no extra origins, no study files, the token file beside the database,
    /// abandonment after 2 h, bodies up to 2 MiB.
    pub fn new(db: impl Into<PathBuf>) -> Config {
        Config {
            addr: SocketAddr::from(([127, 0, 0, 1], 8080)),
            db: db.into(),
            web: PathBuf::from("web"),
            allow_origins: Vec::new(),
            frame_ancestors: Vec::new(),
            connect_src: Vec::new(),
            studies: Vec::new(),
            admin_token: AdminToken::BesideDb,
            abandon_after: Duration::from_secs(2 * 3600),
            max_body_bytes: 2 * 1024 * 1024,
            limits: Limits::default(),
        }
    }
}

/// Where the admin token comes from.
#[derive(Clone)]
pub enum AdminToken {
    /// The token itself, and where it was found (named if it is refused), e.g. the
    /// `TRUSTAWARE_ADMIN_TOKEN` environment variable.
    Given {
        /// The token (surrounding whitespace is ignored).
        token: String,
        /// Where it came from, for the error message.
        source: String,
    },
    /// Read from this file (`--admin-token-file`).
    File(PathBuf),
    /// `<db>.admin-token` beside the database, generated (mode 0600) and printed once if
    /// missing.
    BesideDb,
}

/// Why the collector could not start or stopped.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ServeError {
    /// The configuration is invalid (an origin, a study file, the admin token); the message
    /// names the flag or file. `trustaware serve` exits with 2.
    #[error("{0}")]
    Input(String),
    /// Something failed after the configuration was accepted (the database, the listener, the
    /// server). `trustaware serve` exits with 1.
    #[error("{0}")]
    Runtime(String),
}

/// `n` random bytes from the OS, hex-encoded.
/// A random seed a JavaScript number holds exactly (below 2^53), as the page's `randomSeed`.
fn random_seed() -> Result<u64, String> {
    let mut buf = [0u8; 8];
    getrandom::fill(&mut buf).map_err(|e| format!("no OS randomness: {e}"))?;
    Ok(u64::from_le_bytes(buf) & ((1 << 53) - 1))
}

fn random_hex(n: usize) -> Result<String, String> {
    let mut buf = vec![0u8; n];
    getrandom::fill(&mut buf).map_err(|e| format!("no OS randomness: {e}"))?;
    Ok(buf.iter().map(|b| format!("{b:02x}")).collect())
}

/// The admin token: given, else from its file, else the file beside the database, generated
/// (and printed once) on first start.
fn admin_token(config: &Config) -> Result<String, ServeError> {
    let check = |t: &str, from: &str| {
        let t = t.trim().to_string();
        if t.len() < 16 || t.chars().any(|c| c.is_whitespace() || c.is_control()) {
            Err(ServeError::Input(format!(
                "admin token from {from} must be at least 16 characters without spaces"
            )))
        } else {
            Ok(t)
        }
    };
    match &config.admin_token {
        AdminToken::Given { token, source } => return check(token, source),
        AdminToken::File(p) => {
            let t = std::fs::read_to_string(p).map_err(|e| {
                ServeError::Input(format!("--admin-token-file {}: {e}", p.display()))
            })?;
            return check(&t, &p.display().to_string());
        }
        AdminToken::BesideDb => {}
    }
    let path = token_beside(&config.db);
    if path.exists() {
        let t = std::fs::read_to_string(&path)
            .map_err(|e| ServeError::Runtime(format!("cannot read {}: {e}", path.display())))?;
        println!("trustaware: admin token: in {}", path.display());
        return check(&t, &path.display().to_string());
    }
    let t = random_hex(24).map_err(ServeError::Runtime)?;
    write_private(&path, &t)
        .map_err(|e| ServeError::Runtime(format!("cannot write {}: {e}", path.display())))?;
    println!(
        "trustaware: admin token (generated, saved to {}; shown once): {t}",
        path.display()
    );
    Ok(t)
}

/// `<db>.admin-token`.
fn token_beside(db: &Path) -> PathBuf {
    PathBuf::from(format!("{}.admin-token", db.display()))
}

fn write_private(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut opts = std::fs::OpenOptions::new();
    opts.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut opts, 0o600);
    let mut f = opts.open(path)?;
    f.write_all(text.as_bytes())?;
    f.write_all(b"\n")?;
    f.sync_all()
}

fn origin(s: &str, flag: &str) -> Result<String, ServeError> {
    let o = s.trim_end_matches('/');
    let ok = (o.starts_with("https://") || o.starts_with("http://"))
        && !o
            .split_once("://")
            .map(|(_, h)| h.is_empty() || h.contains('/'))
            .unwrap_or(true)
        && HeaderValue::from_str(o).is_ok()
        && !o.contains([' ', ';', '\'', '"']);
    if ok {
        Ok(o.to_string())
    } else {
        Err(ServeError::Input(format!(
            "{flag} {s:?}: must be an origin like https://example.org or http://localhost:8000"
        )))
    }
}

fn origins(list: &[String], flag: &str) -> Result<Vec<String>, ServeError> {
    list.iter().map(|o| origin(o, flag)).collect()
}

/// The Content-Security-Policy of every response: the page's own scripts and its wasm module,
/// its own styles and images, requests to its own origin, framed only by `frame_ancestors`.
/// One inline style is allowed, by its hash: the HTML report's ([`crate::report::html`]), which
/// the analysis page shows in a frame that inherits this policy.
fn content_security_policy(frame_ancestors: &[String], connect_src: &[String]) -> String {
    let list = |extra: &[String]| {
        let mut out = String::from("'self'");
        for o in extra {
            out.push(' ');
            out.push_str(o);
        }
        out
    };
    format!(
        "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; \
         style-src 'self' {}; img-src 'self' data:; font-src 'self'; connect-src {}; \
         object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors {}",
        crate::report::html::STYLE_CSP_SOURCE,
        list(connect_src),
        list(frame_ancestors)
    )
}

/// Every 4xx goes out as the JSON error, whoever made it: axum's extractor rejections (a path
/// that is not UTF-8 after decoding, `%ff`; a bad query string), the router's 405, the timeout's
/// 408, the static server's 404 and 416. Their text (if any) becomes `error`; their headers
/// (`Allow`, `WWW-Authenticate`, `Retry-After`) stay.
async fn json_client_errors(res: Response) -> Response {
    let status = res.status();
    let is_json = res
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if !status.is_client_error() || is_json {
        return res;
    }
    let (parts, body) = res.into_parts();
    let text = axum::body::to_bytes(body, 4096)
        .await
        .ok()
        .and_then(|b| String::from_utf8(b.to_vec()).ok())
        .map(|t| t.trim().to_string())
        .filter(|t| !t.is_empty());
    let reason = status
        .canonical_reason()
        .unwrap_or("client error")
        .to_lowercase();
    let mut json = error::ApiError::new(status, text.unwrap_or(reason)).into_response();
    for (k, v) in parts.headers.iter() {
        if k != header::CONTENT_TYPE && k != header::CONTENT_LENGTH {
            json.headers_mut().insert(k.clone(), v.clone());
        }
    }
    json
}

fn router(
    state: api::Shared,
    config: &Config,
    origins: &[String],
    frame: &[String],
    connect: &[String],
) -> Result<Router, ServeError> {
    let rates = Arc::new(
        limits::RateState::new(
            &config.limits,
            state.record_rate.clone(),
            state.clock.clone(),
        )
        .map_err(ServeError::Input)?,
    );
    let db = state.db.clone();
    let api = Router::new()
        .route("/api/v1/sessions", post(api::create_session))
        .route("/api/v1/sessions/{id}/records", post(api::post_records))
        .route("/api/v1/sessions/{id}/complete", post(api::complete))
        .route("/api/v1/participants/status", post(api::participant_status))
        .route("/api/v1/export", get(api::export))
        .route("/api/v1/status", get(api::status))
        .route("/api/v1/codebook", get(api::codebook))
        .route("/api/v1/admin/overview", get(admin::overview))
        .route("/api/v1/admin/sessions", get(admin::sessions))
        .route("/api/v1/admin/events", get(admin::events))
        .route("/api/v1/admin/approvals", get(admin::approvals))
        .route(
            "/api/v1/admin/sessions/{id}/records",
            get(admin::session_records),
        )
        .route(
            "/api/v1/admin/sessions/{id}",
            axum::routing::delete(admin::withdraw_session),
        )
        .route(
            "/api/v1/admin/participants",
            axum::routing::delete(admin::withdraw_participant),
        )
        .route("/api/v1/admin/audit", get(admin::audit))
        .route(
            "/api/v1/admin/sessions/{id}/exclusion",
            post(admin::exclude).delete(admin::lift),
        )
        // The researcher's console (web/admin.html, docs/collector.md), at a short address.
        .route(
            "/admin",
            get(|| async { axum::response::Redirect::to("/admin.html") }),
        )
        .route("/api", any(api::api_not_found))
        .route("/api/{*rest}", any(api::api_not_found))
        .route("/healthz", get(move || health::healthz(db.clone())))
        .layer(axum::middleware::from_fn_with_state(
            rates,
            limits::rate_limit,
        ))
        .layer(SetResponseHeaderLayer::if_not_present(
            header::CACHE_CONTROL,
            HeaderValue::from_static("no-store"),
        ))
        .layer(DefaultBodyLimit::max(config.max_body_bytes))
        .with_state(state);
    let api = if origins.is_empty() {
        api
    } else {
        let list = origins
            .iter()
            .map(|o| {
                HeaderValue::from_str(o)
                    .map_err(|_| ServeError::Input(format!("--allow-origin {o:?}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        api.layer(
            CorsLayer::new()
                .allow_origin(AllowOrigin::list(list))
                // The page's methods only: DELETE is the admin's withdrawal, which the console
                // sends from the collector's own origin; no other site's page may ask for it.
                .allow_methods([Method::GET, Method::POST])
                .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION])
                // navigator.sendBeacon always sends credentials mode "include"; without this a
                // cross-origin page's beacon is dropped by the browser. Safe: no cookies are
                // used and the origins are an explicit list, never `*`.
                .allow_credentials(true)
                .max_age(Duration::from_secs(600)),
        )
    };
    let csp = HeaderValue::from_str(&content_security_policy(frame, connect))
        .map_err(|_| ServeError::Input("--frame-ancestor: not a header value".into()))?;
    let token_file = match &config.admin_token {
        AdminToken::File(p) => Some(p.clone()),
        AdminToken::BesideDb => Some(token_beside(&config.db)),
        AdminToken::Given { .. } => None,
    };
    let mut protected: Vec<&Path> = vec![config.db.as_path()];
    protected.extend(token_file.as_deref());
    let site = web::Web::new(&config.web).protecting(&protected);
    Ok(api
        .fallback(move |req: axum::extract::Request| site.clone().serve(req))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            config.limits.request_timeout,
        ))
        .layer(axum::middleware::map_response(json_client_errors))
        .layer(SetResponseHeaderLayer::overriding(
            header::CONTENT_SECURITY_POLICY,
            csp,
        ))
        .layer(SetResponseHeaderLayer::overriding(
            header::X_CONTENT_TYPE_OPTIONS,
            HeaderValue::from_static("nosniff"),
        ))
        .layer(SetResponseHeaderLayer::overriding(
            header::REFERRER_POLICY,
            HeaderValue::from_static("no-referrer"),
        ))
        .layer(SetResponseHeaderLayer::overriding(
            header::HeaderName::from_static("cross-origin-opener-policy"),
            HeaderValue::from_static("same-origin"),
        )))
}

/// The whole HTTP application for `config`, reading time from `clock`: checks the origins,
/// loads the study files, opens (and migrates) the database, starts its writer thread and
/// resolves the admin token. Serve it with `axum::serve` inside a tokio runtime, as [`run`]
/// does.
pub fn app(config: &Config, clock: Arc<dyn Clock>) -> Result<Router, ServeError> {
    app_and_db(config, clock).map(|(app, _)| app)
}

/// [`app`] and the handle of its database's writer (for the checkpoint at a clean stop).
fn app_and_db(config: &Config, clock: Arc<dyn Clock>) -> Result<(Router, db::Db), ServeError> {
    let allow = origins(&config.allow_origins, "--allow-origin")?;
    let frame = origins(&config.frame_ancestors, "--frame-ancestor")?;
    let connect = origins(&config.connect_src, "--connect-src")?;
    let studies = study::Studies::load(&config.studies, &config.web).map_err(ServeError::Input)?;
    for w in studies.warnings() {
        eprintln!("trustaware: warning: {w}");
    }
    web::refuse_inside(&config.web, &config.db, "--db").map_err(ServeError::Input)?;
    match &config.admin_token {
        AdminToken::File(p) => web::refuse_inside(&config.web, p, "--admin-token-file"),
        AdminToken::BesideDb => web::refuse_inside(
            &config.web,
            &token_beside(&config.db),
            "the admin token file",
        ),
        AdminToken::Given { .. } => Ok(()),
    }
    .map_err(ServeError::Input)?;
    let mut conn = db::open(&config.db).map_err(ServeError::Runtime)?;
    health::check_usable(&conn, &config.db).map_err(ServeError::Runtime)?;
    db::check_old_completions(&mut conn, |s| studies.rule(s))
        .map_err(|e| ServeError::Runtime(format!("checking completed sessions: {}", e.error)))?;
    let token = admin_token(config)?;
    if !config.web.is_dir() {
        eprintln!(
            "trustaware: warning: {} is not a directory; only the API is served",
            config.web.display()
        );
    }
    let state = Arc::new(api::AppState {
        db: db::Db::start(conn, config.db.clone()),
        studies: Arc::new(studies),
        admin_token: token,
        abandon_after_ms: i64::try_from(config.abandon_after.as_millis()).unwrap_or(i64::MAX),
        clock,
        session_room: limits::SessionRoom::new(limits::SessionCaps {
            records: config.limits.max_session_records,
            bytes: config.limits.max_session_bytes,
        }),
        record_rate: Arc::new(limits::RateLimiter::new(config.limits.record_rate_per_min)),
    });
    let db = state.db.clone();
    Ok((router(state, config, &allow, &frame, &connect)?, db))
}

/// Serves [`app`] on [`Config::addr`] until SIGINT or SIGTERM, printing the URL.
pub fn run(config: &Config, clock: Arc<dyn Clock>) -> Result<(), ServeError> {
    let (app, db) = app_and_db(config, clock)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("trustaware-http")
        .build()
        .map_err(|e| ServeError::Runtime(format!("cannot start the runtime: {e}")))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(config.addr)
            .await
            .map_err(|e| ServeError::Runtime(format!("cannot listen on {}: {e}", config.addr)))?;
        let addr = listener
            .local_addr()
            .map_err(|e| ServeError::Runtime(e.to_string()))?;
        println!(
            "trustaware: serving {} and the API at http://{addr}/ (database {})",
            config.web.display(),
            config.db.display()
        );
        conn::serve(listener, app, &config.limits, shutdown()).await;
        // A clean stop leaves everything in the database file itself: the writer, after every
        // write it was given, checkpoints the WAL into it and truncates the WAL to nothing (a
        // copy of the file alone is then whole, and no deleted row lingers in the WAL).
        db.write(|conn| {
            conn.query_row("PRAGMA wal_checkpoint(TRUNCATE)", [], |r| {
                r.get::<_, i64>(0)
            })
            .map_err(error::ApiError::internal)
        })
        .await
        .map_err(|e| ServeError::Runtime(format!("checkpointing at the stop: {}", e.error)))?;
        Ok(())
    })
}

async fn shutdown() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        if let Ok(mut s) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        {
            s.recv().await;
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}
