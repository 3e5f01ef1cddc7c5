//! One emitted function: what it assigns (a plan), its CSE [`Program`], its signature (tokens)
//! and its body (source text, written by the text emitter of [`Program`]).
//!
//! Every entry of the output is written: structurally non-zero entries by their expression;
//! structural zeros by an explicit `= 0.0;` where they are at most half of the output (zeroing
//! first would be a dead store per non-zero entry on the hot path), else by one bulk zeroing
//! before the non-zero entries (sparse outputs, where a line per zero would dominate the source). Symbols bind to the
//! function's arguments (`p.m_b`, `y[3]`, `yd[3]`, `ydd[3]`, `u[0]`, `t`, `dy[3]`, …).
//! Arguments the body does not read (or, for empty outputs, write) get a leading underscore.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::Context;
use super::literal::{ident, index};
use crate::CodegenError;
use crate::eom::{Equations, Role};
use crate::symbolic::{ExprId, OpCounts, Program};

/// An argument of an emitted function, in the fixed order they appear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Arg {
    /// `p: &XPreparedParameters`: the parameters with their parameter-only subexpressions.
    Parameters,
    /// `p: &XParameters`: the parameters alone (for computing those subexpressions).
    ParameterValues,
    /// `y: &[f64; N]`, the open-loop coordinates (m, rad).
    Coordinates,
    /// `yd: &[f64; N]`, their velocities (m/s, rad/s).
    Velocities,
    /// `ydd: &[f64; N]`, their accelerations (m/s², rad/s²).
    Accelerations,
    /// `u: &[f64; NU]`, the inputs.
    Inputs,
    /// `t: f64`, time (s).
    Time,
    /// `dy: &[f64; N]`, the coordinate part of a tangent direction.
    CoordinateTangents,
    /// `dyd: &[f64; N]`, the velocity part of a tangent direction.
    VelocityTangents,
    /// `du: &[f64; NU]`, the input part of a tangent direction.
    InputTangents,
}

impl Arg {
    fn name(self) -> &'static str {
        match self {
            Arg::Parameters | Arg::ParameterValues => "p",
            Arg::Coordinates => "y",
            Arg::Velocities => "yd",
            Arg::Accelerations => "ydd",
            Arg::Inputs => "u",
            Arg::Time => "t",
            Arg::CoordinateTangents => "dy",
            Arg::VelocityTangents => "dyd",
            Arg::InputTangents => "du",
        }
    }

    /// The argument a symbol of `role` is read from in a function taking `args`.
    fn of(role: Role, args: &[Arg]) -> Arg {
        match role {
            Role::Parameter(_) if args.contains(&Arg::ParameterValues) => Arg::ParameterValues,
            Role::Parameter(_) | Role::ParameterConstant(_) => Arg::Parameters,
            Role::Coordinate(_) => Arg::Coordinates,
            Role::Velocity(_) => Arg::Velocities,
            Role::Acceleration(_) => Arg::Accelerations,
            Role::Input(_) => Arg::Inputs,
            Role::Time => Arg::Time,
            Role::CoordinateTangent(_) => Arg::CoordinateTangents,
            Role::VelocityTangent(_) => Arg::VelocityTangents,
            Role::InputTangent(_) => Arg::InputTangents,
        }
    }

    /// How the argument is documented.
    pub fn doc(self) -> &'static str {
        match self {
            Arg::Parameters => "`p`: the prepared parameters",
            Arg::ParameterValues => "`p`: the parameters",
            Arg::Coordinates => "`y`: open-loop coordinates `y^b` (m, rad)",
            Arg::Velocities => "`yd`: velocities `ẏ^b` (m/s, rad/s)",
            Arg::Accelerations => "`ydd`: accelerations `ÿ^b` (m/s², rad/s²)",
            Arg::Inputs => "`u`: inputs (N, N m)",
            Arg::Time => "`t`: time (s)",
            Arg::CoordinateTangents => "`dy`: direction in `y^b`",
            Arg::VelocityTangents => "`dyd`: direction in `ẏ^b`",
            Arg::InputTangents => "`du`: direction in `u`",
        }
    }
}

