//! The variable table and the unit definitions.

use emlog_ins_core::config::{ParamType, Quantity, PARAMETERS};
use emlog_ins_core::inputs::{InputType, InputVariability, INPUTS, N_INPUTS};
use emlog_ins_core::solution::{QuantityKind, OUTPUTS};
use emlog_ins_core::units::{DEG, DEG_PER_HOUR, MICRO_G};
use std::fmt;
use std::sync::OnceLock;

/// Value reference of the first parameter; parameter `i` of `PARAMETERS` is this + `i`.
pub const PARAMETER_VR_BASE: u32 = 1000;
/// Value reference of the first output; output `i` of `OUTPUTS` is this + `i`.
pub const OUTPUT_VR_BASE: u32 = 2000;
/// Value reference of the FMI 3.0 independent variable [`INDEPENDENT_NAME`] (the FMU's
/// time): not a variable of the table (FMI 2.0 has none), outside every block of it.
pub const INDEPENDENT_VR: u32 = 3000;
/// Name of the FMI 3.0 independent variable.
pub const INDEPENDENT_NAME: &str = "time";

/// FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `fmi2Real` (double).
    Real,
    /// `fmi2Integer` (int).
    Integer,
    /// `fmi2Boolean` (int, 0 or 1).
    Boolean,
}

impl VarType {
    /// The element name in `<ScalarVariable>` (`Real`, `Integer`, `Boolean`).
    pub fn xml_name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        }
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.xml_name())
    }
}

/// FMI `causality`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// Set before initialization, fixed afterwards.
    Parameter,
    /// Set by the environment, held over a communication step.
    Input,
    /// Computed by the FMU.
    Output,
}

impl Causality {
    /// The attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// FMI `variability`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// A parameter that may also be set between steps (the noise densities and the gate).
    Tunable,
    /// Changes only at communication points (Integer and Boolean variables).
    Discrete,
    /// A Real that may change at any time.
    Continuous,
}

impl Variability {
    /// The attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI `initial`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// Initialized with its start value.
    Exact,
    /// Computed during initialization (no start value).
    Calculated,
}

impl Initial {
    /// The attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }
    }
}

/// A start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// Real start value (SI).
    Real(f64),
    /// Integer start value.
    Integer(i32),
    /// Boolean start value.
    Boolean(bool),
}

impl Start {
    /// The attribute value as written in the XML (shortest round-trip decimal for reals).
    pub fn xml_value(&self) -> String {
        match self {
            Start::Real(v) => format_real(*v),
            Start::Integer(v) => v.to_string(),
            Start::Boolean(v) => v.to_string(),
        }
    }
}

/// Formats a double for the XML: the shortest decimal that reads back to the same bits.
pub(crate) fn format_real(v: f64) -> String {
    // `{:?}` is the shortest round-trip representation, with an exponent for very small or
    // large magnitudes ("1e-7"), both valid xs:double lexical forms.
    let s = format!("{v:?}");
    s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
}

/// What a variable is bound to inside the FMU (the get/set dispatch).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// Input `i` of the core's `INPUTS` (its value reference is `i`).
    Input(usize),
    /// Parameter `i` of `PARAMETERS` (read and written through its accessors on `Config`).
    Parameter(usize),
    /// Output `i` of `OUTPUTS` (read through its accessor on `Solution`).
    Output(usize),
}

/// One FMU variable: everything `<ScalarVariable>` says about it, and what it is bound to.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Structured name (`imu.gyro_x`).
    pub name: &'static str,
    /// FMI value reference (see the crate docs for the numbering).
    pub value_reference: u32,
    /// Base type.
    pub var_type: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial`, or `None` where the attribute is omitted (inputs).
    pub initial: Option<Initial>,
    /// Start value, or `None` (calculated outputs).
    pub start: Option<Start>,
    /// SI unit (Real only: FMI's Integer has none), defined in `<UnitDefinitions>`.
    pub unit: Option<&'static str>,
    /// Display unit (Real only), a `<DisplayUnit>` of `unit`.
    pub display_unit: Option<&'static str>,
    /// Smallest valid value (SI; an integer for an Integer variable).
    pub min: Option<f64>,
    /// Largest valid value (SI; an integer for an Integer variable).
    pub max: Option<f64>,
    /// One-line description.
    pub description: &'static str,
    /// What the FMU binds the variable to.
    pub role: Role,
}

/// A `<DisplayUnit>`: `display = factor · value + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    /// Name (`deg`).
    pub name: &'static str,
    /// Factor from the unit to the display unit.
    pub factor: f64,
}

