//! JSON in: typed parsing that names the offending field's path (through
//! [`crate::error::deserialize_at`], the one path-to-field helper), after refusing what serde
//! would silently change ([`exact`]).

use std::collections::HashSet;

use axum::http::StatusCode;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::error::ApiError;
use crate::error::{FieldError, deserialize_at};

/// Parses a request body: 400 if it is not JSON, 422 naming the field if a key appears twice
/// in an object, an integer cannot be held exactly, or it does not fit `T`.
pub fn from_body<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let value: Value = serde_json::from_slice(bytes)
        .map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, format!("malformed JSON: {e}")))?;
    exact(bytes).map_err(ApiError::unprocessable)?;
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

/// Refuses, naming the path, what `serde_json` would accept but not keep as sent: a key given
/// twice in one object (it keeps the last silently) and an integer outside `i64`..`u64` (it
/// becomes a float, rounded). `text` must already be valid JSON; serde_json's nesting limit
/// (128) bounds the recursion.
pub fn exact(text: &[u8]) -> Result<(), FieldError> {
    let mut scan = Scan { b: text, i: 0 };
    scan.value(&mut String::new())
}

struct Scan<'a> {
    b: &'a [u8],
    i: usize,
}

impl Scan<'_> {
    fn peek(&mut self) -> u8 {
        while self.i < self.b.len() && self.b[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
        self.b.get(self.i).copied().unwrap_or(0)
    }

    /// Skips a string starting at the quote; returns its text with the quotes.
    fn string(&mut self) -> &[u8] {
        let start = self.i;
        self.i += 1;
        while self.i < self.b.len() {
            match self.b[self.i] {
                b'\\' => self.i += 2,
                b'"' => {
                    self.i += 1;
                    break;
                }
                _ => self.i += 1,
            }
        }
        &self.b[start..self.i.min(self.b.len())]
    }

    fn value(&mut self, path: &mut String) -> Result<(), FieldError> {
        match self.peek() {
            b'{' => {
                self.i += 1;
                let mut keys = HashSet::new();
                if self.peek() == b'}' {
                    self.i += 1;
                    return Ok(());
                }
                loop {
                    self.peek();
                    let raw = self.string();
                    let key: String = serde_json::from_slice(raw).unwrap_or_default();
                    let len = path.len();
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(&key);
                    if !keys.insert(key) {
                        return Err(FieldError::new(
                            path.as_str(),
                            "appears twice in the same object",
                        ));
                    }
                    self.peek(); // ':'
                    self.i += 1;
                    self.value(path)?;
                    path.truncate(len);
                    let next = self.peek();
                    self.i += 1;
                    if next != b',' {
                        return Ok(());
                    }
                }
            }
            b'[' => {
                self.i += 1;
                if self.peek() == b']' {
                    self.i += 1;
                    return Ok(());
                }
                for index in 0.. {
                    let len = path.len();
                    path.push_str(&format!("[{index}]"));
                    self.value(path)?;
                    path.truncate(len);
                    let next = self.peek();
                    self.i += 1;
                    if next != b',' {
                        break;
                    }
                }
                Ok(())
            }
            b'"' => {
                self.string();
                Ok(())
            }
            b'-' | b'0'..=b'9' => {
                let start = self.i;
                while self.i < self.b.len()
                    && matches!(
                        self.b[self.i],
                        b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9'
                    )
                {
                    self.i += 1;
                }
                let literal = std::str::from_utf8(&self.b[start..self.i]).unwrap_or("");
                let integer = !literal.contains(['.', 'e', 'E']);
                if integer && literal.parse::<i64>().is_err() && literal.parse::<u64>().is_err() {
                    return Err(FieldError::new(
                        path.as_str(),
                        "is an integer too large to store exactly (at most 64 bits)",
                    ));
                }
                Ok(())
            }
            _ => {
                // true, false, null
                while self.i < self.b.len() && self.b[self.i].is_ascii_alphabetic() {
                    self.i += 1;
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<(), (String, String)> {
        serde_json::from_str::<Value>(text).expect("valid JSON");
        exact(text.as_bytes()).map_err(|e| (e.field.clone(), e.message()))
    }

    #[test]
    fn a_key_twice_is_named_by_its_path() {
        assert_eq!(check(r#"{"a": 1, "a": 2}"#).unwrap_err().0, "a");
        let (field, msg) =
            check(r#"{"records": [{"seq": 0}, {"seq": 1, "data": {"x": 1, "\u0078": 2}}]}"#)
                .unwrap_err();
        assert_eq!(field, "records[1].data.x");
        assert_eq!(
            msg,
            "invalid `records[1].data.x`: appears twice in the same object"
        );
        // The same key in sibling objects is fine.
        assert!(check(r#"{"a": {"k": 1}, "b": {"k": 1}, "c": [{"k": 1}, {"k": 2}]}"#).is_ok());
    }

    #[test]
    fn integers_must_fit_64_bits_and_floats_are_left_alone() {
        assert!(check(r#"{"n": 18446744073709551615, "m": -9223372036854775808}"#).is_ok());
        assert_eq!(check(r#"{"n": 18446744073709551616}"#).unwrap_err().0, "n");
        assert_eq!(
            check(r#"{"r": [1, -9223372036854775809]}"#).unwrap_err().0,
            "r[1]"
        );
        assert!(check(r#"{"x": 1e30, "y": 123456789012345678901234.5, "z": [], "w": {}}"#).is_ok());
        assert!(check(r#"[true, false, null, "1e999999999999999999999"]"#).is_ok());
    }
}
