//! The generator's tables are linear in the model for a diagonal one: `N` independent
//! one-DoF bodies (a mass on a vertical slider each, under gravity) derived and emitted for
//! `N` and `2N`, counting what the generator stores (expression nodes, Jacobian columns,
//! `M^b` sources, plan entries), not seconds. The dense `N × N` tables before (Jacobian
//! columns of every frame for every coordinate, a plan entry and a source list for every
//! zero of `M^b`, the derivation's `M^b` itself) quadruple when `N` doubles.

use mbs_codegen::eom::Equations;
use mbs_codegen::eom::kinematics::{Kinematics, VelocityForm};
use mbs_codegen::eom::symbols::Symbols;
use mbs_codegen::symbolic::Arena;
use mbs_spec::Model;

/// `n` independent bodies.
fn independent_bodies(n: usize) -> Model {
    let mut spec = format!(
        "[model]\nname = \"independent_{n}\"\ndimension = \"planar\"\ngravity = [0, \"-g\"]\n\n\
         [parameters]\ng = 9.81\nm = 2.0\n\n"
    );
    for i in 0..n {
        spec.push_str(&format!(
            "[[coordinates]]\nname = \"z{i}\"\nkind = \"translational\"\n\n"
        ));
    }
    for i in 0..n {
        spec.push_str(&format!(
            "[[frames]]\nname = \"f{i}\"\ntranslation = [{i}, \"z{i}\"]\n\n\
             [[bodies]]\nname = \"b{i}\"\nframe = \"f{i}\"\nmass = \"m\"\ninertia = 0\n\n"
        ));
    }
    mbs_spec::parse_str(&spec, "independent.toml").unwrap_or_else(|d| panic!("{}", d.one_line()))
}

/// What the generator stores for `n` bodies: expression nodes, stored Jacobian columns of
/// all frames, `M^b` entries with sources, entries of all plans, stored `M^b` entries.
fn stored(n: usize) -> [usize; 5] {
    let model = independent_bodies(n);
    let equations = Equations::derive(&model).unwrap_or_else(|e| panic!("{e}"));
    let mut arena = Arena::new();
    let symbols = Symbols::new(&mut arena, &model);
    let kinematics = Kinematics::derive(&mut arena, &symbols, &model, VelocityForm::Recursive);
    let columns = (kinematics.frames.iter())
        .map(|f| f.translational.stored() + f.rotational.stored())
        .sum();
    let code = mbs_codegen::generate(&model, "Independent").unwrap_or_else(|e| panic!("{e}"));
    let planned = code.functions.iter().map(|f| f.planned).sum();
    [
        equations.arena.len(),
        columns,
        equations.mass_matrix_sources.len(),
        planned,
        equations.mass_matrix.upper().count(),
    ]
}

#[test]
fn the_tables_of_independent_bodies_grow_linearly() {
    let n = 150;
    let small = stored(n);
    let large = stored(2 * n);
    for (what, (a, b)) in [
        "expression nodes",
        "Jacobian columns",
        "M sources",
        "plan entries",
        "M entries",
    ]
    .iter()
    .zip(small.iter().zip(&large))
    {
        // Exactly linear up to the model's fixed part (gravity, the constants): ×2 plus a
        // little; quadratic tables give ×4.
        let ratio = *b as f64 / *a as f64;
        assert!(
            ratio <= 2.1,
            "{what}: {a} for {n} bodies, {b} for {} (×{ratio:.2})",
            2 * n
        );
    }
    // One column per body (its slider), one source per diagonal entry, one stored entry of
    // M^b per body (the dense table before held n²).
    assert_eq!(small[1], n);
    assert_eq!(small[2], n);
    assert_eq!(small[4], n);
}

#[test]
fn a_diagonal_mass_matrix_writes_only_its_diagonal() {
    let code = mbs_codegen::generate(&independent_bodies(40), "Independent")
        .unwrap_or_else(|e| panic!("{e}"));
    let source = &code.source;
    assert!(source.contains("*m = [[0.0; 40]; 40];"), "no bulk zeroing");
    for i in 0..40 {
        assert!(
            source.contains(&format!("m[{i}][{i}] = p.m;")),
            "M[{i}][{i}] missing"
        );
    }
    // No off-diagonal entry of `m` is written: the bulk zeroing covers them.
    let written = source.matches("        m[").count();
    assert_eq!(written, 40, "{written} entries of m written");
}
