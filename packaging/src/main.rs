//! Builds the release cdylib and packs `target/fmu/BrakeGroan.fmu`: the modelDescription.xml,
//! `binaries/linux64/BrakeGroan.so` and `documentation/index.html` (generated from the XML, so
//! the variable table cannot disagree with the FMU). Then the FMI 3.0 FMU beside it,
//! `fmi3/BrakeGroan.fmu`: its own cdylib (FMI 3.0 symbols only) and a modelDescription.xml
//! generated from the FMI 2.0 one ([`fmi3`]).
//!
//! `cargo run --release -p packaging [-- --out PATH]` (the FMI 3.0 FMU goes to
//! `fmi3/` beside PATH)

mod fmi3;

use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

const MODEL_IDENTIFIER: &str = "BrakeGroan";

struct Row {
    name: String,
    causality: String,
    variability: String,
    unit: String,
    start: String,
    description: String,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("packaging sits in the workspace")
        .to_path_buf()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_absolute() { p } else { root.join(p) })
        .unwrap_or_else(|| root.join("target"))
}

fn variables(xml: &str) -> Result<(String, Vec<Row>), String> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut rows = Vec::new();
    let mut description = String::new();
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("modelDescription.xml: {e}"))?;
        let element = match &event {
            Event::Start(e) | Event::Empty(e) => e.clone(),
            Event::Eof => break,
            _ => continue,
        };
        let get = |key: &str| -> String {
            element
                .attributes()
                .flatten()
                .find(|a| AsRef::<str>::as_ref(&a.key) == key)
                .and_then(|a| {
                    a.normalized_value(XmlVersion::Implicit1_0)
                        .ok()
                        .map(|v| v.into_owned())
                })
                .unwrap_or_default()
        };
        match AsRef::<str>::as_ref(&element.name()) {
            "fmiModelDescription" => description = get("description"),
            "ScalarVariable" => rows.push(Row {
                name: get("name"),
                causality: get("causality"),
                variability: get("variability"),
                unit: String::new(),
                start: String::new(),
                description: get("description"),
            }),
            "Real" | "Integer" | "Boolean" => {
                let (unit, start) = (get("unit"), get("start"));
                if let Some(row) = rows.last_mut() {
                    row.unit = unit;
                    row.start = start;
                }
            }
            _ => {}
        }
    }
    Ok((description, rows))
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// What the documentation says about the two FMI versions, the same in both FMUs.
const WHICH_VERSION: &str = r#"<h2>FMI 2.0 or FMI 3.0</h2>
<p>The same model ships as two FMUs with the same variables and results. Pick the
<b>FMI 2.0</b> FMU for importers without FMI 3.0 and when the importer ramps inputs over a step
(<code>fmi2SetRealInputDerivatives</code>; FMI 3.0 has no input derivatives). Pick the
<b>FMI 3.0</b> FMU (<code>binaries/x86_64-linux</code>) when the importer can react to events
inside a step: each stick-slip switch calls its <code>intermediateUpdate</code> callback with the
switch time, and with <code>earlyReturnAllowed</code> it can ask <code>fmi3DoStep</code> to return
at that instant (with <code>eventModeUsed</code> the FMU returns at every switch with
<code>eventHandlingNeeded</code>), so that a coupled hydraulic model sees the switch when it
happens instead of at the next communication point. Without these, the FMI 3.0 FMU gives the FMI 2.0
FMU's results bit for bit. FMI 3.0 adds the independent variable <code>time</code>
(value reference 0).</p>
"#;

