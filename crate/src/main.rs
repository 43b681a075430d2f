//! The native `trustaware` command: `plan`, `simulate`, `pilot` (and, natively, the collector).
//! Everything here is I/O around the pure library; it is not built for wasm32.

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
