//! Simplification and differentiation rules, one case per line: each left side is built
//! through the constructors and must (or, for the rules deliberately not applied, must not)
//! be the same hash-consed node as the hand-written right side.

use mbs_codegen::symbolic::{Arena, ExprId};

struct Ctx {
    a: Arena,
    x: ExprId,
    y: ExprId,
    z: ExprId,
}

fn ctx() -> Ctx {
    let mut a = Arena::new();
    let (sx, sy, sz) = (a.symbol("x"), a.symbol("y"), a.symbol("z"));
    let (x, y, z) = (a.var(sx), a.var(sy), a.var(sz));
    Ctx { a, x, y, z }
}

type Build = fn(&mut Arena, ExprId, ExprId, ExprId) -> ExprId;

fn check(cases: &[(&str, Build, Build, bool)]) {
    for (name, lhs, rhs, equal) in cases {
        let mut c = ctx();
        let l = lhs(&mut c.a, c.x, c.y, c.z);
        let r = rhs(&mut c.a, c.x, c.y, c.z);
        assert_eq!(
            l == r,
            *equal,
            "{name}: {} vs {}",
            c.a.display(l),
            c.a.display(r)
        );
    }
}

#[test]
fn simplification_rules() {
    #[rustfmt::skip]
    let cases: &[(&str, Build, Build, bool)] = &[
        ("x + 0 = x",            |a, x, _, _| { let z = a.zero(); a.add(x, z) }, |_, x, _, _| x, true),
        ("x·1 = x",              |a, x, _, _| { let o = a.one(); a.mul(x, o) }, |_, x, _, _| x, true),
        ("x·0 = 0",              |a, x, _, _| { let z = a.zero(); a.mul(x, z) }, |a, _, _, _| a.zero(), true),
        ("x − x = 0",            |a, x, _, _| a.sub(x, x), |a, _, _, _| a.zero(), true),
        ("2x + 3x = 5x",         |a, x, _, _| { let (c2, c3) = (a.num(2.0), a.num(3.0)); let (p, q) = (a.mul(c2, x), a.mul(c3, x)); a.add(p, q) },
                                 |a, x, _, _| { let c = a.num(5.0); a.mul(c, x) }, true),
        ("x + y = y + x",        |a, x, y, _| a.add(x, y), |a, x, y, _| a.add(y, x), true),
        ("xy = yx",              |a, x, y, _| a.mul(x, y), |a, x, y, _| a.mul(y, x), true),
        ("(x+y)+z = x+(y+z)",    |a, x, y, z| { let s = a.add(x, y); a.add(s, z) }, |a, x, y, z| { let s = a.add(y, z); a.add(x, s) }, true),
        ("(x+y) − y = x",        |a, x, y, _| { let s = a.add(x, y); a.sub(s, y) }, |_, x, _, _| x, true),
        ("x + y − (x + y) = 0",  |a, x, y, _| { let s = a.add(x, y); a.sub(s, s) }, |a, _, _, _| a.zero(), true),
        ("x·x = x²",             |a, x, _, _| a.mul(x, x), |a, x, _, _| a.powi(x, 2), true),
        ("x²·x³ = x⁵",           |a, x, _, _| { let (p, q) = (a.powi(x, 2), a.powi(x, 3)); a.mul(p, q) }, |a, x, _, _| a.powi(x, 5), true),
        ("x⁻¹·x⁻² = x⁻³",        |a, x, _, _| { let (p, q) = (a.powi(x, -1), a.powi(x, -2)); a.mul(p, q) }, |a, x, _, _| a.powi(x, -3), true),
        ("(x²)⁻¹ = x⁻²",         |a, x, _, _| { let p = a.powi(x, 2); a.powi(p, -1) }, |a, x, _, _| a.powi(x, -2), true),
        ("(2x)² = 4x²",          |a, x, _, _| { let c = a.num(2.0); let p = a.mul(c, x); a.powi(p, 2) }, |a, x, _, _| { let c = a.num(4.0); let p = a.powi(x, 2); a.mul(c, p) }, true),
        ("(xy)⁻¹ = x⁻¹y⁻¹",      |a, x, y, _| { let p = a.mul(x, y); a.powi(p, -1) }, |a, x, y, _| { let (p, q) = (a.powi(x, -1), a.powi(y, -1)); a.mul(p, q) }, true),
        ("(−x)³ = −x³",          |a, x, _, _| { let n = a.neg(x); a.powi(n, 3) }, |a, x, _, _| { let p = a.powi(x, 3); a.neg(p) }, true),
        ("(y − x)² = (x − y)²",  |a, x, y, _| { let d = a.sub(y, x); a.powi(d, 2) }, |a, x, y, _| { let d = a.sub(x, y); a.powi(d, 2) }, true),
        ("x⁰ = 1",               |a, x, _, _| a.powi(x, 0), |a, _, _, _| a.one(), true),
        ("−(−x) = x",            |a, x, _, _| { let n = a.neg(x); a.neg(n) }, |_, x, _, _| x, true),
        ("x/4 = 0.25·x",         |a, x, _, _| { let c = a.num(4.0); a.div(x, c) }, |a, x, _, _| { let c = a.num(0.25); a.mul(c, x) }, true),
        ("6/3 = 2 (folded)",     |a, _, _, _| { let (p, q) = (a.num(6.0), a.num(3.0)); a.div(p, q) }, |a, _, _, _| a.num(2.0), true),
        ("sin(−x) = −sin x",     |a, x, _, _| { let n = a.neg(x); a.sin(n) }, |a, x, _, _| { let s = a.sin(x); a.neg(s) }, true),
        ("cos(−x) = cos x",      |a, x, _, _| { let n = a.neg(x); a.cos(n) }, |a, x, _, _| a.cos(x), true),
        ("tan(−x) = −tan x",     |a, x, _, _| { let n = a.neg(x); a.tan(n) }, |a, x, _, _| { let s = a.tan(x); a.neg(s) }, true),
        ("sin(y − x) = −sin(x − y)", |a, x, y, _| { let d = a.sub(y, x); a.sin(d) }, |a, x, y, _| { let d = a.sub(x, y); let s = a.sin(d); a.neg(s) }, true),
        ("(x−y)(y−x) = −(x−y)²", |a, x, y, _| { let (p, q) = (a.sub(x, y), a.sub(y, x)); a.mul(p, q) }, |a, x, y, _| { let d = a.sub(x, y); let s = a.powi(d, 2); a.neg(s) }, true),
        ("|−x| = |x|",           |a, x, _, _| { let n = a.neg(x); a.abs(n) }, |a, x, _, _| a.abs(x), true),
        ("|x²| = x²",            |a, x, _, _| { let p = a.powi(x, 2); a.abs(p) }, |a, x, _, _| a.powi(x, 2), true),
        ("||x|| = |x|",          |a, x, _, _| { let p = a.abs(x); a.abs(p) }, |a, x, _, _| a.abs(x), true),
        ("exp 0 = 1",            |a, _, _, _| { let z = a.zero(); a.exp(z) }, |a, _, _, _| a.one(), true),
        ("ln 1 = 0",             |a, _, _, _| { let o = a.one(); a.ln(o) }, |a, _, _, _| a.zero(), true),
        ("x^2.0 = x²",           |a, x, _, _| { let c = a.num(2.0); a.pow(x, c) }, |a, x, _, _| a.powi(x, 2), true),
        ("x^0.5 = √x",           |a, x, _, _| { let c = a.num(0.5); a.pow(x, c) }, |a, x, _, _| a.sqrt(x), true),
        ("1^x = 1",              |a, x, _, _| { let o = a.one(); a.pow(o, x) }, |a, _, _, _| a.one(), true),
        ("xz − zx = 0",          |a, x, _, z| { let (p, q) = (a.mul(x, z), a.mul(z, x)); a.sub(p, q) }, |a, _, _, _| a.zero(), true),
        // Deliberately not simplified:
        ("x/x ≠ 1",              |a, x, _, _| a.div(x, x), |a, _, _, _| a.one(), false),
        ("0/x is kept: NaN at x = 0", |a, x, _, _| { let z = a.zero(); a.div(z, x) }, |a, _, _, _| a.zero(), false),
        ("0/2 = 0",              |a, _, _, _| { let (z, t) = (a.zero(), a.num(2.0)); a.div(z, t) }, |a, _, _, _| a.zero(), true),
        ("0/(x² + 1) = 0",       |a, x, _, _| { let (z, o) = (a.zero(), a.one()); let s = a.powi(x, 2); let d = a.add(s, o); a.div(z, d) }, |a, _, _, _| a.zero(), true),
        ("0·ln x is kept",       |a, x, _, _| { let z = a.zero(); let l = a.ln(x); a.mul(z, l) }, |a, _, _, _| a.zero(), false),
        ("1/x − 1/x is kept",    |a, x, _, _| { let i = a.powi(x, -1); a.sub(i, i) }, |a, _, _, _| a.zero(), false),
        ("x·x⁻² ≠ x⁻¹",          |a, x, _, _| { let p = a.powi(x, -2); a.mul(x, p) }, |a, x, _, _| a.powi(x, -1), false),
        ("(x⁻¹)⁻¹ ≠ x",          |a, x, _, _| { let p = a.powi(x, -1); a.powi(p, -1) }, |_, x, _, _| x, false),
        ("√(x²) ≠ x",            |a, x, _, _| { let p = a.powi(x, 2); a.sqrt(p) }, |_, x, _, _| x, false),
        ("√(x²) ≠ |x|",          |a, x, _, _| { let p = a.powi(x, 2); a.sqrt(p) }, |a, x, _, _| a.abs(x), false),
        ("(√x)² ≠ x",            |a, x, _, _| { let p = a.sqrt(x); a.powi(p, 2) }, |_, x, _, _| x, false),
        ("exp(ln x) ≠ x",        |a, x, _, _| { let p = a.ln(x); a.exp(p) }, |_, x, _, _| x, false),
        ("x/3 ≠ x·0.333…",       |a, x, _, _| { let c = a.num(3.0); a.div(x, c) }, |a, x, _, _| { let c = a.num(1.0 / 3.0); a.mul(c, x) }, false),
        ("atan2(−y, x) ≠ −atan2(y, x)", |a, x, y, _| { let n = a.neg(y); a.atan2(n, x) }, |a, x, y, _| { let t = a.atan2(y, x); a.neg(t) }, false),
        ("ln(−1) stays symbolic", |a, _, _, _| { let m = a.num(-1.0); a.ln(m) }, |a, _, _, _| a.num(f64::NAN), false),
    ];
    check(cases);
}

