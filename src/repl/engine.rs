//! The REPL's engine: one session of the language and a derivation to explore in it.
//!
//! No terminal code lives here. The front end ([`super`]) reads lines, asks [`needs_more`]
//! whether an input is finished, hands finished inputs to [`Engine::input`] and prints the
//! [`Reply`]; tests drive the engine the same way.
//!
//! The session keeps one [`Interp`] and one [`Env`], so every input sees what the inputs before
//! it defined; each input is a source file of its own, named `<repl:N>`, so diagnostics point
//! into it. The derivation is an initial shape and a list of steps with a cursor: `:undo` moves
//! the cursor back, `:redo` forward, and a new `:apply` drops the steps after the cursor.
//!
//! The *current shape* is the shape at the cursor. It starts as the last shape the loaded file
//! emits; `:current EXPR` starts a new derivation from any shape. Expressions see it as the
//! name `current`, unless the session defines `current` itself.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile, Span};
use crate::eval::builtins::rules::{first_of_each, rule_matches, EMPTY_DESIGN};
use crate::eval::rule_value::{Derivation, Rule, Step};
use crate::eval::{self, check, replay, Env, Interp, Loader, Value};
use crate::geom::Similarity;
use crate::render::{picture_to_png, picture_to_svg, Picture, PngOptions, Style, SvgOptions};
use crate::rules::{apply_once, apply_parallel};
use crate::shape::{listing_num, Shape};
use crate::syntax::{self, ast, errors, lexer};

pub const CODE_UNKNOWN_COMMAND: &str = "mgr::repl::unknown-command";
pub const CODE_BAD_ARGUMENT: &str = "mgr::repl::bad-argument";
pub const CODE_UNKNOWN_RULE: &str = "mgr::repl::unknown-rule";
pub const CODE_NOT_A_RULE: &str = "mgr::repl::not-a-rule";
pub const CODE_NOT_A_SHAPE: &str = "mgr::repl::not-a-shape";
pub const CODE_NO_CURRENT: &str = "mgr::repl::no-current-shape";
pub const CODE_NO_MATCH: &str = "mgr::repl::no-match";
pub const CODE_NO_SUCH_MATCH: &str = "mgr::repl::no-such-match";
pub const CODE_NOTHING_TO_UNDO: &str = "mgr::repl::nothing-to-undo";
pub const CODE_NOTHING_TO_REDO: &str = "mgr::repl::nothing-to-redo";
pub const CODE_BAD_FILE_NAME: &str = "mgr::repl::bad-file-name";
pub const CODE_SAVE_FORMAT: &str = "mgr::repl::save-format";
pub const CODE_SAVE: &str = "mgr::repl::cannot-save";
pub const CODE_WRITE: &str = "mgr::repl::write";
pub const CODE_LOAD: &str = "mgr::repl::cannot-load";
pub const CODE_INTERNAL: &str = "mgr::repl::internal-error";

/// The name under which expressions see the current shape.
pub const CURRENT: &str = "current";

/// The most matches `:matches` lists line by line (its picture shows them all).
pub const MAX_LISTED: usize = 100;

/// The commands: name, arguments, what it does.
pub const COMMANDS: &[(&str, &str, &str)] = &[
    (":rules", "", "the rules defined in the session"),
    (
        ":matches",
        "RULE",
        "the matches of RULE on the current shape, listed and pictured",
    ),
    (
        ":apply",
        "RULE [k|all]",
        "apply match k (default 0), or every distinct match at once",
    ),
    (":undo", "", "take back the last step"),
    (":redo", "", "take again the step last taken back"),
    (":history", "", "the steps of the derivation"),
    (
        ":current",
        "[EXPR]",
        "show the current shape, or start a new derivation from EXPR",
    ),
    (
        ":list",
        "[EXPR]",
        "the full listing of a value (default: the current shape)",
    ),
    (
        ":show",
        "[NAME]",
        "write SVG and PNG of the current shape (default NAME: step-N)",
    ),
    (
        ":save",
        "FILE",
        "write the derivation: FILE.mgr replays it, FILE.json records it",
    ),
    (":help", "", "this help"),
    (":quit", "", "leave the REPL"),
];

/// Names of the palette colours, in [`crate::render::PALETTE`]'s order.
const COLOUR_NAMES: [&str; 6] = [
    "blue",
    "vermillion",
    "bluish green",
    "reddish purple",
    "orange",
    "sky blue",
];

/// How a session is set up.
#[derive(Debug, Clone)]
pub struct Options {
    /// Where pictures and saved derivations go (created when first written to).
    pub out_dir: PathBuf,
    /// Diagnostics in colour.
    pub color: bool,
    /// Report written files by file name alone, not as paths under `out_dir` (for tests that
    /// write into a temporary folder).
    pub names_only: bool,
    /// Where `use` looks for modules from the session's inputs (default: the current folder).
    pub base_dir: Option<PathBuf>,
}

impl Options {
    pub fn new(out_dir: impl Into<PathBuf>) -> Options {
        Options {
            out_dir: out_dir.into(),
            color: false,
            names_only: false,
            base_dir: None,
        }
    }
}

/// What the engine answers to one input.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Reply {
    /// Everything to show, lines ending in `\n` (diagnostics included).
    pub text: String,
    /// Whether the input failed (an error diagnostic was shown).
    pub failed: bool,
    /// `:quit` was given.
    pub quit: bool,
}

/// Which matches a step applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Choice {
    /// Match `k` in canonical order.
    One(usize),
    /// The first match of every distinct subshape, all at once (this many).
    All(usize),
}

/// A step of the session's derivation.
#[derive(Clone)]
struct Taken {
    rule: Rc<Rule>,
    choice: Choice,
    /// The transformations applied: one, or one per distinct subshape.
    transforms: Vec<Similarity>,
    before: Arc<Shape>,
    after: Arc<Shape>,
}

