//! A kernel that panics (an index out of range, a `todo!()` not yet written) ends the run with a
//! fault that names the pixel, the message and where in the source it panicked, instead of
//! taking the host's threads down with it.
//!
//! The runner shades each pixel through [`shade_caught`], which catches the panic. Where it
//! happened is not part of a panic's payload, only of what the panic hook sees, so the first
//! call installs a hook (once, in front of whatever hook was there) that, on a thread shading a
//! pixel, notes the location and prints nothing; every other panic goes on to the previous hook
//! as before.

use std::cell::{Cell, RefCell};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Once;

thread_local! {
    /// Whether this thread is inside a kernel, between [`shade_caught`]'s start and end.
    static IN_KERNEL: Cell<bool> = const { Cell::new(false) };
    /// Where this thread's kernel last panicked, `file:line:column`.
    static LOCATION: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

/// A panic caught in a kernel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Caught {
    /// What the panic said (`"not yet implemented: step 04: ..."` for a `todo!`).
    pub message: String,
    /// `file:line:column`, the path as the compiler saw it (relative to the workspace for the
    /// workspace's own crates); `None` when the hook could not note it (another hook was
    /// installed after ours).
    pub location: Option<String>,
}

fn install_hook() {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_KERNEL.with(Cell::get) {
                let at = info.location().map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
                LOCATION.with(|slot| *slot.borrow_mut() = at);
            } else {
                previous(info);
            }
        }));
    });
}

/// Runs `shade`, catching a panic in it.
pub fn shade_caught(shade: impl FnOnce()) -> Result<(), Caught> {
    install_hook();
    let was = IN_KERNEL.with(|k| k.replace(true));
    let result = catch_unwind(AssertUnwindSafe(shade));
    IN_KERNEL.with(|k| k.set(was));
    result.map_err(|payload| {
        let message = if let Some(s) = payload.downcast_ref::<&str>() {
            (*s).to_string()
        } else if let Some(s) = payload.downcast_ref::<String>() {
            s.clone()
        } else {
            "a panic without a message".to_string()
        };
        Caught { message, location: LOCATION.with(|slot| slot.borrow_mut().take()) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_is_caught_with_its_message_and_place() {
        let line = line!() + 1;
        let caught = shade_caught(|| panic!("index {} out of range", 7)).unwrap_err();
        assert_eq!(caught.message, "index 7 out of range");
        let at = caught.location.expect("the hook notes where");
        assert!(
            at.starts_with(&format!("trax-sim/src/panics.rs:{line}:")) || at.contains(&format!("panics.rs:{line}:")),
            "{at}"
        );
    }

    #[test]
    fn todo_says_not_yet_implemented() {
        let caught = shade_caught(|| todo!("step 04: write the body of `f`")).unwrap_err();
        assert_eq!(caught.message, "not yet implemented: step 04: write the body of `f`");
    }

    #[test]
    fn no_panic_is_ok_and_the_flag_is_reset() {
        assert_eq!(shade_caught(|| ()), Ok(()));
        assert!(!IN_KERNEL.with(Cell::get));
    }
}
