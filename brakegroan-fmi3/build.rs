fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    // As for the FMI 2.0 library: importers unload it at fmi3FreeInstance, and Rust's
    // thread-local destructors must not run after dlclose (rust-lang/rust #59629).
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
}
