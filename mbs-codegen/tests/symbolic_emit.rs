//! Emission: float literals round-trip, emitted code computes exactly (bit for bit) what
//! `Program::eval` computes (checked by interpreting the emitted tokens with `syn`), output is
//! deterministic across arenas and processes, and a golden file of generated code is compiled
//! (and linted by `cargo clippy --all-targets -D warnings`) as part of this test crate.
//!
//! The property tests run from a fixed RNG seed (deterministic in CI); set
//! `PROPTEST_RNG_SEED=<n>` (and `PROPTEST_CASES=<n>`) to explore others.

#[rustfmt::skip]
#[path = "symbolic_golden/sample.rs"]
mod sample;

use mbs_codegen::symbolic::{Arena, ExprId, Program, SymbolId, float_literal};
use proc_macro2::TokenStream;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use quote::{format_ident, quote};

/// Interprets the emitted statements: `let t = e;` and `out[i] = e;`.
fn interpret(tokens: TokenStream, x: &[f64], n_out: usize) -> Vec<f64> {
    let block: syn::Block = syn::parse2(quote!({ #tokens })).expect("emitted code parses");
    let mut env: Vec<(String, f64)> = (0..x.len()).map(|i| (format!("x{i}"), x[i])).collect();
    let mut out = vec![f64::NAN; n_out];
    for stmt in &block.stmts {
        match stmt {
            syn::Stmt::Local(l) => {
                let syn::Pat::Ident(name) = &l.pat else {
                    panic!("let pattern")
                };
                let init = l.init.as_ref().expect("initialised");
                let v = eval(&init.expr, &env);
                env.push((name.ident.to_string(), v));
            }
            syn::Stmt::Expr(syn::Expr::Assign(a), _) => {
                let syn::Expr::Index(ix) = &*a.left else {
                    panic!("out[i]")
                };
                let i = eval(&ix.index, &env) as usize;
                out[i] = eval(&a.right, &env);
            }
            other => panic!("unexpected statement {}", quote!(#other)),
        }
    }
    out
}

fn eval(e: &syn::Expr, env: &[(String, f64)]) -> f64 {
    use syn::{BinOp, Expr, Lit, UnOp};
    match e {
        Expr::Lit(l) => match &l.lit {
            Lit::Float(f) => f.base10_parse().unwrap(),
            Lit::Int(i) => i.base10_parse::<i64>().unwrap() as f64,
            other => panic!("literal {}", quote!(#other)),
        },
        Expr::Path(p) => {
            let name = quote!(#p).to_string().replace(' ', "");
            if let Some(c) = name.strip_prefix("::core::f64::consts::") {
                use std::f64::consts::*;
                return match c {
                    "PI" => PI,
                    "TAU" => TAU,
                    "E" => E,
                    "FRAC_PI_2" => FRAC_PI_2,
                    "FRAC_PI_3" => FRAC_PI_3,
                    "FRAC_PI_4" => FRAC_PI_4,
                    "FRAC_PI_6" => FRAC_PI_6,
                    "FRAC_PI_8" => FRAC_PI_8,
                    "FRAC_1_PI" => FRAC_1_PI,
                    "FRAC_2_PI" => FRAC_2_PI,
                    "FRAC_2_SQRT_PI" => FRAC_2_SQRT_PI,
                    "SQRT_2" => SQRT_2,
                    "FRAC_1_SQRT_2" => FRAC_1_SQRT_2,
                    "LN_2" => LN_2,
                    "LN_10" => LN_10,
                    "LOG2_E" => LOG2_E,
                    "LOG10_E" => LOG10_E,
                    "LOG2_10" => LOG2_10,
                    "LOG10_2" => LOG10_2,
                    other => panic!("constant {other}"),
                };
            }
            env.iter()
                .rev()
                .find(|(n, _)| *n == name)
                .unwrap_or_else(|| panic!("unbound {name}"))
                .1
        }
        Expr::Paren(p) => eval(&p.expr, env),
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => -eval(&u.expr, env),
        Expr::Binary(b) => {
            let (l, r) = (eval(&b.left, env), eval(&b.right, env));
            match b.op {
                BinOp::Add(_) => l + r,
                BinOp::Sub(_) => l - r,
                BinOp::Mul(_) => l * r,
                BinOp::Div(_) => l / r,
                _ => panic!("operator"),
            }
        }
        // `x.sin()` and friends need `std`; the emitted code must not call them.
        Expr::MethodCall(m) => panic!("an f64 method call: {}", quote!(#m)),
        Expr::Call(c) => {
            let Expr::Path(p) = &*c.func else {
                panic!("call")
            };
            let segs: Vec<String> = p
                .path
                .segments
                .iter()
                .map(|s| s.ident.to_string())
                .collect();
            // Every function is called through `::mbs_runtime::math` (core-only, libm).
            assert_eq!(segs[..2], ["mbs_runtime", "math"], "{segs:?}");
            let args: Vec<f64> = c.args.iter().map(|a| eval(a, env)).collect();
            apply(&segs[2], args[0], &args[1..])
        }
        other => panic!("expression {}", quote!(#other)),
    }
}

/// The functions of `mbs_runtime::math`, called directly (the interpreter checks which
/// function is called with which arguments; `mbs_runtime::math` is what the emitted code runs).
fn apply(method: &str, r: f64, args: &[f64]) -> f64 {
    use mbs_runtime::math;
    match method {
        "sin" => math::sin(r),
        "cos" => math::cos(r),
        "tan" => math::tan(r),
        "exp" => math::exp(r),
        "ln" => math::ln(r),
        "sqrt" => math::sqrt(r),
        "abs" => math::abs(r),
        "powi" => math::powi(r, args[0] as i32),
        "powf" => math::powf(r, args[0]),
        "atan2" => math::atan2(r, args[0]),
        other => panic!("method {other}"),
    }
}

/// A random DAG: each step combines two earlier nodes (so nodes get shared).
fn random_dag(a: &mut Arena, steps: &[(u8, usize, usize, i8)]) -> Vec<ExprId> {
    let s: Vec<SymbolId> = (0..3).map(|i| a.symbol(&format!("x{i}"))).collect();
    let mut pool: Vec<ExprId> = s.iter().map(|s| a.var(*s)).collect();
    for c in [-2.5, 3.0, 0.1, 1e-7, 2.5e20, std::f64::consts::PI] {
        pool.push(a.num(c));
    }
    for &(op, i, j, k) in steps {
        let (p, q) = (pool[i % pool.len()], pool[j % pool.len()]);
        let e = match op % 13 {
            0 => a.add(p, q),
            1 => a.sub(p, q),
            2 => a.mul(p, q),
            3 => a.div(p, q),
            4 => a.neg(p),
            5 => a.powi(p, i32::from(k % 4)),
            6 => a.sin(p),
            7 => a.cos(p),
            8 => a.sqrt(p),
            9 => a.atan2(p, q),
            10 => a.pow(p, q),
            11 => a.exp(p),
            _ => {
                let c = a.num(f64::from(k) * 0.25);
                let m = a.mul(c, p);
                a.add(m, q)
            }
        };
        pool.push(e);
    }
    pool
}

fn emit(a: &Arena, p: &Program) -> TokenStream {
    p.to_tokens(
        a,
        &|s| {
            let id = format_ident!("{}", a.symbol_name(s));
            quote!(#id)
        },
        &|i, e| quote!(out[#i] = #e;),
    )
    .unwrap()
}

/// `cases` cases from a fixed seed, unless `PROPTEST_RNG_SEED` (resp. `PROPTEST_CASES`) is
/// set (same scheme as `symbolic_props.rs`; passes for seeds 1..=30).
fn config(cases: u32) -> ProptestConfig {
    let env = ProptestConfig::default(); // reads the PROPTEST_* variables
    let set = |var: &str| std::env::var_os(var).is_some();
    ProptestConfig {
        cases: if set("PROPTEST_CASES") {
            env.cases
        } else {
            cases
        },
        rng_seed: if set("PROPTEST_RNG_SEED") {
            env.rng_seed
        } else {
            RngSeed::Fixed(0x5eed_e417_0000_0001)
        },
        failure_persistence: None,
        ..env
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// Every finite non-negative float prints as tokens that parse back to the same bits.
    #[test]
    fn float_literals_round_trip(bits in 0u64..0x7ff0_0000_0000_0000) {
        let v = f64::from_bits(bits);
        let text = float_literal(v).unwrap().to_string().replace(' ', "");
        let back = if text.starts_with("::core") {
            eval(&syn::parse_str(&text).unwrap(), &[])
        } else {
            text.parse::<f64>().unwrap()
        };
        prop_assert_eq!(back.to_bits(), v.to_bits(), "{}", text);
        prop_assert!(text.len() <= 25, "{}", text);
    }

    /// The emitted tokens, interpreted, give exactly `Program::eval`'s values.
    #[test]
    fn emitted_code_computes_program_values(
        steps in prop::collection::vec((any::<u8>(), any::<usize>(), any::<usize>(), any::<i8>()), 1..40),
        x in [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64],
    ) {
        let mut a = Arena::new();
        let pool = random_dag(&mut a, &steps);
        let outs: Vec<ExprId> = pool.iter().rev().take(4).copied().collect();
        let p = Program::new(&a, &outs);
        let mut want = vec![0.0; outs.len()];
        p.eval(&|s| x[s.index()], &mut want);
        let got = interpret(emit(&a, &p), &x, outs.len());
        for (w, g) in want.iter().zip(&got) {
            prop_assert!(w.to_bits() == g.to_bits() || (w.is_nan() && g.is_nan()), "{w} vs {g}");
        }
    }
}

fn sample_outputs(a: &mut Arena) -> Vec<ExprId> {
    let q: Vec<SymbolId> = (0..2).map(|i| a.symbol(&format!("x{i}"))).collect();
    let (q0, q1) = (a.var(q[0]), a.var(q[1]));
    let (l, m) = (a.num(0.75), a.num(3.0));
    let d = a.sub(q1, q0);
    let (c, s) = (a.cos(d), a.sin(d));
    let ls = a.mul(l, s);
    let x = a.neg(ls);
    let y = a.mul(l, c);
    let r2 = {
        let (x2, y2) = (a.powi(x, 2), a.powi(y, 2));
        a.add(x2, y2)
    };
    let r = a.sqrt(r2);
    let g = a.num(9.81);
    let pe = a.product(&[m, g, y]);
    let ke = {
        let v2 = a.powi(q1, 2);
        let half = a.num(0.5);
        a.product(&[half, m, v2])
    };
    let third = a.div(ke, m);
    let pi = a.num(std::f64::consts::PI);
    let ang = a.atan2(x, y);
    let wrapped = a.sub(ang, pi);
    let tiny = a.num(1e-9);
    let big = a.num(6.02e23);
    let scaled = a.product(&[tiny, big, q0]);
    let inv = a.powi(r, -2);
    let one = a.one();
    let minus = a.sub(one, q0);
    vec![x, y, r, pe, third, wrapped, scaled, inv, minus, g]
}

/// The sample program as a formatted Rust file (prettyplease), the golden text.
fn sample_source() -> String {
    let mut a = Arena::new();
    let outs = sample_outputs(&mut a);
    let p = Program::new(&a, &outs);
    let n = outs.len();
    let body = p
        .to_tokens(
            &a,
            &|s| {
                let i = proc_macro2::Literal::usize_unsuffixed(s.index());
                quote!(x[#i])
            },
            &|i, e| {
                let i = proc_macro2::Literal::usize_unsuffixed(i);
                quote!(out[#i] = #e;)
            },
        )
        .unwrap();
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let file: syn::File = syn::parse2(quote! {
        /// Generated by `tests/symbolic_emit.rs` (`UPDATE_GOLDEN=1` rewrites this file).
        pub fn eval(x: &[f64; 2], out: &mut [f64; #n]) {
            #body
        }
    })
    .expect("valid file");
    format!("// @generated\n{}", prettyplease::unparse(&file))
}

#[test]
fn golden_sample_is_up_to_date_and_matches_program() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/symbolic_golden/sample.rs"
    );
    let src = sample_source();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(path, &src).unwrap();
    }
    let on_disk = std::fs::read_to_string(path).unwrap();
    assert_eq!(
        on_disk, src,
        "golden file out of date: rerun with UPDATE_GOLDEN=1 and review"
    );

    // The compiled golden code computes what the program computes, bit for bit.
    let mut a = Arena::new();
    let outs = sample_outputs(&mut a);
    let p = Program::new(&a, &outs);
    let x = [0.3, -1.2];
    let mut want = vec![0.0; outs.len()];
    p.eval(&|s| x[s.index()], &mut want);
    let mut got = [0.0; 10];
    sample::eval(&x, &mut got);
    assert_eq!(
        want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        got.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    // Hand-computed spot checks: out[1] = 0.75 cos(x1 − x0), out[9] = 9.81.
    assert_eq!(got[1], 0.75 * (-1.2f64 - 0.3).cos());
    assert_eq!(got[9], 9.81);
    // Division by 3 stays a division (bit-faithful), 1/x² is emitted as a division.
    assert!(src.contains("/ 3.0"), "{src}");
}

/// Child mode of the cross-process determinism test: print the emitted sample.
#[test]
fn print_sample_when_asked() {
    if std::env::var_os("MBS_SYMBOLIC_PRINT_SAMPLE").is_some() {
        println!("<<<{}>>>", sample_source());
    }
}

#[test]
fn emission_is_deterministic_across_arenas_and_processes() {
    let first = sample_source();
    assert_eq!(first, sample_source());
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new(exe)
        .args([
            "--exact",
            "print_sample_when_asked",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("MBS_SYMBOLIC_PRINT_SAMPLE", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    let start = stdout.find("<<<").expect("child printed the sample") + 3;
    let end = stdout.rfind(">>>").unwrap();
    assert_eq!(&stdout[start..end], first);
}
