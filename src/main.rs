//! The `granlat` binary: parse the command line, run, report errors as one line. The
//! command line (`cli`) and the benchmarks (`bench`, which spawn Python, LAMMPS and
//! mpirun for side-by-side figures) live here, outside the library.

mod bench;
mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("granlat: error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
