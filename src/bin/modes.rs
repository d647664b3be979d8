//! Modal frequencies and damping ratios of the slipping and sticking systems of any parameter
//! set: `modes [AT|MT] [name=value ...] [--json]`.
//!
//! The base set is the paper's automatic (AT, default) or manual (MT) transmission vehicle;
//! `name=value` pairs (FMU parameter names: Jd, Jr, Jb, Jt, kd, kb, kt, cd, cb, ct, dd, dt, rb,
//! mu_s, mu_k) override it. Prints a table, or with `--json` one JSON object (used by
//! scripts/paper/report.py to write docs/validation.md).

#![forbid(unsafe_code)]
use brakegroan::physics::{Mode, Parameters, modal_analysis};
use std::f64::consts::PI;
use std::process::ExitCode;

const USAGE: &str = "usage: modes [AT|MT] [name=value ...] [--json]
  AT|MT       base parameter set: the paper's automatic (default) or manual transmission vehicle
  name=value  override a parameter (Jd Jr Jb Jt kd kb kt cd cb ct dd dt rb mu_s mu_k; SI units)
  --json      machine-readable output";

/// Relative size below which a real eigenvalue counts as the rigid-body (zero) eigenvalue.
const RIGID_BODY: f64 = 1e-9;

struct Request {
    scenario: &'static str,
    parameters: Parameters,
    overrides: Vec<(&'static str, f64)>,
    json: bool,
}

fn slot<'a>(p: &'a mut Parameters, name: &str) -> Option<(&'static str, &'a mut f64)> {
    Some(match name {
        "Jd" => ("Jd", &mut p.jd),
        "Jr" => ("Jr", &mut p.jr),
        "Jb" => ("Jb", &mut p.jb),
        "Jt" => ("Jt", &mut p.jt),
        "kd" => ("kd", &mut p.kd),
        "kb" => ("kb", &mut p.kb),
        "kt" => ("kt", &mut p.kt),
        "cd" => ("cd", &mut p.cd),
        "cb" => ("cb", &mut p.cb),
        "ct" => ("ct", &mut p.ct),
        "dd" => ("dd", &mut p.dd),
        "dt" => ("dt", &mut p.dt),
        "rb" => ("rb", &mut p.rb),
        "mu_s" => ("mu_s", &mut p.mu_s),
        "mu_k" => ("mu_k", &mut p.mu_k),
        _ => return None,
    })
}

fn parse(args: &[String]) -> Result<Option<Request>, String> {
    let mut request = Request {
        scenario: "AT",
        parameters: Parameters::AUTOMATIC,
        overrides: Vec::new(),
        json: false,
    };
    let mut assignments = Vec::new();
    for (i, arg) in args.iter().enumerate() {
        match arg.as_str() {
            "-h" | "--help" => return Ok(None),
            "--json" => request.json = true,
            "AT" | "MT" if i == 0 => {
                (request.scenario, request.parameters) = if arg == "AT" {
                    ("AT", Parameters::AUTOMATIC)
                } else {
                    ("MT", Parameters::MANUAL)
                }
            }
            "AT" | "MT" => return Err(format!("{arg}: the base set must be the first argument")),
            _ => match arg.split_once('=') {
                Some((name, value)) => assignments.push((name, value)),
                None => return Err(format!("{arg}: expected AT, MT, name=value or --json")),
            },
        }
    }
    for (name, text) in assignments {
        let value: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("{name}={text}: not a number"))?;
        let (name, field) = slot(&mut request.parameters, name).ok_or_else(|| {
            format!(
                "{name}: unknown parameter (known: {})",
                Parameters::AUTOMATIC.named().map(|(n, _)| n).join(" ")
            )
        })?;
        *field = value;
        request.overrides.retain(|(n, _)| *n != name);
        request.overrides.push((name, value));
    }
    request.parameters.validate().map_err(|e| format!("{e}"))?;
    Ok(Some(request))
}

/// What kind of eigenvalue a mode is.
fn kind(mode: &Mode, scale: f64) -> &'static str {
    if mode.damped_hz > 0.0 {
        "oscillatory"
    } else if mode.undamped_hz <= RIGID_BODY * scale {
        "rigid-body"
    } else {
        "real"
    }
}

