//! One emitted function: what it assigns (a plan), its CSE [`Program`], and its tokens.
//!
//! Exact zeros are not computed: every output buffer is zeroed first and only the structurally
//! non-zero entries are assigned. Symbols bind to the function's arguments (`p.m_b`, `y[3]`,
//! `yd[3]`, `ydd[3]`, `u[0]`, `t`); derived parameters to locals computed at the top from the
//! literal ones. Arguments the body does not read get a leading underscore.

use std::cell::RefCell;
use std::collections::BTreeSet;

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::Context;
use super::literal::{derived_method, ident, index};
use crate::CodegenError;
use crate::eom::{Equations, Role};
use crate::symbolic::{ExprId, OpCounts, Program};

/// An argument of an emitted function, in the fixed order they appear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Arg {
    /// `p: &XParameters`
    Parameters,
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
}

impl Arg {
    fn name(self) -> &'static str {
        match self {
            Arg::Parameters => "p",
            Arg::Coordinates => "y",
            Arg::Velocities => "yd",
            Arg::Accelerations => "ydd",
            Arg::Inputs => "u",
            Arg::Time => "t",
        }
    }

    fn of(role: Role) -> Arg {
        match role {
            Role::Parameter(_) => Arg::Parameters,
            Role::Coordinate(_) => Arg::Coordinates,
            Role::Velocity(_) => Arg::Velocities,
            Role::Acceleration(_) => Arg::Accelerations,
            Role::Input(_) => Arg::Inputs,
            Role::Time => Arg::Time,
        }
    }

    /// How the argument is documented.
    pub fn doc(self) -> &'static str {
        match self {
            Arg::Parameters => "`p`: the parameters",
            Arg::Coordinates => "`y`: open-loop coordinates `y^b` (m, rad)",
            Arg::Velocities => "`yd`: velocities `ẏ^b` (m/s, rad/s)",
            Arg::Accelerations => "`ydd`: accelerations `ÿ^b` (m/s², rad/s²)",
            Arg::Inputs => "`u`: inputs (N, N m)",
            Arg::Time => "`t`: time (s)",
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
    /// `out: &mut <Type>` for a generated struct with a `ZERO` constant.
    Struct(proc_macro2::Ident),
    /// Returns one `f64`.
    Scalar,
}

/// One assignment `target = expr`, with the spec elements it comes from.
#[derive(Clone, Debug)]
pub struct Assignment {
    /// The value.
    pub expr: ExprId,
    /// Where it goes, e.g. `m[0][1]`.
    pub target: TokenStream,
    /// A comment naming the spec elements, for the formatted source.
    pub comment: Option<String>,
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
    /// Statements after the assignments (the mirrored half of a symmetric matrix).
    pub epilogue: Vec<TokenStream>,
}

/// A plan with its CSE program over the non-zero assignments.
#[derive(Debug)]
pub struct Compiled {
    /// The plan.
    pub plan: Plan,
    program: Program,
    nonzero: Vec<usize>,
}

/// Op counts before and after CSE.
pub type Counts = (OpCounts, OpCounts);

impl Compiled {
    /// Build the CSE program of `plan`.
    pub fn new(equations: &Equations, plan: Plan) -> Self {
        let arena = &equations.arena;
        let nonzero: Vec<usize> = (0..plan.assignments.len())
            .filter(|&i| !arena.is_zero(plan.assignments[i].expr))
            .collect();
        let exprs: Vec<ExprId> = nonzero.iter().map(|&i| plan.assignments[i].expr).collect();
        let program = Program::new(arena, &exprs);
        Compiled {
            plan,
            program,
            nonzero,
        }
    }

    /// Operation counts before and after CSE.
    pub fn counts(&self) -> Counts {
        (self.program.op_counts_before(), self.program.op_counts_after())
    }

