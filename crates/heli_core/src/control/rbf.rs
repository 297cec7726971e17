//! Gaussian RBF networks (16), fixed-size: `N` nodes on `I` inputs.
//!
//! Centres are stored node-major per input (an `N x I` column-major matrix), so
//! the distance pass runs over contiguous node arrays.
//!
//! On a tensor grid the Gaussian factorises over the inputs,
//! `exp(-|X - c_i|^2 / b^2) = prod_k exp(-(x_k - c_ik)^2 / b^2)`, and each
//! factor takes one of L values per input: the grid path computes those I L
//! exponentials (16 for the paper's 4^4 and 2^8 grids, against 256, with
//! libm's exp: `rbf.exp` chooses the exponential of the direct path) and
//! forms S(X) by outer products. It agrees with the direct formula to a few
//! ulp (tests/rbf.rs checks both against (16)).
//!
//! The `[rbf]` section ([`RbfConfig`]) configures the two networks.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::integrate::kernels;
use crate::validate::{each, finite, positive, Check};

/// The node counts N for which the fixed-size core is instantiated (the
/// Python bindings build one [`Rbf`] size per entry): 55 (the paper's
/// experiments) and 256 (its simulations).
pub const SUPPORTED_NODES: [usize; 2] = [55, 256];

/// How the centres of an RBF network are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// The full tensor grid ([`grid_centres`]).
    Grid,
    /// N centres on the diagonal of the box ([`diagonal_centres`]).
    Diagonal,
    /// The rows of [`NetworkConfig::centres`].
    Explicit,
}

/// One RBF network (16): centres and width.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkConfig {
    /// How the centres c_i are laid out.
    pub layout: Layout,
    /// Per input, the half-width r_k of the box `[-r_k, r_k]` the centres span
    /// (in the input's unit: rad for angles, rad/s for rates).
    pub half_range: Vec<f64>,
    /// b_w of (16), `S_i(X) = exp(-|X - c_i|^2 / b_w^2)` (in the inputs' units).
    pub width: f64,
    /// Only for `layout = "explicit"`: one row of `inputs` numbers per node.
    #[serde(default)]
    pub centres: Vec<Vec<f64>>,
}

impl NetworkConfig {
    fn grid(half_range: Vec<f64>, width: f64) -> Self {
        Self { layout: Layout::Grid, half_range, width, centres: Vec::new() }
    }

    /// The network's rules for `nodes` nodes on `inputs` inputs; `at` names it in errors.
    pub fn validate(&self, at: &str, nodes: usize, inputs: usize) -> Check {
        positive(&format!("{at}.width"), self.width)?;
        if self.half_range.len() != inputs {
            return Err(ConfigError::new(
                format!("{at}.half_range"),
                format!("{:?}", self.half_range),
                &format!("must have {inputs} entries (one per input)"),
            ));
        }
        each(&format!("{at}.half_range"), &self.half_range, positive)?;
        match self.layout {
            Layout::Grid => {
                if grid_levels(nodes, inputs).pow(inputs as u32) != nodes {
                    return Err(ConfigError::new(
                        format!("{at}.layout"),
                        "\"grid\"",
                        &format!(
                            "needs rbf.nodes to be a perfect {inputs}th power (rbf.nodes = {nodes}); use \"diagonal\" or \"explicit\""
                        ),
                    ));
                }
            }
            Layout::Diagonal => {}
            Layout::Explicit => {
                if self.centres.len() != nodes || self.centres.iter().any(|row| row.len() != inputs) {
                    let shape = format!("{} rows", self.centres.len());
                    return Err(ConfigError::new(
                        format!("{at}.centres"),
                        shape,
                        &format!("must be {nodes} rows of {inputs} numbers for layout \"explicit\""),
                    ));
                }
                for (i, row) in self.centres.iter().enumerate() {
                    each(&format!("{at}.centres[{i}]"), row, finite)?;
                }
            }
        }
        Ok(())
    }
}

/// How the Gaussians' exponentials are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpKind {
    /// The vectorised polynomial of `integrate/kernels/fastexp.rs` (a few ulp from `f64::exp`).
    Fast,
    /// The standard library's `f64::exp`.
    Libm,
}

/// The two networks: the observer's (26), on x_hat, and the controller's (51), on X.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RbfConfig {
    /// N, the nodes of each network: one of [`SUPPORTED_NODES`].
    pub nodes: usize,
    /// How the exponentials of the direct path are computed.
    pub exp: ExpKind,
    /// The observer's network (26), on the 4 inputs x_hat.
    pub observer: NetworkConfig,
    /// The controller's network (51), on the 8 inputs X.
    pub controller: NetworkConfig,
}

