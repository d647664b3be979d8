//! Builds the release cdylibs and packs one FMU per model into `target/fmu/`:
//! `HydraulicBrake.fmu` and `BrakeGroan.fmu`, each with its modelDescription.xml, its
//! `binaries/linux64/<model>.so`, `documentation/index.html` (generated from the XML, so the
//! variable table cannot disagree with the FMU) with the licence, and `model.png` where the
//! model has a schematic. Prints the path of every FMU, one a line, BrakeGroan's last (scripts
//! take the last line).
//!
//! The libraries are built against the glibc 2.17 baseline (manylinux2014) with cargo-zigbuild,
//! which `scripts/python-env.sh` installs into `.venv/`. Without it (or with `--host-glibc`)
//! they are built against this machine's glibc, with a warning.
//!
//! Then, with both FMUs packed, it writes `BrakeSystem.ssp` beside them (ssp.rs).
//!
//! Each model is packed a second time as an FMI 3.0 FMU into `fmi3/` of the same directory:
//! its FMI 3.0 cdylib (built on its own, so that it exports the fmi3 functions only) as
//! `binaries/x86_64-linux/<model>.so`, and a modelDescription.xml generated from the FMI 2.0
//! one ([`fmi3`]). Their paths go to stderr.
//!
//! `cargo run --release -p packaging [-- --out-dir DIR] [--host-glibc]`

#![forbid(unsafe_code)]

mod fmi3;
mod pages;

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

/// The oldest glibc the portable library needs (manylinux2014: RHEL/CentOS 7 and newer).
const GLIBC_BASELINE: &str = "2.17";
/// cargo-zigbuild's target: x86-64 Linux, linked against the glibc 2.17 symbol versions.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// One FMU to pack.
struct ModelPackage {
    /// Model identifier: the FMU's file name and its binary's.
    identifier: &'static str,
    /// The cargo package that builds its cdylib (`lib<package>.so`, dashes as underscores).
    package: &'static str,
    /// The cargo package that builds its FMI 3.0 cdylib.
    fmi3_package: &'static str,
    /// Its modelDescription.xml, relative to the workspace root.
    xml: &'static str,
    /// Its schematic, packed as the FMU's `model.png`, relative to the workspace root.
    picture: Option<&'static str>,
    /// documentation/index.html: what the model is (before the log categories), its limits
    /// (before the variables) and its reference (at the end).
    about: &'static str,
    limits: &'static str,
    reference: &'static str,
}

/// Every FMU, in the order their paths are printed: BrakeGroan last.
const MODELS: &[ModelPackage] = &[
    ModelPackage {
        identifier: "HydraulicBrake",
        package: "hydraulic-brake",
        fmi3_package: "hydraulic-brake-fmi3",
        xml: "hydraulic-brake/modelDescription/modelDescription.xml",
        picture: None,
        about: pages::HYDRAULIC_BRAKE_ABOUT,
        limits: pages::HYDRAULIC_BRAKE_LIMITS,
        reference: pages::HYDRAULIC_BRAKE_REFERENCE,
    },
    ModelPackage {
        identifier: "BrakeGroan",
        package: "brakegroan",
        fmi3_package: "brakegroan-fmi3",
        xml: "modelDescription/modelDescription.xml",
        picture: Some("packaging/model.png"),
        about: pages::BRAKE_GROAN_ABOUT,
        limits: pages::BRAKE_GROAN_LIMITS,
        reference: pages::BRAKE_GROAN_REFERENCE,
    },
];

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

/// Where the built shared libraries are, and the glibc they need on the machine that loads them.
struct Library {
    dir: PathBuf,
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

/// Builds the models' shared libraries, release, symbols stripped: against glibc 2.17 with
/// cargo-zigbuild where it is installed (and `host_glibc_only` is false), else against this
/// machine's glibc, with a warning. Each kind has its own target directory, so neither rebuilds
/// the other. Returns the directory holding the libraries and the glibc they need.
fn build_libraries(
    root: &Path,
    packages: &[&str],
    host_glibc_only: bool,
) -> Result<Library, String> {
    let target = target_dir(root);
    let strip = ("CARGO_PROFILE_RELEASE_STRIP", OsString::from("symbols"));
    let mut args = vec!["--release", "--lib"];
    for package in packages {
        args.extend(["-p", package]);
    }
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
        let zigbuild: Vec<&str> = ["zigbuild"]
            .into_iter()
            .chain(args.iter().copied())
            .chain(["--target", PORTABLE_TARGET])
            .collect();
        run_cargo(root, &zigbuild, &[strip, ("PATH", path)])?;
        let triple = PORTABLE_TARGET.trim_end_matches(".2.17");
        return Ok(Library {
            dir: target.join(triple).join("release"),
            glibc: GLIBC_BASELINE.into(),
        });
    }
    let host_target = target.join("host-glibc");
    run_cargo(
        root,
        &[["build"].as_slice(), &args].concat(),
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
        dir: host_target.join("release"),
        glibc,
    })
}

