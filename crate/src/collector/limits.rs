//! The bounds on what one client can make the collector do: [`Limits`] (timeouts, the
//! connection cap, rates, the size of a session), the per-address rate limiter behind the 429s,
//! and the per-session cap on stored records.
//!
//! The defaults are far above what a real study does: a participant makes about one request
//! per site and sends about 150 records over the whole study (about 1 KiB each), from one
//! session. A lab whose machines share one address stays inside them too (see
//! `docs/collector.md`, "Threat model").
//!
//! The rate limiter is a token bucket per client address, written here rather than taken from
//! `governor`: it is forty lines, and it reads the collector's injected [`Clock`], so the tests
//! refill a bucket by advancing a manual clock instead of sleeping.

use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::extract::{Request, State};
use axum::http::{Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use rusqlite::{Connection, params};

use super::clock::Clock;
use super::db::NewRecord;
use super::error::ApiError;

/// The bounds of `trustaware serve`; each field is one flag, [`Limits::default`] their
/// defaults.
#[derive(Clone, Debug)]
pub struct Limits {
    /// A request's head (line and headers) must arrive within this, counted from the
    /// connection's start or the end of the previous answer, so it is also how long an idle
    /// keep-alive connection stays open. `--header-read-timeout`, 10 s.
    pub header_read_timeout: Duration,
    /// A request, body included, must be answered within this (else 408).
    /// `--request-timeout`, 30 s.
    pub request_timeout: Duration,
    /// A connection on which no byte moves either way for this long while the server waits
    /// to read or write is closed (a client that stops mid-body or stops reading).
    /// `--idle-timeout`, 60 s.
    pub idle_timeout: Duration,
    /// The most connections open at once; more wait in the listen backlog. Keep it well
    /// under the process's open-file limit (`ulimit -n`, often 1024). `--max-connections`, 512.
    pub max_connections: usize,
    /// Session creations per minute per client address (the bucket holds one minute's worth);
    /// 0: unlimited. `--session-rate`, 60.
    pub session_rate_per_min: u32,
    /// Record batches, completions and health checks per minute per client address; 0:
    /// unlimited.
    /// `--upload-rate`, 1200.
    pub upload_rate_per_min: u32,
    /// Records per minute per client address, counted in the batches' records, so a client
    /// cannot make the single writer commit large batches fast (the bucket holds one minute's
    /// worth; a batch larger than that costs the whole bucket); 0: unlimited.
    /// `--record-rate`, 600: four whole studies a minute from one address.
    pub record_rate_per_min: u32,
    /// The most records one session may store (more: 413). `--max-session-records`, 5000:
    /// about 30 times a whole study.
    pub max_session_records: u64,
    /// The most bytes of record data one session may store (more: 413).
    /// `--max-session-bytes`, 5000 records of 2 KiB: 10,240,000.
    pub max_session_bytes: u64,
    /// Take the client address from this request header (its last comma-separated entry, the
    /// one the proxy added) instead of the connection's peer: set it only behind a reverse
    /// proxy that sets it (`X-Forwarded-For`, `X-Real-IP`), or clients choose their own
    /// address. `--client-ip-header`.
    pub client_ip_header: Option<String>,
}

/// The default of [`Limits::max_session_records`].
pub const DEFAULT_MAX_SESSION_RECORDS: u64 = 5000;

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            header_read_timeout: Duration::from_secs(10),
            request_timeout: Duration::from_secs(30),
            idle_timeout: Duration::from_secs(60),
            max_connections: 512,
            session_rate_per_min: 60,
            upload_rate_per_min: 1200,
            record_rate_per_min: 600,
            max_session_records: DEFAULT_MAX_SESSION_RECORDS,
            max_session_bytes: DEFAULT_MAX_SESSION_RECORDS * 2048,
            client_ip_header: None,
        }
    }
}

