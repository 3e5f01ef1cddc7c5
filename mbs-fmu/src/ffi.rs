//! The FMI 3.0 C API over [`Instance`]: pointer checks and conversions only. The exported
//! `fmi3…` symbols themselves are thin wrappers that [`crate::export_fmi3!`] expands to in the
//! FMU's `cdylib` crate (a library cannot export unmangled functions that name the model it
//! is compiled into); each calls the function of the same name here.
//!
//! Every pointer an importer passes is checked for null and every array is read with the
//! length the importer gives, never more; an instance pointer is only ever one this module
//! created (`Box::into_raw`) and is freed once, in `fmi3FreeInstance`. A panic inside the
//! model code is caught and reported as `fmi3Fatal` rather than unwinding into C. Errors are
//! reported through the importer's `logMessage` callback with the instance's name and the
//! spec's names.
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::instance::{Definition, Instance, Interface};

/// `fmi3Status`.
pub type Status = i32;
/// `fmi3OK`.
pub const OK: Status = 0;
/// `fmi3Error`.
pub const ERROR: Status = 3;
/// `fmi3Fatal`.
pub const FATAL: Status = 4;

/// `fmi3LogMessageCallback`.
pub type LogMessage =
    Option<unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char)>;

/// What an `fmi3Instance` points to.
struct Wrapper {
    instance: Instance,
    name: String,
    environment: *mut c_void,
    log: LogMessage,
}

impl Wrapper {
    fn log(&self, status: Status, message: &str) {
        let Some(log) = self.log else { return };
        let category = if status >= ERROR {
            "logStatusError"
        } else {
            "logEvents"
        };
        let text = format!("{}: {message}", self.name).replace('\0', " ");
        if let (Ok(category), Ok(text)) = (CString::new(category), CString::new(text)) {
            // SAFETY: the importer gave this callback and environment for this instance; both
            // strings live until the call returns.
            unsafe { log(self.environment, status, category.as_ptr(), text.as_ptr()) };
        }
    }
}

/// `"3.0"`, for `fmi3GetVersion`.
pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// A C string as `&str` (`None` for null or invalid UTF-8).
///
/// # Safety
/// `text` is null or a NUL-terminated string that lives as long as the result is used.
unsafe fn text<'a>(text: *const c_char) -> Option<&'a str> {
    if text.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(text) }.to_str().ok()
}

/// A slice from a C array (empty for `n = 0`, `None` for a null pointer with `n > 0`).
///
/// # Safety
/// `data` points to at least `n` valid values, or `n` is 0.
unsafe fn slice<'a, T>(data: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if data.is_null() {
        return None;
    }
    // SAFETY: non-null, `n` elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts(data, n) })
}

/// A mutable slice from a C array, as [`slice`].
///
/// # Safety
/// `data` points to at least `n` writable values, or `n` is 0.
unsafe fn slice_mut<'a, T>(data: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if data.is_null() {
        return None;
    }
    // SAFETY: non-null, `n` writable elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts_mut(data, n) })
}

