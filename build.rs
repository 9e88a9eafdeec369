//! Records the commit the crate is built from (`AGVPLAN_COMMIT`), for `agvplan --version` and
//! `agvplan.__version__`: a figure can then be traced to the code that wrote it. Outside a git
//! checkout (a source archive) the commit is `unknown`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let commit =
        git(root, &["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=AGVPLAN_COMMIT={commit}");
    // Built again when HEAD moves (a commit, a checkout). The files are found without git, so a
    // build whose git call failed once (a lock, a sandbox) is not stuck with `unknown`.
    if let Some(dir) = git_dir(root) {
        println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
        let head = std::fs::read_to_string(dir.join("HEAD")).unwrap_or_default();
        if let Some(reference) = head.trim().strip_prefix("ref: ") {
            let common = common_dir(&dir);
            println!(
                "cargo:rerun-if-changed={}",
                common.join(reference).display()
            );
        }
        let common = common_dir(&dir);
        println!(
            "cargo:rerun-if-changed={}",
            common.join("packed-refs").display()
        );
    }
    println!("cargo:rerun-if-changed=build.rs");
}

/// The output of `git args` run in `root`, if git ran and succeeded.
fn git(root: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(root)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The checkout's git directory: `.git` itself, or where a worktree's `.git` file points.
fn git_dir(root: &Path) -> Option<PathBuf> {
    let dot_git = root.join(".git");
    if dot_git.is_dir() {
        return Some(dot_git);
    }
    let text = std::fs::read_to_string(&dot_git).ok()?;
    let target = PathBuf::from(text.trim().strip_prefix("gitdir: ")?);
    Some(if target.is_absolute() {
        target
    } else {
        root.join(target)
    })
}

/// Where a worktree keeps its branches (its `commondir`), or `dir` itself.
fn common_dir(dir: &Path) -> PathBuf {
    match std::fs::read_to_string(dir.join("commondir")) {
        Ok(text) => dir.join(text.trim()),
        Err(_) => dir.to_path_buf(),
    }
}
