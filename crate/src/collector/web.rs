//! The static site (`--web`): tower-http's `ServeDir` behind a guard that serves no dotfile
//! (`.admin-token`, `.git`, `.env`) and follows no symlink out of the directory, with
//! `Cache-Control: no-cache` (the page's files are not content-hashed, so a browser revalidates
//! them, and a study changed between sessions is picked up at once).
//!
//! The guard resolves the path the way `ServeDir` will (percent-decoded, `index.html` for a
//! directory) and refuses it if any segment starts with `.` or its canonical target is outside
//! the canonical `--web`. Whoever can write to `--web` can still race the check; that person can
//! change the page anyway.

use std::convert::Infallible;
use std::path::{Path, PathBuf};

use axum::body::Body;
use axum::extract::Request;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use percent_encoding::percent_decode_str;
use tower_http::services::ServeDir;
use tower_service::Service;

use super::error::ApiError;

/// The site: its canonical root and the file server over it.
#[derive(Clone)]
pub struct Web {
    root: Option<PathBuf>,
    files: ServeDir,
    /// Files never to serve, whatever name they have inside the site: the database, its WAL
    /// and shared memory, the admin token file (a hard link to one of them inside `--web` is
    /// the same file under another name).
    protected: Vec<PathBuf>,
}

impl Web {
    /// The site in `dir` (which need not exist: then every path is 404).
    pub fn new(dir: &Path) -> Web {
        Web {
            root: std::fs::canonicalize(dir).ok(),
            files: ServeDir::new(dir).append_index_html_on_directories(true),
            protected: Vec::new(),
        }
    }

    /// The same site, refusing `files` (and their `-wal` and `-shm` companions) under any
    /// name: compared by device and inode at each request, so a hard link made after the start
    /// is refused too.
    pub fn protecting(mut self, files: &[&Path]) -> Web {
        for f in files {
            self.protected.push(f.to_path_buf());
            for suffix in ["-wal", "-shm"] {
                let mut name = f.as_os_str().to_owned();
                name.push(suffix);
                self.protected.push(PathBuf::from(name));
            }
        }
        self
    }

    /// Whether `target` is one of the protected files under another name.
    #[cfg(unix)]
    fn is_protected(&self, target: &Path) -> bool {
        use std::os::unix::fs::MetadataExt;
        let Ok(m) = std::fs::metadata(target) else {
            return false;
        };
        self.protected.iter().any(|p| {
            std::fs::metadata(p).is_ok_and(|pm| pm.dev() == m.dev() && pm.ino() == m.ino())
        })
    }

    #[cfg(not(unix))]
    fn is_protected(&self, _target: &Path) -> bool {
        false
    }

    /// Whether `path` (a request path) may be served: `false` for a dotfile, a `..`, or a
    /// target outside the root. A path to nothing is allowed (it is 404 anyway).
    pub fn allows(&self, path: &str) -> bool {
        let Some(root) = &self.root else {
            return false;
        };
        let Ok(decoded) = percent_decode_str(path).decode_utf8() else {
            return false;
        };
        let mut target = root.clone();
        for segment in decoded.split('/') {
            if segment.is_empty() {
                continue;
            }
            if segment.starts_with('.') || segment.contains(['\\', '\0']) {
                return false;
            }
            target.push(segment);
        }
        let inside = |p: &Path| match std::fs::canonicalize(p) {
            Ok(real) => real
                .strip_prefix(root)
                .map(|rest| {
                    !rest
                        .components()
                        .any(|c| c.as_os_str().to_string_lossy().starts_with('.'))
                })
                .unwrap_or(false),
            Err(_) => true,
        };
        if !inside(&target) || self.is_protected(&target) {
            return false;
        }
        !target.is_dir()
            || (inside(&target.join("index.html"))
                && !self.is_protected(&target.join("index.html")))
    }

    /// Answers one request for a static file.
    pub async fn serve(mut self, req: Request) -> Response {
        if !self.allows(req.uri().path()) {
            return ApiError::new(StatusCode::NOT_FOUND, "not found").into_response();
        }
        let res: Result<_, Infallible> = self.files.call(req).await;
        let mut res = match res {
            Ok(res) => res.map(Body::new),
            Err(never) => match never {},
        };
        if res.status().is_success() || res.status() == StatusCode::NOT_MODIFIED {
            res.headers_mut()
                .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
        }
        res
    }
}

/// `path` made absolute without requiring it to exist: its nearest existing ancestor
/// canonicalized (symlinks resolved), the rest appended.
pub fn absolute(path: &Path) -> PathBuf {
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    };
    let mut rest = Vec::new();
    let mut at = path.as_path();
    loop {
        if let Ok(real) = std::fs::canonicalize(at) {
            let mut out = real;
            for part in rest.iter().rev() {
                out.push(part);
            }
            return out;
        }
        match (at.parent(), at.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                at = parent;
            }
            _ => return path,
        }
    }
}

/// `Err` naming `flag` if `file` lies inside the site `web`, where the static server would
/// hand it to anyone.
pub fn refuse_inside(web: &Path, file: &Path, flag: &str) -> Result<(), String> {
    let Ok(root) = std::fs::canonicalize(web) else {
        return Ok(());
    };
    if absolute(file).starts_with(&root) {
        return Err(format!(
            "{flag} {} is inside --web {}: the static server would serve it to anyone; \
             keep it outside the site directory",
            file.display(),
            web.display()
        ));
    }
    Ok(())
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    /// A hard link to the database (or its WAL) inside the site is the database under another
    /// name: refused, as is a link made after the start; the site's own files are served.
    #[test]
    fn a_hard_link_to_the_database_is_not_served() {
        let dir = std::env::temp_dir().join(format!("trustaware-web-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let web = dir.join("web");
        std::fs::create_dir_all(&web).unwrap();
        std::fs::write(web.join("index.html"), "<!doctype html>").unwrap();
        let db = dir.join("study.sqlite");
        std::fs::write(&db, "SQLite format 3").unwrap();
        std::fs::write(dir.join("study.sqlite-wal"), "wal").unwrap();
        let site = Web::new(&web).protecting(&[db.as_path()]);
        assert!(site.allows("/index.html") && site.allows("/"));
        std::fs::hard_link(&db, web.join("data.bin")).unwrap();
        std::fs::hard_link(dir.join("study.sqlite-wal"), web.join("w.bin")).unwrap();
        assert!(!site.allows("/data.bin"), "the database under another name");
        assert!(!site.allows("/w.bin"), "its WAL under another name");
        std::fs::write(web.join("copy.bin"), "SQLite format 3").unwrap();
        assert!(
            site.allows("/copy.bin"),
            "a file of its own, whatever it holds"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
