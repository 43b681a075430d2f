//! The one error an HTTP handler returns: a status and `{"error": ..., "field": ...}`.

use crate::error::FieldError;
use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// A failed request: the status, a message, and the dotted path of the offending field if one is.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// The HTTP status.
    pub status: StatusCode,
    /// The message, for a person.
    pub error: String,
    /// The dotted path of the offending field (`records[3].data.site`), if one is.
    pub field: Option<String>,
    /// For a 500: what went wrong, for the operator (stderr, `/healthz`), never sent.
    pub cause: Option<String>,
    /// For a 429: whole seconds until the client may try again (`Retry-After`, and
    /// `retry_after_s` in the body: the page's endpoint error carries the body, not the
    /// headers).
    pub retry_after_s: Option<u64>,
}

#[derive(Serialize)]
struct Body<'a> {
    error: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    retry_after_s: Option<u64>,
}

impl ApiError {
    /// An error about the request as a whole.
    pub fn new(status: StatusCode, error: impl Into<String>) -> Self {
        ApiError {
            status,
            error: error.into(),
            field: None,
            cause: None,
            retry_after_s: None,
        }
    }

    /// An error about one field.
    pub fn field(status: StatusCode, field: impl Into<String>, error: impl Into<String>) -> Self {
        ApiError {
            status,
            error: error.into(),
            field: Some(field.into()),
            cause: None,
            retry_after_s: None,
        }
    }

    /// A validation failure (422) from a [`FieldError`]: its field, and its
    /// [`message`](FieldError::message).
    pub fn unprocessable(e: FieldError) -> Self {
        let error = e.message();
        ApiError::field(StatusCode::UNPROCESSABLE_ENTITY, e.field, error)
    }

    /// A validation failure (422) from a [`FieldError`], its field nested under `prefix`.
    pub fn invalid(e: FieldError, prefix: &str) -> Self {
        ApiError::unprocessable(e.within(prefix))
    }

    /// 404 "`what` not found".
    pub fn not_found(what: &str) -> Self {
        ApiError::new(StatusCode::NOT_FOUND, format!("{what} not found"))
    }

    /// 429: `what` from this client address is over its rate; retry after `wait` (rounded up
    /// to whole seconds, at least 1).
    pub fn too_many(what: &str, wait: std::time::Duration) -> Self {
        let secs = u64::try_from(wait.as_millis().div_ceil(1000))
            .unwrap_or(u64::MAX)
            .max(1);
        let mut err = ApiError::new(
            StatusCode::TOO_MANY_REQUESTS,
            format!("too many {what} from this address; retry after {secs} s"),
        );
        err.retry_after_s = Some(secs);
        err
    }

    /// 500 with a generic message; the cause goes to stderr only.
    pub fn internal(e: impl std::fmt::Display) -> Self {
        eprintln!("trustaware: internal error: {e}");
        let mut err = ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal error");
        err.cause = Some(e.to_string());
        err
    }
}

impl From<rusqlite::Error> for ApiError {
    fn from(e: rusqlite::Error) -> Self {
        ApiError::internal(e)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = Body {
            error: &self.error,
            field: self.field.as_deref(),
            retry_after_s: self.retry_after_s,
        };
        let mut res = (self.status, Json(body)).into_response();
        if self.status == StatusCode::UNAUTHORIZED {
            res.headers_mut().insert(
                axum::http::header::WWW_AUTHENTICATE,
                axum::http::HeaderValue::from_static("Bearer"),
            );
        }
        if let Some(secs) = self.retry_after_s
            && let Ok(v) = axum::http::HeaderValue::from_str(&secs.to_string())
        {
            res.headers_mut().insert(axum::http::header::RETRY_AFTER, v);
        }
        res
    }
}
