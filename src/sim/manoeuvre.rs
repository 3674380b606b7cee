//! The manoeuvre of a simulated trajectory as parameters: the one table of the simulator's
//! trajectory parameters ([`TRAJECTORY_PARAMETERS`]), by dotted name like the filter's
//! parameters ([`crate::config::PARAMETERS`]), so that the command line's `--set` and the
//! campaign tools' `--grid` address both the same way.
//!
//! A [`Manoeuvre`] is a pattern of `turn.count` turns of `turn.duration` seconds each at
//! `turn.rate`, alternating in sign (an S-turn for two, a zigzag for more), the first starting
//! at `turn.start`, each next one `turn.gap` seconds after the end of the previous one, at a
//! constant speed through the water. Its default is the paper's trajectory (section 5): 4.572
//! m/s; straight 180 s; +1 °/s for 80 s; straight 120 s; −1 °/s for 80 s; straight on.

use super::Turn;
use crate::config::{ConfigError, ParamSpec, ParamType, ParamVariability, Quantity};
use crate::units::{DEG, FOOT};

/// The parameters of the simulated trajectory's manoeuvre (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Manoeuvre {
    /// `trajectory.speed`: forward speed through the water [m/s].
    pub speed: f64,
    /// `turn.start`: start of the first turn \[s\].
    pub turn_start: f64,
    /// `turn.rate`: heading rate of the first turn [rad/s] (positive: to starboard); the turns
    /// alternate in sign.
    pub turn_rate: f64,
    /// `turn.duration`: duration of each turn \[s\].
    pub turn_duration: f64,
    /// `turn.gap`: straight run between the end of a turn and the start of the next \[s\].
    pub turn_gap: f64,
    /// `turn.count`: number of turns (a whole number; 0 for a straight run).
    pub turn_count: f64,
}

impl Default for Manoeuvre {
    fn default() -> Self {
        Manoeuvre {
            speed: 15.0 * FOOT,
            turn_start: 180.0,
            turn_rate: DEG,
            turn_duration: 80.0,
            turn_gap: 120.0,
            turn_count: 2.0,
        }
    }
}

/// One trajectory parameter: name, unit, description, range and accessors into
/// [`Manoeuvre`] (the filter's parameter spec over another target; every trajectory parameter
/// is a fixed Real).
pub type TrajectoryParamSpec = ParamSpec<Manoeuvre>;

/// Every trajectory parameter, in a fixed order.
pub const TRAJECTORY_PARAMETERS: &[TrajectoryParamSpec] = &[
    TrajectoryParamSpec {
        ty: ParamType::Real,
        variability: ParamVariability::Fixed,
        name: "trajectory.speed",
        quantity: Quantity::Velocity,
        description: "forward speed of the vehicle through the water",
        min: 0.1,
        max: 50.0,
        get: |m| m.speed,
        set: |m, v| m.speed = v,
    },
    TrajectoryParamSpec {
        ty: ParamType::Real,
        variability: ParamVariability::Fixed,
        name: "turn.start",
        quantity: Quantity::Time,
        description: "start of the first turn",
        min: 0.0,
        max: 1e6,
        get: |m| m.turn_start,
        set: |m, v| m.turn_start = v,
    },
    TrajectoryParamSpec {
        ty: ParamType::Real,
        variability: ParamVariability::Fixed,
        name: "turn.rate",
        quantity: Quantity::AngularRate,
        description:
            "heading rate of the first turn, positive to starboard; the turns alternate in sign",
        min: -0.2,
        max: 0.2,
        get: |m| m.turn_rate,
        set: |m, v| m.turn_rate = v,
    },
    TrajectoryParamSpec {
        ty: ParamType::Real,
        variability: ParamVariability::Fixed,
        name: "turn.duration",
        quantity: Quantity::Time,
        description: "duration of each turn",
        min: 0.0,
        max: 1e5,
        get: |m| m.turn_duration,
        set: |m, v| m.turn_duration = v,
    },
    TrajectoryParamSpec {
        ty: ParamType::Real,
        variability: ParamVariability::Fixed,
        name: "turn.gap",
        quantity: Quantity::Time,
        description: "straight run between the end of a turn and the start of the next",
        min: 0.0,
        max: 1e6,
        get: |m| m.turn_gap,
        set: |m, v| m.turn_gap = v,
    },
    TrajectoryParamSpec {
        ty: ParamType::Real,
        variability: ParamVariability::Fixed,
        name: "turn.count",
        quantity: Quantity::Ratio,
        description: "number of turns (a whole number; 0 for a straight run)",
        min: 0.0,
        max: 1000.0,
        get: |m| m.turn_count,
        set: |m, v| m.turn_count = v,
    },
];

