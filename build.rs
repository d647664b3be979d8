//! Generates the Rust side of `modelDescription/modelDescription.xml`, the single source of truth
//! for the FMU's variables: value references, types, start values, the GUID, log categories and
//! the default experiment. The generated code names Rust fields after the XML variables and builds
//! complete struct literals, so a variable on one side only is a compile error.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

const XML_PATH: &str = "modelDescription/modelDescription.xml";

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Real,
    Integer,
    Boolean,
}

#[derive(Debug)]
struct Variable {
    name: String,
    value_reference: u32,
    description: String,
    causality: String,
    variability: String,
    kind: Kind,
    start: Option<String>,
    unit: Option<String>,
}

#[derive(Default)]
struct Description {
    guid: String,
    model_name: String,
    model_identifier: String,
    log_categories: Vec<(String, String)>,
    default_start: f64,
    default_stop: f64,
    default_step: f64,
    variables: Vec<Variable>,
    outputs: Vec<usize>,
    initial_unknowns: Vec<usize>,
}

fn attributes(element: &BytesStart) -> Vec<(String, String)> {
    element
        .attributes()
        .map(|a| {
            let a = a.expect("malformed attribute in modelDescription.xml");
            let key = AsRef::<str>::as_ref(&a.key).to_string();
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .expect("bad attribute value in modelDescription.xml")
                .into_owned();
            (key, value)
        })
        .collect()
}

fn attribute(attrs: &[(String, String)], key: &str) -> Option<String> {
    attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
}

fn required(attrs: &[(String, String)], key: &str, element: &str) -> String {
    attribute(attrs, key).unwrap_or_else(|| panic!("<{element}> lacks attribute {key}"))
}

