//! In-motion alignment from a large or unknown initial heading: a Gaussian-sum bank of the
//! 17-state filter over heading hypotheses ([`Navigator`]).
//!
//! # Why a bank
//!
//! The filter linearises about its own heading: its error model keeps `sin δψ ≈ δψ`,
//! `cos δψ ≈ 1`, right within a few degrees (the paper's 5°) and wrong at tens of degrees,
//! where its σ stops telling the truth and beyond which it cannot align. With a speed log the
//! heading is learnt through the Earth's rate (a wrong heading applies `Ω cos L` about the wrong
//! horizontal axis; the tilt it makes shows as a velocity error the log sees): slowly, and
//! the more slowly the closer the hypothesis. A bank of filters, each started at its own
//! heading with the σ at which the filter is consistent, keeps every linearisation within a few
//! degrees of its own truth; the hypotheses are weighted by how well each explains the aiding.
//!
//! # The bank
//!
//! - Hypotheses every [`SPACING`] (10°) over the circle (`init.heading_unknown`), or over
//!   ±4σ about `init.heading` for a `sigma0.heading` above [`SINGLE_FILTER_MAX_SIGMA`]; each
//!   member is the filter of the configuration with `init.heading` = its hypothesis and
//!   `sigma0.heading` = [`MEMBER_SIGMA`] (5°, the paper's, where the filter is consistent).
//!   At or below [`SINGLE_FILTER_MAX_SIGMA`] the navigator is the single filter of the
//!   configuration, bit for bit.
//! - Prior weights: equal (unknown heading), or `exp(−½ d²/(σ0² − σm²))` for a hypothesis `d`
//!   from `init.heading` (the mixture's heading variance is then σ0²).
//! - Weight of member `i`: its prior times `exp(ℓᵢ)`, `ℓᵢ` the sum of its innovations'
//!   log-likelihoods ([`Filter::log_likelihood`]: every log update and fix, each NIS capped
//!   at `kf.gate`, so that one outlier cannot remove the right hypothesis).
//! - Pruning: a member whose weight falls below [`PRUNE_RATIO`] of the best one's is dropped.
//! - Collapse: when one member is left, or when the weighted spread of the members' headings
//!   is below [`MERGE_SPREAD`] of the best member's heading σ (the hypotheses have converged
//!   to one heading), the bank keeps the best member alone and runs as one filter.
//! - The solution while several members live is the mixture's: weighted means (the heading's
//!   on the circle), and for each 1σ the mixture's `√(Σ wᵢ (σᵢ² + (xᵢ − x̄)²))`; the counters,
//!   status and aiding records are the best member's, `kf.heading_hypotheses` the number of
//!   live members.

use crate::aiding::PositionFix;
use crate::attitude::quat_from_euler;
use crate::config::{Config, ConfigError, PARAMETERS};
use crate::earth::{self, wrap_pi};
use crate::error_model::MatN;
use crate::filter::{
    check_fix, check_step, DecodeError, Filter, FixOutcome, InputError, StepReport,
    INPUT_POLICY_STRICT,
};
use crate::inputs::StepInput;
use crate::solution::{Group, SigmaSolution, Solution};
use crate::strapdown::NavState;
use crate::units::DEG;
use nalgebra::Vector3;

/// The heading σ of each hypothesis \[rad\]: 5°, where the filter is consistent.
pub const MEMBER_SIGMA: f64 = 5.0 * DEG;
/// The spacing of the hypotheses \[rad\]: 10° (two member σ: their mixture is flat between
/// hypotheses).
pub const SPACING: f64 = 10.0 * DEG;
/// The largest `sigma0.heading` run as a single filter \[rad\] (7.5°).
pub const SINGLE_FILTER_MAX_SIGMA: f64 = 7.5 * DEG;
/// A member whose weight falls below this fraction of the best member's is dropped.
pub const PRUNE_RATIO: f64 = 1e-9;
/// The bank collapses to its best member when the weighted RMS spread of the members'
/// headings is below this fraction of the best member's heading σ.
pub const MERGE_SPREAD: f64 = 0.25;

