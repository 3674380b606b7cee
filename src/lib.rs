//! # emlog-ins
//!
//! A strapdown INS aided by an electromagnetic speed log and by position fixes, with the
//! 15-state indirect-feedback Kalman filter of Yu & Jeon (ADD) for in-motion alignment of an
//! underwater vehicle, extended by the horizontal position errors (17 states).
//!
//! Data path: a [`StepInput`] (IMU sample, log reading, position fix) → [`filter::Filter::step`] → strapdown
//! mechanization ([`strapdown`]) → covariance propagation on a ≤ 1 s grid ([`error_model`],
//! [`kalman`]) → every `kf.period` the log measurement, and whenever one is given a position
//! fix ([`aiding`]) → Joseph update →
//! feedback and reset → the solution ([`solution`]).
//!
//! Four tables are the single source of the layout: [`state::STATES`] (the error states),
//! [`inputs::INPUTS`] (what a step takes), [`solution::QUANTITIES`] (the reported
//! quantities, with one status record per aiding source) and [`config::PARAMETERS`] (the
//! parameters).
//!
//! Units are SI everywhere (m, m/s, rad, rad/s, m/s²). Frames: body `b` (x forward,
//! y starboard, z down) and local-level NED `n`.

pub mod aiding;
pub mod analysis;
pub mod attitude;
pub mod config;
pub mod earth;
pub mod error_model;
pub mod filter;
pub mod fix_input;
pub mod heading;
pub mod inputs;
pub mod kalman;
pub mod sim;
pub mod solution;
pub mod state;
pub mod strapdown;
pub mod units;

pub use config::{Config, ConfigError};
pub use filter::{Filter, InputError, StepReport};
pub use heading::Navigator;
pub use inputs::StepInput;
pub use solution::Solution;
