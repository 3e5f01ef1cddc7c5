//! Emission of the generated Rust for one model: the parameter struct, the result structs, the
//! fixed-size associated functions on the user's type (each one CSE program), and the run-time
//! model implementing `mbs_runtime::Multibody`.
//!
//! There is one emission path, the formatted source (for `mbs emit`, the `Builder`, the golden
//! files and, lexed, the derive macro's tokens: [`GeneratedCode::tokens`]). Its skeleton (the
//! structs, impls, signatures, docs, attributes and the `mbs_runtime::Multibody` impl) is built
//! with `quote!` and formatted with `prettyplease`; each function body there is a short
//! `__mbs_body!(i);` statement, replaced line for line by the `i`-th body, which the text
//! emitter of [`crate::symbolic::Program`] writes directly as formatted source, with `//`
//! comments naming the spec element each entry comes from. The bodies are most of the code
//! (hundreds of thousands of straight-line statements for large models), and tokens, `syn`
//! and `prettyplease` are far slower on them than writing the text.

pub mod functions;
pub mod literal;
pub mod parameters;
pub mod plans;
pub mod runtime;

use mbs_spec::Model;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::CodegenError;
use crate::eom::{Equations, JacobianMode};
use crate::symbolic::OpCounts;
use functions::{Compiled, Emitted};
use literal::{index, number};

/// Generated code for one model.
#[derive(Clone, Debug)]
pub struct GeneratedCode {
    /// The formatted source with the `// @generated` header and comments.
    pub source: String,
    /// Per emitted function: operation counts before and after CSE and formatted line count.
    pub functions: Vec<FunctionStats>,
}

impl GeneratedCode {
    /// The items as tokens (what the derive macro expands to): the source, lexed (its `//`
    /// comments vanish, its `///` docs become `#[doc]` attributes). Computed on each call;
    /// nothing else needs the tokens.
    ///
    /// # Errors
    /// [`CodegenError::Internal`] if the source does not lex (a bug in the generator).
    pub fn tokens(&self) -> Result<TokenStream, CodegenError> {
        self.source.parse().map_err(|e: proc_macro2::LexError| {
            CodegenError::Internal(format!("the generated source does not lex: {e}"))
        })
    }
}

/// Indentation of the emitted function bodies: inside `impl Type { pub fn f(…) { … } }`.
const BODY_INDENT: &str = "        ";

/// Statistics of one emitted function.
#[derive(Clone, Debug, PartialEq)]
pub struct FunctionStats {
    /// The function's name, e.g. `mass_matrix`.
    pub name: String,
    /// Operations of the expressions as derived (trees, no sharing).
    pub before: OpCounts,
    /// Operations after common-subexpression elimination.
    pub after: OpCounts,
    /// Lines of the formatted function.
    pub lines: usize,
    /// Entries its plan lists (assignments and mirrored copies); structural zeros left to
    /// the bulk zeroing of a mostly zero output are not listed, so this is the size of the
    /// non-zero part of a sparse output.
    pub planned: usize,
}

/// Names and sizes shared by the emitters.
#[derive(Debug)]
pub struct Context<'m> {
    /// The model.
    pub model: &'m Model,
    /// The user's type, e.g. `Pts2d`.
    pub type_ident: Ident,
    /// `Pts2dParameters`
    pub parameters_type: Ident,
    /// `Pts2dPreparedParameters`
    pub prepared_type: Ident,
    /// `Pts2dEvaluation`
    pub evaluation_type: Ident,
    /// `Pts2dResidualJacobians`
    pub jacobians_type: Ident,
    /// `Pts2dModel`
    pub model_type: Ident,
    /// `f^b` as a literal.
    pub n: Literal,
    /// `q` as a literal.
    pub nc: Literal,
    /// Number of inputs as a literal.
    pub nu: Literal,
    /// Number of output components as a literal.
    pub no: Literal,
    /// How the residual Jacobians are emitted.
    pub jacobian_mode: JacobianMode,
}

/// Generate the code of `model` for the user's type `type_name` (e.g. `Pts2d`).
pub fn generate(model: &Model, type_name: &str) -> Result<GeneratedCode, CodegenError> {
    generate_with(model, type_name, None)
}

