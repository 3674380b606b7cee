//! Unit conversions, in one place. The paper states its values in ft/s, g, deg and deg/h;
//! everything in the code and the interfaces is SI. Degrees and arcminutes appear only in
//! printed reports and as FMI display units.

/// One foot \[m\].
pub const FOOT: f64 = 0.3048;
/// Standard gravity [m/s²], the paper's "g".
pub const G0: f64 = 9.806_65;
/// One degree \[rad\].
pub const DEG: f64 = std::f64::consts::PI / 180.0;
/// One arcminute \[rad\].
pub const ARCMIN: f64 = DEG / 60.0;
/// One arcsecond \[rad\].
pub const ARCSEC: f64 = DEG / 3600.0;
/// One hour \[s\].
pub const HOUR: f64 = 3600.0;
/// One degree per hour [rad/s].
pub const DEG_PER_HOUR: f64 = DEG / HOUR;
/// One micro-g [m/s²] (10⁻⁶ of the standard gravity [`G0`]), the unit of accelerometer biases
/// and noise densities in data sheets.
pub const MICRO_G: f64 = 1e-6 * G0;
