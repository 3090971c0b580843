//! The `chaoslab` binary: parses the command line and hands over to [`chaoslab::cli`].

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = chaoslab::cli::Cli::parse();
    match chaoslab::cli::main_with(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