impl Default for RbfConfig {
    /// The paper states neither centres nor widths. These are chosen from the
    /// envelope the inputs visit in the presets (x_d = 0.28 / 0.33 sin t:
    /// angles within about 0.35 rad, rates within about 0.4 rad/s), so that
    /// max_i S_i stays of order 0.1 to 1 along a run: the observer's 4^4 grid
    /// on +-0.4 rad / +-0.5 rad/s with width 0.4, the controller's 2^8 grid on
    /// +-0.2 rad / +-0.25 rad/s with width 0.7 (`docs/networks.md` gives the
    /// activations measured in the presets).
    fn default() -> Self {
        let obs = vec![0.4, 0.4, 0.5, 0.5];
        let half = [0.2, 0.2, 0.25, 0.25];
        let ctrl = [half, half].concat();
        Self {
            nodes: 256,
            exp: ExpKind::Fast,
            observer: NetworkConfig::grid(obs, 0.4),
            controller: NetworkConfig::grid(ctrl, 0.7),
        }
    }
}

impl RbfConfig {
    /// The section's rules: a supported node count, and both networks.
    pub fn validate(&self) -> Check {
        if !SUPPORTED_NODES.contains(&self.nodes) {
            return Err(ConfigError::new("rbf.nodes", self.nodes, &format!("must be one of {SUPPORTED_NODES:?}")));
        }
        self.observer.validate("rbf.observer", self.nodes, 4)?;
        self.controller.validate("rbf.controller", self.nodes, 8)
    }
}

/// Most grid levels per input the factorised path handles (more: direct path).
pub const MAX_GRID_LEVELS: usize = 16;

/// Most nodes of the outer product of the second half of the inputs on the
/// factorised path (more: direct path): 16 on the paper's 4^4 and 2^8 grids.
/// The first half's is built in the output itself.
pub const MAX_GRID_HALF: usize = 64;

/// A tensor grid's per-input levels: input k's centre coordinates are
/// `values[k][0..levels]`, the first input varying slowest over the nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid<const I: usize> {
    levels: usize,
    values: [[f64; MAX_GRID_LEVELS]; I],
}

#[derive(Debug, Clone, PartialEq)]
pub struct Rbf<const N: usize, const I: usize> {
    /// Column k holds coordinate k of every centre c_i.
    centres: SMatrix<f64, N, I>,
    /// 1 / b_w^2.
    inv_width2: f64,
    exp: ExpKind,
    /// Set for the grid layout: evaluate by factors.
    grid: Option<Grid<I>>,
}

impl<const N: usize, const I: usize> Rbf<N, I> {
    /// A network from explicit centres (one row per node) and width b_w.
    pub fn new(centres: SMatrix<f64, N, I>, width: f64, exp: ExpKind) -> Self {
        Self { centres, inv_width2: 1.0 / (width * width), exp, grid: None }
    }

    /// Build from configuration; `at` names the section in errors.
    pub fn from_config(cfg: &NetworkConfig, exp: ExpKind, at: &str) -> Result<Self, ConfigError> {
        cfg.validate(at, N, I)?;
        Ok(Self::from_valid_config(cfg, exp))
    }

    /// [`Self::from_config`] for a configuration that has passed
    /// `cfg.validate(_, N, I)` (a valid scenario's, with `rbf.nodes = N`).
    pub(crate) fn from_valid_config(cfg: &NetworkConfig, exp: ExpKind) -> Self {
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
        let mut net = Self::new(centres, cfg.width, exp);
        if cfg.layout == Layout::Grid {
            let levels = grid_levels(N, I);
            if levels <= MAX_GRID_LEVELS && levels.pow((I - first_half(I)) as u32) <= MAX_GRID_HALF {
                let mut values = [[0.0; MAX_GRID_LEVELS]; I];
                for (k, row) in values.iter_mut().enumerate() {
                    for (j, v) in row[..levels].iter_mut().enumerate() {
                        *v = linspace(-cfg.half_range[k], cfg.half_range[k], levels, j);
                    }
                }
                net.grid = Some(Grid { levels, values });
            }
        }
        net
    }

    /// The same network evaluated by the direct formula only (for checks).
    pub fn without_grid_factoring(mut self) -> Self {
        self.grid = None;
        self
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
        if let Some(grid) = &self.grid {
            return self.eval_grid(grid, x, out);
        }
        // One fused pass over the nodes: the centres' I coordinate arrays are
        // read side by side, so the loop vectorises across nodes.
        let c = self.centres.as_slice();
        let cols: [&[f64; N]; I] = std::array::from_fn(|k| c[k * N..(k + 1) * N].try_into().expect("N rows"));
        let out: &mut [f64; N] = out.as_mut_slice().try_into().expect("N nodes");
        let x: &[f64; I] = x.as_slice().try_into().expect("I inputs");
        kernels::gaussians(x, &cols, -self.inv_width2, self.exp == ExpKind::Fast, out);
    }
}

