//! The emitted parameter struct: one `f64` field per spec parameter (the spec values are the
//! `Default`; derived parameters follow their definitions unless overridden), and by-name
//! access for the runtime (`get`, `set`).

use mbs_spec::ParameterDefinition;
use proc_macro2::TokenStream;
use quote::quote;

use super::Context;
use super::literal::{ident, index, number, parameter_expr};
use crate::CodegenError;

/// The parameter struct and its impls.
///
/// Every parameter, literal or derived, is a field, so the evaluation functions read plain
/// fields. Derived fields follow their definitions (`update_derived`) unless they were set
/// explicitly with `set`, which overrides the definition from then on: `--set d_xB=0` turns a
/// damper off even though the spec defines `d_xB = sqrt(k_xB)`.
pub fn parameters(context: &Context<'_>) -> Result<TokenStream, CodegenError> {
    let model = context.model;
    let ty = &context.parameters_type;
    let mut fields = Vec::new();
    let mut defaults = Vec::new();
    let mut updates = Vec::new();
    let mut getters = Vec::new();
    let mut setters = Vec::new();
    let mut checks = Vec::new();
    let mut values = Vec::new();
    let mut derived_count = 0usize;
    for parameter in &model.parameters {
        let name = parameter.name.as_str();
        let field = ident(name);
        getters.push(quote!(#name => ::core::option::Option::Some(self.#field),));
        values.push(quote!((#name, self.#field),));
        match &parameter.definition {
            ParameterDefinition::Literal(value) => {
                let value_tokens = number(*value, &format!("parameter `{name}`"))?;
                let doc = format!(" `{name}`, spec value {value:?} (SI units).");
                fields.push(quote!(#[doc = #doc] pub #field: f64,));
                defaults.push(quote!(#field: #value_tokens,));
                setters.push(quote!(#name => self.#field = value,));
            }
            ParameterDefinition::Derived(expr) => {
                let body = parameter_expr(model, expr)?;
                let slot = index(derived_count);
                derived_count += 1;
                let doc = format!(
                    " `{name}`, derived (spec value {:?}, SI units); follows its definition \
                     unless set explicitly.",
                    parameter.value
                );
                fields.push(quote!(#[doc = #doc] pub #field: f64,));
                defaults.push(quote!(#field: 0.0,));
                updates.push(quote! {
                    if !self.overridden[#slot] {
                        self.#field = #body;
                    }
                });
                setters.push(quote! {
                    #name => {
                        self.#field = value;
                        self.overridden[#slot] = true;
                    }
                });
            }
        }
    }
    for constraint in model.sign_constraints() {
        let body = parameter_expr(model, &constraint.expr)?;
        let quantity = constraint.quantity.as_str();
        let rule = constraint.rule();
        let unit = constraint.unit.as_str();
        // The range's ends as comparisons that hold for a bad value (NaN always bad).
        let mut bad = quote!(value.is_nan());
        let what = format!("range of {}", constraint.quantity);
        if let Some(b) = constraint.range.min {
            let limit = number(b.value, &what)?;
            bad = if b.inclusive {
                quote!(#bad || value < #limit)
            } else {
                quote!(#bad || value <= #limit)
            };
        }
        if let Some(b) = constraint.range.max {
            let limit = number(b.value, &what)?;
            bad = if b.inclusive {
                quote!(#bad || value > #limit)
            } else {
                quote!(#bad || value >= #limit)
            };
        }
        checks.push(quote! {
            {
                let value: f64 = #body;
                if #bad {
                    return ::core::result::Result::Err(::mbs_runtime::ParameterProblem::Sign {
                        quantity: #quantity,
                        rule: #rule,
                        value,
                        unit: #unit,
                    });
                }
            }
        });
    }
    let unknown =
        quote!(return ::core::result::Result::Err(::mbs_runtime::ParameterError::Unknown));
    let get_body = if getters.is_empty() {
        quote!(let _ = name; ::core::option::Option::None)
    } else {
        quote!(match name { #(#getters)* _ => ::core::option::Option::None })
    };
    let set_body = if setters.is_empty() {
        quote!(let _ = value; #unknown)
    } else {
        quote! {
            let before = *self;
            match name {
                #(#setters)*
                _ => #unknown,
            }
            self.update_derived();
            if let ::core::result::Result::Err(problem) = self.validate(name) {
                *self = before;
                return ::core::result::Result::Err(::mbs_runtime::ParameterError::Invalid(problem));
            }
            ::core::result::Result::Ok(())
        }
    };
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name.as_str()).collect();
    let count = index(names.len());
    let derived_len = index(derived_count);
    let update_body = if updates.is_empty() {
        quote!()
    } else {
        quote!(#(#updates)*)
    };
    let struct_doc = format!(
        " Parameters of model `{}`, settable at run time; `Default` holds the spec values. \
         Derived parameters are fields too: they follow their definitions \
         ([`Self::update_derived`]) unless set explicitly with [`Self::try_set`].",
        model.name
    );
    Ok(quote! {
        #[doc = #struct_doc]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::cmp::PartialEq)]
        // Field names are the spec's parameter names, which follow the paper (`I_b`, `m_A`).
        #[allow(non_snake_case)]
        pub struct #ty {
            #(#fields)*
            /// Which derived parameters were set explicitly and no longer follow their definition.
            overridden: [bool; #derived_len],
        }

        impl ::core::default::Default for #ty {
            #[allow(clippy::approx_constant, clippy::excessive_precision)]
            fn default() -> Self {
                let mut parameters = #ty {
                    #(#defaults)*
                    overridden: [false; #derived_len],
                };
                parameters.update_derived();
                parameters
            }
        }

        #[allow(non_snake_case)]
        impl #ty {
            /// Names of all parameters (literal and derived), in spec order.
            pub const NAMES: [&'static str; #count] = [#(#names),*];

            /// Recompute the derived parameters that were not set explicitly from their
            /// definitions, in dependency order. Call it after assigning fields directly;
            /// [`Self::try_set`] does it for you.
            #[allow(clippy::approx_constant, clippy::excessive_precision)]
            pub fn update_derived(&mut self) {
                #update_body
            }

            /// The value of parameter `name`, `None` if there is none.
            #[must_use]
            pub fn get(&self, name: &str) -> ::core::option::Option<f64> {
                #get_body
            }

            /// Check the parameters after `changed` was set: every value finite (a derived one
            /// is reported as derived from `changed`), and every quantity whose sign physics
            /// fixes (masses positive; inertias, stiffness and damping not negative) right.
            ///
            /// # Errors
            /// What is wrong, by spec names, e.g. "the mass of body `cabin` must be positive,
            /// found -1 kg".
            #[allow(clippy::approx_constant, clippy::excessive_precision)]
            pub fn validate<'a>(&self, changed: &'a str) -> ::core::result::Result<(), ::mbs_runtime::ParameterProblem<'a>> {
                let values: [(&'static str, f64); #count] = [#(#values)*];
                for (name, value) in values {
                    if !value.is_finite() {
                        return ::core::result::Result::Err(if name == changed {
                            ::mbs_runtime::ParameterProblem::NotFinite
                        } else {
                            ::mbs_runtime::ParameterProblem::DerivedNotFinite { derived: name, changed, value }
                        });
                    }
                }
                #(#checks)*
                ::core::result::Result::Ok(())
            }

            /// Set parameter `name`. Derived parameters that depend on it follow; setting a
            /// derived parameter overrides its definition from then on. A value that
            /// [`Self::validate`] rejects leaves every parameter as it was. Core-only (no
            /// allocation); with `std`, `set` returns the same as a `ModelError`.
            ///
            /// # Errors
            /// [`::mbs_runtime::ParameterError::Unknown`] for an unknown name,
            /// [`::mbs_runtime::ParameterError::Invalid`] for a rejected value.
            pub fn try_set<'a>(&mut self, name: &'a str, value: f64) -> ::core::result::Result<(), ::mbs_runtime::ParameterError<'a>> {
                #set_body
            }
        }
    })
}

/// `set` with the run-time error type (`std` only: `ModelError` holds `String`s), inside
/// `::mbs_runtime::std_only!`.
pub fn std_parameters(context: &Context<'_>) -> TokenStream {
    let ty = &context.parameters_type;
    quote! {
        impl #ty {
            /// Set parameter `name`: [`Self::try_set`] with the error as a
            /// [`::mbs_runtime::ModelError`].
            ///
            /// # Errors
            /// [`::mbs_runtime::ModelError::UnknownParameter`] for an unknown name,
            /// [`::mbs_runtime::ModelError::InvalidParameter`] for a rejected value.
            pub fn set(&mut self, name: &str, value: f64) -> ::core::result::Result<(), ::mbs_runtime::ModelError> {
                self.try_set(name, value).map_err(|e| e.into_model_error(name, value))
            }
        }
    }
}

/// The prepared parameters: a copy of the parameters and the values of their parameter-only
/// subexpressions (`constants` of them, [`crate::eom::Equations::parameter_constants`]), which
/// every emitted evaluation reads instead of computing them again. Its fields are private and
/// it is made only from parameters, so the two cannot disagree: a changed parameter needs a
/// new prepared value (the run-time model does it in its setters).
pub fn prepared(context: &Context<'_>, constants: usize) -> TokenStream {
    let params = &context.parameters_type;
    let ty = &context.prepared_type;
    let model_ty = &context.type_ident;
    let h = index(constants);
    let doc = format!(
        " The parameters of model `{}` prepared for evaluation: a copy of a [`{params}`] and \
         its {constants} parameter-only subexpressions, computed once by \
         [`{model_ty}::parameter_constants`]. Made only from parameters ([`Self::new`], \
         `From`), never changed in place: after changing a parameter, prepare again (the \
         run-time model does it in its setters). Reads as the parameters (`Deref`).",
        context.model.name
    );
    let h_doc = format!(
        " `__h[i]`: the parameter-only subexpressions, in the order of \
         [`{model_ty}::parameter_constants`]."
    );
    quote! {
        #[doc = #doc]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::cmp::PartialEq)]
        pub struct #ty {
            /// The parameters. (Both fields start with `__`, which spec names cannot: the
            /// parameters' own fields, read through `Deref`, are never shadowed.)
            __parameters: #params,
            #[doc = #h_doc]
            __h: [f64; #h],
        }

        impl #ty {
            /// Prepare `parameters`: copy them and compute their parameter-only
            /// subexpressions.
            #[must_use]
            pub fn new(parameters: &#params) -> Self {
                let mut h = [0.0; #h];
                #model_ty::parameter_constants(parameters, &mut h);
                #ty { __parameters: *parameters, __h: h }
            }

            /// The parameters these were prepared from.
            #[must_use]
            pub fn parameters(&self) -> &#params {
                &self.__parameters
            }
        }

        impl ::core::default::Default for #ty {
            /// The spec's parameter values, prepared.
            fn default() -> Self {
                Self::new(&#params::default())
            }
        }

        impl ::core::convert::From<#params> for #ty {
            fn from(parameters: #params) -> Self {
                Self::new(&parameters)
            }
        }

        impl ::core::ops::Deref for #ty {
            type Target = #params;
            fn deref(&self) -> &#params {
                &self.__parameters
            }
        }
    }
}
