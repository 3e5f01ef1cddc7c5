//! Emission of the generated Rust for one model: the parameter struct, the result structs, the
//! fixed-size associated functions on the user's type (each one CSE program), and the run-time
//! model implementing `mbs_runtime::Multibody`.
//!
//! The token stream (for the derive macro) carries no comments; the formatted source (for
//! `mbs emit`, the `Builder` and the golden files) is `prettyplease` output with a
//! `// @generated` header and `//` comments naming the spec element each entry comes from.
//! Those comments travel through the formatter as short `__mbs_comment!(i);` statements, which
//! are replaced line by line afterwards by the `i`-th comment text.

pub mod functions;
pub mod literal;
pub mod parameters;
pub mod plans;
pub mod runtime;

use mbs_spec::{Model, ParameterDefinition};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::CodegenError;
use crate::eom::Equations;
use crate::symbolic::OpCounts;
use functions::{Comments, Compiled};
use literal::{index, number};

/// Generated code for one model.
#[derive(Clone, Debug)]
pub struct GeneratedCode {
    /// The items, without comments (what the derive macro expands to).
    pub tokens: TokenStream,
    /// The formatted source with the `// @generated` header and comments.
    pub source: String,
    /// Per emitted function: operation counts before and after CSE and formatted line count.
    pub functions: Vec<FunctionStats>,
}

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
}

impl Context<'_> {
    /// Whether parameter `i` is derived.
    pub fn is_derived(&self, i: usize) -> bool {
        matches!(
            self.model.parameters[i].definition,
            ParameterDefinition::Derived(_)
        )
    }
}

/// Generate the code of `model` for the user's type `type_name` (e.g. `Pts2d`).
pub fn generate(model: &Model, type_name: &str) -> Result<GeneratedCode, CodegenError> {
    let equations = Equations::derive(model)?;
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
        evaluation_type: format_ident!("{type_ident}Evaluation"),
        jacobians_type: format_ident!("{type_ident}ResidualJacobians"),
        model_type: format_ident!("{type_ident}Model"),
        type_ident,
        n: index(model.open_dofs()),
        nc: index(model.constraint_count()),
        nu: index(model.inputs.len()),
        no: index(model.output_components()),
    };
    let compiled: Vec<Compiled> = plans::plans(equations, &context)
        .into_iter()
        .map(|plan| Compiled::new(equations, plan))
        .collect();

    let plain = items(equations, &context, &compiled, None)?;
    let comments = Comments::default();
    let annotated = items(equations, &context, &compiled, Some(&comments))?;
    let source = format!("{}{}", header(model), format(annotated, &comments)?);

    let ty = &context.type_ident;
    let mut functions = Vec::with_capacity(compiled.len());
    for function in &compiled {
        let tokens = function.tokens(equations, &context, None)?;
        let formatted = format(quote!(impl #ty { #tokens }), &Comments::default())?;
        let lines = formatted.lines().count().saturating_sub(2);
        let (before, after) = function.counts();
        functions.push(FunctionStats {
            name: function.plan.name.to_owned(),
            before,
            after,
            lines,
        });
    }
    Ok(GeneratedCode {
        tokens: plain,
        source,
        functions,
    })
}

fn items(
    equations: &Equations,
    context: &Context<'_>,
    compiled: &[Compiled],
    comments: Option<&Comments>,
) -> Result<TokenStream, CodegenError> {
    let parameters = parameters::parameters(context)?;
    let results = runtime::result_structs(context);
    let model_impl = runtime::model_impl(context);
    let consts = constants(context)?;
    let functions = compiled
        .iter()
        .map(|f| f.tokens(equations, context, comments))
        .collect::<Result<Vec<_>, _>>()?;
    let ty = &context.type_ident;
    Ok(quote! {
        #parameters
        #results
        impl #ty {
            #consts
            #(#functions)*
        }
        #model_impl
    })
}

fn constants(context: &Context<'_>) -> Result<TokenStream, CodegenError> {
    let model = context.model;
    let (n, nc, nu, no) = (&context.n, &context.nc, &context.nu, &context.no);
    let f = index(model.minimal_dofs());
    let coordinate_names = model.coordinates.iter().map(|c| c.name.as_str());
    let input_names = model.inputs.iter().map(|u| u.name.as_str());
    let equations_names = crate::eom::output_component_names(model);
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
        /// Names of the inputs, in `u` order.
        pub const INPUT_NAMES: [&'static str; #nu] = [#(#input_names),*];
        /// Names of the output components, e.g. `a_cabin_x`.
        pub const OUTPUT_NAMES: [&'static str; #no] = [#(#equations_names),*];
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

/// Format items with prettyplease and turn comment markers into `//` lines.
pub fn format(tokens: TokenStream, comments: &Comments) -> Result<String, CodegenError> {
    let file: syn::File = syn::parse2(tokens)?;
    let pretty = prettyplease::unparse(&file);
    let mut out = String::with_capacity(pretty.len());
    for line in pretty.lines() {
        let trimmed = line.trim_start();
        let text = (trimmed.strip_prefix("__mbs_comment!("))
            .and_then(|rest| rest.strip_suffix(");"))
            .and_then(|i| i.parse::<usize>().ok())
            .and_then(|i| comments.get(i));
        if let Some(text) = text {
            let indent = &line[..line.len() - trimmed.len()];
            out.push_str(indent);
            out.push_str("// ");
            out.push_str(&text);
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    Ok(out)
}
