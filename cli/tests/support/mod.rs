//! What the `gcfseg` program's test files share: scratch folders, running the binary, and
//! reading what it wrote.
#![allow(dead_code)]

use gcfseg_cli::app::outputs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty folder for one test (named after the test file too, so that the test
/// binaries, which run at the same time, never share one).
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "gcfseg-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the program with `args` in `cwd`.
pub fn gcfseg(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gcfseg"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run gcfseg")
}

/// A run that must have succeeded; its standard output.
pub fn ok(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A run that must fail with exit `code` and one line on stderr containing `needle`.
pub fn fails(args: &[&str], cwd: &Path, code: i32, needle: &str) {
    let out = gcfseg(args, cwd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    assert!(
        lines[0].starts_with("gcfseg: error: "),
        "{args:?}: {stderr}"
    );
    assert!(
        lines[0].contains(needle),
        "{args:?}: '{needle}' not in {stderr}"
    );
}

/// A labels file (one per line, -1 for no label).
pub fn read_labels(path: &Path) -> Vec<u32> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: i64 = l.parse().unwrap();
            if v < 0 { gcfseg::NO_LABEL } else { v as u32 }
        })
        .collect()
}

/// The summary.json a run wrote into `dir`.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(outputs::SUMMARY)).unwrap()).unwrap()
}
