//! Generates the Rust side of `modelDescription/modelDescription.xml` (value references, the
//! variable table, capability flags, the `Inputs`/`Outputs` structs and the complete start
//! literal of `physics::Parameters`) with `fmi-codegen`, which also checks the XML.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    // FMPy unloads the library at fmi2FreeInstance; keeping it mapped avoids crashes from Rust's
    // thread-local destructors running after dlclose (rust-lang/rust #59629).
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    fmi_codegen::Config::new("modelDescription/modelDescription.xml")
        .parameters("crate::physics::Parameters")
        .write("model_description.rs");
}
