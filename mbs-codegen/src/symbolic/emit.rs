//! Emission of a [`Program`] as formatted Rust source text: `let t0 = …;` per temporary, then
//! one caller-formatted statement per output, one statement per line, wrapped at the top-level
//! binary operators of lines longer than [`LINE_WIDTH`] columns (continuation lines one
//! indentation level deeper, operator first, like rustfmt's binary chains).
//!
//! This is the only emitter: [`Program::to_tokens`] lexes its text. Writing text directly
//! (instead of building `proc_macro2` tokens and formatting them with `syn` + `prettyplease`)
//! matters for size: the 50-link spatial chain emits a million straight-line statements, for
//! which tokens, the syntax tree and the pretty printer cost ~20 s and several GB.
//!
//! Floats are printed so they round-trip exactly; parentheses appear only where precedence
//! needs them (no `unused_parens`), and multiplications by ±1, additions of 0 or negative
//! literals after an operator never appear (the canonical form has none), so the output is
//! clippy-clean.

use std::fmt::Write as _;

use proc_macro2::TokenStream;

use super::arena::Arena;
use super::node::SymbolId;
use super::program::{PExpr, Program};

/// Lines longer than this many columns are wrapped (rustfmt's default `max_width`).
pub const LINE_WIDTH: usize = 100;

/// One indentation level.
const INDENT: &str = "    ";

/// Binding strength of an emitted expression.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum = 1,
    Product = 2,
    Unary = 3,
    Postfix = 4,
}

/// Named `f64` constants emitted by path when a value equals them exactly (a literal of
/// these would trip clippy's `approx_constant`).
const NAMED_CONSTANTS: &[(f64, &str)] = &[
    (std::f64::consts::PI, "PI"),
    (std::f64::consts::TAU, "TAU"),
    (std::f64::consts::E, "E"),
    (std::f64::consts::FRAC_PI_2, "FRAC_PI_2"),
    (std::f64::consts::FRAC_PI_3, "FRAC_PI_3"),
    (std::f64::consts::FRAC_PI_4, "FRAC_PI_4"),
    (std::f64::consts::FRAC_PI_6, "FRAC_PI_6"),
    (std::f64::consts::FRAC_PI_8, "FRAC_PI_8"),
    (std::f64::consts::FRAC_1_PI, "FRAC_1_PI"),
    (std::f64::consts::FRAC_2_PI, "FRAC_2_PI"),
    (std::f64::consts::FRAC_2_SQRT_PI, "FRAC_2_SQRT_PI"),
    (std::f64::consts::SQRT_2, "SQRT_2"),
    (std::f64::consts::FRAC_1_SQRT_2, "FRAC_1_SQRT_2"),
    (std::f64::consts::LN_2, "LN_2"),
    (std::f64::consts::LN_10, "LN_10"),
    (std::f64::consts::LOG2_E, "LOG2_E"),
    (std::f64::consts::LOG10_E, "LOG10_E"),
    (std::f64::consts::LOG2_10, "LOG2_10"),
    (std::f64::consts::LOG10_2, "LOG10_2"),
];

/// Appends the text of a non-negative float that parses back to exactly `v`: the shortest
/// round-tripping decimal (`Display`, with `.0` appended to integers), switching to exponent
/// notation (`{:?}`) for very large or small magnitudes so no 300-digit literals appear; exact
/// matches of `core::f64::consts` by path.
pub fn write_float(v: f64, out: &mut String) {
    debug_assert!(v >= 0.0 || v.is_nan());
    if v.is_nan() {
        out.push_str("f64::NAN");
    } else if v.is_infinite() {
        out.push_str("f64::INFINITY");
    } else if let Some((_, name)) = NAMED_CONSTANTS
        .iter()
        .find(|(c, _)| c.to_bits() == v.to_bits())
    {
        out.push_str("::core::f64::consts::");
        out.push_str(name);
    } else if v == 0.0 || (1e-5..1e16).contains(&v) {
        // `Display` never uses an exponent in this range; it prints integers without a dot.
        let start = out.len();
        let _ = write!(out, "{v}");
        if !out[start..].contains('.') {
            out.push_str(".0");
        }
    } else {
        // `{:?}` gives e.g. `1e-7` / `1.5e300`: a valid, round-tripping float literal.
        let _ = write!(out, "{v:?}");
    }
}