/// One hypothesis: its filter and its prior log-weight.
#[derive(Clone, Debug, PartialEq)]
struct Member {
    filter: Filter,
    log_prior: f64,
}

impl Member {
    /// Its log-weight (prior plus the innovations' log-likelihood).
    fn log_weight(&self) -> f64 {
        self.log_prior + self.filter.log_likelihood()
    }
}

/// The navigator: the filter of a configuration, or, for a large or unknown initial heading,
/// a bank of filters over heading hypotheses with the mixture's solution (see the module
/// documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Navigator {
    /// The configuration as given (also after the bank collapsed to one member, whose own
    /// `init.heading` and `sigma0.heading` are its hypothesis').
    cfg: Config,
    /// The live members (at least one).
    members: Vec<Member>,
}

/// The configuration of the member started at `heading` (its σ [`MEMBER_SIGMA`]).
fn member_config(cfg: &Config, heading: f64) -> Config {
    let mut c = *cfg;
    c.init_heading = wrap_pi(heading);
    c.sigma0_heading = MEMBER_SIGMA;
    c.init_heading_unknown = false;
    c
}

/// The hypotheses of a configuration: `(heading, log prior)`, or `None` for a single filter.
fn hypotheses_of(cfg: &Config) -> Option<Vec<(f64, f64)>> {
    let n_circle = (2.0 * std::f64::consts::PI / SPACING).round() as i64;
    if cfg.init_heading_unknown {
        return Some(
            (0..n_circle)
                .map(|k| (cfg.init_heading + k as f64 * SPACING, 0.0))
                .collect(),
        );
    }
    let s0 = cfg.sigma0_heading;
    if s0 <= SINGLE_FILTER_MAX_SIGMA {
        return None;
    }
    // The mixture of members of σm about hypotheses weighted with σp has variance σ0².
    let sp2 = s0 * s0 - MEMBER_SIGMA * MEMBER_SIGMA;
    let ks: Vec<i64> = if 4.0 * s0 >= std::f64::consts::PI {
        (-(n_circle / 2)..n_circle - n_circle / 2).collect()
    } else {
        let k = (4.0 * s0 / SPACING).floor() as i64;
        (-k..=k).collect()
    };
    Some(
        ks.into_iter()
            .map(|k| {
                let d = wrap_pi(k as f64 * SPACING);
                (cfg.init_heading + d, -0.5 * d * d / sp2)
            })
            .collect(),
    )
}

