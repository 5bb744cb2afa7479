//! Progress reporting and cancellation. The C API's callback returns false to cancel; the core
//! sees it as a `Progress` that turns a cancel into `ErrorKind::Cancelled` at the next report.
//! Reports are made between bounded steps (one linear solve, one component), so a cancel takes
//! effect within the time of one such step.

use crate::error::{Error, Result};

/// The caller's callback: the fraction done and the stage's name; false cancels.
type Callback<'a> = &'a mut dyn FnMut(f32, &str) -> bool;

/// Maps the fraction of one stage of work onto the caller's [start, end] interval.
pub struct Progress<'a> {
    callback: Option<Callback<'a>>,
    start: f32,
    end: f32,
}

impl<'a> Progress<'a> {
    pub fn none() -> Progress<'static> {
        Progress {
            callback: None,
            start: 0.0,
            end: 1.0,
        }
    }

    pub fn new(callback: &'a mut dyn FnMut(f32, &str) -> bool) -> Self {
        Progress {
            callback: Some(callback),
            start: 0.0,
            end: 1.0,
        }
    }

    /// Reports `fraction` of the current interval; a false from the callback cancels.
    pub fn report(&mut self, fraction: f32, stage: &str) -> Result<()> {
        let f = self.start + (self.end - self.start) * fraction.clamp(0.0, 1.0);
        let carry_on = match self.callback.as_mut() {
            Some(cb) => cb(f, stage),
            None => true,
        };
        if carry_on {
            Ok(())
        } else {
            Err(Error::cancelled(stage))
        }
    }

    /// Runs `work` with reports mapped into [a, b] of the current interval.
    pub fn within<T>(
        &mut self,
        a: f32,
        b: f32,
        work: impl FnOnce(&mut Self) -> Result<T>,
    ) -> Result<T> {
        let (s, e) = (self.start, self.end);
        self.start = s + (e - s) * a;
        self.end = s + (e - s) * b;
        let out = work(self);
        self.start = s;
        self.end = e;
        out
    }
}