impl Taken {
    fn describe(&self) -> String {
        match self.choice {
            Choice::One(k) => format!("{}, match {k}", self.rule.name),
            Choice::All(n) => format!(
                "{}, all {n} subshape{}",
                self.rule.name,
                if n == 1 { "" } else { "s" }
            ),
        }
    }
}

/// The shape a derivation starts from and where it came from.
struct Start {
    shape: Arc<Shape>,
    origin: String,
}

/// Text and failure of one reply, being built.
struct Out {
    text: String,
    failed: bool,
    color: bool,
}

impl Out {
    fn new(color: bool) -> Out {
        Out {
            text: String::new(),
            failed: false,
            color,
        }
    }

    fn line(&mut self, s: impl AsRef<str>) {
        self.text.push_str(s.as_ref());
        self.text.push('\n');
    }

    fn diag(&mut self, d: &Diagnostic) {
        if d.is_error() {
            self.failed = true;
        }
        let r = d.render(self.color);
        self.text.push_str(&r);
        if !r.ends_with('\n') {
            self.text.push('\n');
        }
    }

    fn reply(self) -> Reply {
        Reply {
            text: self.text,
            failed: self.failed,
            quit: false,
        }
    }
}

type R<T> = Result<T, Diagnostic>;

/// One REPL session.
pub struct Engine {
    interp: Interp,
    env: Env,
    opts: Options,
    /// Inputs read so far: input N is the source file `<repl:N>`.
    inputs: usize,
    start: Option<Start>,
    steps: Vec<Taken>,
    /// How many of `steps` are in effect; the rest were undone and can be redone.
    applied: usize,
    /// The shape last bound to [`CURRENT`] by the engine (so a user's own `current` is kept).
    bound: Option<Arc<Shape>>,
    /// Rules made by `let NAME = rule ...` are named `rule`; steps call them by their binding,
    /// one shared copy per binding so that a saved derivation defines each rule once.
    renamed: Vec<(String, Rc<Rule>, Rc<Rule>)>,
}

impl Engine {
    pub fn new(opts: Options) -> Engine {
        let loader = Loader {
            base_dir: opts.base_dir.clone(),
        };
        Engine {
            interp: Interp::new(loader),
            env: eval::root_env(),
            opts,
            inputs: 0,
            start: None,
            steps: Vec::new(),
            applied: 0,
            bound: None,
            renamed: Vec::new(),
        }
    }

    /// The names defined in the session, sorted.
    pub fn names(&self) -> Vec<String> {
        self.env.own_names()
    }

    /// The names in the session bound to rules, sorted.
    pub fn rule_names(&self) -> Vec<String> {
        self.env
            .own_names()
            .into_iter()
            .filter(|n| matches!(self.env.own(n), Some(Value::Rule(_))))
            .collect()
    }

    /// The current shape: the shape at the derivation's cursor.
    pub fn current(&self) -> Option<Arc<Shape>> {
        if self.applied > 0 {
            return Some(self.steps[self.applied - 1].after.clone());
        }
        self.start.as_ref().map(|s| s.shape.clone())
    }

    /// Steps in effect: (rule name, match index or `None` for all at once).
    pub fn history(&self) -> Vec<(String, Option<usize>)> {
        self.steps[..self.applied]
            .iter()
            .map(|t| {
                let k = match t.choice {
                    Choice::One(k) => Some(k),
                    Choice::All(_) => None,
                };
                (t.rule.name.clone(), k)
            })
            .collect()
    }

