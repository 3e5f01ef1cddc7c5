//! The emitter cannot write a non-finite constant: the literal writer returns an error for
//! NaN and the infinities, and so do a program's text and the whole generator, instead of
//! writing `f64::NAN` or panicking. The spec checker rejects such values first (see
//! `mbs-spec/tests/hardening.rs`); these tests bypass it.

use mbs_codegen::symbolic::{Arena, NonFiniteLiteral, Program, float_literal};

#[test]
fn the_literal_writer_rejects_nan_and_infinities() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = float_literal(v).unwrap_err();
        assert!(e.0.is_nan() || e.0 == v);
    }
    assert_eq!(float_literal(1.5).unwrap().to_string(), "1.5");
}

#[test]
fn a_program_with_a_non_finite_constant_is_an_error() {
    let mut a = Arena::new();
    let x = a.symbol("x");
    let vx = a.var(x);
    let inf = a.num(f64::INFINITY);
    let e = a.mul(vx, inf);
    let program = Program::new(&a, &[e]);
    let mut bind = |_: mbs_codegen::symbolic::SymbolId, out: &mut String| out.push('x');
    let result = program.to_source("", &mut bind, &|i| format!("out[{i}] = "));
    assert_eq!(result, Err(NonFiniteLiteral(f64::INFINITY)));
}

const SPEC: &str = r#"[model]
name = "m"
dimension = "planar"
gravity = [0, "-g"]
[parameters]
g = 9.81
[[coordinates]]
name = "q"
kind = "rotational"
[[frames]]
name = "f"
rotations = [{ axis = "y", angle = "q" }]
[[bodies]]
name = "b"
frame = "f"
mass = 1
inertia = 1
cog = [1, 0]
"#;

/// A model whose parameter value was made NaN after checking: `generate` returns
/// `CodegenError::NonFinite`, it does not panic and writes nothing.
#[test]
fn the_generator_reports_a_non_finite_value() {
    let mut model = mbs_spec::parse_str(SPEC, "m.toml").unwrap();
    model.parameters[0].value = f64::NAN;
    model.parameters[0].definition = mbs_spec::ParameterDefinition::Literal(f64::NAN);
    let error = mbs_codegen::generate(&model, "M").unwrap_err();
    assert!(
        matches!(error, mbs_codegen::CodegenError::NonFinite { .. }),
        "{error}"
    );
}

/// The deepest expression the checker accepts ([`mbs_spec::MAX_HEIGHT`] levels) derives and
/// emits on a thread with the default 2 MiB stack, in a kinematic field and in a parameter.
#[test]
fn the_deepest_accepted_expression_is_generated() {
    std::thread::Builder::new()
        .stack_size(2 * 1024 * 1024)
        .spawn(|| {
            let terms = mbs_spec::MAX_HEIGHT - 1;
            let sum = format!("q{}", " + q".repeat(terms - 1));
            let g = vec!["1"; mbs_spec::MAX_HEIGHT].join("+");
            let spec = SPEC
                .replacen("angle = \"q\"", &format!("angle = \"{sum}\""), 1)
                .replacen("g = 9.81", &format!("g = \"{g}\""), 1);
            let model = mbs_spec::parse_str(&spec, "m.toml").unwrap();
            let code = mbs_codegen::generate(&model, "M").unwrap();
            assert!(code.source.contains("fn mass_matrix"));
        })
        .unwrap()
        .join()
        .unwrap();
}
