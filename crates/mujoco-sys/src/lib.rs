//! Raw FFI bindings to MuJoCo 2.2.2 as packaged by Debian (`libmujoco-dev`).
//!
//! Generated at build time by bindgen from `<mujoco/mujoco.h>`; everything matching `mj.*`
//! plus the `mju_user_error` / `mju_user_warning` handler globals. All functions use the
//! `"C-unwind"` ABI so that a Rust panic raised inside an error handler may unwind through
//! MuJoCo's frames to a `catch_unwind` in the safe wrapper (crate `mujoco`).
//!
//! Enums are generated as plain integer constants (`mjtObj`, `mjOBJ_BODY`, ...).
//! Bindgen's layout tests are kept. Bindgen 0.72 emits them as compile-time assertions
//! (`const _: () = { ["Size of mjModel_"][size_of::<mjModel_>() - 3280]; ... }`), so every
//! build — `cargo test -p mujoco-sys` included — fails if the size, alignment or a field
//! offset of a generated struct differs from what clang computed from the C headers; the
//! unit test `layout_checks_are_compiled_in` checks that they are there.
//!
//! Everything here is `unsafe`; use the `mujoco` crate instead.

#![allow(non_upper_case_globals, non_camel_case_types, non_snake_case)]
#![allow(clippy::all, rustdoc::all, missing_docs, missing_debug_implementations)]
// Generated code: bindgen writes no SAFETY comments.
#![allow(clippy::undocumented_unsafe_blocks)]
#![allow(unsafe_op_in_unsafe_fn)]
// An FFI crate: generated `extern` declarations and layout checks are unsafe code by nature.
#![allow(unsafe_code)]

include!(concat!(env!("OUT_DIR"), "/bindings.rs"));

/// The MuJoCo version these bindings were generated from (`mjVERSION_HEADER`, 222 = 2.2.2).
///
/// Bindgen also emits `mjVERSION_HEADER` itself (as `u32`); this is the same value typed like
/// the return value of [`mj_version`].
pub const MJ_VERSION_HEADER: i32 = mjVERSION_HEADER as i32;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_version_is_2_2_2() {
        assert_eq!(mjVERSION_HEADER, 222);
    }

    #[test]
    fn library_version_matches_header() {
        // SAFETY: mj_version takes no arguments and only returns a constant.
        let v = unsafe { mj_version() };
        assert_eq!(
            v, MJ_VERSION_HEADER,
            "libmujoco {v} vs header {MJ_VERSION_HEADER}"
        );
    }

    #[test]
    fn layout_checks_are_compiled_in() {
        let n: usize = env!("MUJOCO_SYS_LAYOUT_CHECKS").parse().unwrap();
        // mjModel alone has ~250 fields; 2.2.2's headers yield ~960 checks.
        assert!(n > 500, "only {n} bindgen layout assertions generated");
    }

    #[test]
    fn struct_sizes_match_mujoco_2_2_2() {
        // Sanity beyond bindgen's own layout tests: the VFS is ~2 MB and mjContact has H[36].
        assert_eq!(
            std::mem::size_of::<mjVFS>(),
            4 + (mjMAXVFS * mjMAXVFSNAME) as usize + 4 * mjMAXVFS as usize + 4 /*pad*/
                + 8 * mjMAXVFS as usize
        );
        let c = mjContact::default();
        assert_eq!(c.H.len(), 36);
        assert_eq!(c.frame.len(), 9);
    }
}