    /// Run a program file in the session: its names become the session's, and the current
    /// shape becomes the last shape it emits. On failure, the rendered diagnostics.
    pub fn load(&mut self, path: &Path) -> Result<String, String> {
        let mut out = Out::new(self.opts.color);
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => {
                out.diag(&Diagnostic::error(
                    CODE_LOAD,
                    format!("cannot read `{}`: {e}", path.display()),
                ));
                return Err(out.text);
            }
        };
        let file = SourceFile::new(path.display().to_string(), text);
        self.interp.reset_budget();
        let ran = catch_unwind(AssertUnwindSafe(|| self.run_file(&file, &mut out, false)));
        let emits = match ran {
            Ok(Some((_, emits))) if !out.failed => emits,
            Ok(_) => return Err(out.text),
            Err(_) => {
                out.diag(&internal_error());
                return Err(out.text);
            }
        };
        let found = emits
            .iter()
            .rev()
            .find_map(|e| shape_of_emit(&e.value).map(|s| (s, e.name.clone())));
        match found {
            Some((shape, name)) => {
                out.line(format!(
                    "loaded {}; the current shape is its last emit, `{name}`: {}",
                    path.display(),
                    shape.summary()
                ));
                self.start = Some(Start {
                    shape,
                    origin: format!("the emit `{name}` of {}", path.display()),
                });
                self.steps.clear();
                self.applied = 0;
                self.bind_current();
            }
            None => out.line(format!(
                "loaded {}; it emits no shape: choose one with `:current EXPR`",
                path.display()
            )),
        }
        Ok(out.text)
    }

    /// Evaluate one finished input: statements and expressions, or a `:command`.
    pub fn input(&mut self, text: &str) -> Reply {
        let text = text.trim_end();
        if text.trim().is_empty() {
            return Reply::default();
        }
        self.interp.reset_budget();
        let color = self.opts.color;
        match catch_unwind(AssertUnwindSafe(|| self.dispatch(text))) {
            Ok(r) => r,
            Err(_) => {
                let mut out = Out::new(color);
                out.diag(&internal_error());
                out.reply()
            }
        }
    }

    fn dispatch(&mut self, text: &str) -> Reply {
        self.inputs += 1;
        let n = self.inputs;
        let body = text.trim_start();
        if body.starts_with(':') {
            // A command is one line; lines after it are inputs of their own.
            let (first, rest) = body.split_once('\n').unwrap_or((body, ""));
            let mut reply = self.command(first.trim_end(), n);
            if !rest.trim().is_empty() && !reply.quit {
                let more = self.input(rest);
                reply.text.push_str(&more.text);
                reply.failed |= more.failed;
                reply.quit = more.quit;
            }
            return reply;
        }
        let mut out = Out::new(self.opts.color);
        let file = SourceFile::new(format!("<repl:{n}>"), text);
        if let Some((value, emits)) = self.run_file(&file, &mut out, true) {
            self.write_emits(&emits, &mut out);
            if let Some(v) = value {
                out.line(v.to_string());
            }
        }
        self.bind_current();
        out.reply()
    }

    /// Parse, check and run `file` in the session. Returns the value of its last statement
    /// when that is an expression with a value, and what it emitted; `None` if it failed.
    fn run_file(
        &mut self,
        file: &Arc<SourceFile>,
        out: &mut Out,
        session: bool,
    ) -> Option<(Option<Value>, Vec<eval::Emit>)> {
        let (program, mut diags) = syntax::parse(file);
        if !diags.iter().any(Diagnostic::is_error) {
            let known = if session {
                self.env.own_names()
            } else {
                Vec::new()
            };
            diags.extend(check::check_with(
                &program,
                file,
                &self.interp.loader,
                &known,
            ));
        }
        for d in &diags {
            out.diag(d);
        }
        if out.failed {
            return None;
        }
        let result = self.interp.run_program(&program, file, &self.env);
        for line in std::mem::take(&mut self.interp.printed) {
            out.line(line);
        }
        for w in std::mem::take(&mut self.interp.warnings) {
            out.diag(&w);
        }
        let emits = std::mem::take(&mut self.interp.emits);
        match result {
            Ok(v) => {
                let is_expr = matches!(
                    program.stmts.last().map(|s| &s.kind),
                    Some(ast::StmtKind::Expr(_))
                );
                let v = (is_expr && !matches!(v, Value::None)).then_some(v);
                Some((v, emits))
            }
            Err(d) => {
                out.diag(&d.in_file(file));
                None
            }
        }
    }

    /// Evaluate the expression argument of a command; diagnostics go to `out`.
    fn eval_text(
        &mut self,
        text: &str,
        n: usize,
        out: &mut Out,
    ) -> Option<(Value, Arc<SourceFile>)> {
        let file = SourceFile::new(format!("<repl:{n}>"), text);
        let (value, emits) = self.run_file(&file, out, true)?;
        self.write_emits(&emits, out);
        Some((value.unwrap_or(Value::None), file))
    }

    fn write_emits(&mut self, emits: &[eval::Emit], out: &mut Out) {
        if emits.is_empty() {
            return;
        }
        match crate::output::write_emits(emits, &self.opts.out_dir) {
            Ok(paths) => out.line(format!("wrote {}", self.show_paths(&paths))),
            Err(d) => out.diag(&d),
        }
    }

    /// Bind [`CURRENT`] to the current shape, unless the session bound that name itself.
    fn bind_current(&mut self) {
        let Some(cur) = self.current() else { return };
        let ours = match (self.env.own(CURRENT), &self.bound) {
            (None, _) => true,
            (Some(Value::Shape(s)), Some(b)) => Arc::ptr_eq(&s, b),
            _ => false,
        };
        if ours {
            self.env.set(CURRENT, Value::Shape(cur.clone()));
            self.bound = Some(cur);
        }
    }

    fn show_path(&self, p: &Path) -> String {
        if self.opts.names_only {
            p.file_name()
                .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
        } else {
            p.display().to_string()
        }
    }

    fn show_paths(&self, ps: &[PathBuf]) -> String {
        ps.iter()
            .map(|p| self.show_path(p))
            .collect::<Vec<_>>()
            .join(", ")
    }

    // ---- commands ---------------------------------------------------------------------

    fn command(&mut self, line: &str, n: usize) -> Reply {
        let file = SourceFile::new(format!("<repl:{n}>"), line);
        let words = words(line);
        let (cmd, cmd_span) = words[0];
        let args = &words[1..];
        // The text after the command word, for commands that take an expression.
        let rest = line[cmd_span.end as usize..].trim();
        let mut out = Out::new(self.opts.color);
        let result = match cmd {
            ":help" | ":h" | ":?" => no_args(cmd, args).map(|()| help()),
            ":quit" | ":q" | ":exit" => {
                if let Err(d) = no_args(cmd, args) {
                    Err(d)
                } else {
                    return Reply {
                        quit: true,
                        ..Reply::default()
                    };
                }
            }
            ":rules" => no_args(cmd, args).map(|()| self.cmd_rules()),
            ":matches" => match args {
                [(rule, span)] => self.cmd_matches(rule, *span),
                _ => Err(usage(cmd, cmd_span, args)),
            },
            ":apply" => match args {
                [(rule, span)] => self.cmd_apply(rule, *span, None),
                [(rule, span), which] => self.cmd_apply(rule, *span, Some(*which)),
                _ => Err(usage(cmd, cmd_span, args)),
            },
            ":undo" => no_args(cmd, args).and_then(|()| self.cmd_undo()),
            ":redo" => no_args(cmd, args).and_then(|()| self.cmd_redo()),
            ":history" => no_args(cmd, args).map(|()| self.cmd_history()),
            ":current" => self.cmd_current(rest, n, &mut out),
            ":list" => self.cmd_list(rest, n, &mut out),
            ":show" => match args {
                [] => self.cmd_show(None),
                [(name, span)] => self.cmd_show(Some((name, *span))),
                _ => Err(usage(cmd, cmd_span, args)),
            },
            ":save" => match args {
                [(path, span)] => self.cmd_save(path, *span),
                _ => Err(usage(cmd, cmd_span, args)),
            },
            other => Err(unknown_command(other, cmd_span)),
        };
        match result {
            Ok(text) => out.text.push_str(&text),
            Err(d) => out.diag(&d.in_file(&file)),
        }
        out.reply()
    }

    fn cmd_rules(&self) -> String {
        let names = self.rule_names();
        if names.is_empty() {
            return "no rules yet: define one with `rule NAME: LHS => RHS`\n".into();
        }
        let mut s = String::new();
        for name in names {
            if let Some(Value::Rule(r)) = self.env.own(&name) {
                s.push_str(&format!(
                    "{name} ({})\n  lhs: {}\n  rhs: {}\n",
                    r.group.describe(),
                    r.lhs.summary(),
                    r.rhs.summary()
                ));
            }
        }
        s
    }

    /// The rule bound to `name`, named by its binding.
    fn rule(&mut self, name: &str, span: Span) -> R<Rc<Rule>> {
        match self.env.own(name) {
            Some(Value::Rule(r)) => {
                if r.name == name {
                    return Ok(r);
                }
                if let Some((_, _, copy)) = self
                    .renamed
                    .iter()
                    .find(|(n, orig, _)| n == name && Rc::ptr_eq(orig, &r))
                {
                    return Ok(copy.clone());
                }
                let copy = Rc::new(Rule {
                    name: name.to_string(),
                    ..(*r).clone()
                });
                self.renamed.push((name.to_string(), r, copy.clone()));
                Ok(copy)
            }
            Some(v) => Err(Diagnostic::error(
                CODE_NOT_A_RULE,
                format!("`{name}` is {}, not a rule", v.type_name()),
            )
            .with_label(span, "not a rule")
            .with_help(self.rules_help())),
            None => {
                let rules = self.rule_names();
                let mut d =
                    Diagnostic::error(CODE_UNKNOWN_RULE, format!("there is no rule `{name}`"))
                        .with_label(span, "unknown rule");
                let near = closest(name, rules.iter().map(String::as_str));
                d = d.with_help(match near {
                    Some(near) => format!("did you mean `{near}`? {}", self.rules_help()),
                    None => self.rules_help(),
                });
                Err(d)
            }
        }
    }

    fn rules_help(&self) -> String {
        let rules = self.rule_names();
        if rules.is_empty() {
            "no rules are defined yet: define one with `rule NAME: LHS => RHS`".into()
        } else {
            format!("the rules are {}", ticked(&rules))
        }
    }

    fn need_current(&self) -> R<Arc<Shape>> {
        self.current().ok_or_else(no_current)
    }

    fn cmd_matches(&mut self, name: &str, span: Span) -> R<String> {
        let rule = self.rule(name, span)?;
        let cur = self.need_current()?;
        let m = rule_matches(&rule, &cur).map_err(|msg| {
            Diagnostic::error(EMPTY_DESIGN, msg).with_label(span, "nothing to match")
        })?;
        let count = m.transforms.len();
        let mut s = format!(
            "rule `{name}` ({}): {count} match{} on the current shape, {} distinct subshape{}\n",
            rule.group.describe(),
            if count == 1 { "" } else { "es" },
            m.subshapes,
            if m.subshapes == 1 { "" } else { "s" },
        );
        if count == 0 {
            return Ok(s);
        }
        s.push_str("  match  transformation [[a, b, tx], [c, d, ty]]\n");
        for (k, t) in m.transforms.iter().enumerate().take(MAX_LISTED) {
            let sub = m.subshape_of[k];
            if k == 0 || m.subshape_of[k - 1] != sub {
                let n = m.subshape_of.iter().filter(|&&x| x == sub).count();
                s.push_str(&format!(
                    "  subshape {sub}: {n} transformation{}\n",
                    if n == 1 { "" } else { "s" }
                ));
            }
            s.push_str(&format!(
                "  {k:>5}  {}  {}\n",
                matrix(t),
                describe_transform(t)
            ));
        }
        if count > MAX_LISTED {
            s.push_str(&format!(
                "  ... and {} more (the picture shows every subshape)\n",
                count - MAX_LISTED
            ));
        }
        let firsts = first_of_each(&m);
        let colours: Vec<String> = (0..m.subshapes.min(COLOUR_NAMES.len()))
            .map(|j| format!("{j} {}", COLOUR_NAMES[j]))
            .collect();
        s.push_str(&format!(
            "colours: subshape {}{}\n",
            colours.join(", "),
            if m.subshapes > COLOUR_NAMES.len() {
                ", then again from blue"
            } else {
                ""
            }
        ));
        // Larger parts first, so that a small part drawn over a larger one (an emergent
        // square inside two drawn ones) stays visible on top of it.
        let mut parts: Vec<(usize, Shape)> = firsts
            .iter()
            .enumerate()
            .map(|(j, t)| (j, rule.lhs.transform(t)))
            .collect();
        let size = |s: &Shape| {
            let b = s.bounds();
            (b.hi - b.lo).length()
        };
        parts.sort_by(|a, b| size(&b.1).total_cmp(&size(&a.1)).then(a.0.cmp(&b.0)));
        let mut picture = Picture::new().with_title(format!("matches of {name}"));
        picture.push(Style::Reference, cur.elements());
        // Each part drawn narrower than the one before, so an edge that two subshapes share
        // shows both colours (the later one inside the earlier) instead of the last alone.
        let n = parts.len();
        for (rank, (j, part)) in parts.into_iter().enumerate() {
            let colour = (j % COLOUR_NAMES.len()) as u8;
            let width = 1.0 + 2.0 * (n - 1 - rank) as f64 / (n.max(2) - 1) as f64;
            let mut elements = part.elements();
            for e in &mut elements {
                e.weight = width;
            }
            picture.push(Style::Highlight(colour), elements);
        }
        let paths = self.write_picture(&format!("matches-{name}"), &picture)?;
        s.push_str(&format!("wrote {}\n", self.show_paths(&paths)));
        Ok(s)
    }

    fn cmd_apply(&mut self, name: &str, span: Span, which: Option<(&str, Span)>) -> R<String> {
        let rule = self.rule(name, span)?;
        let all = matches!(which, Some(("all", _)));
        let k = match which {
            None => 0,
            Some(("all", _)) => 0,
            Some((w, wspan)) => w.parse::<usize>().map_err(|_| {
                Diagnostic::error(
                    CODE_BAD_ARGUMENT,
                    format!("`{w}` is neither a match number nor `all`"),
                )
                .with_label(wspan, "expected 0, 1, 2, ... or `all`")
                .with_help(format!(
                    "`:apply {name} 2` applies match 2; `:apply {name} all` every distinct match at once; `:matches {name}` lists them"
                ))
            })?,
        };
        let cur = self.need_current()?;
        let m = rule_matches(&rule, &cur).map_err(|msg| {
            Diagnostic::error(EMPTY_DESIGN, msg).with_label(span, "nothing to match")
        })?;
        if m.transforms.is_empty() {
            return Err(Diagnostic::error(
                CODE_NO_MATCH,
                format!(
                    "rule `{name}` does not match: no {} copy of its left side is part of the current shape",
                    rule.group.describe()
                ),
            )
            .with_label(span, "no match")
            .with_help("look at the shape with `:show`, or try a larger group (`similarity`, reflections)"));
        }
        let (choice, transforms, after) = if all {
            let ts = first_of_each(&m);
            let after = apply_parallel(&cur, &rule.lhs, &rule.rhs, &ts);
            (Choice::All(ts.len()), ts, after)
        } else {
            let Some(t) = m.transforms.get(k) else {
                let (_, wspan) = which.unwrap_or((name, span));
                return Err(Diagnostic::error(
                    CODE_NO_SUCH_MATCH,
                    format!(
                        "rule `{name}` has {} match{} here, numbered 0 to {}",
                        m.transforms.len(),
                        if m.transforms.len() == 1 { "" } else { "es" },
                        m.transforms.len() - 1
                    ),
                )
                .with_label(wspan, "no such match")
                .with_help(format!("`:matches {name}` lists them")));
            };
            let after = apply_once(&cur, &rule.lhs, &rule.rhs, t);
            (Choice::One(k), vec![*t], after)
        };
        let after = Arc::new(after);
        let added = after.difference(&cur).element_count();
        let removed = cur.difference(&after).element_count();
        let taken = Taken {
            rule,
            choice,
            transforms,
            before: cur,
            after: after.clone(),
        };
        let mut s = String::new();
        let dropped = self.steps.len() - self.applied;
        if dropped > 0 {
            s.push_str(&if dropped == 1 {
                "(the undone step can no longer be redone)\n".to_string()
            } else {
                format!("(the {dropped} undone steps can no longer be redone)\n")
            });
        }
        self.steps.truncate(self.applied);
        s.push_str(&format!(
            "step {}: {} → {} ({} added, {} removed)\n",
            self.applied + 1,
            taken.describe(),
            after.summary(),
            elements(added),
            elements(removed)
        ));
        self.steps.push(taken);
        self.applied += 1;
        self.bind_current();
        Ok(s)
    }

    fn cmd_undo(&mut self) -> R<String> {
        if self.applied == 0 {
            return Err(
                Diagnostic::error(CODE_NOTHING_TO_UNDO, "there is no step to undo").with_help(
                    if self.start.is_some() {
                        "the derivation is at its initial shape"
                    } else {
                        "no derivation has started: `:current EXPR` starts one"
                    },
                ),
            );
        }
        self.applied -= 1;
        let t = &self.steps[self.applied];
        let s = format!(
            "undid step {} ({}); current shape: {}\n",
            self.applied + 1,
            t.describe(),
            t.before.summary()
        );
        self.bind_current();
        Ok(s)
    }

    fn cmd_redo(&mut self) -> R<String> {
        if self.applied == self.steps.len() {
            return Err(
                Diagnostic::error(CODE_NOTHING_TO_REDO, "there is no undone step to redo")
                    .with_help("`:undo` takes a step back; `:redo` then takes it again"),
            );
        }
        let t = &self.steps[self.applied];
        let s = format!(
            "redid step {} ({}); current shape: {}\n",
            self.applied + 1,
            t.describe(),
            t.after.summary()
        );
        self.applied += 1;
        self.bind_current();
        Ok(s)
    }

    fn cmd_history(&self) -> String {
        let Some(start) = &self.start else {
            return "no derivation yet: start one with `:current EXPR`\n".into();
        };
        let mark = |k: usize| if k == self.applied { "*" } else { " " };
        let mut s = format!(
            "{} 0  start: {} ({})\n",
            mark(0),
            start.shape.summary(),
            start.origin
        );
        for (i, t) in self.steps.iter().enumerate() {
            let k = i + 1;
            s.push_str(&format!(
                "{} {k}  {} → {}{}\n",
                mark(k),
                t.describe(),
                t.after.summary(),
                if k > self.applied { " (undone)" } else { "" }
            ));
        }
        s
    }

    fn cmd_current(&mut self, expr: &str, n: usize, out: &mut Out) -> R<String> {
        if expr.is_empty() {
            return Ok(match (&self.start, self.current()) {
                (Some(start), Some(cur)) => format!(
                    "{} (step {} of a derivation from {})\n",
                    cur.summary(),
                    self.applied,
                    start.origin
                ),
                _ => "there is no current shape yet: `:current EXPR` chooses one\n".into(),
            });
        }
        let Some((v, file)) = self.eval_text(expr, n, out) else {
            return Ok(String::new());
        };
        let Some(shape) = shape_of_value(&v) else {
            return Err(Diagnostic::error(
                CODE_NOT_A_SHAPE,
                format!("the current shape must be a shape, found {}", v.type_name()),
            )
            .with_label(Span::new(0, expr.len()), "not a shape")
            .with_help("give a shape, a point, or a derivation (its last shape counts)")
            .in_file(&file));
        };
        let mut s = String::new();
        if !self.steps.is_empty() {
            s.push_str(&format!(
                "(a new derivation: the previous one, of {} step{}, is dropped; `:save` keeps one)\n",
                self.applied,
                if self.applied == 1 { "" } else { "s" }
            ));
        }
        s.push_str(&format!("current shape: {}\n", shape.summary()));
        self.start = Some(Start {
            shape,
            origin: format!("`:current {expr}`"),
        });
        self.steps.clear();
        self.applied = 0;
        self.bind_current();
        Ok(s)
    }

    fn cmd_list(&mut self, expr: &str, n: usize, out: &mut Out) -> R<String> {
        let v = if expr.is_empty() {
            Value::Shape(self.need_current()?)
        } else {
            match self.eval_text(expr, n, out) {
                Some((v, _)) => v,
                None => return Ok(String::new()),
            }
        };
        Ok(listing_of(&v))
    }

    fn cmd_show(&mut self, name: Option<(&str, Span)>) -> R<String> {
        let cur = self.need_current()?;
        let stem = match name {
            Some((n, span)) => {
                check_file_name(n, span)?;
                n.to_string()
            }
            None => format!("step-{}", self.applied),
        };
        let mut picture = Picture::new();
        let what = if self.applied > 0 {
            let t = &self.steps[self.applied - 1];
            picture.push(Style::Reference, cur.product(&t.before).elements());
            picture.push(Style::New, cur.difference(&t.before).elements());
            format!("step {} ({})", self.applied, t.describe())
        } else {
            picture.push(Style::New, cur.elements());
            "the start".into()
        };
        let paths = self.write_picture(&stem, &picture)?;
        Ok(format!(
            "{what}: {}\nwrote {}\n",
            cur.summary(),
            self.show_paths(&paths)
        ))
    }

    /// `:save FILE`: `FILE.mgr`, a program that replays the derivation, and `FILE.json`, a
    /// record of it (`FILE`, `FILE.mgr` and `FILE.json` name the same pair).
    fn cmd_save(&mut self, path: &str, span: Span) -> R<String> {
        let target = self.save_target(path, span)?;
        let Some(start) = &self.start else {
            return Err(no_current());
        };
        let mut steps = Vec::with_capacity(self.applied);
        for t in &self.steps[..self.applied] {
            steps.push(replay_step(t)?);
        }
        let d = Derivation {
            initial: start.shape.clone(),
            steps,
        };
        let stem = target
            .file_name()
            .map(|s| output_name(&s.to_string_lossy()))
            .unwrap_or_else(|| "derivation".into());
        let mgr = with_extension(&target, "mgr");
        let json = with_extension(&target, "json");
        if let Some(dir) = mgr.parent() {
            create_dir(dir)?;
        }
        write_file(&mgr, replay::to_program(&d, &stem).as_bytes())?;
        write_file(&json, replay::to_json(&d).as_bytes())?;
        Ok(format!(
            "saved the derivation ({} step{}) to {} and {}\n",
            d.steps.len(),
            if d.steps.len() == 1 { "" } else { "s" },
            self.show_path(&mgr),
            self.show_path(&json)
        ))
    }

    /// Where `:save NAME` writes, without its extension: an absolute path where it says, a
    /// relative one inside the output folder (never outside it: no `..`).
    fn save_target(&self, path: &str, span: Span) -> R<PathBuf> {
        let p = Path::new(path);
        let ext = p.extension().map(|e| e.to_string_lossy().to_lowercase());
        let base = match ext.as_deref() {
            Some("mgr") | Some("json") => p.with_extension(""),
            None => p.to_path_buf(),
            Some(_) => {
                return Err(Diagnostic::error(
                    CODE_SAVE_FORMAT,
                    format!("cannot tell what to write from the name `{path}`"),
                )
                .with_label(span, "expected a name, or a `.mgr` or `.json` file")
                .with_help(
                    "`:save NAME` writes NAME.mgr, a program that replays the derivation, and NAME.json, a record of it",
                ))
            }
        };
        let named = base
            .file_name()
            .is_some_and(|n| !n.to_string_lossy().starts_with('.'));
        if !named {
            return Err(Diagnostic::error(
                CODE_BAD_FILE_NAME,
                format!("`{path}` does not name a file"),
            )
            .with_label(span, "this name")
            .with_help("e.g. `:save star` writes star.mgr and star.json in the output folder"));
        }
        if base.is_absolute() {
            return Ok(base);
        }
        let inside = base.components().all(|c| {
            matches!(
                c,
                std::path::Component::Normal(_) | std::path::Component::CurDir
            )
        });
        if !inside {
            return Err(Diagnostic::error(
                CODE_BAD_FILE_NAME,
                format!("`{path}` would be written outside the output folder"),
            )
            .with_label(span, "a relative name with `..`")
            .with_help(format!(
                "a relative name stays in the output folder `{}`; give an absolute path to write elsewhere",
                self.opts.out_dir.display()
            )));
        }
        Ok(self.opts.out_dir.join(base))
    }

    fn write_picture(&self, stem: &str, p: &Picture) -> R<Vec<PathBuf>> {
        create_dir(&self.opts.out_dir)?;
        let svg = self.opts.out_dir.join(format!("{stem}.svg"));
        write_file(&svg, picture_to_svg(p, &SvgOptions::default()).as_bytes())?;
        let png = self.opts.out_dir.join(format!("{stem}.png"));
        write_file(&png, &picture_to_png(p, &PngOptions { size: 800 })?)?;
        Ok(vec![svg, png])
    }
}

