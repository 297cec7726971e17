//! The hot loops of a closed-loop evaluation, compiled once per instruction
//! set and chosen at run time (the `multiversion` crate): the Gaussians of
//! (16), the leaky-gradient weight laws (34)-(35) and (57), and the
//! element-wise integrator updates of the weight matrices. One build then
//! runs on any x86-64 CPU and takes the AVX-512 or AVX2 + FMA path where the
//! CPU has it (`BENCHMARKS.md`, "Portable builds").
//!
//! Every clone computes the same sums in the same order (Rust never contracts
//! `a * b + c` into a fused multiply-add on its own), so the results are
//! bit-identical whichever clone runs: only the vector width changes.
//!
//! The selection is a cached feature test per call (multiversion's direct
//! dispatcher, the one it uses for generic functions): a few nanoseconds
//! against the 0.1 to 0.3 us of each kernel.
// multiversion's dispatcher calls the `#[target_feature]` clones through
// `unsafe` blocks after testing the CPU's features; nothing else here is unsafe.
#![allow(unsafe_code)]

pub mod fastexp;
mod weight_laws;

pub use weight_laws::{dot_and_leaky_gradient, dot_columns};

use fastexp::exp_nonpositive;
use multiversion::multiversion;

/// `out_i = exp(scale |x - c_i|^2)` (16), with the centres as I coordinate
/// arrays (`cols[k][i]` is coordinate k of centre i) and `scale = -1/b_w^2`;
/// the polynomial exponential (`fast`) or libm's.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn gaussians<const N: usize, const I: usize>(
    x: &[f64; I],
    cols: &[&[f64; N]; I],
    scale: f64,
    fast: bool,
    out: &mut [f64; N],
) {
    if fast {
        for i in 0..N {
            out[i] = exp_nonpositive(squared_distance(x, cols, i) * scale);
        }
    } else {
        for i in 0..N {
            out[i] = (squared_distance(x, cols, i) * scale).exp();
        }
    }
}

/// `|x - c_i|^2` with the centres given as I coordinate arrays.
#[inline(always)]
fn squared_distance<const N: usize, const I: usize>(x: &[f64; I], cols: &[&[f64; N]; I], i: usize) -> f64 {
    let mut d2 = 0.0;
    for k in 0..I {
        let d = x[k] - cols[k][i];
        d2 += d * d;
    }
    d2
}

/// The outer product of `out[..rows]` and `second`, spread over `out` in
/// place: `out[r n2 + c] = out[r] second[c]` (the tensor grid's last pass,
/// (16)). Rows are written last first, so that each `out[r]` is read before
/// any row overwrites it (row r starts at `r n2 >= r`).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn outer_rows_in_place(out: &mut [f64], rows: usize, second: &[f64]) {
    let n2 = second.len();
    for r in (0..rows).rev() {
        let a = out[r];
        for (o, b) in out[r * n2..(r + 1) * n2].iter_mut().zip(second) {
            *o = a * b;
        }
    }
}

/// [`outer_rows_in_place`] with rows of a fixed length M (16 on the paper's
/// grids), which unrolls: the same products, so the same bits.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn outer_rows_in_place_of<const M: usize>(out: &mut [f64], rows: usize, second: &[f64; M]) {
    for r in (0..rows).rev() {
        let a = out[r];
        let row: &mut [f64; M] = (&mut out[r * M..(r + 1) * M]).try_into().expect("a row of M");
        for c in 0..M {
            row[c] = a * second[c];
        }
    }
}

/// `max(0, max_i s_i)`, a NaN passed over as `f64::max` passes it, in eight
/// lanes: a maximum is exact, so the lanes change no bit of the sequential
/// fold (a network's largest activation, `docs/networks.md`).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn largest(s: &[f64]) -> f64 {
    let blocks = s.chunks_exact(8);
    let mut best = blocks.remainder().iter().fold(0.0_f64, |a, &b| a.max(b));
    let mut lanes = [0.0_f64; 8];
    for block in blocks {
        for k in 0..8 {
            lanes[k] = lanes[k].max(block[k]);
        }
    }
    for lane in lanes {
        best = best.max(lane);
    }
    best
}

/// `y = a + h k`, element-wise (an RK4 stage of the weights).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn set_axpy(y: &mut [f64], a: &[f64], h: f64, k: &[f64]) {
    for ((y, a), k) in y.iter_mut().zip(a).zip(k) {
        *y = a + h * k;
    }
}

/// `y += h k`, element-wise.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn add_scaled(y: &mut [f64], h: f64, k: &[f64]) {
    for (y, k) in y.iter_mut().zip(k) {
        *y += h * k;
    }
}

