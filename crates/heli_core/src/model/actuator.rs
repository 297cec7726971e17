//! What stands between the command u and the plant: the amplifier's
//! saturation, then the motor's asymmetric dead zone (8); the `[saturation]`,
//! `[dead_zone]` and `[model_dead_zone]` sections.

use serde::{Deserialize, Serialize};

use crate::validate::{each, non_negative, non_positive, positive, Check};
use std::sync::atomic::{AtomicU32, AtomicU64, AtomicU8, AtomicUsize, Ordering};

use crate::linalg::Vec2;

/// The asymmetric dead zone (8), per channel (pitch, yaw):
/// `O(u) = br (u - hr)` for `u >= hr`, `0` for `hl < u < hr`, `bl (u - hl)` for `u <= hl`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeadZone {
    /// Apply (8); when false, O is the identity.
    pub enabled: bool,
    /// Slope right of the dead band (V/V), (8).
    pub br: [f64; 2],
    /// Slope left of the dead band (V/V), (8).
    pub bl: [f64; 2],
    /// Right break point (V), where the dead band ends, (8).
    pub hr: [f64; 2],
    /// Left break point (V, <= 0), where the dead band begins, (8).
    pub hl: [f64; 2],
}

impl Default for DeadZone {
    /// Section IV: br = 1.5, bl = 1.45, hr = 0.5, hl = -0.4 on both channels.
    fn default() -> Self {
        Self { enabled: true, br: [1.5; 2], bl: [1.45; 2], hr: [0.5; 2], hl: [-0.4; 2] }
    }
}

/// The amplifier's voltage limit, per channel (Section V: [-24 V, 24 V]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Saturation {
    /// Clamp the command; when false, it passes unchanged.
    pub enabled: bool,
    /// Largest |u| per channel (V): `u_sat = clamp(u, -limit, limit)`.
    pub limit: [f64; 2],
}

impl Default for Saturation {
    /// Off, as in the paper's simulations; the Aero 2's range is +-24 V.
    fn default() -> Self {
        Self { enabled: false, limit: [24.0; 2] }
    }
}

impl DeadZone {
    /// The section's rules; `at` names it in errors (`"dead_zone"` or `"model_dead_zone"`).
    pub fn validate(&self, at: &str) -> Check {
        each(&format!("{at}.br"), &self.br, positive)?;
        each(&format!("{at}.bl"), &self.bl, positive)?;
        each(&format!("{at}.hr"), &self.hr, non_negative)?;
        each(&format!("{at}.hl"), &self.hl, non_positive)
    }

    /// O(u) of (8), per channel; the identity when disabled.
    #[inline]
    pub fn apply(&self, u: &Vec2) -> Vec2 {
        if !self.enabled {
            return *u;
        }
        Vec2::from_fn(|j, _| {
            let v = u[j];
            if v >= self.hr[j] {
                self.br[j] * (v - self.hr[j])
            } else if v <= self.hl[j] {
                self.bl[j] * (v - self.hl[j])
            } else {
                0.0
            }
        })
    }
}

impl Saturation {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        each("saturation.limit", &self.limit, positive)
    }

    /// `clamp(u, -limit, limit)` per channel; the identity when disabled.
    #[inline]
    pub fn apply(&self, u: &Vec2) -> Vec2 {
        if !self.enabled {
            return *u;
        }
        Vec2::from_fn(|j, _| u[j].clamp(-self.limit[j], self.limit[j]))
    }
}

/// Saturation followed by the dead zone: `u_applied = O(sat(u))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    pub saturation: Saturation,
    pub dead_zone: DeadZone,
}

impl Actuator {
    #[inline]
    pub fn apply(&self, u: &Vec2) -> Vec2 {
        self.dead_zone.apply(&self.saturation.apply(u))
    }
}

/// Which linear piece of the saturation and of the dead zone (8) a command
/// is on, per channel: -1 (clamped low / left of hl), 0 (linear / dead
/// band), +1 (clamped high / right of hr). Inside one piece O(sat(u)) is
/// affine in u, so a vector field evaluated with its pieces held fixed is
/// smooth; `docs/model.md` ("Integration events") uses this to locate the
/// instants at which the command crosses a corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Branch {
    pub sat: [i8; 2],
    pub dz: [i8; 2],
}

