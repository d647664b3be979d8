//! Builds the release cdylibs and packs one FMU per model into `target/fmu/`:
//! `HydraulicBrake.fmu` and `BrakeGroan.fmu`, each with its modelDescription.xml,
//! `binaries/linux64/<model>.so` and `documentation/index.html` (generated from the XML, so
//! the variable table cannot disagree with the FMU). Prints the path of every FMU, one a line,
//! BrakeGroan's last (scripts take the last line).
//!
//! `cargo run --release -p packaging [-- --out-dir DIR]`

use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

/// One FMU to pack.
struct ModelPackage {
    /// Model identifier: the FMU's file name and its binary's.
    identifier: &'static str,
    /// The cargo package that builds its cdylib.
    package: &'static str,
    /// The cdylib cargo writes (in `target/release`).
    library: &'static str,
    /// Its modelDescription.xml, relative to the workspace root.
    xml: &'static str,
    /// The model's part of documentation/index.html (HTML, before the variable table).
    about: &'static str,
    /// The closing paragraph of documentation/index.html (HTML).
    source: &'static str,
}

/// Every FMU, in the order their paths are printed: BrakeGroan last.
const MODELS: &[ModelPackage] = &[
    ModelPackage {
        identifier: "HydraulicBrake",
        package: "hydraulic-brake",
        library: "libhydraulic_brake.so",
        xml: "hydraulic-brake/modelDescription/modelDescription.xml",
        about: HYDRAULIC_BRAKE_ABOUT,
        source: "<p>Parameters: a mid-size passenger car's front brake; the sources of the defaults \
                 are in the repository's docs/hydraulic-brake.md.</p>",
    },
    ModelPackage {
        identifier: "BrakeGroan",
        package: "brakegroan",
        library: "libbrakegroan.so",
        xml: "modelDescription/modelDescription.xml",
        about: BRAKE_GROAN_ABOUT,
        source: "<p>Source: Brake creep-groan four-degree-of-freedom model (AT and MT vehicles); \
                 parameters of the AT vehicle by default, with Jb = 0.189 kg.m2 (the value the \
                 published 95.4 Hz brake mode needs).</p>",
    },
];

const HYDRAULIC_BRAKE_ABOUT: &str = r#"<p>FMI 2.0 Co-Simulation, platform <code>linux64</code> (built on Debian 12: needs glibc 2.34 or newer).
Its output <code>brakeNormalForce</code> is BrakeGroan's input of the same name.</p>
<h2>Model</h2>
<pre>pedal --lever--> booster --> master cylinder == line (laminar) ==> caliper: seal, clearance, pads
F_rod = i_p max(F_ped - F_r, 0)
F_out = F_rod + min((G - 1) F_rod, F_a,max)        (booster run-out)
p_mc  = F_out / A_mc
dV/dt = Q = (p_mc - p_cal(x(V))) / R,  R = 128 mu L / (pi d^4)
V     = A_p x + C_line p_cal(x)
p_cal A_p = k_s min(x, delta) + F_c(s),  F_c(s) = k1 s + k2 s^2,  s = max(x - delta, 0)
F_n   = 2 F_c                                      (both friction faces)</pre>
<p>The state is the fluid volume V in line and caliper; the pads touch at the seal rollback
x = delta. The run starts at the static equilibrium of the pedal force set before
<code>fmi2ExitInitializationMode</code> (no flow, p_cal = p_mc). Each communication step is
integrated by Dopri5 (relative tolerance 1e-10), restarted at the booster's kinks; with input
derivatives the pedal force ramps over the step. Pad touch and lift-off and booster run-out are
logged (category <code>logEvents</code>). A pedal force outside [0, 5000] N is refused.</p>
"#;

const BRAKE_GROAN_ABOUT: &str = r#"<p>FMI 2.0 Co-Simulation, platform <code>linux64</code> (built on Debian 12: needs glibc 2.34 or newer).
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
"#;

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

fn documentation(model: &ModelPackage, description: &str, rows: &[Row]) -> String {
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
    let ModelPackage {
        identifier,
        about,
        source,
        ..
    } = model;
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{identifier} FMU</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px;text-align:left}}
pre{{background:#f4f4f4;padding:0.5em}}</style></head><body>
<h1>{identifier}</h1>
<p>{description}.</p>
{about}<h2>Variables</h2>
<table><tr><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
{table}</table>
{source}
</body></html>
"#,
        description = escape(description)
    )
}

/// Packs `model`'s FMU into `dir` from its built library and XML; returns the FMU's path.
fn pack(model: &ModelPackage, root: &Path, dir: &Path) -> Result<PathBuf, String> {
    let out = dir.join(format!("{}.fmu", model.identifier));
    let library = target_dir(root).join("release").join(model.library);
    let binary = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    let xml_path = root.join(model.xml);
    let xml =
        std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let (description, rows) = variables(&xml)?;

    let file = File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let html = documentation(model, &description, &rows);
    let library_entry = format!("binaries/linux64/{}.so", model.identifier);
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
    Ok(out)
}

fn run() -> Result<Vec<PathBuf>, String> {
    let root = workspace_root();
    let dir = std::env::args()
        .skip_while(|a| a != "--out-dir")
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| target_dir(&root).join("fmu"));

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let packages = MODELS.iter().flat_map(|m| ["-p", m.package]);
    let status = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "--lib"])
        .args(packages)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build of the FMU libraries failed".into());
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    MODELS.iter().map(|m| pack(m, &root, &dir)).collect()
}

fn main() -> ExitCode {
    match run() {
        Ok(paths) => {
            for path in paths {
                println!("{}", path.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("packaging: {e}");
            ExitCode::FAILURE
        }
    }
}