/// Whether `text` is an unfinished input that should continue on the next line: its parse
/// ends early (`mgr::syntax::unexpected-eof`), a block comment or a bracket is still open, and
/// nothing else is wrong with it (a mistake is shown at once rather than read past). Commands
/// are one line; an input whose last line is empty is finished, whatever it holds.
pub fn needs_more(text: &str) -> bool {
    let body = text.trim_start();
    if body.is_empty() || body.starts_with(':') || text.ends_with('\n') {
        return false;
    }
    let file = SourceFile::new("<input>", text);
    let (_, diags) = syntax::parse(&file);
    let unfinished =
        |d: &Diagnostic| d.code == errors::UNEXPECTED_EOF || d.code == errors::UNTERMINATED_COMMENT;
    if diags.iter().any(|d| d.is_error() && !unfinished(d)) {
        return false;
    }
    diags.iter().any(unfinished) || open_brackets(text) > 0
}

/// How many brackets are open at the end of `text` (strings and comments aside).
fn open_brackets(text: &str) -> usize {
    use lexer::Tok;
    let mut lex = lexer::Lexer::new(text);
    let mut open: Vec<Tok> = Vec::new();
    for (_, tok, _) in lex.by_ref().flatten() {
        match tok {
            Tok::LParen | Tok::LBracket | Tok::LBrace => open.push(tok),
            Tok::RParen | Tok::RBracket | Tok::RBrace => {
                let want = match tok {
                    Tok::RParen => Tok::LParen,
                    Tok::RBracket => Tok::LBracket,
                    _ => Tok::LBrace,
                };
                if let Some(p) = open.iter().rposition(|t| *t == want) {
                    open.truncate(p);
                }
            }
            _ => {}
        }
    }
    open.len()
}

