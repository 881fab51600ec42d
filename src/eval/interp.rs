//! The tree-walking evaluator.
//!
//! Scopes are linked maps shared by closures; a function body runs in a child of the scope it
//! was defined in. Every error is a [`Diagnostic`] with the span of the expression that caused
//! it, attached to the file that expression came from. Evaluation is bounded — call depth,
//! steps (builtins charge steps in proportion to their work), list sizes, memory (see
//! `crate::memory`, checked after every step) — so no program can hang, overflow the stack or
//! exhaust memory.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Write;
use std::rc::Rc;
use std::sync::Arc;

use glam::DVec2;

use super::bind::{bind, Bound, Misfit};
use super::builtins::{self, ArgVal, Args};
use super::modules::{Loader, ModuleSource};
use super::value::{Dim, Number, Value};
use crate::diag::{Diagnostic, SourceFile, Span};
use crate::syntax::ast::{self, BinOp, ExprKind, StmtKind, UnOp};

/// The deepest chain of function calls allowed.
pub const MAX_DEPTH: usize = 200;
/// Evaluation steps (expressions evaluated) allowed in one run.
pub const MAX_STEPS: u64 = 50_000_000;
/// The longest list a range may produce.
pub const MAX_RANGE: f64 = 10_000_000.0;

pub const CODE_TYPE: &str = "mgr::eval::type-mismatch";
pub const CODE_ALGEBRA: &str = "mgr::eval::algebra-mismatch";

/// A user-defined function with the scope it closes over.
pub struct Closure {
    pub name: String,
    pub params: Vec<ast::Param>,
    pub body: ast::Block,
    pub env: Env,
    pub file: Arc<SourceFile>,
    pub span: Span,
}

struct Scope {
    vars: RefCell<HashMap<String, Value>>,
    parent: Option<Env>,
}

/// A scope: shared, so that closures see later definitions of their module (recursion).
#[derive(Clone)]
pub struct Env(Rc<Scope>);

impl Env {
    pub fn root() -> Env {
        Env(Rc::new(Scope {
            vars: RefCell::new(HashMap::new()),
            parent: None,
        }))
    }

    pub fn child(&self) -> Env {
        Env(Rc::new(Scope {
            vars: RefCell::new(HashMap::new()),
            parent: Some(self.clone()),
        }))
    }

    pub fn get(&self, name: &str) -> Option<Value> {
        let mut scope = Some(self);
        while let Some(env) = scope {
            if let Some(v) = env.0.vars.borrow().get(name) {
                return Some(v.clone());
            }
            scope = env.0.parent.as_ref();
        }
        None
    }

    pub fn set(&self, name: &str, v: Value) {
        self.0.vars.borrow_mut().insert(name.to_string(), v);
    }

    /// The names bound directly in this scope, sorted.
    pub fn own_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.0.vars.borrow().keys().cloned().collect();
        v.sort();
        v
    }

    pub fn own(&self, name: &str) -> Option<Value> {
        self.0.vars.borrow().get(name).cloned()
    }
}

/// What an `emit` statement asked for.
#[derive(Clone, Debug)]
pub struct Emit {
    pub name: String,
    pub value: Value,
    pub over: Option<Value>,
    pub span: Span,
    pub file: Arc<SourceFile>,
}

pub struct Interp {
    pub emits: Vec<Emit>,
    /// What `print` printed, when it is not streamed.
    pub printed: Vec<String>,
    /// Where `print` writes as it runs (the command line); `None` keeps lines in `printed`.
    pub stream: Option<Box<dyn std::io::Write>>,
    /// Inside an imported module: its prints are its own, not the importer's.
    muted: usize,
    pub warnings: Vec<Diagnostic>,
    pub loader: Loader,
    files: Vec<Arc<SourceFile>>,
    depth: usize,
    steps: u64,
    /// The step limit ([`MAX_STEPS`] unless set lower, e.g. by tests that run many programs).
    max_steps: u64,
    modules: HashMap<String, Env>,
    loading: Vec<String>,
    /// The user-function calls in progress: name, call span, and the caller's file — so that a
    /// schema can blame its caller for a bad parameter (`require`).
    calls: Vec<(String, Span, Arc<SourceFile>)>,
    /// `--set NAME=VALUE`: values for the program's parameters.
    pub overrides: Vec<super::params::Override>,
    /// The parameters declared so far with the values they took, in program order.
    pub params: Vec<(String, Value)>,
    /// The metrics recorded so far, in program order.
    pub metrics: Vec<(String, Value)>,
}

type R<T> = Result<T, Diagnostic>;

fn err(code: &'static str, msg: impl Into<String>, span: Span, label: &str) -> Diagnostic {
    Diagnostic::error(code, msg).with_label(span, label)
}