/// Tokens of [`write_float`]'s text: a non-negative float that parses back to exactly `v`.
#[must_use]
pub fn float_literal(v: f64) -> TokenStream {
    let mut text = String::new();
    write_float(v, &mut text);
    lex(&text)
}

/// Tokens of text this module wrote.
fn lex(text: &str) -> TokenStream {
    text.parse()
        .expect("the text emitter writes balanced delimiters and valid literals")
}

/// An argument of a method call.
enum CallArg<'e> {
    /// An integer literal (`powi`'s exponent).
    Int(i32),
    /// An expression.
    Expr(&'e PExpr),
}

/// Writes expressions as text, reading symbols through the caller's binding.
struct TextEmitter<'b> {
    bind_symbol: &'b mut dyn FnMut(SymbolId, &mut String),
}

impl TextEmitter<'_> {
    /// The binding strength of `e` as [`Self::write`] prints it.
    fn prec(e: &PExpr) -> Prec {
        match e {
            PExpr::Num(v) if *v < 0.0 => Prec::Unary,
            PExpr::Num(_)
            | PExpr::Sym(_)
            | PExpr::Temp(_)
            | PExpr::Powi(..)
            | PExpr::Call(..)
            | PExpr::Pow(..)
            | PExpr::Atan2(..) => Prec::Postfix,
            PExpr::Sum(_) => Prec::Sum,
            PExpr::Prod { neg, num, den } => Self::product_prec(*neg, num, den),
        }
    }

    fn product_prec(neg: bool, num: &[PExpr], den: &[PExpr]) -> Prec {
        if !den.is_empty() || num.len() > 1 {
            Prec::Product
        } else if neg {
            Prec::Unary
        } else {
            // One factor (or the `1.0` of an empty numerator), written at least unary.
            num.first().map_or(Prec::Postfix, |f| match Self::prec(f) {
                p if p < Prec::Unary => Prec::Postfix,
                p => p,
            })
        }
    }

    /// `e` with binding strength at least `min`, parenthesised otherwise.
    fn at_least(&mut self, e: &PExpr, min: Prec, out: &mut String) {
        if Self::prec(e) < min {
            out.push('(');
            self.write(e, out, None);
            out.push(')');
        } else {
            self.write(e, out, None);
        }
    }

    /// `recv.method(args)`; literal receivers use the `f64::method(x, …)` form instead.
    fn call(&mut self, recv: &PExpr, method: &str, args: &[CallArg<'_>], out: &mut String) {
        let literal = matches!(recv, PExpr::Num(_));
        if literal {
            out.push_str("f64::");
            out.push_str(method);
            out.push('(');
            self.write(recv, out, None);
        } else {
            self.at_least(recv, Prec::Postfix, out);
            out.push('.');
            out.push_str(method);
            out.push('(');
        }
        for (i, arg) in args.iter().enumerate() {
            if literal || i > 0 {
                out.push_str(", ");
            }
            match arg {
                CallArg::Int(k) => {
                    let _ = write!(out, "{k}");
                }
                CallArg::Expr(e) => self.write(e, out, None),
            }
        }
        out.push(')');
    }

    /// `-e`, pushing the sign into a product's first factor.
    fn negated(&mut self, e: &PExpr, out: &mut String) {
        match e {
            PExpr::Prod { neg, num, den } => self.product(!*neg, num, den, out, None),
            PExpr::Num(v) => self.write(&PExpr::Num(-*v), out, None),
            other => {
                out.push('-');
                self.at_least(other, Prec::Unary, out);
            }
        }
    }

    /// Factors joined by ` * `; with `breaks`, the positions of the top-level operators.
    fn factors(
        &mut self,
        factors: &[PExpr],
        out: &mut String,
        mut breaks: Option<&mut Vec<usize>>,
    ) {
        for (i, f) in factors.iter().enumerate() {
            if i > 0 {
                if let Some(b) = breaks.as_deref_mut() {
                    b.push(out.len());
                }
                out.push_str(" * ");
            }
            self.at_least(f, Prec::Unary, out);
        }
    }

    fn product(
        &mut self,
        neg: bool,
        num: &[PExpr],
        den: &[PExpr],
        out: &mut String,
        mut breaks: Option<&mut Vec<usize>>,
    ) {
        if neg {
            out.push('-');
        }
        if num.is_empty() {
            write_float(1.0, out);
        }
        self.factors(num, out, breaks.as_deref_mut());
        match den {
            [] => {}
            [d] => {
                if let Some(b) = breaks {
                    b.push(out.len());
                }
                out.push_str(" / ");
                self.at_least(d, Prec::Postfix, out);
            }
            many => {
                if let Some(b) = breaks {
                    b.push(out.len());
                }
                out.push_str(" / (");
                self.factors(many, out, None);
                out.push(')');
            }
        }
    }

    /// Writes `e`; with `breaks`, records where its top-level binary operators start (the
    /// space before the operator), the places a long line may be wrapped.
    fn write(&mut self, e: &PExpr, out: &mut String, mut breaks: Option<&mut Vec<usize>>) {
        match e {
            PExpr::Num(v) if *v < 0.0 => {
                out.push('-');
                write_float(-*v, out);
            }
            PExpr::Num(v) => write_float(*v, out),
            PExpr::Sym(s) => (self.bind_symbol)(*s, out),
            PExpr::Temp(t) => {
                let _ = write!(out, "t{t}");
            }
            PExpr::Sum(items) => {
                for (i, (negated, item)) in items.iter().enumerate() {
                    if i == 0 {
                        if *negated {
                            self.negated(item, out);
                        } else {
                            self.at_least(item, Prec::Product, out);
                        }
                    } else {
                        if let Some(b) = breaks.as_deref_mut() {
                            b.push(out.len());
                        }
                        out.push_str(if *negated { " - " } else { " + " });
                        self.at_least(item, Prec::Product, out);
                    }
                }
            }
            PExpr::Prod { neg, num, den } => self.product(*neg, num, den, out, breaks),
            PExpr::Powi(b, k) => self.call(b, "powi", &[CallArg::Int(*k)], out),
            PExpr::Call(f, a) => self.call(a, f.method_name(), &[], out),
            PExpr::Pow(a, b) => self.call(a, "powf", &[CallArg::Expr(b)], out),
            PExpr::Atan2(y, x) => self.call(y, "atan2", &[CallArg::Expr(x)], out),
        }
    }
}

