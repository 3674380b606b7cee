//! `fmi3Get*` and `fmi3Set*` for every type of FMI 3.0: the arrays checked here (`vr[]`,
//! `values[]` and `nValues`, which is `nValueReferences` since every variable of this FMU is
//! a scalar), the values by the model (`Float64`, `Int32`, `Boolean`), the independent
//! variable `time` by the generic layer. The other types have no variables: a call with
//! value references is refused naming the first one.

use super::call;
use crate::fmi::call::{slice, slice_mut};
use crate::fmi::{Model, Outcome, Refusal};
use crate::fmi3::api::mask;
use crate::fmi3::*;
use emlog_ins_model_description::{self as md, fmi3_type_name, INDEPENDENT_NAME, INDEPENDENT_VR};

/// Checks `nValues` against `nValueReferences`.
fn check_count(nvr: usize, n_values: usize) -> Outcome {
    if nvr == n_values {
        Ok(())
    } else {
        Err(Refusal::error(format!(
            "nValues = {n_values} is not nValueReferences = {nvr} (every variable of this FMU is a scalar)"
        )))
    }
}

/// `vr[]` and `values[]` of a getter.
unsafe fn get_arrays<'a, T>(
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    n_values: usize,
) -> Outcome<(&'a [u32], &'a mut [T])> {
    let vrs = slice(vr, nvr, "valueReferences[]")?;
    let out = slice_mut(values, n_values, "values[]")?;
    check_count(nvr, n_values)?;
    Ok((vrs, out))
}

/// `vr[]` and `values[]` of a setter.
unsafe fn set_arrays<'a, T>(
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
) -> Outcome<(&'a [u32], &'a [T])> {
    let vrs = slice(vr, nvr, "valueReferences[]")?;
    let v = slice(values, n_values, "values[]")?;
    check_count(nvr, n_values)?;
    Ok((vrs, v))
}

/// Why `vr` is not a variable of type `wanted` (an FMI 3.0 type name).
#[cold]
fn not_of_type(wanted: &str, vr: u32) -> Refusal {
    if vr == INDEPENDENT_VR {
        return Refusal::error(format!(
            "value reference {vr} is {INDEPENDENT_NAME}, a Float64 variable, not a {wanted} variable"
        ));
    }
    match md::variables().iter().find(|v| v.value_reference == vr) {
        Some(v) => Refusal::error(format!(
            "value reference {vr} is {}, a {} variable, not a {wanted} variable",
            v.name,
            fmi3_type_name(v.var_type)
        )),
        None => Refusal::error(format!(
            "unknown value reference {vr} (this FMU has no {wanted} variables)"
        )),
    }
}

/// The refusal of any value reference of a type this FMU has no variables of.
fn none_of(wanted: &str, vrs: &[u32]) -> Outcome {
    match vrs.first() {
        None => Ok(()),
        Some(&vr) => Err(not_of_type(wanted, vr)),
    }
}

/// Refuses `time` among the value references of a type other than Float64.
fn no_time(wanted: &str, vrs: &[u32]) -> Outcome {
    match vrs.iter().find(|&&r| r == INDEPENDENT_VR) {
        Some(&vr) => Err(not_of_type(wanted, vr)),
        None => Ok(()),
    }
}

/// `fmi3GetFloat64`: `time`, inputs, parameters and Float64 outputs (outputs in
/// Initialization Mode are those of the filter built from the current parameters).
///
/// # Safety
/// `instance` is NULL or a living instance; `valueReferences` points at `nValueReferences`
/// elements and `values` at `nValues`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3GetFloat64", mask::GET, |inst| {
        let (vrs, out) = get_arrays(valueReferences, nValueReferences, values, nValues)?;
        let at = inst.phase();
        if !vrs.contains(&INDEPENDENT_VR) {
            return inst.sim.model.get_real(at, vrs, out);
        }
        // The model's variables first (all or nothing), then the time.
        let others: Vec<u32> = vrs
            .iter()
            .copied()
            .filter(|&r| r != INDEPENDENT_VR)
            .collect();
        let mut got = vec![0.0; others.len()];
        inst.sim.model.get_real(at, &others, &mut got)?;
        let mut got = got.into_iter();
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = if r == INDEPENDENT_VR {
                inst.sim.time
            } else {
                got.next().unwrap_or(f64::NAN)
            };
        }
        Ok(())
    })
}

/// `fmi3SetFloat64`: inputs (finite, within `imu.max_gyro`/`imu.max_accel`) at any time
/// before termination; parameters (finite) before `fmi3ExitInitializationMode`, the tunable
/// ones also between steps; not `time` nor outputs. All or nothing: a refused call changes no value.
///
/// # Safety
/// `instance` is NULL or a living instance; `valueReferences` points at `nValueReferences`
/// elements and `values` at `nValues`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3SetFloat64", mask::SET, |inst| {
        let (vrs, v) = set_arrays(valueReferences, nValueReferences, values, nValues)?;
        if vrs.contains(&INDEPENDENT_VR) {
            return Err(Refusal::error(format!(
                "{INDEPENDENT_NAME} (value reference {INDEPENDENT_VR}) is the independent variable and cannot be set (it advances in fmi3DoStep)"
            )));
        }
        inst.sim.model.set_real(inst.phase(), vrs, v)
    })
}

