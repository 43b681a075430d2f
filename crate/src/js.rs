//! The JavaScript conversions both wasm modules share (the study module, [`crate::wasm`], and
//! the analysis module, [`crate::wasm_analysis`]): JS values in with the path of a bad field,
//! JS values out, and errors as JS `Error`s carrying the field. Compiled only for wasm32.

use crate::error::{FieldError, deserialize_at};
use serde::Serialize;
use serde::de::DeserializeOwned;
use wasm_bindgen::prelude::*;

/// A JS `Error` with `message` and a `field` property: the dotted path of the offending input
/// field (`agent.kappa`, `mission.num_sites`), or `""` when the error is not about one field.
/// Every error the module throws is one of these, so a page reads `e.field` instead of parsing
/// the message.
pub(crate) fn js_error(field: &str, message: &str) -> JsValue {
    js_error_with_reason(field, message, message)
}

/// [`js_error`] with a `reason` property besides: what is wrong, without the field's name
/// (for a list of problems that shows the field in a column of its own).
pub(crate) fn js_error_with_reason(field: &str, reason: &str, message: &str) -> JsValue {
    let e = js_sys::Error::new(message);
    // Setting a property on a fresh Error cannot fail.
    let _ = js_sys::Reflect::set(&e, &"field".into(), &field.into());
    let _ = js_sys::Reflect::set(&e, &"reason".into(), &reason.into());
    e.into()
}

/// An error that is not about one input field.
pub(crate) fn plain_error(message: &str) -> JsValue {
    js_error("", message)
}

/// Converts any error into a JS `Error` carrying its message (`field` empty).
pub(crate) fn into_error(e: impl std::fmt::Display) -> JsValue {
    plain_error(&e.to_string())
}

/// A [`FieldError`] as a JS `Error`, its field nested under `prefix`.
pub(crate) fn field_error(e: FieldError, prefix: &str) -> JsValue {
    let e = e.within(prefix);
    js_error_with_reason(&e.field, &e.reason, &e.message())
}

/// Deserializes a JS value, naming the path of the offending field (`costs.health`) on error.
///
/// `serde_wasm_bindgen` reads only the fields a struct declares, so `deny_unknown_fields` does
/// not catch a misspelt key there; [`unknown_key`] does, by comparing the input's keys with
/// those of the value re-serialized.
pub(crate) fn from_js<T: DeserializeOwned + Serialize>(
    what: &str,
    value: JsValue,
) -> Result<T, JsValue> {
    let de = serde_wasm_bindgen::Deserializer::from(value.clone());
    let parsed: T = deserialize_at(de, "").map_err(|mut e| {
        // serde_wasm_bindgen's errors are JS errors, whose text starts "Error: ".
        if let Some(rest) = e.reason.strip_prefix("Error: ") {
            e.reason = rest.to_string();
        }
        if e.field.is_empty() {
            js_error("", &format!("invalid {what}: {}", e.reason))
        } else {
            js_error_with_reason(
                &e.field,
                &e.reason,
                &format!("invalid {what} field `{}`: {}", e.field, e.reason),
            )
        }
    })?;
    if let Some(path) = unknown_key(&value, &to_js(&parsed)?, "") {
        return Err(js_error_with_reason(
            &path,
            "unknown field",
            &format!("invalid {what}: unknown field `{path}`"),
        ));
    }
    Ok(parsed)
}

/// The path of the first key of `input` (an object, recursively) that `canonical` lacks.
/// Keys whose value is `null` or `undefined` are ignored (they mean "absent").
fn unknown_key(input: &JsValue, canonical: &JsValue, path: &str) -> Option<String> {
    if js_sys::Array::is_array(input) && js_sys::Array::is_array(canonical) {
        let (a, b) = (js_sys::Array::from(input), js_sys::Array::from(canonical));
        return (0..a.length().min(b.length()))
            .find_map(|i| unknown_key(&a.get(i), &b.get(i), &format!("{path}[{i}]")));
    }
    if !input.is_object() || js_sys::Array::is_array(input) || !canonical.is_object() {
        return None;
    }
    let input_obj: &js_sys::Object = input.unchecked_ref();
    for key in js_sys::Object::keys(input_obj).iter() {
        let v = js_sys::Reflect::get(input, &key).unwrap_or(JsValue::UNDEFINED);
        if v.is_null() || v.is_undefined() {
            continue;
        }
        let name = key.as_string().unwrap_or_default();
        let child = if path.is_empty() {
            name.clone()
        } else {
            format!("{path}.{name}")
        };
        if !js_sys::Reflect::has(canonical, &key).unwrap_or(false) {
            return Some(child);
        }
        let c = js_sys::Reflect::get(canonical, &key).unwrap_or(JsValue::UNDEFINED);
        if let Some(p) = unknown_key(&v, &c, &child) {
            return Some(p);
        }
    }
    None
}

pub(crate) fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsValue> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(into_error)
}

/// A seed from JS: a non-negative integer below 2^53.
pub(crate) fn seed(value: f64) -> Result<u64, JsValue> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 9_007_199_254_740_992.0
    {
        Ok(value as u64)
    } else {
        Err(plain_error(&format!(
            "seed must be an integer in [0, 2^53), got {value}"
        )))
    }
}
