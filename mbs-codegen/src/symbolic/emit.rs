//! Emission of a [`Program`] as formatted Rust source text: `let t0 = …;` per temporary, then
//! one caller-formatted statement per output, one statement per line. Lines longer than
//! [`LINE_WIDTH`] columns are wrapped before top-level binary operators (continuation lines one
//! indentation level deeper, operator first, like rustfmt's binary chains), and an operand
//! still too wide at the operators inside its parentheses, one level deeper again.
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
use super::node::{PIECEWISE_PATH, SymbolId};
use super::program::{PExpr, Program};

/// Lines longer than this many columns are wrapped (rustfmt's default `max_width`).
pub const LINE_WIDTH: usize = 100;

/// One indentation level.
const INDENT: &str = "    ";

/// The module of the elementary functions the emitted code calls (`sin`, `powi`, …; see
/// `mbs_runtime::math`).
pub const MATH_PATH: &str = "::mbs_runtime::math::";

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
///
/// NaN and the infinities have no literal: they are an error, and nothing is written. The
/// emitted code therefore never contains a non-finite constant (the spec checker rejects
/// every non-finite parameter-only value, and the simplifier never folds one).
pub fn write_float(v: f64, out: &mut String) -> Result<(), NonFiniteLiteral> {
    if !v.is_finite() {
        return Err(NonFiniteLiteral(v));
    }
    debug_assert!(v >= 0.0);
    if let Some((_, name)) = NAMED_CONSTANTS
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
    Ok(())
}

/// Tokens of [`write_float`]'s text: a non-negative float that parses back to exactly `v`;
/// an error for NaN and the infinities.
pub fn float_literal(v: f64) -> Result<TokenStream, NonFiniteLiteral> {
    let mut text = String::new();
    write_float(v, &mut text)?;
    Ok(lex(&text))
}

/// A constant that cannot be written as a Rust literal: NaN or an infinity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonFiniteLiteral(pub f64);

impl std::fmt::Display for NonFiniteLiteral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the constant {} cannot be emitted as a Rust literal",
            self.0
        )
    }
}

impl std::error::Error for NonFiniteLiteral {}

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

/// Writes expressions as text, reading symbols through the caller's binding, and records
/// where a long line may be wrapped: before each binary operator, with its nesting depth in
/// the expression (0 for the operators of the whole expression, 1 inside its operands, …).
struct TextEmitter<'b> {
    bind_symbol: &'b mut dyn FnMut(SymbolId, &mut String),
    /// Nesting depth of the expression being written.
    depth: u32,
    /// `(position of the space before an operator, nesting depth)`, in text order.
    breaks: Vec<(usize, u32)>,
    /// The first constant that could not be written (the text is then incomplete).
    non_finite: Option<NonFiniteLiteral>,
}

impl<'b> TextEmitter<'b> {
    fn new(bind_symbol: &'b mut dyn FnMut(SymbolId, &mut String)) -> Self {
        TextEmitter {
            bind_symbol,
            depth: 0,
            breaks: Vec::new(),
            non_finite: None,
        }
    }

    /// Writes `e` alone into `out` (cleared first), recording its break positions.
    fn expression(&mut self, e: &PExpr, out: &mut String) {
        out.clear();
        self.breaks.clear();
        self.depth = 0;
        self.write(e, out);
    }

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
            | PExpr::Atan2(..)
            | PExpr::Max(..)
            | PExpr::Min(..) => Prec::Postfix,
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

    fn open(out: &mut String) {
        out.push('(');
    }

    fn close(out: &mut String) {
        out.push(')');
    }

    /// An operand of the expression being written, one nesting level deeper.
    fn operand(&mut self, e: &PExpr, min: Prec, out: &mut String) {
        self.depth += 1;
        self.at_least(e, min, out);
        self.depth -= 1;
    }

    /// A binary operator (` + `, ` * `, …), a place to wrap.
    fn operator(&mut self, op: &str, out: &mut String) {
        self.breaks.push((out.len(), self.depth));
        out.push_str(op);
    }

    /// `e` with binding strength at least `min`, parenthesised otherwise.
    fn at_least(&mut self, e: &PExpr, min: Prec, out: &mut String) {
        if Self::prec(e) < min {
            Self::open(out);
            self.write(e, out);
            Self::close(out);
        } else {
            self.write(e, out);
        }
    }