    /// The function's tokens; with `comments`, comment markers for the formatted source.
    pub fn tokens(
        &self,
        equations: &Equations,
        context: &Context<'_>,
        comments: Option<&Comments>,
    ) -> Result<TokenStream, CodegenError> {
        let used: RefCell<BTreeSet<Role>> = RefCell::new(BTreeSet::new());
        let bind = |s| {
            let Some(role) = equations.symbols.role(s) else {
                return quote!(compile_error!("unknown symbol"));
            };
            used.borrow_mut().insert(role);
            match role {
                Role::Parameter(i) => {
                    let parameter = &context.model.parameters[i];
                    if context.is_derived(i) {
                        let local = format_ident!("param_{}", parameter.name);
                        quote!(#local)
                    } else {
                        let field = ident(&parameter.name);
                        quote!(p.#field)
                    }
                }
                Role::Coordinate(i) => {
                    let i = index(i);
                    quote!(y[#i])
                }
                Role::Velocity(i) => {
                    let i = index(i);
                    quote!(yd[#i])
                }
                Role::Acceleration(i) => {
                    let i = index(i);
                    quote!(ydd[#i])
                }
                Role::Input(i) => {
                    let i = index(i);
                    quote!(u[#i])
                }
                Role::Time => quote!(t),
            }
        };
        let assign = |k: usize, value: TokenStream| {
            let assignment = &self.plan.assignments[self.nonzero[k]];
            let target = &assignment.target;
            let comment = match (&assignment.comment, comments) {
                (Some(text), Some(comments)) => comments.marker(text),
                _ => TokenStream::new(),
            };
            quote!(#comment #target = #value;)
        };
        let body = self.program.to_tokens(&equations.arena, &bind, &assign);
        let used = used.into_inner();

        // Derived parameters the body reads, computed first.
        let mut prologue = TokenStream::new();
        for role in &used {
            if let Role::Parameter(i) = role
                && context.is_derived(*i)
            {
                let name = &context.model.parameters[*i].name;
                let local = format_ident!("param_{name}");
                let method = derived_method(name);
                prologue.extend(quote!(let #local = p.#method();));
            }
        }
        let needs_p = !prologue.is_empty() || used.iter().any(|r| Arg::of(*r) == Arg::Parameters);
        let used_args: BTreeSet<Arg> = used.iter().map(|r| Arg::of(*r)).collect();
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
        let args = self.plan.args.iter().map(|&arg| {
            let used = if arg == Arg::Parameters {
                needs_p
            } else {
                used_args.contains(&arg)
            };
            let name = if used {
                ident(arg.name())
            } else {
                format_ident!("_{}", arg.name())
            };
            match arg {
                Arg::Parameters => quote!(#name: &#params),
                Arg::Coordinates | Arg::Velocities | Arg::Accelerations => {
                    quote!(#name: &[f64; #n])
                }
                Arg::Inputs => quote!(#name: &[f64; #nu]),
                Arg::Time => quote!(#name: f64),
            }
        });
        let (out_arg, ret, zero, result) = match &self.plan.output {
            Output::Vector(name, len) => {
                let name = ident(name);
                let len = index(*len);
                (
                    quote!(, #name: &mut [f64; #len]),
                    quote!(),
                    quote!(*#name = [0.0; #len];),
                    quote!(),
                )
            }
            Output::Matrix(name, rows, cols) => {
                let name = ident(name);
                let (rows, cols) = (index(*rows), index(*cols));
                (
                    quote!(, #name: &mut [[f64; #cols]; #rows]),
                    quote!(),
                    quote!(*#name = [[0.0; #cols]; #rows];),
                    quote!(),
                )
            }
            Output::Struct(ty) => (
                quote!(, out: &mut #ty),
                quote!(),
                quote!(*out = #ty::ZERO;),
                quote!(),
            ),
            Output::Scalar => (
                quote!(),
                quote!(-> f64),
                quote!(let mut value = [0.0_f64];),
                quote!(value[0]),
            ),
        };
        let must_use = match self.plan.output {
            Output::Scalar => quote!(#[must_use]),
            _ => TokenStream::new(),
        };
        let docs = self.plan.docs.iter();
        let name = ident(self.plan.name);
        let epilogue = &self.plan.epilogue;
        let cse_comment = match comments {
            Some(comments) if !self.nonzero.is_empty() => {
                comments.marker("common subexpressions, then the structurally non-zero entries")
            }
            _ => TokenStream::new(),
        };
        Ok(quote! {
            #(#[doc = #docs])*
            // Spec numbers are printed exactly (round-trip), which may look like an
            // approximated constant or carry more digits than f64 holds.
            // Derived parameters are locals named after the spec (`param_I_A`).
            #[allow(clippy::approx_constant, clippy::excessive_precision, non_snake_case)]
            #must_use
            pub fn #name(#(#args),* #out_arg) #ret {
                #zero
                #prologue
                #cse_comment
                #body
                #(#epilogue)*
                #result
            }
        })
    }
}

/// The comments of one formatted source. Each becomes a short `__mbs_comment!(i);` statement
/// (short, so the formatter never breaks it) that [`super::format`] replaces by `// text`.
#[derive(Debug, Default)]
pub struct Comments(RefCell<Vec<String>>);

impl Comments {
    /// A marker statement for `text`.
    pub fn marker(&self, text: &str) -> TokenStream {
        let mut texts = self.0.borrow_mut();
        let i = index(texts.len());
        texts.push(text.replace('\n', " "));
        quote!(__mbs_comment!(#i);)
    }

    /// The text of marker `i`.
    pub fn get(&self, i: usize) -> Option<String> {
        self.0.borrow().get(i).cloned()
    }
}
