//! What the filter reports: the one table of reported quantities ([`QUANTITIES`]) and the
//! solution types it defines.
//!
//! Each row of the table below is one reported quantity: its dotted name (`nav.latitude`),
//! the field of the group struct that holds it, its kind and SI unit, a one-line description
//! (frame and convention), its place among the FMU's outputs and, for a 1σ or an estimate, the
//! error-state group it belongs to. The macro that reads the table writes the group structs
//! ([`NavSolution`], [`EstimateSolution`], [`SigmaSolution`], [`KfSolution`], all `#[repr(C)]`,
//! so the C library uses them as they are) and the rows of [`QUANTITIES`]; everything else —
//! the FMU's outputs ([`OUTPUTS`]), the C header's solution structs ([`GROUPS`]), the CLI's CSV
//! columns, `summary.json` keys and the Monte Carlo components — is derived from those.
//!
//! The solution is computed by group ([`Group`]): a caller that needs only the navigation
//! solution asks for that group alone (`Filter::nav_solution`).

use crate::config::Quantity;
use crate::state::StateGroup;

/// A group of reported quantities, computed together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Group {
    /// The navigation solution (`nav.*`): position, velocity, attitude.
    Nav,
    /// The sensor-error and current estimates (`est.*`).
    Estimates,
    /// The 1σ of the errors (`sigma.*`).
    Sigma,
    /// The Kalman filter's counters, status and last innovation (`kf.*`).
    Kf,
    /// The status of each aiding source (`aid.*`: [`AidSolution`]).
    Aid,
}

impl Group {
    /// Every group, in the order of [`Solution`]'s fields.
    pub const ALL: [Group; 5] = [
        Group::Nav,
        Group::Estimates,
        Group::Sigma,
        Group::Kf,
        Group::Aid,
    ];

    /// Position in [`Group::ALL`] (a bit index for caches of computed groups).
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// How a quantity is represented.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuantityKind {
    /// A real number of the given physical quantity (SI unit).
    Real(Quantity),
    /// An integer counter or code (exact in an `f64`).
    Integer,
    /// A flag (a `bool` field; `0.0` or `1.0` as an `f64`).
    Boolean,
}

impl QuantityKind {
    /// The SI unit string (`"1"` for integers and flags).
    pub fn unit(self) -> &'static str {
        match self {
            QuantityKind::Real(q) => q.unit(),
            QuantityKind::Integer | QuantityKind::Boolean => "1",
        }
    }
}

/// A field of a group struct as `f64` (integers exact, a flag `0.0` or `1.0`): the
/// quantities' accessors.
trait AsF64: Copy {
    fn as_f64(self) -> f64;
}

macro_rules! as_f64_by_cast {
    ($($t:ty),+) => {
        $(impl AsF64 for $t {
            #[inline(always)]
            fn as_f64(self) -> f64 {
                self as f64
            }
        })+
    };
}
as_f64_by_cast!(f64, u64, i32);

impl AsF64 for bool {
    #[inline(always)]
    fn as_f64(self) -> f64 {
        u8::from(self) as f64
    }
}

/// One reported quantity (one row of the table).
#[derive(Clone, Copy)]
pub struct QuantitySpec {
    /// Dotted name (`nav.latitude`): the FMU variable, the C field's documentation, the CLI's
    /// column.
    pub name: &'static str,
    /// The group that computes it.
    pub group: Group,
    /// The field of the group struct that holds it, as written in C (`latitude`, `q[0]`).
    pub field: &'static str,
    /// Real (with its quantity), integer or Boolean.
    pub kind: QuantityKind,
    /// One-line description (frame and convention).
    pub description: &'static str,
    /// Position among the FMU's outputs (value reference = output base + this), or `None` with
    /// the reason in [`QuantitySpec::not_in_fmu`].
    pub fmu: Option<usize>,
    /// Why the quantity is not an FMU output (empty when it is).
    pub not_in_fmu: &'static str,
    /// The error-state group whose error this quantity estimates or bounds (the Monte Carlo's
    /// consistency groups), if any.
    pub state_group: Option<StateGroup>,
    /// Reads the value from a solution in which its group is computed.
    pub get: fn(&Solution) -> f64,
}

impl std::fmt::Debug for QuantitySpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QuantitySpec")
            .field("name", &self.name)
            .finish()
    }
}

impl QuantitySpec {
    /// The SI unit string.
    pub fn unit(&self) -> &'static str {
        self.kind.unit()
    }

    /// The name without its group prefix (`latitude` for `nav.latitude`).
    pub fn short_name(&self) -> &'static str {
        match self.name.split_once('.') {
            Some((_, s)) => s,
            None => self.name,
        }
    }
}

