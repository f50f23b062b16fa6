//! Generates raw bindings to Debian's MuJoCo 2.2.2 (`libmujoco-dev`) with bindgen.
//!
//! `MUJOCO_INCLUDE_DIR` (the directory holding `mujoco/mujoco.h`) and `MUJOCO_LIB_DIR` (the
//! directory holding `libmujoco.so`) point it at another MuJoCo 2.2.2 install; Debian's paths
//! are the defaults. Fails with an actionable message when the headers or libclang are missing.

use std::env;
use std::path::{Path, PathBuf};

/// Where Debian's `libmujoco-dev` puts things (overridable, see the module doc).
const DEFAULT_INCLUDE_DIR: &str = "/usr/include";
const DEFAULT_LIB_DIR: &str = "/usr/lib/x86_64-linux-gnu";
const INSTALL_HINT: &str = "apt-get install -y libmujoco-dev libclang-dev";

fn fail(msg: &str) -> ! {
    // `cargo:warning` shows even when the panic message is truncated.
    println!("cargo:warning=mujoco-sys: {msg}");
    panic!("\n\nmujoco-sys: {msg}\n\n");
}

fn main() {
    println!("cargo:rerun-if-changed=wrapper.h");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=LIBCLANG_PATH");
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");
    let dir = |var: &str, default: &str| env::var(var).unwrap_or_else(|_| default.to_owned());
    let include_dir = dir("MUJOCO_INCLUDE_DIR", DEFAULT_INCLUDE_DIR);
    let lib_dir = dir("MUJOCO_LIB_DIR", DEFAULT_LIB_DIR);
    let header = Path::new(&include_dir).join("mujoco/mujoco.h");
    let header = header.display();
    println!("cargo:rerun-if-changed={header}");

    if !Path::new(&include_dir).join("mujoco/mujoco.h").is_file() {
        fail(&format!(
            "MuJoCo header {header} not found. Install MuJoCo 2.2.2 with `{INSTALL_HINT}`, or \
             set MUJOCO_INCLUDE_DIR to the directory holding mujoco/mujoco.h."
        ));
    }

    println!("cargo:rustc-link-search=native={lib_dir}");
    println!("cargo:rustc-link-lib=dylib=mujoco");
    // Exposed to dependents as DEP_MUJOCO_INCLUDE (the crate has `links = "mujoco"`).
    println!("cargo:include={include_dir}");

    // bindgen panics (instead of returning Err) when libclang cannot be loaded; turn
    // both failure modes into one clear message.
    let generated = std::panic::catch_unwind(|| {
        bindgen::Builder::default()
            .header("wrapper.h")
            .clang_arg(format!("-I{include_dir}"))
            .allowlist_function("mj.*")
            .allowlist_type("mj.*")
            .allowlist_var("mj.*")
            .allowlist_var("mju_user_error")
            .allowlist_var("mju_user_warning")
            // Our error handler unwinds (panics) through MuJoCo's frames.
            .override_abi(bindgen::Abi::CUnwind, ".*")
            .default_enum_style(bindgen::EnumVariation::Consts)
            .prepend_enum_name(false)
            .layout_tests(true)
            .derive_default(true)
            .derive_debug(false)
            .generate_comments(true)
            .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()))
            .generate()
    });
    let bindings = match generated {
        Ok(Ok(b)) => b,
        Ok(Err(e)) => fail(&format!(
            "bindgen failed on {header}: {e}. Make sure libclang and the MuJoCo 2.2.2 headers \
             are installed: `{INSTALL_HINT}` (set LIBCLANG_PATH if libclang is elsewhere)."
        )),
        Err(_) => fail(&format!(
            "bindgen could not run (libclang missing?). Install it with `{INSTALL_HINT}` \
             (set LIBCLANG_PATH if libclang is elsewhere)."
        )),
    };

    // bindgen 0.72 emits its layout tests as compile-time assertions (`const _: () = ...`)
    // rather than `#[test]`s; count them so a unit test can check they are present.
    let code = bindings.to_string();
    let layout_checks = code.matches("[\"Size of ").count()
        + code.matches("[\"Alignment of ").count()
        + code.matches("[\"Offset of field: ").count();
    println!("cargo:rustc-env=MUJOCO_SYS_LAYOUT_CHECKS={layout_checks}");

    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    if let Err(e) = std::fs::write(out.join("bindings.rs"), code) {
        fail(&format!("could not write bindings to OUT_DIR: {e}"));
    }
}