/// What a function writes.
#[derive(Clone, Debug)]
pub enum Output {
    /// `name: &mut [f64; len]`
    Vector(&'static str, usize),
    /// `name: &mut [[f64; cols]; rows]`
    Matrix(&'static str, usize, usize),
    /// `out: &mut <Type>` for a generated struct with this many `f64` entries in all.
    Struct(proc_macro2::Ident, usize),
    /// Returns one `f64`.
    Scalar,
}

impl Output {
    /// The statement that sets every entry to zero (for mostly zero outputs); `None` for a
    /// scalar, which is always written by its expression.
    pub fn zero_statement(&self) -> Option<String> {
        match self {
            Output::Vector(name, len) => Some(format!("*{name} = [0.0; {len}];")),
            Output::Matrix(name, rows, cols) => Some(format!("*{name} = [[0.0; {cols}]; {rows}];")),
            Output::Struct(ty, _) => Some(format!("*out = {ty}::ZERO;")),
            Output::Scalar => None,
        }
    }

    /// How many entries the function must write.
    pub fn entries(&self) -> usize {
        match self {
            Output::Vector(_, len) => *len,
            Output::Matrix(_, rows, cols) => rows * cols,
            Output::Struct(_, entries) => *entries,
            Output::Scalar => 1,
        }
    }
}

/// One assignment `target = expr`, with the spec elements it comes from.
#[derive(Clone, Debug)]
pub struct Assignment {
    /// The value.
    pub expr: ExprId,
    /// Where it goes, e.g. `m[0][1]` (Rust source; empty for a returned scalar).
    pub target: String,
    /// A comment naming the spec elements, for the formatted source; written only if the
    /// entry is structurally non-zero or the comment is a `heading`.
    pub comment: Option<String>,
    /// Whether `comment` heads a group of entries (a matrix row) rather than naming this one.
    pub heading: bool,
}

/// A function to emit.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Its name.
    pub name: &'static str,
    /// Doc comment lines.
    pub docs: Vec<String>,
    /// Its arguments, in order.
    pub args: Vec<Arg>,
    /// What it writes.
    pub output: Output,
    /// The assignments.
    pub assignments: Vec<Assignment>,
    /// Statements (Rust source, one per entry) after the assignments: the mirrored half of a
    /// symmetric matrix.
    pub epilogue: Vec<String>,
    /// Structural zeros of the output that are neither assignments nor epilogue: written by
    /// the bulk zeroing, which a function with any of them always does. Keeps plans of sparse
    /// outputs (a diagonal `M^b`) the size of their non-zero entries.
    pub implicit_zeros: usize,
}

/// A plan with its CSE program over the non-zero assignments.
#[derive(Debug)]
pub struct Compiled {
    /// The plan.
    pub plan: Plan,
    program: Program,
    /// For each assignment, its output index in `program` if it is structurally non-zero.
    output_of: Vec<Option<usize>>,
}

/// Op counts before and after CSE.
pub type Counts = (OpCounts, OpCounts);

/// The emitted function: its item with a `__mbs_body!(marker);` statement where the body goes,
/// and the body's source text.
#[derive(Debug)]
pub struct Emitted {
    /// The function item (docs, attributes, signature), its body a marker statement.
    pub item: TokenStream,
    /// The body, one statement per line, each indented by the `indent` it was written with.
    pub body: String,
}

/// What the statement of `target` looks like: `target = ` with `;`, or a tail expression.
fn statement(target: &str) -> (String, &'static str) {
    if target.is_empty() {
        (String::new(), "")
    } else {
        (format!("{target} = "), ";")
    }
}

impl Compiled {
    /// Build the CSE program of `plan`.
    pub fn new(equations: &Equations, plan: Plan) -> Self {
        let arena = &equations.arena;
        let mut exprs: Vec<ExprId> = Vec::new();
        let output_of = (plan.assignments.iter())
            .map(|a| {
                (!arena.is_zero(a.expr)).then(|| {
                    exprs.push(a.expr);
                    exprs.len() - 1
                })
            })
            .collect();
        let mut program = Program::new(arena, &exprs);
        program.pair_sin_cos("::mbs_runtime::math::sin_cos");
        Compiled {
            plan,
            program,
            output_of,
        }
    }

