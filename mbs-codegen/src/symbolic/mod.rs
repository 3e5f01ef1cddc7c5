//! The symbolic expression engine: a hash-consed expression DAG with value-preserving
//! simplification, differentiation, substitution, evaluation, common-subexpression
//! elimination and emission as Rust source text. No external CAS: the derivation of the
//! equations of motion runs entirely on this.
//!
//! # Representation
//!
//! An [`Arena`] stores every expression as a flat `Vec` of [`Node`]s addressed by
//! [`ExprId`]. A node refers to its operands by id, and **every child id is smaller than
//! its parent's** (children are created first), so a forward loop over ids is a
//! topological order: evaluation, differentiation, substitution and CSE are loops or
//! explicit stacks, never recursion over the DAG, and cannot overflow the stack on deep
//! expressions. Nodes are hash-consed: building the same (canonical) expression twice
//! yields the same id, so equal subexpressions are stored once and CSE is almost free.
//!
//! Nodes are kept in canonical form by the constructors ([`Arena::add`], [`Arena::mul`],
//! …; rules in `simplify.rs`, listed with their justification in [`simplify`]): sums and
//! products are n-ary with sorted operands and at most one numeric constant (first),
//! subtraction is `a + (-1)·b`, division is `a · b⁻¹` (emitted again as `a / b`), and
//! like terms and like powers are collected.
//!
//! Each node also records its set of free symbols, so [`Arena::depends_on`] is a binary
//! search and derivatives of independent subtrees are skipped without visiting them.
//!
//! # Worked example
//!
//! A pendulum bob at angle `q` on a rod of length `l`: its height, the height's time
//! derivative, and the emitted code.
//!
//! ```
//! use mbs_codegen::symbolic::{Arena, Program, SymbolId};
//!
//! let mut a = Arena::new();
//! let (q, qd, l) = (a.symbol("q"), a.symbol("qd"), a.symbol("l"));
//! let (vq, vl) = (a.var(q), a.var(l));
//!
//! // z = -l cos q. Building it twice gives the same node (hash-consing).
//! let cos_q = a.cos(vq);
//! let l_cos = a.mul(vl, cos_q);
//! let z = a.neg(l_cos);
//! let cos_q2 = a.cos(vq);
//! let l_cos2 = a.mul(cos_q2, vl); // operands in the other order
//! assert_eq!(a.neg(l_cos2), z);
//!
//! // Simplification: z - z is 0; -(-z) is z.
//! assert!({ let d = a.sub(z, z); a.is_zero(d) });
//! assert_eq!({ let m = a.neg(z); a.neg(m) }, z);
//!
//! // dz/dt = l sin(q) qd, by the chain rule through q.
//! let dz = a.time_derivative(z, &[(q, qd)]);
//! assert_eq!(a.display(dz).to_string(), "l*sin(q)*qd");
//! let value = |s: SymbolId| [0.3, 2.0, 1.5][s.index()]; // q, qd, l
//! assert!((a.eval(dz, &value) - 1.5 * 2.0 * 0.3_f64.sin()).abs() < 1e-15);
//!
//! // A straight-line program for three outputs: cos q is used twice, so it becomes a
//! // temporary (z = (-1)·l·cos q is one flat product, so l·cos q is not a shared node).
//! let sin_q = a.sin(vq);
//! let x = a.mul(vl, sin_q);
//! let cz = a.mul(vl, cos_q);
//! let program = Program::new(&a, &[x, z, cz]);
//! let code = program.to_tokens(
//!     &a,
//!     &|s| { let name = quote::format_ident!("{}", a.symbol_name(s)); quote::quote!(#name) },
//!     &|i, e| quote::quote!(out[#i] = #e;),
//! ).unwrap();
//! assert_eq!(
//!     code.to_string(),
//!     "let t0 = :: mbs_runtime :: math :: cos (q) ; \
//!      out [0usize] = l * :: mbs_runtime :: math :: sin (q) ; \
//!      out [1usize] = - l * t0 ; out [2usize] = l * t0 ;"
//! );
//! // `eval` computes with the functions the emitted code calls (libm), bit for bit.
//! let mut out = [0.0; 3];
//! program.eval(&value, &mut out);
//! let (sin, cos) = (libm::sin(0.3), libm::cos(0.3));
//! assert_eq!(out, [1.5 * sin, -(1.5 * cos), 1.5 * cos]);
//! // Counted on the trees, cos q is computed twice; the program computes it once.
//! assert_eq!((program.op_counts_before().trig, program.op_counts_after().trig), (3, 2));
//! assert_eq!(program.op_counts_after().mul, 3);
//! ```
//!
//! # Arithmetic
//!
//! The rules are identities of real arithmetic on finite values (see [`simplify`]); IEEE
//! signed zeros are not preserved, so results on the branch cut of `atan2` (`y = 0,
//! x ≤ 0`) and through infinite intermediates may differ from the unsimplified form.
//! [`Program::eval`] computes bit for bit what the emitted code computes;
//! [`Arena::eval`] evaluates the same expressions in a different operation order (it
//! divides by each denominator where the program may multiply by a shared reciprocal
//! temporary, and sums in node order), so the two agree to rounding, and may differ
//! arbitrarily only where the expression is discontinuous or singular (`powf` of a
//! negative base, the `atan2` branch cut, a pole).
//!
//! # Determinism
//!
//! Ids are assigned in construction order, operands are sorted by id, and the CSE emits
//! temporaries in id order. Hash maps are used only for lookups (interning, memoisation),
//! never iterated, so the same sequence of constructor calls gives byte-identical code in
//! every run and process.

mod arena;
mod diff;
mod emit;
pub mod hoist;
mod node;
mod program;
pub mod simplify;

pub use arena::{Arena, Display};
pub use emit::{LINE_WIDTH, NonFiniteLiteral, float_literal, write_float};
pub use node::{ExprId, Func, Node, PIECEWISE_PATH, SymbolId};
pub use program::{MAX_INLINE_DEPTH, OpCounts, Program};