impl Interp {
    pub fn new(loader: Loader) -> Interp {
        Interp {
            emits: Vec::new(),
            printed: Vec::new(),
            stream: None,
            muted: 0,
            warnings: Vec::new(),
            loader,
            files: Vec::new(),
            depth: 0,
            steps: 0,
            max_steps: MAX_STEPS,
            modules: HashMap::new(),
            loading: Vec::new(),
            calls: Vec::new(),
            overrides: Vec::new(),
            params: Vec::new(),
            metrics: Vec::new(),
        }
    }

    /// Lower the step limit (never above [`MAX_STEPS`]).
    pub fn set_step_limit(&mut self, steps: u64) {
        self.max_steps = steps.min(MAX_STEPS);
    }

    /// A line `print` gives: written at once when streaming, kept otherwise; dropped while a
    /// module is imported.
    pub fn print_line(&mut self, line: String) {
        if self.muted > 0 {
            return;
        }
        match &mut self.stream {
            // A closed pipe (`mgr run p.mgr | head`) only stops the printing.
            Some(out) => {
                let _ = writeln!(out, "{line}");
            }
            None => self.printed.push(line),
        }
    }

    /// The innermost user-function call: its name, span, and the file it was made from.
    pub fn current_call(&self) -> Option<&(String, Span, Arc<SourceFile>)> {
        self.calls.last()
    }

    /// When a builtin runs inside a standard-library module: the innermost call in the
    /// program's own code that led there (name, span, the caller's file), so that a library
    /// function's failure is blamed on the user's call rather than on the library's text.
    pub fn library_caller(&self) -> Option<(String, Span, Arc<SourceFile>)> {
        let in_lib = |f: &SourceFile| f.name.starts_with("stdlib/");
        if !in_lib(&self.file()) {
            return None;
        }
        self.calls
            .iter()
            .rev()
            .find(|(_, _, f)| !in_lib(f))
            .cloned()
    }

    /// Start the next input of a session (the REPL) with a fresh budget: the step count and
    /// call depth are per input, not per session, and nothing is left of an earlier run that
    /// stopped half-way.
    pub fn reset_budget(&mut self) {
        self.steps = 0;
        self.depth = 0;
        self.files.clear();
        self.loading.clear();
    }

    /// Run `f` with `file` as the file being evaluated.
    pub(super) fn within<T>(
        &mut self,
        file: &Arc<SourceFile>,
        f: impl FnOnce(&mut Interp) -> T,
    ) -> T {
        self.files.push(file.clone());
        let r = f(self);
        self.files.pop();
        r
    }

    pub fn file(&self) -> Arc<SourceFile> {
        self.files
            .last()
            .cloned()
            .unwrap_or_else(|| SourceFile::new("<none>", ""))
    }

    /// Evaluate a whole program in `env`; returns the value of its last expression statement.
    pub fn run_program(
        &mut self,
        program: &ast::Program,
        file: &Arc<SourceFile>,
        env: &Env,
    ) -> R<Value> {
        self.files.push(file.clone());
        let result = self.exec_stmts(&program.stmts, env);
        self.files.pop();
        result.map_err(|d| d.in_file(file))
    }

    fn exec_stmts(&mut self, stmts: &[ast::Stmt], env: &Env) -> R<Value> {
        // Functions are hoisted so that they may call each other in any order.
        for s in stmts {
            if let StmtKind::Fn { name, params, body } = &s.kind {
                self.define_fn(name, params, body, env, s.span);
            }
        }
        let mut last = Value::None;
        for s in stmts {
            last = self.exec(s, env)?;
        }
        Ok(last)
    }

    fn define_fn(
        &mut self,
        name: &ast::Ident,
        params: &[ast::Param],
        body: &ast::Block,
        env: &Env,
        span: Span,
    ) {
        let closure = Closure {
            name: name.name.clone(),
            params: params.to_vec(),
            body: body.clone(),
            env: env.clone(),
            file: self.file(),
            span,
        };
        env.set(&name.name, Value::Func(Rc::new(closure)));
    }

    fn exec(&mut self, stmt: &ast::Stmt, env: &Env) -> R<Value> {
        match &stmt.kind {
            StmtKind::Let { name, value } => {
                let v = self.eval(value, env)?;
                env.set(&name.name, v);
                Ok(Value::None)
            }
            StmtKind::Fn { .. } => Ok(Value::None),
            StmtKind::Use { target } => {
                self.use_module(target, env, stmt.span)?;
                Ok(Value::None)
            }
            StmtKind::Emit { value, name, over } => {
                self.emit(value, name.as_ref(), over.as_ref(), env, stmt.span)?;
                Ok(Value::None)
            }
            StmtKind::Rule { name, rule } => {
                let v = self.make_rule(rule, &name.name, env)?;
                env.set(&name.name, v);
                Ok(Value::None)
            }
            StmtKind::Param(p) => {
                let v = self.declare_param(p)?;
                env.set(&p.name.name, v);
                Ok(Value::None)
            }
            StmtKind::Metric { name, value } => {
                let v = self.eval(value, env)?;
                super::params::check_metric(&name.name, &v, value.span)?;
                self.metrics.push((name.name.clone(), v.clone()));
                env.set(&name.name, v);
                Ok(Value::None)
            }
            StmtKind::Expr(e) => self.eval(e, env),
            StmtKind::Error => Ok(Value::None),
        }
    }