/// The FMI version an FMU is packed for.
struct Fmi {
    version: &'static str,
    /// The directory of its binary under `binaries/`.
    platform: &'static str,
    prefix: &'static str,
    instantiate: &'static str,
    /// Its `modelDescription.xml` from the model's FMI 2.0 one.
    model_description: fn(&str) -> Result<String, String>,
    /// The model pages' text with FMI 2.0 function names replaced by this version's.
    rename: fn(&str) -> String,
}

/// FMI 2.0 names in the model pages and their FMI 3.0 equivalents (input derivatives have
/// none: the pages keep that FMI 2.0 name, and say FMI 3.0 has no input derivatives).
const FMI3_NAMES: [(&str, &str); 4] = [
    ("fmi2DoStep", "fmi3DoStep"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
    ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
    ("fmi2Error", "fmi3Error"),
];

const FMI2: Fmi = Fmi {
    version: "2.0",
    platform: "linux64",
    prefix: "fmi2",
    instantiate: "fmi2Instantiate",
    model_description: |xml| Ok(xml.to_owned()),
    rename: str::to_owned,
};

const FMI3: Fmi = Fmi {
    version: "3.0",
    platform: "x86_64-linux",
    prefix: "fmi3",
    instantiate: "fmi3InstantiateCoSimulation",
    model_description: fmi3::model_description,
    rename: |text| {
        FMI3_NAMES
            .iter()
            .fold(text.to_owned(), |t, (fmi2, fmi3)| t.replace(fmi2, fmi3))
    },
};

/// What the documentation says about the two FMI versions, the same in every FMU.
const WHICH_VERSION: &str = r#"<h2>FMI 2.0 or FMI 3.0</h2>
<p>The model ships as two FMUs with the same variables and results: FMI 2.0
(<code>binaries/linux64</code>) and FMI 3.0 (<code>binaries/x86_64-linux</code>, in the
<code>fmi3/</code> directory beside the FMI 2.0 FMU). Pick <b>FMI 2.0</b> for importers without
FMI 3.0 and when the importer ramps inputs over a step
(<code>fmi2SetRealInputDerivatives</code>; FMI 3.0 has no input derivatives). Pick <b>FMI 3.0</b>
when the importer can react to events inside a step: at each discrete event the model reports
inside <code>fmi3DoStep</code> (BrakeGroan: each stick-slip switch) the FMU calls the importer's
<code>intermediateUpdate</code> callback with the event time, and with
<code>earlyReturnAllowed</code> the importer can ask it to return at that instant
(<code>earlyReturn</code>, <code>lastSuccessfulTime</code>; with <code>eventModeUsed</code> it
returns at every event with <code>eventHandlingNeeded</code>). Without these, the FMI 3.0 FMU
gives the FMI 2.0 FMU's results bit for bit. FMI 3.0 adds the independent variable
<code>time</code> (value reference 0).</p>
"#;

/// The FMU's `documentation/index.html`: what a tool user needs to run the model, with the
/// variable and log-category tables taken from the XML.
fn documentation(package: &ModelPackage, model: &Model, glibc: &str, fmi: &Fmi) -> String {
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
    let ModelPackage {
        identifier,
        about,
        limits,
        reference,
        ..
    } = package;
    let (about, limits) = ((fmi.rename)(about), (fmi.rename)(limits));
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{identifier} FMU</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px;text-align:left}}
pre{{background:#f4f4f4;padding:0.5em}}</style></head><body>
<h1>{identifier} {version}</h1>
<p>{description}.</p>
<p>Version {version}. {copyright}. Licence: {license} (the full text is in
<code>documentation/LICENSE.txt</code>).</p>
<p>FMI {fmi_version} Co-Simulation, platform <code>{platform}</code> (x86-64). The library is built against
glibc {glibc} and needs glibc {glibc} or newer on the machine that loads it; it links nothing but
the C library (libc, libm, libpthread, libdl, libgcc_s and the loader).</p>
{which_version}{about}<h2>Logging</h2>
<p>Messages go through the importer's logger callback. Turn them on with
<code>loggingOn = {f}True</code> in <code>{instantiate}</code>, or with
<code>{f}SetDebugLogging(c, {f}True, n, categories)</code>: n = 0 turns on every category,
otherwise only those named. In fmpy: <code>simulate_fmu(..., debug_logging=True,
logger=callback)</code>. Categories:</p>
<table><tr><th>category</th><th>what it logs</th></tr>
{categories}</table>
<p>Warnings and errors are always reported through the logger, whatever the categories;
<code>logEvents</code> needs logging on.</p>
{limits}<h2>Variables</h2>
<table><tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
{variables}</table>
{reference}</body></html>
"#,
        version = escape(&model.version),
        description = escape(&model.description),
        copyright = escape(&model.copyright),
        license = escape(&model.license),
        fmi_version = fmi.version,
        platform = fmi.platform,
        f = fmi.prefix,
        instantiate = fmi.instantiate,
        which_version = WHICH_VERSION,
    )
}