/// Run `body` on the instance behind `instance`, logging its error (status `fmi3Error`) or a
/// panic (`fmi3Fatal`).
///
/// # Safety
/// `instance` is null or a pointer returned by an `fmi3Instantiate…` of this module and not
/// yet freed.
unsafe fn with(
    instance: *mut c_void,
    body: impl FnOnce(&mut Instance) -> Result<(), String>,
) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: by the contract, a live `Wrapper` created by `instantiate`.
    let wrapper = unsafe { &mut *instance.cast::<Wrapper>() };
    match catch_unwind(AssertUnwindSafe(|| body(&mut wrapper.instance))) {
        Ok(Ok(())) => OK,
        Ok(Err(message)) => {
            wrapper.log(ERROR, &message);
            ERROR
        }
        Err(_) => {
            wrapper.log(FATAL, "internal error (panic) in the model");
            FATAL
        }
    }
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateCoSimulation`: a new instance, or null
/// (after logging why) if the token does not match or the model cannot start.
///
/// # Safety
/// The strings are null or NUL-terminated; `log` and `environment` are the importer's.
pub unsafe fn instantiate(
    definition: &Definition,
    interface: Interface,
    name: *const c_char,
    token: *const c_char,
    environment: *mut c_void,
    log: LogMessage,
) -> *mut c_void {
    // SAFETY: forwarded contract.
    let name = unsafe { text(name) }.unwrap_or("instance").to_owned();
    // SAFETY: forwarded contract.
    let token = unsafe { text(token) }.unwrap_or("");
    let created = catch_unwind(AssertUnwindSafe(|| {
        Instance::new(definition, interface, token)
    }));
    let report = |message: &str| {
        if let Some(log) = log
            && let (Ok(category), Ok(text)) = (
                CString::new("logStatusError"),
                CString::new(format!("{name}: {message}").replace('\0', " ")),
            )
        {
            // SAFETY: the importer's callback and environment.
            unsafe { log(environment, ERROR, category.as_ptr(), text.as_ptr()) };
        }
    };
    match created {
        Ok(Ok(instance)) => Box::into_raw(Box::new(Wrapper {
            instance,
            name,
            environment,
            log,
        }))
        .cast(),
        Ok(Err(message)) => {
            report(&message);
            std::ptr::null_mut()
        }
        Err(_) => {
            report("internal error (panic) while instantiating");
            std::ptr::null_mut()
        }
    }
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `instance` is null or a live pointer from [`instantiate`]; it is invalid afterwards.
pub unsafe fn free_instance(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: created by `Box::into_raw` in `instantiate`, freed only here.
        drop(unsafe { Box::from_raw(instance.cast::<Wrapper>()) });
    }
}

/// `fmi3SetDebugLogging`: errors are always logged; there are no other messages.
///
/// # Safety
/// As [`with`].
pub unsafe fn set_debug_logging(instance: *mut c_void) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, |_| Ok(())) }
}

/// `fmi3EnterInitializationMode`.
///
/// # Safety
/// As [`with`].
pub unsafe fn enter_initialization_mode(
    instance: *mut c_void,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            i.enter_initialization_mode(
                tolerance_defined.then_some(tolerance),
                start_time,
                stop_time_defined.then_some(stop_time),
            )
        })
    }
}

/// `fmi3ExitInitializationMode`.
///
/// # Safety
/// As [`with`].
pub unsafe fn exit_initialization_mode(instance: *mut c_void) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, Instance::exit_initialization_mode) }
}

/// `fmi3EnterEventMode`.
///
/// # Safety
/// As [`with`].
pub unsafe fn enter_event_mode(instance: *mut c_void) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, Instance::enter_event_mode) }
}

/// `fmi3Terminate`.
///
/// # Safety
/// As [`with`].
pub unsafe fn terminate(instance: *mut c_void) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, Instance::terminate) }
}

/// `fmi3Reset`.
///
/// # Safety
/// As [`with`].
pub unsafe fn reset(instance: *mut c_void) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, Instance::reset) }
}

/// `fmi3GetFloat64`: one value per value reference (all variables are scalars).
///
/// # Safety
/// As [`with`]; `vrs` has `n_vrs` entries, `values` room for `n_values`.
pub unsafe fn get_float64(
    instance: *mut c_void,
    vrs: *const u32,
    n_vrs: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    let (vrs, values) = unsafe { (slice(vrs, n_vrs), slice_mut(values, n_values)) };
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            let (Some(vrs), Some(values)) = (vrs, values) else {
                return Err("fmi3GetFloat64: null array".into());
            };
            if vrs.len() != values.len() {
                return Err(format!(
                    "fmi3GetFloat64: {} value references, {} values (all variables are scalars)",
                    vrs.len(),
                    values.len()
                ));
            }
            for (vr, value) in vrs.iter().zip(values.iter_mut()) {
                *value = i.get(*vr)?;
            }
            Ok(())
        })
    }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// As [`get_float64`].
pub unsafe fn set_float64(
    instance: *mut c_void,
    vrs: *const u32,
    n_vrs: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    let (vrs, values) = unsafe { (slice(vrs, n_vrs), slice(values, n_values)) };
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            let (Some(vrs), Some(values)) = (vrs, values) else {
                return Err("fmi3SetFloat64: null array".into());
            };
            if vrs.len() != values.len() {
                return Err(format!(
                    "fmi3SetFloat64: {} value references, {} values (all variables are scalars)",
                    vrs.len(),
                    values.len()
                ));
            }
            for (vr, value) in vrs.iter().zip(values) {
                i.set(*vr, *value)?;
            }
            Ok(())
        })
    }
}

/// Getters and setters of the types this FMU has no variables of: fine for no value
/// references, an error otherwise.
///
/// # Safety
/// As [`with`].
pub unsafe fn no_variables_of_type(instance: *mut c_void, n_vrs: usize, function: &str) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |_| {
            if n_vrs == 0 {
                Ok(())
            } else {
                Err(format!(
                    "{function}: this FMU has only Float64 variables (and `time`)"
                ))
            }
        })
    }
}

/// Functions of capabilities the `modelDescription.xml` does not declare (FMU state,
/// directional derivatives, dependencies, clocks, configuration mode, scheduled execution).
///
/// # Safety
/// As [`with`].
pub unsafe fn unsupported(instance: *mut c_void, function: &str) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |_| {
            Err(format!(
                "{function} is not supported by this FMU (see its modelDescription.xml)"
            ))
        })
    }
}

/// Write `value` through `flag` if it is not null.
///
/// # Safety
/// `flag` is null or writable.
unsafe fn put<T>(flag: *mut T, value: T) {
    if !flag.is_null() {
        // SAFETY: non-null and writable by the contract.
        unsafe { *flag = value };
    }
}

/// `fmi3UpdateDiscreteStates`: no discrete states, no events, no time events.
///
/// # Safety
/// As [`with`]; the flags are null or writable.
pub unsafe fn update_discrete_states(
    instance: *mut c_void,
    flags: [*mut bool; 5],
    next_event_time: *mut f64,
) -> Status {
    // SAFETY: forwarded contract.
    let status = unsafe { with(instance, |_| Ok(())) };
    for flag in flags {
        // SAFETY: forwarded contract.
        unsafe { put(flag, false) };
    }
    // SAFETY: forwarded contract.
    unsafe { put(next_event_time, 0.0) };
    status
}

/// `fmi3EnterContinuousTimeMode`.
///
/// # Safety
/// As [`with`].
pub unsafe fn enter_continuous_time_mode(instance: *mut c_void) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, Instance::enter_continuous_time_mode) }
}

/// `fmi3CompletedIntegratorStep`: never asks for event mode or termination.
///
/// # Safety
/// As [`with`]; the flags are null or writable.
pub unsafe fn completed_integrator_step(
    instance: *mut c_void,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        put(enter_event_mode, false);
        put(terminate_simulation, false);
        with(instance, |_| Ok(()))
    }
}

/// `fmi3SetTime`.
///
/// # Safety
/// As [`with`].
pub unsafe fn set_time(instance: *mut c_void, time: f64) -> Status {
    // SAFETY: forwarded contract.
    unsafe { with(instance, |i| i.set_time(time)) }
}

/// `fmi3SetContinuousStates`.
///
/// # Safety
/// As [`with`]; `states` has `n` entries.
pub unsafe fn set_continuous_states(instance: *mut c_void, states: *const f64, n: usize) -> Status {
    // SAFETY: forwarded contract.
    let states = unsafe { slice(states, n) };
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            i.set_continuous_states(states.ok_or("fmi3SetContinuousStates: null array")?)
        })
    }
}

/// `fmi3GetContinuousStates`.
///
/// # Safety
/// As [`with`]; `states` has room for `n`.
pub unsafe fn get_continuous_states(instance: *mut c_void, states: *mut f64, n: usize) -> Status {
    // SAFETY: forwarded contract.
    let states = unsafe { slice_mut(states, n) };
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            i.continuous_states(states.ok_or("fmi3GetContinuousStates: null array")?)
        })
    }
}

/// `fmi3GetContinuousStateDerivatives`.
///
/// # Safety
/// As [`with`]; `derivatives` has room for `n`.
pub unsafe fn get_continuous_state_derivatives(
    instance: *mut c_void,
    derivatives: *mut f64,
    n: usize,
) -> Status {
    // SAFETY: forwarded contract.
    let derivatives = unsafe { slice_mut(derivatives, n) };
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            i.derivatives(derivatives.ok_or("fmi3GetContinuousStateDerivatives: null array")?)
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`.
///
/// # Safety
/// As [`with`]; `nominals` has room for `n`.
pub unsafe fn get_nominals_of_continuous_states(
    instance: *mut c_void,
    nominals: *mut f64,
    n: usize,
) -> Status {
    // SAFETY: forwarded contract.
    let nominals = unsafe { slice_mut(nominals, n) };
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |i| {
            i.nominals(nominals.ok_or("fmi3GetNominalsOfContinuousStates: null array")?)
        })
    }
}