/// A `<Unit>` with its `<BaseUnit>` exponents (SI base units plus rad) and display units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDefinition {
    /// Unit name as used in the `unit` attribute.
    pub name: &'static str,
    /// Integer exponents of (m, s, rad) in the `<BaseUnit>`, or `None` where the unit has no
    /// integer-exponent representation (the noise densities, m·s^-1.5 and rad·s^-0.5: FMI's
    /// exponents are integers) and is declared without a `<BaseUnit>` (the standard makes it
    /// optional); such a unit still has its display units.
    pub base: Option<BaseExponents>,
    /// Display units.
    pub display_units: &'static [DisplayUnit],
}

/// Exponents of a `<BaseUnit>` (only the ones this FMU needs; factor 1, offset 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BaseExponents {
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of rad.
    pub rad: i32,
}

const DEG_DISPLAY: DisplayUnit = DisplayUnit {
    name: "deg",
    factor: 1.0 / DEG,
};
const DEG_PER_HOUR_DISPLAY: DisplayUnit = DisplayUnit {
    name: "deg/h",
    factor: 1.0 / DEG_PER_HOUR,
};
const DEG_PER_SECOND_DISPLAY: DisplayUnit = DisplayUnit {
    name: "deg/s",
    factor: 1.0 / DEG,
};

/// Angle random walk: 1 rad/s/√Hz = 1 rad/√s = 60·(180/π) deg/√h.
const DEG_PER_SQRT_HOUR_DISPLAY: DisplayUnit = DisplayUnit {
    name: "deg/sqrt(h)",
    factor: 60.0 / DEG,
};
/// The rate density as the paper gives it: 1 rad/s/√Hz in deg/h/√Hz.
const DEG_PER_HOUR_SQRT_HZ_DISPLAY: DisplayUnit = DisplayUnit {
    name: "deg/h/sqrt(Hz)",
    factor: 1.0 / DEG_PER_HOUR,
};
/// 1 m/s²/√Hz in µg/√Hz (g = the standard gravity 9.80665 m/s²).
const MICRO_G_SQRT_HZ_DISPLAY: DisplayUnit = DisplayUnit {
    name: "ug/sqrt(Hz)",
    factor: 1.0 / MICRO_G,
};

const UNIT_TABLE: &[UnitDefinition] = &[
    UnitDefinition {
        name: "rad",
        base: Some(BaseExponents { m: 0, s: 0, rad: 1 }),
        display_units: &[DEG_DISPLAY],
    },
    UnitDefinition {
        name: "m",
        base: Some(BaseExponents { m: 1, s: 0, rad: 0 }),
        display_units: &[],
    },
    UnitDefinition {
        name: "m/s",
        base: Some(BaseExponents {
            m: 1,
            s: -1,
            rad: 0,
        }),
        display_units: &[],
    },
    UnitDefinition {
        name: "m/s2",
        base: Some(BaseExponents {
            m: 1,
            s: -2,
            rad: 0,
        }),
        display_units: &[],
    },
    UnitDefinition {
        name: "rad/s",
        base: Some(BaseExponents {
            m: 0,
            s: -1,
            rad: 1,
        }),
        display_units: &[DEG_PER_HOUR_DISPLAY, DEG_PER_SECOND_DISPLAY],
    },
    UnitDefinition {
        name: "m/s2/sqrt(Hz)",
        base: None,
        display_units: &[MICRO_G_SQRT_HZ_DISPLAY],
    },
    UnitDefinition {
        name: "rad/s/sqrt(Hz)",
        base: None,
        display_units: &[DEG_PER_SQRT_HOUR_DISPLAY, DEG_PER_HOUR_SQRT_HZ_DISPLAY],
    },
    UnitDefinition {
        name: "s",
        base: Some(BaseExponents { m: 0, s: 1, rad: 0 }),
        display_units: &[],
    },
    UnitDefinition {
        name: "1",
        base: Some(BaseExponents { m: 0, s: 0, rad: 0 }),
        display_units: &[],
    },
];

/// The unit definitions used by [`variables`], in a fixed order (only units that some
/// variable uses).
pub fn unit_definitions(vars: &[Variable]) -> Vec<UnitDefinition> {
    UNIT_TABLE
        .iter()
        .filter(|u| vars.iter().any(|v| v.unit == Some(u.name)))
        .copied()
        .collect()
}

