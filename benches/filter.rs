//! Criterion benchmarks of the filter's pieces and of the whole paper scenario at 100 Hz.
//!
//! `cargo bench -p emlog-ins-core --bench filter`. The real-time factor is
//! 1500 s / (time of `paper_scenario_1500s_100hz`).

use criterion::{black_box, criterion_main, BatchSize, Criterion};
use emlog_ins_core::aiding::{log_measurement, LogEstimates};
use emlog_ins_core::analysis::{draw_scenario, paper_truth};
use emlog_ins_core::config::{Config, QuaternionBlock};
use emlog_ins_core::error_model::{
    discretize, process_noise_density, system_matrix, MatN, Nominal,
};
use emlog_ins_core::kalman;
use emlog_ins_core::sim::{Sample, SensorSim, TruthState};
use emlog_ins_core::strapdown::{self, LatitudeMemo, NavState};
use emlog_ins_core::Filter;
use nalgebra::{Vector2, Vector3};

fn samples(rate: f64, seconds: f64) -> (Config, Vec<Sample>) {
    let cfg = Config {
        imu_max_step: 1.0 / rate,
        ..Config::default()
    };
    let sc = draw_scenario(&cfg, 5, seconds + 10.0);
    let s = SensorSim::new(&sc.truth, sc.errors, rate, sc.noise_seed)
        .take((seconds * rate) as usize)
        .collect();
    (sc.filter_cfg, s)
}

/// A point inside the paper trajectory's first turn: the truth, the INS state on it, and the
/// true body rate and specific force.
fn turn_point() -> (TruthState, NavState, Vector3<f64>, Vector3<f64>) {
    let (truth, _) = paper_truth(&Config::default(), 400.0);
    let t = truth.state(220.0);
    let (w, f) = truth.imu(220.0);
    let nav = NavState {
        lat: t.lat,
        lon: t.lon,
        h: t.h,
        v_n: t.v_n,
        q_bn: t.q_bn,
    };
    (t, nav, w, f)
}

/// The error model's nominal point at a truth state.
fn nominal(t: &TruthState, w: Vector3<f64>, f: Vector3<f64>) -> Nominal {
    Nominal {
        v_n: t.v_n,
        q_bn: t.q_bn,
        f_b: f,
        omega_ib_b: w,
        lat: t.lat,
        h: t.h,
        tau: 4374.0,
    }
}

/// F and the noise density at a nominal point (the start of every propagation).
fn error_model(nom: &Nominal, cfg: &Config) -> (MatN, MatN) {
    (
        system_matrix(nom, QuaternionBlock::Derived),
        process_noise_density(nom, cfg.noise_accel, cfg.noise_gyro, cfg.sigma0_current),
    )
}

fn benches(c: &mut Criterion) {
    let cfg = Config::default();
    let (t, nav, w, f) = turn_point();

    c.bench_function("strapdown_step", |b| {
        // A warm latitude memo, as in the filter (`strapdown::step` alone would refill it).
        let mut memo = LatitudeMemo::default();
        b.iter_batched_ref(
            || nav,
            |n| strapdown::step_cached(n, &mut memo, black_box(0.01), &w, &f),
            BatchSize::SmallInput,
        )
    });

    let nom = nominal(&t, w, f);
    let filter = Filter::new(&cfg).unwrap();
    let p0 = *filter.covariance();
    c.bench_function("covariance_propagation_1s", |b| {
        b.iter_batched_ref(
            || p0,
            |p| {
                let (fm, q) = error_model(black_box(&nom), &cfg);
                let (phi, qd) = discretize(&fm, &q, 1.0, nom.tau, cfg.sigma0_current);
                kalman::propagate(p, &phi, &qd);
            },
            BatchSize::SmallInput,
        )
    });

    let est = LogEstimates {
        scale_factor: 0.01,
        bias: 0.1,
        current: Vector2::new(0.2, -0.1),
    };
    let measure = || {
        log_measurement(
            &(t.v_n + Vector3::new(0.05, -0.02, 0.0)),
            &t.q_bn,
            4.7,
            4.6,
            &est,
            cfg.noise_log,
        )
    };
    // The filter's update: the gain, then the low-rank Joseph form.
    c.bench_function("kalman_update", |b| {
        b.iter(|| {
            let m = measure();
            let g = kalman::gain(black_box(&p0), &m.z, &m.h, &m.r).unwrap();
            (g.dx, g.joseph_low_rank(&p0))
        })
    });
    // The reference: dense Joseph products.
    c.bench_function("kalman_update_dense", |b| {
        b.iter(|| {
            let m = measure();
            kalman::update(black_box(&p0), &m.z, &m.h, &m.r)
        })
    });

    // Whole-filter cost per IMU sample at 100 Hz, amortised over one 3 s update period
    // (300 samples: 300 mechanization steps, 3 propagations, 1 update).
    let (cfg100, s100) = samples(100.0, 1500.0);
    let warm = {
        let mut f = Filter::new(&cfg100).unwrap();
        for s in &s100[..60_000] {
            f.step_strict(&s.step_input()).unwrap();
        }
        f
    };
    c.bench_function("filter_300_samples_100hz", |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |f| {
                for s in &s100[60_000..60_300] {
                    f.step_strict(&s.step_input()).unwrap();
                }
            },
            BatchSize::SmallInput,
        )
    });

    let mut group = c.benchmark_group("scenario");
    group.sample_size(10);
    group.bench_function("paper_scenario_1500s_100hz", |b| {
        b.iter(|| {
            let mut f = Filter::new(&cfg100).unwrap();
            for s in &s100 {
                f.step_strict(&s.step_input()).unwrap();
            }
            f.solution()
        })
    });
    group.finish();
}

