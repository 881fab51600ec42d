//! Small constructors used by the grammar's actions.

use crate::diag::Span;
use crate::syntax::ast::{BinOp, Expr, ExprKind, RuleExpr, UnOp};

pub fn expr(kind: ExprKind, start: usize, end: usize) -> Expr {
    Expr {
        kind,
        span: Span::new(start, end),
    }
}

pub fn binary(op: BinOp, lhs: Expr, rhs: Expr, start: usize, end: usize) -> Expr {
    expr(
        ExprKind::Binary {
            op,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        },
        start,
        end,
    )
}

pub fn unary(op: UnOp, operand: Expr, start: usize, end: usize) -> Expr {
    expr(
        ExprKind::Unary {
            op,
            operand: Box::new(operand),
        },
        start,
        end,
    )
}

pub fn range(start_e: Expr, end_e: Expr, inclusive: bool, start: usize, end: usize) -> Expr {
    expr(
        ExprKind::Range {
            start: Box::new(start_e),
            end: Box::new(end_e),
            inclusive,
        },
        start,
        end,
    )
}

/// `rule LHS => RHS ..` as an expression: the expression's span includes the keyword.
pub fn rule_expr(rule: RuleExpr, start: usize, end: usize) -> Expr {
    expr(ExprKind::Rule(Box::new(rule)), start, end)
}
