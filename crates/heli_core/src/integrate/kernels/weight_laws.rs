//! The weight matrices' kernel: each network's output `W^T S` ((26), (51))
//! and its leaky-gradient law ((34)-(35), (57)) in one pass, the closed
//! loop's largest share of a step (`BENCHMARKS.md`, "The RK4 step against
//! the C kernel").
// multiversion's dispatcher calls the `#[target_feature]` clones through
// `unsafe` blocks after testing the CPU's features; nothing else here is unsafe.
#![allow(unsafe_code)]

use multiversion::multiversion;

/// `W_j^T S` of (26), (51) and the leaky-gradient law (34)-(35), (57),
/// `W_j' = gain_j (S e_j - leak_j W_j)`, of both columns of a two-column
/// weight matrix (`w`, `dw` hold the columns one after the other), in one
/// pass over W and S. Each column's sum is nalgebra's `dot`'s, in its order
/// (eight running sums over blocks of eight, combined pairwise, then the
/// tail), so the results are those of `W.column(j).dot(&S)` and the law as
/// written to the bit. The two columns' running sums advance side by side,
/// so that the adds of one wait on no add of the other (a sum in a fixed
/// order is bound by the adds' latency), and W and S are loaded once.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn dot_and_leaky_gradient<const N: usize>(
    s: &[f64; N],
    e: [f64; 2],
    gain: [f64; 2],
    leak: [f64; 2],
    w: &[f64],
    dw: &mut [f64],
) -> [f64; 2] {
    let (w0, w1) = w[..2 * N].split_at(N);
    let (d0, d1) = dw[..2 * N].split_at_mut(N);
    let rate = |j: usize, si: f64, wi: f64| gain[j] * (si * e[j] - leak[j] * wi);
    let (mut acc0, mut acc1) = ([0.0; 8], [0.0; 8]);
    let blocks = N / 8;
    for b in 0..blocks {
        let (sb, w0b, w1b) = (block(s, b), block(w0, b), block(w1, b));
        add_products(&mut acc0, w0b, sb);
        add_products(&mut acc1, w1b, sb);
        let d0b: &mut [f64; 8] = (&mut d0[8 * b..8 * b + 8]).try_into().expect("a block of 8");
        for k in 0..8 {
            d0b[k] = rate(0, sb[k], w0b[k]);
        }
        let d1b: &mut [f64; 8] = (&mut d1[8 * b..8 * b + 8]).try_into().expect("a block of 8");
        for k in 0..8 {
            d1b[k] = rate(1, sb[k], w1b[k]);
        }
    }
    for i in 8 * blocks..N {
        d0[i] = rate(0, s[i], w0[i]);
        d1[i] = rate(1, s[i], w1[i]);
    }
    sums(acc0, acc1, w0, w1, s, 8 * blocks)
}

/// `W_j^T S` of both columns alone, the sums of [`dot_and_leaky_gradient`]
/// in the same order (so the same bits), for an evaluation whose weight
/// rates nobody reads (a sample of the adaptive pair's dense output).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub fn dot_columns<const N: usize>(s: &[f64; N], w: &[f64]) -> [f64; 2] {
    let (w0, w1) = w[..2 * N].split_at(N);
    let (mut acc0, mut acc1) = ([0.0; 8], [0.0; 8]);
    let blocks = N / 8;
    for b in 0..blocks {
        let sb = block(s, b);
        add_products(&mut acc0, block(w0, b), sb);
        add_products(&mut acc1, block(w1, b), sb);
    }
    sums(acc0, acc1, w0, w1, s, 8 * blocks)
}

/// Block b of eight numbers of a slice.
#[inline(always)]
fn block(v: &[f64], b: usize) -> &[f64; 8] {
    v[8 * b..8 * b + 8].try_into().expect("a block of 8")
}

/// One column's eight running sums, `acc += w s` lane by lane: a loop of
/// its own, so that it vectorises along the lanes (interleaved with the
/// other column's, LLVM pairs the columns instead).
#[inline(always)]
fn add_products(acc: &mut [f64; 8], w: &[f64; 8], s: &[f64; 8]) {
    for k in 0..8 {
        acc[k] += w[k] * s[k];
    }
}

/// Each column's sum from its eight lanes, as nalgebra's `dot` combines
/// them (pairwise, then the tail from `tail`). The lanes pass through
/// memory first: seen together with the loop, LLVM pairs lane k with lane
/// k + 4 (or one column with the other) in half-width registers for the
/// whole loop.
#[inline(always)]
fn sums(acc0: [f64; 8], acc1: [f64; 8], w0: &[f64], w1: &[f64], s: &[f64], tail: usize) -> [f64; 2] {
    let acc = std::hint::black_box([acc0, acc1]);
    let mut out = [0.0; 2];
    for (j, wj) in [w0, w1].into_iter().enumerate() {
        let mut res = 0.0;
        for k in 0..4 {
            res += acc[j][k] + acc[j][k + 4];
        }
        for i in tail..wj.len() {
            res += wj[i] * s[i];
        }
        out[j] = res;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `W_j' = gain (S e_j - leak W_j)`, column by column: the law as written.
    fn leaky_gradient(s: &[f64], e: [f64; 2], gain: [f64; 2], leak: [f64; 2], w: &[f64]) -> Vec<f64> {
        let n = s.len();
        (0..2 * n).map(|i| gain[i / n] * (s[i % n] * e[i / n] - leak[i / n] * w[i])).collect()
    }

    /// The fused pass (and the outputs alone) against the law as written and against nalgebra's
    /// `dot` (eight running sums over blocks of eight, combined pairwise, then
    /// the tail), bit for bit, on a length with a tail and on the grids' 256.
    #[test]
    fn one_pass_equals_the_law_and_nalgebras_dot() {
        fn check<const N: usize>() {
            let s: [f64; N] = std::array::from_fn(|i| (i as f64 * 0.31).cos().abs());
            let w: Vec<f64> = (0..2 * N).map(|i| (i as f64 * 0.77).sin()).collect();
            let (e, gain, leak) = ([0.3, -1.7], [20.0, 3.0], [1e-3, 0.4]);
            let mut dw = vec![0.0; 2 * N];
            let out = dot_and_leaky_gradient(&s, e, gain, leak, &w, &mut dw);
            let want = leaky_gradient(&s, e, gain, leak, &w);
            assert_eq!(
                dw.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            let alone = dot_columns(&s, &w);
            assert_eq!(alone.map(f64::to_bits), out.map(f64::to_bits), "the outputs alone, of {N}");
            let sv = nalgebra::DVector::from_column_slice(&s);
            for j in 0..2 {
                let wj = nalgebra::DVector::from_column_slice(&w[j * N..(j + 1) * N]);
                assert_eq!(out[j].to_bits(), wj.dot(&sv).to_bits(), "column {j} of {N}");
            }
        }
        check::<13>();
        check::<256>();
    }
}
