//! The emitted source splits into a core part that a `#![no_std]` crate without `alloc` can
//! compile and one `::mbs_runtime::std_only! { … }` block at the end with the items that need
//! `std`. Checked on the text of every shipped spec (the compile-level proof is
//! `cargo build -p mbs-nostd-check`; this catches a new `std` use in any spec's emission,
//! including functions pts2d does not exercise, such as `tan`, `exp` or `atan2` in derived
//! parameters).

mod common;

use mbs_codegen::generate::generate;

/// The shipped specs (pts2d and the textbook ones).
const SPECS: [&str; 7] = [
    "pts-model/specs/pts2d.toml",
    "tests/specs/double_pendulum.toml",
    "tests/specs/pts2d_frames.toml",
    "tests/specs/slider_crank.toml",
    "tests/specs/spatial_bushings.toml",
    "tests/specs/spatial_double_pendulum.toml",
    "tests/specs/spring_mass.toml",
];

/// What only `std` (or `alloc`) has, written as the generated code would name it.
const STD_ONLY: [&str; 16] = [
    "std::",
    "String",
    "format!",
    "Vec",
    "Box",
    "DMatrix",
    "DVector",
    "ModelError",
    ".sin(",
    ".cos(",
    ".tan(",
    ".sqrt(",
    ".exp(",
    ".ln(",
    ".powi(",
    ".powf(",
];

#[test]
fn the_core_part_names_nothing_of_std_and_the_std_part_is_one_trailing_block() {
    for spec in SPECS {
        let model = common::load(spec);
        let source = generate(&model, "Model").unwrap().source;
        let marker = "\n::mbs_runtime::std_only! {\n";
        assert_eq!(
            source.matches(marker).count(),
            1,
            "{spec}: one std_only block"
        );
        let (core, std_part) = source.split_once(marker).unwrap();
        for line in core.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for word in STD_ONLY {
                assert!(
                    !line.contains(word),
                    "{spec}: `{word}` in the core part: {line}"
                );
            }
        }
        // The block closes at the very end, and holds the run-time model and `set`.
        assert!(
            std_part.ends_with("\n}\n"),
            "{spec}: the block ends the file"
        );
        assert!(std_part.contains("impl ::mbs_runtime::Multibody for ModelModel"));
        assert!(std_part.contains("pub fn set("));
        // The core part has the core trait and the allocation-free parameter setter.
        assert!(
            core.contains("impl ::mbs_runtime::FixedDynamics<"),
            "{spec}"
        );
        assert!(core.contains("pub fn try_set<'a>("), "{spec}");
        assert!(
            core.contains("::mbs_runtime::math::"),
            "{spec}: math through the runtime"
        );
    }
}

/// Every elementary function a derived parameter may use is emitted as a call of
/// `mbs_runtime::math` (the same functions in a std and a no_std build).
#[test]
fn derived_parameters_call_the_runtime_math() {
    // spring_mass with one derived parameter using every function (unused elsewhere: the
    // parameter struct emits it all the same).
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/specs/spring_mass.toml"),
    )
    .unwrap();
    let every = "a = \"sqrt(m) + sin(m) + cos(m) + tan(m) + exp(m) + ln(m) + abs(m) \
                 + atan2(m, 1.0) + m^2 + m^0.5\"\n";
    let text = text.replacen("[parameters]\n", &format!("[parameters]\n{every}"), 1);
    let model = mbs_spec::parse_str(&text, "functions.toml").unwrap_or_else(|d| {
        let messages: Vec<String> = d.iter().map(|d| d.message.clone()).collect();
        panic!("{}", messages.join("; "))
    });
    let source = generate(&model, "Functions").unwrap().source;
    for f in [
        "sqrt", "sin", "cos", "tan", "exp", "ln", "abs", "atan2", "powi", "powf",
    ] {
        assert!(
            source.contains(&format!("::mbs_runtime::math::{f}(")),
            "`{f}` not called through mbs_runtime::math"
        );
    }
}
