//! SIGINT, SIGTERM and SIGHUP: the temporary files of the outputs being staged are removed,
//! then the process exits with 128 + the signal number (130, 143, 129), the status a shell gives
//! a command it interrupted.
//!
//! The handler runs on a thread of its own (signal-hook's iterator), not in the asynchronous
//! signal context, so it may take the lock of fdi-io's registry of temporary files
//! ([`fdi_io::remove_temp_files`]). A file already renamed into place stays; an interrupted
//! commit can therefore leave some outputs of the run new and others old, which the exit status
//! tells. What no handler can catch (SIGKILL, a power cut) a later run into the same directory
//! tidies up: fdi-io removes the temporary files of dead processes it finds there.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// Installs the handler; without it (the thread or the handler could not be set up) a signal
/// keeps its default action, and the stale temporary files are removed by a later run.
pub(crate) fn install() {
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    let _ = std::thread::Builder::new().name("signals".into()).spawn(move || {
        if let Some(signal) = signals.forever().next() {
            fdi_io::remove_temp_files();
            // `main` cannot return from here: the work it is doing is abandoned. signal-hook's
            // `exit` is `_exit`: no destructor of another thread runs, and stdout has been
            // flushed after every write (`output.rs`).
            signal_hook::low_level::exit(128 + signal);
        }
    });
}