    /// `::mbs_runtime::math::function(first, args…)`: the core-only functions of
    /// `mbs_runtime::math` (libm), not the `f64` methods, which need `std`; the same functions
    /// run in a std and a `#![no_std]` build, so both compute the same bits.
    fn call(&mut self, first: &PExpr, function: &str, args: &[CallArg<'_>], out: &mut String) {
        out.push_str(MATH_PATH);
        out.push_str(function);
        Self::open(out);
        self.operand(first, Prec::Sum, out);
        for arg in args {
            out.push_str(", ");
            match arg {
                CallArg::Int(k) => {
                    let _ = write!(out, "{k}");
                }
                CallArg::Expr(e) => self.operand(e, Prec::Sum, out),
            }
        }
        Self::close(out);
    }

    /// `-e`, pushing the sign into a product's first factor.
    fn negated(&mut self, e: &PExpr, out: &mut String) {
        match e {
            PExpr::Prod { neg, num, den } => self.product(!*neg, num, den, out),
            PExpr::Num(v) => self.write(&PExpr::Num(-*v), out),
            other => {
                out.push('-');
                self.operand(other, Prec::Unary, out);
            }
        }
    }

    /// Factors joined by ` * `.
    fn factors(&mut self, factors: &[PExpr], out: &mut String) {
        for (i, f) in factors.iter().enumerate() {
            if i > 0 {
                self.operator(" * ", out);
            }
            self.operand(f, Prec::Unary, out);
        }
    }

    fn product(&mut self, neg: bool, num: &[PExpr], den: &[PExpr], out: &mut String) {
        if neg {
            out.push('-');
        }
        if num.is_empty() {
            out.push_str("1.0");
        }
        self.factors(num, out);
        match den {
            [] => {}
            [d] => {
                self.operator(" / ", out);
                self.operand(d, Prec::Postfix, out);
            }
            many => {
                self.operator(" / ", out);
                Self::open(out);
                self.depth += 1;
                self.factors(many, out);
                self.depth -= 1;
                Self::close(out);
            }
        }
    }

    /// A literal, or the error recorded (first one wins).
    fn literal(&mut self, v: f64, out: &mut String) {
        if let Err(e) = write_float(v, out) {
            self.non_finite.get_or_insert(e);
        }
    }

    /// The first non-finite constant met so far, as an error.
    fn status(&self) -> Result<(), NonFiniteLiteral> {
        self.non_finite.map_or(Ok(()), Err)
    }

    fn write(&mut self, e: &PExpr, out: &mut String) {
        match e {
            PExpr::Num(v) if *v < 0.0 => {
                out.push('-');
                self.literal(-*v, out);
            }
            PExpr::Num(v) => self.literal(*v, out),
            PExpr::Sym(s) => (self.bind_symbol)(*s, out),
            PExpr::Temp(t) => {
                let _ = write!(out, "t{t}");
            }
            PExpr::Sum(items) => {
                for (i, (negated, item)) in items.iter().enumerate() {
                    if i == 0 {
                        if *negated {
                            self.depth += 1;
                            self.negated(item, out);
                            self.depth -= 1;
                        } else {
                            self.operand(item, Prec::Product, out);
                        }
                    } else {
                        self.operator(if *negated { " - " } else { " + " }, out);
                        self.operand(item, Prec::Product, out);
                    }
                }
            }
            PExpr::Prod { neg, num, den } => self.product(*neg, num, den, out),
            PExpr::Powi(b, k) => self.call(b, "powi", &[CallArg::Int(*k)], out),
            PExpr::Call(f, a) => match f.free_function() {
                Some(name) => self.free_call(name, &[a], out),
                None => self.call(a, f.method_name(), &[], out),
            },
            PExpr::Pow(a, b) => self.call(a, "powf", &[CallArg::Expr(b)], out),
            PExpr::Atan2(y, x) => self.call(y, "atan2", &[CallArg::Expr(x)], out),
            PExpr::Max(a, b) => self.free_call("max", &[a, b], out),
            PExpr::Min(a, b) => self.free_call("min", &[a, b], out),
        }
    }

    /// `{PIECEWISE_PATH}::name(args)`: the piecewise functions, whose `f64` methods would
    /// drop a NaN operand (`f64::max`) or give ±1 at ±0 (`f64::signum`).
    fn free_call(&mut self, name: &str, args: &[&PExpr], out: &mut String) {
        out.push_str(PIECEWISE_PATH);
        out.push_str("::");
        out.push_str(name);
        Self::open(out);
        for (i, arg) in args.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            self.operand(arg, Prec::Sum, out);
        }
        Self::close(out);
    }
}

