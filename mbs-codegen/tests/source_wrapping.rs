//! The text emitter's line wrapping: long statements are wrapped before binary operators so
//! that no line exceeds `LINE_WIDTH` (when operators allow it), continuation lines start with
//! the operator and are indented deeper than the statement, and wrapping only replaces single
//! spaces by line breaks plus indentation (the same statements wrapped at other places, from
//! another indentation, join back to the same text). That the wrapped code computes what the
//! program computes is checked end to end by the generated models of `mbs-tests`, whose long
//! statements are wrapped, against the generic solver.

use mbs_codegen::symbolic::{Arena, ExprId, LINE_WIDTH, Program, SymbolId};

/// `Σ_i c_i · x_i · x_{i+1}` over `terms` terms, plus a parenthesised long sum times `x_0`
/// (a wide operand that must be wrapped inside its parentheses).
fn long_outputs(a: &mut Arena, terms: usize) -> Vec<ExprId> {
    let s: Vec<SymbolId> = (0..terms + 1)
        .map(|i| a.symbol(&format!("long_symbol_name_{i}")))
        .collect();
    let wide_sum = |a: &mut Arena, offset: f64| {
        let items: Vec<ExprId> = (0..terms)
            .map(|i| {
                let (p, q) = (a.var(s[i]), a.var(s[i + 1]));
                let c = a.num(offset + i as f64);
                a.product(&[c, p, q])
            })
            .collect();
        a.sum(&items)
    };
    let wide = wide_sum(a, 0.5);
    // Another sum (not shared with the first, so not a temporary) inside parentheses.
    let other = wide_sum(a, 0.25);
    let x0 = a.var(s[0]);
    let sine = a.sin(x0);
    let inner = a.add(other, sine);
    let scaled = a.mul(x0, inner);
    let cos = a.cos(x0);
    let nested = a.add(scaled, cos);
    vec![wide, nested]
}

/// The two outputs' program as source, statements indented by `indent`.
fn source(indent: &str, terms: usize) -> String {
    let mut a = Arena::new();
    let outs = long_outputs(&mut a, terms);
    let p = Program::new(&a, &outs);
    let mut bind = |s: SymbolId, out: &mut String| out.push_str(a.symbol_name(s));
    p.to_source(indent, &mut bind, &|i| format!("out[{i}] = "))
        .unwrap()
}

/// Joins continuation lines (those not starting a statement) back onto their statement.
fn join(text: &str) -> Vec<String> {
    let mut statements: Vec<String> = Vec::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        let continues = statements.last().is_some_and(|s| !s.ends_with(';'));
        if continues {
            let last = statements.last_mut().expect("a statement");
            last.push(' ');
            last.push_str(trimmed);
        } else {
            statements.push(trimmed.to_owned());
        }
    }
    statements
}

#[test]
fn long_statements_are_wrapped_within_the_line_width() {
    let indent = "        ";
    let wrapped = source(indent, 40);
    let lines: Vec<&str> = wrapped.lines().collect();
    assert!(lines.len() > 4, "{wrapped}");
    for line in &lines {
        assert!(line.chars().count() <= LINE_WIDTH, "too wide: {line:?}");
        assert!(line.starts_with(indent), "indented: {line:?}");
    }
    // Continuation lines are deeper than the statement and start with an operator.
    let mut continuation = 0;
    for window in lines.windows(2) {
        if !window[0].ends_with(';') {
            continuation += 1;
            let next = window[1];
            assert!(next.starts_with(&format!("{indent}    ")), "{next:?}");
            let op = next.trim_start().chars().next().expect("non-empty line");
            assert!(matches!(op, '+' | '-' | '*' | '/'), "{next:?}");
        }
    }
    assert!(continuation > 0);
    // Nested wrapping: some continuation line is indented two levels deeper (inside the
    // parenthesised sum of the second output).
    assert!(
        lines.iter().any(|l| {
            let operand = l.trim_start();
            l.len() - operand.len() > indent.len() + 4 && operand.starts_with('+')
        }),
        "{wrapped}"
    );
}

#[test]
fn wrapping_only_inserts_line_breaks() {
    let deep = source("                                        ", 40);
    let shallow = source("", 40);
    assert_ne!(
        deep.lines().count(),
        shallow.lines().count(),
        "wrapped at other places"
    );
    let joined = join(&deep);
    assert_eq!(joined, join(&shallow));
    for statement in &joined {
        assert!(!statement.contains("  "), "{statement}");
        assert!(!statement.contains(" \n"), "{statement}");
    }
    assert!(
        !deep.lines().any(|l| l.ends_with(' ')),
        "no trailing spaces"
    );
}

#[test]
fn short_statements_stay_on_one_line() {
    let mut a = Arena::new();
    let (x, y) = (a.symbol("x"), a.symbol("y"));
    let (vx, vy) = (a.var(x), a.var(y));
    let sum = a.add(vx, vy);
    let product = a.mul(sum, vy);
    let p = Program::new(&a, &[sum, product]);
    let mut bind = |s: SymbolId, out: &mut String| out.push_str(a.symbol_name(s));
    let text = p
        .to_source("    ", &mut bind, &|i| format!("out[{i}] = "))
        .unwrap();
    // Operands in canonical (id) order: the symbol `y` precedes the sum node.
    assert_eq!(
        text,
        "    let t0 = x + y;\n    out[0] = t0;\n    out[1] = y * t0;\n"
    );
}