fn parse(xml: &str) -> Description {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut description = Description::default();
    let mut section = String::new();
    let mut pending: Option<Variable> = None;
    loop {
        let event = reader
            .read_event()
            .expect("modelDescription.xml is not well-formed");
        let (element, is_empty) = match &event {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(e) => {
                let name = AsRef::<str>::as_ref(&e.name()).to_string();
                match name.as_str() {
                    "ScalarVariable" => description.variables.push(
                        pending
                            .take()
                            .expect("</ScalarVariable> without a type element"),
                    ),
                    "Outputs" | "InitialUnknowns" => section.clear(),
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = AsRef::<str>::as_ref(&element.name()).to_string();
        let attrs = attributes(&element);
        match name.as_str() {
            "fmiModelDescription" => {
                description.guid = required(&attrs, "guid", &name);
                description.model_name = required(&attrs, "modelName", &name);
            }
            "CoSimulation" => {
                description.model_identifier = required(&attrs, "modelIdentifier", &name)
            }
            "Category" => description.log_categories.push((
                required(&attrs, "name", &name),
                attribute(&attrs, "description").unwrap_or_default(),
            )),
            "DefaultExperiment" => {
                let number = |key: &str| -> f64 {
                    required(&attrs, key, "DefaultExperiment")
                        .parse()
                        .unwrap_or_else(|_| panic!("DefaultExperiment {key} is not a number"))
                };
                description.default_start = number("startTime");
                description.default_stop = number("stopTime");
                description.default_step = number("stepSize");
            }
            "ScalarVariable" => {
                assert!(!is_empty, "ScalarVariable without a type element");
                let var_name = required(&attrs, "name", &name);
                pending = Some(Variable {
                    value_reference: required(&attrs, "valueReference", &name)
                        .parse()
                        .unwrap_or_else(|_| panic!("{var_name}: bad valueReference")),
                    description: required(&attrs, "description", &name),
                    causality: attribute(&attrs, "causality").unwrap_or_else(|| "local".into()),
                    variability: attribute(&attrs, "variability")
                        .unwrap_or_else(|| "continuous".into()),
                    kind: Kind::Real,
                    start: None,
                    unit: None,
                    name: var_name,
                });
            }
            "Real" | "Integer" | "Boolean" => {
                let variable = pending
                    .as_mut()
                    .unwrap_or_else(|| panic!("<{name}> outside a ScalarVariable"));
                variable.kind = match name.as_str() {
                    "Real" => Kind::Real,
                    "Integer" => Kind::Integer,
                    _ => Kind::Boolean,
                };
                variable.start = attribute(&attrs, "start");
                variable.unit = attribute(&attrs, "unit");
            }
            "Outputs" | "InitialUnknowns" if !is_empty => section = name,
            "Unknown" => {
                let index: usize = required(&attrs, "index", &name)
                    .parse()
                    .expect("Unknown index is not a number");
                match section.as_str() {
                    "Outputs" => description.outputs.push(index),
                    "InitialUnknowns" => description.initial_unknowns.push(index),
                    _ => {}
                }
            }
            _ => {}
        }
    }
    description
}

/// `brakeNormalForce` -> `brake_normal_force`, `Jd` -> `jd`, `mu_s` -> `mu_s`.
fn snake_case(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

fn check(description: &Description) {
    let mut seen = BTreeSet::new();
    for v in &description.variables {
        assert!(
            seen.insert(v.value_reference),
            "{}: duplicate valueReference {}",
            v.name,
            v.value_reference
        );
        assert!(!v.description.is_empty(), "{}: empty description", v.name);
        if v.kind == Kind::Real {
            assert!(v.unit.is_some(), "{}: a Real needs a unit", v.name);
        }
        match v.causality.as_str() {
            "input" | "parameter" => assert!(v.start.is_some(), "{} needs a start value", v.name),
            "output" => assert!(
                v.start.is_none(),
                "{}: calculated output with start",
                v.name
            ),
            other => panic!("{}: causality {other} is not supported here", v.name),
        }
    }
    // ModelStructure must list exactly the outputs, in index order (FMI 2.0 section 2.2.8).
    let output_indices: Vec<usize> = description
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output")
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(
        description.outputs, output_indices,
        "ModelStructure/Outputs does not list exactly the outputs"
    );
    assert_eq!(
        description.initial_unknowns, output_indices,
        "ModelStructure/InitialUnknowns must be the calculated outputs"
    );
    assert!(
        description.guid.starts_with('{') && description.guid.ends_with('}'),
        "GUID must be braced"
    );
}

fn rust_type(kind: Kind) -> &'static str {
    match kind {
        Kind::Real => "f64",
        Kind::Integer => "i32",
        Kind::Boolean => "bool",
    }
}

fn start_literal(v: &Variable) -> String {
    let start = v.start.as_deref().expect("start value");
    match v.kind {
        Kind::Real => {
            let x: f64 = start
                .parse()
                .unwrap_or_else(|_| panic!("{}: bad start", v.name));
            format!("{x:?}")
        }
        Kind::Integer => start.to_string(),
        Kind::Boolean => (start == "true" || start == "1").to_string(),
    }
}

fn generate(d: &Description) -> String {
    let mut out = String::new();
    let w = &mut out;
    writeln!(w, "// Generated by build.rs from {XML_PATH}. Do not edit.").unwrap();
    writeln!(w, "pub const GUID: &str = {:?};", d.guid).unwrap();
    writeln!(w, "pub const MODEL_NAME: &str = {:?};", d.model_name).unwrap();
    writeln!(
        w,
        "pub const MODEL_IDENTIFIER: &str = {:?};",
        d.model_identifier
    )
    .unwrap();
    writeln!(
        w,
        "pub const DEFAULT_START_TIME: f64 = {:?};",
        d.default_start
    )
    .unwrap();
    writeln!(
        w,
        "pub const DEFAULT_STOP_TIME: f64 = {:?};",
        d.default_stop
    )
    .unwrap();
    writeln!(
        w,
        "pub const DEFAULT_STEP_SIZE: f64 = {:?};",
        d.default_step
    )
    .unwrap();
    writeln!(w, "pub const LOG_CATEGORIES: &[(&str, &str)] = &[").unwrap();
    for (name, text) in &d.log_categories {
        writeln!(w, "    ({name:?}, {text:?}),").unwrap();
    }
    writeln!(w, "];").unwrap();

    writeln!(w, "/// Value references, by variable name.\npub mod vr {{").unwrap();
    for v in &d.variables {
        writeln!(
            w,
            "    pub const {}: u32 = {};",
            snake_case(&v.name).to_ascii_uppercase(),
            v.value_reference
        )
        .unwrap();
    }
    writeln!(w, "}}").unwrap();

    // Value references by role, in XML order, for code that walks a whole group.
    writeln!(
        w,
        "/// Value references by role, in XML order.\npub mod group {{"
    )
    .unwrap();
    for (constant, causality, kind) in [
        ("INPUTS", "input", Some(Kind::Real)),
        ("PARAMETERS", "parameter", Some(Kind::Real)),
        ("REAL_OUTPUTS", "output", Some(Kind::Real)),
        ("OUTPUTS", "output", None),
    ] {
        let vrs: Vec<String> = d
            .variables
            .iter()
            .filter(|v| v.causality == causality && kind.is_none_or(|k| v.kind == k))
            .map(|v| format!("super::vr::{}", snake_case(&v.name).to_ascii_uppercase()))
            .collect();
        writeln!(
            w,
            "    pub const {constant}: [u32; {}] = [{}];",
            vrs.len(),
            vrs.join(", ")
        )
        .unwrap();
    }
    writeln!(w, "}}").unwrap();

    writeln!(w, "pub static VARIABLES: &[VariableInfo] = &[").unwrap();
    for v in &d.variables {
        let kind = format!("{:?}", v.kind);
        let causality = match v.causality.as_str() {
            "input" => "Input",
            "parameter" => "Parameter",
            _ => "Output",
        };
        let variability = match v.variability.as_str() {
            "constant" => "Constant",
            "fixed" => "Fixed",
            "tunable" => "Tunable",
            "discrete" => "Discrete",
            _ => "Continuous",
        };
        writeln!(
            w,
            "    VariableInfo {{ name: {:?}, value_reference: {}, kind: VariableKind::{kind}, \
             causality: Causality::{causality}, variability: Variability::{variability}, \
             unit: {:?}, description: {:?} }},",
            v.name,
            v.value_reference,
            v.unit.as_deref().unwrap_or(""),
            v.description
        )
        .unwrap();
    }
    writeln!(w, "];").unwrap();
    writeln!(
        w,
        "/// Index into [`VARIABLES`] of the variable with value reference `vr`.\npub fn variable_index(vr: u32) -> Option<usize> {{\n    match vr {{"
    )
    .unwrap();
    for (i, v) in d.variables.iter().enumerate() {
        writeln!(w, "        {} => Some({i}),", v.value_reference).unwrap();
    }
    writeln!(w, "        _ => None,\n    }}\n}}").unwrap();

    let by = |causality: &'static str| d.variables.iter().filter(move |v| v.causality == causality);

    // Inputs: a generated struct with start values.
    writeln!(
        w,
        "/// The inputs, as the importer set them.\n#[derive(Clone, Copy, Debug, PartialEq)]\npub struct Inputs {{"
    )
    .unwrap();
    for v in by("input") {
        writeln!(w, "    pub {}: {},", snake_case(&v.name), rust_type(v.kind)).unwrap();
    }
    writeln!(
        w,
        "}}\nimpl Default for Inputs {{\n    fn default() -> Self {{\n        Self {{"
    )
    .unwrap();
    for v in by("input") {
        writeln!(
            w,
            "            {}: {},",
            snake_case(&v.name),
            start_literal(v)
        )
        .unwrap();
    }
    writeln!(w, "        }}\n    }}\n}}").unwrap();
    writeln!(w, "impl Inputs {{\n    /// Every input zero (a container for input derivatives).\n    pub const ZERO: Inputs = Inputs {{").unwrap();
    for v in by("input") {
        writeln!(w, "        {}: 0.0,", snake_case(&v.name)).unwrap();
    }
    writeln!(w, "    }};\n").unwrap();
    writeln!(w, "    /// The inputs `h` seconds on along `slopes`.\n    pub fn advanced(&self, slopes: &Inputs, h: f64) -> Inputs {{\n        Inputs {{").unwrap();
    for v in by("input") {
        let f = snake_case(&v.name);
        writeln!(w, "            {f}: self.{f} + slopes.{f} * h,").unwrap();
    }
    writeln!(w, "        }}\n    }}\n}}").unwrap();

    // Parameters are the physics' own struct: this literal must name every field it has.
    writeln!(
        w,
        "/// The parameters' start values.\npub fn start_parameters() -> crate::physics::Parameters {{\n    crate::physics::Parameters {{"
    )
    .unwrap();
    for v in by("parameter") {
        writeln!(w, "        {}: {},", snake_case(&v.name), start_literal(v)).unwrap();
    }
    writeln!(w, "    }}\n}}").unwrap();

    // Outputs: a generated struct that the model fills in with a complete literal.
    writeln!(
        w,
        "/// The outputs.\n#[derive(Clone, Copy, Debug, Default, PartialEq)]\npub struct Outputs {{"
    )
    .unwrap();
    for v in by("output") {
        writeln!(w, "    pub {}: {},", snake_case(&v.name), rust_type(v.kind)).unwrap();
    }
    writeln!(w, "}}").unwrap();
    for (holder, causality) in [("Inputs", "input"), ("Outputs", "output")] {
        writeln!(
            w,
            "impl {holder} {{\n    /// The first Real {causality} that is not finite, by name.\n    pub fn first_non_finite(&self) -> Option<&'static str> {{"
        )
        .unwrap();
        for v in by(causality).filter(|v| v.kind == Kind::Real) {
            writeln!(
                w,
                "        if !self.{}.is_finite() {{\n            return Some({:?});\n        }}",
                snake_case(&v.name),
                v.name
            )
            .unwrap();
        }
        writeln!(w, "        None\n    }}\n}}").unwrap();
    }

    // Accessors by value reference.
    let accessor = |w: &mut String, kind: Kind, fname: &str, ty: &str| {
        writeln!(
            w,
            "/// The current value of a {ty} variable.\npub fn {fname}(inputs: &Inputs, parameters: &crate::physics::Parameters, outputs: &Outputs, vr: u32) -> Option<{ty}> {{\n    let _ = (inputs, parameters, outputs);\n    match vr {{"
        )
        .unwrap();
        for v in d.variables.iter().filter(|v| v.kind == kind) {
            let holder = match v.causality.as_str() {
                "input" => "inputs",
                "parameter" => "parameters",
                _ => "outputs",
            };
            writeln!(
                w,
                "        {} => Some({holder}.{}),",
                v.value_reference,
                snake_case(&v.name)
            )
            .unwrap();
        }
        writeln!(w, "        _ => None,\n    }}\n}}").unwrap();
    };
    accessor(w, Kind::Real, "get_real", "f64");
    accessor(w, Kind::Integer, "get_integer", "i32");
    accessor(w, Kind::Boolean, "get_boolean", "bool");

    writeln!(
        w,
        "/// The storage of a settable Real (input or parameter).\npub fn real_slot<'a>(inputs: &'a mut Inputs, parameters: &'a mut crate::physics::Parameters, vr: u32) -> Option<&'a mut f64> {{\n    match vr {{"
    )
    .unwrap();
    for v in d.variables.iter().filter(|v| v.kind == Kind::Real) {
        let holder = match v.causality.as_str() {
            "input" => "inputs",
            "parameter" => "parameters",
            _ => continue,
        };
        writeln!(
            w,
            "        {} => Some(&mut {holder}.{}),",
            v.value_reference,
            snake_case(&v.name)
        )
        .unwrap();
    }
    writeln!(w, "        _ => None,\n    }}\n}}").unwrap();
    out
}

fn main() {
    println!("cargo:rerun-if-changed={XML_PATH}");
    println!("cargo:rerun-if-changed=build.rs");
    // FMPy unloads the library at fmi2FreeInstance; keeping it mapped avoids crashes from Rust's
    // thread-local destructors running after dlclose (rust-lang/rust #59629).
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    let xml = std::fs::read_to_string(XML_PATH).expect("cannot read modelDescription.xml");
    let description = parse(&xml);
    check(&description);
    let out_dir = std::env::var("OUT_DIR").expect("OUT_DIR");
    std::fs::write(
        Path::new(&out_dir).join("model_description.rs"),
        generate(&description),
    )
    .expect("cannot write generated code");
}