#[test]
fn differentiation_rules() {
    #[rustfmt::skip]
    let cases: &[(&str, Build, Build, bool)] = &[
        ("d x³ = 3x²",              |a, x, _, _| { let p = a.powi(x, 3); dx(a, p) }, |a, x, _, _| { let c = a.num(3.0); let p = a.powi(x, 2); a.mul(c, p) }, true),
        ("d sin x = cos x",         |a, x, _, _| { let p = a.sin(x); dx(a, p) }, |a, x, _, _| a.cos(x), true),
        ("d cos x = −sin x",        |a, x, _, _| { let p = a.cos(x); dx(a, p) }, |a, x, _, _| { let s = a.sin(x); a.neg(s) }, true),
        ("d xy = y",                |a, x, y, _| { let p = a.mul(x, y); dx(a, p) }, |_, _, y, _| y, true),
        ("d exp 2x = 2 exp 2x",     |a, x, _, _| { let c = a.num(2.0); let p = a.mul(c, x); let e = a.exp(p); dx(a, e) },
                                    |a, x, _, _| { let c = a.num(2.0); let p = a.mul(c, x); let e = a.exp(p); a.mul(c, e) }, true),
        ("d ln x = x⁻¹",            |a, x, _, _| { let p = a.ln(x); dx(a, p) }, |a, x, _, _| a.powi(x, -1), true),
        ("d √x = 0.5 (√x)⁻¹",       |a, x, _, _| { let p = a.sqrt(x); dx(a, p) }, |a, x, _, _| { let c = a.num(0.5); let s = a.sqrt(x); let i = a.powi(s, -1); a.mul(c, i) }, true),
        ("d 1/x = −x⁻²",            |a, x, _, _| { let o = a.one(); let p = a.div(o, x); dx(a, p) }, |a, x, _, _| { let p = a.powi(x, -2); a.neg(p) }, true),
        ("d tan x = 1 + tan² x",    |a, x, _, _| { let p = a.tan(x); dx(a, p) }, |a, x, _, _| { let t = a.tan(x); let t2 = a.powi(t, 2); let o = a.one(); a.add(o, t2) }, true),
        ("d atan2(y, x) = −y/(x²+y²)", |a, x, y, _| { let p = a.atan2(y, x); dx(a, p) },
                                    |a, x, y, _| { let (x2, y2) = (a.powi(x, 2), a.powi(y, 2)); let s = a.add(x2, y2); let n = a.neg(y); a.div(n, s) }, true),
        ("d x^y = y x^(y−1)",       |a, x, y, _| { let p = a.pow(x, y); dx(a, p) },
                                    |a, x, y, _| { let m = a.num(-1.0); let e = a.add(y, m); let p = a.pow(x, e); a.mul(y, p) }, true),
        ("d y^x = y^x ln y",        |a, x, y, _| { let p = a.pow(y, x); dx(a, p) }, |a, x, y, _| { let p = a.pow(y, x); let l = a.ln(y); a.mul(p, l) }, true),
        // sign(x), not x/|x|: 0 at the kink instead of 0/0.
        ("d |x| = sign(x)",         |a, x, _, _| { let p = a.abs(x); dx(a, p) }, |a, x, _, _| a.sign(x), true),
        ("d (y + z) = 0",           |a, _, y, z| { let p = a.add(y, z); dx(a, p) }, |a, _, _, _| a.zero(), true),
        ("d sin(xy) = y cos(xy)",   |a, x, y, _| { let p = a.mul(x, y); let s = a.sin(p); dx(a, s) }, |a, x, y, _| { let p = a.mul(x, y); let c = a.cos(p); a.mul(y, c) }, true),
    ];
    check(cases);
}

