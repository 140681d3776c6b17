//! What the command-line tests share: running the binary and a scratch folder.

#![allow(dead_code)] // each test file uses what it needs

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run `placebench` with `args` and the environment variables `env`.
pub fn placebench_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_placebench"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("the placebench binary runs")
}

/// The standard output of a run that must succeed.
pub fn ok(output: Output) -> String {
    assert!(
        output.status.success(),
        "placebench failed: {}\n{}",
        String::from_utf8_lossy(&output.stderr),
        String::from_utf8_lossy(&output.stdout)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A fresh, empty folder `placebench-KIND-TEST-PID` in the temporary folder.
pub fn scratch(kind: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("placebench-{kind}-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A path as the text of an argument.
pub fn text(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}
