//! The error-state layout: the one table of the 17 filter states ([`STATES`]), in the order
//! of the model (`docs/model.md`), with their index constants and groups, used by F, H, P0,
//! the feedback, the reported quantities and the reports.
//!
//! Sign conventions: the velocity, quaternion and position states are *computed − true*; the sensor,
//! log and current states are *residuals*, true − estimated (e.g. the accelerometer residual
//! `B = b_a − b̂_a`, so the compensated specific force is `f̂ = f_true + B`). Feedback therefore
//! subtracts the first group from the nav solution and adds the second to the estimates.

/// Number of measurement components (north, east).
pub const M: usize = 2;

/// A group of error states, estimated and judged together (the Monte Carlo's consistency
/// groups).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StateGroup {
    /// Horizontal velocity errors.
    Velocity,
    /// Horizontal position errors.
    Position,
    /// Attitude: four quaternion errors in the filter, three Euler-angle errors in reports.
    Attitude,
    /// Accelerometer bias residuals (body x, y).
    AccelBias,
    /// Gyro bias residuals (body x, y, z).
    GyroBias,
    /// Log scale-factor and bias residuals.
    Log,
    /// Sea-current residuals (north, east).
    Current,
}

impl StateGroup {
    /// Every group (the order of the reports: the position, added last, comes last).
    pub const ALL: [StateGroup; 7] = [
        StateGroup::Velocity,
        StateGroup::Attitude,
        StateGroup::AccelBias,
        StateGroup::GyroBias,
        StateGroup::Log,
        StateGroup::Current,
        StateGroup::Position,
    ];

    /// Machine name (`summary.json` and CSV keys).
    pub const fn name(self) -> &'static str {
        match self {
            StateGroup::Velocity => "velocity",
            StateGroup::Position => "position",
            StateGroup::Attitude => "attitude",
            StateGroup::AccelBias => "accel_bias",
            StateGroup::GyroBias => "gyro_bias",
            StateGroup::Log => "log",
            StateGroup::Current => "current",
        }
    }

    /// The indices of the group's error states.
    pub fn states(self) -> impl Iterator<Item = usize> {
        (0..N).filter(move |&k| STATES[k].group == self)
    }

    /// Index of the group's first state, read from [`STATES`] (`N` for a group without
    /// states, which there is not: the groups are contiguous and cover every state).
    pub const fn first(self) -> usize {
        let mut k = 0;
        while k < N && STATES[k].group as u8 != self as u8 {
            k += 1;
        }
        k
    }

    /// Number of the group's states, read from [`STATES`].
    pub const fn size(self) -> usize {
        let mut count = 0;
        let mut k = 0;
        while k < N {
            if STATES[k].group as u8 == self as u8 {
                count += 1;
            }
            k += 1;
        }
        count
    }
}

/// One row of the state table.
#[derive(Clone, Copy, Debug)]
pub struct StateInfo {
    /// Machine name.
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// The group it belongs to.
    pub group: StateGroup,
    /// What the state is.
    pub description: &'static str,
}

