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
    let path = resolve(&relative).map_err(|message| syn::Error::new(literal.span(), message))?;
    let source = std::fs::read_to_string(&path).map_err(|e| {
        syn::Error::new(
            literal.span(),
            format!("cannot read spec `{relative}` (relative to the package root): {e}"),
        )
    })?;
    // Rebuild whenever the spec changes, also while it has errors.
    let absolute = path.display().to_string();
    let track = quote!(
        const _: &[u8] = include_bytes!(#absolute);
    );

    let model = match mbs_spec::parse_str(&source, &relative) {
        Ok(model) => model,
        Err(diagnostics) => {
            let mut errors = diagnostics.iter().map(|d| {
                let message = format!("{}:{}:{}: {}", d.file, d.line, d.column, d.message);
                syn::Error::new(literal.span(), message)
            });
            let mut all = errors.next().unwrap_or_else(|| {
                syn::Error::new(literal.span(), format!("{relative}: invalid spec"))
            });
            errors.for_each(|e| all.combine(e));
            let compile_errors = all.into_compile_error();
            return Ok(quote!(#track #compile_errors));
        }
    };
    let code =
        mbs_codegen::generate::generate_with(&model, &input.ident.to_string(), attribute.jacobians)
            .map_err(|e| syn::Error::new(literal.span(), format!("{relative}: {e}")))?;
    let tokens = code
        .tokens()
        .map_err(|e| syn::Error::new(literal.span(), format!("{relative}: {e}")))?;
    Ok(quote!(#track #tokens))
}

/// The spec file: `relative` under `CARGO_MANIFEST_DIR`; failing that, under the root of the
/// package whose source file holds the attribute (the same directory in an ordinary build; it
/// differs where the code is compiled in another package, as trybuild's UI tests do).
fn resolve(relative: &str) -> Result<PathBuf, String> {
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .ok_or_else(|| "CARGO_MANIFEST_DIR is not set (not built by cargo?)".to_owned())?;
    let primary = PathBuf::from(manifest_dir).join(relative);
    if primary.is_file() {
        return Ok(primary);
    }
    let source = proc_macro::Span::call_site().local_file();
    let package_root = source.as_deref().and_then(|file| {
        file.ancestors()
            .skip(1)
            .find(|dir| dir.join("Cargo.toml").is_file())
    });
    Ok(package_root
        .map(|root| root.join(relative))
        .filter(|p| p.is_file())
        .unwrap_or(primary))
}
