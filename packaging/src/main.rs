//! Builds the release cdylib and packs `target/fmu/BrakeGroan.fmu`: the modelDescription.xml,
//! `binaries/linux64/BrakeGroan.so` and `documentation/index.html` (generated from the XML, so
//! the variable table cannot disagree with the FMU).
//!
//! It then writes `BrakeSystem.ssp` beside it (ssp.rs) when HydraulicBrake.fmu is there too.
//!
//! `cargo run --release -p packaging [-- --out PATH]`

mod ssp;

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

fn documentation(description: &str, rows: &[Row]) -> String {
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
<p>FMI 2.0 Co-Simulation, platform <code>linux64</code> (built on Debian 12: needs glibc 2.34 or newer).
Stick-slip switching is located exactly inside <code>fmi2DoStep</code>, whatever communication step
the importer uses.</p>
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
<code>fmi2ExitInitializationMode</code>; where the brake cannot hold it, slipping starts at the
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

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "--lib", "-p", "brakegroan"])
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build of the FMU library failed".into());
    }
    let library = target_dir(&root).join("release").join("libbrakegroan.so");
    let binary = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    let xml_path = root.join("modelDescription").join("modelDescription.xml");
    let xml =
        std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let (description, rows) = variables(&xml)?;

    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let html = documentation(&description, &rows);
    let library_entry = format!("binaries/linux64/{MODEL_IDENTIFIER}.so");
    let entries: [(&str, &[u8]); 3] = [
        ("modelDescription.xml", xml.as_bytes()),
        (&library_entry, &binary),
        ("documentation/index.html", html.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name, options)
            .map_err(|e| format!("{name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", out.display()))?;
    ssp::write_brake_system(out.parent().unwrap_or(Path::new(".")))?;
    Ok(out)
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
