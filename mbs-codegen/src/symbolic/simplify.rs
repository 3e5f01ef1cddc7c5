//! The simplifying constructors of [`Arena`]: every expression is built through these, so
//! every node is in canonical form and equal canonical forms share one id.
//!
//! # The rules, and why each is always valid
//!
//! Validity criterion: a rule `l → r` is applied only if, for **every assignment of finite
//! real values** to the subexpressions it matches, `l` and `r` are equal in real arithmetic
//! **and** `l` is defined exactly where `r` is (a rule never removes or introduces a
//! singularity at finite operand values). Float results may differ by rounding only.
//!
//! *Symbols are finite, operands need not be.* Every symbol (parameter, coordinate,
//! velocity, input, time) is assumed to hold a finite value: the spec checker rejects
//! non-finite parameter values, and a non-finite state or input is outside the model's
//! domain (what is evaluated there is meaningless either way; `0·u → 0` with `u = NaN` is
//! the one place where this assumption is used).
//! An **operand**, though, may be non-finite at finite symbol values (`1/y` at `y = 0`,
//! `ln y` at `y ≤ 0`, `0/0` written in a spec). A rule that drops an operand (`0·x → 0`,
//! `x − x → 0`) is therefore applied only when the operand is *total*: finite for every
//! finite assignment of its symbols ([`Arena::is_total`]: numbers, symbols, sums, products,
//! positive powers, `sin`, `cos`, `abs`, `exp`, `atan2` of total operands, negative powers
//! of nonzero numbers and of positive total expressions, `sqrt` of non-negative and `ln` of
//! positive total ones). Otherwise the operand is kept (`0·(1/y)` stays a product and is
//! NaN at `y = 0`, as the unsimplified expression), so no rewrite turns NaN or ∞ into a
//! number. Float overflow of a finite real value (`0·exp(exp(x))` for large `x`) is
//! rounding, not a singularity, and may fold; a constant whose folding would overflow is
//! not folded (`1e308·x·10` keeps both numbers), so the arena never creates a non-finite
//! constant itself.
//!
//! *Real arithmetic: signed zeros are not preserved.* The reals have one zero; IEEE's
//! `-0.0` is not tracked. Constants are stored as `+0.0`, `x − x` and `0·x` fold to `+0`,
//! and sign normalisation (`-(a − b) → b − a`) can flip the sign of a zero value. Only
//! operations that observe the sign of a zero can tell: `atan2(±0, x) = ±π` for `x < 0`
//! (and `0` vs `±π` at `x = ±0`), `1/±0 = ±∞` (likewise negative powers, and `powf` at 0).
//! So on the branch cut of `atan2` (`y = 0, x ≤ 0`, where it is discontinuous), and
//! wherever an intermediate value is infinite, the simplified and unsimplified forms may
//! evaluate differently; both are outside the real domain. Where `y` is exactly zero,
//! `atan2(y, x < 0)` evaluates to `π`, the principal value.
//!
//! | rule | why it is valid |
//! |---|---|
//! | constant folding of every operation whose operands are numbers, when the result is finite (non-finite results stay symbolic, and constants whose sum or product would overflow stay separate operands) | plain `f64` evaluation of the same operation |
//! | `x + 0 → x`, `x·1 → x`, `x^1 → x`, `x^0 → 1` | neutral elements, also for NaN and ∞ (`powi(x, 0) = powf(x, 0) = 1` for every `x` in IEEE arithmetic, as both evaluators compute it) |
//! | `0·x → 0` for total `x` only (so `0/y` stays unless `y` is a nonzero number or positive) | absorbing element, exact for finite `x`; a non-total `x` is kept, because `0·∞` and `0·NaN` are NaN |
//! | flattening `(a + b) + c → a + b + c`, same for `·` (while the flattened operand has at most [`FLATTEN_LIMIT`] operands) | associativity; the limit keeps construction linear on deep chains. The largest flattened sum whose terms all survive is recorded as the result's [`Arena::sum_part`] (`-S` gets `-part`), and the program adds it up from that part: the node and its value are unchanged, the operation order (rounding) differs |
//! | sorting the operands of `+` and `·` by id | commutativity; makes equal sums/products share one id |
//! | like terms: `c₁·t + c₂·t → (c₁ + c₂)·t`, so `x − x → 0`; not merged when the sum of the coefficients is 0 and `t` is not total, or when it overflows | distributivity, exact for finite `t`; `∞ − ∞` is NaN |
//! | like powers: `x^a · x^b → x^(a+b)` for integers `a, b` of the **same sign** | exact, and both sides are singular at `x = 0` iff `a, b < 0`; `x · x⁻¹` is **not** merged (`x/x → 1` would remove the singularity at 0) |
//! | `(x^a)^b → x^(a·b)` unless `a < 0` and `b < 0` | for `a < 0, b < 0` the left side is singular at 0 and the right is not |
//! | `(c·x·y)^n → c^n·x^n·y^n` | integer powers distribute over products; singular iff a factor is 0 and `n < 0`, on both sides |
//! | `x / c → x·(1/c)` only when `c` is a power of two | `1/c` is then exact, so this is bit-identical; other divisions by numbers stay divisions (`x/3` is emitted as `x / 3.0`, never `x * 0.333…`) |
//! | `x / y → x·y⁻¹` | definition; emitted again as a division |
//! | signs: `-(a + b) → -a - b`; a product with a "negative" sum factor (first non-constant term negative, see [`Arena::is_negative`]) takes the sign into its coefficient; `(-x)^n → ±x^n` | exact in real arithmetic and for floats |
//! | `sin(-x) → -sin x`, `tan(-x) → -tan x`, `cos(-x) → cos x`, `|-x| → |x|` | odd/even functions, for all real `x` |
//! | `|x^(2k)| → x^(2k)`, `|exp x| → exp x`, `|sqrt x| → sqrt x`, `||x|| → |x|` | the argument is non-negative wherever it is defined |
//! | `x^c → powi(x, c)` for integral `c`, `x^0.5 → sqrt x`, `1^x → 1` | equal wherever defined, same domain (`powf(x, 0.5)` and `sqrt` are both NaN for `x < 0`) |
//! | `floor(c)` of a number only | exact (`floor` is); nothing else folds into or out of a `floor` |
//!
//! **Not** applied, on purpose: `x/x → 1` (wrong at `x = 0`, where both operands are finite), `sqrt(x²) → x`
//! (wrong for `x < 0`), `sqrt(x)² → x` (hides the domain error for `x < 0`), `exp(ln x) → x`,
//! `atan2(-y, x) → -atan2(y, x)` (branch cut at `y = 0, x < 0`), expansion of products of
//! sums (can grow the DAG exponentially), trigonometric identities.

