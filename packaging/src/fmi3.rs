//! The FMI 3.0 modelDescription.xml, generated from the model's FMI 2.0 one (the one source of
//! every variable, unit, start value and description): FMI 2.0's `ScalarVariable` + type
//! element become FMI 3.0's `Float64`/`Int32`/`Boolean` elements, ModelStructure indices become
//! value references, the capability flags are renamed, and FMI 3.0 adds what it requires or
//! what the FMI 3.0 layer provides (the independent variable `time`, intermediate update, early
//! return, event mode).

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// The value reference of `time`: the FMI 3.0 layer answers it (`fmi_layer::fmi3`).
pub use fmi_layer::fmi3::TIME_VALUE_REFERENCE;

fn attributes(element: &BytesStart) -> Result<Vec<(String, String)>, String> {
    element
        .attributes()
        .map(|a| {
            let a = a.map_err(|e| format!("modelDescription.xml: {e}"))?;
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|e| format!("modelDescription.xml: {e}"))?;
            Ok((AsRef::<str>::as_ref(&a.key).to_string(), value.into_owned()))
        })
        .collect()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn get<'a>(attributes: &'a [(String, String)], key: &str) -> Option<&'a str> {
    attributes
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// ` key="value"` for each pair.
fn render(attributes: &[(&str, &str)]) -> String {
    attributes
        .iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect()
}

struct Variable {
    attributes: Vec<(String, String)>,
    /// The FMI 2.0 type element's name and attributes.
    kind: String,
    type_attributes: Vec<(String, String)>,
}

/// FMI 2.0 CoSimulation flags and their FMI 3.0 names; FMI 2.0-only flags are dropped
/// (canInterpolateInputs: FMI 3.0 has no input derivatives; canRunAsynchronuously,
/// canNotUseMemoryManagementFunctions: gone from FMI 3.0).
const RENAMED_FLAGS: [(&str, &str); 6] = [
    ("needsExecutionTool", "needsExecutionTool"),
    (
        "canHandleVariableCommunicationStepSize",
        "canHandleVariableCommunicationStepSize",
    ),
    (
        "canBeInstantiatedOnlyOncePerProcess",
        "canBeInstantiatedOnlyOncePerProcess",
    ),
    ("canGetAndSetFMUstate", "canGetAndSetFMUState"),
    ("canSerializeFMUstate", "canSerializeFMUState"),
    (
        "providesDirectionalDerivative",
        "providesDirectionalDerivatives",
    ),
];

/// The FMI 3.0 modelDescription.xml of the model whose FMI 2.0 modelDescription.xml is `xml`.
pub fn model_description(xml: &str) -> Result<String, String> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut root = Vec::new();
    let mut co_simulation = Vec::new();
    let mut units = String::new();
    let mut categories = Vec::new();
    let mut experiment = Vec::new();
    let mut variables: Vec<Variable> = Vec::new();
    let mut structure: Vec<(String, Vec<(String, String)>)> = Vec::new();
    let mut section = String::new();
    let mut in_units = false;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("modelDescription.xml: {e}"))?;
        match &event {
            Event::Eof => break,
            Event::End(e) => {
                if AsRef::<str>::as_ref(&e.name()) == "UnitDefinitions" {
                    in_units = false;
                }
                continue;
            }
            Event::Start(_) | Event::Empty(_) => {}
            _ => continue,
        }
        let (Event::Start(element) | Event::Empty(element)) = &event else {
            continue;
        };
        let name = AsRef::<str>::as_ref(&element.name()).to_string();
        let attrs = attributes(element)?;
        if in_units {
            // Unit definitions are the same in FMI 2.0 and 3.0: copied element by element.
            let close = if matches!(event, Event::Empty(_)) {
                "/>"
            } else {
                ">"
            };
            let pairs: Vec<(&str, &str)> = attrs
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            if name == "Unit" {
                if !units.is_empty() {
                    units.push_str("</Unit>\n");
                }
                units.push_str(&format!("    <Unit{}>", render(&pairs)));
            } else {
                units.push_str(&format!("<{name}{}{close}", render(&pairs)));
            }
            continue;
        }
        match name.as_str() {
            "fmiModelDescription" => root = attrs,
            "CoSimulation" => co_simulation = attrs,
            "UnitDefinitions" => in_units = true,
            "Category" => categories.push(attrs),
            "DefaultExperiment" => experiment = attrs,
            "ScalarVariable" => variables.push(Variable {
                attributes: attrs,
                kind: String::new(),
                type_attributes: Vec::new(),
            }),
            "Real" | "Integer" | "Boolean" | "String" | "Enumeration" => {
                let variable = variables
                    .last_mut()
                    .ok_or_else(|| format!("modelDescription.xml: <{name}> outside a variable"))?;
                variable.kind = name;
                variable.type_attributes = attrs;
            }
            "Outputs" | "Derivatives" | "InitialUnknowns" => section = name,
            "Unknown" => structure.push((section.clone(), attrs)),
            _ => {}
        }
    }
    if !units.is_empty() {
        units.push_str("</Unit>\n");
    }
    write(
        &root,
        &co_simulation,
        &units,
        &categories,
        &experiment,
        &variables,
        &structure,
    )
}

