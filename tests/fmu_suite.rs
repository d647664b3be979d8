//! The FMU-level pytest suite (tests/python) as one Rust test, so that mutation testing can run
//! it against each mutant (`scripts/mutants.sh --pytest`): packages this tree's FMU and runs
//! pytest on it. Ignored in ordinary runs: `scripts/test.sh` runs pytest itself.
#![forbid(unsafe_code)]

use std::process::Command;

#[test]
#[ignore = "packages the FMU in release and runs all of tests/python: scripts/mutants.sh --pytest"]
fn fmu_level_pytest_suite() {
    let root = env!("CARGO_MANIFEST_DIR");
    let python =
        std::env::var("BRAKEGROAN_PYTHON").unwrap_or_else(|_| format!("{root}/.venv/bin/python"));
    // A target directory of its own: the `cargo test` running this one holds the usual one.
    let packaged = Command::new(env!("CARGO"))
        .args(["run", "--quiet", "--release", "-p", "packaging"])
        .env("CARGO_TARGET_DIR", format!("{root}/target/fmu-suite"))
        .current_dir(root)
        .output()
        .expect("cargo runs");
    assert!(
        packaged.status.success(),
        "packaging failed: {}",
        String::from_utf8_lossy(&packaged.stderr)
    );
    let stdout = String::from_utf8_lossy(&packaged.stdout);
    let fmu = stdout
        .lines()
        .last()
        .expect("packaging prints the FMU's path");
    let status = Command::new(&python)
        .args(["-m", "pytest", "-q", "-x", "tests/python"])
        .env("BRAKEGROAN_FMU", fmu)
        .current_dir(root)
        .status()
        .expect("python runs");
    assert!(status.success(), "the FMU-level pytest suite failed");
}
