//! Seeded mutation fuzzing of the spec checker and the code generator.
//!
//! Every shipped spec is the seed corpus; each case applies one to three random mutations
//! (numbers replaced by edge values or by non-finite expressions, strings by other names or
//! expressions, lines deleted, duplicated or swapped, bytes inserted, the text truncated) and
//! runs the whole pipeline on a fresh thread with the default 2 MiB stack. Each case must:
//! - not panic, crash or overflow the stack (`mbs_spec::check_str`, derivation, emission,
//!   `GenericModel::new`), and finish within [`TIME_LIMIT`] (no hang);
//! - if `check` accepts the spec: emit (`mbs_codegen::generate`) and build the generic model
//!   (`mbs_runtime::GenericModel::new`) both succeed, the emitted source contains no
//!   non-finite constant (`NAN`, `INFINITY`), and the derived `M^b`, `k^b`, `q^b` at the
//!   reference configuration agree with the generic model's to 1e-8 relative to their scale,
//!   or both are non-finite (the same failure).
//!
//! CI runs [`DEFAULT_CASES`] cases (a few seconds). A longer run:
//! `MBS_FUZZ_CASES=100000 MBS_FUZZ_SEED=7 cargo test --release -p mbs-tests --test fuzz_specs`
//! (the seed picks another sequence; a failure prints the case number, the seed and the spec).

use std::sync::mpsc;
use std::time::Duration;

use mbs_codegen::eom::{Equations, State, parameter_values};
use mbs_runtime::{Evaluation, GenericModel, Multibody};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Cases per CI run.
const DEFAULT_CASES: u64 = 60;

/// A case that takes longer than this is a hang (the slowest accepted spec, PTS, takes about
/// half a second in a debug build).
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// The seed corpus: every spec in the repository but the spatial PTS (`pts3d.toml`, whose
/// derivation alone takes longer than a case may). Each feature of the format (force laws of
/// the state, named kinematic quantities, prescribed and driven coordinates, distance
/// closures, periodic rails, spatial joints) is in at least one of them, so the mutations
/// reach its checks.
const CORPUS: [&str; 19] = [
    include_str!("../../pts-model/specs/pts2d.toml"),
    include_str!("../specs/combined_features.toml"),
    include_str!("../specs/distance_pendulum.toml"),
    include_str!("../specs/double_pendulum.toml"),
    include_str!("../specs/driven_guides.toml"),
    include_str!("../specs/driven_slider_crank.toml"),
    include_str!("../specs/force_laws.toml"),
    include_str!("../specs/input_driven_slider_crank.toml"),
    include_str!("../specs/kinematic_force_laws.toml"),
    include_str!("../specs/kinematic_force_laws_by_hand.toml"),
    include_str!("../specs/periodic_rail.toml"),
    include_str!("../specs/prescribed_motion.toml"),
    include_str!("../specs/pts2d_frames.toml"),
    include_str!("../specs/rocker_four_bar.toml"),
    include_str!("../specs/slider_crank.toml"),
    include_str!("../specs/spatial_bushings.toml"),
    include_str!("../specs/spatial_double_pendulum.toml"),
    include_str!("../specs/spatial_joints.toml"),
    include_str!("../specs/spring_mass.toml"),
];

/// Replacements for a number.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1e999",
    "-1e999",
    "1e308",
    "1e-320",
    "-0.0",
    "nan",
    "inf",
    "\"0/0\"",
    "\"1/0\"",
    "\"0*(1/0)\"",
    "\"1/0 - 1/0\"",
    "\"sqrt(-1)\"",
    "\"ln(0)\"",
    "2",
    "1e6",
    "\"exp(800)\"",
];

/// Replacements for a string's content.
const STRINGS: &[&str] = &[
    "",
    "0/0",
    "1/0",
    "x",
    "self_",
    "_2d",
    "result",
    "world",
    "q - q",
    "0*(1/0)",
    "-9.81 + 0/0",
    "sqrt(-1)",
    "1+",
    "((1)",
    "t",
    "pi",
];

/// Byte offsets of every number literal (digits not inside a name).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if starts {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || b".eE".contains(&bytes[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of the contents of every `"…"` string on one line.
fn strings(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut open = None;
    for (i, c) in text.char_indices() {
        match (c, open) {
            ('"', None) => open = Some(i + 1),
            ('"', Some(start)) => {
                out.push((start, i));
                open = None;
            }
            ('\n', Some(_)) => open = None,
            _ => {}
        }
    }
    out
}

fn pick<'a>(rng: &mut ChaCha8Rng, items: &[&'a str]) -> &'a str {
    items[rng.random_range(0..items.len())]
}