    /// A rule's options: its group (kind, reflections, scale range), the labels it declares,
    /// and where the scale range was given.
    fn rule_options(
        &mut self,
        r: &ast::RuleExpr,
        env: &Env,
    ) -> R<(crate::rules::Group, Vec<crate::shape::Label>, Option<Span>)> {
        use crate::rules::Group;
        let mut group = Group::default();
        let mut declared: Vec<crate::shape::Label> = Vec::new();
        let mut scale_span = None;
        for opt in &r.options {
            let Some(key) = &opt.name else {
                return Err(err(
                    "mgr::rule::option",
                    "rule options are named",
                    opt.span,
                    "no name",
                )
                .with_help("e.g. `with group: \"isometry\", reflections: false, scale: 0.5..2`"));
            };
            match key.name.as_str() {
                "group" => {
                    let v = self.eval(&opt.value, env)?;
                    let Value::Str(s) = v else {
                        return Err(err(
                            CODE_TYPE,
                            "`group` is a string",
                            opt.value.span,
                            "not a string",
                        ));
                    };
                    group.kind = super::rule_value::group_from(&s, opt.value.span)?;
                }
                "reflections" => match self.eval(&opt.value, env)? {
                    Value::Bool(b) => group.reflections = b,
                    other => {
                        return Err(err(
                            CODE_TYPE,
                            format!(
                                "`reflections` is `true` or `false`, found {}",
                                other.type_name()
                            ),
                            opt.value.span,
                            "not a boolean",
                        ))
                    }
                },
                "scale" => {
                    let (lo, hi) = self.scale_range(&opt.value, env)?;
                    group.scale = Some((lo, hi));
                    scale_span = Some(opt.value.span);
                }
                "labels" => declared.extend(self.declared_labels(&opt.value, env)?),
                other => {
                    return Err(err(
                        "mgr::rule::option",
                        format!("rules have no option `{other}`"),
                        key.span,
                        "unknown option",
                    )
                    .with_help("the options are `group`, `reflections`, `scale` and `labels`"))
                }
            }
        }
        Ok((group, declared, scale_span))
    }

    /// The labels a rule's `labels` option declares: a string or a list of strings.
    fn declared_labels(&mut self, value: &ast::Expr, env: &Env) -> R<Vec<crate::shape::Label>> {
        let mut declared = Vec::new();
        let v = self.eval(value, env)?;
        let items = match &v {
            Value::List(l) => l.iter().cloned().collect::<Vec<_>>(),
            Value::Str(_) => vec![v.clone()],
            other => {
                return Err(err(
                    CODE_TYPE,
                    format!(
                        "`labels` is a string or a list of strings, found {}",
                        other.type_name()
                    ),
                    value.span,
                    "not a list of labels",
                )
                .with_help("e.g. `with labels: [\"a\", \"b\"]`"))
            }
        };
        for it in items {
            match it {
                Value::Str(s) => declared.push(s.as_ref().into()),
                other => {
                    return Err(err(
                        CODE_TYPE,
                        format!("`labels` lists strings, found {}", other.type_name()),
                        value.span,
                        "not a string",
                    ))
                }
            }
        }
        Ok(declared)
    }