fn write(
    root: &[(String, String)],
    co_simulation: &[(String, String)],
    units: &str,
    categories: &[Vec<(String, String)>],
    experiment: &[(String, String)],
    variables: &[Variable],
    structure: &[(String, Vec<(String, String)>)],
) -> Result<String, String> {
    let attr = |list: &[(String, String)], key: &str| get(list, key).unwrap_or("").to_string();
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str(
        "<!-- Generated from the FMI 2.0 modelDescription.xml by the packaging step. -->\n",
    );
    let mut header = vec![("fmiVersion", "3.0".to_string())];
    for (from, to) in [
        ("modelName", "modelName"),
        ("guid", "instantiationToken"),
        ("description", "description"),
        ("author", "author"),
        ("version", "version"),
        ("generationTool", "generationTool"),
        ("variableNamingConvention", "variableNamingConvention"),
    ] {
        if let Some(v) = get(root, from) {
            header.push((to, v.to_string()));
        }
    }
    let header: Vec<(&str, &str)> = header.iter().map(|(k, v)| (*k, v.as_str())).collect();
    out.push_str(&format!("<fmiModelDescription{}>\n", render(&header)));

    let mut flags = vec![("modelIdentifier", attr(co_simulation, "modelIdentifier"))];
    for (from, to) in RENAMED_FLAGS {
        if let Some(v) = get(co_simulation, from) {
            flags.push((to, v.to_string()));
        }
    }
    if let Some(v) = get(co_simulation, "maxOutputDerivativeOrder") {
        flags.push(("maxOutputDerivativeOrder", v.to_string()));
    }
    // Early return rewinds through FMU states: offered only where the model has them.
    let states = get(co_simulation, "canGetAndSetFMUstate").unwrap_or("false");
    flags.push(("providesIntermediateUpdate", "true".into()));
    flags.push(("mightReturnEarlyFromDoStep", states.into()));
    flags.push(("canReturnEarlyAfterIntermediateUpdate", states.into()));
    flags.push(("hasEventMode", "true".into()));
    let flags: Vec<(&str, &str)> = flags.iter().map(|(k, v)| (*k, v.as_str())).collect();
    out.push_str(&format!("  <CoSimulation{}/>\n", render(&flags)));

    if !units.is_empty() {
        out.push_str(&format!(
            "  <UnitDefinitions>\n{units}  </UnitDefinitions>\n"
        ));
    }
    if !categories.is_empty() {
        out.push_str("  <LogCategories>\n");
        for c in categories {
            let name = attr(c, "name");
            let description = attr(c, "description").replace("fmi2", "fmi3");
            out.push_str(&format!(
                "    <Category{}/>\n",
                render(&[("name", &name), ("description", &description)])
            ));
        }
        out.push_str("  </LogCategories>\n");
    }
    if !experiment.is_empty() {
        let pairs: Vec<(&str, &str)> = experiment
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        out.push_str(&format!("  <DefaultExperiment{}/>\n", render(&pairs)));
    }

    out.push_str("  <ModelVariables>\n");
    let time = TIME_VALUE_REFERENCE.to_string();
    if variables
        .iter()
        .any(|v| get(&v.attributes, "valueReference") == Some(time.as_str()))
    {
        return Err(format!(
            "value reference {time} is FMI 3.0's time: no FMI 2.0 variable may use it"
        ));
    }
    if variables
        .iter()
        .any(|v| get(&v.attributes, "name") == Some("time"))
    {
        return Err("a variable is named \"time\": FMI 3.0's independent variable is".into());
    }
    out.push_str(&format!(
        "    <Float64{}/>\n",
        render(&[
            ("name", "time"),
            ("valueReference", &time),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("description", "Simulation time"),
        ])
    ));
    for v in variables {
        let element = match v.kind.as_str() {
            "Real" => "Float64",
            "Integer" => "Int32",
            "Boolean" => "Boolean",
            other => {
                return Err(format!(
                    "variable {}: type {other} is not converted to FMI 3.0",
                    attr(&v.attributes, "name")
                ));
            }
        };
        if get(&v.type_attributes, "derivative").is_some() {
            return Err(format!(
                "variable {}: derivative attributes are not converted",
                attr(&v.attributes, "name")
            ));
        }
        let pairs: Vec<(&str, &str)> = v
            .attributes
            .iter()
            .chain(&v.type_attributes)
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        out.push_str(&format!("    <{element}{}/>\n", render(&pairs)));
    }
    out.push_str("  </ModelVariables>\n");

    // FMI 2.0 names variables by 1-based index, FMI 3.0 by value reference.
    let reference = |index: &str| -> Result<String, String> {
        index
            .parse::<usize>()
            .ok()
            .and_then(|i| variables.get(i.checked_sub(1)?))
            .map(|v| attr(&v.attributes, "valueReference"))
            .ok_or_else(|| {
                format!("ModelStructure names variable index {index:?}, which does not exist")
            })
    };
    out.push_str("  <ModelStructure>\n");
    for (section, element) in [
        ("Outputs", "Output"),
        ("Derivatives", "ContinuousStateDerivative"),
        ("InitialUnknowns", "InitialUnknown"),
    ] {
        for (_, attrs) in structure.iter().filter(|(s, _)| s == section) {
            let vr = reference(&attr(attrs, "index"))?;
            let mut pairs = vec![("valueReference", vr)];
            if let Some(dependencies) = get(attrs, "dependencies") {
                let vrs: Result<Vec<String>, String> =
                    dependencies.split_whitespace().map(reference).collect();
                pairs.push(("dependencies", vrs?.join(" ")));
            }
            if let Some(kinds) = get(attrs, "dependenciesKind") {
                pairs.push(("dependenciesKind", kinds.to_string()));
            }
            let pairs: Vec<(&str, &str)> = pairs.iter().map(|(k, v)| (*k, v.as_str())).collect();
            out.push_str(&format!("    <{element}{}/>\n", render(&pairs)));
        }
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}" description="a &amp; b">
  <CoSimulation modelIdentifier="M" canGetAndSetFMUstate="true" canInterpolateInputs="true"/>
  <UnitDefinitions><Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit><Unit name="1"/></UnitDefinitions>
  <LogCategories><Category name="logStatusError" description="Calls that return fmi2Error"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="in">
      <Real unit="N" start="2.5"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="7" causality="output" variability="discrete"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies="1" dependenciesKind="dependent"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn variables_units_and_structure_carry_over_with_fmi3_names() {
        // FMI 3.0 section 2.4: typed variable elements, instantiationToken, value references in
        // ModelStructure, exactly one independent variable.
        let xml = model_description(FMI2).unwrap();
        assert!(
            xml.contains(
                r#"fmiVersion="3.0" modelName="M" instantiationToken="{g}" description="a &amp; b""#
            ),
            "{xml}"
        );
        assert!(xml.contains(r#"<Float64 name="u" valueReference="1" causality="input" variability="continuous" description="in" unit="N" start="2.5"/>"#), "{xml}");
        assert!(
            xml.contains(
                r#"<Int32 name="n" valueReference="7" causality="output" variability="discrete"/>"#
            ),
            "{xml}"
        );
        assert!(
            xml.contains(
                r#"<Output valueReference="7" dependencies="1" dependenciesKind="dependent"/>"#
            ),
            "{xml}"
        );
        assert!(
            xml.contains(r#"<Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>"#),
            "{xml}"
        );
        assert!(xml.contains(r#"causality="independent""#), "{xml}");
        assert!(xml.contains(r#"canGetAndSetFMUState="true""#), "{xml}");
        assert!(
            xml.contains(r#"canReturnEarlyAfterIntermediateUpdate="true""#),
            "{xml}"
        );
        assert!(xml.contains("Calls that return fmi3Error"), "{xml}");
        assert!(!xml.contains("canInterpolateInputs"), "{xml}");
    }

    #[test]
    fn a_variable_on_the_time_reference_is_refused() {
        let clash = FMI2.replace(r#"valueReference="7""#, r#"valueReference="0""#);
        assert!(model_description(&clash).unwrap_err().contains("time"));
    }
}