fn help() -> String {
    let mut s = String::from(
        "Type statements and expressions of the language: what you define stays defined, and an\n\
         expression's value is printed. An unfinished input (an open bracket, a line ending in an\n\
         operator) goes on on the next line; an empty line ends it as it is.\n\nCommands:\n",
    );
    for (name, args, what) in COMMANDS {
        let head = if args.is_empty() {
            name.to_string()
        } else {
            format!("{name} {args}")
        };
        s.push_str(&format!("  {head:<22} {what}\n"));
    }
    s.push_str(
        "\nThe derivation starts from the last shape the loaded file emits, or from `:current EXPR`;\n\
         expressions see its current shape as `current`. Pictures and saved derivations are\n\
         written into the output folder.\n",
    );
    s
}

/// The words of a command line with their spans.
fn words(line: &str) -> Vec<(&str, Span)> {
    let mut v = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices().chain([(line.len(), ' ')]) {
        match (c.is_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                v.push((&line[s..i], Span::new(s, i)));
                start = None;
            }
            _ => {}
        }
    }
    if v.is_empty() {
        v.push(("", Span::new(0, 0)));
    }
    v
}

fn usage_of(cmd: &str) -> Option<String> {
    COMMANDS
        .iter()
        .find(|(n, _, _)| *n == cmd)
        .map(|(n, a, _)| {
            if a.is_empty() {
                format!("`{n}`")
            } else {
                format!("`{n} {a}`")
            }
        })
}