/// One field of a group struct, for writers of other languages' declarations (the C header).
#[derive(Clone, Copy, Debug)]
pub struct FieldSpec {
    /// The field's name.
    pub name: &'static str,
    /// Its Rust type as written in the table (`f64`, `u64`, `i32`, `bool`, `[f64; 4]`).
    pub rust_type: &'static str,
    /// The names of the quantities it holds (one, or one per array element).
    pub quantities: &'static [&'static str],
}

/// One group struct, for writers of other languages' declarations.
#[derive(Clone, Copy, Debug)]
pub struct GroupSpec {
    /// The group.
    pub group: Group,
    /// The Rust struct's name (`NavSolution`).
    pub rust_name: &'static str,
    /// The struct's field in [`Solution`] (`nav`), also the quantities' name prefix.
    pub prefix: &'static str,
    /// The struct's documentation.
    pub doc: &'static str,
    /// Its fields, in declaration (memory) order.
    pub fields: &'static [FieldSpec],
}

macro_rules! kind {
    (Integer) => {
        QuantityKind::Integer
    };
    (Boolean) => {
        QuantityKind::Boolean
    };
    ($q:ident) => {
        QuantityKind::Real(Quantity::$q)
    };
}

macro_rules! state_group {
    (-) => {
        None
    };
    ($g:ident) => {
        Some(StateGroup::$g)
    };
}

