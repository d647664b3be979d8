//! Builds the release cdylib and packs `target/fmu/BrakeGroan.fmu`: the modelDescription.xml,
//! `model.png`, `binaries/linux64/BrakeGroan.so` and `documentation/index.html` (generated from
//! the XML, so the variable table cannot disagree with the FMU) with the licence.
//!
//! The library is built against the glibc 2.17 baseline (manylinux2014) with cargo-zigbuild,
//! which `scripts/python-env.sh` installs into `.venv/`. Without it (or with `--host-glibc`)
//! it is built against this machine's glibc, with a warning.
//!
//! It then writes `BrakeSystem.ssp` beside it (ssp.rs) when HydraulicBrake.fmu is there too.
//!
//! `cargo run --release -p packaging [-- --out PATH] [--host-glibc]`

mod ssp;

use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};
use std::ffi::OsString;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

const MODEL_IDENTIFIER: &str = "BrakeGroan";
/// The oldest glibc the portable library needs (manylinux2014: RHEL/CentOS 7 and newer).
const GLIBC_BASELINE: &str = "2.17";
/// cargo-zigbuild's target: x86-64 Linux, linked against the glibc 2.17 symbol versions.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

struct Row {
    name: String,
    value_reference: String,
    causality: String,
    variability: String,
    unit: String,
    start: String,
    description: String,
}

/// What the documentation page needs from modelDescription.xml.
#[derive(Default)]
struct Model {
    description: String,
    version: String,
    copyright: String,
    license: String,
    /// (name, description) of each log category.
    categories: Vec<(String, String)>,
    rows: Vec<Row>,
}

/// The built shared library and the glibc it needs on the machine that loads it.
struct Library {
    path: PathBuf,
    glibc: String,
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

fn model(xml: &str) -> Result<Model, String> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut model = Model::default();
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
            "fmiModelDescription" => {
                model.description = get("description");
                model.version = get("version");
                model.copyright = get("copyright");
                model.license = get("license");
            }
            "Category" => model.categories.push((get("name"), get("description"))),
            "ScalarVariable" => model.rows.push(Row {
                name: get("name"),
                value_reference: get("valueReference"),
                causality: get("causality"),
                variability: get("variability"),
                unit: String::new(),
                start: String::new(),
                description: get("description"),
            }),
            "Real" | "Integer" | "Boolean" => {
                let (unit, start) = (get("unit"), get("start"));
                if let Some(row) = model.rows.last_mut() {
                    row.unit = unit;
                    row.start = start;
                }
            }
            _ => {}
        }
    }
    Ok(model)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The directory holding cargo-zigbuild: the project's venv first, then PATH.
fn zigbuild_dir(root: &Path) -> Option<PathBuf> {
    let venv_bin = root.join(".venv").join("bin");
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::iter::once(venv_bin)
        .chain(std::env::split_paths(&path))
        .find(|dir| dir.join("cargo-zigbuild").is_file())
}

fn run_cargo(root: &Path, args: &[&str], envs: &[(&str, OsString)]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .current_dir(root)
        .args(args)
        .envs(envs.iter().map(|(k, v)| (k, v)))
        .status()
        .map_err(|e| format!("cannot run {cargo}: {e}"))?;
    if !status.success() {
        return Err(format!("`cargo {}` failed", args.join(" ")));
    }
    Ok(())
}

/// This machine's glibc version ("2.36"), as far as getconf knows it.
fn host_glibc() -> String {
    Command::new("getconf")
        .arg("GNU_LIBC_VERSION")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.trim().strip_prefix("glibc ").map(str::to_owned))
        .unwrap_or_else(|| "of this machine".into())
}

/// Builds the model's shared library, release, symbols stripped: against glibc 2.17 with
/// cargo-zigbuild where it is installed (and `host_glibc` is false), else against this machine's
/// glibc, with a warning. Each kind has its own target directory, so neither rebuilds the other.
fn build_library(root: &Path, package: &str, host_glibc_only: bool) -> Result<Library, String> {
    let target = target_dir(root);
    let strip = ("CARGO_PROFILE_RELEASE_STRIP", OsString::from("symbols"));
    let library = format!("lib{package}.so");
    let zigbuild = if host_glibc_only {
        None
    } else {
        zigbuild_dir(root)
    };
    if let Some(dir) = zigbuild {
        // cargo finds its zigbuild subcommand, and cargo-zigbuild finds zig (`python -m
        // ziglang` of the venv), on PATH.
        let mut path = OsString::from(&dir);
        if let Some(rest) = std::env::var_os("PATH") {
            path.push(":");
            path.push(rest);
        }
        run_cargo(
            root,
            &[
                "zigbuild",
                "--release",
                "--lib",
                "-p",
                package,
                "--target",
                PORTABLE_TARGET,
            ],
            &[strip, ("PATH", path)],
        )?;
        let triple = PORTABLE_TARGET.trim_end_matches(".2.17");
        return Ok(Library {
            path: target.join(triple).join("release").join(library),
            glibc: GLIBC_BASELINE.into(),
        });
    }
    let host_target = target.join("host-glibc");
    run_cargo(
        root,
        &["build", "--release", "--lib", "-p", package],
        &[strip, ("CARGO_TARGET_DIR", host_target.clone().into())],
    )?;
    let glibc = host_glibc();
    let why = if host_glibc_only {
        "--host-glibc given".to_owned()
    } else {
        format!(
            "cargo-zigbuild not found (scripts/python-env.sh installs it into .venv/ for the \
             portable glibc {GLIBC_BASELINE} build)"
        )
    };
    eprintln!(
        "packaging: warning: {why}; the library is built against this machine's glibc {glibc} \
         and may not load where glibc is older."
    );
    Ok(Library {
        path: host_target.join("release").join(library),
        glibc,
    })
}