/// `fmi3GetEventIndicators`: the model has none.
///
/// # Safety
/// As [`with`].
pub unsafe fn get_event_indicators(instance: *mut c_void, n: usize) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        with(instance, |_| {
            if n == 0 {
                Ok(())
            } else {
                Err(format!(
                    "{n} event indicators asked for, the model has none"
                ))
            }
        })
    }
}

/// `fmi3GetNumberOfEventIndicators`: 0.
///
/// # Safety
/// As [`with`]; `n` is null or writable.
pub unsafe fn get_number_of_event_indicators(instance: *mut c_void, n: *mut usize) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        put(n, 0);
        with(instance, |_| Ok(()))
    }
}

/// `fmi3GetNumberOfContinuousStates`.
///
/// # Safety
/// As [`with`]; `n` is null or writable.
pub unsafe fn get_number_of_continuous_states(instance: *mut c_void, n: *mut usize) -> Status {
    let mut count = 0;
    // SAFETY: forwarded contract.
    let status = unsafe {
        with(instance, |i| {
            count = i.state_count();
            Ok(())
        })
    };
    // SAFETY: forwarded contract.
    unsafe { put(n, count) };
    status
}

/// `fmi3DoStep`: never returns early, never asks for event handling or termination.
///
/// # Safety
/// As [`with`]; the flags and `last_successful_time` are null or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step(
    instance: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    let mut reached = current_communication_point;
    // SAFETY: forwarded contract.
    let status = unsafe {
        with(instance, |i| {
            let result = i.do_step(current_communication_point, communication_step_size);
            reached = i.time();
            result.map(|_| ())
        })
    };
    // SAFETY: forwarded contract.
    unsafe {
        put(event_handling_needed, false);
        put(terminate_simulation, false);
        put(early_return, false);
        put(last_successful_time, reached);
    }
    status
}