/// Appends `{indent}{lhs}{expr}{end}` and a newline; if that is wider than [`LINE_WIDTH`],
/// `expr` is wrapped at the operator positions `breaks` (greedily, as many operands per line as
/// fit), continuation lines indented one level more and starting with the operator. An operand
/// wider than a line stays on one line.
fn write_wrapped(
    out: &mut String,
    indent: &str,
    lhs: &str,
    expr: &str,
    breaks: &[usize],
    end: &str,
) {
    let width = |s: &str| s.chars().count();
    let total = indent.len() + lhs.len() + expr.len() + end.len();
    if breaks.is_empty()
        || total <= LINE_WIDTH
        || width(indent) + width(lhs) + width(expr) + width(end) <= LINE_WIDTH
    {
        for part in [indent, lhs, expr, end, "\n"] {
            out.push_str(part);
        }
        return;
    }
    let continuation = width(indent) + INDENT.len();
    out.push_str(indent);
    out.push_str(lhs);
    let first = &expr[..breaks[0]];
    out.push_str(first);
    let mut column = width(indent) + width(lhs) + width(first);
    for (k, &start) in breaks.iter().enumerate() {
        // Skip the space before the operator: each segment starts with the operator.
        let stop = breaks.get(k + 1).copied().unwrap_or(expr.len());
        let segment = &expr[start + 1..stop];
        let last = k + 1 == breaks.len();
        let needed = width(segment) + if last { width(end) } else { 0 };
        if column + 1 + needed <= LINE_WIDTH {
            out.push(' ');
            column += 1;
        } else {
            out.push('\n');
            out.push_str(indent);
            out.push_str(INDENT);
            column = continuation;
        }
        out.push_str(segment);
        column += width(segment);
    }
    out.push_str(end);
    out.push('\n');
}

