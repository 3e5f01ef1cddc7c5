//! Accumulated sums (`ω_k = ω_{k−1} + θ̇_k` of a chain of revolute joints, a chain's subtree
//! forces) cost one addition per step after CSE, from the first step on: the simplifier
//! flattens small sums into their parent, and the program computes such a sum from the part it
//! flattened (`Arena::sum_part`) when that part is computed anyway.

use mbs_codegen::symbolic::{Arena, ExprId, Program, SymbolId};

/// `ω_k = ω_{k−1} + θ̇_k` for `k = 1…n`, each `ω_k` also used on its own (as `ω_k · l_k`),
/// as the angular velocities and the velocities of a planar chain use them. Returns the
/// outputs `ω_k · l_k` and the symbols.
fn chain(a: &mut Arena, n: usize) -> (Vec<ExprId>, Vec<SymbolId>) {
    let mut symbols = Vec::new();
    let mut outputs = Vec::new();
    let mut omega = a.zero();
    for k in 0..n {
        let rate = a.symbol(&format!("thetadot_{k}"));
        let length = a.symbol(&format!("l_{k}"));
        symbols.extend([rate, length]);
        let v = a.var(rate);
        omega = a.add(omega, v);
        let l = a.var(length);
        outputs.push(a.mul(omega, l));
    }
    (outputs, symbols)
}

#[test]
fn an_accumulated_sum_costs_one_addition_per_step() {
    for n in [2, 5, 10, 16, 17, 40] {
        let mut a = Arena::new();
        let (outputs, _) = chain(&mut a, n);
        let counts = Program::new(&a, &outputs).op_counts_after();
        // n − 1 additions (ω_1 is θ̇_1) and n multiplications. Without the parts, ω_k was
        // summed again term by term up to 16 terms: 1 + 2 + … + 15 = 120 additions by k = 16.
        assert_eq!(
            (counts.add, counts.mul),
            (n as u64 - 1, n as u64),
            "n = {n}"
        );
    }
}

#[test]
fn a_negated_accumulated_sum_keeps_its_parts() {
    // F_k = F_{k−1} − m_k g, each used as F_k · l_k: the products take the sign out of the
    // (negative) sums, so the program computes the negated sums −F_k, which must still be
    // built from each other.
    let n = 12;
    let mut a = Arena::new();
    let g = a.symbol("g");
    let vg = a.var(g);
    let mut force = a.zero();
    let mut outputs = Vec::new();
    for k in 0..n {
        let m = a.symbol(&format!("m_{k}"));
        let vm = a.var(m);
        let weight = a.mul(vm, vg);
        force = a.sub(force, weight);
        let l = a.symbol(&format!("l_{k}"));
        let vl = a.var(l);
        outputs.push(a.mul(force, vl));
    }
    let counts = Program::new(&a, &outputs).op_counts_after();
    // n weights m_k g, n − 1 additions, n products with l_k, and one more: F_0 = −m_0 g is
    // a product, so its output is the flat product m_0 g l_0 (two multiplications).
    assert_eq!((counts.add, counts.mul), (n as u64 - 1, 2 * n as u64 + 1));
}

#[test]
fn computing_a_sum_from_its_part_keeps_the_value_and_the_canonical_form() {
    let n = 24;
    let mut a = Arena::new();
    let (outputs, symbols) = chain(&mut a, n);
    // The canonical form does not change: ω_3 − θ̇_0 is still θ̇_1 + θ̇_2 (like terms met).
    let rate = |a: &mut Arena, k: usize| a.var(symbols[2 * k]);
    let mut omega_3 = a.zero();
    for k in 0..3 {
        let v = rate(&mut a, k);
        omega_3 = a.add(omega_3, v);
    }
    let r0 = rate(&mut a, 0);
    let rest = a.sub(omega_3, r0);
    let (r1, r2) = (rate(&mut a, 1), rate(&mut a, 2));
    assert_eq!(rest, a.add(r1, r2));
    // Values: the program (the emitted operation order) against the arena's own evaluation,
    // at values of mixed sign and magnitude. The two orders of summation differ by rounding
    // only: |error| ≤ (number of terms) · ε · Σ|terms| ≤ 24 · 2.2e-16 · (24 · 8 · 4) ≈ 4e-12.
    let value = |s: SymbolId| {
        let i = s.index() as f64;
        (1.0 + i * 0.37).sin() * 8.0
    };
    let mut out = vec![0.0; outputs.len()];
    Program::new(&a, &outputs).eval(&value, &mut out);
    for (k, (&o, got)) in outputs.iter().zip(&out).enumerate() {
        let expected = a.eval(o, &value);
        assert!(
            (got - expected).abs() <= 4e-12,
            "output {k}: {got} vs {expected}"
        );
    }
    // Not finite stays not finite: a sum with a pole keeps it when computed from its part.
    let y = a.symbol("y");
    let vy = a.var(y);
    let pole = a.powi(vy, -1);
    let with_pole = a.add(omega_3, pole);
    let x = a.symbol("x");
    let vx = a.var(x);
    let used = a.mul(omega_3, vx);
    let at_zero = |s: SymbolId| if s == y { 0.0 } else { 1.0 };
    let mut out = [0.0; 2];
    Program::new(&a, &[with_pole, used]).eval(&at_zero, &mut out);
    assert!(out[0].is_infinite() && out[1] == 3.0, "{out:?}");
}