// ---------------------------------------------------------------------------------------
// Benchmarks of `tools/bench` (its report reads target/criterion/*/new/estimates.json).

/// Runs the whole filter over `s` from a fresh filter; returns the final solution.
fn run_all(cfg: &Config, s: &[Sample]) -> emlog_ins_core::Solution {
    let mut f = Filter::new(cfg).unwrap();
    for s in s {
        f.step_strict(&s.step_input()).unwrap();
    }
    f.solution()
}

/// The paper's scenario at 50 Hz and at 4 × 1500 s (the paper's trajectory continues straight),
/// the scaling of the time with the simulated duration, and the pieces of the optimised path
/// in a form with no per-iteration setup.
fn bench_matrix(c: &mut Criterion) {
    use criterion::SamplingMode;
    use std::time::Duration;

    // The pieces, without the per-iteration setup of `iter_batched_ref`.
    let cfg = Config::default();
    let (t, nav, w, f) = turn_point();
    c.bench_function("strapdown_step_x1000", |b| {
        b.iter(|| {
            let (mut n, mut memo) = (nav, LatitudeMemo::default());
            for _ in 0..1000 {
                strapdown::step_cached(&mut n, &mut memo, black_box(0.01), &w, &f);
            }
            n
        })
    });
    let nom = nominal(&t, w, f);
    let p0 = *Filter::new(&cfg).unwrap().covariance();
    c.bench_function("covariance_propagation_blocked_1s", |b| {
        b.iter_batched_ref(
            || p0,
            |p| {
                let (fm, q) = error_model(black_box(&nom), &cfg);
                emlog_ins_core::error_model::propagate_blocked(
                    p,
                    &fm,
                    &q,
                    1.0,
                    nom.tau,
                    cfg.sigma0_current,
                );
            },
            BatchSize::SmallInput,
        )
    });

    let mut group = c.benchmark_group("scenario");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2));
    for (rate, seconds, name) in [
        (50.0, 1500.0, "paper_scenario_1500s_50hz"),
        (100.0, 6000.0, "paper_scenario_4x1500s_100hz"),
        (50.0, 6000.0, "paper_scenario_4x1500s_50hz"),
    ] {
        let (cfg_r, s) = samples(rate, seconds);
        group.bench_function(name, |b| b.iter(|| run_all(&cfg_r, &s)));
    }
    group.finish();

    // Time against simulated duration at 100 Hz: prefixes of one 6000 s draw.
    let (cfg100, s100) = samples(100.0, 6000.0);
    let mut group = c.benchmark_group("scaling");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2));
    for seconds in [375usize, 750, 1500, 3000, 6000] {
        let prefix = &s100[..seconds * 100];
        group.bench_function(format!("duration_{seconds}s_100hz"), |b| {
            b.iter(|| run_all(&cfg100, prefix))
        });
    }
    group.finish();
}

/// Runs of the Monte Carlo campaign in `tools/bench` (each one a draw of the paper's scenario,
/// its simulated sensors and the filter; at the default 50 Hz IMU).
const MC_RUNS: usize = 8;
/// Simulated duration of each Monte Carlo run \[s\].
const MC_DURATION: f64 = 300.0;

/// A Monte Carlo campaign of independent runs on 1 and on 2 worker threads (the runs of
/// `analysis::monte_carlo_run`; the command line runs them on a rayon pool).
fn bench_monte_carlo(c: &mut Criterion) {
    use criterion::SamplingMode;
    use emlog_ins_core::analysis::{monte_carlo, monte_carlo_run, McSettings, ScenarioOptions};
    use std::time::Duration;

    let cfg = Config::default();
    let mut group = c.benchmark_group("monte_carlo");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let settings = McSettings {
        runs: MC_RUNS,
        seed: 1,
        duration: MC_DURATION,
        record_every: 10.0,
        options: ScenarioOptions::default(),
    };
    let settings = black_box(&settings);
    let name = |threads: usize| format!("runs_{MC_RUNS}x{MC_DURATION}s_threads_{threads}");
    group.bench_function(name(1), |b| b.iter(|| monte_carlo(&cfg, settings).unwrap()));
    // Two workers, each taking every other run.
    group.bench_function(name(2), |b| {
        b.iter(|| {
            std::thread::scope(|s| {
                let workers: Vec<_> = (0..2)
                    .map(|w| {
                        let cfg = &cfg;
                        s.spawn(move || {
                            (w..MC_RUNS)
                                .step_by(2)
                                .map(|i| monte_carlo_run(cfg, settings, i).unwrap())
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                workers
                    .into_iter()
                    .map(|h| h.join().expect("worker"))
                    .collect::<Vec<_>>()
            })
        })
    });
    group.finish();
}

/// The group that `criterion_main!` runs, in a private module: `criterion_group!` declares a
/// `pub fn` without documentation.
mod group {
    use super::{bench_matrix, bench_monte_carlo, benches};
    criterion::criterion_group!(filter, benches, bench_matrix, bench_monte_carlo);
}
criterion_main!(group::filter);
