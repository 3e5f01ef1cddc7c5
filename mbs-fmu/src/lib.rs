//! FMI 3.0 FMUs of a generated multibody model, for Simulink, Modelica tools and Python
//! (FMPy): one binary with both interfaces,
//! - **model exchange** in minimal coordinates: states `y`, `ẏ` (and the filter states of a
//!   scenario's input filters), the loop closure solved inside for the dependent coordinates;
//! - **co-simulation** with the project's Dormand–Prince 5(4) inside, continuing its step
//!   sequence across communication points, so a run reproduces `mbs simulate`.
//!
//! Parameters are tunable parameters with the spec's units and descriptions, inputs and
//! outputs carry the spec's names ([`variables`]); a scenario, if given, drives the inputs
//! inside the FMU (its signals plus the FMU's inputs) and sets the start state, tolerances and
//! default experiment ([`instance`]).
//!
//! `mbs fmu SPEC [--scenario FILE] --out model.fmu` (and `pts fmu`) build one: [`package`]
//! writes a `cdylib` crate that derives the model and invokes [`export_fmi3!`], builds it with
//! Cargo, and zips the library, `modelDescription.xml` ([`description`]) and the spec into the
//! `.fmu` (written under a temporary name and renamed).
//!
//! # Why not `fmi-export`
//! `fmi-export` 0.3 (rust-fmi) was the first choice and does not build here: its `fmi-sys`
//! dependency generates the FMI headers' bindings with `bindgen` at build time, which needs
//! `libclang` (absent on this project's build machines and CI), and its `zip` brings C
//! compression libraries (zstd, bzip2). It also leaves `modelDescription.xml` to its
//! `cargo fmi` tool (no units) and maps variables to struct fields by a derive. So the C API
//! ([`ffi`], over the safe [`instance::Instance`]) and the XML are this crate's own, over the
//! FMI 3.0 standard headers' signatures.
//!
//! # Example: the exported crate's `src/lib.rs`
//! ```ignore
//! #[derive(Clone, Copy, Debug, Default, mbs_runtime::Multibody)]
//! #[mbs(spec = "specs/quarter_car.toml")]
//! pub struct QuarterCar;
//!
//! mbs_fmu::export_fmi3!(mbs_fmu::Definition {
//!     spec: include_str!("../specs/quarter_car.toml"),
//!     spec_file: "quarter_car.toml",
//!     scenario: Some(include_str!("../scenario.toml")),
//!     scenario_name: Some("bump"),
//!     token: "{…}",
//!     model: || Box::new(QuarterCarModel::new()),
//! });
//! ```

pub mod description;
pub mod ffi;
pub mod instance;
pub mod package;
pub mod variables;

pub use description::{Header, model_description};
pub use instance::{Definition, Instance, Interface, Mode};
pub use package::{FmuOptions, build_fmu};
pub use variables::{Role, Variable, Variables};

