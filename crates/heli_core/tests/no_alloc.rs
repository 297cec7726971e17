//! A step and a rollout never touch the heap: a counting global allocator
//! proves it for both modes, both network sizes and the real-time controller,
//! for the paper's controllers, the baselines and the lag-aware controllers.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use heli_core::scenario::{ControllerKind, Layout as Centres, Mode, PlantParams, RateSource, Scenario};
use heli_core::simulator::sampled::SampledController;
use heli_core::{Record, Simulator, Vec2, Vec4};

struct Counting;

thread_local! {
    // Per thread, so that tests running in parallel do not count each other.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn scenario(mode: Mode, nodes: usize) -> Scenario {
    let mut sc = Scenario::default();
    sc.simulation.mode = mode;
    sc.simulation.t_end = 0.05;
    sc.fault.tf = 0.02; // cross the fault inside the run
    sc.rbf.nodes = nodes;
    if nodes == 55 {
        sc.rbf.observer.layout = Centres::Diagonal;
        sc.rbf.controller.layout = Centres::Diagonal;
    }
    sc
}

struct Buffers(Vec<Vec<f64>>);

impl Buffers {
    fn new(n: usize) -> Self {
        Self([1, 4, 4, 2, 2, 2, 2, 1, 1].iter().map(|w| vec![0.0; w * n]).collect())
    }
    fn record(&mut self) -> Record<'_> {
        let [t, x, x_hat, x_d, u, u_applied, y_f, lambda_hat, zeta_hat] = &mut self.0[..] else { unreachable!() };
        Record { t, x, x_hat, x_d, u, u_applied, y_f, lambda_hat, zeta_hat }
    }
}

/// The measured-signal form, with sensor noise and rounding and the wind's
/// gusts: the regressor estimator, the noise source and the wind's generator.
fn measured(sc: Scenario) -> Scenario {
    let mut sc = sc.measured_form(Some(heli_core::scenario::measured_form::OMEGA_O)).unwrap();
    sc.sensor.noise = [1e-3; 2];
    sc.sensor.resolution = [2e-3; 2];
    sc.disturbance.kind = heli_core::scenario::DisturbanceKind::Gusts;
    sc
}

/// The baselines (`docs/baselines.md`) with each rate source, saturated so
/// that the anti-windup acts.
fn baselines(sc: Scenario) -> impl Iterator<Item = Scenario> {
    [ControllerKind::Lqr, ControllerKind::Pid].into_iter().flat_map(move |kind| {
        [RateSource::DirtyDerivative, RateSource::Observer].into_iter().map({
            let sc = sc.clone();
            move |rate| {
                let mut sc = sc.clone();
                sc.controller.kind = kind;
                sc.baseline.rate = rate;
                sc.saturation.enabled = true;
                sc
            }
        })
    })
}

/// The lag-aware controllers (`docs/ftc-machine.md`) on the twin, sampled
/// at 500 Hz (their LQ servo's design rate), with the sensor's noise and
/// rounding, crossing the calibration's solve and the fault.
fn lag_aware(nodes: usize) -> impl Iterator<Item = Scenario> {
    [ControllerKind::Ftc, ControllerKind::Ftlqr].into_iter().map(move |kind| {
        let mut sc = measured(scenario(Mode::Sampled, nodes));
        sc.disturbance.kind = heli_core::scenario::DisturbanceKind::None;
        sc.plant = PlantParams::aero2_twin();
        sc.model = PlantParams::aero2_twin();
        sc.controller.kind = kind;
        sc.saturation.enabled = true;
        sc.simulation.sample_rate = 500.0;
        sc.simulation.record_dt = 2e-3;
        sc.simulation.t_end = 0.1;
        sc.fault.tf = 0.06;
        sc.ftc.estimator.t_cal0 = 0.01;
        sc.ftc.estimator.t_cal1 = 0.04;
        sc
    })
}

fn check_simulator<const N: usize>(mode: Mode) {
    check_scenario::<N>(scenario(mode, N));
    check_scenario::<N>(measured(scenario(mode, N)));
    for sc in baselines(scenario(mode, N)) {
        check_scenario::<N>(sc);
    }
    if mode == Mode::Sampled {
        for sc in lag_aware(N) {
            check_scenario::<N>(sc);
        }
    }
}