/// Reads the table: per group, `prefix: StructName, Group { rows }`; per field,
/// `field: type => [(name, fmu output index, kind, state group or -, description), ...]`
/// with one element per quantity (several for an array field, each with its index).
macro_rules! reported_quantities {
    ($(
        $(#[doc = $gdoc:literal])+
        $prefix:ident: $gty:ident, $group:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident: $fty:tt => [$((
                    $elem:ident $([$idx:literal])?, $ord:literal, $kind:ident, $sg:tt, $desc:literal
                )),+ $(,)?]
            ),+ $(,)?
        }
    )+) => {
        $(
            $(#[doc = $gdoc])+
            #[repr(C)]
            #[derive(Clone, Copy, Debug, Default, PartialEq)]
            pub struct $gty {
                $(
                    $(#[doc = concat!("`", stringify!($prefix), ".", stringify!($elem), "`: ", $desc, ".")])+
                    $(#[doc = $fdoc])*
                    pub $field: $fty,
                )+
            }
        )+

        /// The quantities of the groups of this table (the aiding sources' follow,
        /// [`AID_QUANTITIES`]).
        const BASE_QUANTITIES: &[QuantitySpec] = &[
            QuantitySpec {
                name: "time",
                group: Group::Nav,
                field: "time",
                kind: QuantityKind::Real(Quantity::Time),
                description: "time since the filter started (the sum of the accepted steps' dt)",
                fmu: None,
                not_in_fmu: "the FMU's own independent variable (FMI time) is this time plus the start time",
                state_group: None,
                get: |s| s.time,
            },
            $($($(QuantitySpec {
                name: concat!(stringify!($prefix), ".", stringify!($elem)),
                group: Group::$group,
                field: concat!(stringify!($field) $(, "[", stringify!($idx), "]")?),
                kind: kind!($kind),
                description: $desc,
                fmu: Some($ord),
                not_in_fmu: "",
                state_group: state_group!($sg),
                get: |s| AsF64::as_f64(s.$prefix.$field$([$idx])?),
            },)+)+)+
        ];

        /// The group structs of this table (the aiding sources' follows, [`AID_GROUP`]).
        const BASE_GROUPS: &[GroupSpec] = &[$(GroupSpec {
            group: Group::$group,
            rust_name: stringify!($gty),
            prefix: stringify!($prefix),
            doc: concat!($($gdoc, "\n"),+),
            fields: &[$(FieldSpec {
                name: stringify!($field),
                rust_type: stringify!($fty),
                quantities: &[$(concat!(stringify!($prefix), ".", stringify!($elem))),+],
            }),+],
        }),+];
    };
}

reported_quantities! {
    /// Navigation solution of the INS. Angles of the body frame b (x forward, y starboard,
    /// z down) relative to local-level NED n.
    nav: NavSolution, Nav {
        latitude: f64 => [(latitude, 0, Angle, -, "INS geodetic latitude (WGS-84)")],
        longitude: f64 => [(longitude, 1, Angle, -, "INS longitude")],
        height: f64 => [(height, 2, Length, -, "INS height above the WGS-84 ellipsoid (held at init.height)")],
        v_north: f64 => [(v_north, 3, Velocity, -, "INS velocity over ground, north")],
        v_east: f64 => [(v_east, 4, Velocity, -, "INS velocity over ground, east")],
        v_down: f64 => [(v_down, 5, Velocity, -, "INS velocity over ground, down (held at 0)")],
        roll: f64 => [(roll, 6, Angle, -, "INS roll (body x about NED)")],
        pitch: f64 => [(pitch, 7, Angle, -, "INS pitch")],
        heading: f64 => [(heading, 8, Angle, -, "INS heading from north, positive east, in (-pi, pi]")],
        /// Scalar part first.
        q: [f64; 4] => [
            (q0[0], 9, Ratio, -, "body-to-NED attitude quaternion, scalar part"),
            (q1[1], 10, Ratio, -, "body-to-NED attitude quaternion, x part"),
            (q2[2], 11, Ratio, -, "body-to-NED attitude quaternion, y part"),
            (q3[3], 12, Ratio, -, "body-to-NED attitude quaternion, z part"),
        ],
    }

    /// The filter's estimates of the sensor errors (measured = true + bias; for the log,
    /// measured = (1 + scale factor) · true + bias) and of the sea current.
    est: EstimateSolution, Estimates {
        accel_bias_x: f64 => [(accel_bias_x, 13, Acceleration, AccelBias, "estimated accelerometer bias, body x (measured = true + bias)")],
        accel_bias_y: f64 => [(accel_bias_y, 14, Acceleration, AccelBias, "estimated accelerometer bias, body y (measured = true + bias)")],
        gyro_bias_x: f64 => [(gyro_bias_x, 15, AngularRate, GyroBias, "estimated gyro bias, body x (measured = true + bias)")],
        gyro_bias_y: f64 => [(gyro_bias_y, 16, AngularRate, GyroBias, "estimated gyro bias, body y (measured = true + bias)")],
        gyro_bias_z: f64 => [(gyro_bias_z, 17, AngularRate, GyroBias, "estimated gyro bias, body z (measured = true + bias)")],
        log_scale_factor: f64 => [(log_scale_factor, 18, Ratio, Log, "estimated log scale-factor error (measured = (1 + sf) true + bias)")],
        log_bias: f64 => [(log_bias, 19, Velocity, Log, "estimated log bias (measured = (1 + sf) true + bias)")],
        current_north: f64 => [(current_north, 20, Velocity, Current, "estimated sea current (water over ground), north")],
        current_east: f64 => [(current_east, 21, Velocity, Current, "estimated sea current (water over ground), east")],
    }

    /// The filter's 1σ of each error, in the unit of the quantity (attitude in rad).
    sigma: SigmaSolution, Sigma {
        v_north: f64 => [(v_north, 22, Velocity, Velocity, "1-sigma of the north velocity error")],
        v_east: f64 => [(v_east, 23, Velocity, Velocity, "1-sigma of the east velocity error")],
        roll: f64 => [(roll, 24, Angle, Attitude, "1-sigma of the roll error")],
        pitch: f64 => [(pitch, 25, Angle, Attitude, "1-sigma of the pitch error")],
        heading: f64 => [(heading, 26, Angle, Attitude, "1-sigma of the heading error")],
        accel_bias_x: f64 => [(accel_bias_x, 27, Acceleration, AccelBias, "1-sigma of the accelerometer bias x error")],
        accel_bias_y: f64 => [(accel_bias_y, 28, Acceleration, AccelBias, "1-sigma of the accelerometer bias y error")],
        gyro_bias_x: f64 => [(gyro_bias_x, 29, AngularRate, GyroBias, "1-sigma of the gyro bias x error")],
        gyro_bias_y: f64 => [(gyro_bias_y, 30, AngularRate, GyroBias, "1-sigma of the gyro bias y error")],
        gyro_bias_z: f64 => [(gyro_bias_z, 31, AngularRate, GyroBias, "1-sigma of the gyro bias z error")],
        log_scale_factor: f64 => [(log_scale_factor, 32, Ratio, Log, "1-sigma of the log scale-factor error")],
        log_bias: f64 => [(log_bias, 33, Velocity, Log, "1-sigma of the log bias error")],
        current_north: f64 => [(current_north, 34, Velocity, Current, "1-sigma of the north current error")],
        current_east: f64 => [(current_east, 35, Velocity, Current, "1-sigma of the east current error")],
        position_north: f64 => [(position_north, 44, Length, Position, "1-sigma of the north position error")],
        position_east: f64 => [(position_east, 45, Length, Position, "1-sigma of the east position error")],
        position_horizontal: f64 => [(position_horizontal, 46, Length, -, "root-sum-square of the north and east position sigmas")],
    }

    /// Kalman-filter counters, status and the last innovation.
    kf: KfSolution, Kf {
        updates: u64 => [(updates, 36, Integer, -, "number of log updates applied (including those after the recovery rule)")],
        rejected: u64 => [(rejected, 37, Integer, -, "number of log updates rejected by the innovation gate")],
        consecutive_rejections: u64 => [(consecutive_rejections, 42, Integer, -, "log updates rejected in a row so far (0 after an applied update)")],
        repairs: u64 => [(repairs, 43, Integer, -, "number of covariance repairs so far")],
        status: i32 => [(status, 38, Integer, -, "0 normal, 1 coasting without log, 2 update rejected, 3 update accepted after the recovery rule re-inflated the log-bias and current variances, 4 covariance repaired, 5 position fix refused by its gate, 6 log re-acquired after a free-inertial gap by rescaling the INS covariance, 7 log refused as inconsistent with any plausible log bias and current, 8 an implausible input substituted in the last step")],
        innovation_north: f64 => [(innovation_north, 39, Velocity, -, "last log innovation, north")],
        innovation_east: f64 => [(innovation_east, 40, Velocity, -, "last log innovation, east")],
        nis: f64 => [(nis, 41, Ratio, -, "normalised innovation squared of the last log update")],
        fix_updates: u64 => [(fix_updates, 47, Integer, -, "number of position fixes applied")],
        fix_rejected: u64 => [(fix_rejected, 48, Integer, -, "number of position fixes refused by the fix gate")],
        bad_inputs: u64 => [(bad_inputs, 49, Integer, -, "number of steps in which an implausible or non-finite input was substituted (input.policy = 0: an IMU value by the last accepted one, a log reading treated as invalid)")],
        heading_hypotheses: u64 => [(heading_hypotheses, 77, Integer, -, "number of live heading hypotheses (1 when a single filter runs)")],
        aligned: bool => [(aligned, 78, Boolean, -, "the heading 1-sigma is below align.heading_sigma")],
    }
}

/// `aid.*.status`: no reading has reached the filter yet.
pub const AID_STATUS_NONE: i32 = 0;
/// `aid.*.status`: the last reading was fused.
pub const AID_STATUS_FUSED: i32 = 1;
/// `aid.*.status`: the last reading was refused (its gate, or the log's recovery rules).
pub const AID_STATUS_REFUSED: i32 = 2;
/// `aid.*.status`: the source had no valid reading when one was due (a log update while the
/// log, or its lateral reading, was flagged invalid).
pub const AID_STATUS_NO_READING: i32 = 3;
/// `aid.*.status`: the last reading was implausible and was not used (`input.policy` = 0).
pub const AID_STATUS_BAD_INPUT: i32 = 4;
/// Every `aid.*.status` value, in order (0, 1, …).
pub const AID_STATUS_VALUES: [i32; 5] = [
    AID_STATUS_NONE,
    AID_STATUS_FUSED,
    AID_STATUS_REFUSED,
    AID_STATUS_NO_READING,
    AID_STATUS_BAD_INPUT,
];

/// The status of one aiding source: the same record for every source (the log, a dual-axis
/// log's lateral reading, position fixes), as the `aid.<source>.*` outputs.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AidStatus {
    /// Readings fused so far.
    pub used: u64,
    /// Readings refused so far.
    pub refused: u64,
    /// What became of the last reading (`AID_STATUS_*`).
    pub status: i32,
    /// The last innovation z (the INS prediction minus the reading), north [m/s for the log,
    /// m for a fix].
    pub innovation_north: f64,
    /// The last innovation, east.
    pub innovation_east: f64,
    /// The predicted 1σ of the innovation (√ of the innovation covariance's diagonal), north.
    pub innovation_sigma_north: f64,
    /// The predicted 1σ of the innovation, east.
    pub innovation_sigma_east: f64,
    /// The last normalised innovation squared over the gate it was tested against (> 1:
    /// refused by the gate).
    pub test_ratio: f64,
    /// Time since the last fused reading (since the start before any) \[s\].
    pub time_since_used: f64,
}

/// The aiding sources' status records (`aid.*`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AidSolution {
    /// The E.M. log's update (`aid.log.*`).
    pub log: AidStatus,
    /// A dual-axis log's lateral reading (`aid.log_lateral.*`).
    pub log_lateral: AidStatus,
    /// Position fixes (`aid.fix.*`).
    pub fix: AidStatus,
}