fn no_args(cmd: &str, args: &[(&str, Span)]) -> R<()> {
    match args.first() {
        None => Ok(()),
        Some(&(_, first)) => {
            let last = args.last().map_or(first, |a| a.1);
            Err(
                Diagnostic::error(CODE_BAD_ARGUMENT, format!("`{cmd}` takes no arguments"))
                    .with_label(first.to(last), "not expected")
                    .with_help(format!("write just {}", usage_of(cmd).unwrap_or_default())),
            )
        }
    }
}

fn usage(cmd: &str, cmd_span: Span, args: &[(&str, Span)]) -> Diagnostic {
    let canonical = COMMANDS
        .iter()
        .find(|(n, _, _)| *n == cmd)
        .map_or(cmd, |(n, _, _)| n);
    let wanted = COMMANDS
        .iter()
        .find(|(n, _, _)| *n == canonical)
        .map_or("", |(_, a, _)| a);
    let (msg, span, label) = match (args.first(), args.last()) {
        (Some(first), Some(last)) => (
            format!("`{canonical}` takes fewer arguments"),
            first.1.to(last.1),
            "too many".to_string(),
        ),
        _ => (
            format!("`{canonical}` needs an argument"),
            cmd_span,
            format!("expected `{wanted}` after it"),
        ),
    };
    Diagnostic::error(CODE_BAD_ARGUMENT, msg)
        .with_label(span, label)
        .with_help(format!(
            "usage: {}",
            usage_of(canonical).unwrap_or_default()
        ))
}