/// Finds a trajectory parameter by its dotted name.
pub fn find_trajectory_parameter(name: &str) -> Option<&'static TrajectoryParamSpec> {
    TRAJECTORY_PARAMETERS.iter().find(|p| p.name == name)
}

impl Manoeuvre {
    /// Sets a parameter by name (no range check: [`Manoeuvre::validate`] does that).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ConfigError> {
        let p = find_trajectory_parameter(name)
            .ok_or_else(|| ConfigError::UnknownParameter(name.to_owned()))?;
        (p.set)(self, value);
        Ok(())
    }

    /// Reads a parameter by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        find_trajectory_parameter(name).map(|p| (p.get)(self))
    }

    /// Checks every parameter against its range, and `turn.count` for a whole number.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for p in TRAJECTORY_PARAMETERS {
            p.check(self)?;
            let v = (p.get)(self);
            if p.name == "turn.count" && v.fract() != 0.0 {
                return Err(p.out_of_range(v));
            }
        }
        Ok(())
    }

    /// The turns, in time order: `turn.count` turns alternating in sign.
    pub fn turns(&self) -> Vec<Turn> {
        let mut turns = Vec::with_capacity(self.turn_count.max(0.0) as usize);
        let mut start = self.turn_start;
        let mut rate = self.turn_rate;
        for _ in 0..self.turn_count.max(0.0) as usize {
            turns.push(Turn {
                start,
                duration: self.turn_duration,
                rate,
            });
            start += self.turn_duration + self.turn_gap;
            rate = -rate;
        }
        turns
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_papers_trajectory_exactly() {
        let m = Manoeuvre::default();
        m.validate().unwrap();
        assert_eq!(
            m.turns(),
            vec![
                Turn {
                    start: 180.0,
                    duration: 80.0,
                    rate: DEG
                },
                Turn {
                    start: 380.0,
                    duration: 80.0,
                    rate: -DEG
                },
            ]
        );
        assert_eq!(m.speed, 15.0 * FOOT);
    }

    #[test]
    fn names_are_unique_and_accessors_address_their_field() {
        for (i, p) in TRAJECTORY_PARAMETERS.iter().enumerate() {
            assert!(
                crate::config::find_parameter(p.name).is_none(),
                "{}",
                p.name
            );
            for q in &TRAJECTORY_PARAMETERS[i + 1..] {
                assert_ne!(p.name, q.name);
            }
            let mut m = Manoeuvre::default();
            let v = (0.5 * (p.min + p.max)).round();
            m.set(p.name, v).unwrap();
            assert_eq!(m.get(p.name), Some(v), "{}", p.name);
            for q in TRAJECTORY_PARAMETERS.iter().filter(|q| q.name != p.name) {
                assert_eq!(
                    (q.get)(&m),
                    q.default_value(),
                    "{} changed {}",
                    p.name,
                    q.name
                );
            }
        }
    }

    #[test]
    fn validation_names_the_bad_parameter() {
        let mut m = Manoeuvre::default();
        m.set("turn.count", 2.5).unwrap();
        assert!(matches!(
            m.validate(),
            Err(ConfigError::OutOfRange {
                name: "turn.count",
                ..
            })
        ));
        let mut m = Manoeuvre::default();
        m.set("turn.rate", f64::NAN).unwrap();
        assert_eq!(
            m.validate(),
            Err(ConfigError::NotFinite { name: "turn.rate" })
        );
        assert!(m.set("turn.nope", 1.0).is_err());
    }

    #[test]
    fn a_zigzag_alternates_and_spaces_its_turns() {
        let m = Manoeuvre {
            turn_start: 10.0,
            turn_rate: -2.0 * DEG,
            turn_duration: 30.0,
            turn_gap: 5.0,
            turn_count: 3.0,
            ..Manoeuvre::default()
        };
        let t = m.turns();
        assert_eq!(
            t.iter().map(|t| t.start).collect::<Vec<_>>(),
            [10.0, 45.0, 80.0]
        );
        assert_eq!(
            t.iter().map(|t| t.rate).collect::<Vec<_>>(),
            [-2.0 * DEG, 2.0 * DEG, -2.0 * DEG]
        );
        assert!(Manoeuvre {
            turn_count: 0.0,
            ..m
        }
        .turns()
        .is_empty());
    }
}
