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
}

#[derive(Serialize)]
struct Body<'a> {
    error: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<&'a str>,
}

impl ApiError {
    /// An error about the request as a whole.
    pub fn new(status: StatusCode, error: impl Into<String>) -> Self {
        ApiError {
            status,
            error: error.into(),
            field: None,
            cause: None,
        }
    }

    /// An error about one field.
    pub fn field(status: StatusCode, field: impl Into<String>, error: impl Into<String>) -> Self {
        ApiError {
            status,
            error: error.into(),
            field: Some(field.into()),
            cause: None,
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
        };
        let mut res = (self.status, Json(body)).into_response();
        if self.status == StatusCode::UNAUTHORIZED {
            res.headers_mut().insert(
                axum::http::header::WWW_AUTHENTICATE,
                axum::http::HeaderValue::from_static("Bearer"),
            );
        }
        res
    }
}
