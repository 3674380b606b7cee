//! `EmLogInsConfig`: the core [`Config`] for C, one `double` per Real parameter, one
//! `int32_t` per Integer parameter and one `bool` per Boolean parameter. The struct and its
//! conversions are written from the core's list of parameters
//! ([`emlog_ins_core::parameter_table!`], the list behind [`PARAMETERS`]), so that its fields
//! are the core's parameters in their order; the C header's declaration is written from
//! [`PARAMETERS`] (see `tests/header.rs`).

use crate::status::{EmLogInsStatus, Failure};
use emlog_ins_core::config::{
    Config, ConfigError, ParamSpec, ParamType, QuaternionBlock, PARAMETERS,
};
use std::mem::size_of;

/// Writes [`EmLogInsConfig`] and its conversions from the rows of the core's parameter list.
macro_rules! c_config {
    ($(($field:ident, $name:literal, $ty:ident, $($row:tt)*)),+ $(,)?) => {
        /// The filter parameters for C, SI units: `struct_size`, then one field per parameter
        /// of the core's [`PARAMETERS`] (the FMU's parameters), in their order, named like the
        /// parameter with `_` for `.` (`init.latitude` is `init_latitude`). The C header
        /// documents each field with its description, unit and range.
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct EmLogInsConfig {
            /// Size of this struct in bytes, `sizeof(EmLogInsConfig)`; set by
            /// `emlog_ins_config_default()`. Functions taking the struct refuse another value
            /// with `EMLOG_INS_ERROR_VERSION_MISMATCH`.
            pub struct_size: u32,
            $(
                #[doc = concat!("The parameter `", $name, "`.")]
                pub $field: emlog_ins_core::param_type!($ty),
            )+
        }

        /// Every field's offset, parameter type and parameter name.
        const FIELD_TYPES: &[(usize, &str, &str)] = &[$(
            (std::mem::offset_of!(EmLogInsConfig, $field), stringify!($ty), $name),
        )+];

        impl EmLogInsConfig {
            /// The C config of a core configuration (the analysis-only `quaternion_block` is
            /// not carried: the C ABI always uses the derived linearisation).
            pub fn from_core(c: &Config) -> Self {
                EmLogInsConfig {
                    struct_size: CONFIG_SIZE,
                    $($field: c.$field,)+
                }
            }

            /// The core configuration of this C config (not validated).
            pub fn to_core(&self) -> Config {
                Config {
                    $($field: self.$field,)+
                    quaternion_block: QuaternionBlock::Derived,
                }
            }
        }
    };
}

emlog_ins_core::parameter_table!(c_config);

/// `sizeof(EmLogInsConfig)` as stored in [`EmLogInsConfig::struct_size`].
pub(crate) const CONFIG_SIZE: u32 = size_of::<EmLogInsConfig>() as u32;

/// Checks that every `bool` field (a Boolean parameter) of the C config at `cfg` holds 0 or
/// 1: a C program may have written another byte there (`memset`, a `memcpy` of other data),
/// which is no Rust `bool`, so the bytes are checked before the struct is read.
///
/// # Safety
/// `cfg` points to `size_of::<EmLogInsConfig>()` readable bytes.
pub(crate) unsafe fn check_flags(cfg: *const EmLogInsConfig) -> Result<(), Failure> {
    for &(offset, ty, name) in FIELD_TYPES {
        if ty == "Boolean" {
            // SAFETY: within the struct's bytes, by the contract.
            let b = unsafe { cfg.cast::<u8>().add(offset).read() };
            if b > 1 {
                let e = ConfigError::NotBoolean {
                    name,
                    value: f64::from(b),
                };
                return Err(Failure::new(
                    EmLogInsStatus::EMLOG_INS_ERROR_INVALID_CONFIG,
                    c_message(&e),
                ));
            }
        }
    }
    Ok(())
}

/// Finds a parameter by its dotted name (`init.latitude`) or its C field name
/// (`init_latitude`, the dotted name with `_` for `.`).
pub fn find_parameter(name: &str) -> Option<&'static ParamSpec> {
    let field_of = |dotted: &str| {
        dotted.len() == name.len()
            && dotted
                .bytes()
                .zip(name.bytes())
                .all(|(d, n)| d == n || (d == b'.' && n == b'_'))
    };
    PARAMETERS.iter().find(|p| field_of(p.name))
}

impl EmLogInsConfig {
    /// The parameter `name` (as for [`find_parameter`]).
    pub fn get(&self, name: &str) -> Result<f64, ConfigError> {
        Ok((known(name)?.get)(&self.to_core()))
    }

    /// Sets the parameter `name` (as for [`find_parameter`]; no range check: [`validate`]
    /// does that; an Integer parameter refuses a value that is not an integer); an unknown
    /// name or a refused value leaves `self` unchanged.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ConfigError> {
        let mut core = self.to_core();
        known(name)?.assign(&mut core, value)?;
        *self = EmLogInsConfig {
            struct_size: self.struct_size,
            ..EmLogInsConfig::from_core(&core)
        };
        Ok(())
    }
}

