//! JSON in: typed parsing that names the offending field's path (through
//! [`crate::error::deserialize_at`], the one path-to-field helper).

use axum::http::StatusCode;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::error::ApiError;
use crate::error::deserialize_at;

/// Parses a request body: 400 if it is not JSON, 422 naming the field if it does not fit `T`.
pub fn from_body<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let value: Value = serde_json::from_slice(bytes)
        .map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, format!("malformed JSON: {e}")))?;
    // serde would read a struct from an array too; every body of this API is an object.
    if !value.is_object() {
        return Err(ApiError::field(
            StatusCode::UNPROCESSABLE_ENTITY,
            String::new(),
            "the body must be a JSON object".to_string(),
        ));
    }
    from_value(&value, "")
}

/// Parses a JSON value already in hand into `T`; the field is nested under `prefix`.
pub fn from_value<T: DeserializeOwned>(value: &Value, prefix: &str) -> Result<T, ApiError> {
    deserialize_at(value, prefix).map_err(ApiError::unprocessable)
}