    /// Evaluate a rule: its sides, its options, and the checks a rule must pass before it is
    /// ever applied (finitely many matches; labels the grammar declares).
    fn make_rule(&mut self, r: &ast::RuleExpr, name: &str, env: &Env) -> R<Value> {
        use crate::rules::{check_determinate, GroupKind};
        let (lv, rv) = (self.eval(&r.lhs, env)?, self.eval(&r.rhs, env)?);
        if matches!(lv, Value::Region(_)) || matches!(rv, Value::Region(_)) {
            let (group, declared, _) = self.rule_options(r, env)?;
            let file = self.file();
            return super::plane_rule::make(name, (&lv, &rv), r, group, &declared, file);
        }
        let side = |v: Value, e: &ast::Expr, which: &str| -> R<Arc<crate::shape::Shape>> {
            builtins::to_shape(&v).ok_or_else(|| {
                err(
                    CODE_TYPE,
                    format!(
                        "the {which} side of a rule must be a shape, found {}",
                        v.type_name()
                    ),
                    e.span,
                    "not a shape",
                )
            })
        };
        let lhs = side(lv, &r.lhs, "left")?;
        let rhs = side(rv, &r.rhs, "right")?;
        super::rule_value::check_sides(&lhs, &rhs, r.lhs.span, r.rhs.span)?;
        let (group, declared, scale_span) = self.rule_options(r, env)?;
        if let (GroupKind::Isometry, Some(span)) = (group.kind, scale_span) {
            return Err(err(
                "mgr::rule::option",
                "an isometry keeps sizes: it has no scale range",
                span,
                "scale given here",
            )
            .with_help("use `group: \"similarity\"` to let the rule scale"));
        }
        for (side, e) in [(&lhs, &r.lhs), (&rhs, &r.rhs)] {
            if let Some(why) = group.needs_lines(side) {
                return Err(err(
                    crate::rules::Indeterminate::NeedsLines.code(),
                    why,
                    e.span,
                    "arcs here",
                )
                .with_help(crate::rules::group::NEEDS_LINES_HELP));
            }
        }
        if let Err(why) = check_determinate(&lhs, &group) {
            return Err(
                err(why.code(), why.message(), r.lhs.span, "this left side").with_help(why.help())
            );
        }
        let lhs_labels = super::rule_value::labels_of(&lhs);
        for l in super::rule_value::labels_of(&rhs) {
            if !lhs_labels.contains(&l) && !declared.contains(&l) {
                return Err(err(
                    "mgr::rule::undeclared-label",
                    format!("the right side uses the label `{l}`, which the rule's grammar never declares"),
                    r.rhs.span,
                    "a label of the right side",
                )
                .with_help(format!(
                    "labels come from the left side; to introduce a new one declare it: `with labels: [\"{l}\"]`"
                )));
            }
        }
        if let Some(w) = super::rule_value::asymmetry_warning(name, &lhs, &rhs, &group, r.span) {
            self.warnings.push(w);
        }
        Ok(Value::Rule(Rc::new(super::rule_value::Rule {
            name: name.to_string(),
            lhs,
            rhs,
            group,
            span: r.span,
            file: self.file(),
            parallel: false,
            planes: None,
        })))
    }

    fn scale_range(&mut self, e: &ast::Expr, env: &Env) -> R<(f64, f64)> {
        let (lo, hi) = match &e.kind {
            ExprKind::Range { start, end, .. } => (self.eval(start, env)?, self.eval(end, env)?),
            _ => match self.eval(e, env)? {
                Value::List(l) if l.len() == 2 => (l[0].clone(), l[1].clone()),
                v => (v.clone(), v),
            },
        };
        let num = |v: &Value| match v {
            Value::Num(n) if n.dim.is_scalar() => Some(n.v),
            _ => None,
        };
        match (num(&lo), num(&hi)) {
            (Some(a), Some(b)) if a > 0.0 && a <= b && b.is_finite() => Ok((a, b)),
            _ => Err(err(
                "mgr::rule::option",
                "`scale` is a range of factors `lo..hi` with 0 < lo <= hi",
                e.span,
                "not a valid range",
            )),
        }
    }

    fn emit(
        &mut self,
        value: &ast::Expr,
        name: Option<&ast::StrLit>,
        over: Option<&ast::Expr>,
        env: &Env,
        span: Span,
    ) -> R<()> {
        let v = self.eval(value, env)?;
        let over_v = match over {
            Some(e) => Some(self.eval(e, env)?),
            None => None,
        };
        let name_at = name.map_or(value.span, |n| n.span);
        let name = match (name, &value.kind) {
            (Some(n), _) => n.value.clone(),
            (None, ExprKind::Name(n)) => n.clone(),
            (None, _) => format!("output-{}", self.emits.len() + 1),
        };
        let bad_name = name.is_empty()
            || name.starts_with('.')
            || !name
                .chars()
                .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.'));
        if bad_name {
            return Err(err(
                "mgr::eval::bad-output-name",
                format!("`{name}` cannot name an output file"),
                name_at,
                "this name",
            )
            .with_help(
                "use letters, digits, `-`, `_` and `.`, e.g. `emit grid as \"six-fold-grid\"`",
            ));
        }
        if let Some(prev) = self.emits.iter().find(|e| e.name == name) {
            let mut d = err(
                "mgr::eval::duplicate-output",
                format!("`{name}` is emitted twice"),
                span,
                "emitted again here",
            )
            .with_help("give one of them another name with `as \"...\"`");
            if Arc::ptr_eq(&prev.file, &self.file()) {
                d = d.with_label(prev.span, "first emitted here");
            }
            return Err(d);
        }
        check_emittable(&v, value.span)?;
        if let Some(o) = &over_v {
            check_emittable(o, over.map_or(span, |e| e.span))?;
        }
        self.emits.push(Emit {
            name,
            value: v,
            over: over_v,
            span,
            file: self.file(),
        });
        Ok(())
    }