fn dx(a: &mut Arena, e: ExprId) -> ExprId {
    let x = a.symbol("x");
    a.diff(e, x)
}

#[test]
fn time_derivative_chains_through_coordinates_and_velocities() {
    let mut a = Arena::new();
    let (q, qd, qdd) = (a.symbol("q"), a.symbol("qd"), a.symbol("qdd"));
    let (vq, vqd, vqdd) = (a.var(q), a.var(qd), a.var(qdd));
    // v = qd·cos q  ⇒  dv/dt = qdd·cos q − qd²·sin q
    let c = a.cos(vq);
    let v = a.mul(vqd, c);
    let dv = a.time_derivative(v, &[(q, qd), (qd, qdd)]);
    let s = a.sin(vq);
    let qd2 = a.powi(vqd, 2);
    let t1 = a.mul(vqdd, c);
    let t2 = a.mul(qd2, s);
    let want = a.sub(t1, t2);
    assert_eq!(dv, want, "{}", a.display(dv));
    assert!(a.depends_on(dv, qdd) && !a.depends_on(c, qd));
}

#[test]
fn symbols_are_interned_and_free_form() {
    let mut a = Arena::new();
    let s = a.symbol("body[3].q");
    assert_eq!(a.symbol("body[3].q"), s);
    assert_ne!(a.symbol("body[3].qd"), s);
    assert_eq!(a.symbol_name(s), "body[3].q");
    let n = a.len();
    let (v1, v2) = (a.var(s), a.var(s));
    assert_eq!(v1, v2);
    assert_eq!(a.len(), n + 1);
}