/// The shape of [`AidStatus`]: per field, its name, Rust type, kind (`None`: the source's
/// innovation quantity) and description.
pub const AID_STATUS_FIELDS: [(&str, &str, Option<QuantityKind>, &str); 9] = [
    ("used", "u64", Some(QuantityKind::Integer), "number of readings fused"),
    ("refused", "u64", Some(QuantityKind::Integer), "number of readings refused (by the gate, or by the log's recovery rules)"),
    ("status", "i32", Some(QuantityKind::Integer), "what became of the last reading: 0 none yet, 1 fused, 2 refused, 3 no valid reading when one was due, 4 an implausible reading not used (input.policy = 0)"),
    ("innovation_north", "f64", None, "last innovation z (the INS prediction minus the source reading), north"),
    ("innovation_east", "f64", None, "last innovation z (the INS prediction minus the source reading), east"),
    ("innovation_sigma_north", "f64", None, "predicted 1-sigma of the last innovation, north"),
    ("innovation_sigma_east", "f64", None, "predicted 1-sigma of the last innovation, east"),
    ("test_ratio", "f64", Some(QuantityKind::Real(Quantity::Ratio)), "normalised innovation squared of the last reading over the gate it was tested against (> 1: refused by the gate)"),
    ("time_since_used", "f64", Some(QuantityKind::Real(Quantity::Time)), "time since the last fused reading (since the start before any)"),
];

