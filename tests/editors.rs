//! The editor grammars checked by real engines: the VS Code TextMate grammar through
//! vscode-textmate and vscode-oniguruma (Node, `npm ci` in editors/), and the vim syntax through
//! a headless vim. Every example and standard-library file must tokenise without an invalid or
//! error scope. Without Node (or its packages) the TextMate check is skipped and says so, unless
//! `MGR_REQUIRE_NODE` is set (CI sets it); without vim the vim check is skipped.

use std::path::{Path, PathBuf};
use std::process::Command;

fn on_path(name: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join(name).is_file()))
}

fn mgr_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["examples", "stdlib"] {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "mgr") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 20, "{} files", files.len());
    files
}

#[test]
fn the_textmate_grammar_tokenises_every_file_without_invalid_scopes() {
    let ready = on_path("node") && Path::new("editors/node_modules/vscode-textmate").is_dir();
    if !ready {
        if std::env::var_os("MGR_REQUIRE_NODE").is_some() {
            panic!("MGR_REQUIRE_NODE is set but node or editors/node_modules is missing (run `npm ci` in editors/)");
        }
        eprintln!("SKIPPED: node or editors/node_modules is missing (`npm ci` in editors/): the TextMate grammar was not checked");
        return;
    }
    let out = Command::new("node")
        .arg("editors/test/tokenize.mjs")
        .output()
        .expect("node runs");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_vim_syntax_marks_no_error_in_any_file_and_marks_bad_units() {
    if !on_path("vim") {
        eprintln!("SKIPPED: vim is not installed: the vim syntax was not checked");
        return;
    }
    let dir = std::env::temp_dir().join(format!("mgr-vim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let known = dir.join("known.mgr");
    std::fs::write(&known, "let a = 1e3 + 2.5e-3mm + 1e-9\nlet b = 20px\n").unwrap();
    let report = dir.join("report.txt");
    let mut cmd = Command::new("vim");
    cmd.args(["-Es", "-N", "-u", "NONE", "-i", "NONE", "-S"])
        .arg("editors/test/vim-syntax.vim")
        .arg("--")
        .arg(&report)
        .arg(&known)
        .args(mgr_files());
    let status = cmd.status().expect("vim runs");
    assert!(status.success(), "vim exited with {status}");
    let found = std::fs::read_to_string(&report).unwrap();
    let known_name = known.display().to_string();
    let (ours, others): (Vec<&str>, Vec<&str>) =
        found.lines().partition(|l| l.starts_with(&known_name));
    assert!(
        others.is_empty(),
        "error groups in files:\n{}",
        others.join("\n")
    );
    // `px` of `20px` on line 2, and nothing on line 1 (numbers with exponents).
    assert_eq!(
        ours,
        vec![
            format!("{known_name}:2:11: mgrBadUnit p"),
            format!("{known_name}:2:12: mgrBadUnit x")
        ],
        "{found}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