impl Navigator {
    /// The navigator of a configuration (validated): a single filter, or the bank of its
    /// heading hypotheses.
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let members = match hypotheses_of(cfg) {
            None => vec![Member {
                filter: Filter::new(cfg)?,
                log_prior: 0.0,
            }],
            Some(h) => h
                .into_iter()
                .map(|(heading, log_prior)| {
                    Filter::new(&member_config(cfg, heading))
                        .map(|filter| Member { filter, log_prior })
                })
                .collect::<Result<_, _>>()?,
        };
        Ok(Navigator { cfg: *cfg, members })
    }

    /// The number of live heading hypotheses (1: a single filter).
    pub fn hypotheses(&self) -> usize {
        self.members.len()
    }

    /// The configuration as given (the tunable parameters as last changed).
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Time since start \[s\].
    pub fn time(&self) -> f64 {
        self.members[0].filter.time()
    }

    /// The members' normalised weights, in member order.
    pub fn weights(&self) -> Vec<f64> {
        let lw: Vec<f64> = self.members.iter().map(Member::log_weight).collect();
        let max = lw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = lw.iter().map(|l| (l - max).exp()).collect();
        let sum: f64 = w.iter().sum();
        w.into_iter().map(|x| x / sum).collect()
    }

    /// The member of the largest weight.
    fn best(&self) -> &Filter {
        &self.members[self.best_index()].filter
    }

    /// The index of the member of the largest weight.
    fn best_index(&self) -> usize {
        self.members
            .iter()
            .map(Member::log_weight)
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (k, l)| if l > b.1 { (k, l) } else { b },
            )
            .0
    }

    /// The filter, when the navigator is a single one (`None` while hypotheses are live).
    pub fn single(&self) -> Option<&Filter> {
        match self.members.as_slice() {
            [m] => Some(&m.filter),
            _ => None,
        }
    }

    /// Advances every hypothesis by one step ([`Filter::step`]: under the configuration's
    /// `input.policy`); a transaction like the filter's step. A hypothesis whose step
    /// diverges, while others live, is dropped (its weight is zero); if every one refuses,
    /// the step is refused and nothing changes. The report is the best member's.
    pub fn step(&mut self, x: &StepInput) -> Result<StepReport, InputError> {
        if let [m] = self.members.as_mut_slice() {
            return m.filter.step(x);
        }
        self.step_bank(x, false)
    }

    /// [`Navigator::step`] under `input.policy` = 1 (strict) whatever the configuration says.
    #[inline]
    pub fn step_strict(&mut self, x: &StepInput) -> Result<StepReport, InputError> {
        if let [m] = self.members.as_mut_slice() {
            return m.filter.step_strict(x);
        }
        self.step_bank(x, true)
    }

    /// The bank's step: the inputs checked once (strict) or substituted by each member alike
    /// (their last accepted samples are the same), then every member, then the weights.
    fn step_bank(&mut self, x: &StepInput, strict: bool) -> Result<StepReport, InputError> {
        let strict = strict || self.cfg.input_policy == INPUT_POLICY_STRICT;
        if strict {
            check_step(x, &self.cfg)?;
        }
        if let Some(fix) = &x.fix {
            check_fix(fix)?;
        }
        let epoch = self.grid_epoch();
        let mut reports = Vec::with_capacity(self.members.len());
        let mut first_error = None;
        // In place (a member is a few kB); a refused member is as it was (its step is a
        // transaction) and is dropped below, unless every member refused.
        for m in &mut self.members {
            let r = if strict {
                m.filter.step_strict(x)
            } else {
                m.filter.step(x)
            };
            match r {
                Ok(report) => reports.push(Some(report)),
                Err(e) => {
                    first_error.get_or_insert(e);
                    reports.push(None);
                }
            }
        }
        if let Some(e) = first_error {
            if reports.iter().all(Option::is_none) {
                return Err(e);
            }
            let mut keep = reports.iter().map(Option::is_some);
            self.members.retain(|_| keep.next().unwrap_or(false));
            reports.retain(Option::is_some);
        }
        let report = reports[self.best_index()].unwrap_or_default();
        // The weights change only with an innovation (at a grid point, or a fix).
        if self.grid_epoch() != epoch || x.fix.is_some() {
            self.prune();
        }
        Ok(report)
    }

    /// Applies a position fix now to every hypothesis ([`Filter::fix`]); the outcome is the best
    /// member's.
    pub fn fix(&mut self, fix: &PositionFix) -> Result<FixOutcome, InputError> {
        if let [m] = self.members.as_mut_slice() {
            return m.filter.fix(fix);
        }
        check_fix(fix)?;
        let mut kept = Vec::with_capacity(self.members.len());
        let mut refused = Vec::new();
        for mut m in std::mem::take(&mut self.members) {
            match m.filter.fix(fix) {
                Ok(outcome) => kept.push((m, outcome)),
                Err(e) => refused.push((m, e)),
            }
        }
        if kept.is_empty() {
            let e = refused[0].1.clone();
            self.members = refused.into_iter().map(|(m, _)| m).collect();
            return Err(e);
        }
        let (members, outcomes): (Vec<Member>, Vec<FixOutcome>) = kept.into_iter().unzip();
        self.members = members;
        let outcome = outcomes[self.best_index()];
        self.prune();
        Ok(outcome)
    }

    /// Drops the members below [`PRUNE_RATIO`] of the best, and collapses the bank to its best
    /// member when one is left or the hypotheses have converged ([`MERGE_SPREAD`]).
    fn prune(&mut self) {
        if self.members.len() < 2 {
            return;
        }
        let max = self
            .members
            .iter()
            .map(Member::log_weight)
            .fold(f64::NEG_INFINITY, f64::max);
        let floor = max + PRUNE_RATIO.ln();
        self.members.retain(|m| m.log_weight() >= floor);
        if self.members.len() < 2 {
            return;
        }
        let w = self.weights();
        let headings: Vec<f64> = self
            .members
            .iter()
            .map(|m| m.filter.nav_solution().heading)
            .collect();
        let mean = circular_mean(&w, &headings);
        let spread2: f64 = w
            .iter()
            .zip(&headings)
            .map(|(w, h)| w * wrap_pi(h - mean).powi(2))
            .sum();
        let best = self.best_index();
        let mut s = SigmaSolution::default();
        self.members[best].filter.refresh_attitude_sigmas(&mut s);
        if spread2.sqrt() < MERGE_SPREAD * s.heading {
            let keep = self.members.swap_remove(best);
            self.members = vec![keep];
        }
    }

    /// Changes the tunable parameters of every hypothesis ([`Filter::retune`]): all of it or,
    /// when refused, none of it.
    pub fn retune(&mut self, cfg: &Config) -> Result<(), ConfigError> {
        if let [m] = self.members.as_mut_slice() {
            if m.filter.config() == &self.cfg {
                m.filter.retune(cfg)?;
                self.cfg = *cfg;
                return Ok(());
            }
        }
        cfg.validate()?;
        for p in PARAMETERS {
            if !p.is_tunable() && (p.get)(cfg).to_bits() != (p.get)(&self.cfg).to_bits() {
                return Err(ConfigError::NotTunable { name: p.name });
            }
        }
        let mut next = self.members.clone();
        for m in &mut next {
            let own = m.filter.config().init_heading;
            m.filter.retune(&member_config(cfg, own))?;
        }
        self.members = next;
        self.cfg = *cfg;
        Ok(())
    }

    /// A counter that changes whenever the estimates, covariance or Kalman status may have
    /// changed ([`Filter::grid_epoch`] of the members, which share their schedule).
    pub fn grid_epoch(&self) -> u64 {
        self.members[0].filter.grid_epoch()
    }

    /// The attitude sigmas of the current state into `s` (the filter's, or the mixture's).
    pub fn refresh_attitude_sigmas(&self, s: &mut SigmaSolution) {
        match self.single() {
            Some(f) => f.refresh_attitude_sigmas(s),
            None => {
                let m = self.mixture();
                (s.roll, s.pitch, s.heading) = (m.sigma.roll, m.sigma.pitch, m.sigma.heading);
            }
        }
    }

    /// Writes one group of the solution into `s` (the filter's, or the mixture's).
    pub fn solution_group(&self, group: Group, s: &mut Solution) {
        match self.single() {
            Some(f) => f.solution_group(group, s),
            None => s.copy_group(&self.mixture(), group),
        }
    }

    /// The solution: the filter's, or the mixture's while hypotheses are live.
    pub fn solution(&self) -> Solution {
        match self.single() {
            Some(f) => f.solution(),
            None => self.mixture(),
        }
    }

    /// The mixture's solution (module documentation).
    fn mixture(&self) -> Solution {
        let w = self.weights();
        let sols: Vec<Solution> = self.members.iter().map(|m| m.filter.solution()).collect();
        let best = self.best_index();
        let mut out = sols[best];
        let mean = |get: &dyn Fn(&Solution) -> f64| -> f64 {
            w.iter().zip(&sols).map(|(w, s)| w * get(s)).sum()
        };
        // The means.
        let n = &mut out.nav;
        n.latitude = mean(&|s| s.nav.latitude);
        n.longitude = wrap_pi(
            sols[best].nav.longitude
                + mean(&|s| wrap_pi(s.nav.longitude - sols[best].nav.longitude)),
        );
        n.height = mean(&|s| s.nav.height);
        n.v_north = mean(&|s| s.nav.v_north);
        n.v_east = mean(&|s| s.nav.v_east);
        n.v_down = mean(&|s| s.nav.v_down);
        n.roll = mean(&|s| s.nav.roll);
        n.pitch = mean(&|s| s.nav.pitch);
        let headings: Vec<f64> = sols.iter().map(|s| s.nav.heading).collect();
        n.heading = circular_mean(&w, &headings);
        let q = quat_from_euler(&Vector3::new(n.roll, n.pitch, n.heading));
        n.q = [q[0], q[1], q[2], q[3]];
        let e = &mut out.est;
        e.accel_bias_x = mean(&|s| s.est.accel_bias_x);
        e.accel_bias_y = mean(&|s| s.est.accel_bias_y);
        e.gyro_bias_x = mean(&|s| s.est.gyro_bias_x);
        e.gyro_bias_y = mean(&|s| s.est.gyro_bias_y);
        e.gyro_bias_z = mean(&|s| s.est.gyro_bias_z);
        e.log_scale_factor = mean(&|s| s.est.log_scale_factor);
        e.log_bias = mean(&|s| s.est.log_bias);
        e.current_north = mean(&|s| s.est.current_north);
        e.current_east = mean(&|s| s.est.current_east);
        // The mixture's sigmas: √(Σ w (σ² + (x − x̄)²)).
        let (nav, est) = (out.nav, out.est);
        let rm = earth::meridian_radius(nav.latitude) + nav.height;
        let rt_cos = (earth::transverse_radius(nav.latitude) + nav.height) * nav.latitude.cos();
        let mix = |sigma: &dyn Fn(&Solution) -> f64, dev: &dyn Fn(&Solution) -> f64| -> f64 {
            w.iter()
                .zip(&sols)
                .map(|(w, s)| w * (sigma(s).powi(2) + dev(s).powi(2)))
                .sum::<f64>()
                .sqrt()
        };
        let g = &mut out.sigma;
        g.v_north = mix(&|s| s.sigma.v_north, &|s| s.nav.v_north - nav.v_north);
        g.v_east = mix(&|s| s.sigma.v_east, &|s| s.nav.v_east - nav.v_east);
        g.roll = mix(&|s| s.sigma.roll, &|s| s.nav.roll - nav.roll);
        g.pitch = mix(&|s| s.sigma.pitch, &|s| s.nav.pitch - nav.pitch);
        g.heading = mix(&|s| s.sigma.heading, &|s| {
            wrap_pi(s.nav.heading - nav.heading)
        });
        g.accel_bias_x = mix(&|s| s.sigma.accel_bias_x, &|s| {
            s.est.accel_bias_x - est.accel_bias_x
        });
        g.accel_bias_y = mix(&|s| s.sigma.accel_bias_y, &|s| {
            s.est.accel_bias_y - est.accel_bias_y
        });
        g.gyro_bias_x = mix(&|s| s.sigma.gyro_bias_x, &|s| {
            s.est.gyro_bias_x - est.gyro_bias_x
        });
        g.gyro_bias_y = mix(&|s| s.sigma.gyro_bias_y, &|s| {
            s.est.gyro_bias_y - est.gyro_bias_y
        });
        g.gyro_bias_z = mix(&|s| s.sigma.gyro_bias_z, &|s| {
            s.est.gyro_bias_z - est.gyro_bias_z
        });
        g.log_scale_factor = mix(&|s| s.sigma.log_scale_factor, &|s| {
            s.est.log_scale_factor - est.log_scale_factor
        });
        g.log_bias = mix(&|s| s.sigma.log_bias, &|s| s.est.log_bias - est.log_bias);
        g.current_north = mix(&|s| s.sigma.current_north, &|s| {
            s.est.current_north - est.current_north
        });
        g.current_east = mix(&|s| s.sigma.current_east, &|s| {
            s.est.current_east - est.current_east
        });
        g.position_north = mix(&|s| s.sigma.position_north, &|s| {
            (s.nav.latitude - nav.latitude) * rm
        });
        g.position_east = mix(&|s| s.sigma.position_east, &|s| {
            wrap_pi(s.nav.longitude - nav.longitude) * rt_cos
        });
        g.position_horizontal = g.position_north.hypot(g.position_east);
        out.kf.heading_hypotheses = self.members.len() as u64;
        out.kf.aligned = g.heading < self.cfg.align_heading_sigma;
        out
    }

    /// The navigation state of the best member.
    pub fn nav(&self) -> &NavState {
        self.best().nav()
    }

    /// The error covariance of the filter, `None` while hypotheses are live (a mixture has no
    /// single error-state covariance; its sigmas are in the solution).
    pub fn covariance(&self) -> Option<&MatN> {
        self.single().map(Filter::covariance)
    }

    /// The state as bytes: the filter's own ([`Filter::to_bytes`]) for a navigator that is
    /// the filter of its configuration; otherwise `EMLN`, version, the configuration's
    /// parameters, and per member its prior log-weight and its filter's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        if let Some(f) = self.single() {
            if f.config() == &self.cfg {
                return f.to_bytes();
            }
        }
        let mut out = Vec::new();
        out.extend_from_slice(BANK_MAGIC);
        out.extend_from_slice(&BANK_VERSION.to_le_bytes());
        out.extend_from_slice(&(PARAMETERS.len() as u32).to_le_bytes());
        for p in PARAMETERS {
            out.extend_from_slice(&(p.get)(&self.cfg).to_le_bytes());
        }
        out.extend_from_slice(&(self.members.len() as u32).to_le_bytes());
        for m in &self.members {
            out.extend_from_slice(&m.log_prior.to_le_bytes());
            let b = m.filter.to_bytes();
            out.extend_from_slice(&(b.len() as u64).to_le_bytes());
            out.extend_from_slice(&b);
        }
        out
    }

    /// Rebuilds a navigator from [`Navigator::to_bytes`] (or a filter's bytes); a truncated,
    /// corrupted or foreign byte string is refused.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        if bytes.len() < 4 || &bytes[..4] != BANK_MAGIC {
            let filter = Filter::from_bytes(bytes)?;
            return Ok(Navigator {
                cfg: *filter.config(),
                members: vec![Member {
                    filter,
                    log_prior: 0.0,
                }],
            });
        }
        let mut r = BankReader { b: bytes, at: 4 };
        let version = r.u32()?;
        if version != BANK_VERSION {
            return Err(DecodeError::Version(version));
        }
        if r.u32()? as usize != PARAMETERS.len() {
            return Err(DecodeError::Invalid("heading bank configuration"));
        }
        let mut cfg = Config::default();
        for p in PARAMETERS {
            p.assign(&mut cfg, r.f64()?)
                .map_err(|_| DecodeError::Invalid("heading bank configuration"))?;
        }
        cfg.validate()
            .map_err(|_| DecodeError::Invalid("heading bank configuration"))?;
        let n = r.u32()? as usize;
        if n == 0 || n > 1000 {
            return Err(DecodeError::Invalid("heading bank members"));
        }
        let mut members = Vec::with_capacity(n);
        for _ in 0..n {
            let log_prior = r.f64()?;
            if !(log_prior.is_finite() && log_prior <= 0.0) {
                return Err(DecodeError::Invalid("heading bank prior"));
            }
            let len = r.u64()? as usize;
            let filter = Filter::from_bytes(r.take(len)?)?;
            members.push(Member { filter, log_prior });
        }
        if r.at != bytes.len() {
            return Err(DecodeError::Length {
                expected: r.at,
                got: bytes.len(),
            });
        }
        let t0 = members[0].filter.time().to_bits();
        if members.iter().any(|m| m.filter.time().to_bits() != t0) {
            return Err(DecodeError::Invalid("heading bank members' times"));
        }
        Ok(Navigator { cfg, members })
    }
}

/// The magic of a heading bank's bytes.
const BANK_MAGIC: &[u8; 4] = b"EMLN";
/// The format version of a heading bank's bytes.
const BANK_VERSION: u32 = 1;

struct BankReader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> BankReader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or(DecodeError::Length {
                expected: self.at.saturating_add(n),
                got: self.b.len(),
            })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
}

/// The weighted mean of angles on the circle \[rad\].
fn circular_mean(w: &[f64], angles: &[f64]) -> f64 {
    let (s, c) = w.iter().zip(angles).fold((0.0, 0.0), |(s, c), (w, a)| {
        (s + w * a.sin(), c + w * a.cos())
    });
    s.atan2(c)
}