/// The FMU's `documentation/index.html`: what a tool user needs to run the model, with the
/// variable and log-category tables taken from the XML.
fn documentation(model: &Model, glibc: &str) -> String {
    let mut variables = String::new();
    for r in &model.rows {
        variables.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.name),
            escape(&r.value_reference),
            escape(&r.causality),
            escape(&r.variability),
            escape(&r.unit),
            escape(&r.start),
            escape(&r.description)
        ));
    }
    let mut categories = String::new();
    for (name, description) in &model.categories {
        categories.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td></tr>\n",
            escape(name),
            escape(description)
        ));
    }
    let head = format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>BrakeGroan FMU</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px;text-align:left}}
pre{{background:#f4f4f4;padding:0.5em}}</style></head><body>
<h1>BrakeGroan {version}</h1>
<p>{description}.</p>
<p>Version {version}. {copyright}. Licence: {license} (the full text is in
<code>documentation/LICENSE.txt</code>).</p>
<p>FMI 2.0 Co-Simulation, platform <code>linux64</code> (x86-64). The library is built against
glibc {glibc} and needs glibc {glibc} or newer on the machine that loads it; it links nothing but
the C library (libc, libm, libpthread, libdl, libgcc_s and the loader). Stick-slip switching is
located exactly inside <code>fmi2DoStep</code>, whatever communication step the importer uses.</p>
<p><img src="../model.png" alt="the four-degree-of-freedom model" style="max-width:100%"></p>
"#,
        version = escape(&model.version),
        description = escape(&model.description),
        copyright = escape(&model.copyright),
        license = escape(&model.license),
    );
    let body = r#"<h2>Model</h2>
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
<h2>Which brake force makes it groan: the slip line</h2>
<p>At rest the brake carries the whole load T = |driveTorque + slopeTorque|. It holds it while
the normal force is above the <b>slip line</b></p>
<pre>F_hat = T / (rb mu_s)      AT: 76.8 / (0.12 * 0.6) = 1066.67 N</pre>
<p>Creep groan is what happens when the force is released slowly through the slip line: the
rotor breaks away, the driveline and brake vibrate, the pair sticks again, and the stick-slip
can settle into a limit cycle while the force stays just below F_hat. The reference scenario
releases the brake as
Fn(t) = F_hat + 15 - 30 tanh(t / 0.4) N: first slip at t = 0.4 atanh(1/2) = 0.2197 s, then a
transient and a steady stick-slip limit cycle.</p>
<h2>Parameter sets</h2>
<p>The start values are the automatic-transmission (AT) vehicle. For the manual-transmission
(MT) vehicle on a slope, set these start values (all other parameters as AT) before
<code>fmi2ExitInitializationMode</code>, with the load on the tire instead of the drive:</p>
<table><tr><th></th><th>Jd</th><th>kd</th><th>ct</th><th>dd</th><th>dt</th><th>driveTorque</th><th>slopeTorque</th></tr>
<tr><td>AT (start values)</td><td>9.54</td><td>8788</td><td>13</td><td>23.9</td><td>200</td><td>76.8</td><td>0</td></tr>
<tr><td>MT</td><td>1.19</td><td>5385.8</td><td>12.25</td><td>6.14</td><td>600</td><td>0</td><td>76.8</td></tr></table>
<p>Both: Jr = 0.65, Jb = 0.189, Jt = 73.08 kg.m2, kb = 68000, kt = 22000 N.m/rad, cd = 1.15,
cb = 4.53 N.m.s/rad, rb = 0.12 m, mu_s = 0.6, mu_k = 0.4. Jb = 0.189 kg.m2 for AT too: the value
the published 95.4 Hz brake mode needs (one figure caption of the paper prints 0.119).
Inertias, stiffnesses and dampings are fixed after initialization; rb, mu_s and mu_k are tunable
(applied from the next step). Values outside physics (inertia, stiffness or rb &lt;= 0,
damping &lt; 0, mu_k &lt; 0, mu_s &lt; mu_k) are refused with fmi2Error and a message naming the
parameter.</p>
<h2>Inputs, input derivatives, output derivatives</h2>
<p>Each input is held over the communication step (zero-order hold) unless the importer sets its
first time derivative with <code>fmi2SetRealInputDerivatives</code> (order 1) before
<code>fmi2DoStep</code>: then it ramps linearly over that step (<code>canInterpolateInputs</code>).
Derivative orders other than 1 are refused. <code>fmi2GetRealOutputDerivatives</code> gives the
first derivatives of the outputs at the communication point (<code>maxOutputDerivativeOrder</code> = 1).
The FMU state can be got, set and serialized (<code>canGetAndSetFMUstate</code>,
<code>canSerializeFMUstate</code>); the communication step may vary from step to step.</p>
<h2>Results and the communication step</h2>
<p>Between switches the equations are linear, so the state is propagated exactly (matrix
exponential of the input-augmented system) and each switch is located to machine precision.
With the <b>same input samples</b> (the same values held, or ramped, between the same instants),
results at common communication points agree to rounding whatever communication step is used.
A different step usually means different input samples (a held force changes at other
instants), and then the results differ as the inputs do.</p>
<h2>Logging</h2>
<p>Messages go through the importer's logger callback. Turn them on with
<code>loggingOn = fmi2True</code> in <code>fmi2Instantiate</code>, or with
<code>fmi2SetDebugLogging(c, fmi2True, n, categories)</code>: n = 0 turns on every category,
otherwise only those named. In fmpy: <code>simulate_fmu(..., debug_logging=True,
logger=callback)</code>. Categories:</p>
<table><tr><th>category</th><th>what it logs</th></tr>
"#;
    let limits = r#"</table>
<p>Warnings and errors are always reported through the logger, whatever the categories;
<code>logEvents</code> (every stick/slip switch with its time and torques) needs logging on.</p>
<h2>Limits</h2>
<ul>
<li><b>Chattering.</b> A step with more than 16 switches per internal piece (for example a
brake force held exactly at the slip line with mu_s = mu_k) no longer resolves the dynamics: it
is refused with fmi2Error and a message, and the state is put back to the step's start.</li>
<li><b>Very long steps.</b> A step is cut into internal pieces of 0.5 rad of the fastest mode
(about 0.83 ms for AT), so its cost grows with its length (a 1000 s step takes about 0.1-0.6 s).
A step that would need more than 1e7 pieces (extremely stiff parameters or enormous steps) is
refused with fmi2Error.</li>
<li>Non-finite inputs, parameters or steps are refused with fmi2Error; the outputs are never
handed out non-finite as fine.</li>
</ul>
<h2>Variables</h2>
<table><tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
"#;
    let tail = r#"</table>
<h2>Reference</h2>
<p>The model is that of an SAE technical paper on brake creep groan: a four-degree-of-freedom,
friction-coupled torsional model of driveline and brake, reduced from detailed driveline models
of an automatic-transmission vehicle (drive torque at the torque converter) and a
manual-transmission vehicle (on a slope, driven by its weight), simulated with stick-slip
friction and a slowly released brake, and compared with on-vehicle accelerometer measurements
(groan impulses at about 75 Hz). Its published modal frequencies and damping ratios, limit cycles
(one stop per period for AT, three for MT) and impulse rate are reproduced.</p>
</body></html>
"#;
    format!("{head}{body}{categories}{limits}{variables}{tail}")
}

