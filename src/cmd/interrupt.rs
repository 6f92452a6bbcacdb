//! Clean stops on SIGINT and SIGTERM, owned by the binary (the library never
//! installs handlers or exits). Commands that can stop cleanly (the render
//! loop) call [`cooperate`] and hand the loop the flag it returns: the
//! handler then only raises that flag, the loop checks it between frames,
//! lets the frames in flight finish and be written whole, and returns, so no
//! half-written file is left under a final name and a resumed render can
//! complete the job. Everywhere else a signal ends the process at once with
//! exit code 130 (outputs are written under temporary names, so nothing
//! unfinished looks finished).

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static COOPERATIVE: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once; later calls do nothing).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if COOPERATIVE.load(Ordering::SeqCst) {
            STOP.store(true, Ordering::SeqCst);
        } else {
            // `_exit`, not `process::exit`: the main thread may be inside
            // the Vulkan driver (compiling pipelines, drawing), and running
            // the C library's exit handlers and the driver's destructors
            // under it can crash, which ends the process by a signal
            // instead of with 130. Nothing is lost that a stop should keep:
            // outputs are written under temporary names.
            // SAFETY: `_exit` takes no pointers and never returns.
            unsafe { libc::_exit(130) }
        }
    });
}

/// From now on a signal asks for a clean stop instead of ending the
/// process: the flag it raises, for the render loop to watch.
pub fn cooperate() -> &'static AtomicBool {
    COOPERATIVE.store(true, Ordering::SeqCst);
    &STOP
}