/// Number of fields of [`AidStatus`].
pub const N_AID_FIELDS: usize = AID_STATUS_FIELDS.len();

/// One aiding source of [`AidSolution`]: its field there (also its name in `aid.<name>.*`),
/// the quantity of its innovation, and what its innovation is.
#[derive(Clone, Copy, Debug)]
pub struct AidSourceSpec {
    /// The field of [`AidSolution`] and the middle of its quantities' names.
    pub name: &'static str,
    /// The quantity of its innovation and innovation σ.
    pub innovation: Quantity,
    /// What the source is and what its innovation measures.
    pub description: &'static str,
    /// Reads its record.
    pub get: fn(&AidSolution) -> &AidStatus,
}

/// The aiding sources, in [`AidSolution`]'s field order.
pub const AID_SOURCES: [AidSourceSpec; 3] = [
    AidSourceSpec {
        name: "log",
        innovation: Quantity::Velocity,
        description: "E.M. log update (every kf.period): innovation of the INS ground velocity against the log's (with the current)",
        get: |a| &a.log,
    },
    AidSourceSpec {
        name: "log_lateral",
        innovation: Quantity::Velocity,
        description: "dual-axis log's lateral reading (fused in the log update, with it): the part of the log innovation along the body's starboard axis; its test ratio is the log update's",
        get: |a| &a.log_lateral,
    },
    AidSourceSpec {
        name: "fix",
        innovation: Quantity::Length,
        description: "position fix: innovation of the INS position against the fix",
        get: |a| &a.fix,
    },
];

/// The reported quantities of the aiding sources: `aid.<source>.<field>`, source by source
/// in [`AidSolution`]'s field order, each in [`AidStatus`]'s field order; their FMU outputs
/// follow those of [`BASE_QUANTITIES`].
macro_rules! aid_quantities {
    ($($s:ident),+; $($f:ident),+) => {
        aid_quantities!(@sources [$($s),+] [$($f),+]);
    };
    (@sources [$($s:ident),+] $fields:tt) => {
        /// Every aiding source's quantities (see [`AID_SOURCES`], [`AID_STATUS_FIELDS`]).
        const AID_QUANTITIES: [QuantitySpec; AID_SOURCES.len() * N_AID_FIELDS] =
            aid_rows([$(aid_quantities!(@getters $s $fields)),+]);
        /// Every aiding source's quantity names.
        const AID_NAMES: [[&str; N_AID_FIELDS]; AID_SOURCES.len()] =
            [$(aid_quantities!(@names $s $fields)),+];
        /// `<source>.<field>`: the member path of each aiding-source quantity in
        /// [`AidSolution`].
        const AID_FIELD_PATHS: [[&str; N_AID_FIELDS]; AID_SOURCES.len()] =
            [$(aid_quantities!(@paths $s $fields)),+];
    };
    (@paths $s:ident [$($f:ident),+]) => {
        [$(concat!(stringify!($s), ".", stringify!($f))),+]
    };
    (@getters $s:ident [$($f:ident),+]) => {
        [$(|s: &Solution| AsF64::as_f64(s.aid.$s.$f)),+]
    };
    (@names $s:ident [$($f:ident),+]) => {
        [$(concat!("aid.", stringify!($s), ".", stringify!($f))),+]
    };
}

aid_quantities!(
    log, log_lateral, fix;
    used, refused, status, innovation_north, innovation_east,
    innovation_sigma_north, innovation_sigma_east, test_ratio, time_since_used
);

