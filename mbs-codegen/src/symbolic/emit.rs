//! Emission of a [`Program`] as Rust tokens: `let t0 = …;` per temporary, then one
//! caller-formatted assignment per output. Floats are printed so they round-trip exactly;
//! parentheses appear only where precedence needs them (no `unused_parens`), and
//! multiplications by ±1, additions of 0 or negative literals after an operator never
//! appear (the canonical form has none), so the output is clippy-clean.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use super::arena::Arena;
use super::node::SymbolId;
use super::program::{PExpr, Program};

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

/// Tokens for a non-negative float that parse back to exactly `v`: the shortest
/// round-tripping decimal (`proc_macro2::Literal::f64_unsuffixed`, which uses `Display`),
/// switching to exponent notation (`{:?}`) for very large or small magnitudes so no
/// 300-digit literals appear; exact matches of `core::f64::consts` by name.
#[must_use]
pub fn float_literal(v: f64) -> TokenStream {
    debug_assert!(v >= 0.0 || v.is_nan());
    if v.is_nan() {
        return quote!(f64::NAN);
    }
    if v.is_infinite() {
        return quote!(f64::INFINITY);
    }
    if let Some((_, name)) = NAMED_CONSTANTS
        .iter()
        .find(|(c, _)| c.to_bits() == v.to_bits())
    {
        let name = Ident::new(name, Span::call_site());
        return quote!(::core::f64::consts::#name);
    }
    if v == 0.0 || (1e-5..1e16).contains(&v) {
        let lit = Literal::f64_unsuffixed(v);
        return quote!(#lit);
    }
    // `{:?}` gives e.g. `1e-7` / `1.5e300`: a valid, round-tripping float literal.
    format!("{v:?}")
        .parse()
        .expect("Debug output of a finite f64 is a float literal")
}

struct Emitter<'a> {
    bind_symbol: &'a dyn Fn(SymbolId) -> TokenStream,
}

impl Emitter<'_> {
    fn temp(t: u32) -> TokenStream {
        let id = Ident::new(&format!("t{t}"), Span::call_site());
        quote!(#id)
    }

    /// `e` with precedence at least `min`, parenthesised otherwise.
    fn at_least(&self, e: &PExpr, min: Prec) -> TokenStream {
        let (ts, p) = self.expr(e);
        if p < min { quote!((#ts)) } else { ts }
    }

    /// A receiver for a method call: literals use the `f64::method(x, …)` form instead.
    fn call(&self, recv: &PExpr, method: &str, args: &[TokenStream]) -> TokenStream {
        let m = Ident::new(method, Span::call_site());
        if let PExpr::Num(_) = recv {
            let (r, _) = self.expr(recv);
            quote!(f64::#m(#r #(, #args)*))
        } else {
            let r = self.at_least(recv, Prec::Postfix);
            quote!(#r.#m(#(#args),*))
        }
    }

    /// `-e`, pushing the sign into a product's first factor.
    fn negated(&self, e: &PExpr) -> (TokenStream, Prec) {
        match e {
            PExpr::Prod { neg, num, den } => self.product(!*neg, num, den),
            PExpr::Num(v) => {
                let lit = float_literal(*v);
                (quote!(-#lit), Prec::Unary)
            }
            other => {
                let ts = self.at_least(other, Prec::Unary);
                (quote!(-#ts), Prec::Unary)
            }
        }
    }

    fn product(&self, neg: bool, num: &[PExpr], den: &[PExpr]) -> (TokenStream, Prec) {
        let mut ts = TokenStream::new();
        if num.is_empty() {
            let one = float_literal(1.0);
            ts.extend(quote!(#one));
        }
        for (i, f) in num.iter().enumerate() {
            let item = self.at_least(f, Prec::Unary);
            if i == 0 {
                ts.extend(item);
            } else {
                ts.extend(quote!(* #item));
            }
        }
        if neg {
            ts = quote!(-#ts);
        }
        let mut prec = if num.len() > 1 {
            Prec::Product
        } else if neg {
            Prec::Unary
        } else {
            Prec::Postfix
        };
        match den {
            [] => {}
            [d] => {
                let d = self.at_least(d, Prec::Postfix);
                ts.extend(quote!(/ #d));
                prec = Prec::Product;
            }
            many => {
                let mut inner = TokenStream::new();
                for (i, d) in many.iter().enumerate() {
                    let item = self.at_least(d, Prec::Unary);
                    if i == 0 {
                        inner.extend(item);
                    } else {
                        inner.extend(quote!(* #item));
                    }
                }
                ts.extend(quote!(/ (#inner)));
                prec = Prec::Product;
            }
        }
        (ts, prec)
    }

    fn expr(&self, e: &PExpr) -> (TokenStream, Prec) {
        match e {
            PExpr::Num(v) if *v < 0.0 => {
                let lit = float_literal(-*v);
                (quote!(-#lit), Prec::Unary)
            }
            PExpr::Num(v) => (float_literal(*v), Prec::Postfix),
            PExpr::Sym(s) => ((self.bind_symbol)(*s), Prec::Postfix),
            PExpr::Temp(t) => (Self::temp(*t), Prec::Postfix),
            PExpr::Sum(items) => {
                let mut ts = TokenStream::new();
                for (i, (negated, item)) in items.iter().enumerate() {
                    if i == 0 {
                        if *negated {
                            ts.extend(self.negated(item).0);
                        } else {
                            ts.extend(self.at_least(item, Prec::Product));
                        }
                    } else {
                        let body = self.at_least(item, Prec::Product);
                        if *negated {
                            ts.extend(quote!(- #body));
                        } else {
                            ts.extend(quote!(+ #body));
                        }
                    }
                }
                (ts, Prec::Sum)
            }
            PExpr::Prod { neg, num, den } => self.product(*neg, num, den),
            PExpr::Powi(b, k) => {
                let k = Literal::i32_unsuffixed(*k);
                (self.call(b, "powi", &[quote!(#k)]), Prec::Postfix)
            }
            PExpr::Call(f, a) => (self.call(a, f.method_name(), &[]), Prec::Postfix),
            PExpr::Pow(a, b) => {
                let b = self.expr(b).0;
                (self.call(a, "powf", &[b]), Prec::Postfix)
            }
            PExpr::Atan2(y, x) => {
                let x = self.expr(x).0;
                (self.call(y, "atan2", &[x]), Prec::Postfix)
            }
        }
    }
}

impl Program {
    /// Emits the program: `let t0 = …;` for each temporary, then `assign_output(i, expr)`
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
        let em = Emitter { bind_symbol };
        let mut ts = TokenStream::new();
        for (i, e) in self.temps.iter().enumerate() {
            let name = Emitter::temp(u32::try_from(i).expect("temporary index fits u32"));
            let (body, _) = em.expr(e);
            ts.extend(quote!(let #name = #body;));
        }
        for (i, e) in self.outputs.iter().enumerate() {
            let (body, _) = em.expr(e);
            ts.extend(assign_output(i, body));
        }
        ts
    }
}