    fn use_module(&mut self, target: &ast::UseTarget, env: &Env, span: Span) -> R<()> {
        let src = match self.loader.resolve(target, &self.file()) {
            Ok(s) => s,
            Err(d) => return Err(d.with_label(span, "imported here")),
        };
        let exports = self.load_module(src, span)?;
        for name in exports.own_names() {
            if name.starts_with('_') {
                continue;
            }
            if let Some(v) = exports.own(&name) {
                env.set(&name, v);
            }
        }
        Ok(())
    }

    fn load_module(&mut self, src: ModuleSource, span: Span) -> R<Env> {
        if let Some(env) = self.modules.get(&src.key) {
            return Ok(env.clone());
        }
        if self.loading.contains(&src.key) {
            return Err(err(
                "mgr::module::cycle",
                format!(
                    "`{}` imports itself through {}",
                    src.file.name,
                    self.loading.join(" → ")
                ),
                span,
                "this import closes the cycle",
            ));
        }
        let (program, diags) = crate::syntax::parse(&src.file);
        if let Some(first) = diags.into_iter().find(|d| d.is_error()) {
            return Err(first.in_file(&src.file));
        }
        let env = super::root_env();
        self.loading.push(src.key.clone());
        // A module's own `emit`s and `print`s are its outputs when run by itself, not the importer's.
        let emitted = self.emits.len();
        self.muted += 1;
        let result = self.run_program(&program, &src.file, &env);
        self.muted -= 1;
        self.emits.truncate(emitted);
        self.loading.pop();
        result?;
        self.modules.insert(src.key, env.clone());
        Ok(env)
    }

    fn step(&mut self, span: Span) -> R<()> {
        self.charge(1, span)
    }

    /// Count `n` steps of work (a builtin charges in proportion to what it does), and stop
    /// when the step limit or the memory budget is passed.
    pub fn charge(&mut self, n: u64, span: Span) -> R<()> {
        self.steps = self.steps.saturating_add(n);
        if crate::memory::over() {
            return Err(err(
                crate::memory::CODE,
                format!(
                    "the program holds {} of memory, over the limit of {}",
                    crate::memory::human_bytes(crate::memory::live() as u64),
                    crate::memory::human_bytes(crate::memory::limit() as u64)
                ),
                span,
                "still evaluating here",
            )
            .with_help(crate::memory::raise_help()));
        }
        if self.steps > self.max_steps {
            return Err(err(
                "mgr::eval::too-many-steps",
                format!(
                    "the program took more than {} evaluation steps",
                    self.max_steps
                ),
                span,
                "still evaluating here",
            )
            .with_help("look for a loop or recursion that does not end, or make it smaller"));
        }
        Ok(())
    }

    pub fn eval(&mut self, e: &ast::Expr, env: &Env) -> R<Value> {
        // Deep recursion in a program must end in a diagnostic, never a stack overflow: grow
        // the stack on demand, whatever thread evaluates.
        stacker::maybe_grow(128 * 1024, 4 * 1024 * 1024, || self.eval_inner(e, env))
    }

    fn eval_inner(&mut self, e: &ast::Expr, env: &Env) -> R<Value> {
        self.step(e.span)?;
        match &e.kind {
            ExprKind::Number { value, unit } => {
                Ok(Value::Num(super::number_literal(*value, *unit)))
            }
            ExprKind::Str(s) => Ok(Value::Str(s.as_str().into())),
            ExprKind::Bool(b) => Ok(Value::Bool(*b)),
            ExprKind::None => Ok(Value::None),
            ExprKind::Name(n) => self.lookup(n, env, e.span),
            ExprKind::Tuple(items) => self.tuple(items, env, e.span),
            ExprKind::List(items) => {
                let mut out = Vec::with_capacity(items.len());
                for it in items {
                    out.push(self.eval(it, env)?);
                }
                Ok(Value::list(out))
            }
            ExprKind::Range {
                start,
                end,
                inclusive,
            } => self.range(start, end, *inclusive, env),
            ExprKind::Unary { op, operand } => {
                let v = self.eval(operand, env)?;
                unary(*op, v, e.span)
            }
            ExprKind::Binary { op, lhs, rhs } => self.binary(*op, lhs, rhs, env, e.span),
            ExprKind::Call { callee, args } => self.call_expr(callee, args, env, e.span),
            ExprKind::Index { target, index } => {
                let t = self.eval(target, env)?;
                let i = self.eval(index, env)?;
                index_value(&t, &i, target.span, index.span)
            }
            ExprKind::Field { target, name } => {
                let t = self.eval(target, env)?;
                super::fields::field(&t, name, target.span)
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                let c = self.eval(cond, env)?;
                let Value::Bool(c) = c else {
                    return Err(err(
                        CODE_TYPE,
                        format!("a condition must be a boolean, found {}", c.type_name()),
                        cond.span,
                        "this condition",
                    ));
                };
                if c {
                    self.block(then, env)
                } else if let Some(o) = otherwise {
                    self.eval(o, env)
                } else {
                    Ok(Value::None)
                }
            }
            ExprKind::For { var, iter, body } => {
                let it = self.eval(iter, env)?;
                let items = match it {
                    Value::List(l) => l,
                    other => {
                        return Err(err(
                            CODE_TYPE,
                            format!(
                                "`for` runs over a list or a range, found {}",
                                other.type_name()
                            ),
                            iter.span,
                            "this is not a list",
                        ))
                    }
                };
                let mut out = Vec::with_capacity(items.len());
                for item in items.iter() {
                    let scope = env.child();
                    scope.set(&var.name, item.clone());
                    out.push(self.block_in(body, &scope)?);
                }
                Ok(Value::list(out))
            }
            ExprKind::Block(b) => self.block(b, env),
            ExprKind::Lambda { params, body } => Ok(Value::Func(Rc::new(Closure {
                name: "<anonymous>".into(),
                params: params.clone(),
                body: body.clone(),
                env: env.clone(),
                file: self.file(),
                span: e.span,
            }))),
            ExprKind::Rule(r) => self.make_rule(r, "rule", env),
            ExprKind::Error => Err(err(
                "mgr::eval::syntax-error",
                "this expression could not be read",
                e.span,
                "here",
            )),
        }
    }