fn unknown_command(cmd: &str, span: Span) -> Diagnostic {
    let names: Vec<&str> = COMMANDS.iter().map(|(n, _, _)| *n).collect();
    let mut help = String::new();
    if let Some(near) = closest(cmd, names.iter().copied()) {
        help.push_str(&format!("did you mean `{near}`? "));
    }
    help.push_str(&format!("the commands are {}", ticked(&names)));
    Diagnostic::error(CODE_UNKNOWN_COMMAND, format!("there is no command `{cmd}`"))
        .with_label(span, "unknown command")
        .with_help(help)
}

fn no_current() -> Diagnostic {
    Diagnostic::error(CODE_NO_CURRENT, "there is no current shape yet")
        .with_help("start a derivation with `:current EXPR`, e.g. `:current grid`")
}

fn internal_error() -> Diagnostic {
    Diagnostic::error(
        CODE_INTERNAL,
        "the evaluator stopped unexpectedly on this input",
    )
    .with_help("this is a bug in mgr; the session goes on, with what was defined before")
}

fn ticked<S: AsRef<str>>(names: &[S]) -> String {
    let v: Vec<String> = names.iter().map(|n| format!("`{}`", n.as_ref())).collect();
    match v.len() {
        0 => String::new(),
        1 => v[0].clone(),
        k => format!("{} and {}", v[..k - 1].join(", "), v[k - 1]),
    }
}

