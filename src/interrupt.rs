//! Clean stops on SIGINT and SIGTERM: the handler only raises a flag; long
//! loops (rendering) check it between frames, let the frames already in
//! flight finish and be written whole, and return, so no half-written file
//! is left under a final name and `--resume` can complete the job.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the handler (once; later calls do nothing).
pub fn install() {
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}
