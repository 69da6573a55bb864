//! The `granlat` binary: parse the command line, run, report errors as one line. The
//! command line (`cli`) and the benchmarks (`bench`, which spawn Python, LAMMPS and
//! mpirun for side-by-side figures) live here, outside the library.

mod bench;
mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    // A reader that closes the pipe early (`granlat plan S | head -2`) ends the process
    // the way it ends any Unix tool, instead of a panic on the next print.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to the default before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("granlat: error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