/// A client as the limits count it: its IPv4 address, or the /64 of its IPv6 address (one
/// host usually holds a whole /64).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ClientKey(u128);

impl ClientKey {
    /// The key of `ip`.
    pub fn of(ip: IpAddr) -> ClientKey {
        match ip {
            IpAddr::V4(v4) => ClientKey(u128::from(u32::from(v4))),
            IpAddr::V6(v6) => match v6.to_ipv4_mapped() {
                Some(v4) => ClientKey(u128::from(u32::from(v4))),
                None => ClientKey((u128::from(v6) & !((1u128 << 64) - 1)) | 1 << 32),
            },
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Bucket {
    tokens: f64,
    at_ms: i64,
}

/// A token bucket per client: `per_min` tokens a minute, holding at most `per_min`.
pub struct RateLimiter {
    per_min: u32,
    buckets: Mutex<HashMap<ClientKey, Bucket>>,
}

/// Past this many clients, full buckets (clients quiet for a minute) are forgotten.
const PRUNE_ABOVE: usize = 10_000;

impl RateLimiter {
    /// `per_min` requests a minute per client (0: unlimited).
    pub fn new(per_min: u32) -> RateLimiter {
        RateLimiter {
            per_min,
            buckets: Mutex::new(HashMap::new()),
        }
    }

    /// Takes one token of `key`'s bucket at `now_ms`, or says how long until one is there.
    pub fn take(&self, key: ClientKey, now_ms: i64) -> Result<(), Duration> {
        self.take_n(key, 1, now_ms)
    }

    /// How long until `key`'s bucket holds a token at `now_ms` (zero: it holds one now); takes
    /// nothing.
    pub fn wait(&self, key: ClientKey, now_ms: i64) -> Duration {
        if self.per_min == 0 {
            return Duration::ZERO;
        }
        let per_ms = f64::from(self.per_min) / 60_000.0;
        let buckets = self.buckets.lock().unwrap_or_else(|p| p.into_inner());
        match buckets.get(&key) {
            None => Duration::ZERO,
            Some(b) => {
                let tokens = b.tokens + (now_ms - b.at_ms).max(0) as f64 * per_ms;
                if tokens >= 1.0 {
                    Duration::ZERO
                } else {
                    Duration::from_millis(((1.0 - tokens) / per_ms).ceil() as u64)
                }
            }
        }
    }

    /// Takes `n` tokens of `key`'s bucket at `now_ms` (all or none; at most the whole bucket),
    /// or says how long until they are there.
    pub fn take_n(&self, key: ClientKey, n: u32, now_ms: i64) -> Result<(), Duration> {
        if self.per_min == 0 {
            return Ok(());
        }
        let cap = f64::from(self.per_min);
        let n = f64::from(n.min(self.per_min));
        let per_ms = cap / 60_000.0;
        let mut buckets = self.buckets.lock().unwrap_or_else(|p| p.into_inner());
        if buckets.len() > PRUNE_ABOVE {
            buckets.retain(|_, b| b.tokens + (now_ms - b.at_ms) as f64 * per_ms < cap);
        }
        let b = buckets.entry(key).or_insert(Bucket {
            tokens: cap,
            at_ms: now_ms,
        });
        let elapsed = (now_ms - b.at_ms).max(0) as f64;
        b.tokens = (b.tokens + elapsed * per_ms).min(cap);
        b.at_ms = b.at_ms.max(now_ms);
        if b.tokens >= n {
            b.tokens -= n;
            Ok(())
        } else {
            Err(Duration::from_millis(
                ((n - b.tokens) / per_ms).ceil() as u64
            ))
        }
    }
}

/// What the rate-limit middleware shares.
pub struct RateState {
    /// `POST /api/v1/sessions` and `POST /api/v1/participants/status`.
    pub sessions: RateLimiter,
    /// `POST /api/v1/sessions/{id}/records` and `/complete`, and `GET /healthz`.
    pub uploads: RateLimiter,
    /// The records of `POST /api/v1/sessions/{id}/records`, taken by the handler once it has
    /// counted them; here, a batch from a client whose bucket is empty is refused before its
    /// body is read.
    pub records: Arc<RateLimiter>,
    /// [`Limits::client_ip_header`], checked.
    pub client_ip_header: Option<header::HeaderName>,
    /// The collector's clock.
    pub clock: Arc<dyn Clock>,
}

impl RateState {
    /// The limiters of `limits` on `clock`, with `records` (the handler's); `Err` names a bad
    /// `--client-ip-header`.
    pub fn new(
        limits: &Limits,
        records: Arc<RateLimiter>,
        clock: Arc<dyn Clock>,
    ) -> Result<RateState, String> {
        let client_ip_header = limits
            .client_ip_header
            .as_deref()
            .map(|h| {
                header::HeaderName::from_bytes(h.trim().as_bytes())
                    .map_err(|_| format!("--client-ip-header {h:?}: not a header name"))
            })
            .transpose()?;
        Ok(RateState {
            sessions: RateLimiter::new(limits.session_rate_per_min),
            uploads: RateLimiter::new(limits.upload_rate_per_min),
            records,
            client_ip_header,
            clock,
        })
    }

    /// The client of `req`: the configured header's last entry if it parses, else the peer.
    /// The last entry of the header's *last line*: a proxy appends the address it saw after
    /// whatever the client sent, which may come as lines of its own before the proxy's.
    fn client(&self, req: &Request) -> ClientKey {
        let from_header = self.client_ip_header.as_ref().and_then(|h| {
            let v = req.headers().get_all(h).iter().next_back()?.to_str().ok()?;
            let last = v.rsplit(',').next()?.trim();
            last.parse::<IpAddr>()
                .ok()
                .or_else(|| last.parse::<SocketAddr>().ok().map(|s| s.ip()))
        });
        let ip = from_header.or_else(|| {
            req.extensions()
                .get::<axum::extract::ConnectInfo<SocketAddr>>()
                .map(|c| c.0.ip())
        });
        // Served without an address (not through `serve`): every client shares one bucket.
        ip.map(ClientKey::of).unwrap_or(ClientKey(u128::MAX))
    }
}

/// 429 with `Retry-After` (whole seconds, rounded up) once a client is over its rate.
pub async fn rate_limit(State(rates): State<Arc<RateState>>, req: Request, next: Next) -> Response {
    let path = req.uri().path();
    let limiter = match *req.method() {
        // A status query guesses at an id as a creation does.
        Method::POST if path == "/api/v1/sessions" || path == "/api/v1/participants/status" => {
            Some(&rates.sessions)
        }
        Method::POST if path.starts_with("/api/v1/sessions/") => Some(&rates.uploads),
        // It commits a write (see `health`): as costly as an upload.
        Method::GET if path == "/healthz" => Some(&rates.uploads),
        _ => None,
    };
    let client = rates.client(&req);
    let now = rates.clock.now_ms();
    if let Some(limiter) = limiter
        && let Err(wait) = limiter.take(client, now)
    {
        return ApiError::too_many("requests", wait).into_response();
    }
    if *req.method() == Method::POST && path.ends_with("/records") {
        let wait = rates.records.wait(client, now);
        if !wait.is_zero() {
            return ApiError::too_many("records", wait).into_response();
        }
    }
    // The handlers that count more than requests (records) read the client from here.
    let mut req = req;
    req.extensions_mut().insert(client);
    next.run(req).await
}

/// The per-session caps, as the writer checks them.
#[derive(Clone, Copy, Debug)]
pub struct SessionCaps {
    /// [`Limits::max_session_records`].
    pub records: u64,
    /// [`Limits::max_session_bytes`].
    pub bytes: u64,
}

/// The per-session caps and what each session holds so far, so that checking a batch costs
/// no scan of the session's records (a session near its cap holds megabytes, and the check
/// runs on the single writer). The totals are read from the database the first time a
/// session is written after a start, then kept; only the writer thread touches them.
pub struct SessionRoom {
    /// The caps.
    pub caps: SessionCaps,
    stored: Mutex<HashMap<String, Totals>>,
}

/// What one session stores: records, and bytes of record data (`data` and `extra`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Totals {
    /// Records.
    pub records: u64,
    /// Bytes of record data.
    pub bytes: u64,
}

/// Past this many sessions the totals are forgotten (and read again when needed).
const FORGET_TOTALS_ABOVE: usize = 100_000;

impl SessionRoom {
    /// No totals known yet.
    pub fn new(caps: SessionCaps) -> SessionRoom {
        SessionRoom {
            caps,
            stored: Mutex::new(HashMap::new()),
        }
    }

    /// What `session_id` stores: the kept totals, or the database's.
    fn totals(&self, conn: &Connection, session_id: &str) -> Result<Totals, ApiError> {
        if let Some(t) = self.lock().get(session_id) {
            return Ok(*t);
        }
        let (records, bytes): (i64, i64) = conn.query_row(
            "SELECT COUNT(*),
                    COALESCE(SUM(LENGTH(CAST(data AS BLOB)) + COALESCE(LENGTH(CAST(extra AS BLOB)), 0)), 0)
             FROM records WHERE session_id = ?1",
            params![session_id],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )?;
        Ok(Totals {
            records: records.max(0) as u64,
            bytes: bytes.max(0) as u64,
        })
    }

    /// 413 if storing the new records of `batch` would take `session_id` past the caps; else
    /// the session's totals with the batch stored, for [`SessionRoom::stored`] once it is.
    /// Run on the writer connection just before the batch is stored, in the same job, so no
    /// other write comes between. Records already stored (a batch sent again) do not count
    /// twice.
    pub fn check(
        &self,
        conn: &Connection,
        session_id: &str,
        batch: &[NewRecord],
    ) -> Result<Totals, ApiError> {
        let mut t = self.totals(conn, session_id)?;
        let mut stored =
            conn.prepare_cached("SELECT 1 FROM records WHERE session_id = ?1 AND seq = ?2")?;
        for r in batch {
            if !stored.exists(params![session_id, r.seq])? {
                t.records += 1;
                t.bytes += (r.data.len() + r.extra.as_ref().map_or(0, String::len)) as u64;
            }
        }
        let caps = self.caps;
        if t.records > caps.records || t.bytes > caps.bytes {
            return Err(ApiError::field(
                StatusCode::PAYLOAD_TOO_LARGE,
                "records",
                format!(
                    "this session may store at most {} records and {} bytes of record data; \
                     with this batch it would hold {} records and {} bytes",
                    caps.records, caps.bytes, t.records, t.bytes
                ),
            ));
        }
        Ok(t)
    }

    /// Keeps `totals` (from [`SessionRoom::check`]) as what `session_id` now stores, once its
    /// batch is committed.
    pub fn stored(&self, session_id: &str, totals: Totals) {
        let mut map = self.lock();
        if map.len() >= FORGET_TOTALS_ABOVE {
            map.clear();
        }
        map.insert(session_id.to_string(), totals);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, Totals>> {
        self.stored.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Behind a proxy, the client is the last entry of the configured header's last line: a
    /// line the client sent before the proxy's (or an entry it put first) does not choose its
    /// bucket; without the header, the peer.
    #[test]
    fn the_client_is_the_proxys_last_entry() {
        let limits = Limits {
            client_ip_header: Some("X-Forwarded-For".into()),
            ..Limits::default()
        };
        let clock = Arc::new(crate::collector::clock::ManualClock::new(0));
        let rates = RateState::new(&limits, Arc::new(RateLimiter::new(0)), clock).unwrap();
        let request = |lines: &[&str]| {
            let mut b = axum::http::Request::builder().uri("/api/v1/sessions");
            for l in lines {
                b = b.header("x-forwarded-for", *l);
            }
            let mut req = b.body(axum::body::Body::empty()).unwrap();
            req.extensions_mut()
                .insert(axum::extract::ConnectInfo(SocketAddr::from((
                    [127, 0, 0, 1],
                    9,
                ))));
            req
        };
        let key = |ip: &str| ClientKey::of(ip.parse().unwrap());
        assert_eq!(rates.client(&request(&["10.0.0.9"])), key("10.0.0.9"));
        assert_eq!(
            rates.client(&request(&["6.6.6.6", "10.0.0.9"])),
            key("10.0.0.9"),
            "a client's own line before the proxy's"
        );
        assert_eq!(
            rates.client(&request(&["6.6.6.6, 10.0.0.9"])),
            key("10.0.0.9")
        );
        assert_eq!(rates.client(&request(&[])), key("127.0.0.1"));
    }

    #[test]
    fn a_bucket_holds_one_minute_and_refills_at_the_rate() {
        let limiter = RateLimiter::new(60);
        let a = ClientKey::of("10.0.0.1".parse().unwrap());
        let b = ClientKey::of("10.0.0.2".parse().unwrap());
        for _ in 0..60 {
            assert!(limiter.take(a, 0).is_ok());
        }
        // Empty: one token a second comes back.
        assert_eq!(limiter.take(a, 0), Err(Duration::from_secs(1)));
        assert_eq!(limiter.take(a, 400), Err(Duration::from_millis(600)));
        assert!(limiter.take(a, 1000).is_ok());
        assert!(limiter.take(a, 1000).is_err());
        // Another address has its own bucket.
        assert!(limiter.take(b, 1000).is_ok());
        // A clock that goes back never adds tokens.
        assert!(limiter.take(a, 0).is_err());
    }

    #[test]
    fn a_batch_takes_all_its_tokens_or_none_and_wait_only_looks() {
        let limiter = RateLimiter::new(60);
        let a = ClientKey::of("10.0.0.1".parse().unwrap());
        assert_eq!(limiter.wait(a, 0), Duration::ZERO);
        assert!(limiter.take_n(a, 50, 0).is_ok());
        // 10 left: 20 more need 10 s of refill, and a refusal takes nothing.
        assert_eq!(limiter.take_n(a, 20, 0), Err(Duration::from_secs(10)));
        assert!(limiter.take_n(a, 10, 0).is_ok());
        assert_eq!(limiter.wait(a, 0), Duration::from_secs(1));
        assert_eq!(
            limiter.wait(a, 0),
            Duration::from_secs(1),
            "waiting took a token"
        );
        // More than the bucket costs the whole bucket, once it is full.
        assert_eq!(
            limiter.take_n(a, 1000, 30_000),
            Err(Duration::from_secs(30))
        );
        assert!(limiter.take_n(a, 1000, 60_000).is_ok());
        assert!(limiter.take_n(a, 1, 60_000).is_err());
    }

    #[test]
    fn zero_is_unlimited() {
        let limiter = RateLimiter::new(0);
        let a = ClientKey::of("10.0.0.1".parse().unwrap());
        assert!((0..10_000).all(|_| limiter.take(a, 0).is_ok()));
    }

    #[test]
    fn an_ipv6_host_is_its_64_and_a_mapped_ipv4_is_the_ipv4() {
        let k = |s: &str| ClientKey::of(s.parse().unwrap());
        assert_eq!(k("2001:db8:1:2::1"), k("2001:db8:1:2:ffff::9"));
        assert_ne!(k("2001:db8:1:2::1"), k("2001:db8:1:3::1"));
        assert_eq!(k("::ffff:10.0.0.1"), k("10.0.0.1"));
        assert_ne!(k("0.0.0.1"), k("::1"));
    }
}