/// Column width of source text.
fn width(text: &str) -> usize {
    text.chars().count()
}

/// Appends `{indent}{lhs}{expr}{end}` and a newline. If that is wider than [`LINE_WIDTH`],
/// `expr` is wrapped before its binary operators (`breaks`, with their parenthesis depths):
/// first at the outermost ones, as many operands per line as fit, continuation lines one
/// indentation level deeper and starting with the operator; an operand still too wide is
/// wrapped the same way at the operators inside its parentheses, one more level deeper. Text
/// without operators stays on one line, however wide.
fn write_wrapped(
    out: &mut String,
    indent: &str,
    lhs: &str,
    expr: &str,
    breaks: &[(usize, u32)],
    end: &str,
) {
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
    out.push_str(indent);
    out.push_str(lhs);
    let mut wrapper = Wrapper {
        out,
        expr,
        breaks,
        indent,
        column: width(indent) + width(lhs),
    };
    wrapper.range(0, expr.len(), width(end), 1);
    out.push_str(end);
    out.push('\n');
}

/// State of [`write_wrapped`]: the text so far and the current column.
struct Wrapper<'o, 'e> {
    out: &'o mut String,
    expr: &'e str,
    breaks: &'e [(usize, u32)],
    indent: &'e str,
    column: usize,
}

impl Wrapper<'_, '_> {
    fn push(&mut self, text: &str) {
        self.out.push_str(text);
        self.column += width(text);
    }

    /// Starts a continuation line `level` levels deeper than the statement.
    fn newline(&mut self, level: usize) {
        self.out.push('\n');
        self.out.push_str(self.indent);
        for _ in 0..level {
            self.out.push_str(INDENT);
        }
        self.column = width(self.indent) + level * INDENT.len();
    }

    /// Writes `expr[start..end]` from the current column, followed by `tail` columns that the
    /// caller writes, wrapping at the outermost operators inside the range; continuation lines
    /// are `level` levels deep.
    fn range(&mut self, start: usize, end: usize, tail: usize, level: usize) {
        let inside = {
            let from = self.breaks.partition_point(|&(p, _)| p < start);
            let to = self.breaks.partition_point(|&(p, _)| p < end);
            &self.breaks[from..to]
        };
        let Some(depth) = inside.iter().map(|&(_, d)| d).min() else {
            self.push(&self.expr[start..end]);
            return;
        };
        // Pieces between the outermost operators; each but the first starts with its
        // operator (the space before it is the break itself).
        let cuts: Vec<usize> = (inside.iter())
            .filter(|&&(_, d)| d == depth)
            .map(|&(p, _)| p)
            .collect();
        let mut piece_start = start;
        // After a piece spread over several lines, the next one starts a line of its own.
        let mut after_wrapped = false;
        for k in 0..=cuts.len() {
            let piece_end = cuts.get(k).copied().unwrap_or(end);
            let last = k == cuts.len();
            let needed = width(&self.expr[piece_start..piece_end]) + if last { tail } else { 0 };
            if k > 0 {
                if !after_wrapped && self.column + 1 + needed <= LINE_WIDTH {
                    self.push(" ");
                } else {
                    self.newline(level);
                }
            }
            after_wrapped = self.column + needed > LINE_WIDTH;
            if after_wrapped {
                self.range(
                    piece_start,
                    piece_end,
                    if last { tail } else { 0 },
                    level + 1,
                );
            } else {
                self.push(&self.expr[piece_start..piece_end]);
            }
            // Skip the space before the next operator.
            piece_start = piece_end + 1;
        }
    }
}

