//! Generates the Rust side of the minimal model's `modelDescription.xml` with `fmi-codegen`.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    fmi_codegen::Config::new("modelDescription/modelDescription.xml").write("model_description.rs");
}
