//! Honest health: `serve` refuses a database it cannot use, and `/healthz` answers 200 only
//! while both the write path and the read path work.
//!
//! - At start ([`check_usable`]): `PRAGMA quick_check` must say `ok` (garbage pages are found
//!   here, not at the first participant's write), and a write must commit.
//! - `/healthz` ([`healthz`]): the same committed write on the writer thread (the writer
//!   answers, the file takes a write and an fsync: a read-only file, a full disk or an I/O
//!   error fail it), then a read on a reader connection. Any failure: 503 with the reason.
//!
//! The write is the header's `user_version` set to itself: one page and one fsync, nothing
//! changed. `BEGIN IMMEDIATE` alone is not enough: SQLite grants it on a file it opened
//! read-only (tested). `/healthz` is rate-limited like uploads, so it cannot be used to make
//! the disk busy.

use axum::Json;
use axum::http::StatusCode;
use rusqlite::Connection;
use serde_json::{Value, json};

use super::db::Db;
use super::error::ApiError;

/// `Err` with the reason if the database at `path` (open on `conn`) fails its integrity check
/// or cannot be written.
pub fn check_usable(conn: &Connection, path: &std::path::Path) -> Result<(), String> {
    let problems = quick_check(conn)
        .map_err(|e| format!("--db {}: integrity check failed: {e}", path.display()))?;
    if !problems.is_empty() {
        return Err(format!(
            "--db {}: integrity check failed (PRAGMA quick_check): {}; restore it from a \
             backup or recover it with `sqlite3 FILE .recover`",
            path.display(),
            problems.join("; ")
        ));
    }
    commit_write(conn).map_err(|e| format!("--db {}: cannot write to it: {e}", path.display()))
}

/// What `PRAGMA quick_check` found (the first 5 problems), empty if it said `ok`.
fn quick_check(conn: &Connection) -> rusqlite::Result<Vec<String>> {
    let mut stmt = conn.prepare("PRAGMA quick_check(5)")?;
    let rows = stmt.query_map([], |r| r.get::<_, String>(0))?;
    let found = rows.collect::<rusqlite::Result<Vec<_>>>()?;
    Ok(if found == ["ok"] { Vec::new() } else { found })
}

/// A committed write that changes nothing: the header's `user_version` set to itself.
fn commit_write(conn: &Connection) -> rusqlite::Result<()> {
    let version: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
    conn.execute_batch(&format!(
        "BEGIN IMMEDIATE; PRAGMA user_version = {version}; COMMIT;"
    ))
    .inspect_err(|_| {
        let _ = conn.execute_batch("ROLLBACK");
    })
}

fn unhealthy(what: &str, reason: &str) -> ApiError {
    ApiError::new(
        StatusCode::SERVICE_UNAVAILABLE,
        format!("unhealthy: {what}: {reason}"),
    )
}

/// `GET /healthz`: 200 `{"status": "ok"}`, or 503 with the JSON error naming what failed.
pub async fn healthz(db: Db) -> Result<Json<Value>, ApiError> {
    let probe = db.write(|conn| Ok(commit_write(conn)?)).await;
    if let Err(e) = probe {
        let reason = e.cause.unwrap_or(e.error);
        return Err(unhealthy("the database cannot be written", &reason));
    }
    db.read(|conn| Ok(conn.query_row("SELECT 1", [], |r| r.get::<_, i64>(0))?))
        .await
        .map_err(|e| unhealthy("the database cannot be read", &e.cause.unwrap_or(e.error)))?;
    Ok(Json(json!({ "status": "ok" })))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collector::db;

    fn temp_db(name: &str) -> (std::path::PathBuf, Db) {
        let dir =
            std::env::temp_dir().join(format!("trustaware-health-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("t.sqlite");
        let conn = db::open(&path).unwrap();
        check_usable(&conn, &path).unwrap();
        (dir, Db::start(conn, path))
    }

    #[tokio::test]
    async fn a_database_that_stops_taking_writes_is_unhealthy_while_it_does() {
        let (dir, db) = temp_db("query-only");
        assert!(healthz(db.clone()).await.is_ok());
        // The writer's connection refuses writes from now on, as a read-only file would.
        db.write(|conn| Ok(conn.execute_batch("PRAGMA query_only = ON")?))
            .await
            .unwrap();
        let e = healthz(db.clone()).await.unwrap_err();
        assert_eq!(e.status, StatusCode::SERVICE_UNAVAILABLE);
        assert!(
            e.error
                .starts_with("unhealthy: the database cannot be written: ")
                && e.error.contains("readonly"),
            "{}",
            e.error
        );
        // Writes work again: healthy again.
        db.write(|conn| Ok(conn.execute_batch("PRAGMA query_only = OFF")?))
            .await
            .unwrap();
        assert!(healthz(db.clone()).await.is_ok());
        let _ = std::fs::remove_dir_all(dir);
    }
}
