//! The emitted parameter struct: one `f64` field per literal spec parameter (its spec value is
//! the `Default`), a method per derived parameter computing it from the fields, and by-name
//! access for the runtime (`get`, `set`).

use mbs_spec::ParameterDefinition;
use proc_macro2::TokenStream;
use quote::quote;

use super::Context;
use super::literal::{derived_method, ident, index, number, parameter_expr};
use crate::CodegenError;

/// The parameter struct and its impls.
pub fn parameters(context: &Context<'_>) -> Result<TokenStream, CodegenError> {
    let model = context.model;
    let ty = &context.parameters_type;
    let mut fields = Vec::new();
    let mut defaults = Vec::new();
    let mut derived = Vec::new();
    let mut getters = Vec::new();
    let mut setters = Vec::new();
    for parameter in &model.parameters {
        let name = parameter.name.as_str();
        match &parameter.definition {
            ParameterDefinition::Literal(value) => {
                let field = ident(name);
                let value_tokens = number(*value, &format!("parameter `{name}`"))?;
                let doc = format!(" `{name}`, spec value {value:?} (SI units).");
                fields.push(quote!(#[doc = #doc] pub #field: f64,));
                defaults.push(quote!(#field: #value_tokens,));
                getters.push(quote!(#name => Some(self.#field),));
                setters.push(quote!(#name => { self.#field = value; Ok(()) }));
            }
            ParameterDefinition::Derived(expr) => {
                let method = derived_method(name);
                let body = parameter_expr(model, expr)?;
                let doc = format!(
                    " Derived parameter `{name}`, computed from the literal ones \
                     (spec value {:?}).",
                    parameter.value
                );
                derived.push(quote! {
                    #[doc = #doc]
                    #[must_use]
                    #[allow(clippy::approx_constant, clippy::excessive_precision)]
                    pub fn #method(&self) -> f64 {
                        #body
                    }
                });
                getters.push(quote!(#name => Some(self.#method()),));
                setters.push(quote! {
                    #name => Err(::mbs_runtime::ModelError::DerivedParameter {
                        name: ::core::convert::From::from(name),
                    }),
                });
            }
        }
    }
    let unknown = quote! {
        Err(::mbs_runtime::ModelError::UnknownParameter {
            name: ::core::convert::From::from(name),
        })
    };
    let get_body = if getters.is_empty() {
        quote!(let _ = name; None)
    } else {
        quote!(match name { #(#getters)* _ => None })
    };
    let has_literal = !defaults.is_empty();
    let set_body = match (setters.is_empty(), has_literal) {
        (true, _) => quote!(let _ = value; #unknown),
        (false, true) => quote!(match name { #(#setters)* _ => #unknown }),
        (false, false) => quote!(let _ = value; match name { #(#setters)* _ => #unknown }),
    };
    let names: Vec<&str> = model.parameters.iter().map(|p| p.name.as_str()).collect();
    let count = index(names.len());
    let struct_doc = format!(
        " Parameters of model `{}`: the literal spec parameters, settable at run time; \
         `Default` holds the spec values.",
        model.name
    );
    Ok(quote! {
        #[doc = #struct_doc]
        #[derive(Clone, Copy, Debug, PartialEq)]
        // Field names are the spec's parameter names, which follow the paper (`I_b`, `m_A`).
        #[allow(non_snake_case)]
        pub struct #ty {
            #(#fields)*
        }

        impl ::core::default::Default for #ty {
            #[allow(clippy::approx_constant, clippy::excessive_precision)]
            fn default() -> Self {
                #ty { #(#defaults)* }
            }
        }

        #[allow(non_snake_case)]
        impl #ty {
            /// Names of all parameters (literal and derived), in spec order.
            pub const NAMES: [&'static str; #count] = [#(#names),*];

            #(#derived)*

            /// The value of parameter `name` (literal or derived), `None` if there is none.
            #[must_use]
            pub fn get(&self, name: &str) -> Option<f64> {
                #get_body
            }

            /// Set literal parameter `name`; derived parameters follow automatically.
            ///
            /// # Errors
            /// [`::mbs_runtime::ModelError::UnknownParameter`] for an unknown name,
            /// [`::mbs_runtime::ModelError::DerivedParameter`] for a derived one.
            pub fn set(&mut self, name: &str, value: f64) -> Result<(), ::mbs_runtime::ModelError> {
                #set_body
            }
        }
    })
}
