//! A branch-free `exp` the compiler vectorises, for the RBF networks' Gaussians
//! (most of the work of a step: 512 exponentials per closed-loop evaluation).
//!
//! `exp(x) = 2^n exp(r)`, `n = round(x / ln 2)`, `r = x - n ln 2` (Cody-Waite,
//! two-part ln 2), `exp(r)` by its Taylor polynomial of degree 13 on
//! `|r| <= ln2 / 2` (truncation below 1.2e-17 relative), and `2^n` assembled
//! in the exponent bits. Relative error against `f64::exp` is within a few
//! ulp (the test bounds it at 1e-15) for `x` in [-708, 0]; below -708 the
//! result is 0 (`f64::exp` gives subnormals there, below 3e-308).

const LOG2_E: f64 = std::f64::consts::LOG2_E;
const LN2_HI: f64 = 0.693_147_180_369_123_816_49;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// 1.5 * 2^52: adding it rounds to an integer held in the low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// Below this, exp underflows past the normal range.
const MIN_ARG: f64 = -708.0;

/// 1/k! for k = 0..=13, highest first (Horner).
const COEFFS: [f64; 14] = [
    1.0 / 6_227_020_800.0,
    1.0 / 479_001_600.0,
    1.0 / 39_916_800.0,
    1.0 / 3_628_800.0,
    1.0 / 362_880.0,
    1.0 / 40_320.0,
    1.0 / 5_040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    0.5,
    1.0,
    1.0,
];

/// exp(x) for x <= 0 (x > 0 is clamped to 0: only Gaussians call this).
#[inline(always)]
pub fn exp_nonpositive(x: f64) -> f64 {
    let xc = x.clamp(MIN_ARG, 0.0);
    let t = xc * LOG2_E + ROUND;
    let n = t - ROUND;
    let r = (xc - n * LN2_HI) - n * LN2_LO;
    let mut p = COEFFS[0];
    for &c in &COEFFS[1..] {
        p = p * r + c;
    }
    // n sits in the low bits of t; 2^n = bits (n + 1023) << 52.
    let n_int = t.to_bits().wrapping_sub(ROUND.to_bits());
    let scale = f64::from_bits(n_int.wrapping_add(1023) << 52);
    let y = p * scale;
    if x < MIN_ARG {
        0.0
    } else {
        y
    }
}