    fn block(&mut self, b: &ast::Block, env: &Env) -> R<Value> {
        let scope = env.child();
        self.block_in(b, &scope)
    }

    fn block_in(&mut self, b: &ast::Block, scope: &Env) -> R<Value> {
        let v = self.exec_stmts(&b.stmts, scope)?;
        // A block's value is its last statement when that is an expression.
        Ok(match b.stmts.last().map(|s| &s.kind) {
            Some(StmtKind::Expr(_)) => v,
            _ => Value::None,
        })
    }

    fn lookup(&self, name: &str, env: &Env, span: Span) -> R<Value> {
        if let Some(v) = env.get(name) {
            return Ok(v);
        }
        if let Some(b) = builtins::lookup(name) {
            return Ok(Value::Builtin(b));
        }
        if let Some(c) = builtins::constant(name) {
            return Ok(c);
        }
        Err(err(
            super::check::CODE_UNDEFINED,
            format!("`{name}` is not defined"),
            span,
            "not defined",
        ))
    }

    fn tuple(&mut self, items: &[ast::Expr], env: &Env, span: Span) -> R<Value> {
        let mut vals = Vec::with_capacity(items.len());
        for it in items {
            vals.push(self.eval(it, env)?);
        }
        if let [x, y] = &vals[..] {
            let (Some(x), Some(y)) = (
                builtins::coerce_number(x, Dim::LENGTH),
                builtins::coerce_number(y, Dim::LENGTH),
            ) else {
                return Err(err(
                    CODE_TYPE,
                    "a point `(x, y)` needs two lengths",
                    span,
                    "not a pair of numbers",
                ));
            };
            return Ok(Value::Point(DVec2::new(x, y)));
        }
        Ok(Value::list(vals))
    }

    fn range(
        &mut self,
        start: &ast::Expr,
        end: &ast::Expr,
        inclusive: bool,
        env: &Env,
    ) -> R<Value> {
        let a = self.eval(start, env)?;
        let b = self.eval(end, env)?;
        let num = |v: &Value, span: Span| match v {
            Value::Num(n) if n.dim.is_scalar() => Ok(n.v),
            other => Err(err(
                CODE_TYPE,
                format!(
                    "a range runs over plain numbers, found {}",
                    other.type_name()
                ),
                span,
                "not a plain number",
            )),
        };
        let (lo, hi) = (num(&a, start.span)?, num(&b, end.span)?);
        let count = if inclusive { hi - lo + 1.0 } else { hi - lo };
        if !count.is_finite() || count > MAX_RANGE {
            return Err(err(
                "mgr::eval::range-too-long",
                format!("this range would hold more than {MAX_RANGE} numbers"),
                start.span.to(end.span),
                "too long",
            ));
        }
        let n = count.max(0.0).ceil() as usize;
        crate::memory::reserve("this range", n.saturating_mul(std::mem::size_of::<Value>()))
            .map_err(|d| d.with_label(start.span.to(end.span), "this range"))?;
        Ok(Value::list(
            (0..n)
                .map(|k| Value::Num(Number::scalar(lo + k as f64)))
                .collect(),
        ))
    }

    fn binary(
        &mut self,
        op: BinOp,
        lhs: &ast::Expr,
        rhs: &ast::Expr,
        env: &Env,
        span: Span,
    ) -> R<Value> {
        // `and` / `or` short-circuit.
        if matches!(op, BinOp::And | BinOp::Or) {
            let a = self.eval(lhs, env)?;
            let Value::Bool(a) = a else {
                return Err(bool_operand(op, &a, lhs.span));
            };
            if (op == BinOp::And && !a) || (op == BinOp::Or && a) {
                return Ok(Value::Bool(a));
            }
            let b = self.eval(rhs, env)?;
            return match b {
                Value::Bool(b) => Ok(Value::Bool(b)),
                other => Err(bool_operand(op, &other, rhs.span)),
            };
        }
        let a = self.eval(lhs, env)?;
        let b = self.eval(rhs, env)?;
        super::ops::binary(op, a, b, span)
    }

