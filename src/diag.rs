//! Diagnostics: errors and warnings as values, with a stable code, labelled spans and help.
//!
//! Every user-facing failure in mgr — a syntax error, an undefined name, degenerate geometry, a
//! malformed SVG — becomes a [`Diagnostic`]. They are rendered by miette; the code strings
//! (`mgr::syntax::unexpected-token`, ...) are stable and documented in `grammar/README.md`.

use std::fmt;
use std::sync::Arc;

use miette::{LabeledSpan, MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

/// A byte range in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span {
            start: start as u32,
            end: end as u32,
        }
    }

    /// The smallest span that covers both.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn len(self) -> usize {
        (self.end - self.start) as usize
    }

    pub fn is_empty(self) -> bool {
        self.end <= self.start
    }
}

impl From<Span> for SourceSpan {
    fn from(s: Span) -> SourceSpan {
        SourceSpan::new((s.start as usize).into(), s.len())
    }
}

/// A source file: its display name and its text. Shared by every diagnostic that points into it.
#[derive(Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Arc<SourceFile> {
        Arc::new(SourceFile {
            name: name.into(),
            text: text.into(),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

#[derive(Debug, Clone)]
pub struct Label {
    pub span: Span,
    pub text: String,
}

/// One error or warning. Build with [`Diagnostic::error`] and the `with_*` methods.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    pub severity: Severity,
    /// Stable machine-readable code, e.g. `mgr::check::undefined-name`.
    pub code: &'static str,
    pub message: String,
    pub labels: Vec<Label>,
    pub help: Option<String>,
    pub source: Option<Arc<SourceFile>>,
}

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            labels: Vec::new(),
            help: None,
            source: None,
        }
    }

    pub fn warning(code: &'static str, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message)
        }
    }

    pub fn with_label(mut self, span: Span, text: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            text: text.into(),
        });
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    /// Attach the file the labels point into (kept if one is already set).
    pub fn in_file(mut self, file: &Arc<SourceFile>) -> Diagnostic {
        if self.source.is_none() {
            self.source = Some(file.clone());
        }
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Render with miette's graphical handler: unicode, no colour, fixed width — stable for
    /// snapshots and readable on any terminal.
    pub fn render_plain(&self) -> String {
        let handler =
            miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
                .with_width(100);
        let mut out = String::new();
        // Rendering into a String cannot fail.
        let _ = handler.render_report(&mut out, self);
        out
    }

    /// Render for a terminal, in colour when `color` is set.
    pub fn render(&self, color: bool) -> String {
        if !color {
            return self.render_plain();
        }
        let handler = miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode())
            .with_width(100);
        let mut out = String::new();
        let _ = handler.render_report(&mut out, self);
        out
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Diagnostic {}

impl miette::Diagnostic for Diagnostic {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        // Only offer the source when there are labels to show in it.
        if self.labels.is_empty() {
            return None;
        }
        self.source.as_ref().map(|_| self as &dyn SourceCode)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        if self.labels.is_empty() || self.source.is_none() {
            return None;
        }
        Some(Box::new(self.labels.iter().map(|l| {
            LabeledSpan::new_with_span(Some(l.text.clone()), SourceSpan::from(l.span))
        })))
    }
}

impl SourceCode for Diagnostic {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        match &self.source {
            Some(file) => {
                let inner = file.text.read_span(span, before, after)?;
                Ok(Box::new(MietteSpanContents::new_named(
                    file.name.clone(),
                    inner.data(),
                    *inner.span(),
                    inner.line(),
                    inner.column(),
                    inner.line_count(),
                )))
            }
            None => Err(MietteError::OutOfBounds),
        }
    }
}

/// A bag of diagnostics collected over one run.
#[derive(Debug, Default, Clone)]
pub struct Diagnostics {
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn push(&mut self, d: Diagnostic) {
        self.items.push(d);
    }

    pub fn has_errors(&self) -> bool {
        self.items.iter().any(Diagnostic::is_error)
    }

    pub fn extend(&mut self, other: impl IntoIterator<Item = Diagnostic>) {
        self.items.extend(other);
    }

    pub fn render_plain(&self) -> String {
        self.items.iter().map(Diagnostic::render_plain).collect()
    }
}

/// The most diagnostics one run reports; the rest are counted in one more line.
pub const MAX_SHOWN: usize = 100;
/// The code of the line that counts what was left out.
pub const CODE_MORE: &str = "mgr::diag::more";

/// The first [`MAX_SHOWN`] diagnostics, then one that counts the rest (and `left_out` more
/// that were never made): a file with a million mistakes is reported as fast as one with a
/// hundred.
pub fn cap(mut diags: Vec<Diagnostic>, left_out: usize) -> Vec<Diagnostic> {
    let more = diags.len().saturating_sub(MAX_SHOWN) + left_out;
    // Already capped (a parse's diagnostics, then the run's): keep the count it has.
    if more == 0 || diags.iter().any(|d| d.code == CODE_MORE) {
        return diags;
    }
    let errors = left_out > 0 || diags.iter().skip(MAX_SHOWN).any(Diagnostic::is_error);
    diags.truncate(MAX_SHOWN);
    let message = format!(
        "and {more} more problem{}",
        if more == 1 { "" } else { "s" }
    );
    let d = if errors {
        Diagnostic::error(CODE_MORE, message)
    } else {
        Diagnostic::warning(CODE_MORE, message)
    };
    diags.push(d.with_help(format!(
        "only the first {MAX_SHOWN} are shown: fix them and check again to see the rest"
    )));
    diags
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flood_is_cut_to_the_cap_and_counted_once() {
        let many: Vec<Diagnostic> = (0..250)
            .map(|i| Diagnostic::error("mgr::test::x", format!("problem {i}")))
            .collect();
        let capped = cap(many, 7);
        assert_eq!(capped.len(), MAX_SHOWN + 1);
        let last = capped.last().map(|d| (d.code, d.message.clone()));
        assert_eq!(last, Some((CODE_MORE, "and 157 more problems".to_string())));
        // Capping again keeps the count.
        assert_eq!(cap(capped, 0).len(), MAX_SHOWN + 1);
        let few = vec![Diagnostic::warning("mgr::test::x", "one")];
        assert_eq!(cap(few, 0).len(), 1);
    }
}
