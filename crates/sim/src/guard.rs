//! The guard around rapier's step: a panic inside the physics engine (an assertion on a NaN
//! deep in its solver, say) becomes an error the run can report, instead of ending the process.
//!
//! `catch_unwind` stops the unwinding; the panic hook would still print "thread … panicked" and
//! a backtrace hint on stderr. While a guarded closure runs on a thread, the hook this module
//! installs (once, in front of whatever hook was there) keeps the message and its place instead
//! of printing them; every other panic goes to the previous hook unchanged.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Whether this thread is inside [`guarded`].
    static GUARDED: Cell<bool> = const { Cell::new(false) };
    /// What the hook saw of the last guarded panic: its message and where it was raised.
    static CAUGHT: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

fn install_hook() {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if GUARDED.with(Cell::get) {
                let message = payload_message(info.payload());
                let place = info
                    .location()
                    .map(|l| format!(" (at {}:{})", l.file(), l.line()))
                    .unwrap_or_default();
                CAUGHT.with(|c| *c.borrow_mut() = Some(format!("{message}{place}")));
            } else {
                previous(info);
            }
        }));
    });
}

fn payload_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

/// Runs `f`; a panic inside it is returned as its message (with the source place), silently.
///
/// Whatever `f` was mutating may be half-updated after a panic: the caller must treat it as
/// lost (the simulator refuses to step again).
pub(crate) fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    install_hook();
    let outer = GUARDED.with(|g| g.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    GUARDED.with(|g| g.set(outer));
    result.map_err(|payload| {
        CAUGHT
            .with(|c| c.borrow_mut().take())
            .unwrap_or_else(|| payload_message(&*payload))
    })
}

#[cfg(test)]
mod tests {
    use super::guarded;

    #[test]
    fn a_panic_inside_becomes_its_message_and_place() {
        let err = guarded(|| -> u32 { panic!("clamp with NaN") }).unwrap_err();
        assert!(err.starts_with("clamp with NaN (at "), "{err}");
        assert!(err.contains("guard.rs:"), "{err}");
    }

    #[test]
    fn a_value_passes_through() {
        assert_eq!(guarded(|| 42), Ok(42));
    }

    #[test]
    fn panics_outside_still_reach_the_previous_hook_as_panics() {
        let _ = guarded(|| ());
        // Outside the guard a panic unwinds as ever (the test harness's catch sees it).
        let outside = std::panic::catch_unwind(|| panic!("outside"));
        assert!(outside.is_err());
    }
}
