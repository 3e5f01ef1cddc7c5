//! Read the spec, check it, generate, and wrap the result (or the diagnostics) in tokens.

use std::path::PathBuf;

use proc_macro2::TokenStream;
use quote::quote;
use syn::DeriveInput;

use crate::attribute;

/// The expansion of `#[derive(Multibody)]` on `input`.
pub fn expand(input: &DeriveInput) -> syn::Result<TokenStream> {
    let attribute = attribute::parse(input)?;
    let literal = &attribute.spec;
    let relative = literal.value();
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR").ok_or_else(|| {
        syn::Error::new(literal.span(), "CARGO_MANIFEST_DIR is not set (not built by cargo?)")
    })?;
    let path = PathBuf::from(manifest_dir).join(&relative);
    let source = std::fs::read_to_string(&path).map_err(|e| {
        syn::Error::new(
            literal.span(),
            format!("cannot read spec `{relative}` (relative to the package root): {e}"),
        )
    })?;
    // Rebuild whenever the spec changes, also while it has errors.
    let absolute = path.display().to_string();
    let track = quote!(const _: &[u8] = include_bytes!(#absolute););

    let model = match mbs_spec::parse_str(&source, &relative) {
        Ok(model) => model,
        Err(diagnostics) => {
            let mut errors = diagnostics
                .iter()
                .map(|d| syn::Error::new(literal.span(), d.one_line()));
            let mut all = errors.next().unwrap_or_else(|| {
                syn::Error::new(literal.span(), format!("{relative}: invalid spec"))
            });
            errors.for_each(|e| all.combine(e));
            let compile_errors = all.into_compile_error();
            return Ok(quote!(#track #compile_errors));
        }
    };
    let code = mbs_codegen::generate(&model, &input.ident.to_string())
        .map_err(|e| syn::Error::new(literal.span(), format!("{relative}: {e}")))?;
    let tokens = code.tokens;
    Ok(quote!(#track #tokens))
}
