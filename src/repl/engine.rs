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
//!
//! The engine's parts: `derive` (the derivation commands), `save` (files written), `words`
//! (command lines, help, usage), `show` (how values are shown), `input` (when an input is
//! finished).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile, Span};
use crate::eval::builtins::rules::{first_of_each, EMPTY_DESIGN};
use crate::eval::design::{self, rule_matches, Design};
use crate::eval::rule_value::{Derivation, Rule, Step};
use crate::eval::{self, check, replay, Env, Interp, Loader, Value};
use crate::geom::Similarity;
use crate::render::{picture_to_png, picture_to_svg, Picture, PngOptions, Style, SvgOptions};
use crate::shape::{listing_num, Shape};
use crate::syntax::{self, ast, errors, lexer};

mod derive;
mod input;
mod save;
mod show;
mod words;

pub use input::needs_more;
use save::*;
use show::*;
use words::*;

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
    before: Design,
    after: Design,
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
    shape: Design,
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
    /// The design last bound to [`CURRENT`] by the engine (so a user's own `current` is kept).
    bound: Option<Design>,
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

    /// The current design: the shape (or region) at the derivation's cursor.
    pub fn current(&self) -> Option<Design> {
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
            .find_map(|e| design_of_emit(&e.value).map(|s| (s, e.name.clone())));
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
            (Some(Value::Shape(s)), Some(Design::Lines(b))) => Arc::ptr_eq(&s, b),
            (Some(Value::Region(r)), Some(Design::Plane(b))) => Arc::ptr_eq(&r, b),
            _ => false,
        };
        if ours {
            self.env.set(CURRENT, cur.value());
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
                let (lhs, rhs) = match &r.planes {
                    Some(p) => (p.lhs.summary(), p.rhs.summary()),
                    None => (r.lhs.summary(), r.rhs.summary()),
                };
                s.push_str(&format!(
                    "{name} ({})\n  lhs: {lhs}\n  rhs: {rhs}\n",
                    r.group.describe(),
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

    fn need_current(&self) -> R<Design> {
        self.current().ok_or_else(no_current)
    }

    /// The current design as `rule` steps it; a rule of the other algebra is refused.
    fn current_for(&self, rule: &Rule, span: Span) -> R<Design> {
        self.need_current()?.for_rule(rule).map_err(|why| {
            Diagnostic::error(design::CODE_MIXED, why)
                .with_label(span, "a rule of the other algebra")
                .with_help(design::MIXED_HELP)
        })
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
        let Some(shape) = design_of_value(&v) else {
            return Err(Diagnostic::error(
                CODE_NOT_A_SHAPE,
                format!("the current shape must be a shape, found {}", v.type_name()),
            )
            .with_label(Span::new(0, expr.len()), "not a shape")
            .with_help("give a shape, a point, a region, or a derivation (its last shape counts)")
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
            self.need_current()?.value()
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
            match (&cur, &t.before) {
                (Design::Lines(cur), Design::Lines(before)) => {
                    picture.push(Style::Reference, cur.product(before).elements());
                    picture.push(Style::New, cur.difference(before).elements());
                }
                (now, before) => {
                    // A region is drawn filled; what the step erased of its boundary, dashed.
                    let erased = before.outline().difference(&now.outline());
                    picture.push(Style::Erased, erased.elements());
                    push_design(&mut picture, now);
                }
            }
            format!("step {} ({})", self.applied, t.describe())
        } else {
            push_design(&mut picture, &cur);
            "the start".into()
        };
        let paths = self.write_picture(&stem, &picture)?;
        Ok(format!(
            "{what}: {}\nwrote {}\n",
            cur.summary(),
            self.show_paths(&paths)
        ))
    }
}