/// The FMU output index of the first aiding-source quantity: their outputs are 50 … 76 (value
/// references 2050 … 2076, a contract); the base table's outputs are the indices below it
/// and, appended later, those after the aiding sources' (77 on).
const AID_FIRST_OUTPUT: usize = 50;

// The base table's outputs fill 0 … AID_FIRST_OUTPUT - 1 (a gap or a repeated index anywhere
// fails `fmu_outputs`; this names the aiding block's place).
const _: () = assert!(
    count_base_outputs_below(AID_FIRST_OUTPUT) == AID_FIRST_OUTPUT,
    "the base outputs must fill the indices below the aiding sources' block"
);

/// The number of the base table's outputs with an index below `end`.
const fn count_base_outputs_below(end: usize) -> usize {
    let mut n = 0;
    let mut k = 0;
    while k < BASE_QUANTITIES.len() {
        if let Some(i) = BASE_QUANTITIES[k].fmu {
            if i < end {
                n += 1;
            }
        }
        k += 1;
    }
    n
}

/// A quantity's accessor.
type Getter = fn(&Solution) -> f64;

/// The aiding sources' rows from their getters (names and kinds from [`AID_NAMES`],
/// [`AID_SOURCES`] and [`AID_STATUS_FIELDS`]).
const fn aid_rows(
    getters: [[Getter; N_AID_FIELDS]; AID_SOURCES.len()],
) -> [QuantitySpec; AID_SOURCES.len() * N_AID_FIELDS] {
    let mut out = [BASE_QUANTITIES[0]; AID_SOURCES.len() * N_AID_FIELDS];
    let mut s = 0;
    while s < AID_SOURCES.len() {
        let mut k = 0;
        while k < N_AID_FIELDS {
            let (field, _, kind, description) = AID_STATUS_FIELDS[k];
            let i = s * N_AID_FIELDS + k;
            out[i] = QuantitySpec {
                name: AID_NAMES[s][k],
                group: Group::Aid,
                field: AID_FIELD_PATHS[s][k],
                kind: match kind {
                    Some(kind) => kind,
                    None => QuantityKind::Real(AID_SOURCES[s].innovation),
                },
                description,
                fmu: Some(AID_FIRST_OUTPUT + i),
                not_in_fmu: "",
                state_group: None,
                get: getters[s][k],
            };
            let _ = field;
            k += 1;
        }
        s += 1;
    }
    out
}

/// Every reported quantity, group by group in field (memory) order: the base table's, then
/// the aiding sources'. The FMU's outputs are those with an output index, in that index's
/// order ([`OUTPUTS`]).
pub const QUANTITIES: &[QuantitySpec] = &concat_quantities();

const fn concat_quantities() -> [QuantitySpec; BASE_QUANTITIES.len() + AID_QUANTITIES.len()] {
    let mut out = [BASE_QUANTITIES[0]; BASE_QUANTITIES.len() + AID_QUANTITIES.len()];
    let mut k = 0;
    while k < BASE_QUANTITIES.len() {
        out[k] = BASE_QUANTITIES[k];
        k += 1;
    }
    while k < out.len() {
        out[k] = AID_QUANTITIES[k - BASE_QUANTITIES.len()];
        k += 1;
    }
    out
}

/// The fields of [`AidSolution`], one [`AidStatus`] per source.
const AID_FIELDS: [FieldSpec; AID_SOURCES.len()] = {
    let mut out = [FieldSpec {
        name: "",
        rust_type: "AidStatus",
        quantities: &[],
    }; AID_SOURCES.len()];
    let mut s = 0;
    while s < AID_SOURCES.len() {
        out[s].name = AID_SOURCES[s].name;
        out[s].quantities = &AID_NAMES[s];
        s += 1;
    }
    out
};

/// The aiding-source group's struct, for writers of other languages' declarations.
pub const AID_GROUP: GroupSpec = GroupSpec {
    group: Group::Aid,
    rust_name: "AidSolution",
    prefix: "aid",
    doc: "The status of each aiding source, one AidStatus record per source.\n",
    fields: &AID_FIELDS,
};

/// The group structs, for writers of other languages' declarations (the C header).
pub const GROUPS: &[GroupSpec] = &concat_groups();

const fn concat_groups() -> [GroupSpec; BASE_GROUPS.len() + 1] {
    let mut out = [AID_GROUP; BASE_GROUPS.len() + 1];
    let mut k = 0;
    while k < BASE_GROUPS.len() {
        out[k] = BASE_GROUPS[k];
        k += 1;
    }
    out
}

