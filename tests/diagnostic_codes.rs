//! Every diagnostic code in the source is documented in docs/diagnostics.md.

use std::collections::BTreeSet;
use std::path::Path;

/// The `"mgr::area::name"` literals of a text.
fn codes_in(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("\"mgr::") {
        let tail = &rest[i + 1..];
        let end = tail
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == ':' || c == '-' || c == '_'))
            .unwrap_or(tail.len());
        let code = &tail[..end];
        // A prefix such as `"mgr::sim::"` (stripped from codes to make keys) is not a code.
        if tail[end..].starts_with('"') && code.matches("::").count() == 2 && !code.ends_with("::")
        {
            out.insert(code.to_string());
        }
        rest = &tail[end..];
    }
    out
}

fn source_codes(dir: &Path, out: &mut BTreeSet<String>) {
    for e in std::fs::read_dir(dir).expect("src/ is readable") {
        let p = e.expect("a directory entry").path();
        if p.is_dir() {
            source_codes(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&p).expect("a source file is readable");
            // Codes that only unit tests mention are not the program's.
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            out.extend(codes_in(code));
        }
    }
}

#[test]
fn every_code_is_documented() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut codes = BTreeSet::new();
    source_codes(&root.join("src"), &mut codes);
    assert!(codes.len() > 100, "found only {} codes", codes.len());
    let doc = std::fs::read_to_string(root.join("docs/diagnostics.md")).expect("the table exists");
    let missing: Vec<String> = codes
        .iter()
        .filter(|c| !doc.contains(&format!("`{c}`")))
        .map(|c| format!("| `{c}` | … |"))
        .collect();
    assert!(
        missing.is_empty(),
        "codes not in docs/diagnostics.md; add rows to its table:\n{}",
        missing.join("\n")
    );
}

#[test]
fn codes_are_found_in_text() {
    let text =
        r#"Diagnostic::error("mgr::eval::arity", "x"); let s = "mgr::not a code"; "mgr::a::b-c""#;
    let found: Vec<String> = codes_in(text).into_iter().collect();
    assert_eq!(found, ["mgr::a::b-c", "mgr::eval::arity"]);
}