/// Export the FMI 3.0 C API of one model: every function of `fmi3Functions.h`, as unmangled
/// `extern "C"` symbols of the `cdylib` this is invoked in, over the [`Definition`] given
/// (a constant expression). Invoke it once per crate.
#[macro_export]
macro_rules! export_fmi3 {
    (@no_variables $($name:ident)*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name(
                instance: MbsFmuInstance,
                _vrs: *const u32,
                n_vrs: usize,
                _values: *mut ::std::ffi::c_void,
                _n_values: usize,
            ) -> MbsFmuStatus {
                unsafe { $crate::ffi::no_variables_of_type(instance, n_vrs, stringify!($name)) }
            }
        )*
    };
    (@unsupported $($name:ident($($arg:ident: $ty:ty),*))*) => {
        $(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name(instance: MbsFmuInstance, $($arg: $ty),*) -> MbsFmuStatus {
                unsafe { $crate::ffi::unsupported(instance, stringify!($name)) }
            }
        )*
    };
    ($definition:expr) => {
        static MBS_FMU_DEFINITION: $crate::Definition = $definition;

        type MbsFmuInstance = *mut ::std::ffi::c_void;
        type MbsFmuStatus = $crate::ffi::Status;

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
            $crate::ffi::version()
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetDebugLogging(
            instance: MbsFmuInstance,
            _logging_on: bool,
            _n_categories: usize,
            _categories: *const *const ::std::ffi::c_char,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::set_debug_logging(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateModelExchange(
            name: *const ::std::ffi::c_char,
            token: *const ::std::ffi::c_char,
            _resource_path: *const ::std::ffi::c_char,
            _visible: bool,
            _logging_on: bool,
            environment: *mut ::std::ffi::c_void,
            log: $crate::ffi::LogMessage,
        ) -> MbsFmuInstance {
            unsafe {
                $crate::ffi::instantiate(
                    &MBS_FMU_DEFINITION,
                    $crate::Interface::ModelExchange,
                    name,
                    token,
                    environment,
                    log,
                )
            }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            name: *const ::std::ffi::c_char,
            token: *const ::std::ffi::c_char,
            _resource_path: *const ::std::ffi::c_char,
            _visible: bool,
            _logging_on: bool,
            _event_mode_used: bool,
            _early_return_allowed: bool,
            _required_intermediate_variables: *const u32,
            _n_required_intermediate_variables: usize,
            environment: *mut ::std::ffi::c_void,
            log: $crate::ffi::LogMessage,
            _intermediate_update: *mut ::std::ffi::c_void,
        ) -> MbsFmuInstance {
            unsafe {
                $crate::ffi::instantiate(
                    &MBS_FMU_DEFINITION,
                    $crate::Interface::CoSimulation,
                    name,
                    token,
                    environment,
                    log,
                )
            }
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3InstantiateScheduledExecution(
            _name: *const ::std::ffi::c_char,
            _token: *const ::std::ffi::c_char,
            _resource_path: *const ::std::ffi::c_char,
            _visible: bool,
            _logging_on: bool,
            _environment: *mut ::std::ffi::c_void,
            _log: $crate::ffi::LogMessage,
            _clock_update: *mut ::std::ffi::c_void,
            _lock_preemption: *mut ::std::ffi::c_void,
            _unlock_preemption: *mut ::std::ffi::c_void,
        ) -> MbsFmuInstance {
            // Scheduled execution is not declared in modelDescription.xml.
            ::std::ptr::null_mut()
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3FreeInstance(instance: MbsFmuInstance) {
            unsafe { $crate::ffi::free_instance(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3EnterInitializationMode(
            instance: MbsFmuInstance,
            tolerance_defined: bool,
            tolerance: f64,
            start_time: f64,
            stop_time_defined: bool,
            stop_time: f64,
        ) -> MbsFmuStatus {
            unsafe {
                $crate::ffi::enter_initialization_mode(
                    instance,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: MbsFmuInstance) -> MbsFmuStatus {
            unsafe { $crate::ffi::exit_initialization_mode(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3EnterEventMode(instance: MbsFmuInstance) -> MbsFmuStatus {
            unsafe { $crate::ffi::enter_event_mode(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3Terminate(instance: MbsFmuInstance) -> MbsFmuStatus {
            unsafe { $crate::ffi::terminate(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3Reset(instance: MbsFmuInstance) -> MbsFmuStatus {
            unsafe { $crate::ffi::reset(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetFloat64(
            instance: MbsFmuInstance,
            vrs: *const u32,
            n_vrs: usize,
            values: *mut f64,
            n_values: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_float64(instance, vrs, n_vrs, values, n_values) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetFloat64(
            instance: MbsFmuInstance,
            vrs: *const u32,
            n_vrs: usize,
            values: *const f64,
            n_values: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::set_float64(instance, vrs, n_vrs, values, n_values) }
        }

        $crate::export_fmi3!(@no_variables
            fmi3GetFloat32 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16 fmi3GetUInt16 fmi3GetInt32
            fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString
            fmi3SetFloat32 fmi3SetInt8 fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32
            fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64 fmi3SetBoolean fmi3SetString);

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetBinary(
            instance: MbsFmuInstance,
            _vrs: *const u32,
            n_vrs: usize,
            _sizes: *mut usize,
            _values: *mut ::std::ffi::c_void,
            _n_values: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::no_variables_of_type(instance, n_vrs, "fmi3GetBinary") }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetBinary(
            instance: MbsFmuInstance,
            _vrs: *const u32,
            n_vrs: usize,
            _sizes: *const usize,
            _values: *const ::std::ffi::c_void,
            _n_values: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::no_variables_of_type(instance, n_vrs, "fmi3SetBinary") }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetClock(
            instance: MbsFmuInstance,
            _vrs: *const u32,
            n_vrs: usize,
            _values: *mut bool,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::no_variables_of_type(instance, n_vrs, "fmi3GetClock") }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetClock(
            instance: MbsFmuInstance,
            _vrs: *const u32,
            n_vrs: usize,
            _values: *const bool,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::no_variables_of_type(instance, n_vrs, "fmi3SetClock") }
        }

        $crate::export_fmi3!(@unsupported
            fmi3GetNumberOfVariableDependencies(_a: u32, _b: *mut usize)
            fmi3GetVariableDependencies(_a: u32, _b: *mut usize, _c: *mut u32, _d: *mut usize,
                _e: *mut ::std::ffi::c_void, _f: usize)
            fmi3GetFMUState(_a: *mut *mut ::std::ffi::c_void)
            fmi3SetFMUState(_a: *mut ::std::ffi::c_void)
            fmi3FreeFMUState(_a: *mut *mut ::std::ffi::c_void)
            fmi3SerializedFMUStateSize(_a: *mut ::std::ffi::c_void, _b: *mut usize)
            fmi3SerializeFMUState(_a: *mut ::std::ffi::c_void, _b: *mut u8, _c: usize)
            fmi3DeserializeFMUState(_a: *const u8, _b: usize, _c: *mut *mut ::std::ffi::c_void)
            fmi3GetDirectionalDerivative(_a: *const u32, _b: usize, _c: *const u32, _d: usize,
                _e: *const f64, _f: usize, _g: *mut f64, _h: usize)
            fmi3GetAdjointDerivative(_a: *const u32, _b: usize, _c: *const u32, _d: usize,
                _e: *const f64, _f: usize, _g: *mut f64, _h: usize)
            fmi3EnterConfigurationMode()
            fmi3ExitConfigurationMode()
            fmi3GetIntervalDecimal(_a: *const u32, _b: usize, _c: *mut f64,
                _d: *mut ::std::ffi::c_void)
            fmi3GetIntervalFraction(_a: *const u32, _b: usize, _c: *mut u64, _d: *mut u64,
                _e: *mut ::std::ffi::c_void)
            fmi3GetShiftDecimal(_a: *const u32, _b: usize, _c: *mut f64)
            fmi3GetShiftFraction(_a: *const u32, _b: usize, _c: *mut u64, _d: *mut u64)
            fmi3SetIntervalDecimal(_a: *const u32, _b: usize, _c: *const f64)
            fmi3SetIntervalFraction(_a: *const u32, _b: usize, _c: *const u64, _d: *const u64)
            fmi3SetShiftDecimal(_a: *const u32, _b: usize, _c: *const f64)
            fmi3SetShiftFraction(_a: *const u32, _b: usize, _c: *const u64, _d: *const u64)
            fmi3EnterStepMode()
            fmi3GetOutputDerivatives(_a: *const u32, _b: usize, _c: *const i32, _d: *mut f64,
                _e: usize)
            fmi3ActivateModelPartition(_a: u32, _b: f64));

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: MbsFmuInstance) -> MbsFmuStatus {
            unsafe { $crate::ffi::update_discrete_states(instance, [::std::ptr::null_mut(); 5], ::std::ptr::null_mut()) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
            instance: MbsFmuInstance,
            discrete_states_need_update: *mut bool,
            terminate_simulation: *mut bool,
            nominals_changed: *mut bool,
            values_changed: *mut bool,
            next_event_time_defined: *mut bool,
            next_event_time: *mut f64,
        ) -> MbsFmuStatus {
            unsafe {
                $crate::ffi::update_discrete_states(
                    instance,
                    [
                        discrete_states_need_update,
                        terminate_simulation,
                        nominals_changed,
                        values_changed,
                        next_event_time_defined,
                    ],
                    next_event_time,
                )
            }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: MbsFmuInstance) -> MbsFmuStatus {
            unsafe { $crate::ffi::enter_continuous_time_mode(instance) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
            instance: MbsFmuInstance,
            _no_set_fmu_state_prior: bool,
            enter_event_mode: *mut bool,
            terminate_simulation: *mut bool,
        ) -> MbsFmuStatus {
            unsafe {
                $crate::ffi::completed_integrator_step(instance, enter_event_mode, terminate_simulation)
            }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetTime(instance: MbsFmuInstance, time: f64) -> MbsFmuStatus {
            unsafe { $crate::ffi::set_time(instance, time) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetContinuousStates(
            instance: MbsFmuInstance,
            states: *const f64,
            n: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::set_continuous_states(instance, states, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
            instance: MbsFmuInstance,
            derivatives: *mut f64,
            n: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_continuous_state_derivatives(instance, derivatives, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetEventIndicators(
            instance: MbsFmuInstance,
            _indicators: *mut f64,
            n: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_event_indicators(instance, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetContinuousStates(
            instance: MbsFmuInstance,
            states: *mut f64,
            n: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_continuous_states(instance, states, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
            instance: MbsFmuInstance,
            nominals: *mut f64,
            n: usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_nominals_of_continuous_states(instance, nominals, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
            instance: MbsFmuInstance,
            n: *mut usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_number_of_event_indicators(instance, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
            instance: MbsFmuInstance,
            n: *mut usize,
        ) -> MbsFmuStatus {
            unsafe { $crate::ffi::get_number_of_continuous_states(instance, n) }
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3DoStep(
            instance: MbsFmuInstance,
            current_communication_point: f64,
            communication_step_size: f64,
            _no_set_fmu_state_prior: bool,
            event_handling_needed: *mut bool,
            terminate_simulation: *mut bool,
            early_return: *mut bool,
            last_successful_time: *mut f64,
        ) -> MbsFmuStatus {
            unsafe {
                $crate::ffi::do_step(
                    instance,
                    current_communication_point,
                    communication_step_size,
                    event_handling_needed,
                    terminate_simulation,
                    early_return,
                    last_successful_time,
                )
            }
        }
    };
}
