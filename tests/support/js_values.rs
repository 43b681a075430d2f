//! Values between serde_json and JS for the browser suites (tests/browser/): what a page passes
//! in and stores, and an error's message.

use js_sys::{JSON, Reflect};
use serde_json::Value;
use wasm_bindgen::JsValue;

/// A serde_json value as the JS object a page would pass.
pub fn js(v: &Value) -> JsValue {
    JSON::parse(&v.to_string()).unwrap()
}

/// A JS value back as serde_json, through `JSON.stringify` as a page would store it.
pub fn rs(v: &JsValue) -> Value {
    serde_json::from_str(&String::from(JSON::stringify(v).unwrap())).unwrap()
}

/// A JS `Error`'s message.
pub fn message(e: JsValue) -> String {
    Reflect::get(&e, &"message".into())
        .unwrap()
        .as_string()
        .unwrap()
}