/// Everything the filter reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Solution {
    /// Time since the filter started \[s\].
    pub time: f64,
    /// Navigation solution.
    pub nav: NavSolution,
    /// Sensor-error and current estimates.
    pub est: EstimateSolution,
    /// 1σ of the errors.
    pub sigma: SigmaSolution,
    /// Kalman-filter status.
    pub kf: KfSolution,
    /// The aiding sources' status.
    pub aid: AidSolution,
}

/// Number of FMU outputs.
pub const N_OUTPUTS: usize = count_outputs();

const fn count_outputs() -> usize {
    let mut n = 0;
    let mut k = 0;
    while k < QUANTITIES.len() {
        if QUANTITIES[k].fmu.is_some() {
            n += 1;
        }
        k += 1;
    }
    n
}

/// The FMU's outputs: the quantities with an output index, in that order (value reference =
/// output base + position). A gap or a repeated index fails to compile.
pub const OUTPUTS: [QuantitySpec; N_OUTPUTS] = fmu_outputs();

const fn fmu_outputs() -> [QuantitySpec; N_OUTPUTS] {
    let mut out = [QUANTITIES[0]; N_OUTPUTS];
    let mut filled = [false; N_OUTPUTS];
    let mut k = 0;
    while k < QUANTITIES.len() {
        if let Some(i) = QUANTITIES[k].fmu {
            assert!(
                i < N_OUTPUTS,
                "FMU output index beyond the number of outputs"
            );
            assert!(!filled[i], "FMU output index used twice");
            out[i] = QUANTITIES[k];
            filled[i] = true;
        }
        k += 1;
    }
    out
}

/// Finds a quantity by its dotted name.
pub fn find_quantity(name: &str) -> Option<&'static QuantitySpec> {
    QUANTITIES.iter().find(|q| q.name == name)
}

/// The quantities of one group, in field order.
pub fn quantities_of(group: Group) -> impl Iterator<Item = &'static QuantitySpec> {
    QUANTITIES
        .iter()
        .filter(move |q| q.group == group && q.name != "time")
}

impl Solution {
    /// Copies one group of `from` into this solution (and the time, with the navigation
    /// group).
    pub fn copy_group(&mut self, from: &Solution, group: Group) {
        match group {
            Group::Nav => (self.time, self.nav) = (from.time, from.nav),
            Group::Estimates => self.est = from.est,
            Group::Sigma => self.sigma = from.sigma,
            Group::Kf => self.kf = from.kf,
            Group::Aid => self.aid = from.aid,
        }
    }