/// The RK4 update `y += h/6 (k0 + k3) + h/3 (k1 + k2)` in one pass.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn add_rk4(y: &mut [f64], h: f64, k: [&[f64]; 4]) {
    let (a, b) = (h / 6.0, h / 3.0);
    let [k0, k1, k2, k3] = k;
    let ks = k0.iter().zip(k1).zip(k2).zip(k3);
    for (y, (((k0, k1), k2), k3)) in y.iter_mut().zip(ks) {
        *y += a * (k0 + k3) + b * (k1 + k2);
    }
}

/// Slices shorter than this are done inline, not through the dispatcher:
/// for the state's small parts (1 to 4 numbers; the pair takes 13 parts at
/// each of its combinations) the call costs more than the arithmetic. The
/// same loop either way, so the same bits.
const SHORT: usize = 8;

/// `y_i = base_i + h sum_j c_j k_j,i`, the stage and solution combinations
/// of an explicit Runge-Kutta pair, in one pass.
#[inline]
pub fn lincomb<const K: usize>(y: &mut [f64], base: &[f64], h: f64, c: [f64; K], k: [&[f64]; K]) {
    if y.len() < SHORT {
        lincomb_loop(y, base, h, c, k)
    } else {
        lincomb_dispatched(y, base, h, c, k)
    }
}

#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
fn lincomb_dispatched<const K: usize>(y: &mut [f64], base: &[f64], h: f64, c: [f64; K], k: [&[f64]; K]) {
    lincomb_loop(y, base, h, c, k)
}

#[inline(always)]
fn lincomb_loop<const K: usize>(y: &mut [f64], base: &[f64], h: f64, c: [f64; K], k: [&[f64]; K]) {
    // Every input cut to y's length, so that the indexing below needs no
    // bounds check and the loop vectorises over i (a shorter input panics here).
    let n = y.len();
    let base = &base[..n];
    let k: [&[f64]; K] = k.map(|s| &s[..n]);
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..K {
            acc += c[j] * k[j][i];
        }
        y[i] = base[i] + h * acc;
    }
}

/// The largest scaled error of an explicit pair's step over one part of the
/// state: `max_i |h sum_j e_j k_j,i| / (atol + rtol max(|y0_i|, |y1_i|))`, a
/// NaN passed over as `f64::max` passes it, in eight lanes (a maximum is
/// exact: the lanes change no bit of the sequential fold).
#[inline]
pub fn scaled_error<const K: usize>(y0: &[f64], y1: &[f64], h: f64, e: [f64; K], k: [&[f64]; K], tol: [f64; 2]) -> f64 {
    if y0.len() < SHORT {
        scaled_error_loop(y0, y1, h, e, k, tol)
    } else {
        scaled_error_dispatched(y0, y1, h, e, k, tol)
    }
}

#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
fn scaled_error_dispatched<'a, const K: usize>(
    y0: &'a [f64],
    y1: &'a [f64],
    h: f64,
    e: [f64; K],
    k: [&'a [f64]; K],
    tol: [f64; 2],
) -> f64 {
    scaled_error_loop(y0, y1, h, e, k, tol)
}

#[inline(always)]
fn scaled_error_loop<'a, const K: usize>(
    y0: &'a [f64],
    y1: &'a [f64],
    h: f64,
    e: [f64; K],
    k: [&'a [f64]; K],
    tol: [f64; 2],
) -> f64 {
    let [rtol, atol] = tol;
    let err = |y0: f64, y1: f64, k: [f64; K]| {
        let mut sum = 0.0;
        for j in 0..K {
            sum += e[j] * k[j];
        }
        (h * sum).abs() / (atol + rtol * y0.abs().max(y1.abs()))
    };
    // Blocks of eight as fixed-size arrays, so that the lanes need no bounds
    // check and vectorise; the tail one by one.
    let n = y0.len();
    let blocks = n / 8;
    let mut best = (8 * blocks..n).fold(0.0_f64, |a, i| a.max(err(y0[i], y1[i], k.map(|s| s[i]))));
    let mut lanes = [0.0_f64; 8];
    for b in 0..blocks {
        let at = |s: &'a [f64]| -> &'a [f64; 8] { s[8 * b..8 * b + 8].try_into().expect("a block of 8") };
        let (y0b, y1b, kb) = (at(y0), at(y1), k.map(at));
        for q in 0..8 {
            lanes[q] = lanes[q].max(err(y0b[q], y1b[q], kb.map(|v| v[q])));
        }
    }
    for lane in lanes {
        best = best.max(lane);
    }
    best
}