impl<const N: usize, const I: usize> Rbf<N, I> {
    /// S(X) on a tensor grid: the I L one-dimensional factors, the outer
    /// products of the first and of the second half of the inputs, then
    /// their outer product (contiguous rows, so it vectorises). Nodes are
    /// ordered with the first input slowest, as `grid_centres` lays them.
    #[inline]
    fn eval_grid(&self, grid: &Grid<I>, x: &SVector<f64, I>, out: &mut SVector<f64, N>) {
        let levels = grid.levels;
        let mut factors = [[0.0; MAX_GRID_LEVELS]; I];
        // I L scalar exponentials (16 on the paper's grids): too few to
        // vectorise, where libm's table-driven exp is the faster.
        for k in 0..I {
            for j in 0..levels {
                let d = x[k] - grid.values[k][j];
                factors[k][j] = (-d * d * self.inv_width2).exp();
            }
        }
        // The first half's outer product in out's head, then spread over out
        // by the second's (no buffer of N nodes to clear at each call).
        let half = first_half(I);
        let out = out.as_mut_slice();
        let n1 = outer_product(&factors[..half], levels, out);
        let mut second = [0.0; MAX_GRID_HALF];
        let n2 = outer_product(&factors[half..], levels, &mut second);
        match n2 {
            16 => kernels::outer_rows_in_place_of::<16>(out, n1, second[..16].try_into().expect("16")),
            _ => kernels::outer_rows_in_place(out, n1, &second[..n2]),
        }
    }
}

/// How many of a grid's I inputs make the first factor of its outer
/// product (the rest make the second).
fn first_half(inputs: usize) -> usize {
    (inputs / 2).max(1)
}

/// The outer product of `factors` (each `levels` long, the first slowest)
/// into `out`; returns its length (1, a lone 1.0, for no factors). The
/// paper's grids (2 and 4 levels) take a copy whose inner loop has a fixed
/// length, which unrolls: the same products, so the same bits.
fn outer_product(factors: &[[f64; MAX_GRID_LEVELS]], levels: usize, out: &mut [f64]) -> usize {
    match levels {
        2 => outer_product_of::<2>(factors, out),
        4 => outer_product_of::<4>(factors, out),
        _ => outer_product_dyn(factors, levels, out),
    }
}

#[inline(always)]
fn outer_product_of<const L: usize>(factors: &[[f64; MAX_GRID_LEVELS]], out: &mut [f64]) -> usize {
    out[0] = 1.0;
    let mut filled = 1;
    for factor in factors {
        let factor: &[f64; L] = factor[..L].try_into().expect("L levels");
        // Backwards, so that out[j] is read before any block overwrites it.
        for j in (0..filled).rev() {
            let base = out[j];
            let block: &mut [f64; L] = (&mut out[j * L..(j + 1) * L]).try_into().expect("L levels");
            for l in (0..L).rev() {
                block[l] = base * factor[l];
            }
        }
        filled *= L;
    }
    filled
}

fn outer_product_dyn(factors: &[[f64; MAX_GRID_LEVELS]], levels: usize, out: &mut [f64]) -> usize {
    out[0] = 1.0;
    let mut filled = 1;
    for factor in factors {
        for j in (0..filled).rev() {
            let base = out[j];
            for (o, f) in out[j * levels..(j + 1) * levels].iter_mut().zip(&factor[..levels]).rev() {
                *o = base * f;
            }
        }
        filled *= levels;
    }
    filled
}

/// Levels per input of an N-node grid on I inputs.
fn grid_levels(nodes: usize, inputs: usize) -> usize {
    (nodes as f64).powf(1.0 / inputs as f64).round() as usize
}

/// The full tensor grid: `L = N^(1/I)` levels `linspace(-r_k, r_k, L)` per input,
/// the first input varying slowest.
pub fn grid_centres<const N: usize, const I: usize>(half_range: &[f64], out: &mut SMatrix<f64, N, I>) {
    let levels = grid_levels(N, I);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixed-length copies of the outer product against the general loop, bit for bit.
    #[test]
    fn fixed_levels_equal_the_general_outer_product() {
        for levels in [2, 4] {
            let factors: Vec<[f64; MAX_GRID_LEVELS]> =
                (0..3).map(|k| std::array::from_fn(|j| ((k * 7 + j) as f64 * 0.37).cos())).collect();
            let (mut fixed, mut general) = ([0.0; 64], [0.0; 64]);
            let n = outer_product(&factors, levels, &mut fixed);
            assert_eq!(n, outer_product_dyn(&factors, levels, &mut general));
            assert_eq!(
                fixed[..n].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                general[..n].iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }
}