fn check_scenario<const N: usize>(sc: Scenario) {
    let mode = sc.simulation.mode;
    let mut sim = Box::new(Simulator::<N>::new(&sc).unwrap());
    let mut buffers = Buffers::new(sim.records_remaining());
    let mut record = buffers.record();
    let n = allocations_during(|| {
        for _ in 0..10 {
            sim.sample();
            sim.advance();
        }
        let written = sim.rollout(&mut record);
        assert!(written > 10);
    });
    assert!(!sim.diverged());
    assert_eq!(n, 0, "{n} heap allocations in step/rollout ({mode:?}, N = {N})");
}

#[test]
fn continuous_step_and_rollout_do_not_allocate() {
    check_simulator::<256>(Mode::Continuous);
    check_simulator::<55>(Mode::Continuous);
}

/// The adaptive pair (dp5), and fixed-step RK4 across the corners (the
/// default locates them): their stage buffers, dense output and event search
/// are allocated once.
#[test]
fn adaptive_and_event_steps_do_not_allocate() {
    use heli_core::scenario::simulation::Integrator;
    for nodes in [256, 55] {
        let mut sc = scenario(Mode::Continuous, nodes);
        sc.simulation.integrator = Integrator::Dp5;
        let mut across = scenario(Mode::Continuous, nodes);
        across.simulation.corner_events = false;
        for sc in [sc.clone(), measured(sc), across] {
            if nodes == 256 {
                check_scenario::<256>(sc);
            } else {
                check_scenario::<55>(sc);
            }
        }
    }
}

#[test]
fn sampled_step_and_rollout_do_not_allocate() {
    check_simulator::<256>(Mode::Sampled);
    check_simulator::<55>(Mode::Sampled);
}

#[test]
fn realtime_controller_step_does_not_allocate() {
    let all = [scenario(Mode::Sampled, 256), measured(scenario(Mode::Sampled, 256))];
    for sc in all.into_iter().chain(baselines(scenario(Mode::Sampled, 256))).chain(lag_aware(256)) {
        let mut ctl = Box::new(SampledController::<256>::new(&sc).unwrap());
        let n = allocations_during(|| {
            for k in 0..100 {
                let t = k as f64 * 1e-3;
                let x = Vec4::new(0.01 * t, 0.0, 0.0, 0.0);
                let speeds = if k % 3 == 0 { Vec2::repeat(f64::NAN) } else { Vec2::new(100.0, -50.0) };
                if k % 10 == 5 {
                    ctl.step_held(t, &Vec2::new(x[0], x[1]), &x, &Vec2::new(1.0, -1.0)).unwrap();
                } else {
                    ctl.step_sensed(t, &Vec2::new(x[0], x[1]), &x, &speeds, None).unwrap();
                }
            }
        });
        assert_eq!(n, 0, "{n} heap allocations in SampledController::step");
    }
}

/// A run that keeps no trajectory pays for none: run to its end it allocates
/// nothing, and its metrics are those of the same run recorded row by row,
/// to the bit (RK4 and the adaptive pair, whose records come from its dense
/// output: a run without records still takes its samples on the metrics'
/// grid, and nothing more).
#[test]
fn a_metrics_only_run_allocates_nothing_and_measures_what_a_recorded_run_does() {
    use heli_core::scenario::simulation::Integrator;
    for integrator in [Integrator::Rk4, Integrator::Dp5] {
        let mut sc = scenario(Mode::Continuous, 256);
        sc.simulation.integrator = integrator;
        sc.simulation.t_end = 0.2;
        sc.fault.tf = 0.1;
        let mut metrics_only = Box::new(Simulator::<256>::new(&sc).unwrap());
        let n = allocations_during(|| metrics_only.run_to_end());
        assert_eq!(n, 0, "{n} heap allocations in a run to the end ({integrator:?})");
        let mut recorded = Box::new(Simulator::<256>::new(&sc).unwrap());
        let mut buffers = Buffers::new(recorded.records_remaining());
        let rows = recorded.rollout(&mut buffers.record());
        assert_eq!(rows, 201);
        // Debug prints each float so that it reads back exactly (NaN included).
        let (a, b) = (format!("{:?}", metrics_only.metrics()), format!("{:?}", recorded.metrics()));
        assert_eq!(a, b, "{integrator:?}");
    }
}