    fn call_expr(
        &mut self,
        callee: &ast::Expr,
        args: &[ast::Arg],
        env: &Env,
        span: Span,
    ) -> R<Value> {
        let f = self.eval(callee, env)?;
        let mut vals = Vec::with_capacity(args.len());
        for a in args {
            vals.push((
                a.name.clone(),
                ArgVal {
                    value: self.eval(&a.value, env)?,
                    span: a.value.span,
                },
            ));
        }
        self.call(&f, vals, span, callee.span)
    }

    /// Call a function value with evaluated arguments (positional, or named).
    pub fn call(
        &mut self,
        f: &Value,
        args: Vec<(Option<ast::Ident>, ArgVal)>,
        span: Span,
        callee_span: Span,
    ) -> R<Value> {
        match f {
            Value::Builtin(b) => {
                let args = bind_builtin(b, args, span)?;
                // Every builtin reads its arguments at least once: charge their size, so that
                // no builtin does unbounded work unseen (heavier ones charge more themselves).
                self.charge(args.work(), span)?;
                let before = self.warnings.len();
                let out = (b.run)(self, &args).map_err(|d| d.in_file(&self.file()));
                // A builtin's warnings point into the file that called it, as its errors do.
                let file = self.file();
                for w in self.warnings.iter_mut().skip(before) {
                    if w.source.is_none() {
                        w.source = Some(file.clone());
                    }
                }
                out
            }
            Value::Func(c) => self.call_closure(c, args, span),
            other => Err(err(
                CODE_TYPE,
                format!("{} cannot be called", other.type_name()),
                callee_span,
                "not a function",
            )),
        }
    }

    fn call_closure(
        &mut self,
        c: &Rc<Closure>,
        args: Vec<(Option<ast::Ident>, ArgVal)>,
        span: Span,
    ) -> R<Value> {
        if self.depth >= MAX_DEPTH {
            return Err(err(
                "mgr::eval::recursion-limit",
                format!("calls are nested more than {MAX_DEPTH} deep"),
                span,
                "this call is too deep",
            )
            .with_help("a function that calls itself needs a case that stops"));
        }
        let scope = c.env.child();
        let names: Vec<&str> = c.params.iter().map(|p| p.name.name.as_str()).collect();
        let given: Vec<Option<Value>> = match bind(&names, false, args) {
            Ok(b) => b.slots.into_iter().map(|s| s.map(|a| a.value)).collect(),
            Err(Misfit::Unknown(n)) => {
                return Err(err(
                    "mgr::eval::unknown-argument",
                    format!("`{}` has no parameter `{}`", c.name, n.name),
                    n.span,
                    "unknown parameter",
                )
                .with_help(format!("the parameters are {}", param_list(&c.params))))
            }
            Err(Misfit::TooMany(at)) => {
                return Err(err(
                    "mgr::eval::arity",
                    format!(
                        "`{}` takes {} argument{}, but more were given",
                        c.name,
                        c.params.len(),
                        if c.params.len() == 1 { "" } else { "s" }
                    ),
                    at,
                    "one too many",
                ))
            }
            Err(Misfit::Twice { name, arg }) => {
                return Err(err(
                    "mgr::eval::arity",
                    format!("`{}` is given twice", name.name),
                    arg,
                    "given again",
                ))
            }
        };
        self.calls.push((c.name.clone(), span, self.file()));
        self.files.push(c.file.clone());
        self.depth += 1;
        let result = (|| {
            for (p, v) in c.params.iter().zip(given) {
                let v = match (v, &p.default) {
                    (Some(v), _) => v,
                    (None, Some(d)) => self.eval(d, &scope)?,
                    (None, None) => {
                        return Err(err(
                            "mgr::eval::missing-argument",
                            format!("`{}` needs `{}`", c.name, p.name.name),
                            span,
                            "in this call",
                        ))
                    }
                };
                scope.set(&p.name.name, v);
            }
            self.block_in(&c.body, &scope)
        })();
        self.depth -= 1;
        self.calls.pop();
        self.files.pop();
        // Errors inside the body point into the function's file; errors of this call into ours.
        result.map_err(|d| d.in_file(&c.file))
    }
}

fn param_list(ps: &[ast::Param]) -> String {
    ps.iter()
        .map(|p| format!("`{}`", p.name.name))
        .collect::<Vec<_>>()
        .join(", ")
}