/// `fmi3GetInt32`: the Int32 parameters (`imu.input`, `input.policy`, `kf.max_rejections`,
/// `kf.reacquire_rejections`) and outputs (`kf.status` and the `kf.*` counters).
///
/// # Safety
/// As [`fmi3GetFloat64`].
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3GetInt32", mask::GET, |inst| {
        let (vrs, out) = get_arrays(valueReferences, nValueReferences, values, nValues)?;
        no_time("Int32", vrs)?;
        inst.sim.model.get_integer(inst.phase(), vrs, out)
    })
}

/// `fmi3SetInt32`: the Int32 parameters, as the Float64 ones (outputs cannot be set).
///
/// # Safety
/// As [`fmi3SetFloat64`].
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3SetInt32", mask::SET, |inst| {
        let (vrs, v) = set_arrays(valueReferences, nValueReferences, values, nValues)?;
        no_time("Int32", vrs)?;
        inst.sim.model.set_integer(inst.phase(), vrs, v)
    })
}

/// `fmi3GetBoolean`: the Boolean inputs `log.valid`, `fix.valid`, `log.lateral_valid`, the
/// Boolean parameters (`init.heading_unknown`) and outputs (`kf.aligned`).
///
/// # Safety
/// As [`fmi3GetFloat64`].
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3GetBoolean", mask::GET, |inst| {
        let (vrs, out) = get_arrays(valueReferences, nValueReferences, values, nValues)?;
        no_time("Boolean", vrs)?;
        inst.sim.model.get_boolean(inst.phase(), vrs, out)
    })
}

/// `fmi3SetBoolean`: the Boolean inputs `log.valid`, `fix.valid`, `log.lateral_valid`, and
/// the Boolean parameters (`init.heading_unknown`) as the Real ones (any non-zero byte is
/// true; outputs cannot be set).
///
/// # Safety
/// As [`fmi3SetFloat64`].
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3SetBoolean", mask::SET, |inst| {
        let (vrs, v) = set_arrays(valueReferences, nValueReferences, values, nValues)?;
        no_time("Boolean", vrs)?;
        inst.sim.model.set_boolean(inst.phase(), vrs, v)
    })
}

/// The getters and setters of the types this FMU has no variables of.
macro_rules! no_variables {
    ($($get:ident, $set:ident, $t:ty, $name:literal;)*) => {$(
        #[doc = concat!("`", stringify!($get), "`: there are no ", $name, " variables (any value reference is refused).")]
        ///
        /// # Safety
        /// As [`fmi3GetFloat64`].
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            call(instance, stringify!($get), mask::GET, |_| {
                let (vrs, _) = get_arrays(valueReferences, nValueReferences, values, nValues)?;
                none_of($name, vrs)
            })
        }

        #[doc = concat!("`", stringify!($set), "`: there are no ", $name, " variables (any value reference is refused).")]
        ///
        /// # Safety
        /// As [`fmi3SetFloat64`].
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            call(instance, stringify!($set), mask::SET, |_| {
                let (vrs, _) = set_arrays(valueReferences, nValueReferences, values, nValues)?;
                none_of($name, vrs)
            })
        }
    )*};
}

no_variables! {
    fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32";
    fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32";
    fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64";
    fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64";
    fmi3GetString, fmi3SetString, fmi3String, "String";
}

/// `fmi3GetBinary`: there are no Binary variables (any value reference is refused).
///
/// # Safety
/// `instance` is NULL or a living instance; `valueReferences` points at `nValueReferences`
/// elements, `valueSizes` and `values` at `nValues`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3GetBinary", mask::GET, |_| {
        let (vrs, _) = get_arrays(valueReferences, nValueReferences, values, nValues)?;
        slice_mut(valueSizes, nValues, "valueSizes[]")?;
        none_of("Binary", vrs)
    })
}

/// `fmi3SetBinary`: there are no Binary variables (any value reference is refused).
///
/// # Safety
/// As [`fmi3GetBinary`], the arrays readable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    call(instance, "fmi3SetBinary", mask::SET, |_| {
        let (vrs, _) = set_arrays(valueReferences, nValueReferences, values, nValues)?;
        slice(valueSizes, nValues, "valueSizes[]")?;
        none_of("Binary", vrs)
    })
}

/// `fmi3GetClock`: there are no clocks (any value reference is refused).
///
/// # Safety
/// `instance` is NULL or a living instance; the arrays have `nValueReferences` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    call(instance, "fmi3GetClock", mask::GET, |_| {
        let (vrs, _) = get_arrays(valueReferences, nValueReferences, values, nValueReferences)?;
        none_of("Clock", vrs)
    })
}

/// `fmi3SetClock`: there are no clocks (any value reference is refused).
///
/// # Safety
/// As [`fmi3GetClock`], the arrays readable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    call(instance, "fmi3SetClock", mask::SET, |_| {
        let (vrs, _) = set_arrays(valueReferences, nValueReferences, values, nValueReferences)?;
        none_of("Clock", vrs)
    })
}
