//! The emitted result structs (`XEvaluation`, `XResidualJacobians`) and the run-time model
//! `XModel`, which implements `mbs_runtime::Multibody` on top of the fixed-size functions:
//! slices are checked with `mbs_runtime::check_len` and converted with `try_into`, matrices are
//! shape-checked, and every mismatch is a `ModelError`, never a panic.

use proc_macro2::TokenStream;
use quote::quote;

use super::Context;

/// The result structs with their `ZERO` constants.
pub fn result_structs(context: &Context<'_>) -> TokenStream {
    let (n, nc, nu) = (context.n.clone(), context.nc.clone(), context.nu.clone());
    let evaluation = &context.evaluation_type;
    let jacobians = &context.jacobians_type;
    let model = &context.model.name;
    let evaluation_doc = format!(
        " Everything the dynamics of model `{model}` need at one state, from one shared \
         evaluation (see `{}::evaluate`).",
        context.type_ident
    );
    let jacobians_doc = format!(
        " Jacobians of the open-loop residual `M^b ÿ^b + k^b − q^b` of model `{model}` (see \
         `{}::residual_jacobians`).",
        context.type_ident
    );
    quote! {
        #[doc = #evaluation_doc]
        /// The fields (`mass_matrix`, `k`, `q`, `c`, `closing_jacobian`, `gamma`, all row-major
        /// arrays) and `ZERO` are those of [`::mbs_runtime::FixedEvaluation`], so the runtime's
        /// fixed-size loop closure reads them without a copy.
        pub type #evaluation = ::mbs_runtime::FixedEvaluation<#n, #nc>;

        #[doc = #jacobians_doc]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::cmp::PartialEq)]
        pub struct #jacobians {
            /// `∂r/∂y^b`, row-major.
            pub d_coordinates: [[f64; #n]; #n],
            /// `∂r/∂ẏ^b`, row-major.
            pub d_velocities: [[f64; #n]; #n],
            /// `∂r/∂u`, row-major.
            pub d_inputs: [[f64; #nu]; #n],
        }

        impl #jacobians {
            /// All zeros.
            pub const ZERO: Self = #jacobians {
                d_coordinates: [[0.0; #n]; #n],
                d_velocities: [[0.0; #n]; #n],
                d_inputs: [[0.0; #nu]; #n],
            };
        }

        impl ::core::default::Default for #jacobians {
            fn default() -> Self {
                Self::ZERO
            }
        }
    }
}

/// `XModel` and its `mbs_runtime` trait impls: the core part (the struct, `new`, the
/// `FixedDynamics` impl), then the part that needs `std` (`Multibody`, `FixedMultibody`,
/// `ModelNames` and their helpers), which the caller wraps in `::mbs_runtime::std_only!`.
pub fn model_impl(context: &Context<'_>) -> (TokenStream, TokenStream) {
    let ty = &context.type_ident;
    let model_ty = &context.model_type;
    let params = &context.parameters_type;
    let prepared = &context.prepared_type;
    let evaluation = &context.evaluation_type;
    let jacobians = &context.jacobians_type;
    let (n, nc, nu, no) = (
        context.n.clone(),
        context.nc.clone(),
        context.nu.clone(),
        context.no.clone(),
    );
    let doc = format!(
        " Model `{}` as a run-time object: its parameters plus the `mbs_runtime::Multibody` \
         implementation over the generated `{ty}` functions.",
        context.model.name
    );
    let error = quote!(::mbs_runtime::ModelError);
    let matrix = quote!(::mbs_runtime::nalgebra::DMatrix<f64>);
    let vector = quote!(::mbs_runtime::nalgebra::DVector<f64>);
    let residual_jacobians = if context.jacobian_mode == crate::eom::JacobianMode::Omitted {
        quote! {
            /// Not generated (`jacobians = "none"`): always
            /// `ModelError::NotGenerated`.
            fn residual_jacobians(
                &self,
                _y: &[f64],
                _yd: &[f64],
                _ydd: &[f64],
                _u: &[f64],
                _t: f64,
                _out: &mut ::mbs_runtime::ResidualJacobians,
            ) -> ::core::result::Result<(), #error> {
                ::core::result::Result::Err(::mbs_runtime::ModelError::NotGenerated {
                    function: "residual_jacobians",
                    reason: "the model was generated with jacobians = \"none\"; linearization, \
                             modes and statics need them: generate it with jacobians = \
                             \"tangents\" or \"symbolic\"",
                })
            }
        }
    } else {
        quote! {
            fn residual_jacobians(
                &self,
                y: &[f64],
                yd: &[f64],
                ydd: &[f64],
                u: &[f64],
                t: f64,
                out: &mut ::mbs_runtime::ResidualJacobians,
            ) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                let yd = Self::array::<#n>("yd", yd)?;
                let ydd = Self::array::<#n>("ydd", ydd)?;
                let u = Self::array::<#nu>("u", u)?;
                ::mbs_runtime::check_matrix("out.d_coordinates", &out.d_coordinates, #n, #n)?;
                ::mbs_runtime::check_matrix("out.d_velocities", &out.d_velocities, #n, #n)?;
                ::mbs_runtime::check_matrix("out.d_inputs", &out.d_inputs, #n, #nu)?;
                let mut result = #jacobians::ZERO;
                #ty::residual_jacobians(&self.prepared, y, yd, ydd, u, t, &mut result);
                Self::copy_matrix(&result.d_coordinates, &mut out.d_coordinates);
                Self::copy_matrix(&result.d_velocities, &mut out.d_velocities);
                Self::copy_matrix(&result.d_inputs, &mut out.d_inputs);
                ::core::result::Result::Ok(())
            }
        }
    };
    let closures_move = context.model.closures_depend_on_time();
    // A motion given by inputs moves a closure: the closure functions take `u` and `t`.
    let closures_by_inputs = context.model.closures_depend_on_inputs();
    let outputs_move = context.model.outputs_depend_on_time();
    // Closures and outputs that prescribed coordinates move take `t` (and `u`): the t-less
    // methods of the traits evaluate them at `t = 0`, `u = 0` (the infallible core and fixed
    // ones, documented there) or refuse (`Multibody`), and the `…_at` methods are overridden.
    let (at_zero, motion_zero) = (quote!(0.0,), quote!(&[0.0; #nu], 0.0,));
    // The closure functions' motion arguments: at `t = 0` (and `u = 0`) for the t-less
    // methods, at `t` (and `u = 0`) for the time-only ones, at `u`, `t` for the input-taking.
    let (closure_time, closure_at_t, closure_with_inputs) = if closures_by_inputs {
        (motion_zero.clone(), quote!(&[0.0; #nu], t,), quote!(u, t,))
    } else if closures_move {
        (at_zero, quote!(t,), quote!(t,))
    } else {
        (quote!(), quote!(), quote!())
    };
    let output_motion = if outputs_move { motion_zero } else { quote!() };
    let core_closures_with_inputs = if closures_by_inputs {
        quote! {
            fn constraints_with_inputs(&self, y: &[f64; #n], u: &[f64; #nu], t: f64, c: &mut [f64; #nc]) {
                #ty::closing_conditions(&self.prepared, y, #closure_with_inputs c);
            }

            fn constraint_jacobian_with_inputs(&self, y: &[f64; #n], u: &[f64; #nu], t: f64, cj: &mut [[f64; #n]; #nc]) {
                #ty::closing_jacobian(&self.prepared, y, #closure_with_inputs cj);
            }

            fn constraint_rate_with_inputs(&self, y: &[f64; #n], u: &[f64; #nu], t: f64, c_t: &mut [f64; #nc]) {
                #ty::closing_rate(&self.prepared, y, #closure_with_inputs c_t);
            }
        }
    } else {
        quote!()
    };
    let core_closures_at = if closures_move {
        quote! {
            fn constraints_at(&self, y: &[f64; #n], t: f64, c: &mut [f64; #nc]) {
                #ty::closing_conditions(&self.prepared, y, #closure_at_t c);
            }

            fn constraint_jacobian_at(&self, y: &[f64; #n], t: f64, cj: &mut [[f64; #n]; #nc]) {
                #ty::closing_jacobian(&self.prepared, y, #closure_at_t cj);
            }

            fn constraint_rate(&self, y: &[f64; #n], t: f64, c_t: &mut [f64; #nc]) {
                #ty::closing_rate(&self.prepared, y, #closure_at_t c_t);
            }

            #core_closures_with_inputs
        }
    } else {
        quote!()
    };
    let core_outputs_at = if outputs_move {
        quote! {
            fn output_values_at(
                &self,
                y: &[f64; #n],
                yd: &[f64; #n],
                ydd: &[f64; #n],
                u: &[f64; #nu],
                t: f64,
                out: &mut [f64; #no],
            ) {
                #ty::outputs(&self.prepared, y, yd, ydd, u, t, out);
            }
        }
    } else {
        quote!()
    };
    let fixed_closures_with_inputs = if closures_by_inputs {
        quote! {
            const CLOSURES_DEPEND_ON_INPUTS: bool = true;

            fn closing_conditions_fixed_with_inputs(&self, y: &[f64; #n], u: &[f64; #nu], t: f64, c: &mut [f64; #nc]) {
                #ty::closing_conditions(&self.prepared, y, #closure_with_inputs c);
            }

            fn closing_jacobian_fixed_with_inputs(&self, y: &[f64; #n], u: &[f64; #nu], t: f64, cj: &mut [[f64; #n]; #nc]) {
                #ty::closing_jacobian(&self.prepared, y, #closure_with_inputs cj);
            }

            fn closing_rate_fixed_with_inputs(&self, y: &[f64; #n], u: &[f64; #nu], t: f64, c_t: &mut [f64; #nc]) {
                #ty::closing_rate(&self.prepared, y, #closure_with_inputs c_t);
            }
        }
    } else {
        quote!()
    };
    let fixed_closures_at = if closures_move {
        quote! {
            const CLOSURES_DEPEND_ON_TIME: bool = true;

            fn closing_conditions_fixed_at(&self, y: &[f64; #n], t: f64, c: &mut [f64; #nc]) {
                #ty::closing_conditions(&self.prepared, y, #closure_at_t c);
            }

            fn closing_jacobian_fixed_at(&self, y: &[f64; #n], t: f64, cj: &mut [[f64; #n]; #nc]) {
                #ty::closing_jacobian(&self.prepared, y, #closure_at_t cj);
            }

            fn closing_rate_fixed(&self, y: &[f64; #n], t: f64, c_t: &mut [f64; #nc]) {
                #ty::closing_rate(&self.prepared, y, #closure_at_t c_t);
            }

            #fixed_closures_with_inputs
        }
    } else {
        quote!()
    };
    // The t-less `Multibody` methods of a model whose closures or outputs move with time:
    // an error naming the method to call instead (a value at t = 0 would be silently wrong).
    let refuse = |signature: TokenStream, function: &str, instead: &str| {
        let reason = if instead.ends_with("_with_inputs") {
            format!(
                "a prescribed coordinate given by inputs moves them (they depend on u and t): \
                 call {instead}"
            )
        } else {
            format!("a prescribed coordinate moves them (they depend on t): call {instead}")
        };
        quote! {
            #signature {
                ::core::result::Result::Err(#error::NotGenerated {
                    function: #function,
                    reason: #reason,
                })
            }
        }
    };
    let closing_conditions_fn = if closures_move {
        refuse(
            quote!(fn closing_conditions(&self, _y: &[f64], _c: &mut [f64]) -> ::core::result::Result<(), #error>),
            "closing_conditions",
            if closures_by_inputs {
                "closing_conditions_with_inputs"
            } else {
                "closing_conditions_at"
            },
        )
    } else {
        quote! {
                fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> ::core::result::Result<(), #error> {
                    let y = Self::array::<#n>("y", y)?;
                    ::mbs_runtime::check_len("c", c, #nc)?;
                    let mut result = [0.0; #nc];
                    #ty::closing_conditions(&self.prepared, y, &mut result);
                    for (target, source) in c.iter_mut().zip(result.iter()) {
                        *target = *source;
                    }
                    ::core::result::Result::Ok(())
                }
        }
    };
    let closing_jacobian_fn = if closures_move {
        refuse(
            quote!(fn closing_jacobian(&self, _y: &[f64], _cj: &mut #matrix) -> ::core::result::Result<(), #error>),
            "closing_jacobian",
            if closures_by_inputs {
                "closing_jacobian_with_inputs"
            } else {
                "closing_jacobian_at"
            },
        )
    } else {
        quote! {
                fn closing_jacobian(&self, y: &[f64], cj: &mut #matrix) -> ::core::result::Result<(), #error> {
                    let y = Self::array::<#n>("y", y)?;
                    ::mbs_runtime::check_matrix("cj", cj, #nc, #n)?;
                    let mut result = [[0.0; #n]; #nc];
                    #ty::closing_jacobian(&self.prepared, y, &mut result);
                    Self::copy_matrix(&result, cj);
                    ::core::result::Result::Ok(())
                }
        }
    };
    let outputs_fn = if outputs_move {
        refuse(
            quote!(fn outputs(&self, _y: &[f64], _yd: &[f64], _ydd: &[f64], _out: &mut [f64]) -> ::core::result::Result<(), #error>),
            "outputs",
            "outputs_at",
        )
    } else {
        quote! {
                fn outputs(
                    &self,
                    y: &[f64],
                    yd: &[f64],
                    ydd: &[f64],
                    out: &mut [f64],
                ) -> ::core::result::Result<(), #error> {
                    let y = Self::array::<#n>("y", y)?;
                    let yd = Self::array::<#n>("yd", yd)?;
                    let ydd = Self::array::<#n>("ydd", ydd)?;
                    ::mbs_runtime::check_len("out", out, #no)?;
                    let mut result = [0.0; #no];
                    #ty::outputs(&self.prepared, y, yd, ydd, &mut result);
                    for (target, source) in out.iter_mut().zip(result.iter()) {
                        *target = *source;
                    }
                    ::core::result::Result::Ok(())
                }
        }
    };
    // The time-taking closure methods: implemented at `t`, or, where inputs move the
    // closures, refusing in favour of the input-taking ones, which are implemented instead.
    let closures_at = if closures_by_inputs {
        let conditions = refuse(
            quote!(fn closing_conditions_at(&self, _y: &[f64], _t: f64, _c: &mut [f64]) -> ::core::result::Result<(), #error>),
            "closing_conditions_at",
            "closing_conditions_with_inputs",
        );
        let jacobian = refuse(
            quote!(fn closing_jacobian_at(&self, _y: &[f64], _t: f64, _cj: &mut #matrix) -> ::core::result::Result<(), #error>),
            "closing_jacobian_at",
            "closing_jacobian_with_inputs",
        );
        let rate = refuse(
            quote!(fn closing_rate(&self, _y: &[f64], _t: f64, _c_t: &mut [f64]) -> ::core::result::Result<(), #error>),
            "closing_rate",
            "closing_rate_with_inputs",
        );
        quote! {
            fn closures_depend_on_time(&self) -> bool {
                true
            }

            fn closures_depend_on_inputs(&self) -> bool {
                true
            }

            #conditions

            #jacobian

            #rate

            fn closing_conditions_with_inputs(&self, y: &[f64], u: &[f64], t: f64, c: &mut [f64]) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                let u = Self::array::<#nu>("u", u)?;
                ::mbs_runtime::check_len("c", c, #nc)?;
                let mut result = [0.0; #nc];
                #ty::closing_conditions(&self.prepared, y, u, t, &mut result);
                for (target, source) in c.iter_mut().zip(result.iter()) {
                    *target = *source;
                }
                ::core::result::Result::Ok(())
            }

            fn closing_jacobian_with_inputs(&self, y: &[f64], u: &[f64], t: f64, cj: &mut #matrix) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                let u = Self::array::<#nu>("u", u)?;
                ::mbs_runtime::check_matrix("cj", cj, #nc, #n)?;
                let mut result = [[0.0; #n]; #nc];
                #ty::closing_jacobian(&self.prepared, y, u, t, &mut result);
                Self::copy_matrix(&result, cj);
                ::core::result::Result::Ok(())
            }

            fn closing_rate_with_inputs(&self, y: &[f64], u: &[f64], t: f64, c_t: &mut [f64]) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                let u = Self::array::<#nu>("u", u)?;
                ::mbs_runtime::check_len("c_t", c_t, #nc)?;
                let mut result = [0.0; #nc];
                #ty::closing_rate(&self.prepared, y, u, t, &mut result);
                for (target, source) in c_t.iter_mut().zip(result.iter()) {
                    *target = *source;
                }
                ::core::result::Result::Ok(())
            }
        }
    } else if closures_move {
        quote! {
            fn closures_depend_on_time(&self) -> bool {
                true
            }

            fn closing_conditions_at(&self, y: &[f64], t: f64, c: &mut [f64]) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                ::mbs_runtime::check_len("c", c, #nc)?;
                let mut result = [0.0; #nc];
                #ty::closing_conditions(&self.prepared, y, t, &mut result);
                for (target, source) in c.iter_mut().zip(result.iter()) {
                    *target = *source;
                }
                ::core::result::Result::Ok(())
            }

            fn closing_jacobian_at(&self, y: &[f64], t: f64, cj: &mut #matrix) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                ::mbs_runtime::check_matrix("cj", cj, #nc, #n)?;
                let mut result = [[0.0; #n]; #nc];
                #ty::closing_jacobian(&self.prepared, y, t, &mut result);
                Self::copy_matrix(&result, cj);
                ::core::result::Result::Ok(())
            }

            fn closing_rate(&self, y: &[f64], t: f64, c_t: &mut [f64]) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                ::mbs_runtime::check_len("c_t", c_t, #nc)?;
                let mut result = [0.0; #nc];
                #ty::closing_rate(&self.prepared, y, t, &mut result);
                for (target, source) in c_t.iter_mut().zip(result.iter()) {
                    *target = *source;
                }
                ::core::result::Result::Ok(())
            }
        }
    } else {
        quote!()
    };
    let outputs_at = if outputs_move {
        quote! {
            fn outputs_depend_on_time(&self) -> bool {
                true
            }

            fn outputs_at(
                &self,
                y: &[f64],
                yd: &[f64],
                ydd: &[f64],
                u: &[f64],
                t: f64,
                out: &mut [f64],
            ) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                let yd = Self::array::<#n>("yd", yd)?;
                let ydd = Self::array::<#n>("ydd", ydd)?;
                let u = Self::array::<#nu>("u", u)?;
                ::mbs_runtime::check_len("out", out, #no)?;
                let mut result = [0.0; #no];
                #ty::outputs(&self.prepared, y, yd, ydd, u, t, &mut result);
                for (target, source) in out.iter_mut().zip(result.iter()) {
                    *target = *source;
                }
                ::core::result::Result::Ok(())
            }
        }
    } else {
        quote!()
    };
    let prepared_doc = format!(
        " The prepared parameters the evaluations read (for calling the generated functions of \
         [`{ty}`] directly)."
    );
    let core = quote! {
        #[doc = #doc]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::default::Default, ::core::cmp::PartialEq)]
        pub struct #model_ty {
            /// The parameters every evaluation uses, prepared (private: changed only through
            /// [`Self::set_parameters`], [`Self::update_parameters`] and `set_parameter`, which
            /// prepare them again, so they never go stale).
            prepared: #prepared,
        }

        impl #model_ty {
            /// The model with the spec's parameter values.
            #[must_use]
            pub fn new() -> Self {
                Self::default()
            }

            /// The model with `parameters`.
            #[must_use]
            pub fn with_parameters(parameters: #params) -> Self {
                #model_ty { prepared: #prepared::new(&parameters) }
            }

            /// The parameters every evaluation uses.
            #[must_use]
            pub fn parameters(&self) -> &#params {
                self.prepared.parameters()
            }

            #[doc = #prepared_doc]
            #[must_use]
            pub fn prepared(&self) -> &#prepared {
                &self.prepared
            }

            /// Replace the parameters (and prepare them).
            pub fn set_parameters(&mut self, parameters: #params) {
                self.prepared = #prepared::new(&parameters);
            }

            /// Change the parameters in place through `change` (fields, `try_set`, …), then
            /// prepare them again; returns what `change` returns. Call
            /// `update_derived` in `change` after assigning fields of derived parameters'
            /// sources directly (`try_set` does it).
            pub fn update_parameters<R>(&mut self, change: impl ::core::ops::FnOnce(&mut #params) -> R) -> R {
                let mut parameters = *self.prepared.parameters();
                let result = change(&mut parameters);
                self.prepared = #prepared::new(&parameters);
                result
            }
        }

        impl ::mbs_runtime::FixedDynamics<#n, #nc, #nu, #no> for #model_ty {
            const IS_MINIMAL: [bool; #n] = #ty::MINIMAL;

            fn dynamics(
                &self,
                y: &[f64; #n],
                yd: &[f64; #n],
                u: &[f64; #nu],
                t: f64,
                out: &mut #evaluation,
            ) {
                #ty::evaluate(&self.prepared, y, yd, u, t, out);
            }

            fn constraints(&self, y: &[f64; #n], c: &mut [f64; #nc]) {
                #ty::closing_conditions(&self.prepared, y, #closure_time c);
            }

            fn constraint_jacobian(&self, y: &[f64; #n], cj: &mut [[f64; #n]; #nc]) {
                #ty::closing_jacobian(&self.prepared, y, #closure_time cj);
            }

            fn output_values(&self, y: &[f64; #n], yd: &[f64; #n], ydd: &[f64; #n], out: &mut [f64; #no]) {
                #ty::outputs(&self.prepared, y, yd, ydd, #output_motion out);
            }

            #core_closures_at
            #core_outputs_at
        }
    };
    let std = quote! {
        impl #model_ty {
            /// `slice` as a fixed-size array, or a dimension error naming `argument`.
            fn array<'a, const L: usize>(argument: &'static str, slice: &'a [f64]) -> ::core::result::Result<&'a [f64; L], #error> {
                ::mbs_runtime::check_len(argument, slice, L)?;
                slice.try_into().map_err(|_| #error::Dimension {
                    argument,
                    expected: L,
                    actual: slice.len(),
                })
            }

            /// Copy a row-major array into a matrix of the same (checked) shape.
            /// Walks the column-major storage contiguously (strided row views cost more than
            /// the evaluation of a small model). With `R = 0` the storage is empty; chunks of
            /// `R.max(1)` keep `chunks_exact_mut` from panicking on a zero size.
            fn copy_matrix<const R: usize, const C: usize>(source: &[[f64; C]; R], target: &mut #matrix) {
                for (j, column) in target.as_mut_slice().chunks_exact_mut(R.max(1)).enumerate() {
                    for (t, source_row) in column.iter_mut().zip(source.iter()) {
                        if let ::core::option::Option::Some(s) = source_row.get(j) {
                            *t = *s;
                        }
                    }
                }
            }

            /// Copy an array into a vector of the same (checked) length.
            fn copy_vector<const L: usize>(source: &[f64; L], target: &mut #vector) {
                for (t, s) in target.iter_mut().zip(source.iter()) {
                    *t = *s;
                }
            }
        }

        impl ::mbs_runtime::FixedMultibody<#n, #nc, #nu> for #model_ty {
            const MINIMAL: [bool; #n] = #ty::MINIMAL;

            fn closing_conditions_fixed(&self, y: &[f64; #n], c: &mut [f64; #nc]) {
                #ty::closing_conditions(&self.prepared, y, #closure_time c);
            }

            fn closing_jacobian_fixed(&self, y: &[f64; #n], cj: &mut [[f64; #n]; #nc]) {
                #ty::closing_jacobian(&self.prepared, y, #closure_time cj);
            }

            #fixed_closures_at

            fn evaluate_fixed(
                &self,
                y: &[f64; #n],
                yd: &[f64; #n],
                u: &[f64; #nu],
                t: f64,
                out: &mut #evaluation,
            ) {
                #ty::evaluate(&self.prepared, y, yd, u, t, out);
            }
        }

        impl ::mbs_runtime::ModelNames for #model_ty {
            fn coordinate_name(&self, i: usize) -> &str {
                #ty::COORDINATE_NAMES.get(i).copied().unwrap_or("")
            }

            fn input_name(&self, i: usize) -> &str {
                #ty::INPUT_NAMES.get(i).copied().unwrap_or("")
            }

            fn output_name(&self, i: usize) -> &str {
                #ty::OUTPUT_NAMES.get(i).copied().unwrap_or("")
            }

            fn parameter_count(&self) -> usize {
                #params::NAMES.len()
            }

            fn parameter_name(&self, i: usize) -> &str {
                #params::NAMES.get(i).copied().unwrap_or("")
            }

            fn constraint_name(&self, i: usize) -> &str {
                #ty::CONSTRAINT_NAMES.get(i).copied().unwrap_or("")
            }

            fn constraint_component(&self, i: usize) -> &str {
                #ty::CONSTRAINT_COMPONENTS.get(i).copied().unwrap_or("")
            }

            fn coordinate_unit(&self, i: usize) -> &str {
                #ty::COORDINATE_UNITS.get(i).copied().unwrap_or("")
            }
        }

        impl ::mbs_runtime::Multibody for #model_ty {
            fn dimensions(&self) -> ::mbs_runtime::Dimensions {
                ::mbs_runtime::Dimensions {
                    open_coordinates: #ty::OPEN_COORDINATES,
                    minimal_coordinates: #ty::MINIMAL_COORDINATES,
                    constraints: #ty::CONSTRAINTS,
                    inputs: #ty::INPUTS,
                    outputs: #ty::OUTPUTS,
                }
            }

            fn is_minimal(&self, i: usize) -> bool {
                #ty::MINIMAL.get(i).copied().unwrap_or(false)
            }

            fn reference_coordinates(&self, y: &mut [f64]) -> ::core::result::Result<(), #error> {
                ::mbs_runtime::check_len("y", y, #n)?;
                for (target, source) in y.iter_mut().zip(#ty::REFERENCE_COORDINATES.iter()) {
                    *target = *source;
                }
                ::core::result::Result::Ok(())
            }

            fn parameter(&self, name: &str) -> ::core::option::Option<f64> {
                self.prepared.get(name)
            }

            fn set_parameter(&mut self, name: &str, value: f64) -> ::core::result::Result<(), #error> {
                self.update_parameters(|p| p.set(name, value))
            }

            fn evaluate(
                &self,
                y: &[f64],
                yd: &[f64],
                u: &[f64],
                t: f64,
                out: &mut ::mbs_runtime::Evaluation,
            ) -> ::core::result::Result<(), #error> {
                let y = Self::array::<#n>("y", y)?;
                let yd = Self::array::<#n>("yd", yd)?;
                let u = Self::array::<#nu>("u", u)?;
                ::mbs_runtime::check_matrix("out.mass_matrix", &out.mass_matrix, #n, #n)?;
                ::mbs_runtime::check_len("out.k", out.k.as_slice(), #n)?;
                ::mbs_runtime::check_len("out.q", out.q.as_slice(), #n)?;
                ::mbs_runtime::check_len("out.c", out.c.as_slice(), #nc)?;
                ::mbs_runtime::check_matrix("out.closing_jacobian", &out.closing_jacobian, #nc, #n)?;
                ::mbs_runtime::check_len("out.gamma", out.gamma.as_slice(), #nc)?;
                let mut result = #evaluation::ZERO;
                #ty::evaluate(&self.prepared, y, yd, u, t, &mut result);
                // M^b is exactly symmetric (the lower triangle is a copy), so its row-major
                // array is also its column-major storage: a straight copy.
                for (target, source) in out.mass_matrix.as_mut_slice().iter_mut().zip(result.mass_matrix.as_flattened()) {
                    *target = *source;
                }
                Self::copy_vector(&result.k, &mut out.k);
                Self::copy_vector(&result.q, &mut out.q);
                Self::copy_vector(&result.c, &mut out.c);
                Self::copy_matrix(&result.closing_jacobian, &mut out.closing_jacobian);
                Self::copy_vector(&result.gamma, &mut out.gamma);
                ::core::result::Result::Ok(())
            }

            #closing_conditions_fn

            #closing_jacobian_fn

            #closures_at
            #outputs_at

            #outputs_fn

            fn characteristic_length(&self) -> f64 {
                #ty::characteristic_length(&self.prepared)
            }

            fn potential_energy(&self, y: &[f64]) -> ::core::result::Result<f64, #error> {
                let y = Self::array::<#n>("y", y)?;
                ::core::result::Result::Ok(#ty::potential_energy(&self.prepared, y))
            }

            #residual_jacobians
        }
    };
    (core, std)
}