    /// Operation counts before and after CSE.
    pub fn counts(&self) -> Counts {
        (
            self.program.op_counts_before(),
            self.program.op_counts_after(),
        )
    }

    /// The body text, indented by `indent`, and the roles of the symbols it reads.
    fn body(
        &self,
        equations: &Equations,
        context: &Context<'_>,
        indent: &str,
    ) -> Result<(String, BTreeSet<Role>), CodegenError> {
        let mut used: BTreeSet<Role> = BTreeSet::new();
        let mut unknown = false;
        let mut bind = |s, out: &mut String| {
            let Some(role) = equations.symbols.role(s) else {
                unknown = true;
                return;
            };
            used.insert(role);
            let _ = match role {
                Role::Parameter(i) => write!(out, "p.{}", context.model.parameters[i].name),
                Role::ParameterConstant(i) => write!(out, "p.__h[{i}]"),
                Role::Coordinate(i) => write!(out, "y[{i}]"),
                Role::Velocity(i) => write!(out, "yd[{i}]"),
                Role::Acceleration(i) => write!(out, "ydd[{i}]"),
                Role::Input(i) => write!(out, "u[{i}]"),
                Role::Time => write!(out, "t"),
                Role::CoordinateTangent(i) => write!(out, "dy[{i}]"),
                Role::VelocityTangent(i) => write!(out, "dyd[{i}]"),
                Role::InputTangent(i) => write!(out, "du[{i}]"),
            };
        };
        let mut body = String::new();
        // Mostly non-zero outputs get an explicit `0.0` per structural zero (no dead stores);
        // mostly zero ones (sparse models: a chain of loops has a banded M^b) are zeroed in
        // bulk first and then get their non-zero entries only, which keeps the source and its
        // compile time proportional to the non-zero entries.
        let zeros =
            self.output_of.iter().filter(|o| o.is_none()).count() + self.plan.implicit_zeros;
        let bulk_zero = (self.plan.implicit_zeros > 0 || 2 * zeros > self.plan.output.entries())
            .then(|| self.plan.output.zero_statement())
            .flatten();
        if let Some(statement) = &bulk_zero {
            let _ = writeln!(body, "{indent}{statement}");
        }
        let bulk_zero = bulk_zero.is_some();
        if self.program.output_count() > 0 {
            let _ = writeln!(
                body,
                "{indent}// common subexpressions, then {}",
                if bulk_zero {
                    "the structurally non-zero entries"
                } else {
                    "every entry (structural zeros as `0.0`)"
                }
            );
        }
        (self.program.write_temporaries(&mut body, indent, &mut bind)).map_err(non_finite)?;
        for (assignment, output) in self.plan.assignments.iter().zip(&self.output_of) {
            if let Some(comment) =
                (assignment.comment.as_ref()).filter(|_| output.is_some() || assignment.heading)
            {
                let _ = writeln!(body, "{indent}// {}", comment.replace('\n', " "));
            }
            let (lhs, end) = statement(&assignment.target);
            match output {
                Some(k) => {
                    if !self
                        .program
                        .write_output(*k, &mut body, indent, &lhs, end, &mut bind)
                        .map_err(non_finite)?
                    {
                        return Err(CodegenError::Internal(format!(
                            "`{}` has no output {k}",
                            self.plan.name
                        )));
                    }
                }
                None if bulk_zero => {}
                None => {
                    let _ = writeln!(body, "{indent}{lhs}0.0{end}");
                }
            }
        }
        for line in &self.plan.epilogue {
            let _ = writeln!(body, "{indent}{line}");
        }
        if unknown {
            return Err(CodegenError::Internal(format!(
                "`{}` reads a symbol without a role",
                self.plan.name
            )));
        }
        Ok((body, used))
    }

