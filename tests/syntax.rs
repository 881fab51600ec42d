//! The front end's tests: one snapshot per fixture file.
//!
//! - `tests/fixtures/parse/ok/*.mgr` must parse without diagnostics; the snapshot is the
//!   S-expression print of the program.
//! - `tests/fixtures/parse/err/*.mgr` must produce diagnostics, with the codes named on the
//!   file's first line (`// expect: unknown-unit, ...`); the snapshot is the rendered
//!   diagnostics followed by the recovered program.
//!
//! Before a snapshot is compared, every span in the tree is checked: inside the source, on
//! character boundaries, and covering the spans of its children.
//!
//! Update snapshots with `INSTA_UPDATE=always cargo test --test all syntax::` and read the diff.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use mgr::diag::{Diagnostic, SourceFile, Span};
use mgr::syntax::ast::*;
use mgr::syntax::{errors, lexer, parse, print};

fn fixtures(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/parse")
        .join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mgr"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no fixtures in {}", dir.display());
    files
}

fn load(path: &Path) -> (String, Arc<SourceFile>) {
    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
    let text = std::fs::read_to_string(path).unwrap();
    (stem.clone(), SourceFile::new(format!("{stem}.mgr"), text))
}

#[test]
fn ok_fixtures() {
    for path in fixtures("ok") {
        let (stem, file) = load(&path);
        let (program, diags) = parse(&file);
        let rendered: String = diags.iter().map(Diagnostic::render_plain).collect();
        assert!(
            diags.is_empty(),
            "{stem}.mgr should parse cleanly:\n{rendered}"
        );
        check_spans(&file.text, &program);
        insta::with_settings!({ input_file => &path, omit_expression => true }, {
            insta::assert_snapshot!(format!("ok_{stem}"), print::program(&program));
        });
    }
}

#[test]
fn err_fixtures() {
    for path in fixtures("err") {
        let (stem, file) = load(&path);
        let (program, diags) = parse(&file);
        assert!(!diags.is_empty(), "{stem}.mgr should have errors");
        check_spans(&file.text, &program);
        check_diagnostics(&stem, &file, &diags);

        let first = file.text.lines().next().unwrap_or_default();
        let expect = first
            .strip_prefix("// expect:")
            .unwrap_or_else(|| panic!("{stem}.mgr: first line must be `// expect: CODE, ...`"));
        for code in expect.split(',').map(str::trim) {
            let full = format!("mgr::syntax::{code}");
            assert!(
                diags.iter().any(|d| d.code == full),
                "{stem}.mgr: no diagnostic with code {full}"
            );
        }

        let mut out: String = diags.iter().map(Diagnostic::render_plain).collect();
        out.push_str("--- recovered program\n");
        out.push_str(&print::program(&program));
        insta::with_settings!({ input_file => &path, omit_expression => true }, {
            insta::assert_snapshot!(format!("err_{stem}"), out);
        });
    }
}

