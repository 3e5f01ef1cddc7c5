//! Force laws of the state in the spec: load components may read coordinates and their
//! velocities `der(q)` and call `sign`, `min`, `max`, `smoothstep`; every other field still
//! may not, and misuse is a located error.

use mbs_spec::{Expr, Function, Load, Symbol};

fn spec(load: &str) -> String {
    format!(
        r#"[model]
name = "m"
dimension = "planar"
gravity = [0, -9.81]
[parameters]
k = 10.0
[[coordinates]]
name = "q"
kind = "translational"
[[frames]]
name = "f"
translation = [0, "q"]
[[bodies]]
name = "b"
frame = "f"
mass = 1
inertia = 0
[[points]]
name = "c"
frame = "f"
[[loads]]
type = "force"
name = "law"
at = "c"
components = [0, "{load}"]
"#
    )
}

fn errors(source: &str) -> Vec<String> {
    match mbs_spec::parse_str(source, "m.toml") {
        Ok(_) => Vec::new(),
        Err(d) => d.one_line().lines().map(str::to_owned).collect(),
    }
}

#[test]
fn loads_read_coordinates_and_velocities() {
    let model = mbs_spec::parse_str(&spec("-k * max(0, q) - sign(der(q))"), "m.toml").unwrap();
    let Load::Force { components, .. } = &model.loads[0] else {
        panic!("a force")
    };
    let mut symbols = Vec::new();
    components[2].for_each_symbol(&mut |s| symbols.push(s));
    assert!(symbols.contains(&Symbol::Coordinate(mbs_spec::CoordinateId(0))));
    assert!(symbols.contains(&Symbol::Velocity(mbs_spec::CoordinateId(0))));
    // −k·max(0, q) − sign(q̇) at q = 0.2, q̇ = −3, k = 10: −2 + 1 = −1.
    let v = components[2].eval(&|s| match s {
        Symbol::Parameter(_) => 10.0,
        Symbol::Coordinate(_) => 0.2,
        Symbol::Velocity(_) => -3.0,
        _ => f64::NAN,
    });
    assert_eq!(v, -1.0);
}

#[test]
fn piecewise_functions_evaluate_as_documented() {
    let call = |f: Function, args: &[f64]| {
        Expr::Call(f, args.iter().map(|&a| Expr::Number(a)).collect()).eval(&|_| f64::NAN)
    };
    assert_eq!(call(Function::Min, &[2.0, -1.0]), -1.0);
    assert_eq!(call(Function::Max, &[2.0, -1.0]), 2.0);
    assert_eq!(call(Function::Sign, &[0.0]), 0.0);
    assert_eq!(call(Function::Sign, &[-0.1]), -1.0);
    // s = 0.25: s²(3 − 2s) = 5/32.
    assert_eq!(call(Function::SmoothStep, &[1.0, 0.0, 4.0]), 5.0 / 32.0);
    assert!(call(Function::Max, &[f64::NAN, 1.0]).is_nan());
}

#[test]
fn misuse_is_a_located_error() {
    let cases: &[(&str, &str)] = &[
        ("der(k)", "`der(k)`: `k` is not a coordinate"),
        ("der(qq)", "`der(qq)`: `qq` is not a coordinate"),
        (
            "der(q, q)",
            "`der` takes one argument, the name of a coordinate",
        ),
        (
            "der(2 * q)",
            "`der` takes one argument, the name of a coordinate",
        ),
        ("max(q)", "`max` takes 2 arguments, found 1"),
        (
            "smoothstep(q, 0)",
            "`smoothstep` takes 3 arguments, found 2",
        ),
        ("maxi(q, 1)", "unknown function `maxi`"),
    ];
    for (law, message) in cases {
        let errors = errors(&spec(law));
        assert_eq!(errors.len(), 1, "{law}: {errors:?}");
        assert!(
            errors[0].starts_with("m.toml:25:") && errors[0].contains(message),
            "{law}: {errors:?}"
        );
    }
    // A velocity or a coordinate in a field that may only use parameters.
    let source = spec("0").replace("mass = 1", "mass = \"1 + der(q)\"");
    let found = errors(&source);
    assert!(
        found.len() == 1
            && found[0]
                .contains("`der(...)` is a velocity, but `mass` may only depend on parameters"),
        "{found:?}"
    );
    // A velocity in a frame placement (kinematics may use coordinates, not velocities).
    let source = spec("0").replace(
        "translation = [0, \"q\"]",
        "translation = [0, \"q + der(q)\"]",
    );
    let found = errors(&source);
    assert!(
        found.len() == 1 && found[0].contains("`der(...)` is a velocity"),
        "{found:?}"
    );
    // `der` is reserved: no parameter may be called so.
    let source = spec("0").replace("k = 10.0", "k = 10.0\nder = 1.0");
    assert!(errors_contain(&source, "`der` is reserved"));
}