    /// The function: its item (with the body marker `__mbs_body!(marker);`) and its body text
    /// indented by `indent`.
    pub fn emit(
        &self,
        equations: &Equations,
        context: &Context<'_>,
        marker: usize,
        indent: &str,
    ) -> Result<Emitted, CodegenError> {
        let written =
            self.plan.assignments.len() + self.plan.epilogue.len() + self.plan.implicit_zeros;
        if written != self.plan.output.entries() {
            return Err(CodegenError::Internal(format!(
                "`{}` writes {written} entries of {}",
                self.plan.name,
                self.plan.output.entries()
            )));
        }
        let (body, used) = self.body(equations, context, indent)?;

        let used_args: BTreeSet<Arg> = (used.iter())
            .map(|r| Arg::of(*r, &self.plan.args))
            .collect();
        if let Some(extra) = used_args.iter().find(|a| !self.plan.args.contains(a)) {
            return Err(CodegenError::Internal(format!(
                "`{}` reads `{}`, which is not an argument",
                self.plan.name,
                extra.name()
            )));
        }
        let n = &context.n;
        let nu = &context.nu;
        let params = &context.parameters_type;
        let prepared = &context.prepared_type;
        let args = self.plan.args.iter().map(|&arg| {
            let name = if used_args.contains(&arg) {
                ident(arg.name())
            } else {
                format_ident!("_{}", arg.name())
            };
            match arg {
                Arg::Parameters => quote!(#name: &#prepared),
                Arg::ParameterValues => quote!(#name: &#params),
                Arg::Coordinates
                | Arg::Velocities
                | Arg::Accelerations
                | Arg::CoordinateTangents
                | Arg::VelocityTangents => quote!(#name: &[f64; #n]),
                Arg::Inputs | Arg::InputTangents => quote!(#name: &[f64; #nu]),
                Arg::Time => quote!(#name: f64),
            }
        });
        // An output with no entries is never written: its argument is unused.
        let out_name = |name: &str| {
            if written == 0 {
                format_ident!("_{name}")
            } else {
                ident(name)
            }
        };
        let (out_arg, ret) = match &self.plan.output {
            Output::Vector(name, len) => {
                let name = out_name(name);
                let len = index(*len);
                (quote!(, #name: &mut [f64; #len]), quote!())
            }
            Output::Matrix(name, rows, cols) => {
                let name = out_name(name);
                let (rows, cols) = (index(*rows), index(*cols));
                (quote!(, #name: &mut [[f64; #cols]; #rows]), quote!())
            }
            Output::Struct(ty, _) => {
                let name = out_name("out");
                (quote!(, #name: &mut #ty), quote!())
            }
            Output::Scalar => (quote!(), quote!(-> f64)),
        };
        let must_use = match self.plan.output {
            Output::Scalar => quote!(#[must_use]),
            _ => TokenStream::new(),
        };
        let docs = self.plan.docs.iter();
        let name = ident(self.plan.name);
        let marker = index(marker);
        let item = quote! {
            #(#[doc = #docs])*
            // Spec numbers are printed exactly (round-trip), which may look like an
            // approximated constant or carry more digits than f64 holds.
            // The tangent takes the state and a direction: ten plain arguments in a fixed,
            // documented order read better than a struct.
            #[allow(
                clippy::approx_constant,
                clippy::excessive_precision,
                clippy::too_many_arguments,
                non_snake_case
            )]
            #must_use
            pub fn #name(#(#args),* #out_arg) #ret {
                __mbs_body!(#marker);
            }
        };
        Ok(Emitted { item, body })
    }
}

/// A constant of a generated function that has no literal (the checker rejects these first).
fn non_finite(e: crate::symbolic::NonFiniteLiteral) -> CodegenError {
    CodegenError::NonFinite {
        what: "a constant of a generated function".to_owned(),
        value: e.0,
    }
}