/// The factor from `unit` to its display unit `display` (`None` if not defined).
pub fn display_unit_factor(unit: &str, display: &str) -> Option<f64> {
    UNIT_TABLE
        .iter()
        .find(|u| u.name == unit)?
        .display_units
        .iter()
        .find(|d| d.name == display)
        .map(|d| d.factor)
}

/// The display unit of a variable: deg for angles; for angular rates deg/h for the gyro
/// biases and their sigmas (the paper's unit) and deg/s for the rates themselves (the gyro
/// inputs and the `imu.max_gyro` limit); the noise densities as data sheets give them, the
/// gyro's as angle random walk in deg/√h, the accelerometer's in µg/√Hz.
fn display_unit_of(name: &str, q: Quantity) -> Option<&'static str> {
    match q {
        Quantity::Angle => Some("deg"),
        Quantity::AngularRate if name.contains("bias") => Some("deg/h"),
        Quantity::AngularRate => Some("deg/s"),
        Quantity::RateDensity => Some(DEG_PER_SQRT_HOUR_DISPLAY.name),
        Quantity::AccelDensity => Some(MICRO_G_SQRT_HZ_DISPLAY.name),
        _ => None,
    }
}

fn build() -> Vec<Variable> {
    assert!(PARAMETERS.len() < (OUTPUT_VR_BASE - PARAMETER_VR_BASE) as usize);
    assert!(OUTPUTS.len() < (INDEPENDENT_VR - OUTPUT_VR_BASE) as usize);
    assert!(N_INPUTS < PARAMETER_VR_BASE as usize);
    let mut vars = Vec::with_capacity(N_INPUTS + PARAMETERS.len() + OUTPUTS.len());
    for (i, input) in INPUTS.iter().enumerate() {
        let (var_type, start, unit, display_unit) = match input.ty {
            InputType::Real(q) => (
                VarType::Real,
                Start::Real(input.start),
                Some(q.unit()),
                display_unit_of(input.name, q),
            ),
            InputType::Boolean => (
                VarType::Boolean,
                Start::Boolean(input.start != 0.0),
                None,
                None,
            ),
        };
        vars.push(Variable {
            name: input.name,
            value_reference: i as u32,
            var_type,
            causality: Causality::Input,
            variability: match input.variability {
                InputVariability::Continuous => Variability::Continuous,
                InputVariability::Discrete => Variability::Discrete,
            },
            initial: None,
            start: Some(start),
            unit,
            display_unit,
            min: input.min,
            max: input.max,
            description: input.description,
            role: Role::Input(i),
        });
    }
    for (i, p) in PARAMETERS.iter().enumerate() {
        let (var_type, start, unit, display_unit) = match p.ty {
            ParamType::Real => (
                VarType::Real,
                Start::Real(p.default_value()),
                Some(p.unit()),
                display_unit_of(p.name, p.quantity),
            ),
            // Exact: an Integer parameter's accessor carries an i32 as f64.
            ParamType::Integer => (
                VarType::Integer,
                Start::Integer(p.default_value() as i32),
                None,
                None,
            ),
            // A Boolean parameter's accessor carries false as 0.0, true as 1.0.
            ParamType::Boolean => (
                VarType::Boolean,
                Start::Boolean(p.default_value() != 0.0),
                None,
                None,
            ),
        };
        // FMI's Boolean has no min or max.
        let (min, max) = match p.ty {
            ParamType::Boolean => (None, None),
            _ => (Some(p.min), Some(p.max)),
        };
        vars.push(Variable {
            name: p.name,
            value_reference: PARAMETER_VR_BASE + i as u32,
            var_type,
            causality: Causality::Parameter,
            variability: if p.is_tunable() {
                Variability::Tunable
            } else {
                Variability::Fixed
            },
            initial: Some(Initial::Exact),
            start: Some(start),
            unit,
            display_unit,
            min,
            max,
            description: p.description,
            role: Role::Parameter(i),
        });
    }
    for (i, o) in OUTPUTS.iter().enumerate() {
        let (var_type, variability, unit, display) = match o.kind {
            QuantityKind::Real(q) => (
                VarType::Real,
                Variability::Continuous,
                Some(q.unit()),
                display_unit_of(o.name, q),
            ),
            QuantityKind::Integer => (VarType::Integer, Variability::Discrete, None, None),
            QuantityKind::Boolean => (VarType::Boolean, Variability::Discrete, None, None),
        };
        vars.push(Variable {
            name: o.name,
            value_reference: OUTPUT_VR_BASE + i as u32,
            var_type,
            causality: Causality::Output,
            variability,
            initial: Some(Initial::Calculated),
            start: None,
            unit,
            display_unit: display,
            min: None,
            max: None,
            description: o.description,
            role: Role::Output(i),
        });
    }
    vars
}