impl Program {
    /// Appends `{indent}let t{i} = …;` for each temporary, one statement per line (wrapped as
    /// [`LINE_WIDTH`] says). `bind_symbol` appends the text that reads a symbol (a place or path
    /// expression such as `q[0]` or `p.mass`).
    pub fn write_temporaries(
        &self,
        out: &mut String,
        indent: &str,
        bind_symbol: &mut dyn FnMut(SymbolId, &mut String),
    ) {
        let mut emitter = TextEmitter { bind_symbol };
        let mut expr = String::new();
        let mut lhs = String::new();
        let mut breaks = Vec::new();
        for (i, e) in self.temps.iter().enumerate() {
            expr.clear();
            lhs.clear();
            breaks.clear();
            let _ = write!(lhs, "let t{i} = ");
            emitter.write(e, &mut expr, Some(&mut breaks));
            write_wrapped(out, indent, &lhs, &expr, &breaks, ";");
        }
    }

    /// Appends output `i` as the line `{indent}{lhs}{expression}{end}` (wrapped as
    /// [`LINE_WIDTH`] says), e.g. `lhs = "m[0][1] = "` and `end = ";"`, or both empty for a tail
    /// expression. The expression is complete, fit for the right-hand side of an assignment.
    /// Returns `false` (and writes nothing) if there is no output `i`.
    pub fn write_output(
        &self,
        i: usize,
        out: &mut String,
        indent: &str,
        lhs: &str,
        end: &str,
        bind_symbol: &mut dyn FnMut(SymbolId, &mut String),
    ) -> bool {
        let Some(e) = self.outputs.get(i) else {
            return false;
        };
        let mut emitter = TextEmitter { bind_symbol };
        let mut expr = String::new();
        let mut breaks = Vec::new();
        emitter.write(e, &mut expr, Some(&mut breaks));
        write_wrapped(out, indent, lhs, &expr, &breaks, end);
        true
    }

    /// The whole program as source text: [`Self::write_temporaries`], then for each output `i`
    /// the line `{indent}{output_lhs(i)}{expression};`. Deterministic: the same program and
    /// bindings always give the same text.
    #[must_use]
    pub fn to_source(
        &self,
        indent: &str,
        bind_symbol: &mut dyn FnMut(SymbolId, &mut String),
        output_lhs: &dyn Fn(usize) -> String,
    ) -> String {
        let mut out = String::new();
        self.write_temporaries(&mut out, indent, bind_symbol);
        for i in 0..self.outputs.len() {
            let lhs = output_lhs(i);
            self.write_output(i, &mut out, indent, &lhs, ";", bind_symbol);
        }
        out
    }

    /// The program as tokens (lexed from the text of [`Self::write_temporaries`] and
    /// [`Self::write_output`]): `let t0 = …;` for each temporary, then `assign_output(i, expr)`
    /// for each output `i`. `bind_symbol` gives the tokens that read a symbol (a place or
    /// path expression such as `q[0]` or `self.mass`); `expr` is a complete expression, fit
    /// for the right-hand side of an assignment or a function argument. Outputs that are
    /// numbers or bare symbols are passed directly. Deterministic: the same program always
    /// gives the same tokens.
    #[must_use]
    pub fn to_tokens(
        &self,
        arena: &Arena,
        bind_symbol: &dyn Fn(SymbolId) -> TokenStream,
        assign_output: &dyn Fn(usize, TokenStream) -> TokenStream,
    ) -> TokenStream {
        // The arena is not needed to print (the program holds everything), but keeping it in
        // the signature lets callers name symbols via `arena.symbol_name`.
        let _ = arena;
        let mut bind = |s: SymbolId, out: &mut String| {
            let _ = write!(out, "{}", bind_symbol(s));
        };
        let mut text = String::new();
        self.write_temporaries(&mut text, "", &mut bind);
        let mut tokens = lex(&text);
        for i in 0..self.outputs.len() {
            text.clear();
            self.write_output(i, &mut text, "", "", "", &mut bind);
            tokens.extend(assign_output(i, lex(&text)));
        }
        tokens
    }
}
