//! Tokens for numbers and for spec expressions (derived-parameter definitions). Only finite
//! numbers and validated identifiers reach the output; parentheses are placed by precedence so
//! the emitted code is warning-free and keeps the spec's evaluation order.

use mbs_spec::{BinaryOp, Expr, Function, Model, Symbol};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::CodegenError;

/// An `f64` literal (`200.0`, `-0.15` as `-0.15`), or an error for NaN and infinities.
pub fn number(value: f64, what: &str) -> Result<TokenStream, CodegenError> {
    if !value.is_finite() {
        return Err(CodegenError::NonFinite {
            what: what.to_owned(),
            value,
        });
    }
    let magnitude = Literal::f64_unsuffixed(value.abs());
    Ok(if value.is_sign_negative() && value != 0.0 {
        quote!(-#magnitude)
    } else {
        quote!(#magnitude)
    })
}

/// A `usize` literal without suffix.
pub fn index(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// An identifier from a validated name.
pub fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

// Precedence levels: 1 additive, 2 multiplicative, 3 unary minus, 4 atoms and function calls.
const ADDITIVE: u8 = 1;
const MULTIPLICATIVE: u8 = 2;
const UNARY: u8 = 3;
const ATOM: u8 = 4;

fn paren(tokens: TokenStream, level: u8, needed: u8) -> TokenStream {
    if level >= needed {
        tokens
    } else {
        quote!((#tokens))
    }
}

/// Tokens for a spec expression over parameters only, inside a method of the parameter
/// struct: every parameter is the field `self.name`.
pub fn parameter_expr(model: &Model, expr: &Expr) -> Result<TokenStream, CodegenError> {
    Ok(emit(model, expr)?.0)
}

fn emit(model: &Model, expr: &Expr) -> Result<(TokenStream, u8), CodegenError> {
    Ok(match expr {
        Expr::Number(v) => {
            let level = if *v < 0.0 { UNARY } else { ATOM };
            (number(*v, "a number in a parameter definition")?, level)
        }
        Expr::Symbol(Symbol::Parameter(p)) => {
            let parameter = &model.parameters[p.0];
            let field = ident(&parameter.name);
            (quote!(self.#field), ATOM)
        }
        Expr::Symbol(_) => {
            return Err(CodegenError::Unsupported {
                element: "parameter definition".to_owned(),
                reason: "a derived parameter may only use other parameters".to_owned(),
            });
        }
        Expr::Neg(a) => {
            let (a, level) = emit(model, a)?;
            let a = paren(a, level, ATOM);
            (quote!(-#a), UNARY)
        }
        Expr::Binary(BinaryOp::Pow, base, exponent) => {
            let base = argument(model, base)?;
            if let Expr::Number(n) = exponent.as_ref()
                && n.fract() == 0.0
                && n.abs() <= 64.0
            {
                // Exact: a small integer.
                #[allow(clippy::cast_possible_truncation)]
                let n = Literal::i32_unsuffixed(*n as i32);
                (quote!(::mbs_runtime::math::powi(#base, #n)), ATOM)
            } else {
                let e = argument(model, exponent)?;
                (quote!(::mbs_runtime::math::powf(#base, #e)), ATOM)
            }
        }
        Expr::Binary(op, a, b) => {
            let own = match op {
                BinaryOp::Add | BinaryOp::Sub => ADDITIVE,
                _ => MULTIPLICATIVE,
            };
            let (a, la) = emit(model, a)?;
            let (b, lb) = emit(model, b)?;
            let a = paren(a, la, own);
            let b = paren(b, lb, own + 1);
            let tokens = match op {
                BinaryOp::Add => quote!(#a + #b),
                BinaryOp::Sub => quote!(#a - #b),
                BinaryOp::Mul => quote!(#a * #b),
                _ => quote!(#a / #b),
            };
            (tokens, own)
        }
        Expr::Call(f, args) => {
            let Some(first) = args.first() else {
                return Err(CodegenError::Unsupported {
                    element: "parameter definition".to_owned(),
                    reason: format!("`{}` without arguments", f.name()),
                });
            };
            let x = argument(model, first)?;
            // The core-only functions of `mbs_runtime::math` (libm), not the `f64` methods,
            // which need `std`.
            let tokens = match f {
                Function::Sqrt => quote!(::mbs_runtime::math::sqrt(#x)),
                Function::Sin => quote!(::mbs_runtime::math::sin(#x)),
                Function::Cos => quote!(::mbs_runtime::math::cos(#x)),
                Function::Tan => quote!(::mbs_runtime::math::tan(#x)),
                Function::Exp => quote!(::mbs_runtime::math::exp(#x)),
                Function::Ln => quote!(::mbs_runtime::math::ln(#x)),
                Function::Abs => quote!(::mbs_runtime::math::abs(#x)),
                Function::Floor => quote!(::mbs_runtime::math::floor(#x)),
                Function::Sign
                | Function::Min
                | Function::Max
                | Function::SmoothStep
                | Function::Mod => piecewise_call(model, *f, args)?,
                Function::Atan2 => {
                    let Some(second) = args.get(1) else {
                        return Err(CodegenError::Unsupported {
                            element: "parameter definition".to_owned(),
                            reason: "`atan2` needs two arguments".to_owned(),
                        });
                    };
                    let second = argument(model, second)?;
                    quote!(::mbs_runtime::math::atan2(#x, #second))
                }
            };
            (tokens, ATOM)
        }
    })
}

/// A function argument: a whole expression (the call's parentheses delimit it).
fn argument(model: &Model, expr: &Expr) -> Result<TokenStream, CodegenError> {
    Ok(emit(model, expr)?.0)
}

/// A piecewise function of a derived parameter as a call of `mbs_runtime::piecewise` (the
/// path the symbolic emitter uses, `PIECEWISE_PATH`): their `f64` methods drop NaN operands.
fn piecewise_call(model: &Model, f: Function, args: &[Expr]) -> Result<TokenStream, CodegenError> {
    if args.len() != f.arity() {
        return Err(CodegenError::Unsupported {
            element: "parameter definition".to_owned(),
            reason: format!("`{}` needs {} arguments", f.name(), f.arity()),
        });
    }
    let mut emitted = Vec::with_capacity(args.len());
    for a in args {
        emitted.push(emit(model, a)?.0);
    }
    // `mod` is a Rust keyword: the function is `modulo`.
    let name = match f {
        Function::Mod => "modulo",
        _ => f.name(),
    };
    let path: TokenStream = format!("{}::{name}", crate::symbolic::PIECEWISE_PATH)
        .parse()
        .map_err(|_| CodegenError::Unsupported {
            element: "parameter definition".to_owned(),
            reason: format!("no path for `{}`", f.name()),
        })?;
    Ok(quote!(#path(#(#emitted),*)))
}