impl Program {
    /// Appends `{indent}let t{i} = …;` for each temporary, one statement per line (wrapped as
    /// [`LINE_WIDTH`] says). `bind_symbol` appends the text that reads a symbol (a place or path
    /// expression such as `q[0]` or `p.mass`). An error if a constant is NaN or infinite
    /// (then `out` holds incomplete text, to be discarded).
    pub fn write_temporaries(
        &self,
        out: &mut String,
        indent: &str,
        bind_symbol: &mut dyn FnMut(SymbolId, &mut String),
    ) -> Result<(), NonFiniteLiteral> {
        let mut emitter = TextEmitter::new(bind_symbol);
        let mut expr = String::new();
        let mut lhs = String::new();
        let pairs = self.sin_cos_pairs();
        for (i, e) in self.temps.iter().enumerate() {
            lhs.clear();
            match (pairs[i], &self.sin_cos, e) {
                // The pair is defined at the first of its two temporaries.
                (Some((sine, cosine)), Some(path), PExpr::Call(_, argument)) => {
                    if i > sine.min(cosine) {
                        continue;
                    }
                    let _ = write!(lhs, "let (t{sine}, t{cosine}) = ");
                    expr.clear();
                    expr.push_str(path);
                    expr.push('(');
                    let mut inner = String::new();
                    emitter.expression(argument, &mut inner);
                    expr.push_str(&inner);
                    expr.push(')');
                    write_wrapped(out, indent, &lhs, &expr, &[], ";");
                }
                _ => {
                    let _ = write!(lhs, "let t{i} = ");
                    emitter.expression(e, &mut expr);
                    write_wrapped(out, indent, &lhs, &expr, &emitter.breaks, ";");
                }
            }
        }
        emitter.status()
    }

    /// Appends output `i` as the line `{indent}{lhs}{expression}{end}` (wrapped as
    /// [`LINE_WIDTH`] says), e.g. `lhs = "m[0][1] = "` and `end = ";"`, or both empty for a tail
    /// expression. The expression is complete, fit for the right-hand side of an assignment.
    /// Returns `false` (and writes nothing) if there is no output `i`, an error if a constant
    /// is NaN or infinite (and writes nothing).
    pub fn write_output(
        &self,
        i: usize,
        out: &mut String,
        indent: &str,
        lhs: &str,
        end: &str,
        bind_symbol: &mut dyn FnMut(SymbolId, &mut String),
    ) -> Result<bool, NonFiniteLiteral> {
        let Some(e) = self.outputs.get(i) else {
            return Ok(false);
        };
        let mut emitter = TextEmitter::new(bind_symbol);
        let mut expr = String::new();
        emitter.expression(e, &mut expr);
        emitter.status()?;
        write_wrapped(out, indent, lhs, &expr, &emitter.breaks, end);
        Ok(true)
    }

    /// The whole program as source text: [`Self::write_temporaries`], then for each output `i`
    /// the line `{indent}{output_lhs(i)}{expression};`. Deterministic: the same program and
    /// bindings always give the same text. An error if a constant is NaN or infinite.
    pub fn to_source(
        &self,
        indent: &str,
        bind_symbol: &mut dyn FnMut(SymbolId, &mut String),
        output_lhs: &dyn Fn(usize) -> String,
    ) -> Result<String, NonFiniteLiteral> {
        let mut out = String::new();
        self.write_temporaries(&mut out, indent, bind_symbol)?;
        for i in 0..self.outputs.len() {
            let lhs = output_lhs(i);
            self.write_output(i, &mut out, indent, &lhs, ";", bind_symbol)?;
        }
        Ok(out)
    }

    /// The program as tokens (lexed from the text of [`Self::write_temporaries`] and
    /// [`Self::write_output`]): `let t0 = …;` for each temporary, then `assign_output(i, expr)`
    /// for each output `i`. `bind_symbol` gives the tokens that read a symbol (a place or
    /// path expression such as `q[0]` or `self.mass`); `expr` is a complete expression, fit
    /// for the right-hand side of an assignment or a function argument. Outputs that are
    /// numbers or bare symbols are passed directly. Deterministic: the same program always
    /// gives the same tokens. An error if a constant is NaN or infinite.
    pub fn to_tokens(
        &self,
        arena: &Arena,
        bind_symbol: &dyn Fn(SymbolId) -> TokenStream,
        assign_output: &dyn Fn(usize, TokenStream) -> TokenStream,
    ) -> Result<TokenStream, NonFiniteLiteral> {
        // The arena is not needed to print (the program holds everything), but keeping it in
        // the signature lets callers name symbols via `arena.symbol_name`.
        let _ = arena;
        let mut bind = |s: SymbolId, out: &mut String| {
            let _ = write!(out, "{}", bind_symbol(s));
        };
        let mut text = String::new();
        self.write_temporaries(&mut text, "", &mut bind)?;
        let mut tokens = lex(&text);
        for i in 0..self.outputs.len() {
            text.clear();
            self.write_output(i, &mut text, "", "", "", &mut bind)?;
            tokens.extend(assign_output(i, lex(&text)));
        }
        Ok(tokens)
    }
}
