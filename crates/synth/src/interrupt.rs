//! Asking a long computation on another thread to give up: a caller that
//! cannot wait (a Python user pressing Ctrl-C while synthesis runs in a
//! worker thread) sets a flag, and every fixpoint pass of the solver, and
//! every phase of repair, looks at the flag of the thread it runs on.
//!
//! A thread-local flag rather than an option threaded through every
//! configuration struct: the computations that must stop (synthesis,
//! repair's realizability checks, a run's recoveries) are nested several
//! crates deep, and each already checks a deadline at exactly the points
//! where stopping is safe.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

thread_local! {
    static FLAG: RefCell<Option<Arc<AtomicBool>>> = const { RefCell::new(None) };
}

/// Runs `f` on this thread with `flag` as its interrupt: once the flag is
/// set (from any thread), the solver's next deadline check fails with
/// [`crate::SynthError::Interrupted`]. The flag this thread had before is
/// restored afterwards, so calls nest.
pub fn interruptible<R>(flag: Arc<AtomicBool>, f: impl FnOnce() -> R) -> R {
    let before = FLAG.with(|cell| cell.replace(Some(flag)));
    struct Restore(Option<Arc<AtomicBool>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let before = self.0.take();
            FLAG.with(|cell| *cell.borrow_mut() = before);
        }
    }
    let _restore = Restore(before);
    f()
}

/// Whether the computation on this thread has been asked to give up.
pub fn interrupted() -> bool {
    FLAG.with(|cell| cell.borrow().as_ref().is_some_and(|f| f.load(Ordering::Relaxed)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_is_seen_only_inside_and_only_once_set() {
        let flag = Arc::new(AtomicBool::new(false));
        assert!(!interrupted());
        interruptible(flag.clone(), || {
            assert!(!interrupted());
            flag.store(true, Ordering::Relaxed);
            assert!(interrupted());
        });
        assert!(!interrupted());
    }

    #[test]
    fn another_threads_flag_is_not_this_ones() {
        let flag = Arc::new(AtomicBool::new(true));
        interruptible(flag, || {
            assert!(std::thread::spawn(interrupted).join().is_ok_and(|seen| !seen));
        });
    }
}
