//! The `granlat` binary: parse the command line, run, report errors as one line.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = granlat::cli::Cli::parse();
    match granlat::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("granlat: error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
