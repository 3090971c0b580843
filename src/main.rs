//! The `chaoslab` binary: parses the command line and hands over to [`chaoslab::cli`].

use clap::Parser;

fn main() -> std::process::ExitCode {
    // `println!` panics when standard output cannot be written (a full disk, `/dev/full`, a
    // closed pipe): an output failure, not a bug, so it ends as one line and exit code 1. Every
    // other panic keeps the default report.
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(reason) = message.strip_prefix("failed printing to stdout: ") {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "error: cannot write to standard output: {reason}"
            );
            std::process::exit(1);
        }
        if message.starts_with("failed printing to stderr") {
            std::process::exit(1);
        }
        default(info);
    }));
    let cli = chaoslab::cli::Cli::parse();
    match chaoslab::cli::main_with(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // A name or line from a file may carry a terminal's escape sequences: shown as
            // escapes, never sent to the terminal (issue 32). Line breaks stay.
            let text = format!("{e:#}");
            let shown: String = text
                .chars()
                .flat_map(|c| {
                    if c.is_control() && c != '\n' {
                        c.escape_default().collect::<Vec<_>>()
                    } else {
                        vec![c]
                    }
                })
                .collect();
            eprintln!("error: {shown}");
            std::process::ExitCode::FAILURE
        }
    }
}
