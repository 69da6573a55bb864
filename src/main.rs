//! The `granlat` binary: parse the command line, run, report errors as one line. The
//! command line (`cli`) and the benchmarks (`bench`, which spawn Python, LAMMPS and
//! mpirun for side-by-side figures) live here, outside the library.

mod bench;
mod cli;

fn main() -> std::process::ExitCode {
    // A reader that closes the pipe early (`granlat plan S | head -2`) ends the process
    // the way it ends any Unix tool, instead of a panic on the next print.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to the default before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    #[cfg(unix)]
    signal_guard();
    fault_injection();
    if let Err(e) = granlat::simd::requested() {
        eprintln!("granlat: error: {e}");
        return std::process::ExitCode::FAILURE;
    }
    let cli = match cli::parse() {
        Ok(cli) => cli,
        Err(e) => return cli::refuse_arguments(e),
    };
    match cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("granlat: error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// SIGINT and SIGTERM: undo the writes in flight (`granlat::io::clean_up_in_flight`:
/// no temporary left, no folder half replaced) and exit with 128 + the signal number.
/// The signals are blocked in this thread before any other starts (threads inherit the
/// mask), and one thread waits for them with `sigwait`, so the clean-up runs as ordinary
/// code, not in a signal handler.
#[cfg(unix)]
fn signal_guard() {
    // SAFETY: sigset operations on a local set, and pthread_sigmask on the calling
    // thread before any other thread exists.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        set
    };
    let spawned = std::thread::Builder::new()
        .name("signal-guard".into())
        .spawn(move || {
            let mut sig: libc::c_int = 0;
            // SAFETY: waiting on a valid, initialized set.
            if unsafe { libc::sigwait(&set, &mut sig) } != 0 {
                return;
            }
            let undone = granlat::io::clean_up_in_flight();
            let name = if sig == libc::SIGINT { "SIGINT" } else { "SIGTERM" };
            eprintln!(
                "granlat: interrupted ({name}): {undone} write(s) in flight undone; every output file holds its previous or its new contents"
            );
            std::process::exit(128 + sig);
        });
    if spawned.is_err() {
        // No guard thread: restore the default dispositions by unblocking.
        // SAFETY: as above.
        unsafe {
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        }
    }
}

/// The tests' fault injection, from the environment: `GRANLAT_TEST_WRITE_PAUSE_MS` holds
/// every atomic write that long before its rename (the signal tests interrupt one);
/// `GRANLAT_TEST_DEM_FAIL_AT_STEP` (read by `granlat dem`, cli/dem.rs) makes a DEM run
/// fail as unstable at that step.
fn fault_injection() {
    let number = |key: &str| std::env::var(key).ok().and_then(|v| v.parse::<u64>().ok());
    if let Some(ms) = number("GRANLAT_TEST_WRITE_PAUSE_MS") {
        granlat::io::set_write_pause(ms);
    }
}
