//! The `#[mbs(spec = "…", jacobians = "…")]` attribute: parsed with spans so that mistakes
//! point at the source.

use mbs_codegen::JacobianMode;
use syn::{DeriveInput, LitStr};

/// What the attribute says.
pub struct Attribute {
    /// The spec path literal, relative to `CARGO_MANIFEST_DIR`.
    pub spec: LitStr,
    /// How to emit the residual Jacobians (`None`: the default, `"tangents"`).
    pub jacobians: Option<JacobianMode>,
}

/// Read the `mbs` attribute of `input`, collecting every problem.
pub fn parse(input: &DeriveInput) -> syn::Result<Attribute> {
    let mut spec: Option<LitStr> = None;
    let mut jacobians: Option<JacobianMode> = None;
    let mut errors: Option<syn::Error> = None;
    let mut push = |error: syn::Error| match &mut errors {
        Some(all) => all.combine(error),
        None => errors = Some(error),
    };
    for attr in input.attrs.iter().filter(|a| a.path().is_ident("mbs")) {
        let result = attr.parse_nested_meta(|meta| {
            if meta.path.is_ident("spec") {
                let value: LitStr = meta.value()?.parse()?;
                if spec.is_some() {
                    return Err(syn::Error::new(value.span(), "`spec` is given twice"));
                }
                spec = Some(value);
                Ok(())
            } else if meta.path.is_ident("jacobians") {
                let value: LitStr = meta.value()?.parse()?;
                if jacobians.is_some() {
                    return Err(syn::Error::new(value.span(), "`jacobians` is given twice"));
                }
                let mode = value
                    .value()
                    .parse()
                    .map_err(|message: String| syn::Error::new(value.span(), message))?;
                jacobians = Some(mode);
                Ok(())
            } else {
                Err(meta.error(
                    "unknown `mbs` attribute; expected `spec = \"path/to/spec.toml\"` or \
                     `jacobians = \"symbolic\" | \"tangents\" | \"none\"`",
                ))
            }
        });
        if let Err(error) = result {
            push(error);
        }
    }
    if !input.generics.params.is_empty() {
        push(syn::Error::new_spanned(
            &input.generics,
            "`#[derive(Multibody)]` does not support generic types",
        ));
    }
    if let Some(errors) = errors {
        return Err(errors);
    }
    spec.map(|spec| Attribute { spec, jacobians })
        .ok_or_else(|| {
            syn::Error::new_spanned(
                &input.ident,
                "missing `#[mbs(spec = \"path/to/spec.toml\")]`: the spec to generate from, \
             relative to the package root",
            )
        })
}
