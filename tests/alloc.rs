//! Memory of the filter: its size, and no heap allocation per step in steady state.
//!
//! A counting global allocator (it only counts, then forwards to the system allocator)
//! counts the allocations made on the test's own thread while counting is switched on. After
//! a warm-up over the paper's scenario (samples generated beforehand), 10,000 steps at 100 Hz
//! — 100 covariance grid points and 33 Kalman updates — must allocate nothing; so must a log
//! outage, a run of gate rejections up to the recovery re-inflation, steps split into several
//! sub-steps, a rejected (NaN) sample and `solution()`.
//!
//! `cargo test --release -p emlog-ins-core --test alloc -- --nocapture` also prints a
//! `BENCH_MEMORY {...}` line that `tools/bench` puts into its report.

use emlog_ins_core::analysis::draw_scenario;
use emlog_ins_core::config::Config;
use emlog_ins_core::filter::{KF_STATUS_INFLATED, KF_STATUS_LOG_INCONSISTENT, KF_STATUS_REJECTED};
use emlog_ins_core::sim::{Sample, SensorSim};
use emlog_ins_core::StepInput;
use emlog_ins_core::{Filter, Solution};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts allocations (alloc, alloc_zeroed, realloc) of the threads that switched counting on.
struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
    static BYTES: Cell<u64> = const { Cell::new(0) };
}

fn note(size: usize) {
    // `try_with`: the allocator may be called while thread-locals are being destroyed.
    let _ = ON.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            let _ = BYTES.try_with(|b| b.set(b.get() + size as u64));
        }
    });
}

// SAFETY: forwards every call unchanged to `System`; only counts on the side.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: the caller's contract, forwarded.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: the caller's contract, forwarded.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract, forwarded.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        // SAFETY: the caller's contract, forwarded.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` with counting on; returns its result and the (allocations, bytes) it made.
fn counted<T>(f: impl FnOnce() -> T) -> (T, u64, u64) {
    COUNT.with(|c| c.set(0));
    BYTES.with(|b| b.set(0));
    ON.with(|on| on.set(true));
    let r = f();
    ON.with(|on| on.set(false));
    (r, COUNT.with(|c| c.get()), BYTES.with(|b| b.get()))
}

/// The paper's scenario (Monte Carlo draw, seed 1) at `rate` Hz over `seconds`.
fn scenario(rate: f64, max_step: f64, seconds: f64) -> (Config, Vec<Sample>) {
    let cfg = Config {
        imu_max_step: max_step,
        ..Config::default()
    };
    let sc = draw_scenario(&cfg, 1, seconds + 10.0);
    let s = SensorSim::new(&sc.truth, sc.errors, rate, sc.noise_seed)
        .take((seconds * rate).round() as usize)
        .collect();
    (sc.filter_cfg, s)
}

fn step_all(f: &mut Filter, s: &[Sample]) {
    for s in s {
        f.step_strict(&s.step_input()).unwrap();
    }
}

#[test]
fn the_counter_counts() {
    let (v, n, bytes) = counted(|| vec![1.0f64; 100]);
    assert_eq!(v.len(), 100);
    assert_eq!(n, 1);
    assert_eq!(bytes, 800);
}

#[test]
fn steady_state_steps_do_not_allocate() {
    println!(
        "BENCH_MEMORY {{\"filter_bytes\": {}, \"solution_bytes\": {}, \"config_bytes\": {}, \"state_bytes\": {}}}",
        std::mem::size_of::<Filter>(),
        std::mem::size_of::<Solution>(),
        std::mem::size_of::<Config>(),
        Filter::new(&Config::default()).unwrap().to_bytes().len()
    );
    // Everything on the stack / inline: a filter is a few kilobytes, no pointers to follow.
    assert!(std::mem::size_of::<Filter>() <= 4096);

    let warm = 30_000; // 300 s at 100 Hz
    let measured = 10_000; // 100 s: 100 grid points, 33 Kalman updates
    let (cfg, s) = scenario(100.0, 0.01, 600.0);
    let mut f = Filter::new(&cfg).unwrap();
    step_all(&mut f, &s[..warm]);
    let updates0 = f.solution().kf.updates;

    let ((), n, bytes) = counted(|| step_all(&mut f, &s[warm..warm + measured]));
    let sol = f.solution();
    assert_eq!(
        sol.kf.updates - updates0,
        33,
        "the counted steps include updates"
    );
    assert_eq!(
        (n, bytes),
        (0, 0),
        "{n} allocations ({bytes} bytes) in {measured} steady-state steps"
    );

    // solution() and a rejected sample allocate nothing either.
    let (sol2, n, _) = counted(|| f.solution());
    assert_eq!(n, 0, "solution() allocated");
    assert_eq!(sol2, sol);
    let before = f.clone();
    let bad = StepInput::imu(0.01, [f64::NAN, 0.0, 0.0], [0.0, 0.0, -9.8]).with_log(3.0, true);
    let (r, n, _) = counted(|| f.step_strict(&bad));
    assert!(r.is_err());
    assert_eq!(n, 0, "a rejected sample allocated");
    assert_eq!(f, before);

    // A log outage (30 s), then a log 5 m/s off for 90 s: gate rejections, the recovery's
    // re-inflation, rejections again; then steps of 5 IMU samples' length (sub-steps).
    let mut k = warm + measured;
    let ((), n, bytes) = counted(|| {
        for s in &s[k..k + 3000] {
            f.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(s.log_speed, false))
                .unwrap();
        }
        k += 3000;
        for s in &s[k..k + 9000] {
            f.step_strict(&StepInput::imu(s.dt, s.gyro, s.accel).with_log(s.log_speed + 5.0, true))
                .unwrap();
        }
        k += 9000;
    });
    let sol = f.solution();
    assert!(sol.kf.rejected >= 20, "rejections: {}", sol.kf.rejected);
    assert!(
        [
            KF_STATUS_REJECTED,
            KF_STATUS_INFLATED,
            KF_STATUS_LOG_INCONSISTENT
        ]
        .contains(&sol.kf.status),
        "status {}",
        sol.kf.status
    );
    assert_eq!(
        (n, bytes),
        (0, 0),
        "{n} allocations ({bytes} bytes) through an outage and rejected updates"
    );
    let ((), n, _) = counted(|| {
        for c in s[k..k + 5000].chunks_exact(5) {
            let dt: f64 = c.iter().map(|s| s.dt).sum();
            f.step_strict(
                &StepInput::imu(dt, c[0].gyro, c[0].accel).with_log(c[0].log_speed, true),
            )
            .unwrap();
        }
    });
    assert_eq!(n, 0, "steps with sub-steps allocated");
}

#[test]
fn steady_state_at_50_hz_does_not_allocate() {
    let (cfg, s) = scenario(50.0, Config::default().imu_max_step, 400.0);
    let mut f = Filter::new(&cfg).unwrap();
    step_all(&mut f, &s[..10_000]);
    let ((), n, bytes) = counted(|| step_all(&mut f, &s[10_000..]));
    assert_eq!(
        (n, bytes),
        (0, 0),
        "{n} allocations ({bytes} bytes) at 50 Hz"
    );
}
