//! Gaussian RBF networks (16), fixed-size: `N` nodes on `I` inputs.
//!
//! Centres are stored node-major per input (an `N x I` column-major matrix), so
//! the distance pass runs over contiguous node arrays, one input at a time.

use nalgebra::{SMatrix, SVector};

use crate::config::{ExpKind, Layout, NetworkConfig};
use crate::fastexp::exp_nonpositive;
use crate::error::ConfigError;

#[derive(Debug, Clone, PartialEq)]
pub struct Rbf<const N: usize, const I: usize> {
    /// Column k holds coordinate k of every centre c_i.
    centres: SMatrix<f64, N, I>,
    /// 1 / b_w^2.
    inv_width2: f64,
    exp: ExpKind,
}

impl<const N: usize, const I: usize> Rbf<N, I> {
    /// A network from explicit centres (one row per node) and width b_w.
    pub fn new(centres: SMatrix<f64, N, I>, width: f64, exp: ExpKind) -> Self {
        Self { centres, inv_width2: 1.0 / (width * width), exp }
    }

    /// Build from configuration; `at` names the section in errors.
    pub fn from_config(cfg: &NetworkConfig, exp: ExpKind, at: &str) -> Result<Self, ConfigError> {
        cfg.validate(at, N, I)?;
        let mut centres = SMatrix::<f64, N, I>::zeros();
        match cfg.layout {
            Layout::Grid => grid_centres(&cfg.half_range, &mut centres),
            Layout::Diagonal => diagonal_centres(&cfg.half_range, &mut centres),
            Layout::Explicit => {
                for (i, row) in cfg.centres.iter().enumerate() {
                    for k in 0..I {
                        centres[(i, k)] = row[k];
                    }
                }
            }
        }
        Ok(Self::new(centres, cfg.width, exp))
    }

    pub fn centres(&self) -> &SMatrix<f64, N, I> {
        &self.centres
    }

    pub fn width(&self) -> f64 {
        self.inv_width2.sqrt().recip()
    }

    /// `S(X)`: `s_i = exp(-|X - c_i|^2 / b_w^2)`, (16), written into `out`.
    #[inline]
    pub fn eval(&self, x: &SVector<f64, I>, out: &mut SVector<f64, N>) {
        // One fused pass over the nodes: the centres' I coordinate arrays are
        // read side by side, so the loop vectorises across nodes.
        let c = self.centres.as_slice();
        let cols: [&[f64; N]; I] = std::array::from_fn(|k| c[k * N..(k + 1) * N].try_into().expect("N rows"));
        let out: &mut [f64; N] = out.as_mut_slice().try_into().expect("N nodes");
        let scale = -self.inv_width2;
        match self.exp {
            ExpKind::Fast => {
                for i in 0..N {
                    out[i] = exp_nonpositive(squared_distance(x, &cols, i) * scale);
                }
            }
            ExpKind::Libm => {
                for i in 0..N {
                    out[i] = (squared_distance(x, &cols, i) * scale).exp();
                }
            }
        }
    }
}

/// `|x - c_i|^2` with the centres given as I coordinate arrays.
#[inline(always)]
fn squared_distance<const N: usize, const I: usize>(x: &SVector<f64, I>, cols: &[&[f64; N]; I], i: usize) -> f64 {
    let mut d2 = 0.0;
    for k in 0..I {
        let d = x[k] - cols[k][i];
        d2 += d * d;
    }
    d2
}

/// The full tensor grid: `L = N^(1/I)` levels `linspace(-r_k, r_k, L)` per input,
/// the first input varying slowest.
pub fn grid_centres<const N: usize, const I: usize>(half_range: &[f64], out: &mut SMatrix<f64, N, I>) {
    let levels = (N as f64).powf(1.0 / I as f64).round() as usize;
    for i in 0..N {
        let mut rest = i;
        for k in (0..I).rev() {
            let level = rest % levels;
            rest /= levels;
            out[(i, k)] = linspace(-half_range[k], half_range[k], levels, level);
        }
    }
}

/// `c_i = t_i r` with `t = linspace(-1, 1, N)`: N centres on the diagonal of the box.
pub fn diagonal_centres<const N: usize, const I: usize>(half_range: &[f64], out: &mut SMatrix<f64, N, I>) {
    for i in 0..N {
        let t = linspace(-1.0, 1.0, N, i);
        for k in 0..I {
            out[(i, k)] = t * half_range[k];
        }
    }
}

/// Point `j` of `n` evenly spaced points from `a` to `b` (the midpoint if n = 1).
fn linspace(a: f64, b: f64, n: usize, j: usize) -> f64 {
    if n == 1 {
        0.5 * (a + b)
    } else {
        a + (b - a) * j as f64 / (n - 1) as f64
    }
}