impl Saturation {
    #[inline]
    fn branch(&self, v: f64, j: usize) -> i8 {
        let l = self.limit[j];
        match self.enabled {
            true if v > l => 1,
            true if v < -l => -1,
            _ => 0,
        }
    }

    #[inline]
    fn on(&self, v: f64, j: usize, b: i8) -> f64 {
        match b {
            1 => self.limit[j],
            -1 => -self.limit[j],
            _ => v,
        }
    }

    /// How far v lies inside piece b (negative: outside).
    #[inline]
    fn margin(&self, v: f64, j: usize, b: i8) -> f64 {
        let l = self.limit[j];
        match (self.enabled, b) {
            (false, _) => f64::INFINITY,
            (true, 1) => v - l,
            (true, -1) => -l - v,
            (true, _) => (v + l).min(l - v),
        }
    }
}

impl DeadZone {
    #[inline]
    fn branch(&self, v: f64, j: usize) -> i8 {
        match self.enabled {
            true if v >= self.hr[j] => 1,
            true if v <= self.hl[j] => -1,
            _ => 0,
        }
    }

    /// (8) on piece b, whatever side of the corners v is on.
    #[inline]
    fn on(&self, v: f64, j: usize, b: i8) -> f64 {
        match (self.enabled, b) {
            (false, _) => v,
            (true, 1) => self.br[j] * (v - self.hr[j]),
            (true, -1) => self.bl[j] * (v - self.hl[j]),
            (true, _) => 0.0,
        }
    }

    #[inline]
    fn margin(&self, v: f64, j: usize, b: i8) -> f64 {
        match (self.enabled, b) {
            (false, _) => f64::INFINITY,
            (true, 1) => v - self.hr[j],
            (true, -1) => self.hl[j] - v,
            (true, _) => (v - self.hl[j]).min(self.hr[j] - v),
        }
    }
}

impl Actuator {
    /// The pieces u is on.
    #[inline]
    pub fn branch(&self, u: &Vec2) -> Branch {
        let mut b = Branch::default();
        for j in 0..2 {
            b.sat[j] = self.saturation.branch(u[j], j);
            b.dz[j] = self.dead_zone.branch(self.saturation.on(u[j], j, b.sat[j]), j);
        }
        b
    }

    /// O(sat(u)) with the pieces held at b: equal to [`Actuator::apply`]
    /// (bit for bit) when u is on b, its affine continuation otherwise.
    #[inline]
    pub fn apply_on(&self, u: &Vec2, b: &Branch) -> Vec2 {
        Vec2::from_fn(|j, _| self.dead_zone.on(self.saturation.on(u[j], j, b.sat[j]), j, b.dz[j]))
    }