/// The piecewise functions: their simplification rules (two numbers fold, `max(x, x) = x`,
/// operands sorted, `sign(−x) = −sign(x)`), and their derivatives at hand-picked points on
/// both sides of each kink and at the kink itself, where the convention is the mean of the
/// one-sided derivatives (`d|x| = sign(x) = 0` at 0, `d max(x, y) = (dx + dy)/2` at x = y).
#[test]
fn piecewise_rules_and_derivative_conventions() {
    let mut c = ctx();
    let (x, y) = (c.x, c.y);
    let a = &mut c.a;
    assert_eq!(a.max(x, x), x);
    assert_eq!(a.max(x, y), a.max(y, x));
    assert_eq!(a.min(x, y), a.min(y, x));
    assert_ne!(a.min(x, y), a.max(x, y));
    let (two, three) = (a.num(2.0), a.num(-3.0));
    assert_eq!(a.max(two, three), two);
    assert_eq!(a.min(two, three), three);
    let sx = a.sign(x);
    let neg_x = a.neg(x);
    let s_neg = a.sign(neg_x);
    assert_eq!(s_neg, a.neg(sx));
    // A number next to a symbol is not dropped: max(x, 0) stays a max.
    let zero = a.zero();
    let relu = a.max(x, zero);
    assert_ne!(relu, x);

    let (sym_x, sym_y) = (a.symbol("x"), a.symbol("y"));
    let max = a.max(x, y);
    let prod = a.mul(x, y);
    let max_xy2 = a.max(prod, y); // max(x·y, y): d/dx is y where x·y > y, else 0
    let min = a.min(x, y);
    let abs = a.abs(x);
    let d_max = a.diff(max, sym_x);
    let d_min = a.diff(min, sym_x);
    let d_abs = a.diff(abs, sym_x);
    let d_sign = a.diff(sx, sym_x);
    let d_max2 = a.diff(max_xy2, sym_x);
    assert!(a.is_zero(d_sign), "d sign = 0");
    let at = |xv: f64, yv: f64| {
        move |s: mbs_codegen::symbolic::SymbolId| {
            if s == sym_x {
                xv
            } else if s == sym_y {
                yv
            } else {
                f64::NAN
            }
        }
    };
    for (xv, yv, want_max, want_min) in [
        (2.0, 1.0, 1.0, 0.0),
        (-1.0, 1.0, 0.0, 1.0),
        (1.0, 1.0, 0.5, 0.5),
    ] {
        assert_eq!(
            a.eval(d_max, &at(xv, yv)),
            want_max,
            "d max at ({xv}, {yv})"
        );
        assert_eq!(
            a.eval(d_min, &at(xv, yv)),
            want_min,
            "d min at ({xv}, {yv})"
        );
    }
    assert_eq!(a.eval(d_abs, &at(-2.0, 0.0)), -1.0);
    assert_eq!(a.eval(d_abs, &at(0.0, 0.0)), 0.0);
    assert_eq!(a.eval(d_abs, &at(3.0, 0.0)), 1.0);
    // max(x·y, y) with y = 2: x = 3 gives x·y = 6 > 2, so d/dx = y = 2; x = 0.5 gives 1 < 2: 0.
    assert_eq!(a.eval(d_max2, &at(3.0, 2.0)), 2.0);
    assert_eq!(a.eval(d_max2, &at(0.5, 2.0)), 0.0);
    // NaN stays NaN in value and derivative.
    assert!(a.eval(max, &at(f64::NAN, 1.0)).is_nan());
    assert!(a.eval(d_max, &at(f64::NAN, 1.0)).is_nan());
    assert!(a.eval(sx, &at(f64::NAN, 1.0)).is_nan());
    assert_eq!(a.eval(sx, &at(0.0, 1.0)), 0.0);
}
