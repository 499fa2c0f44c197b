//! Stopping long computations: a flag the caller may set (Python's Ctrl-C, a CLI signal
//! handler), which metrics, renders and generators poll between blocks of work and answer with
//! [`crate::Error::Cancelled`].

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};

/// A cancellation flag shared between a computation and whoever may stop it.
#[derive(Debug, Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    /// A token that is not cancelled.
    pub const fn new() -> Self {
        Cancel(AtomicBool::new(false))
    }
    /// Asks the computation to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// Whether [`Cancel::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
    /// `Err(Error::Cancelled)` once cancelled.
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// A token nobody cancels, for callers that do not need one.
pub static NEVER: Cancel = Cancel::new();