/// Reads the table: per state, `CONSTANT = name, unit, group, description`; writes the index
/// constants (in table order), [`N`] and [`STATES`].
macro_rules! states {
    ($($(#[doc = $doc:literal])* $idx:ident = $name:literal, $unit:literal, $group:ident, $desc:literal;)+) => {
        states!(@consts 0usize; $($(#[doc = $doc])* $idx, $unit;)+);
        /// Number of error states.
        pub const N: usize = [$($name),+].len();
        /// The error states, in filter order.
        pub const STATES: [StateInfo; N] = [$(StateInfo {
            name: $name,
            unit: $unit,
            group: StateGroup::$group,
            description: $desc,
        }),+];
    };
    (@consts $k:expr; $(#[doc = $doc:literal])* $idx:ident, $unit:literal; $($rest:tt)*) => {
        $(#[doc = $doc])*
        #[doc = concat!("\n\nIndex of the state in the error vector; unit ", $unit, ".")]
        pub const $idx: usize = $k;
        states!(@consts $k + 1; $($rest)*);
    };
    (@consts $k:expr;) => {};
}

states! {
    /// δV_N, north velocity error.
    VN = "dv_north", "m/s", Velocity, "north velocity error (computed - true)";
    /// δV_E, east velocity error.
    VE = "dv_east", "m/s", Velocity, "east velocity error (computed - true)";
    /// δq0: first of the four additive quaternion errors.
    Q0 = "dq0", "1", Attitude, "quaternion error q0 (computed - true)";
    /// δq1.
    Q1 = "dq1", "1", Attitude, "quaternion error q1 (computed - true)";
    /// δq2.
    Q2 = "dq2", "1", Attitude, "quaternion error q2 (computed - true)";
    /// δq3.
    Q3 = "dq3", "1", Attitude, "quaternion error q3 (computed - true)";
    /// δp_N, north position error: the latitude error times (R_m + h).
    PN = "dp_north", "m", Position, "north position error (computed - true), (L - L_true)(R_m + h)";
    /// δp_E, east position error: the longitude error times (R_t + h) cos L.
    PE = "dp_east", "m", Position, "east position error (computed - true), (lon - lon_true)(R_t + h) cos L";
    /// Accelerometer bias residual, body x.
    BAX = "accel_bias_x", "m/s2", AccelBias, "accelerometer bias residual, body x";
    /// Accelerometer bias residual, body y.
    BAY = "accel_bias_y", "m/s2", AccelBias, "accelerometer bias residual, body y";
    /// Gyro bias residual, body x.
    BGX = "gyro_bias_x", "rad/s", GyroBias, "gyro bias residual, body x";
    /// Gyro bias residual, body y.
    BGY = "gyro_bias_y", "rad/s", GyroBias, "gyro bias residual, body y";
    /// Gyro bias residual, body z.
    BGZ = "gyro_bias_z", "rad/s", GyroBias, "gyro bias residual, body z";
    /// Log scale-factor residual.
    SF = "log_scale_factor", "1", Log, "log scale-factor residual";
    /// Log bias residual.
    LB = "log_bias", "m/s", Log, "log bias residual";
    /// Sea-current residual, north.
    CN = "current_north", "m/s", Current, "sea current residual, north";
    /// Sea-current residual, east.
    CE = "current_east", "m/s", Current, "sea current residual, east";
}

// ---------------------------------------------------------------------------------------
// Block sizes, read from the table (the error model's blocks, `crate::error_model`).

/// Number of velocity error states ([`VN`], [`VE`]: north, east).
pub const N_VELOCITY: usize = StateGroup::Velocity.size();
/// Number of attitude (quaternion) error states ([`Q0`] … [`Q3`]).
pub const N_ATTITUDE: usize = StateGroup::Attitude.size();
/// Number of position error states ([`PN`], [`PE`]).
pub const N_POSITION: usize = StateGroup::Position.size();
/// Number of accelerometer bias residuals ([`BAX`], [`BAY`]: body x, y).
pub const N_ACCEL_BIAS: usize = StateGroup::AccelBias.size();
/// Number of gyro bias residuals ([`BGX`] … [`BGZ`]: body x, y, z).
pub const N_GYRO_BIAS: usize = StateGroup::GyroBias.size();
/// Number of log residuals ([`SF`], [`LB`]).
pub const N_LOG: usize = StateGroup::Log.size();
/// Number of sea-current residuals ([`CN`], [`CE`]).
pub const N_CURRENT: usize = StateGroup::Current.size();
/// The states with dynamics of their own — velocity, attitude, position — are the first
/// `N_DYNAMIC` of the error vector.
pub const N_DYNAMIC: usize = N_VELOCITY + N_ATTITUDE + N_POSITION;
/// The sensor-bias states that drive them — accelerometer, then gyro — are the next
/// `N_DRIVING`; then come the log states (constant) and the current (decaying), last.
pub const N_DRIVING: usize = N_ACCEL_BIAS + N_GYRO_BIAS;

// The layout the error model's blocks rely on, checked at compile time.
const _: () = {
    assert!(VN == StateGroup::Velocity.first() && VE == VN + 1 && N_VELOCITY == 2);
    assert!(Q0 == StateGroup::Attitude.first() && Q3 == Q0 + N_ATTITUDE - 1);
    assert!(PN == StateGroup::Position.first() && PE == PN + 1 && N_POSITION == 2);
    assert!(BAX == StateGroup::AccelBias.first() && BAY == BAX + N_ACCEL_BIAS - 1);
    assert!(BGX == StateGroup::GyroBias.first() && BGZ == BGX + N_GYRO_BIAS - 1);
    assert!(SF == StateGroup::Log.first() && LB == SF + N_LOG - 1);
    assert!(CN == StateGroup::Current.first() && CE == CN + 1 && N_CURRENT == 2);
    // Velocity, attitude, position, then the drivers, the log and the current, last.
    assert!(VN == 0 && Q0 == VN + N_VELOCITY && PN == Q0 + N_ATTITUDE);
    assert!(BAX == N_DYNAMIC && BGX == BAX + N_ACCEL_BIAS && SF == N_DYNAMIC + N_DRIVING);
    assert!(CN == SF + N_LOG && CN + N_CURRENT == N);
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constants_are_the_table_order() {
        let idx = [
            VN, VE, Q0, Q1, Q2, Q3, PN, PE, BAX, BAY, BGX, BGY, BGZ, SF, LB, CN, CE,
        ];
        assert_eq!(idx.to_vec(), (0..N).collect::<Vec<_>>());
        assert_eq!(N, 17);
    }

    #[test]
    fn groups_are_contiguous_and_cover_every_state() {
        let mut covered = 0;
        for g in StateGroup::ALL {
            let s: Vec<usize> = g.states().collect();
            assert!(!s.is_empty());
            assert_eq!(s, (s[0]..s[0] + s.len()).collect::<Vec<_>>(), "{g:?}");
            covered += s.len();
        }
        assert_eq!(covered, N);
    }

    #[test]
    fn first_and_size_are_those_of_the_table() {
        for g in StateGroup::ALL {
            let s: Vec<usize> = g.states().collect();
            assert_eq!((g.first(), g.size()), (s[0], s.len()), "{g:?}");
        }
        assert_eq!((N_DYNAMIC, N_DRIVING), (8, 5));
    }
}