fn errors_contain(source: &str, text: &str) -> bool {
    errors(source).iter().any(|e| e.contains(text))
}

/// `smoothstep(x, x0, x1)` with parameter edges `x0 ≥ x1` is a check error at the call (it
/// would divide by zero, NaN, or step backwards at run time), not a run-time surprise.
#[test]
fn smoothstep_with_edges_out_of_order_is_located() {
    let spec = |edges: &str| {
        format!(
            "[model]\nname = \"m\"\ndimension = \"planar\"\ngravity = [0, -9.81]\n\
             [parameters]\nv_s = 0.1\n\
             [[coordinates]]\nname = \"x\"\nkind = \"translational\"\n\
             [[frames]]\nname = \"f\"\ntranslation = [\"x\", 0]\n\
             [[bodies]]\nname = \"b\"\nframe = \"f\"\nmass = 1\ninertia = 0\n\
             [[points]]\nname = \"c\"\nframe = \"f\"\n\
             [[loads]]\ntype = \"force\"\nname = \"friction\"\nat = \"c\"\n\
             components = [\"-2 * smoothstep(der(x), {edges})\", 0]\n"
        )
    };
    assert!(mbs_spec::parse_str(&spec("-v_s, v_s"), "m.toml").is_ok());
    for (edges, x0, x1) in [("v_s, -v_s", "0.1", "-0.1"), ("v_s, v_s", "0.1", "0.1")] {
        let errors = mbs_spec::parse_str(&spec(edges), "m.toml")
            .unwrap_err()
            .one_line();
        let expected = format!(
            "m.toml:25:21: error: `smoothstep` needs x0 < x1, but at the parameters' values \
             x0 = {x0} and x1 = {x1}"
        );
        assert_eq!(errors, expected, "edges {edges}");
    }
}

/// `mod(x, p)` with a period of parameters only that is not positive is a check error at the
/// call (NaN for p = 0, a fold into `[p, 0]` for p < 0), with the period's value; a period
/// that depends on the state is left to the formula.
#[test]
fn mod_with_a_period_that_is_not_positive_is_located() {
    let spec = |law: &str| {
        format!(
            "[model]\nname = \"m\"\ndimension = \"planar\"\ngravity = [0, -9.81]\n\
             [parameters]\nL = 5.0\nzero = 0.0\n\
             [[coordinates]]\nname = \"x\"\nkind = \"translational\"\n\
             [[frames]]\nname = \"f\"\ntranslation = [\"x\", 0]\n\
             [[bodies]]\nname = \"b\"\nframe = \"f\"\nmass = 1\ninertia = 0\n\
             [[points]]\nname = \"c\"\nframe = \"f\"\n\
             [[loads]]\ntype = \"force\"\nname = \"joint\"\nat = \"c\"\n\
             components = [\"{law}\", 0]\n"
        )
    };
    for law in [
        "mod(x, L)",
        "floor(x / L)",
        "mod(x, 1 + x^2)",
        "-mod(x, L) * floor(L)",
    ] {
        assert!(mbs_spec::parse_str(&spec(law), "m.toml").is_ok(), "{law}");
    }
    for (law, period) in [
        ("mod(x, -L)", "-5"),
        ("mod(x, zero)", "0"),
        ("mod(x, L - L)", "0"),
    ] {
        let errors = mbs_spec::parse_str(&spec(law), "m.toml")
            .unwrap_err()
            .one_line();
        let expected = format!(
            "m.toml:26:16: error: `mod(x, p)` needs a positive period p, but at the \
             parameters' values p = {period}"
        );
        assert!(errors.starts_with(&expected), "{law}: {errors}");
    }
    // Wrong arity is the usual located error.
    let errors = mbs_spec::parse_str(&spec("mod(x)"), "m.toml")
        .unwrap_err()
        .one_line();
    assert!(
        errors.contains("`mod` takes 2 arguments, found 1"),
        "{errors}"
    );
}

/// `floor` and `mod` evaluate as their hand values through the spec's own evaluation.
#[test]
fn floor_and_mod_evaluate_to_hand_values() {
    let call = |f: Function, args: &[f64]| {
        Expr::Call(f, args.iter().map(|&v| Expr::Number(v)).collect()).eval(&|_| f64::NAN)
    };
    assert_eq!(call(Function::Floor, &[-0.5]), -1.0);
    assert_eq!(call(Function::Floor, &[4.999]), 4.0);
    // 12.5 = 2·5 + 2.5, −0.5 = −1·5 + 4.5.
    assert_eq!(call(Function::Mod, &[12.5, 5.0]), 2.5);
    assert_eq!(call(Function::Mod, &[-0.5, 5.0]), 4.5);
    assert!(call(Function::Mod, &[1.0, 0.0]).is_nan());
    assert_eq!(Function::from_name("mod"), Some(Function::Mod));
    assert_eq!((Function::Mod.arity(), Function::Floor.arity()), (2, 1));
}