fn documentation(description: &str, rows: &[Row], fmi: &str) -> String {
    let major = &fmi[..1];
    let platform = if major == "3" {
        "x86_64-linux"
    } else {
        "linux64"
    };
    let mut table = String::new();
    for r in rows {
        table.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.name),
            r.causality,
            r.variability,
            escape(&r.unit),
            escape(&r.start),
            escape(&r.description)
        ));
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>BrakeGroan FMU</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px;text-align:left}}
pre{{background:#f4f4f4;padding:0.5em}}</style></head><body>
<h1>BrakeGroan</h1>
<p>{description}.</p>
<p>FMI {fmi} Co-Simulation, platform <code>{platform}</code> (built on Debian 12: needs glibc 2.34 or newer).
Stick-slip switching is located exactly inside <code>fmi{major}DoStep</code>, whatever communication step
the importer uses.</p>
{WHICH_VERSION}
<h2>Model</h2>
<p>Four torsional degrees of freedom: drive (powertrain at the final drive output), brake rotor,
brake (caliper/knuckle, grounded through kb) and tire/vehicle; state
theta = [theta_d, theta_r, theta_b, theta_t], w = d(theta)/dt, slip velocity delta' = w_r - w_b.</p>
<pre>F_r = cd (w_d - w_r) + kd (theta_d - theta_r) - ct (w_r - w_t) - kt (theta_r - theta_t)
F_b = -cb w_b - kb theta_b

slipping:  Jd w_d' = Td - cd (w_d - w_r) - dd w_d - kd (theta_d - theta_r)
           Jr w_r' = F_r - T_f        T_f = sign(delta') rb mu_k Fn
           Jb w_b' = F_b + T_f
           Jt w_t' = Tv + ct (w_r - w_t) + kt (theta_r - theta_t) - dt w_t
sticking:  (Jr + Jb) w_r' = F_r + F_b,  w_r = w_b
           T_stick = (1 - G) F_r - G F_b,  G = Jr / (Jr + Jb)</pre>
<p>Friction law: a stick breaks away when |T_stick| exceeds rb mu_s Fn, in the direction of
T_stick; a slip ends when delta' reaches zero, and sticks there if |T_stick| &lt;= rb mu_s Fn,
otherwise reverses. A negative normal force means the pads have lifted: no friction. The run
starts at rest in the sticking static equilibrium under the inputs set before
<code>fmi{major}ExitInitializationMode</code>; where the brake cannot hold it, slipping starts at the
start time.</p>
<p>Solver: between switches the equations are linear with the inputs held over the
communication step, so the state is propagated exactly (matrix exponential of the
input-augmented system); each switch is located to machine precision on the Taylor polynomial
of the same solution. Results do not depend on the communication step.</p>
<h2>Variables</h2>
<table><tr><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
{table}</table>
<p>Source: Brake creep-groan four-degree-of-freedom model (AT and MT vehicles); parameters of the
AT vehicle by default, with Jb = 0.189 kg.m2 (the value the published 95.4 Hz brake mode needs).</p>
</body></html>
"#
    )
}

fn run() -> Result<PathBuf, String> {
    let root = workspace_root();
    let out = std::env::args()
        .skip_while(|a| a != "--out")
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            target_dir(&root)
                .join("fmu")
                .join(format!("{MODEL_IDENTIFIER}.fmu"))
        });

    let binary = release_library(&root, "brakegroan", "libbrakegroan.so")?;
    let xml_path = root.join("modelDescription").join("modelDescription.xml");
    let xml =
        std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let (description, rows) = variables(&xml)?;
    let html = documentation(&description, &rows, "2.0");
    let library_entry = format!("binaries/linux64/{MODEL_IDENTIFIER}.so");
    write_fmu(
        &out,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            (&library_entry, &binary),
            ("documentation/index.html", html.as_bytes()),
        ],
    )?;

    // FMI 3.0: built on its own, so that its library leaves out the fmi2 symbols.
    let binary = release_library(&root, "brakegroan-fmi3", "libbrakegroan_fmi3.so")?;
    let xml = fmi3::model_description(&xml)?;
    let html = documentation(&description, &rows, "3.0");
    let library_entry = format!("binaries/x86_64-linux/{MODEL_IDENTIFIER}.so");
    let out3 = fmi3_path(&out);
    write_fmu(
        &out3,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            (&library_entry, &binary),
            ("documentation/index.html", html.as_bytes()),
        ],
    )?;
    eprintln!("packaging: FMI 3.0 FMU {}", out3.display());
    Ok(out)
}

/// Where the FMI 3.0 FMU goes: `fmi3/` beside the FMI 2.0 one, under the same name.
fn fmi3_path(fmi2: &Path) -> PathBuf {
    let name = fmi2.file_name().unwrap_or_default();
    fmi2.parent()
        .unwrap_or(Path::new("."))
        .join("fmi3")
        .join(name)
}

/// Builds package `package`'s release cdylib and reads it.
fn release_library(root: &Path, package: &str, file: &str) -> Result<Vec<u8>, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(root)
        .args(["build", "--release", "--lib", "-p", package])
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of {package} failed"));
    }
    let library = target_dir(root).join("release").join(file);
    std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))
}

/// Zips `entries` (name, bytes) into the FMU `out`.
fn write_fmu(out: &Path, entries: &[(&str, &[u8])]) -> Result<(), String> {
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    for &(name, bytes) in entries {
        zip.start_file(name, options)
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(path) => {
            println!("{}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("packaging: {e}");
            ExitCode::FAILURE
        }
    }
}