/// The candidate nearest to `name` by edit distance, if it is near enough to be a typo.
fn closest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let limit = name.chars().count().div_ceil(3);
    candidates
        .map(|c| (crate::eval::check::distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, c)| c)
}

fn elements(n: usize) -> String {
    format!("{n} element{}", if n == 1 { "" } else { "s" })
}

/// `[[a, b, tx], [c, d, ty]]`, four decimals.
fn matrix(t: &Similarity) -> String {
    let r = t.to_rows();
    let row = |r: [f64; 3]| {
        format!(
            "[{:>7}, {:>7}, {:>7}]",
            listing_num(r[0]),
            listing_num(r[1]),
            listing_num(r[2])
        )
    };
    format!("[{}, {}]", row(r[0]), row(r[1]))
}

/// A number with at most four decimals, trailing zeros dropped.
fn short(x: f64) -> String {
    let s = listing_num(x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// What a transformation does, in words, in the order it does it: `reflected, turn 90°,
/// scale 2, move (1, 0)` (the reflection is in the x axis).
fn describe_transform(t: &Similarity) -> String {
    let mut parts = Vec::new();
    if t.is_reflection() {
        parts.push("reflected".to_string());
    }
    let angle = short(t.rotation_angle().to_degrees());
    if angle != "0" && angle != "-0" {
        parts.push(format!("turn {angle}°"));
    }
    let k = short(t.scale_factor());
    if k != "1" {
        parts.push(format!("scale {k}"));
    }
    let r = t.to_rows();
    if short(r[0][2]) != "0" || short(r[1][2]) != "0" {
        parts.push(format!("move ({}, {})", short(r[0][2]), short(r[1][2])));
    }
    if parts.is_empty() {
        "identity".into()
    } else {
        parts.join(", ")
    }
}

/// The shape an emitted value draws last: a shape or a point, the last of a list of shapes,
/// the last shape of a derivation. Rules draw no shape.
fn shape_of_emit(v: &Value) -> Option<Arc<Shape>> {
    match v {
        Value::List(items) => items.iter().rev().find_map(eval::builtins::to_shape),
        other => shape_of_value(other),
    }
}

fn shape_of_value(v: &Value) -> Option<Arc<Shape>> {
    match v {
        Value::Derivation(d) => Some(d.last()),
        other => eval::builtins::to_shape(other),
    }
}

fn listing_of(v: &Value) -> String {
    match v {
        Value::Shape(_) | Value::Point(_) => {
            eval::builtins::to_shape(v).map_or_else(String::new, |s| s.listing())
        }
        Value::Rule(r) => format!(
            "rule {} ({})\n-- lhs\n{}-- rhs\n{}",
            r.name,
            r.group.describe(),
            r.lhs.listing(),
            r.rhs.listing()
        ),
        Value::Derivation(d) => {
            let mut s = format!("-- initial\n{}", d.initial.listing());
            for (k, st) in d.steps.iter().enumerate() {
                s.push_str(&format!(
                    "-- step {}: rule {}, match {}\n{}",
                    k + 1,
                    st.rule.name,
                    st.index,
                    st.after.listing()
                ));
            }
            s
        }
        Value::List(items) => {
            let mut s = String::new();
            for (k, it) in items.iter().enumerate() {
                s.push_str(&format!("-- [{k}]\n"));
                let l = listing_of(it);
                s.push_str(&l);
                if !l.ends_with('\n') {
                    s.push('\n');
                }
            }
            s
        }
        other => format!("{other}\n"),
    }
}

/// A step as a derivation records it. A step that applied every distinct match at once is
/// recorded as one application of the rule's parallel form — the sum of the left sides at
/// those matches ⇒ the sum of the right sides, applied where it stands (the identity) — so
/// that the program `to_program` writes replays it exactly.
fn replay_step(t: &Taken) -> R<Step> {
    if let Choice::One(k) = t.choice {
        return Ok(Step {
            rule: t.rule.clone(),
            index: k,
            transform: t.transforms[0],
            before: t.before.clone(),
            after: t.after.clone(),
        });
    }
    Step::parallel(&t.rule, &t.transforms, t.before.clone(), t.after.clone()).map_err(|why| {
        Diagnostic::error(
            CODE_SAVE,
            format!(
                "cannot record the step `{}` for replay: {why}",
                t.describe()
            ),
        )
    })
}

/// `path` with `.ext` added to its whole name (`a.b` → `a.b.mgr`).
fn with_extension(path: &Path, ext: &str) -> PathBuf {
    let mut name = path.as_os_str().to_os_string();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// A name `emit ... as "NAME"` accepts.
fn output_name(stem: &str) -> String {
    let s: String = stem
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '-'
            }
        })
        .collect();
    let s = s.trim_start_matches('.').to_string();
    if s.is_empty() {
        "derivation".into()
    } else {
        s
    }
}

fn check_file_name(name: &str, span: Span) -> R<()> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(Diagnostic::error(
            CODE_BAD_FILE_NAME,
            format!("`{name}` cannot name a picture"),
        )
        .with_label(span, "this name")
        .with_help("use letters, digits, `-`, `_` and `.`, e.g. `:show star-2`"))
    }
}

fn create_dir(dir: &Path) -> R<()> {
    if dir.as_os_str().is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        Diagnostic::error(
            CODE_WRITE,
            format!("cannot create the folder `{}`: {e}", dir.display()),
        )
    })
}

fn write_file(path: &Path, bytes: &[u8]) -> R<()> {
    std::fs::write(path, bytes).map_err(|e| {
        Diagnostic::error(
            CODE_WRITE,
            format!("cannot write `{}`: {e}", path.display()),
        )
    })
}
