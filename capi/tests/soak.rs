//! Soak test of the C ABI: 8 handles in 8 threads, each running its own seeded scenario of
//! the paper (misaligned INS, sensor errors, Markov sea current) for 24 h of simulated time
//! at 50 Hz (4.32 million steps each), checking every step's status and every output, then
//! the same 8 scenarios one after the other in one thread: each thread's whole output
//! history (a hash of every solution), final solution and state bytes must equal the serial
//! run's bit for bit.
//!
//! Ignored by default (minutes); run by `tools/soak`, or
//! `cargo test --release -p emlog-ins --test soak -- --ignored --nocapture`.
//! `EMLOG_INS_SOAK_SECONDS` shortens the simulated duration. The non-ignored
//! `eight_threads_equal_serial_runs_short` runs the same checks for 120 s.

mod common;

use emlog_ins::EmLogInsStatus::EMLOG_INS_OK;
use emlog_ins::{emlog_ins_free, emlog_ins_new, emlog_ins_save_state, emlog_ins_solution};
use emlog_ins::{emlog_ins_state_size, EmLogInsConfig, EmLogInsSolution};
use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::sim::SensorSim;
use emlog_ins_core::solution::QUANTITIES;
use std::time::Instant;

/// IMU and log rate [Hz].
const RATE: f64 = 50.0;
/// Handles (and threads).
const N: usize = 8;

/// What one run produced.
#[derive(Debug, PartialEq)]
struct RunResult {
    steps: u64,
    /// FNV-1a over the bytes of every solution after every step.
    history: u64,
    final_solution: Vec<u64>,
    state: Vec<u8>,
    updates: u64,
    max_sigma_heading: f64,
}

fn fnv(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Every quantity of a solution (the core's table), as the bits of its double; all finite.
fn doubles(s: &EmLogInsSolution) -> Vec<u64> {
    let core = s.to_core();
    QUANTITIES
        .iter()
        .map(|q| {
            let x = (q.get)(&core);
            assert!(x.is_finite(), "{} = {x} at t = {} s", q.name, s.time);
            x.to_bits()
        })
        .collect()
}

/// Runs scenario `seed` for `duration` s through the C ABI, checking every step.
fn run(seed: u64, duration: f64) -> RunResult {
    let sc = draw_scenario(&Config::default(), seed, duration);
    let cfg = EmLogInsConfig::from_core(&sc.filter_cfg);
    let mut ins = std::ptr::null_mut();
    assert_eq!(unsafe { emlog_ins_new(&cfg, &mut ins) }, EMLOG_INS_OK);
    let n = (duration * RATE).round() as u64;
    let mut sol = EmLogInsSolution {
        struct_size: std::mem::size_of::<EmLogInsSolution>() as u32,
        ..Default::default()
    };
    let mut history = 0xcbf2_9ce4_8422_2325_u64;
    let mut max_sigma_heading: f64 = 0.0;
    let mut bits = Vec::new();
    for (k, s) in SensorSim::new(&sc.truth, sc.errors, RATE, sc.noise_seed)
        .take(n as usize)
        .enumerate()
    {
        assert_eq!(common::step(ins, &s), EMLOG_INS_OK, "seed {seed}, step {k}");
        assert_eq!(unsafe { emlog_ins_solution(ins, &mut sol) }, EMLOG_INS_OK);
        bits = doubles(&sol);
        for b in &bits {
            history = fnv(history, &b.to_le_bytes());
        }
        max_sigma_heading = max_sigma_heading.max(sol.sigma.heading);
    }
    let mut size = 0usize;
    assert_eq!(
        unsafe { emlog_ins_state_size(ins, &mut size) },
        EMLOG_INS_OK
    );
    let mut state = vec![0u8; size];
    let mut written = 0usize;
    assert_eq!(
        unsafe { emlog_ins_save_state(ins, state.as_mut_ptr(), size, &mut written) },
        EMLOG_INS_OK
    );
    unsafe { emlog_ins_free(ins) };
    let expected_time = n as f64 / RATE;
    assert!(
        (sol.time - expected_time).abs() < 1e-6 * expected_time.max(1.0),
        "time {} s after {n} steps",
        sol.time
    );
    RunResult {
        steps: n,
        history,
        final_solution: bits,
        state,
        updates: sol.kf.updates,
        max_sigma_heading,
    }
}

/// Runs the 8 scenarios in 8 threads, then serially, and compares.
fn threads_equal_serial(duration: f64) {
    let seeds: Vec<u64> = (1..=N as u64).collect();
    let t0 = Instant::now();
    let threaded: Vec<RunResult> = std::thread::scope(|s| {
        let handles: Vec<_> = seeds
            .iter()
            .map(|&seed| s.spawn(move || run(seed, duration)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let t_threads = t0.elapsed();
    let t1 = Instant::now();
    let serial: Vec<RunResult> = seeds.iter().map(|&seed| run(seed, duration)).collect();
    let t_serial = t1.elapsed();
    let steps: u64 = serial.iter().map(|r| r.steps).sum();
    println!(
        "soak: {N} handles x {duration} s at {RATE} Hz ({steps} steps in all): \
         {N} threads {:.1} s, serial {:.1} s",
        t_threads.as_secs_f64(),
        t_serial.as_secs_f64()
    );
    // Kalman updates every kf.period (3 s): the filter kept running to the end.
    let expected_updates = (duration / Config::default().kf_period).floor() as u64;
    for (seed, (a, b)) in seeds.iter().zip(threaded.iter().zip(&serial)) {
        println!(
            "soak: seed {seed}: {} steps, {} updates, max sigma.heading {:.3e} rad, \
             history {:016x}",
            b.steps, b.updates, b.max_sigma_heading, b.history
        );
        assert!(
            a == b,
            "seed {seed}: the threaded run differs from the serial one"
        );
        assert!(
            b.updates >= expected_updates * 9 / 10,
            "seed {seed}: only {} of {expected_updates} updates applied",
            b.updates
        );
        assert!(b.max_sigma_heading < 0.2, "seed {seed}: sigma.heading grew");
    }
    // The scenarios differ (the comparison is not between identical runs).
    for i in 1..N {
        assert_ne!(serial[i].history, serial[0].history);
    }
}

#[test]
fn eight_threads_equal_serial_runs_short() {
    threads_equal_serial(120.0);
}

#[test]
#[ignore = "soak: minutes; run by tools/soak"]
fn soak_24h_8_threads_equal_serial() {
    let duration = std::env::var("EMLOG_INS_SOAK_SECONDS")
        .ok()
        .map(|s| {
            s.parse::<f64>()
                .expect("EMLOG_INS_SOAK_SECONDS is a number")
        })
        .unwrap_or(86_400.0);
    threads_equal_serial(duration);
}
