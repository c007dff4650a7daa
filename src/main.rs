//! The `modelsight` binary: parse arguments, call the library, print.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    cli::run(cli::Cli::parse())
}
