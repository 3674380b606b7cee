//! The error-state layout: the one table of the 15 filter states (order of PAPER.md), used by
//! F, H, P0, the outputs and the reports.
//!
//! Sign conventions: the velocity and quaternion states are *computed − true*; the sensor,
//! log and current states are *residuals*, true − estimated (e.g. the accelerometer residual
//! `B = b_a − b̂_a`, so the compensated specific force is `f̂ = f_true + B`). Feedback therefore
//! subtracts the first group from the nav solution and adds the second to the estimates.

/// Number of error states.
pub const N: usize = 15;
/// Number of measurement components (north, east).
pub const M: usize = 2;

/// δV_N [m/s].
pub const VN: usize = 0;
/// δV_E [m/s].
pub const VE: usize = 1;
/// δq0 … δq3 [-]: first of the four additive quaternion errors.
pub const Q0: usize = 2;
/// Accelerometer bias residual, body x [m/s²].
pub const BAX: usize = 6;
/// Accelerometer bias residual, body y [m/s²].
pub const BAY: usize = 7;
/// Gyro bias residual, body x [rad/s].
pub const BGX: usize = 8;
/// Gyro bias residual, body y [rad/s].
pub const BGY: usize = 9;
/// Gyro bias residual, body z [rad/s].
pub const BGZ: usize = 10;
/// Log scale-factor residual [-].
pub const SF: usize = 11;
/// Log bias residual [m/s].
pub const LB: usize = 12;
/// Sea-current residual, north [m/s].
pub const CN: usize = 13;
/// Sea-current residual, east [m/s].
pub const CE: usize = 14;

/// One row of the state table.
#[derive(Clone, Copy, Debug)]
pub struct StateInfo {
    /// Machine name (also the CSV column stem).
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// What the state is.
    pub description: &'static str,
}

/// The 15 states, in filter order.
pub const STATES: [StateInfo; N] = [
    StateInfo {
        name: "dv_north",
        unit: "m/s",
        description: "north velocity error (computed - true)",
    },
    StateInfo {
        name: "dv_east",
        unit: "m/s",
        description: "east velocity error (computed - true)",
    },
    StateInfo {
        name: "dq0",
        unit: "1",
        description: "quaternion error q0 (computed - true)",
    },
    StateInfo {
        name: "dq1",
        unit: "1",
        description: "quaternion error q1 (computed - true)",
    },
    StateInfo {
        name: "dq2",
        unit: "1",
        description: "quaternion error q2 (computed - true)",
    },
    StateInfo {
        name: "dq3",
        unit: "1",
        description: "quaternion error q3 (computed - true)",
    },
    StateInfo {
        name: "accel_bias_x",
        unit: "m/s2",
        description: "accelerometer bias residual, body x",
    },
    StateInfo {
        name: "accel_bias_y",
        unit: "m/s2",
        description: "accelerometer bias residual, body y",
    },
    StateInfo {
        name: "gyro_bias_x",
        unit: "rad/s",
        description: "gyro bias residual, body x",
    },
    StateInfo {
        name: "gyro_bias_y",
        unit: "rad/s",
        description: "gyro bias residual, body y",
    },
    StateInfo {
        name: "gyro_bias_z",
        unit: "rad/s",
        description: "gyro bias residual, body z",
    },
    StateInfo {
        name: "log_scale_factor",
        unit: "1",
        description: "log scale-factor residual",
    },
    StateInfo {
        name: "log_bias",
        unit: "m/s",
        description: "log bias residual",
    },
    StateInfo {
        name: "current_north",
        unit: "m/s",
        description: "sea current residual, north",
    },
    StateInfo {
        name: "current_east",
        unit: "m/s",
        description: "sea current residual, east",
    },
];