use super::arena::Arena;
use super::node::{ExprId, Func, Node};

/// Nested sums (products) with at most this many operands are flattened into their parent;
/// larger ones stay a single operand, so building a chain of `n` binary operations costs
/// O(n · FLATTEN_LIMIT) instead of O(n²), and derivatives of deep chains stay linear.
pub const FLATTEN_LIMIT: usize = 16;

/// Whether `c` is a power of two whose reciprocal is also a normal number, i.e. `1/c` is exact.
fn reciprocal_is_exact(c: f64) -> bool {
    if !c.is_normal() {
        return false;
    }
    let mantissa = c.to_bits() & ((1u64 << 52) - 1);
    mantissa == 0 && (1.0 / c).is_normal()
}

impl Arena {
    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sum(&[a, b])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

    /// `a · b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.product(&[a, b])
    }

    /// `a / b`. Division by a number stays a division unless the number is a power of two
    /// (then it becomes multiplication by the exact reciprocal); two numbers are folded with
    /// one `f64` division when the quotient is finite.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_number(a), self.as_number(b)) {
            let q = x / y;
            if q.is_finite() {
                return self.num(q);
            }
        }
        let inv = self.powi(b, -1);
        self.product(&[a, inv])
    }

    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        match self.node(a) {
            Node::Num(v) => {
                let v = -*v;
                self.num(v)
            }
            Node::Add(_) if let Some(&negated) = self.neg_memo.get(&a) => negated,
            Node::Add(terms) if terms.len() <= FLATTEN_LIMIT => {
                // -(a + b) = -a - b, term by term. Terms are never small sums, so this does
                // not recurse into `neg` of a sum again, except for the part below.
                let terms = terms.clone();
                // The negated part first (so it is older than the negated sum): `-S` keeps
                // the structure of `S` (see `Arena::sum_part`). Parts are smaller sums, so
                // this recursion is at most `FLATTEN_LIMIT` deep.
                let negated_part = self.sum_part(a).map(|part| self.neg(part));
                let negated: Vec<ExprId> = terms
                    .iter()
                    .map(|t| {
                        let m1 = self.num(-1.0);
                        self.product(&[m1, *t])
                    })
                    .collect();
                let result = self.sum(&negated);
                if let Some(part) = negated_part
                    && !self.sum_parts.contains_key(&result)
                {
                    self.record_sum_part(result, &mut [part]);
                }
                // Every call builds the same nodes for the same `a` (hash-consing), so the
                // memo only saves the work; the sum's part is recorded once either way.
                self.neg_memo.insert(a, result);
                result
            }
            _ => {
                let m1 = self.num(-1.0);
                self.product(&[m1, a])
            }
        }
    }

    /// Splits `e` into `(coefficient, rest)` with `e = coefficient · rest`.
    pub(crate) fn split_coeff(&mut self, e: ExprId) -> (f64, ExprId) {
        match self.node(e) {
            Node::Num(v) => (*v, self.one),
            Node::Mul(factors) => {
                if let Node::Num(c) = self.node(factors[0]) {
                    let c = *c;
                    let rest = if factors.len() == 2 {
                        factors[1]
                    } else {
                        let rest: Box<[ExprId]> = factors[1..].into();
                        self.intern(Node::Mul(rest))
                    };
                    (c, rest)
                } else {
                    (1.0, e)
                }
            }
            _ => (1.0, e),
        }
    }

    /// Whether `e` is "negative" in the sign normalisation: a negative number, a product
    /// with a negative coefficient, or a sum of at most [`FLATTEN_LIMIT`] terms whose first
    /// non-constant term is negative.
    #[must_use]
    pub fn is_negative(&self, e: ExprId) -> bool {
        match self.node(e) {
            Node::Num(v) => *v < 0.0,
            Node::Mul(f) => matches!(self.node(f[0]), Node::Num(c) if *c < 0.0),
            // Only small sums take part (larger ones are opaque, see `FLATTEN_LIMIT`); not
            // recursive: the first term of a canonical sum is never a small sum.
            Node::Add(t) if t.len() <= FLATTEN_LIMIT => {
                let first = if self.as_number(t[0]).is_some() {
                    t[1]
                } else {
                    t[0]
                };
                match self.node(first) {
                    Node::Mul(f) => matches!(self.node(f[0]), Node::Num(c) if *c < 0.0),
                    _ => false,
                }
            }
            _ => false,
        }
    }

    /// The n-ary sum of `terms` (0 if empty).
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
        let mut constant = 0.0;
        // (term without its coefficient, coefficient, the term itself)
        let mut items: Vec<(ExprId, f64, ExprId)> = Vec::with_capacity(terms.len());
        let mut pending: Vec<ExprId> = Vec::new();
        // The sums flattened into this one: candidates for its `sum_part`.
        let mut flattened: Vec<ExprId> = Vec::new();
        for &t in terms {
            match self.node(t) {
                Node::Add(children) if children.len() <= FLATTEN_LIMIT => {
                    pending.extend_from_slice(children);
                    flattened.push(t);
                }
                _ => pending.push(t),
            }
        }
        // Numbers whose addition to `constant` would overflow stay separate terms: the
        // arena never stores a non-finite constant it did not receive.
        let mut unfolded: Vec<ExprId> = Vec::new();
        for t in pending {
            if let Some(c) = self.as_number(t) {
                if (constant + c).is_finite() {
                    constant += c;
                } else {
                    unfolded.push(t);
                }
            } else {
                let (c, rest) = self.split_coeff(t);
                items.push((rest, c, t));
            }
        }
        items.sort_by_key(|(rest, _, _)| *rest);
        let mut out: Vec<ExprId> = Vec::with_capacity(items.len() + 1);
        if constant != 0.0 {
            out.push(self.num(constant));
        }
        out.extend_from_slice(&unfolded);
        let mut i = 0;
        while i < items.len() {
            let rest = items[i].0;
            let mut c = items[i].1;
            let mut j = i + 1;
            while j < items.len() && items[j].0 == rest {
                c += items[j].1;
                j += 1;
            }
            if j > i + 1 && (!c.is_finite() || (c == 0.0 && !self.is_total(rest))) {
                // Not merged: `t − t` is NaN where `t` is not finite, and a coefficient that
                // overflows would be a non-finite constant.
                out.extend(items[i..j].iter().map(|item| item.2));
            } else if j == i + 1 {
                // A term without like terms is itself (already canonical): rebuilding it from
                // its coefficient and rest would only find it again, at the cost of a product.
                out.push(items[i].2);
            } else if c != 0.0 {
                let cn = self.num(c);
                out.push(self.product(&[cn, rest]));
            }
            i = j;
        }
        match out.len() {
            0 => self.zero,
            1 => out[0],
            _ => {
                let id = self.intern(Node::Add(out.into_boxed_slice()));
                if !flattened.is_empty() && !self.sum_parts.contains_key(&id) {
                    self.record_sum_part(id, &mut flattened);
                }
                id
            }
        }
    }

    /// Records the largest of the `flattened` sums whose terms are all terms of the sum `id`
    /// as its [`Arena::sum_part`] (ties: the one built first, so the choice is
    /// deterministic). Only sums older than `id` qualify (`id` may be an existing node found
    /// again), so a part always precedes its sum in id order. A flattened sum whose terms were merged with like terms or folded
    /// into the constant is not a part.
    pub(crate) fn record_sum_part(&mut self, id: ExprId, flattened: &mut [ExprId]) {
        let Node::Add(terms) = self.node(id) else {
            return;
        };
        let mut sorted: Vec<ExprId> = terms.to_vec();
        sorted.sort_unstable();
        let len_of = |arena: &Arena, c: ExprId| match arena.node(c) {
            Node::Add(t) => t.len(),
            _ => 0,
        };
        flattened.sort_unstable_by_key(|&c| (std::cmp::Reverse(len_of(self, c)), c));
        let part = flattened.iter().copied().find(|&c| {
            // A part must be computed before the sum: built before it.
            c < id
                && len_of(self, c) < sorted.len()
                && self
                    .node(c)
                    .children()
                    .iter()
                    .all(|t| sorted.binary_search(t).is_ok())
        });
        if let Some(part) = part {
            self.sum_parts.insert(id, part);
        }
    }

    /// The n-ary product of `factors` (1 if empty).
    pub fn product(&mut self, factors: &[ExprId]) -> ExprId {
        let mut coeff = 1.0;
        // Numbers whose product with `coeff` would overflow stay separate factors.
        let mut unfolded: Vec<ExprId> = Vec::new();
        let mut items: Vec<(ExprId, i32)> = Vec::with_capacity(factors.len());
        let mut stack: Vec<(ExprId, bool)> = factors.iter().rev().map(|f| (*f, true)).collect();
        while let Some((f, may_flatten)) = stack.pop() {
            match self.node(f) {
                Node::Num(c) if (coeff * *c).is_finite() => coeff *= *c,
                Node::Num(_) => unfolded.push(f),
                Node::Mul(children) if may_flatten && children.len() <= FLATTEN_LIMIT => {
                    // Children of a canonical product are never products that may be flattened
                    // again, but a nested large product may be among them: keep it whole.
                    stack.extend(children.iter().rev().map(|c| (*c, false)));
                }
                Node::Powi(b, k) => items.push((*b, *k)),
                Node::Add(_) if self.is_negative(f) => {
                    // Guarded: the negation of an opaque-term sum may re-sort its terms.
                    let pos = self.neg(f);
                    if self.is_negative(pos) {
                        items.push((f, 1));
                    } else {
                        coeff = -coeff;
                        items.push((pos, 1));
                    }
                }
                _ => items.push((f, 1)),
            }
        }
        if coeff == 0.0 && items.iter().all(|&(b, k)| self.powi_is_total(b, k)) {
            // 0·x → 0 only where x is finite for every finite input (`0·(1/y)` stays).
            return self.zero;
        }
        // Merge like bases with exponents of the same sign.
        items.sort_unstable();
        let mut merged: Vec<(ExprId, i32)> = Vec::with_capacity(items.len());
        let mut i = 0;
        while i < items.len() {
            let base = items[i].0;
            let mut j = i;
            while j < items.len() && items[j].0 == base {
                j += 1;
            }
            for negative in [true, false] {
                let mut acc: Option<i32> = None;
                for &(_, k) in &items[i..j] {
                    if (k < 0) != negative {
                        continue;
                    }
                    acc = match acc {
                        None => Some(k),
                        Some(a) => match a.checked_add(k) {
                            Some(s) => Some(s),
                            None => {
                                merged.push((base, a));
                                Some(k)
                            }
                        },
                    };
                }
                if let Some(a) = acc {
                    merged.push((base, a));
                }
            }
            i = j;
        }
        // Build the factors; powers may fold to numbers or split further.
        let mut out: Vec<ExprId> = Vec::with_capacity(merged.len());
        for (base, k) in merged {
            let p = if k == 1 { base } else { self.powi(base, k) };
            match self.node(p) {
                Node::Num(c) if (coeff * *c).is_finite() => coeff *= *c,
                Node::Mul(children) if children.len() <= FLATTEN_LIMIT => {
                    // powi distributed over a product, or a sign came out: re-collect.
                    let children = children.clone();
                    for c in children.iter() {
                        match self.node(*c) {
                            Node::Num(v) if (coeff * *v).is_finite() => coeff *= *v,
                            _ => out.push(*c),
                        }
                    }
                }
                _ => out.push(p),
            }
        }
        out.extend_from_slice(&unfolded);
        if coeff == 0.0 && out.iter().all(|&f| self.is_total(f)) {
            return self.zero;
        }
        if out.len() > 1 {
            out.sort_unstable_by_key(|f| self.factor_key(*f));
        }
        if out.is_empty() {
            return self.num(coeff);
        }
        if coeff == 1.0 && out.len() == 1 {
            return out[0];
        }
        if coeff == -1.0
            && out.len() == 1
            && matches!(self.node(out[0]), Node::Add(t) if t.len() <= FLATTEN_LIMIT)
        {
            return self.neg(out[0]);
        }
        if coeff != 1.0 {
            let c = self.num(coeff);
            out.insert(0, c);
        }
        self.intern(Node::Mul(out.into_boxed_slice()))
    }

    /// Whether `base^k` is finite for every finite input (without building it).
    fn powi_is_total(&self, base: ExprId, k: i32) -> bool {
        self.is_total(base) && (k > 0 || self.is_total_reciprocal(base))
    }

    /// Whether `1/e` is finite for every finite input: `e` is finite and never zero.
    fn is_total_reciprocal(&self, e: ExprId) -> bool {
        let nonzero_number = matches!(self.node(e), Node::Num(v) if *v != 0.0 && v.is_finite());
        // A positive total expression (exp x, 1 + x²) is never zero either.
        nonzero_number || (self.is_total(e) && self.is_positive(e))
    }

    /// Sort key of a factor: its base, then its exponent.
    fn factor_key(&self, f: ExprId) -> (ExprId, i32) {
        match self.node(f) {
            Node::Powi(b, k) => (*b, *k),
            _ => (f, 1),
        }
    }

    /// `a^n` for an integer `n`.
    pub fn powi(&mut self, a: ExprId, n: i32) -> ExprId {
        if n == 0 {
            return self.one;
        }
        if n == 1 {
            return a;
        }
        match self.node(a).clone() {
            Node::Num(c) => {
                if c == 0.0 && n < 0 {
                    return self.intern(Node::Powi(a, n));
                }
                if c < 0.0 {
                    let pos = self.num(-c);
                    let p = self.powi(pos, n);
                    return if n % 2 == 0 { p } else { self.neg(p) };
                }
                if n > 0 {
                    let v = c.powi(n);
                    if v.is_finite() {
                        return self.num(v);
                    }
                    return self.intern(Node::Powi(a, n));
                }
                let p = c.powi(-n);
                if !p.is_finite() || p == 0.0 {
                    return self.intern(Node::Powi(a, n));
                }
                if reciprocal_is_exact(p) {
                    return self.num(1.0 / p);
                }
                let pn = self.num(p);
                self.intern(Node::Powi(pn, -1))
            }
            Node::Powi(b, m) => {
                if m < 0 && n < 0 {
                    return self.intern(Node::Powi(a, n));
                }
                match m.checked_mul(n) {
                    Some(k) => self.powi(b, k),
                    None => self.intern(Node::Powi(a, n)),
                }
            }
            Node::Mul(factors) => {
                let mut parts = Vec::with_capacity(factors.len());
                for &f in factors.iter() {
                    let p = match self.node(f) {
                        // A nested large product: do not recurse (bounded stack depth).
                        Node::Mul(_) => self.intern(Node::Powi(f, n)),
                        _ => self.powi(f, n),
                    };
                    parts.push(p);
                }
                self.product(&parts)
            }
            Node::Add(_) if self.is_negative(a) => {
                let pos = self.neg(a);
                if self.is_negative(pos) {
                    return self.intern(Node::Powi(a, n));
                }
                let p = self.powi(pos, n);
                if n % 2 == 0 { p } else { self.neg(p) }
            }
            _ => self.intern(Node::Powi(a, n)),
        }
    }

    /// `a^b` for a real exponent (`f64::powf`).
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let Some(e) = self.as_number(b) {
            if e.fract() == 0.0 && e.abs() <= f64::from(i32::MAX) {
                // Exact conversion: `e` is integral and within range.
                return self.powi(a, e as i32);
            }
            if e == 0.5 {
                return self.sqrt(a);
            }
            if let Some(x) = self.as_number(a) {
                let v = x.powf(e);
                if v.is_finite() {
                    return self.num(v);
                }
            }
        }
        if self.as_number(a) == Some(1.0) {
            return self.one;
        }
        self.intern(Node::Pow([a, b]))
    }

    /// Applies an elementary function (dispatches to [`Arena::sqrt`], [`Arena::sin`], …).
    pub fn call(&mut self, f: Func, a: ExprId) -> ExprId {
        if let Some(x) = self.as_number(a) {
            let v = f.apply(x);
            if v.is_finite() {
                return self.num(v);
            }
            return self.intern(Node::Call(f, a));
        }
        match f {
            // Each sign rule recurses only if the negated argument is not negative again
            // (always the case except for sums whose negation re-sorts opaque terms), so
            // construction terminates.
            Func::Sin | Func::Tan | Func::Sign if self.is_negative(a) => {
                let p = self.neg(a);
                if self.is_negative(p) {
                    return self.intern(Node::Call(f, a));
                }
                let r = self.call(f, p);
                self.neg(r)
            }
            Func::Cos | Func::Abs if self.is_negative(a) => {
                let p = self.neg(a);
                if self.is_negative(p) {
                    return self.intern(Node::Call(f, a));
                }
                self.call(f, p)
            }
            Func::Abs => match self.node(a) {
                Node::Powi(_, k) if k % 2 == 0 => a,
                Node::Call(Func::Exp | Func::Sqrt | Func::Abs, _) => a,
                _ => self.intern(Node::Call(f, a)),
            },
            _ => self.intern(Node::Call(f, a)),
        }
    }

    /// `√a`.
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Sqrt, a)
    }

    /// `sin a` (radians).
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Sin, a)
    }

    /// `cos a` (radians).
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Cos, a)
    }

    /// `tan a` (radians).
    pub fn tan(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Tan, a)
    }

    /// `exp a`.
    pub fn exp(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Exp, a)
    }

    /// `ln a` (natural logarithm).
    pub fn ln(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Ln, a)
    }

    /// `|a|`.
    pub fn abs(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Abs, a)
    }

    /// `atan2(y, x)` (radians, in `(-π, π]`).
    pub fn atan2(&mut self, y: ExprId, x: ExprId) -> ExprId {
        if let (Some(a), Some(b)) = (self.as_number(y), self.as_number(x)) {
            return self.num(a.atan2(b));
        }
        self.intern(Node::Atan2([y, x]))
    }

    /// `floor(a)`: folds a number only (`floor(−x)` is not `−floor(x)`, and `floor(x + 1)`
    /// is not rewritten either: the staircase keeps its argument as written).
    pub fn floor(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Floor, a)
    }

    /// `sign(a)`: −1, 0 or +1; 0 at `±0`, NaN for NaN.
    pub fn sign(&mut self, a: ExprId) -> ExprId {
        self.call(Func::Sign, a)
    }

    /// `max(a, b)`, NaN if either operand is. Rules: two numbers fold (finite operands give
    /// a finite result); `max(a, a) → a` (also for NaN: both are NaN then). Nothing else, so
    /// no operand that can be NaN is ever dropped.
    pub fn max(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_number(a), self.as_number(b)) {
            return self.num(mbs_spec::piecewise::max(x, y));
        }
        if a == b {
            return a;
        }
        self.intern(Node::Max([a.min(b), a.max(b)]))
    }

    /// `min(a, b)`, NaN if either operand is; the rules of [`Arena::max`].
    pub fn min(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_number(a), self.as_number(b)) {
            return self.num(mbs_spec::piecewise::min(x, y));
        }
        if a == b {
            return a;
        }
        self.intern(Node::Min([a.min(b), a.max(b)]))
    }
}
