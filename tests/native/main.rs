//! Scenario tests of the model against independent references (natively).
//! Each test names its reference and tolerance.
#![cfg(not(target_arch = "wasm32"))]

mod analyze;
mod analyze_html;
mod check;
mod cli;
mod estimate_reference;
mod findings;
mod fit;
mod pilot;
mod planner_reference;
mod power;
mod prereg;
mod sampling;
mod stability;
mod support;
