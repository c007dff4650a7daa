//! The `modelsight` binary: parse arguments, call the library, print.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so `modelsight ... | head` would panic on the
    // first write after `head` exits; restore the default: end quietly.
    #[cfg(unix)]
    // SAFETY: setting a signal disposition to SIG_DFL before any threads start.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    cli::run(cli::Cli::parse())
}