/// Packs `package`'s FMU into `dir` from its library in `library.dir`; returns the FMU's path.
fn pack(
    package: &ModelPackage,
    root: &Path,
    library: &Library,
    dir: &Path,
    fmi: &Fmi,
) -> Result<PathBuf, String> {
    let read = |path: PathBuf| std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()));
    let cargo_package = if fmi.version == FMI3.version {
        package.fmi3_package
    } else {
        package.package
    };
    let binary = read(
        library
            .dir
            .join(format!("lib{}.so", cargo_package.replace('-', "_"))),
    )?;
    let fmi2_xml = String::from_utf8(read(root.join(package.xml))?)
        .map_err(|e| format!("{}: {e}", package.xml))?;
    let xml = (fmi.model_description)(&fmi2_xml)?;
    let picture = package.picture.map(|p| read(root.join(p))).transpose()?;
    let license = read(root.join("LICENSE"))?;
    let html = documentation(package, &model(&fmi2_xml)?, &library.glibc, fmi);

    let out = dir.join(format!("{}.fmu", package.identifier));
    let file = File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let library_entry = format!("binaries/{}/{}.so", fmi.platform, package.identifier);
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", xml.as_bytes())];
    if let Some(picture) = &picture {
        entries.push(("model.png", picture));
    }
    entries.extend([
        (library_entry.as_str(), binary.as_slice()),
        ("documentation/index.html", html.as_bytes()),
        ("documentation/LICENSE.txt", &license),
    ]);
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
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut dir = None;
    let mut host_glibc_only = false;
    let mut rest = args.iter();
    while let Some(arg) = rest.next() {
        match arg.as_str() {
            "--out-dir" => dir = rest.next().map(PathBuf::from),
            "--host-glibc" => host_glibc_only = true,
            other => {
                return Err(format!(
                    "unknown argument {other:?} (--out-dir DIR, --host-glibc)"
                ));
            }
        }
    }
    let dir = dir.unwrap_or_else(|| target_dir(&root).join("fmu"));
    let packages: Vec<&str> = MODELS.iter().map(|m| m.package).collect();
    let library = build_libraries(&root, &packages, host_glibc_only)?;
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let fmus = MODELS
        .iter()
        .map(|m| pack(m, &root, &library, &dir, &FMI2))
        .collect::<Result<Vec<_>, _>>()?;
    ssp::write_brake_system(&dir)?;

    // FMI 3.0: built by a cargo run of its own, so that the models' fmi2 features stay off
    // and the FMI 3.0 libraries export the fmi3 functions only.
    let packages: Vec<&str> = MODELS.iter().map(|m| m.fmi3_package).collect();
    let library = build_libraries(&root, &packages, host_glibc_only)?;
    let dir3 = dir.join("fmi3");
    std::fs::create_dir_all(&dir3).map_err(|e| format!("{}: {e}", dir3.display()))?;
    for m in MODELS {
        let path = pack(m, &root, &library, &dir3, &FMI3)?;
        eprintln!("packaging: FMI 3.0 FMU {}", path.display());
    }
    Ok(fmus)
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