/// [`generate`] with the residual Jacobians emitted as `mode` says (`None`: the default,
/// [`JacobianMode::ByTangents`]).
pub fn generate_with(
    model: &Model,
    type_name: &str,
    mode: Option<JacobianMode>,
) -> Result<GeneratedCode, CodegenError> {
    let equations = Equations::derive_with(model, mode)?;
    generate_from(model, &equations, type_name)
}

/// Generate from an existing derivation.
pub fn generate_from(
    model: &Model,
    equations: &Equations,
    type_name: &str,
) -> Result<GeneratedCode, CodegenError> {
    let type_ident: Ident = syn::parse_str(type_name)
        .map_err(|_| CodegenError::InvalidTypeName(type_name.to_owned()))?;
    let context = Context {
        model,
        parameters_type: format_ident!("{type_ident}Parameters"),
        prepared_type: format_ident!("{type_ident}PreparedParameters"),
        evaluation_type: format_ident!("{type_ident}Evaluation"),
        jacobians_type: format_ident!("{type_ident}ResidualJacobians"),
        model_type: format_ident!("{type_ident}Model"),
        type_ident,
        n: index(model.open_dofs()),
        nc: index(model.constraint_count()),
        nu: index(model.inputs.len()),
        no: index(model.output_components()),
        jacobian_mode: equations.jacobian_mode,
    };
    let compiled: Vec<Compiled> = plans::plans(equations, &context)
        .into_iter()
        .map(|plan| Compiled::new(equations, plan))
        .collect();

    let emitted = compiled
        .iter()
        .enumerate()
        .map(|(i, f)| f.emit(equations, &context, i, BODY_INDENT))
        .collect::<Result<Vec<_>, _>>()?;
    let (skeleton, std_items) = items(equations, &context, &emitted)?;
    let mut source = header(model);
    format_into(&mut source, skeleton, &emitted)?;
    std_only_into(&mut source, std_items, &emitted)?;

    // Line counts from the formatted source: from `pub fn name(` to the closing brace at the
    // same indentation.
    let lines: Vec<&str> = source.lines().collect();
    let functions = compiled
        .iter()
        .map(|function| {
            let name = function.plan.name;
            let start = format!("    pub fn {name}(");
            let count = lines
                .iter()
                .position(|l| l.starts_with(&start))
                .map_or(0, |i| {
                    lines[i..]
                        .iter()
                        .position(|l| *l == "    }")
                        .map_or(0, |n| n + 1)
                });
            let (before, after) = function.counts();
            FunctionStats {
                name: name.to_owned(),
                before,
                after,
                lines: count,
                planned: function.plan.assignments.len() + function.plan.epilogue.len(),
            }
        })
        .collect();
    Ok(GeneratedCode { source, functions })
}

/// The skeleton: every item, the function bodies as `__mbs_body!(i);` markers; then the items
/// that need `std` (see [`std_only_into`]).
fn items(
    equations: &Equations,
    context: &Context<'_>,
    emitted: &[Emitted],
) -> Result<(TokenStream, TokenStream), CodegenError> {
    let parameters = parameters::parameters(context)?;
    let prepared = parameters::prepared(context, equations.parameter_constants.len());
    let std_parameters = parameters::std_parameters(context);
    let results = runtime::result_structs(context);
    let (model_impl, std_model_impl) = runtime::model_impl(context);
    let consts = constants(context)?;
    let functions = emitted.iter().map(|f| &f.item);
    let by_tangents = match equations.jacobian_mode {
        JacobianMode::Symbolic | JacobianMode::Omitted => TokenStream::new(),
        JacobianMode::ByTangents => jacobians_by_tangents(context),
    };
    let ty = &context.type_ident;
    Ok((
        quote! {
            #parameters
            #prepared
            #results
            impl #ty {
                #consts
                #(#functions)*
                #by_tangents
            }
            #model_impl
        },
        quote! {
            #std_parameters
            #std_model_impl
        },
    ))
}

/// Append the items that need `std` (the `Multibody` impl, `…Parameters::set`), formatted as
/// [`format_into`] does, inside `::mbs_runtime::std_only! { … }`: that macro keeps them when
/// mbs-runtime is built with its `std` feature and drops them without it, so one generated
/// source serves a std and a `#![no_std]` crate. (A `#[cfg(feature = "std")]` here would test
/// the user crate's features, not mbs-runtime's.)
fn std_only_into(
    out: &mut String,
    std_items: TokenStream,
    emitted: &[Emitted],
) -> Result<(), CodegenError> {
    let mut inner = String::new();
    format_into(&mut inner, std_items, emitted)?;
    out.push_str(
        "// The items below need `std`: `::mbs_runtime::std_only!` keeps them when mbs-runtime\n\
         // has its `std` feature (the default) and drops them in a `#![no_std]` build.\n\
         ::mbs_runtime::std_only! {\n",
    );
    for line in inner.lines() {
        if !line.is_empty() {
            out.push_str("    ");
            out.push_str(line);
        }
        out.push('\n');
    }
    out.push_str("}\n");
    Ok(())
}

