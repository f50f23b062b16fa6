//! MuJoCo's global error and warning handlers.
//!
//! Without handlers MuJoCo 2.2.2's `mju_error` writes `MUJOCO_LOG.TXT` into the working
//! directory, prints, waits on stdin (`getchar`) and calls `exit(1)`; `mju_warning` writes the
//! log file and prints. [`install_handlers`] replaces both, once per process:
//!
//! * errors: 2.2.2's `mju_error` *continues executing* after a user handler returns, so ours
//!   never returns. It raises a Rust panic with a private payload ([`MujocoFatal`]), which
//!   unwinds through MuJoCo's frames (every binding uses the `"C-unwind"` ABI) to the
//!   [`catch_fatal`] wrapping each FFI call that can reach `mju_error`; there it becomes
//!   [`Error::Fatal`]. A panic hook stays silent for this payload.
//! * warnings: `mju_user_warning` receives the already formatted message (2.2.2 formats
//!   `mju_warning_i`/`_s` into a 1000-byte buffer first); it is appended to a bounded global
//!   log read by [`take_warnings`]. The library never prints.
//!
//! Note: during model *compilation* (inside `mj_loadXML`) MuJoCo installs its own
//! thread-local handlers that take precedence over ours and turn errors into a load error.

use std::collections::VecDeque;
use std::ffi::{c_char, CStr};
use std::panic::{self, AssertUnwindSafe};
use std::sync::{Mutex, Once};

use crate::Error;

/// Most warnings kept by the global log; older ones are dropped first.
pub const MAX_WARNINGS: usize = 256;

/// Panic payload raised by the `mju_user_error` handler. Private so no one else can raise
/// or catch it by type.
struct MujocoFatal(String);

static INSTALL: Once = Once::new();
static WARNINGS: Mutex<VecDeque<String>> = Mutex::new(VecDeque::new());

/// Copies a C message into an owned `String` (lossy on invalid UTF-8).
///
/// # Safety
/// `msg` is null or points to a NUL-terminated string valid for the duration of the call.
unsafe fn message(msg: *const c_char) -> String {
    if msg.is_null() {
        return String::from("(no message)");
    }
    // SAFETY: non-null and NUL-terminated per this function's contract (MuJoCo passes a
    // stack buffer or a string literal that lives for the duration of the call).
    unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned()
}

/// `mju_user_error`: never returns; unwinds to the nearest [`catch_fatal`].
unsafe extern "C-unwind" fn on_error(msg: *const c_char) {
    // SAFETY: MuJoCo passes a NUL-terminated message (or we handle null).
    let text = unsafe { message(msg) };
    panic::panic_any(MujocoFatal(text));
}

/// `mju_user_warning`: records the message; must not unwind.
unsafe extern "C-unwind" fn on_warning(msg: *const c_char) {
    // SAFETY: MuJoCo passes a NUL-terminated message (or we handle null).
    let text = unsafe { message(msg) };
    let mut log = WARNINGS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if log.len() == MAX_WARNINGS {
        log.pop_front();
    }
    log.push_back(text);
}

/// Installs MuJoCo's error/warning handlers and the silencing panic hook, once per process.
///
/// Called automatically by [`crate::Model`] loading and [`crate::Data::new`]; calling it again
/// is cheap and does nothing. If the application later replaces the panic hook with
/// [`std::panic::set_hook`] without chaining, MuJoCo fatal errors are still returned as
/// [`Error::Fatal`] but the replacement hook may print them.
pub fn install_handlers() {
    INSTALL.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if info.payload().is::<MujocoFatal>() {
                return;
            }
            previous(info);
        }));
        // SAFETY: writing the two global function pointers MuJoCo reads before printing;
        // done exactly once under `Once`, before any of our FFI calls that could read them.
        // The handlers have the exact C signature `void (*)(const char*)`.
        unsafe {
            mujoco_sys::mju_user_error = Some(on_error);
            mujoco_sys::mju_user_warning = Some(on_warning);
        }
    });
}

/// Removes and returns all warnings MuJoCo has reported so far (oldest first, at most
/// [`MAX_WARNINGS`]), from every thread.
pub fn take_warnings() -> Vec<String> {
    let mut log = WARNINGS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    log.drain(..).collect()
}

/// Runs `f` (an FFI call that may reach `mju_error`) and turns a MuJoCo fatal error into
/// [`Error::Fatal`]. Other panics are re-raised unchanged.
pub(crate) fn catch_fatal<R>(f: impl FnOnce() -> R) -> Result<R, Error> {
    install_handlers();
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => Ok(r),
        Err(payload) => match payload.downcast::<MujocoFatal>() {
            Ok(fatal) => Err(Error::Fatal { message: fatal.0 }),
            Err(other) => panic::resume_unwind(other),
        },
    }
}
