//! Property test: no input makes the reader or the validator panic, every diagnostic points
//! into the source, and every accepted model satisfies the invariants `Model` promises.

use proptest::prelude::*;

use mbs_spec::{Closure, Coupling, Diagnostics, Load, Model};

const PTS2D: &str = include_str!("../../pts-model/specs/pts2d.toml");

/// A small valid spec whose `mass` field receives generated expressions.
const TEMPLATE: &str = r#"[model]
name = "m"
dimension = "planar"
gravity = [0, -9.81]
[parameters]
k = 2.0
[[coordinates]]
name = "q"
kind = "rotational"
[[inputs]]
name = "F"
[[frames]]
name = "f"
rotations = [{ axis = "y", angle = "q" }]
[[bodies]]
name = "b"
frame = "f"
mass = "MASS"
inertia = 1
"#;

fn check(source: &str) {
    match mbs_spec::parse_str(source, "fuzz.toml") {
        Ok(model) => check_model(&model),
        Err(diagnostics) => check_diagnostics(source, &diagnostics),
    }
}

fn check_diagnostics(source: &str, diagnostics: &Diagnostics) {
    assert!(!diagnostics.is_empty());
    for d in diagnostics {
        assert!(d.line >= 1 && d.column >= 1, "{d:?}");
        assert!(
            d.span.start <= d.span.end && d.span.end <= source.len(),
            "{d:?}"
        );
        assert_eq!(&source[d.span.clone()], d.snippet);
        assert!(!d.message.is_empty());
    }
    // Rendering must not panic either.
    let _ = diagnostics.render(false);
    let _ = diagnostics.render(true);
}

fn check_model(model: &Model) {
    let frames = model.frames.len();
    assert_eq!(model.frames[0].parent, None);
    for (i, f) in model.frames.iter().enumerate().skip(1) {
        assert!(f.parent.is_some_and(|p| p.0 < i), "parents come first");
    }
    for b in &model.bodies {
        assert!(b.frame.0 < frames);
    }
    let points = model.points.len();
    for c in &model.couplings {
        match c {
            Coupling::PointToPoint { a, b, .. } => assert!(a.0 < points && b.0 < points),
            Coupling::Bushing { a, b, axes, .. } => {
                assert!(a.0 < frames && b.0 < frames && axes.0 < frames)
            }
            Coupling::OnCoordinate { coordinate, .. } => {
                assert!(coordinate.0 < model.coordinates.len())
            }
        }
    }
    for l in &model.loads {
        match l {
            Load::Force { point, axes, .. } => assert!(point.0 < points && axes.0 < frames),
            Load::Torque { frame, axes, .. } => assert!(frame.0 < frames && axes.0 < frames),
        }
    }
    for c in &model.closures {
        if let Closure::Point { a, b, .. } = c {
            assert!(a.0 < points && b.0 < points);
        }
    }
    assert_eq!(
        model.open_dofs() - model.constraint_count(),
        model.minimal_dofs()
    );
    for p in &model.parameters {
        assert!(p.value.is_finite());
    }
}

/// Fragments a TOML-ish document is assembled from.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("[model]".to_owned()),
        Just("[parameters]".to_owned()),
        Just("[[coordinates]]".to_owned()),
        Just("[[frames]]".to_owned()),
        Just("[[bodies]]".to_owned()),
        Just("[[points]]".to_owned()),
        Just("[[couplings]]".to_owned()),
        Just("[[loads]]".to_owned()),
        Just("[[closures]]".to_owned()),
        Just("[[outputs]]".to_owned()),
        Just("[[inputs]]".to_owned()),
        Just("[[joints]]".to_owned()),
        Just("type = \"revolute\"".to_owned()),
        Just("type = \"planar_free\"".to_owned()),
        Just("type = \"prismatic\"".to_owned()),
        Just("coordinate = \"q\"".to_owned()),
        Just("coordinates = [\"x1\", \"z1\", \"b1\"]".to_owned()),
        Just("dimension = \"planar\"".to_owned()),
        Just("dimension = \"spatial\"".to_owned()),
        Just("gravity = [0, -9.81]".to_owned()),
        Just("kind = \"rotational\"".to_owned()),
        Just("type = \"point\"".to_owned()),
        Just("type = \"bushing\"".to_owned()),
        Just("type = \"force\"".to_owned()),
        Just("rotations = [{ axis = \"y\", angle = \"q\" }]".to_owned()),
        Just("minimal = false".to_owned()),
        (
            prop::sample::select(vec![
                "name",
                "frame",
                "parent",
                "mass",
                "inertia",
                "cog",
                "a",
                "b",
                "at",
                "point",
                "stiffness",
                "components",
                "translation",
                "position",
                "quantity",
                "axes",
                "k",
                "q",
            ]),
            value()
        )
            .prop_map(|(k, v)| format!("{k} = {v}")),
    ]
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z_]{1,4}".prop_map(|s| format!("\"{s}\"")),
        expression().prop_map(|s| format!("{s:?}")),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i32>().prop_map(|v| v.to_string()),
        (expression(), expression()).prop_map(|(a, b)| format!("[{a:?}, {b:?}]")),
        (-5i32..5, -5i32..5, -5i32..5).prop_map(|(a, b, c)| format!("[{a}, {b}, {c}]")),
        Just("true".to_owned()),
        Just("[[1, 0, 0], [0, 1], 3]".to_owned()),
    ]
}

/// Expression-like strings: mostly tokens of the language, sometimes noise.
fn expression() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        Just("k"),
        Just("q"),
        Just("F"),
        Just("t"),
        Just("pi"),
        Just("x"),
        Just("1"),
        Just("2.5"),
        Just("1e-3"),
        Just(".5"),
        Just("1e"),
        Just("+"),
        Just("-"),
        Just("*"),
        Just("/"),
        Just("^"),
        Just("("),
        Just(")"),
        Just(","),
        Just(" "),
        Just("sqrt("),
        Just("atan2("),
        Just("sin"),
        Just("ln("),
        Just("abs("),
        Just("é"),
        Just("$"),
        Just("2x"),
    ];
    prop::collection::vec(token, 0..24).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(source in "\\PC{0,200}") {
        check(&source);
    }

    #[test]
    fn arbitrary_toml_documents_never_panic(lines in prop::collection::vec(fragment(), 0..30)) {
        check(&lines.join("\n"));
    }

    #[test]
    fn arbitrary_expressions_never_panic(expr in expression(), noise in "\\PC{0,12}") {
        check(&TEMPLATE.replace("MASS", &expr));
        check(&TEMPLATE.replace("\"MASS\"", &format!("{:?}", format!("{expr}{noise}"))));
    }

    #[test]
    fn damaged_pts2d_never_panics(cut in 0usize..PTS2D.len(), length in 0usize..200, insert in "\\PC{0,8}") {
        let mut text = PTS2D.as_bytes().to_vec();
        let end = (cut + length).min(text.len());
        text.splice(cut..end, insert.bytes());
        check(&String::from_utf8_lossy(&text));
    }
}

#[test]
fn deeply_nested_input_is_an_error_not_a_crash() {
    let deep_array = format!("x = {}{}", "[".repeat(5_000), "]".repeat(5_000));
    check(&deep_array);
    let deep_expr = TEMPLATE.replace("MASS", &"(".repeat(5_000));
    check(&deep_expr);
}
