//! Call arguments matched to parameters: the one routine that functions written in mgr and
//! builtins share. Named arguments go to their parameter, positional ones fill the first free
//! parameters in order, and what is left over is the rest of a variadic call. The caller words
//! the diagnostics (a function names its parameters, a builtin shows its signature).

use super::builtins::ArgVal;
use crate::diag::Span;
use crate::syntax::ast;

/// The arguments of one call, one slot per parameter, and the rest of a variadic call.
pub struct Bound {
    pub slots: Vec<Option<ArgVal>>,
    pub rest: Vec<ArgVal>,
}

/// Why arguments do not fit the parameters.
pub enum Misfit {
    /// A named argument with no parameter of its name.
    Unknown(ast::Ident),
    /// A parameter given twice: by the argument named `name`, at `arg`.
    Twice { name: ast::Ident, arg: Span },
    /// A positional argument past the last parameter (at its span) of a call that is not
    /// variadic.
    TooMany(Span),
}

/// Match `args` to the parameters `params` (their names, in order).
pub fn bind(
    params: &[&str],
    variadic: bool,
    args: Vec<(Option<ast::Ident>, ArgVal)>,
) -> Result<Bound, Misfit> {
    let mut slots: Vec<Option<ArgVal>> = vec![None; params.len()];
    let mut rest = Vec::new();
    let mut next = 0usize;
    for (name, a) in args {
        match name {
            Some(n) => {
                let Some(i) = params.iter().position(|p| *p == n.name) else {
                    return Err(Misfit::Unknown(n));
                };
                if slots[i].is_some() {
                    return Err(Misfit::Twice {
                        name: n,
                        arg: a.span,
                    });
                }
                slots[i] = Some(a);
            }
            None => {
                while next < slots.len() && slots[next].is_some() {
                    next += 1;
                }
                if next < slots.len() {
                    slots[next] = Some(a);
                    next += 1;
                } else if variadic {
                    rest.push(a);
                } else {
                    return Err(Misfit::TooMany(a.span));
                }
            }
        }
    }
    Ok(Bound { slots, rest })
}