    /// How far u lies inside the pieces b, the least over both channels and
    /// both maps (negative: u has left them).
    #[inline]
    pub fn margin(&self, u: &Vec2, b: &Branch) -> f64 {
        (0..2)
            .map(|j| {
                let v = self.saturation.on(u[j], j, b.sat[j]);
                self.saturation.margin(u[j], j, b.sat[j]).min(self.dead_zone.margin(v, j, b.dz[j]))
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// Actuator calls one evaluation of the closed loop may make: the passes of
/// the analytic alpha1' (at most 50, `controller.alpha1_iterations`), the
/// observer's and the plant's.
pub const TRACE_CAPACITY: usize = 64;

/// How a [`Trace`] treats the actuator calls of an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum TraceMode {
    /// Plain (8) and saturation, nothing kept (the sampled mode, the
    /// real-time controller).
    Off = 0,
    /// Plain, and each call's pieces kept in order.
    Record = 1,
    /// Each call on the pieces kept by the last `Record`, in the same order;
    /// the least margin and the pieces the calls would have taken are kept.
    Replay = 2,
}

/// The pieces of every actuator call of one closed-loop evaluation, so that
/// the RK4 stages of a step (and the interpolated states of an event search)
/// see one smooth vector field (`docs/model.md`, "Integration events").
/// Interior mutability (the controller's evaluation takes `&self`) through
/// relaxed atomics, which compile to plain loads and stores: the trace is
/// never shared between threads, but the bindings' classes must be `Sync`.
#[derive(Debug)]
pub struct Trace {
    mode: AtomicU8,
    next: AtomicUsize,
    held: [AtomicU32; TRACE_CAPACITY],
    seen: [AtomicU32; TRACE_CAPACITY],
    margin: AtomicU64,
}

impl Branch {
    fn pack(&self) -> u32 {
        u32::from_le_bytes([self.sat[0] as u8, self.sat[1] as u8, self.dz[0] as u8, self.dz[1] as u8])
    }

    fn unpack(v: u32) -> Self {
        let b = v.to_le_bytes();
        Self { sat: [b[0] as i8, b[1] as i8], dz: [b[2] as i8, b[3] as i8] }
    }
}

impl TraceMode {
    fn from_u8(v: u8) -> Self {
        match v {
            1 => Self::Record,
            2 => Self::Replay,
            _ => Self::Off,
        }
    }
}

const R: Ordering = Ordering::Relaxed;

impl Default for Trace {
    fn default() -> Self {
        Self {
            mode: AtomicU8::new(TraceMode::Off as u8),
            next: AtomicUsize::new(0),
            held: std::array::from_fn(|_| AtomicU32::new(0)),
            seen: std::array::from_fn(|_| AtomicU32::new(0)),
            margin: AtomicU64::new(f64::INFINITY.to_bits()),
        }
    }
}

impl Clone for Trace {
    fn clone(&self) -> Self {
        let copy = |a: &[AtomicU32; TRACE_CAPACITY]| std::array::from_fn(|i| AtomicU32::new(a[i].load(R)));
        Self {
            mode: AtomicU8::new(self.mode.load(R)),
            next: AtomicUsize::new(self.next.load(R)),
            held: copy(&self.held),
            seen: copy(&self.seen),
            margin: AtomicU64::new(self.margin.load(R)),
        }
    }
}

impl Trace {
    /// Start an evaluation in `mode`.
    #[inline]
    pub fn begin(&self, mode: TraceMode) {
        self.mode.store(mode as u8, R);
        self.next.store(0, R);
        self.margin.store(f64::INFINITY.to_bits(), R);
    }

    /// O(sat(u)) through `a`, as the mode says.
    #[inline]
    pub fn apply(&self, a: &Actuator, u: &Vec2) -> Vec2 {
        let mode = TraceMode::from_u8(self.mode.load(R));
        let i = self.next.load(R);
        if mode == TraceMode::Off || i >= TRACE_CAPACITY {
            return a.apply(u);
        }
        self.next.store(i + 1, R);
        let now = a.branch(u);
        self.seen[i].store(now.pack(), R);
        if mode == TraceMode::Record {
            self.held[i].store(now.pack(), R);
            return a.apply(u);
        }
        let held = Branch::unpack(self.held[i].load(R));
        let m = self.margin().min(a.margin(u, &held));
        self.margin.store(m.to_bits(), R);
        a.apply_on(u, &held)
    }

    /// The least margin of the last `Replay` (+inf if it crossed no corner's
    /// side, negative once some command has left its piece).
    #[inline]
    pub fn margin(&self) -> f64 {
        f64::from_bits(self.margin.load(R))
    }

    /// The pieces the last evaluation's calls were on.
    pub fn seen(&self) -> [u32; TRACE_CAPACITY] {
        std::array::from_fn(|i| self.seen[i].load(R))
    }

    /// Put back pieces taken by [`Trace::seen`].
    pub fn set_seen(&self, pieces: &[u32; TRACE_CAPACITY]) {
        for (s, p) in self.seen.iter().zip(pieces) {
            s.store(*p, R);
        }
    }

    /// Hold from now on the pieces the last evaluation's calls were on.
    pub fn adopt_seen(&self) {
        for (h, s) in self.held.iter().zip(&self.seen) {
            h.store(s.load(R), R);
        }
    }
}
