//! Guards against exponential (or quadratic) blow-up: derivatives of deep product and
//! composition chains stay within a constant factor of the input DAG size, and deep DAGs are
//! processed without recursion (no stack overflow).

use mbs_codegen::symbolic::{Arena, ExprId, Program, SymbolId};

/// Nodes added to the arena by `f`.
fn added(a: &mut Arena, f: impl FnOnce(&mut Arena) -> ExprId) -> (ExprId, usize) {
    let before = a.len();
    let e = f(a);
    (e, a.len() - before)
}

/// e₀ = x, e_{k+1} = e_k · cos(e_k + y): each level uses the previous one twice, so the
/// expression *tree* has 2^depth leaves while the DAG is linear.
fn product_chain(a: &mut Arena, x: SymbolId, y: SymbolId, depth: usize) -> ExprId {
    let (vx, vy) = (a.var(x), a.var(y));
    let mut e = vx;
    for _ in 0..depth {
        let s = a.add(e, vy);
        let c = a.cos(s);
        e = a.mul(e, c);
    }
    e
}

/// e₀ = x, e_{k+1} = sin(x · e_k) + e_k².
fn composition_chain(a: &mut Arena, x: SymbolId, depth: usize) -> ExprId {
    let vx = a.var(x);
    let mut e = vx;
    for _ in 0..depth {
        let p = a.mul(vx, e);
        let s = a.sin(p);
        let sq = a.powi(e, 2);
        e = a.add(s, sq);
    }
    e
}

#[test]
fn derivative_of_deep_product_chain_is_linear() {
    let mut a = Arena::new();
    let (x, y) = (a.symbol("x"), a.symbol("y"));
    let e = product_chain(&mut a, x, y, 1000);
    let input = a.dag_size(&[e]);
    let (d, grown) = added(&mut a, |a| a.diff(e, x));
    let dag = a.dag_size(&[d]);
    // Each level adds a bounded number of derivative nodes (product rule over at most
    // FLATTEN_LIMIT + 1 factors); 40 is generous and still far from quadratic (≈ 1000×).
    assert!(
        grown <= 40 * input,
        "diff added {grown} nodes for an input of {input}"
    );
    assert!(dag <= 40 * input, "derivative DAG {dag} vs input {input}");
    // And the tree operation count saturates instead of overflowing or taking forever.
    let p = Program::new(&a, &[e, d]);
    assert_eq!(p.op_counts_before().total(), u64::MAX);
    assert!(p.op_counts_after().total() < 100 * input as u64);
}

#[test]
fn derivative_of_deep_composition_chain_is_linear() {
    let mut a = Arena::new();
    let x = a.symbol("x");
    let e = composition_chain(&mut a, x, 1000);
    let input = a.dag_size(&[e]);
    let (d, grown) = added(&mut a, |a| a.diff(e, x));
    assert!(
        grown <= 20 * input,
        "diff added {grown} nodes for an input of {input}"
    );
    let (dd, grown2) = added(&mut a, |a| a.diff(d, x));
    let both = a.dag_size(&[d]);
    assert!(grown2 <= 20 * both, "second diff added {grown2} for {both}");
    assert!(!a.is_zero(dd));
}

#[test]
fn repeated_diff_is_memoised() {
    let mut a = Arena::new();
    let (x, y) = (a.symbol("x"), a.symbol("y"));
    let e = product_chain(&mut a, x, y, 200);
    let d = a.diff(e, x);
    let (d2, grown) = added(&mut a, |a| a.diff(e, x));
    assert_eq!((d, grown), (d2, 0));
}

#[test]
fn time_derivative_of_chain_is_linear() {
    let mut a = Arena::new();
    let syms: Vec<(SymbolId, SymbolId)> = (0..50)
        .map(|i| (a.symbol(&format!("q{i}")), a.symbol(&format!("qd{i}"))))
        .collect();
    // A planar 50-link chain tip position: Σ_i cos(q_0 + … + q_i).
    let mut angle = a.zero();
    let mut terms = Vec::new();
    for &(q, _) in &syms {
        let vq = a.var(q);
        angle = a.add(angle, vq);
        terms.push(a.cos(angle));
    }
    let tip = a.sum(&terms);
    let input = a.dag_size(&[tip]);
    let (_, grown) = added(&mut a, |a| a.time_derivative(tip, &syms));
    // Each of the 50 partial derivatives is a sum of up to 50 sines: O(n²) terms is the true
    // size here, but the sines are shared, so nodes grow ~ n² / 2 sums and no more.
    assert!(grown <= 4 * 50 * 50 + 10 * input, "{grown}");
}