    /// The value of a quantity by its dotted name (integers exact, flags 0 or 1), or `None`.
    pub fn get(&self, name: &str) -> Option<f64> {
        find_quantity(name).map(|q| (q.get)(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;
    use std::mem::size_of;

    #[test]
    fn names_are_unique_and_prefixed_by_their_group() {
        let mut seen = HashSet::new();
        for q in QUANTITIES {
            assert!(seen.insert(q.name), "{} twice", q.name);
        }
        for g in GROUPS {
            for f in g.fields {
                for name in f.quantities {
                    let q = find_quantity(name).unwrap();
                    assert_eq!(q.group, g.group, "{name}");
                    assert!(name.starts_with(&format!("{}.", g.prefix)), "{name}");
                }
            }
        }
    }

    #[test]
    fn every_field_slot_is_read_by_exactly_one_quantity() {
        // Distinct values in every field; each quantity must read its own.
        let mut s = Solution {
            time: 0.5,
            ..Solution::default()
        };
        let mut v = 1.0;
        let mut next = || {
            v += 1.0;
            v
        };
        s.nav = NavSolution {
            latitude: next(),
            longitude: next(),
            height: next(),
            v_north: next(),
            v_east: next(),
            v_down: next(),
            roll: next(),
            pitch: next(),
            heading: next(),
            q: [next(), next(), next(), next()],
        };
        s.est = EstimateSolution {
            accel_bias_x: next(),
            accel_bias_y: next(),
            gyro_bias_x: next(),
            gyro_bias_y: next(),
            gyro_bias_z: next(),
            log_scale_factor: next(),
            log_bias: next(),
            current_north: next(),
            current_east: next(),
        };
        s.sigma = SigmaSolution {
            v_north: next(),
            v_east: next(),
            roll: next(),
            pitch: next(),
            heading: next(),
            accel_bias_x: next(),
            accel_bias_y: next(),
            gyro_bias_x: next(),
            gyro_bias_y: next(),
            gyro_bias_z: next(),
            log_scale_factor: next(),
            log_bias: next(),
            current_north: next(),
            current_east: next(),
            position_north: next(),
            position_east: next(),
            position_horizontal: next(),
        };
        s.kf = KfSolution {
            updates: next() as u64,
            rejected: next() as u64,
            consecutive_rejections: next() as u64,
            repairs: next() as u64,
            status: next() as i32,
            innovation_north: next(),
            innovation_east: next(),
            nis: next(),
            fix_updates: next() as u64,
            fix_rejected: next() as u64,
            bad_inputs: next() as u64,
            heading_hypotheses: next() as u64,
            aligned: true,
        };
        let mut record = || AidStatus {
            used: next() as u64,
            refused: next() as u64,
            status: next() as i32,
            innovation_north: next(),
            innovation_east: next(),
            innovation_sigma_north: next(),
            innovation_sigma_east: next(),
            test_ratio: next(),
            time_since_used: next(),
        };
        s.aid = AidSolution {
            log: record(),
            log_lateral: record(),
            fix: record(),
        };
        // The flags read their field (true), the other quantities distinct values.
        let flags: Vec<_> = QUANTITIES
            .iter()
            .filter(|q| q.kind == QuantityKind::Boolean)
            .collect();
        assert_eq!(flags.len(), 1);
        assert!(flags.iter().all(|q| (q.get)(&s) == 1.0));
        s.kf.aligned = false;
        assert!(flags.iter().all(|q| (q.get)(&s) == 0.0));
        let values: Vec<f64> = QUANTITIES
            .iter()
            .filter(|q| q.kind != QuantityKind::Boolean)
            .map(|q| (q.get)(&s))
            .collect();
        let distinct: HashSet<u64> = values.iter().map(|v| v.to_bits()).collect();
        assert_eq!(distinct.len(), QUANTITIES.len() - flags.len());
        // In field (memory) order, the values count up.
        assert!(values.windows(2).all(|w| w[1] > w[0]), "{values:?}");
        // Every 8-byte slot of the group structs holds one quantity.
        let slots = (size_of::<NavSolution>()
            + size_of::<EstimateSolution>()
            + size_of::<SigmaSolution>()
            + size_of::<KfSolution>()
            + size_of::<AidSolution>())
            / 8;
        assert_eq!(slots, QUANTITIES.len() - 1);
    }

    #[test]
    fn outputs_follow_their_index_and_keep_the_published_value_references() {
        for (i, o) in OUTPUTS.iter().enumerate() {
            assert_eq!(o.fmu, Some(i));
        }
        // The first 42 outputs are those published before the table existed (FMU value
        // references 2000 + i are a contract); new outputs are appended.
        let published = [
            "nav.latitude",
            "nav.heading",
            "nav.q3",
            "est.accel_bias_x",
            "sigma.v_north",
            "sigma.current_east",
            "kf.updates",
            "kf.rejected",
            "kf.status",
            "kf.nis",
        ];
        let at = [0, 8, 12, 13, 22, 35, 36, 37, 38, 41];
        for (name, i) in published.iter().zip(at) {
            assert_eq!(OUTPUTS[i].name, *name);
        }
        assert_eq!(OUTPUTS[42].name, "kf.consecutive_rejections");
        assert_eq!(OUTPUTS[43].name, "kf.repairs");
        // The aiding sources' block 50 … 76, then the outputs appended after it.
        assert_eq!(OUTPUTS[50].name, "aid.log.used");
        assert_eq!(OUTPUTS[76].name, "aid.fix.time_since_used");
        assert_eq!(OUTPUTS[77].name, "kf.heading_hypotheses");
        assert_eq!(OUTPUTS[78].name, "kf.aligned");
        assert_eq!(OUTPUTS[78].kind, QuantityKind::Boolean);
        assert_eq!(N_OUTPUTS, 79);
        let not: Vec<_> = QUANTITIES.iter().filter(|q| q.fmu.is_none()).collect();
        assert!(not.iter().all(|q| !q.not_in_fmu.is_empty()));
    }

    #[test]
    fn the_aiding_quantities_follow_the_record_and_the_sources() {
        for (s, source) in AID_SOURCES.iter().enumerate() {
            for (k, (field, ..)) in AID_STATUS_FIELDS.iter().enumerate() {
                let q = &AID_QUANTITIES[s * N_AID_FIELDS + k];
                assert_eq!(q.name, format!("aid.{}.{field}", source.name));
                assert_eq!(q.field, format!("{}.{field}", source.name));
            }
        }
    }

    #[test]
    fn sigmas_and_estimates_name_their_state_group() {
        // A derived sigma (of a function of several states) belongs to no one group.
        let derived = ["sigma.position_horizontal"];
        for q in QUANTITIES {
            let expected =
                matches!(q.group, Group::Estimates | Group::Sigma) && !derived.contains(&q.name);
            assert_eq!(q.state_group.is_some(), expected, "{}", q.name);
        }
    }
}
