#![cfg(not(target_arch = "wasm32"))]
//! The collector on loopback: the API contract, bad inputs, concurrency, a SIGKILL fault test
//! and the export against the real binary (`trustaware serve`); abandonment, reassignment and
//! timestamps against the library's app served in-process on a manual clock
//! ([`support::InProcess`]), so they need no sleeps.

mod admin;
mod attacks;
mod bad_inputs;
mod codebook;
mod concurrency;
mod contract;
mod export;
mod fault;
mod ownership;
mod replay;
mod support;