/// `residual_jacobians` for [`JacobianMode::ByTangents`]: one call of the emitted
/// `residual_tangent` per Jacobian column, with a unit direction. Exact, and no larger than the
/// residual itself; each column costs about one residual evaluation.
fn jacobians_by_tangents(context: &Context<'_>) -> TokenStream {
    let (n, nu) = (&context.n, &context.nu);
    let params = &context.prepared_type;
    let jacobians = &context.jacobians_type;
    let doc = format!(
        " Jacobians of the residual `r = M^b ÿ^b + k^b − q^b` with respect to `y^b`, `ẏ^b` \
         and `u`, into `out` (see [`{jacobians}`]), column by column from \
         [`Self::residual_tangent`] with unit directions (exact forward-mode derivatives)."
    );
    // Without inputs there is no `∂r/∂u` column (and `0..0` would be an empty-range lint).
    let input_columns = if context.model.inputs.is_empty() {
        TokenStream::new()
    } else {
        quote! {
            for j in 0..#nu {
                let mut direction = [0.0; #nu];
                if let ::core::option::Option::Some(d) = direction.get_mut(j) {
                    *d = 1.0;
                }
                Self::residual_tangent(p, y, yd, ydd, u, t, &zero, &zero, &direction, &mut column);
                set_column(&mut out.d_inputs, j, &column);
            }
        }
    };
    quote! {
        #[doc = #doc]
        /// Arguments, in order: `p`: the prepared parameters, `y`: open-loop coordinates `y^b` (m, rad),
        /// `yd`: velocities `ẏ^b` (m/s, rad/s), `ydd`: accelerations `ÿ^b` (m/s², rad/s²),
        /// `u`: inputs (N, N m), `t`: time (s), `out`.
        pub fn residual_jacobians(
            p: &#params,
            y: &[f64; #n],
            yd: &[f64; #n],
            ydd: &[f64; #n],
            u: &[f64; #nu],
            t: f64,
            out: &mut #jacobians,
        ) {
            // Column `j` of a row-major matrix from a tangent; `get_mut` keeps it panic-free.
            fn set_column<const R: usize, const C: usize>(
                matrix: &mut [[f64; C]; R],
                j: usize,
                column: &[f64; R],
            ) {
                for (row, &value) in matrix.iter_mut().zip(column.iter()) {
                    if let ::core::option::Option::Some(entry) = row.get_mut(j) {
                        *entry = value;
                    }
                }
            }
            let zero = [0.0; #n];
            let zero_inputs = [0.0; #nu];
            let mut column = [0.0; #n];
            for j in 0..#n {
                let mut direction = [0.0; #n];
                if let ::core::option::Option::Some(d) = direction.get_mut(j) {
                    *d = 1.0;
                }
                Self::residual_tangent(p, y, yd, ydd, u, t, &direction, &zero, &zero_inputs, &mut column);
                set_column(&mut out.d_coordinates, j, &column);
                Self::residual_tangent(p, y, yd, ydd, u, t, &zero, &direction, &zero_inputs, &mut column);
                set_column(&mut out.d_velocities, j, &column);
            }
            #input_columns
        }
    }
}

fn constants(context: &Context<'_>) -> Result<TokenStream, CodegenError> {
    let model = context.model;
    let (n, nc, nu, no) = (&context.n, &context.nc, &context.nu, &context.no);
    let f = index(model.minimal_dofs());
    let coordinate_names = model.coordinates.iter().map(|c| c.name.as_str());
    let coordinate_units = model.coordinates.iter().map(|c| match c.kind {
        mbs_spec::CoordinateKind::Translational => "m",
        mbs_spec::CoordinateKind::Rotational => "rad",
    });
    let input_names = model.inputs.iter().map(|u| u.name.as_str());
    let equations_names = crate::eom::output_component_names(model);
    let (constraint_names, constraint_components): (Vec<&str>, Vec<&str>) =
        model.constraint_names().into_iter().unzip();
    let minimal = model.coordinates.iter().map(|c| c.minimal);
    let reference = model
        .coordinates
        .iter()
        .map(|c| number(c.reference, &format!("reference of `{}`", c.name)))
        .collect::<Result<Vec<_>, _>>()?;
    let name = &model.name;
    Ok(quote! {
        /// The spec model's name.
        pub const MODEL_NAME: &'static str = #name;
        /// `f^b`: open-loop coordinates `y^b`.
        pub const OPEN_COORDINATES: usize = #n;
        /// `f`: minimal coordinates.
        pub const MINIMAL_COORDINATES: usize = #f;
        /// `q`: scalar closing conditions.
        pub const CONSTRAINTS: usize = #nc;
        /// Number of inputs `u`.
        pub const INPUTS: usize = #nu;
        /// Number of scalar output components.
        pub const OUTPUTS: usize = #no;
        /// Names of the open-loop coordinates, in `y^b` order.
        pub const COORDINATE_NAMES: [&'static str; #n] = [#(#coordinate_names),*];
        /// Units of the open-loop coordinates, in `y^b` order: `m` (translational), `rad`.
        pub const COORDINATE_UNITS: [&'static str; #n] = [#(#coordinate_units),*];
        /// Names of the inputs, in `u` order.
        pub const INPUT_NAMES: [&'static str; #nu] = [#(#input_names),*];
        /// Names of the output components, e.g. `a_cabin_x`.
        pub const OUTPUT_NAMES: [&'static str; #no] = [#(#equations_names),*];
        /// Per closing condition, in `c` order: the closure it belongs to.
        pub const CONSTRAINT_NAMES: [&'static str; #nc] = [#(#constraint_names),*];
        /// Per closing condition: the component it constrains (`x`, `z`, `rotation about y`).
        pub const CONSTRAINT_COMPONENTS: [&'static str; #nc] = [#(#constraint_components),*];
        /// For each open-loop coordinate, whether it is minimal (independent).
        pub const MINIMAL: [bool; #n] = [#(#minimal),*];
        /// The reference configuration `y^b` (m, rad).
        #[allow(clippy::approx_constant, clippy::excessive_precision)]
        pub const REFERENCE_COORDINATES: [f64; #n] = [#(#reference),*];
    })
}

fn header(model: &Model) -> String {
    let dimension = match model.dimension {
        mbs_spec::Dimension::Planar => "planar",
        mbs_spec::Dimension::Spatial => "spatial",
    };
    format!(
        "// @generated by mbs-codegen from spec model `{}`. Do not edit: regenerate with\n\
         // `mbs emit`, `mbs_codegen::Builder` or `#[derive(Multibody)]`.\n\
         // {dimension}: f^b = {} open-loop coordinates, q = {} closing conditions, f = {}, \
         {} inputs, {} output components.\n\n",
        model.name,
        model.open_dofs(),
        model.constraint_count(),
        model.minimal_dofs(),
        model.inputs.len(),
        model.output_components(),
    )
}

/// Format the skeleton with prettyplease into `out`, replacing each `__mbs_body!(i);` marker
/// line by the `i`-th body (re-indented to the marker's indentation if that differs from the
/// one the body was written with, eight spaces).
pub fn format_into(
    out: &mut String,
    skeleton: TokenStream,
    emitted: &[Emitted],
) -> Result<(), CodegenError> {
    let file: syn::File = syn::parse2(skeleton)?;
    let pretty = prettyplease::unparse(&file);
    out.reserve(pretty.len() + emitted.iter().map(|e| e.body.len()).sum::<usize>());
    for line in pretty.lines() {
        let trimmed = line.trim_start();
        let body = (trimmed.strip_prefix("__mbs_body!("))
            .and_then(|rest| rest.strip_suffix(");"))
            .and_then(|i| i.parse::<usize>().ok())
            .and_then(|i| emitted.get(i));
        match body {
            Some(emitted) => {
                let indent = &line[..line.len() - trimmed.len()];
                if indent == BODY_INDENT {
                    out.push_str(&emitted.body);
                } else {
                    for body_line in emitted.body.lines() {
                        out.push_str(indent);
                        out.push_str(body_line.strip_prefix(BODY_INDENT).unwrap_or(body_line));
                        out.push('\n');
                    }
                }
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    Ok(())
}
