//! Spec diagnostics: one [`Diagnostic`] per problem, all of them collected in [`Diagnostics`],
//! rendered as labelled snippets (codespan-reporting) or as one-line `file:line:col: error: ...`
//! messages that a proc macro can turn into a compile error.

use std::fmt;
use std::ops::Range;

use codespan_reporting::diagnostic::{Diagnostic as Report, Label};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, Config, termcolor::Ansi};

/// How bad a [`Diagnostic`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The spec is rejected.
    Error,
    /// The spec is accepted, but the model probably does not do what was meant (or cannot
    /// run from some states); `mbs check` prints it, the derive and `emit` do not fail.
    Warning,
}

impl Severity {
    /// `error` or `warning`, as the messages say it.
    pub fn label(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One problem in a spec, located in its file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, one sentence without a trailing full stop.
    pub message: String,
    /// The file name as given to the parser.
    pub file: String,
    /// Line of the offending text, 1-based.
    pub line: usize,
    /// Column (in characters) of the offending text, 1-based.
    pub column: usize,
    /// The offending text itself (may be empty, e.g. at the end of the file).
    pub snippet: String,
    /// How to fix it, if there is something useful to say.
    pub hint: Option<String>,
    /// Byte range of the offending text in the source.
    pub span: Range<usize>,
}

impl Diagnostic {
    /// [`Diagnostic::new`], as a warning.
    pub fn warning(
        source: &str,
        file: &str,
        span: Range<usize>,
        message: impl Into<String>,
        hint: Option<String>,
    ) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::new(source, file, span, message, hint)
        }
    }

    /// Locate `span` in `source` and build a diagnostic for it. The span is clamped to the
    /// source and to character boundaries, so any range is accepted.
    pub fn new(
        source: &str,
        file: &str,
        span: Range<usize>,
        message: impl Into<String>,
        hint: Option<String>,
    ) -> Diagnostic {
        let span = clamp_span(source, span);
        let before = &source[..span.start];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = source[line_start..span.start].chars().count() + 1;
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            file: file.to_owned(),
            line,
            column,
            snippet: source[span.clone()].to_owned(),
            hint,
            span,
        }
    }

    /// The one-line form `file:line:col: error: message`.
    pub fn one_line(&self) -> String {
        format!(
            "{}:{}:{}: {}: {}",
            self.file,
            self.line,
            self.column,
            self.severity.label(),
            self.message
        )
    }
}

/// Clamp a byte range to `source`, on character boundaries, with `start <= end`.
fn clamp_span(source: &str, span: Range<usize>) -> Range<usize> {
    let floor = |mut i: usize| {
        i = i.min(source.len());
        while !source.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let start = floor(span.start);
    let end = floor(span.end.max(span.start));
    start..end
}

/// Every problem found in one spec, in source order, plus the source to render them against.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostics {
    file: String,
    source: String,
    diagnostics: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Wrap the diagnostics of one file, sorting them by position (stable, so problems at the
    /// same place keep the order they were found in).
    pub fn new(file: &str, source: &str, mut diagnostics: Vec<Diagnostic>) -> Diagnostics {
        diagnostics.sort_by_key(|d| (d.span.start, d.span.end));
        Diagnostics {
            file: file.to_owned(),
            source: source.to_owned(),
            diagnostics,
        }
    }

    /// A single diagnostic without a source (e.g. the file could not be read).
    pub fn without_source(file: &str, message: impl Into<String>) -> Diagnostics {
        let diagnostic = Diagnostic::new("", file, 0..0, message, None);
        Diagnostics::new(file, "", vec![diagnostic])
    }

    /// The diagnostics, in source order.
    pub fn iter(&self) -> std::slice::Iter<'_, Diagnostic> {
        self.diagnostics.iter()
    }

    /// How many problems were found.
    pub fn len(&self) -> usize {
        self.diagnostics.len()
    }

    /// Whether no problem was found (never the case for a returned error).
    pub fn is_empty(&self) -> bool {
        self.diagnostics.is_empty()
    }

    /// The file name the diagnostics refer to.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// One `file:line:col: error: message` line per diagnostic.
    pub fn one_line(&self) -> String {
        self.diagnostics
            .iter()
            .map(Diagnostic::one_line)
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Render every diagnostic as a labelled snippet; `color` adds ANSI colour codes (use it only
    /// when writing to a terminal).
    pub fn render(&self, color: bool) -> String {
        let files = SimpleFile::new(self.file.as_str(), self.source.as_str());
        let config = Config::default();
        let mut plain = String::new();
        let mut ansi = Ansi::new(Vec::new());
        for d in &self.diagnostics {
            let report = match d.severity {
                Severity::Error => Report::error(),
                Severity::Warning => Report::warning(),
            };
            let mut report = report.with_message(d.message.clone());
            if !self.source.is_empty() {
                report = report.with_labels(vec![Label::primary((), d.span.clone())]);
            }
            if let Some(hint) = &d.hint {
                report = report.with_notes(vec![format!("hint: {hint}")]);
            }
            // Rendering only fails if the span lies outside the file, which `Diagnostic::new`
            // rules out; fall back to the one-line form rather than lose the message.
            let rendered = if color {
                term::emit_to_write_style(&mut ansi, &config, &files, &report).is_ok()
            } else {
                term::emit_to_string(&mut plain, &config, &files, &report).is_ok()
            };
            if !rendered {
                plain.push_str(&d.one_line());
                plain.push('\n');
            }
        }
        if color {
            let mut out = String::from_utf8_lossy(&ansi.into_inner()).into_owned();
            out.push_str(&plain);
            out
        } else {
            plain
        }
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(false))
    }
}

impl std::error::Error for Diagnostics {}

impl<'a> IntoIterator for &'a Diagnostics {
    type Item = &'a Diagnostic;
    type IntoIter = std::slice::Iter<'a, Diagnostic>;
    fn into_iter(self) -> Self::IntoIter {
        self.diagnostics.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_line_and_column_in_characters() {
        let source = "a = 1\nbé = \"x\"\n";
        let start = source.find('"').unwrap();
        let d = Diagnostic::new(source, "f.toml", start..start + 3, "bad", None);
        assert_eq!((d.line, d.column, d.snippet.as_str()), (2, 6, "\"x\""));
        assert_eq!(d.one_line(), "f.toml:2:6: error: bad");
    }

    #[test]
    fn clamps_out_of_range_spans() {
        let reversed = std::ops::Range { start: 5, end: 1 };
        let d = Diagnostic::new("ab", "f", reversed, "m", None);
        assert_eq!(d.span, 2..2);
        let d = Diagnostic::new("é", "f", 1..2, "m", None);
        assert_eq!(d.span, 0..2);
    }

    #[test]
    fn renders_snippet_with_location_and_hint() {
        let source = "x = 1\ny = 2\n";
        let d = Diagnostic::new(source, "s.toml", 6..7, "unknown thing", Some("fix".into()));
        let text = Diagnostics::new("s.toml", source, vec![d]).to_string();
        assert!(text.contains("error: unknown thing"), "{text}");
        assert!(text.contains("s.toml:2:1"), "{text}");
        assert!(text.contains("hint: fix"), "{text}");
        assert!(!text.contains('\u{1b}'), "no colour codes when not asked");
    }
}
