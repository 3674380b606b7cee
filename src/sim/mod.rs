//! Truth trajectories and sensor simulation.
//!
//! [`Truth`] is an exact description of a level vehicle at constant depth that moves through
//! the water at a constant forward speed `u` along a piecewise-constant-turn-rate heading
//! profile, with an optional lateral speed through the water (sideslip, the log's "lateral
//! noise") and a sea current. Its ground velocity is `V^n = C_b^n [u, v_s(t), 0]ᵀ + c^n(t)`.
//! Velocity, acceleration, attitude and body rate are analytic; latitude and longitude are the
//! integral of eq. (2), computed once on a 1 s grid by RK4 (10 sub-steps) and interpolated by
//! cubic Hermite with the analytic derivatives (error far below a millimetre).
//!
//! The IMU samples are the *interval means* of the true ω_ib^b and f^b over each sample period
//! (3-point Gauss–Legendre per smooth piece), i.e. what an integrating IMU reports as Δθ/dt and
//! Δv/dt; held over the step, they are what the mechanization integrates. Sensor errors are
//! added on top: biases, white noise of a given density, and the log's scale factor, bias and
//! white noise.
//!
//! Position fixes ([`draw_fixes`]) are the true position at scheduled times plus white noise
//! of a stated σ per horizontal axis, from a random stream of their own (the IMU and log
//! samples are the same with and without fixes).
//!
//! One file per job, their items re-exported here (callers use `sim::…`): `truth` (the
//! trajectory: [`TrajectorySpec`], [`Truth`], [`TruthState`]), `sensors` (the IMU and log
//! samples: [`SensorErrors`], [`LogInstallation`], [`SensorSim`], [`Sample`]) and `fixes`
//! ([`FixSchedule`], [`draw_fixes`]); beside them the manoeuvres ([`manoeuvre`]), the coning
//! and sculling motions ([`oscillation`]) and the random numbers ([`rng`]).

pub mod manoeuvre;
pub mod oscillation;
pub mod rng;

mod fixes;
mod sensors;
mod truth;

pub use fixes::{draw_fixes, FixSchedule};
pub use sensors::{LogInstallation, Sample, SensorErrors, SensorSim};
pub use truth::{KnotSeries, TrajectorySpec, Truth, TruthState, Turn};