/// [`find_parameter`], or the error naming the unknown parameter.
fn known(name: &str) -> Result<&'static ParamSpec, ConfigError> {
    find_parameter(name).ok_or_else(|| ConfigError::UnknownParameter(name.to_owned()))
}

/// The text of a configuration error for a C user: the bad field in its C spelling
/// (`EmLogInsConfig.init_latitude`), its value, valid range and unit, and the parameter it is
/// (dotted name and description), all from the core's parameter table.
pub(crate) fn c_message(e: &ConfigError) -> String {
    let name = match e {
        ConfigError::NotFinite { name }
        | ConfigError::OutOfRange { name, .. }
        | ConfigError::NotInteger { name, .. }
        | ConfigError::NotBoolean { name, .. }
        | ConfigError::NotTunable { name } => *name,
        ConfigError::UnknownParameter(name) => {
            return format!("no parameter is named {name:?} (dotted or C field name)");
        }
    };
    let field = format!("EmLogInsConfig.{}", name.replace('.', "_"));
    let Some(p) = find_parameter(name) else {
        return format!("{field}: {e}");
    };
    let unit = match p.unit() {
        "1" | "" => String::new(),
        u => format!(" {u}"),
    };
    let range = match p.ty {
        ParamType::Boolean => "0 (false) or 1 (true)".to_owned(),
        _ => format!("[{}, {}]{unit}", p.min, p.max),
    };
    let about = format!("(the parameter {name}: {})", p.description);
    match e {
        ConfigError::OutOfRange { value, .. } => {
            format!("{field} = {value}{unit} is outside {range} {about}")
        }
        ConfigError::NotInteger { value, .. } => {
            format!("{field} = {value} is not an integer, valid: integers in {range} {about}")
        }
        ConfigError::NotBoolean { value, .. } => {
            format!("{field} = {value} is not a Boolean, valid: {range} {about}")
        }
        ConfigError::NotTunable { .. } => format!("{field}: {e} {about}"),
        _ => format!("{field} is not finite, valid: {range} {about}"),
    }
}

/// Validates a C config (the core's range checks) and returns its core configuration.
pub fn validate(c: &EmLogInsConfig) -> Result<Config, ConfigError> {
    let core = c.to_core();
    core.validate()?;
    Ok(core)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_are_found_by_dotted_and_by_field_name() {
        for p in PARAMETERS {
            assert_eq!(find_parameter(p.name).unwrap().name, p.name);
            let field = p.name.replace('.', "_");
            assert_eq!(find_parameter(&field).unwrap().name, p.name);
        }
        for bad in [
            "no.such",
            "",
            "init",
            "init.latitudes",
            "init-latitude",
            "init.v.north",
        ] {
            assert!(find_parameter(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn every_field_converts_to_the_core_parameter_of_its_name() {
        let d = EmLogInsConfig::from_core(&Config::default());
        for (i, p) in PARAMETERS.iter().enumerate() {
            let mut c = d;
            let v = match p.ty {
                ParamType::Boolean => 1.0 - p.default_value(),
                _ => 1000.0 + i as f64,
            };
            c.set(p.name, v).unwrap();
            let core = c.to_core();
            assert_eq!(core.get(p.name), Some(v), "{}", p.name);
            assert_eq!(EmLogInsConfig::from_core(&core), c, "{}", p.name);
            for q in PARAMETERS.iter().filter(|q| q.name != p.name) {
                assert_eq!(
                    c.get(q.name),
                    d.get(q.name),
                    "{} changed {}",
                    p.name,
                    q.name
                );
            }
        }
        let mut c = d;
        assert!(matches!(
            c.set("no.such", 1.0),
            Err(ConfigError::UnknownParameter(_))
        ));
        assert_eq!(c, d);
    }

    #[test]
    fn defaults_are_the_core_defaults() {
        let d = EmLogInsConfig::from_core(&Config::default());
        assert_eq!(d.struct_size as usize, size_of::<EmLogInsConfig>());
        // struct_size, then one double per Real parameter, one int32_t per Integer parameter
        // and one bool per Boolean parameter, each at its natural alignment, the whole padded
        // to a double's.
        let mut end = size_of::<u32>();
        for p in PARAMETERS {
            let size = match p.ty {
                ParamType::Real => size_of::<f64>(),
                ParamType::Integer => size_of::<i32>(),
                ParamType::Boolean => size_of::<bool>(),
            };
            end = end.next_multiple_of(size) + size;
        }
        assert_eq!(size_of::<EmLogInsConfig>(), end.next_multiple_of(8));
        for p in PARAMETERS {
            assert_eq!(d.get(p.name), Ok(p.default_value()), "{}", p.name);
        }
        assert!(validate(&d).is_ok());
    }
}
