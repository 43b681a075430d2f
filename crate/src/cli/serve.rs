//! `trustaware serve`: the flags, turned into a [`collector::Config`]; the collector's error,
//! turned into the exit status. The collector itself is the library's `collector` module.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use trustaware::collector::{self, AdminToken, Config, Limits, ServeError, SystemClock};

use super::CliError;

/// The environment variable that holds the admin token; it wins over `--admin-token-file`.
const TOKEN_ENV: &str = "TRUSTAWARE_ADMIN_TOKEN";

/// Arguments of `trustaware serve`.
#[derive(clap::Args, Debug)]
pub struct ServeArgs {
    /// Address to listen on (port 0 picks a free one; the URL is printed).
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: SocketAddr,
    /// The SQLite database file (created with its directory if missing).
    #[arg(long, default_value = "data/trustaware.sqlite")]
    db: PathBuf,
    /// The static site to serve at `/`.
    #[arg(long, default_value = "web")]
    web: PathBuf,
    /// An origin allowed to call the API cross-origin (`https://host[:port]`); repeatable.
    #[arg(long = "allow-origin", value_name = "URL")]
    allow_origin: Vec<String>,
    /// An origin allowed to embed the page in a frame (a survey platform); repeatable.
    #[arg(long = "frame-ancestor", value_name = "URL")]
    frame_ancestor: Vec<String>,
    /// An origin the served page may send data to besides this server (DataPipe's
    /// `https://pipe.jspsych.org`, a JATOS server); repeatable. The CSP's connect-src.
    #[arg(long = "connect-src", value_name = "URL")]
    connect_src: Vec<String>,
    /// A study file (`{"study_id", "completion_code", "allow_repeats"}`); repeatable. Without
    /// any, every study id is accepted, with no completion code and no repeats.
    #[arg(long = "study", value_name = "FILE")]
    study: Vec<PathBuf>,
    /// Read the admin token from this file (when `TRUSTAWARE_ADMIN_TOKEN` is not set).
    #[arg(long, value_name = "FILE")]
    admin_token_file: Option<PathBuf>,
    /// Sessions silent this long stop counting for assignment (`90s`, `30m`, `2h`).
    #[arg(long, default_value = "2h", value_parser = parse_duration)]
    abandon_after: Duration,
    /// The largest request body accepted, in bytes (larger: 413).
    #[arg(long, default_value_t = 2 * 1024 * 1024)]
    max_body_bytes: usize,
    /// A request's head must arrive within this; also how long an idle keep-alive connection
    /// stays open.
    #[arg(long, default_value = "10s", value_parser = parse_duration)]
    header_read_timeout: Duration,
    /// A request, body included, must be answered within this (else 408).
    #[arg(long, default_value = "30s", value_parser = parse_duration)]
    request_timeout: Duration,
    /// A connection with no byte moving either way for this long is closed.
    #[arg(long, default_value = "60s", value_parser = parse_duration)]
    idle_timeout: Duration,
    /// The most connections open at once (keep it well under `ulimit -n`).
    #[arg(long, default_value_t = Limits::default().max_connections)]
    max_connections: usize,
    /// Session creations per minute per client address (0: unlimited).
    #[arg(long, default_value_t = Limits::default().session_rate_per_min)]
    session_rate: u32,
    /// Record batches and completions per minute per client address (0: unlimited).
    #[arg(long, default_value_t = Limits::default().upload_rate_per_min)]
    upload_rate: u32,
    /// Records per minute per client address, counted in the batches (0: unlimited).
    #[arg(long, default_value_t = Limits::default().record_rate_per_min)]
    record_rate: u32,
    /// The most records one session may store (more: 413).
    #[arg(long, default_value_t = Limits::default().max_session_records)]
    max_session_records: u64,
    /// The most bytes of record data one session may store (more: 413).
    #[arg(long, default_value_t = Limits::default().max_session_bytes)]
    max_session_bytes: u64,
    /// Behind a reverse proxy: the header that carries the client's address (its last entry),
    /// e.g. X-Forwarded-For. Without it the connection's address is the client's.
    #[arg(long, value_name = "NAME")]
    client_ip_header: Option<String>,
}

/// `90s`, `30m`, `2h`, `500ms`, or plain seconds.
fn parse_duration(s: &str) -> Result<Duration, String> {
    let s = s.trim();
    let split = s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
    let (num, unit) = s.split_at(split);
    let n: u64 = num
        .parse()
        .map_err(|_| format!("invalid duration {s:?} (e.g. 90s, 30m, 2h)"))?;
    let scale = match unit {
        "ms" => 1,
        "" | "s" => 1000,
        "m" => 60_000,
        "h" => 3_600_000,
        _ => return Err(format!("invalid duration unit in {s:?} (ms, s, m, h)")),
    };
    // At most a year: longer means a typo, and the product must not overflow.
    match n.checked_mul(scale) {
        Some(ms) if ms <= 365 * 24 * 3_600_000 => Ok(Duration::from_millis(ms)),
        _ => Err(format!("duration {s:?} is longer than a year")),
    }
}

impl ServeArgs {
    /// The collector's configuration; the admin token from the environment if it is set.
    fn into_config(self, env_token: Option<String>) -> Config {
        let admin_token = match (env_token, self.admin_token_file) {
            (Some(token), _) => AdminToken::Given {
                token,
                source: TOKEN_ENV.to_string(),
            },
            (None, Some(file)) => AdminToken::File(file),
            (None, None) => AdminToken::BesideDb,
        };
        Config {
            addr: self.addr,
            db: self.db,
            web: self.web,
            allow_origins: self.allow_origin,
            frame_ancestors: self.frame_ancestor,
            connect_src: self.connect_src,
            studies: self.study,
            admin_token,
            abandon_after: self.abandon_after,
            max_body_bytes: self.max_body_bytes,
            limits: Limits {
                header_read_timeout: self.header_read_timeout,
                request_timeout: self.request_timeout,
                idle_timeout: self.idle_timeout,
                max_connections: self.max_connections,
                session_rate_per_min: self.session_rate,
                upload_rate_per_min: self.upload_rate,
                record_rate_per_min: self.record_rate,
                max_session_records: self.max_session_records,
                max_session_bytes: self.max_session_bytes,
                client_ip_header: self.client_ip_header,
            },
        }
    }
}

/// Runs the collector on the system clock until SIGINT or SIGTERM.
pub fn run(args: ServeArgs) -> Result<(), CliError> {
    let config = args.into_config(std::env::var(TOKEN_ENV).ok());
    collector::run(&config, Arc::new(SystemClock)).map_err(|e| match e {
        ServeError::Input(msg) => CliError::Input(msg),
        ServeError::Runtime(msg) => CliError::Runtime(msg),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_take_a_unit_and_stop_at_a_year() {
        assert_eq!(parse_duration("90s"), Ok(Duration::from_secs(90)));
        assert_eq!(parse_duration("30m"), Ok(Duration::from_secs(1800)));
        assert_eq!(parse_duration("2h"), Ok(Duration::from_secs(7200)));
        assert_eq!(parse_duration("500ms"), Ok(Duration::from_millis(500)));
        assert_eq!(parse_duration("7"), Ok(Duration::from_secs(7)));
        assert!(parse_duration("2y").unwrap_err().contains("unit"));
        assert!(
            parse_duration("-1s")
                .unwrap_err()
                .contains("invalid duration")
        );
        assert!(
            parse_duration("9000h")
                .unwrap_err()
                .contains("longer than a year")
        );
    }
}