/// The eigenvalue (1/s) a mode was made from.
fn eigenvalue(mode: &Mode) -> (f64, f64) {
    let magnitude = 2.0 * PI * mode.undamped_hz;
    (-mode.damping_ratio * magnitude, 2.0 * PI * mode.damped_hz)
}

fn scale(modes: &[Mode]) -> f64 {
    modes.iter().map(|m| m.undamped_hz).fold(0.0, f64::max)
}

fn table(request: &Request, slipping: &[Mode], sticking: &[Mode]) {
    let name = match request.scenario {
        "AT" => "automatic transmission",
        _ => "manual transmission",
    };
    println!("Modes of the {} parameter set ({name})", request.scenario);
    if request.overrides.is_empty() {
        println!("overrides: none");
    } else {
        let list: Vec<String> = request
            .overrides
            .iter()
            .map(|(n, v)| format!("{n}={v}"))
            .collect();
        println!("overrides: {}", list.join(" "));
    }
    println!();
    println!(
        "{:<9} {:>4}  {:<12} {:>12} {:>14} {:>14}  {:>24}",
        "state",
        "mode",
        "kind",
        "damped (Hz)",
        "undamped (Hz)",
        "damping ratio",
        "eigenvalue (1/s)"
    );
    for (state, modes) in [("slipping", slipping), ("sticking", sticking)] {
        let s = scale(modes);
        for (i, mode) in modes.iter().enumerate() {
            let (re, im) = eigenvalue(mode);
            let kind = kind(mode, s);
            let (damped, ratio, eig) = match kind {
                "oscillatory" => (
                    format!("{:.3}", mode.damped_hz),
                    format!("{:.4}", mode.damping_ratio),
                    format!("{re:.4} +/- {im:.4}i"),
                ),
                "rigid-body" => ("-".to_owned(), "-".to_owned(), "0".to_owned()),
                _ => (
                    "-".to_owned(),
                    format!("{:.4}", mode.damping_ratio),
                    format!("{re:.4}"),
                ),
            };
            println!(
                "{:<9} {:>4}  {:<12} {:>12} {:>14.3} {:>14}  {:>24}",
                state,
                i + 1,
                kind,
                damped,
                mode.undamped_hz,
                ratio,
                eig
            );
        }
    }
    println!();
    println!(
        "damped = |Im lambda| / 2 pi, undamped = |lambda| / 2 pi, damping ratio = -Re lambda / |lambda|"
    );
}

/// A float as JSON (finite by construction: validated parameters, eigenvalues of them).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".to_owned()
    }
}

fn json_modes(modes: &[Mode]) -> String {
    let s = scale(modes);
    let items: Vec<String> = modes
        .iter()
        .map(|m| {
            let (re, im) = eigenvalue(m);
            let kind = kind(m, s);
            // A rigid-body mode (eigenvalue 0) has no damping ratio: -Re/|lambda| is 0/0.
            let damping_ratio = if kind == "rigid-body" {
                "null".to_owned()
            } else {
                num(m.damping_ratio)
            };
            format!(
                "{{\"kind\": \"{}\", \"damped_hz\": {}, \"undamped_hz\": {}, \"damping_ratio\": {}, \"eigenvalue\": [{}, {}]}}",
                kind,
                num(m.damped_hz),
                num(m.undamped_hz),
                damping_ratio,
                num(re),
                num(im)
            )
        })
        .collect();
    format!("[\n    {}\n  ]", items.join(",\n    "))
}

fn json(request: &Request, slipping: &[Mode], sticking: &[Mode]) {
    let pairs = |list: &[(&str, f64)]| -> String {
        list.iter()
            .map(|(n, v)| format!("\"{n}\": {}", num(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("{{");
    println!("  \"scenario\": \"{}\",", request.scenario);
    println!(
        "  \"parameters\": {{{}}},",
        pairs(&request.parameters.named())
    );
    println!("  \"overrides\": {{{}}},", pairs(&request.overrides));
    println!("  \"slipping\": {},", json_modes(slipping));
    println!("  \"sticking\": {}", json_modes(sticking));
    println!("}}");
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let request = match parse(&args) {
        Ok(Some(request)) => request,
        Ok(None) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(message) => {
            eprintln!("modes: {message}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let analysis = modal_analysis(&request.parameters);
    if request.json {
        json(&request, &analysis.slipping, &analysis.sticking);
    } else {
        table(&request, &analysis.slipping, &analysis.sticking);
    }
    ExitCode::SUCCESS
}