struct Table {
    vars: Vec<Variable>,
    /// `dense[vr]` = index into `vars`, or `usize::MAX` (value references are small: O(1)
    /// lookups on the getters' and setters' hot path).
    dense: Vec<usize>,
    /// `roles[type][vr]`: the role of the variable of that type with reference `vr` (the
    /// getters' and setters' dispatch, without touching the variable records).
    roles: [Vec<Option<Role>>; 3],
}

/// Index of a type in `Table::roles`.
#[inline]
fn type_index(t: VarType) -> usize {
    match t {
        VarType::Real => 0,
        VarType::Integer => 1,
        VarType::Boolean => 2,
    }
}

#[inline]
fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| {
        let vars = build();
        let mut by_vr: Vec<(u32, usize)> = vars
            .iter()
            .enumerate()
            .map(|(i, v)| (v.value_reference, i))
            .collect();
        by_vr.sort_unstable();
        let max_vr = by_vr.last().map_or(0, |&(r, _)| r as usize);
        let mut dense = vec![usize::MAX; max_vr + 1];
        let mut roles: [Vec<Option<Role>>; 3] = std::array::from_fn(|_| vec![None; max_vr + 1]);
        for &(r, i) in &by_vr {
            dense[r as usize] = i;
            roles[type_index(vars[i].var_type)][r as usize] = Some(vars[i].role);
        }
        Table { vars, dense, roles }
    })
}

/// Every variable, in `<ModelVariables>` order (the 1-based XML index of `variables()[i]` is
/// `i + 1`). Built once from the core's tables; immutable.
pub fn variables() -> &'static [Variable] {
    &table().vars
}

/// Why a value reference cannot be used with a type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LookupError {
    /// No variable has this value reference.
    Unknown {
        /// The value reference.
        vr: u32,
        /// The type asked for.
        wanted: VarType,
    },
    /// The variable exists but has another type.
    WrongType {
        /// The value reference.
        vr: u32,
        /// The type asked for.
        wanted: VarType,
        /// The variable's name.
        name: &'static str,
        /// The variable's type.
        actual: VarType,
    },
}

impl LookupError {
    /// The message, with the type names of `version` (`Real` / `Float64`, …).
    pub fn message(&self, version: crate::FmiVersion) -> String {
        match self {
            LookupError::Unknown { vr, wanted } => {
                format!(
                    "unknown value reference {vr} (no {} variable has it)",
                    version.type_name(*wanted)
                )
            }
            LookupError::WrongType {
                vr,
                wanted,
                name,
                actual,
            } => format!(
                "value reference {vr} is {name}, a {} variable, not a {} variable",
                version.type_name(*actual),
                version.type_name(*wanted)
            ),
        }
    }
}

/// The FMI 2.0 message ([`LookupError::message`]).
impl fmt::Display for LookupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message(crate::FmiVersion::V2))
    }
}

impl std::error::Error for LookupError {}

/// The roles of the variables of type `t`, indexed by value reference: `roles(t)[vr]` is
/// `Some` exactly when [`lookup`]`(t, vr)` is `Ok`, and then that variable's role. The getters'
/// and setters' dispatch (a call's table fetched once, no variable record touched).
#[inline]
pub fn roles(t: VarType) -> &'static [Option<Role>] {
    &table().roles[type_index(t)]
}

/// The variable of type `wanted` with value reference `vr`.
#[inline]
pub fn lookup(wanted: VarType, vr: u32) -> Result<&'static Variable, LookupError> {
    let t = table();
    let v = t
        .dense
        .get(vr as usize)
        .filter(|&&i| i != usize::MAX)
        .map(|&i| &t.vars[i])
        .ok_or(LookupError::Unknown { vr, wanted })?;
    if v.var_type != wanted {
        return Err(LookupError::WrongType {
            vr,
            wanted,
            name: v.name,
            actual: v.var_type,
        });
    }
    Ok(v)
}