#[test]
fn very_deep_dag_needs_no_recursion() {
    // 50 000 nested operations: recursion over this would overflow a 2 MiB test thread.
    let mut a = Arena::new();
    let x = a.symbol("x");
    let vx = a.var(x);
    let mut e = vx;
    for k in 0..50_000 {
        e = if k % 2 == 0 { a.sin(e) } else { a.add(e, vx) };
    }
    let d = a.diff(e, x);
    let v = a.eval(d, &|_| 0.1);
    assert!(v.is_finite());
    let mut out = [0.0; 2];
    let p = Program::new(&a, &[e, d]);
    p.eval(&|_| 0.1, &mut out);
    assert_eq!(out[0], a.eval(e, &|_| 0.1));
    let tokens = p
        .to_tokens(
            &a,
            &|_| quote::quote!(x),
            &|i, t| quote::quote!(out[#i] = #t;),
        )
        .unwrap();
    assert!(!tokens.is_empty());
}

/// Regression: a random DAG (operands drawn from the 500 latest nodes, as in the benchmark)
/// once sent the sign normalisation of `cos` into an endless loop on a sum whose negation
/// re-sorted its opaque terms.
#[test]
fn random_dag_construction_terminates() {
    let mut a = Arena::new();
    let syms: Vec<SymbolId> = (0..20).map(|i| a.symbol(&format!("q{i}"))).collect();
    let mut pool: Vec<ExprId> = syms.iter().map(|s| a.var(*s)).collect();
    let mut state: u64 = 0x5eed;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize
    };
    for _ in 0..8000 {
        let w = pool.len().min(500);
        let p = pool[pool.len() - 1 - next() % w];
        let q = pool[pool.len() - 1 - next() % w];
        let e = match next() % 10 {
            0..=2 => a.add(p, q),
            3 => a.sub(p, q),
            4..=6 => a.mul(p, q),
            7 => a.sin(p),
            8 => a.cos(p),
            _ => {
                let c = a.num((next() % 7) as f64 + 0.5);
                a.mul(c, p)
            }
        };
        pool.push(e);
    }
    let last = *pool.last().unwrap();
    let before = a.len();
    let d = a.diff(last, syms[0]);
    assert!(a.len() - before <= 20 * a.dag_size(&[last]));
    assert!(a.depends_on(last, syms[0]) && !a.is_zero(d));
}

/// The free symbols of every node are exactly those reachable from it: checked by a walk
/// down the DAG (independent of the interning's set merging) on sums of many operands with
/// overlapping, nested, repeated and disjoint symbol sets, the cases
/// [`Arena`]'s many-operand merge takes different paths for.
#[test]
fn free_symbols_of_long_sums_are_the_symbols_reachable_from_them() {
    fn reachable_symbols(a: &Arena, e: ExprId) -> Vec<SymbolId> {
        let mut found: Vec<SymbolId> = a
            .reachable(&[e])
            .into_iter()
            .filter_map(|n| a.as_symbol(n))
            .collect();
        found.sort_unstable();
        found.dedup();
        found
    }
    let mut a = Arena::new();
    let symbols: Vec<SymbolId> = (0..40).map(|k| a.symbol(&format!("s{k}"))).collect();
    let vars: Vec<ExprId> = symbols.iter().map(|&s| a.var(s)).collect();
    // Partial products: term k depends on s_0 … s_k (nested sets, as along a chain).
    let mut nested = Vec::new();
    let mut product = a.one();
    for &v in &vars {
        let c = a.cos(v);
        product = a.mul(product, c);
        nested.push(product);
    }
    // Terms on strided, overlapping subsets; one repeated many times; a constant.
    let strided: Vec<ExprId> = (0..30)
        .map(|k| {
            let x = vars[k % 40];
            let y = vars[(7 * k + 3) % 40];
            let p = a.mul(x, y);
            a.sin(p)
        })
        .collect();
    let repeated: Vec<ExprId> = (0..12).map(|k: i32| a.powi(vars[5], k % 3 + 2)).collect();
    let constant = a.num(2.5);
    let cases: Vec<Vec<ExprId>> = vec![
        nested.clone(),
        nested.iter().rev().copied().collect(),
        strided.clone(),
        repeated.clone(),
        [&nested[..3], &strided[..], &[constant]].concat(),
        [&repeated[..], &vars[30..]].concat(),
        vec![constant; 10],
    ];
    for terms in &cases {
        let s = a.sum(terms);
        let expected = reachable_symbols(&a, s);
        assert_eq!(a.free_symbols(s), expected.as_slice());
        // The same terms in a product (another many-operand node).
        let p = a.product(terms);
        let expected = reachable_symbols(&a, p);
        assert_eq!(a.free_symbols(p), expected.as_slice());
    }
}