fn run() -> Result<PathBuf, String> {
    let root = workspace_root();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut out = None;
    let mut host_glibc_only = false;
    let mut rest = args.iter();
    while let Some(arg) = rest.next() {
        match arg.as_str() {
            "--out" => out = rest.next().map(PathBuf::from),
            "--host-glibc" => host_glibc_only = true,
            other => {
                return Err(format!(
                    "unknown argument {other:?} (--out PATH, --host-glibc)"
                ));
            }
        }
    }
    let out = out.unwrap_or_else(|| {
        target_dir(&root)
            .join("fmu")
            .join(format!("{MODEL_IDENTIFIER}.fmu"))
    });

    let library = build_library(&root, "brakegroan", host_glibc_only)?;
    let binary =
        std::fs::read(&library.path).map_err(|e| format!("{}: {e}", library.path.display()))?;
    let read = |path: PathBuf| std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()));
    let xml_path = root.join("modelDescription").join("modelDescription.xml");
    let xml =
        String::from_utf8(read(xml_path)?).map_err(|e| format!("modelDescription.xml: {e}"))?;
    let picture = read(root.join("packaging").join("model.png"))?;
    let license = read(root.join("LICENSE"))?;
    let html = documentation(&model(&xml)?, &library.glibc);

    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let library_entry = format!("binaries/linux64/{MODEL_IDENTIFIER}.so");
    let entries: [(&str, &[u8]); 5] = [
        ("modelDescription.xml", xml.as_bytes()),
        ("model.png", &picture),
        (&library_entry, &binary),
        ("documentation/index.html", html.as_bytes()),
        ("documentation/LICENSE.txt", &license),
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
