//! Ctrl-C (SIGINT) handling.
//!
//! [`install`] sets a handler (through the `ctrlc` crate: no `unsafe` here) that sets
//! [`flag`]. While the command is in its cooperative phase ([`set_cooperative`]: rendering and
//! writing the outputs) the flag is all the handler does: the render skips the tiles not yet
//! started, an [`AtomicFile`](crate::atomic::AtomicFile) refuses further writes and its commit,
//! and `main` exits with [`EXIT_STATUS`]. Before that phase (loading the scene, building the
//! accelerator: nothing of ours is on disk yet), and on a second Ctrl-C at any time, the handler
//! removes the registered temporary files itself and exits with [`EXIT_STATUS`] at once.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The exit status of an interrupted command (128 + SIGINT, as shells report it).
pub const EXIT_STATUS: u8 = 130;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

struct State {
    /// The main thread polls [`INTERRUPTED`] and cleans up itself.
    cooperative: bool,
    /// Temporary files that exist now and must not outlive the process.
    temps: Vec<PathBuf>,
}

static STATE: Mutex<State> = Mutex::new(State {
    cooperative: false,
    temps: Vec::new(),
});

fn state() -> MutexGuard<'static, State> {
    STATE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Installs the Ctrl-C handler (once per process).
pub fn install() -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(on_interrupt)
}

fn on_interrupt() {
    let again = INTERRUPTED.swap(true, Ordering::SeqCst);
    // Holding the lock until the process ends: no temporary file is created or renamed after
    // the ones listed are removed.
    let st = state();
    if again || !st.cooperative {
        for p in &st.temps {
            let _ = std::fs::remove_file(p);
        }
        if again {
            eprintln!("interrupted again: stopped at once, no output written");
        } else {
            eprintln!("interrupted before rendering: no output written");
        }
        std::process::exit(i32::from(EXIT_STATUS));
    }
}

/// The flag the handler sets (what `shade::render` polls through `Control::cancel`).
pub fn flag() -> &'static AtomicBool {
    &INTERRUPTED
}

/// True once Ctrl-C was pressed.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// From now on, the main thread reacts to the flag itself (see the module documentation).
pub fn set_cooperative(on: bool) {
    state().cooperative = on;
}

/// Runs `f` on the list of registered temporary files, holding the lock the handler takes: what
/// `f` creates, renames or removes is consistent with the list when the handler looks at it.
pub fn with_temps<R>(f: impl FnOnce(&mut Vec<PathBuf>) -> R) -> R {
    f(&mut state().temps)
}

/// The error an interrupted write or commit returns.
pub fn error() -> std::io::Error {
    std::io::Error::other("interrupted")
}