/// One random mutation.
fn mutate(rng: &mut ChaCha8Rng, text: &mut String) {
    match rng.random_range(0..8) {
        0 | 1 => {
            let spots = numbers(text);
            if !spots.is_empty() {
                let (a, b) = spots[rng.random_range(0..spots.len())];
                text.replace_range(a..b, pick(rng, NUMBERS));
            }
        }
        2 | 3 => {
            let spots = strings(text);
            if !spots.is_empty() {
                let (a, b) = spots[rng.random_range(0..spots.len())];
                // Half the time another string of the same spec (a name confusion).
                let replacement = if rng.random_bool(0.5) {
                    let (c, d) = spots[rng.random_range(0..spots.len())];
                    text[c..d].to_owned()
                } else {
                    pick(rng, STRINGS).to_owned()
                };
                text.replace_range(a..b, &replacement);
            }
        }
        4 | 5 => {
            let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
            if lines.len() > 2 {
                let i = rng.random_range(0..lines.len());
                match rng.random_range(0..3) {
                    0 => {
                        lines.remove(i);
                    }
                    1 => {
                        let line = lines[i].clone();
                        lines.insert(rng.random_range(0..lines.len()), line);
                    }
                    _ => {
                        let j = rng.random_range(0..lines.len());
                        lines.swap(i, j);
                    }
                }
                *text = lines.join("\n");
                text.push('\n');
            }
        }
        6 => {
            let mut at = rng.random_range(0..=text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let inserted = pick(
                rng,
                &["[", "]", "\"", "=", "\n[[bodies]]\n", "{", "#", "\u{0}"],
            );
            text.insert_str(at, inserted);
        }
        _ => {
            let mut at = rng.random_range(0..=text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text.truncate(at);
        }
    }
}

/// The largest absolute difference and the scale of two vectors.
fn difference(a: &[f64], b: &[f64]) -> (f64, f64) {
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    let error = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    (error, scale)
}

/// Runs one spec through the pipeline; `Err` describes a property violation.
fn run(text: &str) -> Result<&'static str, String> {
    let checked = mbs_spec::check_str(text, "fuzz.toml");
    let Ok(model) = checked.model else {
        return Ok("rejected by check");
    };
    // `generate` is `Equations::derive` + `generate_from`; deriving once and emitting from it
    // is the same pipeline at half the cost (the derivation dominates a case).
    let equations = Equations::derive(&model)
        .map_err(|e| format!("check accepted the spec, the derivation failed: {e}"))?;
    let generated = mbs_codegen::generate::generate_from(&model, &equations, "Fuzz")
        .map_err(|e| format!("check accepted the spec, emit failed: {e}"))?;
    for word in ["NAN", "INFINITY", "NEG_INFINITY"] {
        if generated.source.contains(word) {
            return Err(format!("the emitted source contains `{word}`"));
        }
    }
    let generic = GenericModel::new(&model)
        .map_err(|e| format!("check accepted the spec, the generic model failed: {e}"))?;
    // M^b, k^b, q^b at the reference configuration, at rest, inputs zero, t = 0: derived
    // (the emitted expressions, evaluated) against the generic solver.
    let dims = generic.dimensions();
    let n = dims.open_coordinates;
    let mut y = vec![0.0; n];
    generic
        .reference_coordinates(&mut y)
        .map_err(|e| format!("reference coordinates: {e}"))?;
    let state = State {
        parameters: parameter_values(&model, &|i| model.parameters[i].value),
        y: y.clone(),
        yd: vec![0.0; n],
        ydd: vec![0.0; n],
        u: vec![0.0; dims.inputs],
        t: 0.0,
    };
    let mass: Vec<f64> = equations
        .evaluate_matrix(&equations.mass_matrix.to_rows(), &state)
        .into_iter()
        .flatten()
        .collect();
    let mut derived = mass;
    derived.extend(equations.evaluate(&equations.k, &state));
    derived.extend(equations.evaluate(&equations.q, &state));
    let mut evaluation = Evaluation::new(dims);
    let generic_result = generic.evaluate(
        &y,
        &vec![0.0; n],
        &vec![0.0; dims.inputs],
        0.0,
        &mut evaluation,
    );
    let derived_finite = derived.iter().all(|v| v.is_finite());
    match generic_result {
        Err(_) if !derived_finite => Ok("both non-finite at the reference"),
        Err(e) => Err(format!(
            "the generic model fails at the reference ({e}), the derived equations are finite"
        )),
        Ok(()) => {
            // Row-major M^b as `evaluate_matrix` gives it.
            let mut reference: Vec<f64> = (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| evaluation.mass_matrix[(i, j)])
                .collect();
            reference.extend(evaluation.k.iter());
            reference.extend(evaluation.q.iter());
            let generic_finite = reference.iter().all(|v| v.is_finite());
            if !derived_finite || !generic_finite {
                return if derived_finite == generic_finite {
                    Ok("both non-finite at the reference")
                } else {
                    Err(format!(
                        "finite on one side only: derived {derived:?}, generic {reference:?}"
                    ))
                };
            }
            let (error, scale) = difference(&derived, &reference);
            // Two evaluation orders of the same expressions: rounding of a few ulps per
            // operation, far below 1e-8 of the scale for these small models.
            if error > 1e-8 * scale.max(1e-300) {
                return Err(format!(
                    "derived and generic differ by {error:e} (scale {scale:e}):\n derived {derived:?}\n generic {reference:?}"
                ));
            }
            Ok("accepted, derived and generic agree")
        }
    }
}

#[test]
fn mutated_specs_never_panic_and_check_agrees_with_emit_and_the_generic_model() {
    let cases = std::env::var("MBS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    let seed = std::env::var("MBS_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(13);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut outcomes: std::collections::BTreeMap<&'static str, u64> = Default::default();
    for case in 0..cases {
        let mut text = CORPUS[rng.random_range(0..CORPUS.len())].to_owned();
        for _ in 0..rng.random_range(1..=3) {
            mutate(&mut rng, &mut text);
        }
        let (sender, receiver) = mpsc::channel();
        let spec = text.clone();
        let worker = std::thread::Builder::new()
            .name(format!("fuzz case {case}"))
            .spawn(move || {
                let _ = sender.send(run(&spec));
            })
            .unwrap();
        let outcome = match receiver.recv_timeout(TIME_LIMIT) {
            Ok(outcome) => outcome,
            Err(mpsc::RecvTimeoutError::Timeout) => Err(format!("no result within {TIME_LIMIT:?}")),
            // The worker dropped the sender without sending: it panicked.
            Err(mpsc::RecvTimeoutError::Disconnected) => Err("panicked".to_owned()),
        };
        if outcome.is_ok() {
            let _ = worker.join();
        }
        match outcome {
            Ok(kind) => *outcomes.entry(kind).or_default() += 1,
            Err(problem) => panic!("case {case} (seed {seed}): {problem}\n--- spec ---\n{text}"),
        }
    }
    // The corpus and mutations reach both sides: some specs are accepted and compared.
    println!("{cases} cases: {outcomes:?}");
    if cases >= DEFAULT_CASES {
        assert!(
            outcomes
                .get("accepted, derived and generic agree")
                .copied()
                .unwrap_or(0)
                > 0
        );
        assert!(outcomes.get("rejected by check").copied().unwrap_or(0) > 0);
    }
}

/// The seed corpus itself passes every property (all accepted, all agreeing).
#[test]
fn the_corpus_is_accepted_and_agrees() {
    for (i, spec) in CORPUS.iter().enumerate() {
        assert_eq!(
            run(spec),
            Ok("accepted, derived and generic agree"),
            "corpus spec {i}"
        );
    }
}

/// Found by the 10⁵-case run (seed 7, case 629): the tyre of `prescribed_motion.toml` with its
/// two end points at one place (the wheel's reference `1e-320` m, whose square underflows to
/// 0). Its direction is undefined there, and both models must say so with a non-finite force
/// (SPEC.md: "undefined (NaN) whenever its points meet"); the generic solver used to take the
/// direction as zero and return a finite, silently wrong force. And (seed 11) a spring whose
/// ends meet where no free coordinate moves them has a zero generalized force in both.
#[test]
fn a_spring_whose_ends_meet_is_non_finite_in_both_models() {
    let spec = include_str!("../specs/prescribed_motion.toml");
    let wheel = "name = \"z5\"\nkind = \"translational\"\nreference = 0.3";
    assert!(spec.contains(wheel));
    for reference in ["0", "1e-320"] {
        let met = spec.replace(wheel, &wheel.replace("0.3", reference));
        assert_eq!(
            run(&met),
            Ok("both non-finite at the reference"),
            "reference {reference}"
        );
    }
    // Seed 11, case 31618: the same spec with spring 1's lower end moved to the world origin,
    // where the base's anchor is at t = 0. Its ends meet, but no free coordinate moves
    // either of them, so its generalized force is zero whatever its direction (the
    // generated code's structural zeros); the generic solver must not make it NaN.
    let bob = "name = \"bob1_top\"\nframe = \"bob1\"";
    assert!(spec.contains(bob));
    let on_world = spec.replace(bob, "name = \"bob1_top\"\nframe = \"world\"");
    assert_eq!(run(&on_world), Ok("accepted, derived and generic agree"));
}
