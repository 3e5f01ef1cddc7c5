//! Forward-mode tangents (`Arena::tangents`) against the sum of partial derivatives
//! (`Σ ∂e/∂s_i · v_i` with `Arena::diff`) and against central finite differences along the
//! direction, on expressions that use every node kind.

use mbs_codegen::symbolic::{Arena, ExprId, SymbolId};

struct Case {
    arena: Arena,
    x: [SymbolId; 3],
    v: [SymbolId; 3],
    outputs: Vec<ExprId>,
}

fn case() -> Case {
    let mut a = Arena::new();
    let x = [a.symbol("x0"), a.symbol("x1"), a.symbol("x2")];
    let v = [a.symbol("v0"), a.symbol("v1"), a.symbol("v2")];
    let [x0, x1, x2] = x.map(|s| a.var(s));
    let mut outputs = Vec::new();
    // x0 · sin(x1) · cos(x0 + x2) + x1² − 3 x2
    let s1 = a.sin(x1);
    let sum = a.add(x0, x2);
    let c = a.cos(sum);
    let p = a.product(&[x0, s1, c]);
    let sq = a.powi(x1, 2);
    let three = a.num(3.0);
    let t = a.mul(three, x2);
    let nt = a.neg(t);
    outputs.push(a.sum(&[p, sq, nt]));
    // sqrt(1 + x0²) / exp(x1) + ln(2 + x2²) · atan2(x1, x0)
    let one = a.one();
    let x0s = a.powi(x0, 2);
    let r = a.add(one, x0s);
    let root = a.sqrt(r);
    let e = a.exp(x1);
    let quotient = a.div(root, e);
    let two = a.num(2.0);
    let x2s = a.powi(x2, 2);
    let l_arg = a.add(two, x2s);
    let l = a.ln(l_arg);
    let angle = a.atan2(x1, x0);
    let prod = a.mul(l, angle);
    outputs.push(a.add(quotient, prod));
    // (1.5 + x0)^x1 · tan(x2) + |x0 − x1|; and an expression free of x.
    let c15 = a.num(1.5);
    let base = a.add(c15, x0);
    let pw = a.pow(base, x1);
    let tn = a.tan(x2);
    let m = a.mul(pw, tn);
    let diff = a.sub(x0, x1);
    let ab = a.abs(diff);
    outputs.push(a.add(m, ab));
    outputs.push(a.num(4.0));
    Case {
        arena: a,
        x,
        v,
        outputs,
    }
}

const POINTS: [[f64; 6]; 4] = [
    [0.3, -0.7, 1.1, 1.0, 0.0, 0.0],
    [1.2, 0.4, -0.5, 0.3, -2.0, 0.7],
    [-0.9, 1.3, 0.2, -1.1, 0.5, 0.25],
    [2.0, 0.1, 0.9, 0.0, 0.0, 1.0],
];

#[test]
fn tangents_equal_directional_sums_of_partials() {
    let mut c = case();
    let seeds: Vec<(SymbolId, ExprId)> = (0..3).map(|i| (c.x[i], c.arena.var(c.v[i]))).collect();
    let tangents = c.arena.tangents(&c.outputs, &seeds);
    let pairs: Vec<(SymbolId, SymbolId)> = (0..3).map(|i| (c.x[i], c.v[i])).collect();
    for (k, &e) in c.outputs.clone().iter().enumerate() {
        let reference = c.arena.time_derivative(e, &pairs);
        for point in POINTS {
            let value = |s: SymbolId| point[s.index()];
            let got = c.arena.eval(tangents[k], &value);
            let want = c.arena.eval(reference, &value);
            // Both are exact derivatives evaluated in f64, in different association orders:
            // they agree to rounding (a few ulps of the terms, which are O(1..10) here).
            assert!(
                (got - want).abs() <= 1e-13 * (1.0 + want.abs()),
                "output {k} at {point:?}: tangent {got} vs Σ∂·v {want}"
            );
        }
    }
    assert!(
        c.arena.is_zero(tangents[3]),
        "a constant has a zero tangent"
    );
}

#[test]
fn tangents_match_central_differences() {
    let mut c = case();
    let seeds: Vec<(SymbolId, ExprId)> = (0..3).map(|i| (c.x[i], c.arena.var(c.v[i]))).collect();
    let tangents = c.arena.tangents(&c.outputs, &seeds);
    for point in POINTS {
        for (k, &e) in c.outputs.iter().enumerate() {
            let at = |h: f64| {
                c.arena.eval(e, &|s: SymbolId| {
                    let i = s.index();
                    if i < 3 {
                        point[i] + h * point[i + 3]
                    } else {
                        point[i]
                    }
                })
            };
            // Fourth-order central difference, step 1e-3: truncation ~h⁴ f⁽⁵⁾ ≈ 1e-12,
            // rounding ~ε/h ≈ 1e-13 for values of order one.
            let h = 1e-3;
            let fd = (8.0 * (at(h) - at(-h)) - (at(2.0 * h) - at(-2.0 * h))) / (12.0 * h);
            let got = c.arena.eval(tangents[k], &|s: SymbolId| point[s.index()]);
            assert!(
                (got - fd).abs() <= 1e-8 * (1.0 + fd.abs()),
                "output {k} at {point:?}: tangent {got} vs FD {fd}"
            );
        }
    }
}

#[test]
fn tangents_are_linear_in_the_dag_size() {
    // A deep chain e_{k+1} = sin(e_k) · x1 + x0: the tangent adds a bounded number of nodes
    // per chain link, whatever the number of seeds.
    let mut a = Arena::new();
    let x: Vec<SymbolId> = (0..20).map(|i| a.symbol(&format!("x{i}"))).collect();
    let v: Vec<ExprId> = (0..20)
        .map(|i| {
            let s = a.symbol(&format!("v{i}"));
            a.var(s)
        })
        .collect();
    let vars: Vec<ExprId> = x.iter().map(|&s| a.var(s)).collect();
    let mut e = a.sum(&vars);
    for k in 0..500 {
        let s = a.sin(e);
        let m = a.mul(s, vars[k % 20]);
        e = a.add(m, vars[(k + 7) % 20]);
    }
    let before = a.len();
    let seeds: Vec<(SymbolId, ExprId)> = x.iter().copied().zip(v.iter().copied()).collect();
    let _ = a.tangents(&[e], &seeds);
    let added = a.len() - before;
    assert!(
        added <= 20 * before,
        "tangent added {added} nodes to a DAG of {before}"
    );
}