/// The instruction set the kernels run with on this CPU (for benchmarks and
/// `heli.build_info()`): "avx512", "avx2" or "baseline".
pub fn selected_path() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            return "avx512";
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            return "avx2";
        }
    }
    "baseline"
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dispatched kernels against their plain loops: bit-identical, since
    /// every clone sums in the same order (and a maximum is exact in any order).
    #[test]
    fn dispatched_kernels_equal_the_plain_loops() {
        let x = [0.1, -0.2, 0.3];
        let c0: [f64; 5] = [0.0, 0.1, -0.4, 0.2, 1.0];
        let c1: [f64; 5] = [0.5, -0.1, 0.0, 0.3, -1.0];
        let c2: [f64; 5] = [0.2, 0.2, 0.2, -0.2, 0.0];
        let cols = [&c0, &c1, &c2];
        for fast in [true, false] {
            let mut out = [0.0; 5];
            gaussians(&x, &cols, -2.0, fast, &mut out);
            for i in 0..5 {
                let d2: f64 = (0..3).map(|k| (x[k] - cols[k][i]).powi(2)).sum();
                let want = if fast { exp_nonpositive(-2.0 * d2) } else { (-2.0 * d2).exp() };
                assert_eq!(out[i].to_bits(), want.to_bits(), "node {i}, fast {fast}");
            }
        }
        let k: [[f64; 3]; 4] = [[1.0, 2.0, 3.0], [0.5, 0.5, 0.5], [-1.0, 0.0, 1.0], [2.0, 2.0, 2.0]];
        let mut y = [1.0, 1.0, 1.0];
        add_rk4(&mut y, 0.3, [&k[0], &k[1], &k[2], &k[3]]);
        for i in 0..3 {
            let want = 1.0 + (0.3 / 6.0 * (k[0][i] + k[3][i]) + 0.3 / 3.0 * (k[1][i] + k[2][i]));
            assert_eq!(y[i], want);
        }
    }

    /// The reductions and combinations against their plain loops, bit for bit.
    #[test]
    fn dispatched_reductions_equal_the_plain_loops() {
        let k: [[f64; 3]; 4] = [[1.0, 2.0, 3.0], [0.5, 0.5, 0.5], [-1.0, 0.0, 1.0], [2.0, 2.0, 2.0]];
        let a: Vec<f64> = (0..21).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..21).map(|i| (i as f64 * 0.11).cos()).collect();
        let mut z = [0.0; 3];
        lincomb(&mut z, &[1.0, 2.0, 3.0], 0.5, [1.0, -2.0], [&k[0], &k[1]]);
        for i in 0..3 {
            assert_eq!(z[i], [1.0, 2.0, 3.0][i] + 0.5 * (k[0][i] - 2.0 * k[1][i]));
        }
        // The maxima in lanes against the sequential folds they replace, NaNs included.
        let mut v: Vec<f64> = (0..21).map(|i| (i as f64 * 0.7).sin().abs()).collect();
        v[5] = f64::NAN;
        assert_eq!(largest(&v).to_bits(), v.iter().fold(0.0_f64, |a, &b| a.max(b)).to_bits());
        let (y0, y1): (Vec<f64>, Vec<f64>) = (a.iter().map(|x| x * 0.5).collect(), b.clone());
        let (e, tol) = ([0.3, -0.1], [1e-6, 1e-9]);
        let folded = (0..21).fold(0.0_f64, |worst, i| {
            let mut sum = 0.0;
            for (ej, kj) in e.iter().zip([&a, &b]) {
                sum += ej * kj[i];
            }
            worst.max((0.01 * sum).abs() / (tol[1] + tol[0] * y0[i].abs().max(y1[i].abs())))
        });
        assert_eq!(scaled_error(&y0, &y1, 0.01, e, [&a, &b], tol).to_bits(), folded.to_bits());
        // The in-place outer product against the product of two separate vectors.
        let (first, second) = ([0.5, 2.0, -1.0], [3.0, 0.25]);
        let mut out = [0.0; 6];
        out[..3].copy_from_slice(&first);
        outer_rows_in_place(&mut out, 3, &second);
        assert_eq!(out, [1.5, 0.125, 6.0, 0.5, -3.0, -0.25]);
        let mut fixed = [0.0; 6];
        fixed[..3].copy_from_slice(&first);
        outer_rows_in_place_of(&mut fixed, 3, &second);
        assert_eq!(fixed, out);
    }
}