fn check_diagnostics(stem: &str, file: &Arc<SourceFile>, diags: &[Diagnostic]) {
    for d in diags {
        assert!(d.is_error(), "{stem}: {}", d.message);
        assert!(
            d.code.starts_with("mgr::syntax::"),
            "{stem}: code {}",
            d.code
        );
        assert!(
            errors::CODES.contains(&d.code),
            "{stem}: undocumented code {}",
            d.code
        );
        assert!(!d.labels.is_empty(), "{stem}: `{}` has no label", d.message);
        assert!(
            d.source.as_ref().is_some_and(|s| Arc::ptr_eq(s, file)),
            "{stem}: `{}` is not attached to the file",
            d.message
        );
        for l in &d.labels {
            assert_span(&file.text, l.span, "label");
        }
        // Message style: lower case, no final period.
        let m = &d.message;
        assert!(!m.ends_with('.'), "{stem}: message ends with a period: {m}");
        assert!(
            !m.starts_with(|c: char| c.is_uppercase()),
            "{stem}: message starts in upper case: {m}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Span validation

fn assert_span(src: &str, s: Span, what: &str) {
    let (a, b) = (s.start as usize, s.end as usize);
    assert!(
        a <= b && b <= src.len(),
        "{what} span {a}..{b} outside 0..{}",
        src.len()
    );
    assert!(
        src.is_char_boundary(a) && src.is_char_boundary(b),
        "{what} span {a}..{b} not on character boundaries"
    );
}

fn covers(parent: Span, child: Span, what: &str) {
    assert!(
        parent.start <= child.start && child.end <= parent.end,
        "{what}: parent {:?} does not cover child {:?}",
        parent,
        child
    );
}

fn check_spans(src: &str, p: &Program) {
    let mut last_end = 0;
    for s in &p.stmts {
        assert!(
            s.span.start >= last_end,
            "statements overlap at {:?}",
            s.span
        );
        last_end = s.span.end;
        check_stmt(src, s);
    }
}

fn check_stmt(src: &str, s: &Stmt) {
    assert_span(src, s.span, "statement");
    let sp = s.span;
    match &s.kind {
        StmtKind::Let { name, value } => {
            check_ident(src, sp, name);
            check_expr(src, sp, value);
        }
        StmtKind::Fn { name, params, body } => {
            check_ident(src, sp, name);
            check_params(src, sp, params);
            check_block(src, sp, body);
        }
        StmtKind::Use { target } => match target {
            UseTarget::Module(m) => check_ident(src, sp, m),
            UseTarget::File(f) => {
                assert_span(src, f.span, "string");
                covers(sp, f.span, "use");
            }
        },
        StmtKind::Emit { value, name, over } => {
            check_expr(src, sp, value);
            if let Some(n) = name {
                covers(sp, n.span, "emit as");
            }
            if let Some(o) = over {
                check_expr(src, sp, o);
            }
        }
        StmtKind::Rule { name, rule } => {
            check_ident(src, sp, name);
            check_rule(src, sp, rule);
        }
        StmtKind::Param(p) => {
            check_ident(src, sp, &p.name);
            check_expr(src, sp, &p.default);
            check_expr(src, sp, &p.domain);
            if let Some(step) = &p.step {
                check_ident(src, sp, &step.word);
                check_expr(src, sp, &step.value);
            }
        }
        StmtKind::Metric { name, value } => {
            check_ident(src, sp, name);
            check_expr(src, sp, value);
        }
        StmtKind::Expr(e) => check_expr(src, sp, e),
        StmtKind::Error => {}
    }
}

fn check_ident(src: &str, parent: Span, i: &Ident) {
    assert_span(src, i.span, "name");
    covers(parent, i.span, "name");
    assert_eq!(&src[i.span.start as usize..i.span.end as usize], i.name);
}

fn check_params(src: &str, parent: Span, params: &[Param]) {
    for p in params {
        check_ident(src, parent, &p.name);
        if let Some(d) = &p.default {
            check_expr(src, parent, d);
        }
    }
}

fn check_block(src: &str, parent: Span, b: &Block) {
    assert_span(src, b.span, "block");
    covers(parent, b.span, "block");
    assert!(src[b.span.start as usize..].starts_with('{'));
    assert!(src[..b.span.end as usize].ends_with('}'));
    for s in &b.stmts {
        covers(b.span, s.span, "block statement");
        check_stmt(src, s);
    }
}

fn check_args(src: &str, parent: Span, args: &[Arg]) {
    for a in args {
        assert_span(src, a.span, "argument");
        covers(parent, a.span, "argument");
        if let Some(n) = &a.name {
            check_ident(src, a.span, n);
        }
        check_expr(src, a.span, &a.value);
    }
}

fn check_rule(src: &str, parent: Span, r: &RuleExpr) {
    assert_span(src, r.span, "rule");
    covers(parent, r.span, "rule");
    check_expr(src, r.span, &r.lhs);
    check_expr(src, r.span, &r.rhs);
    check_args(src, r.span, &r.options);
}

fn check_expr(src: &str, parent: Span, e: &Expr) {
    assert_span(src, e.span, "expression");
    covers(parent, e.span, "expression");
    let sp = e.span;
    match &e.kind {
        ExprKind::Number { .. }
        | ExprKind::Str(_)
        | ExprKind::Bool(_)
        | ExprKind::None
        | ExprKind::Name(_) => assert!(!sp.is_empty(), "empty literal span"),
        // A recovered part may be empty (`f(,)`): the diagnostic points at the token.
        ExprKind::Error => {}
        ExprKind::Tuple(items) | ExprKind::List(items) => {
            items.iter().for_each(|i| check_expr(src, sp, i))
        }
        ExprKind::Range { start, end, .. } => {
            check_expr(src, sp, start);
            check_expr(src, sp, end);
        }
        ExprKind::Unary { operand, .. } => check_expr(src, sp, operand),
        ExprKind::Binary { lhs, rhs, .. } => {
            check_expr(src, sp, lhs);
            check_expr(src, sp, rhs);
            assert!(lhs.span.end <= rhs.span.start, "operands out of order");
        }
        ExprKind::Call { callee, args } => {
            check_expr(src, sp, callee);
            check_args(src, sp, args);
        }
        ExprKind::Index { target, index } => {
            check_expr(src, sp, target);
            check_expr(src, sp, index);
        }
        ExprKind::Field { target, name } => {
            check_expr(src, sp, target);
            check_ident(src, sp, name);
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            check_expr(src, sp, cond);
            check_block(src, sp, then);
            if let Some(o) = otherwise {
                check_expr(src, sp, o);
            }
        }
        ExprKind::For { var, iter, body } => {
            check_ident(src, sp, var);
            check_expr(src, sp, iter);
            check_block(src, sp, body);
        }
        ExprKind::Block(b) => {
            assert_eq!(b.span, sp, "a block expression has its block's span");
            check_block(src, sp, b);
        }
        ExprKind::Lambda { params, body } => {
            check_params(src, sp, params);
            check_block(src, sp, body);
        }
        ExprKind::Rule(r) => check_rule(src, sp, r),
    }
}

// ---------------------------------------------------------------------------------------------
// Focused checks

fn parse_str(src: &str) -> (Program, Vec<Diagnostic>) {
    parse(&SourceFile::new("test.mgr", src))
}

fn expr_of(src: &str) -> Expr {
    let (p, d) = parse_str(src);
    assert!(d.is_empty(), "{src}: {}", d[0].render_plain());
    check_spans(src, &p);
    match p.stmts.into_iter().next().map(|s| s.kind) {
        Some(StmtKind::Expr(e)) => e,
        other => panic!("{src}: not an expression statement: {other:?}"),
    }
}

fn text(src: &str, span: Span) -> &str {
    &src[span.start as usize..span.end as usize]
}

#[test]
fn precedence() {
    let cases = [
        ("-2^2", "(neg (^ (num 2) (num 2)))"),
        ("2^3^2", "(^ (num 2) (^ (num 3) (num 2)))"),
        ("a - b - c", "(- (- (name a) (name b)) (name c))"),
        ("not a and b", "(and (not (name a)) (name b))"),
        ("not a == b", "(not (== (name a) (name b)))"),
        ("a or b and c", "(or (name a) (and (name b) (name c)))"),
        ("0..n-1", "(range (num 0) (- (name n) (num 1)))"),
        ("a + b <= c", "(<= (+ (name a) (name b)) (name c))"),
        ("-x.y", "(neg (field (name x) y))"),
        ("2 * -3", "(* (num 2) (neg (num 3)))"),
        ("a * b % c", "(% (* (name a) (name b)) (name c))"),
        ("rule a + b => c", "(rule (+ (name a) (name b)) (name c))"),
    ];
    for (src, want) in cases {
        assert_eq!(print::expression(&expr_of(src)), want, "{src}");
    }
}

#[test]
fn expression_spans() {
    let src = "f(a, r: 2mm) + (b * c)";
    let e = expr_of(src);
    assert_eq!(text(src, e.span), src);
    let ExprKind::Binary { lhs, rhs, .. } = &e.kind else {
        panic!()
    };
    assert_eq!(text(src, lhs.span), "f(a, r: 2mm)");
    // A parenthesised expression keeps its inner span.
    assert_eq!(text(src, rhs.span), "b * c");
    let ExprKind::Call { args, .. } = &lhs.kind else {
        panic!()
    };
    assert_eq!(text(src, args[1].span), "r: 2mm");
    assert_eq!(text(src, args[1].value.span), "2mm");

    let src = "rule r: a => b with g: 1";
    let (p, _) = parse_str(src);
    let StmtKind::Rule { rule, .. } = &p.stmts[0].kind else {
        panic!()
    };
    assert_eq!(text(src, rule.span), "a => b with g: 1");
    assert_eq!(text(src, p.stmts[0].span), src);
}

#[test]
fn block_tail_is_the_last_expression_statement() {
    let e = expr_of("{ let a = 1\n a + 1 }");
    let ExprKind::Block(b) = e.kind else { panic!() };
    assert_eq!(b.stmts.len(), 2);
    assert!(matches!(b.stmts[1].kind, StmtKind::Expr(_)));
}

#[test]
fn lone_inputs_never_panic() {
    let inputs = [
        "",
        " ",
        "\n\n",
        "\"",
        "\\",
        "/*",
        "*/",
        "//",
        "(",
        ")",
        "[",
        "]",
        "{",
        "}",
        ",",
        ";",
        "=>",
        "..",
        "..=",
        "=",
        "let",
        "fn",
        "rule",
        "emit",
        "use",
        "if",
        "else",
        "for",
        "in",
        "with",
        "as",
        "over",
        "é",
        "\u{0}",
        "\u{feff}",
        "1e",
        "1e+",
        "9e999",
        "0.5.5",
        "a.",
        "a..",
        "f(,)",
        "[,]",
        "(,)",
        "rule a",
        "rule a =>",
        "rule r:",
        "emit x as",
        "emit x over",
        "fn f(a = ) {}",
        "fn(",
        "if",
        "if a {",
        "if a {} else",
        "for k in",
        "let a = b with x: 1",
        "\r\n",
        "a\r\nb",
        "\t",
        "let a = \"é\n",
        "x\u{2028}y",
    ];
    for src in inputs {
        let file = SourceFile::new("t.mgr", src);
        let (p, d) = parse(&file);
        check_spans(src, &p);
        check_diagnostics(src, &file, &d);
        for x in &d {
            let _ = x.render_plain();
        }
    }
}

#[test]
fn deep_nesting_is_reported_not_overflowed() {
    for src in [
        "(".repeat(100_000),
        format!("let a = {}1", "-".repeat(100_000)),
        format!("let a = 1{}", " + 1".repeat(50_000)),
        format!("let a = x{}", ".y".repeat(50_000)),
        format!("let a = {}1", "not ".repeat(50_000)),
        format!("let a = {}1 +", "-".repeat(100_000)),
    ] {
        let file = SourceFile::new("deep.mgr", src.as_str());
        let (p, d) = parse(&file);
        assert!(!d.is_empty());
        assert!(d
            .iter()
            .any(|d| d.code == errors::TOO_DEEP || d.code.contains("unexpected")));
        check_spans(&src, &p);
    }
    // Ordinary depth is fine.
    let src = format!("let a = {}1{}", "(".repeat(100), ")".repeat(100));
    assert!(parse_str(&src).1.is_empty());
}

#[test]
fn several_errors_are_reported_in_order() {
    let (p, d) = parse_str("let a = )\nlet b = 1\nlet c = (\nlet d = 2 2\nlet e = 3");
    assert_eq!(
        d.len(),
        3,
        "{:#?}",
        d.iter().map(|d| &d.message).collect::<Vec<_>>()
    );
    let starts: Vec<u32> = d.iter().map(|d| d.labels[0].span.start).collect();
    let mut sorted = starts.clone();
    sorted.sort();
    assert_eq!(starts, sorted);
    let kinds: Vec<&str> = p
        .stmts
        .iter()
        .map(|s| match s.kind {
            StmtKind::Let { ref name, .. } => name.name.as_str(),
            StmtKind::Error => "error",
            _ => "other",
        })
        .collect();
    assert_eq!(kinds, ["error", "b", "error", "error", "e"]);
}

// ---------------------------------------------------------------------------------------------
// Documentation and editor files stay in step with the lexer

fn read(rel: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

#[test]
fn reference_documents_every_code() {
    let readme = read("grammar/README.md");
    for code in errors::CODES {
        assert!(
            readme.contains(code),
            "grammar/README.md does not document {code}"
        );
    }
    for kw in lexer::KEYWORDS {
        assert!(
            readme.contains(&format!("`{kw}`")),
            "grammar/README.md does not mention `{kw}`"
        );
    }
    assert!(readme.contains("## Builtins"));

    // Every example in the reference parses.
    let mut blocks = 0;
    let mut rest = readme.as_str();
    while let Some(start) = rest.find("```mgr\n") {
        let body = &rest[start + 7..];
        let end = body
            .find("```")
            .expect("an unclosed code block in grammar/README.md");
        let example = &body[..end];
        let (p, d) = parse_str(example);
        assert!(
            d.is_empty(),
            "a grammar/README.md example does not parse:\n{example}\n{}",
            d[0].render_plain()
        );
        check_spans(example, &p);
        blocks += 1;
        rest = &body[end + 3..];
    }
    assert!(blocks >= 10, "only {blocks} examples found");
}

#[test]
fn editor_files_know_every_keyword() {
    let vim = read("editors/vim/syntax/mgr.vim");
    let tm = read("editors/vscode/syntaxes/mgr.tmLanguage.json");
    for kw in lexer::KEYWORDS {
        let word = |s: &str| {
            s.split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
                .any(|w| w == *kw)
        };
        assert!(word(&vim), "the vim syntax lacks `{kw}`");
        assert!(word(&tm), "the VS Code grammar lacks `{kw}`");
    }
    // Both files are valid in their own terms: the JSON ones parse.
    for rel in [
        "editors/vscode/package.json",
        "editors/vscode/language-configuration.json",
        "editors/vscode/syntaxes/mgr.tmLanguage.json",
    ] {
        assert!(json_is_balanced(&read(rel)), "{rel} is not well formed");
    }
}

/// A small structural check of JSON (brackets balance outside strings), without a JSON crate.
fn json_is_balanced(s: &str) -> bool {
    let mut stack = Vec::new();
    let mut in_str = false;
    let mut escaped = false;
    for c in s.chars() {
        if in_str {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_str = true,
            '{' | '[' => stack.push(c),
            '}' | ']' => {
                let want = if c == '}' { '{' } else { '[' };
                if stack.pop() != Some(want) {
                    return false;
                }
            }
            _ => {}
        }
    }
    stack.is_empty() && !in_str
}

// ---------------------------------------------------------------------------------------------
// Properties: any input parses to a tree with valid spans, without a panic

mod properties {
    use super::*;
    use proptest::prelude::*;

    const PIECES: &[&str] = &[
        "let ", "fn ", "use ", "emit ", " as ", " over ", "rule ", " with ", "if ", " else ",
        "for ", " in ", "true", "false", "none", " and ", " or ", "not ", "(", ")", "[", "]", "{",
        "}", ",", ":", ";", ".", "..", "..=", "=", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*",
        "/", "%", "^", "=>", "!", "\n", " ", "a", "b", "f", "20mm", "1.5", "2e3", "30px", "\"s\"",
        "\"", "/*", "*/", "// c\n", "@", "é", "\\",
    ];

    fn soup() -> impl Strategy<Value = String> {
        proptest::collection::vec(0..PIECES.len(), 0..40)
            .prop_map(|ix| ix.into_iter().map(|i| PIECES[i]).collect())
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 400,
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn token_soup_parses(src in soup()) {
            let file = SourceFile::new("soup.mgr", src.as_str());
            let (p, d) = parse(&file);
            check_spans(&src, &p);
            check_diagnostics(&src, &file, &d);
        }

        #[test]
        fn arbitrary_text_parses(src in "\\PC{0,60}") {
            let file = SourceFile::new("any.mgr", src.as_str());
            let (p, d) = parse(&file);
            check_spans(&src, &p);
            for x in &d {
                for l in &x.labels {
                    assert_span(&src, l.span, "label");
                }
            }
        }

        #[test]
        fn valid_programs_print_stably(n in 0u32..1000, unit in 0usize..5) {
            let units = ["mm", "cm", "m", "deg", "rad"];
            let src = format!("let a = {n}{}\nemit f(a, b: a)", units[unit]);
            let (p1, d) = parse_str(&src);
            prop_assert!(d.is_empty());
            let (p2, _) = parse_str(&src);
            prop_assert_eq!(print::program(&p1), print::program(&p2));
        }
    }
}