fn check_emittable(v: &Value, span: Span) -> R<()> {
    match v {
        Value::Shape(_) | Value::Point(_) | Value::Rule(_) | Value::Derivation(_) => Ok(()),
        Value::Region(_) => Ok(()),
        Value::Making(m)
            if matches!(
                m.as_ref(),
                crate::making::Making::Job(..)
                    | crate::making::Making::Carved(_)
                    | crate::making::Making::Diagram(_)
                    | crate::making::Making::Placed(_)
                    | crate::making::Making::RotaryJob(_)
                    | crate::making::Making::SurfaceJob(_)
            ) =>
        {
            Ok(())
        }
        Value::List(items)
            if items
                .iter()
                .all(|i| matches!(i, Value::Shape(_) | Value::Point(_) | Value::Rule(_) | Value::Region(_))) =>
        {
            Ok(())
        }
        Value::Making(m) if matches!(m.as_ref(), crate::making::Making::Surface(_)) => Err(err(
            CODE_TYPE,
            "`emit` draws shapes, found a stone surface".to_string(),
            span,
            "not a shape",
        )
        .with_help(
            "a stone is drawn with what is placed on it: emit `place(layout, surface, tool)`",
        )),
        other => Err(err(
            CODE_TYPE,
            format!("`emit` draws shapes, found {}", other.type_name()),
            span,
            "not a shape",
        )
        .with_help(
            "emit a shape, a list of shapes (a strip; a rule between two shapes names the arrow), a rule (its diagram), a derivation, a carving job, a carved stone, a carving rule or a placed layout",
        )),
    }
}

fn bool_operand(op: BinOp, v: &Value, span: Span) -> Diagnostic {
    err(
        CODE_TYPE,
        format!("`{}` needs booleans, found {}", op.symbol(), v.type_name()),
        span,
        "not a boolean",
    )
}

fn unary(op: UnOp, v: Value, span: Span) -> R<Value> {
    match (op, v) {
        (UnOp::Neg, Value::Num(n)) => Ok(Value::Num(Number { v: -n.v, ..n })),
        (UnOp::Neg, Value::Vector(p)) => Ok(Value::Vector(-p)),
        (UnOp::Not, Value::Bool(b)) => Ok(Value::Bool(!b)),
        (op, v) => Err(err(
            CODE_TYPE,
            format!(
                "`{}` cannot be applied to {}",
                if op == UnOp::Neg { "-" } else { "not" },
                v.type_name()
            ),
            span,
            "here",
        )),
    }
}

fn index_value(t: &Value, i: &Value, tspan: Span, ispan: Span) -> R<Value> {
    let Value::List(items) = t else {
        return Err(err(
            CODE_TYPE,
            format!("only lists can be indexed, found {}", t.type_name()),
            tspan,
            "not a list",
        ));
    };
    let k = match i {
        Value::Num(n) if n.dim.is_scalar() && n.v.fract() == 0.0 => n.v as i64,
        other => {
            return Err(err(
                CODE_TYPE,
                format!("an index must be a whole number, found {}", other),
                ispan,
                "not a whole number",
            ))
        }
    };
    let len = items.len() as i64;
    let idx = if k < 0 { len + k } else { k };
    if idx < 0 || idx >= len {
        return Err(err(
            "mgr::eval::index-out-of-range",
            format!("index {k} is out of range for a list of {len}"),
            ispan,
            "out of range",
        )
        .with_help(format!(
            "indices run from 0 to {} (or from -1 back to -{len})",
            len - 1
        )));
    }
    Ok(items[idx as usize].clone())
}

/// Match call arguments to a builtin's parameters.
fn bind_builtin(
    b: &'static builtins::Builtin,
    args: Vec<(Option<ast::Ident>, ArgVal)>,
    span: Span,
) -> R<Args> {
    let names: Vec<&str> = b.params.iter().map(|p| p.name).collect();
    match bind(&names, b.variadic, args) {
        Ok(Bound { slots, rest }) => Ok(Args {
            call: span,
            builtin: b,
            slots,
            rest,
        }),
        Err(Misfit::Unknown(n)) => Err(err(
            "mgr::eval::unknown-argument",
            format!("`{}` has no parameter `{}`", b.name, n.name),
            n.span,
            "unknown parameter",
        )
        .with_help(format!("the signature is `{}`", b.signature()))),
        Err(Misfit::Twice { name, .. }) => Err(err(
            "mgr::eval::arity",
            format!("`{}` is given twice", name.name),
            name.span,
            "given again",
        )),
        Err(Misfit::TooMany(at)) => Err(err(
            "mgr::eval::arity",
            format!(
                "`{}` takes at most {} argument{}",
                b.name,
                b.params.len(),
                if b.params.len() == 1 { "" } else { "s" }
            ),
            at,
            "one too many",
        )
        .with_help(format!("the signature is `{}`", b.signature()))),
    }
}
