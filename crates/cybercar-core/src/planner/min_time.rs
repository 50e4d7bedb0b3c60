//! The minimum-time objective: the shortest trip under the ISO 2631-1 budget.
//!
//! # Problem
//! Least t_fin over the speed along the (fixed) quintic path, subject to every segment's
//! aw_k < `aw_segment_max`, the whole trip's aw <= `aw_total_target`, |dv/dt| and |k v^2| <=
//! `accel_peak_max`, v <= `speed_max` (and each segment's speed zone), |jerk| <= `jerk_max`,
//! v >= 0, at rest at both ends (or from a moving start: [`moving_start`]), C1 speed.
//!
//! # Method
//! 1. **Grid.** b = v^2 at nodes on an arc-length grid (~[`GRID_STEP_M`] apart, or the path's
//!    length over [`MAX_GRID_INTERVALS`] on paths longer than 1 km; at least [`MIN_INTERVALS`] per
//!    segment and a node at every waypoint), b = 0 at both ends. On interval i of length ds the acceleration is constant,
//!    a_i = (b_{i+1} - b_i) / (2 ds); the time is ds / sqrt(m_i) with m_i the mean of the two
//!    b; the square integrals are a_i^2 ds / sqrt(m_i) and K_i m_i^1.5 ds (K_i the Simpson mean
//!    of k^2 over the interval). All three are convex in b; the peaks and the top speed are
//!    linear bounds (k_max b <= a_peak at each node, |b_{i+1} - b_i| <= 2 a_peak ds).
//! 2. **Solve.** The r.m.s. constraints read Q_k(b) - c_k^2 T_k(b) <= 0 (c_k = aw_max / 1.4):
//!    convex minus convex. A log-barrier method minimises t T(b) minus the logs of every slack
//!    for t growing tenfold per round, by damped Newton steps with backtracking. The Hessian
//!    keeps every convex part and drops the concave -c^2 T_k part (so it stays positive
//!    definite: the convex-concave procedure's linearisation, applied at every step). It is
//!    tridiagonal (every term couples two neighbouring nodes) plus one rank-one term per r.m.s.
//!    constraint (the barrier's gradient outer product), solved by the Woodbury identity: a few
//!    tridiagonal solves and one small dense Cholesky per step.
//! 3. **Fit.** Each segment's grid motion (v linear in time between nodes) is fitted into a
//!    [`MAX_PIECES`]-piece profile ([`SpeedProfile::from_knots`]): knot accelerations are
//!    the grid acceleration averaged over a piece-long window around each knot, corrected (least
//!    squares) to meet the segment's length and end speed exactly; the knot acceleration at a
//!    waypoint is shared by both segments (C1), and 0 at both ends of the trip.
//! 4. **Recheck.** Every constraint is evaluated on the fitted trajectory (the planner's exact
//!    comfort integrals, exact speed and jerk extrema). Where one is broken the whole trip is
//!    slowed uniformly in time by the factor sigma that restores it (speed / sigma,
//!    acceleration / sigma^2, jerk / sigma^3, aw / sigma^2; the path and the shape of v(s) are
//!    kept, so the lengths stay exact).
//!
//! The peaks-only objective ([`super::Objective::PeaksOnly`], for comparison) skips step 2: its
//! grid speed is the largest the peak bounds allow (a forward and a backward pass of the
//! acceleration bound under the lateral and speed caps), then fitted and rechecked likewise.

// `!(x > 0.0)` is meant: it rejects NaN too. The numeric kernels index several arrays by node.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use super::{PlanError, PlannerConfig};
use crate::comfort::{overall, segment_integrals_bounded, ComfortIntegrals, K_XY};
use crate::path::{PanelBounds, Path};
use crate::profile::{SpeedProfile, MAX_PIECES};
use crate::scalar::Real;
use crate::trajectory::{SegmentPlan, Trajectory};
use alloc::vec;
use alloc::vec::Vec;

/// Target spacing of the arc-length grid, m (0.2: on the paper's path 125.00 s at aw 0.28, against
/// 125.04 s at 0.12 m; the recheck makes any grid feasible).
pub const GRID_STEP_M: f64 = 0.2;

/// Most waypoints the min-time objective plans: its Newton step solves a dense system of one
/// row per segment (module docs of the planner for the measured worst case).
pub const MAX_WAYPOINTS_MIN_TIME: usize = 201;

/// Most waypoints the peaks-only objective plans (as the paper loop).
pub const MAX_WAYPOINTS_PEAKS_ONLY: usize = super::MAX_WAYPOINTS;

/// The grid's step grows past its 0.2 m on paths longer than this many such steps (1 km), so
/// that it holds at most this many intervals plus 9 per segment (at least 8 per segment, and the
/// rounding up of each segment's count).
pub const MAX_GRID_INTERVALS: usize = 5_000;

/// Fewest grid intervals per segment.
const MIN_INTERVALS: usize = 8;

/// The optimiser aims this fraction below every r.m.s. limit, so that the fit (step 3 of the
/// module docs) rarely needs slowing down.
const RMS_AIM: f64 = 0.998;

/// The optimiser aims this fraction below the peak bounds (the fitted profile smooths the grid's
/// piecewise-constant acceleration and its lateral peak falls between grid nodes).
const PEAK_AIM: f64 = 0.99;

/// The recheck keeps every value this fraction below its limit (the acceptance tests resample at
/// 1 ms; the planner's comfort integrals are exact to ~1e-7 relative).
const CHECK_MARGIN: f64 = 1e-4;

/// The barrier method stops when its duality-gap estimate is below this fraction of the trip
/// time (1e-4: ~0.01 s on the paper's path, far below the fit's effect).
const GAP: f64 = 1e-4;

/// Growth of the barrier weight per round.
const T_GROWTH: f64 = 30.0;

/// Bound on Newton steps per barrier round.
const MAX_NEWTON: usize = 60;

/// One grid interval: length and mean squared curvature.
#[derive(Clone, Copy, Debug)]
struct Interval {
    ds: f64,
    k2: f64,
}

/// The arc-length grid of a path.
struct Grid {
    /// Intervals, in order along the path.
    iv: Vec<Interval>,
    /// First interval of each segment; `seg[n]` = number of intervals.
    seg: Vec<usize>,
    /// Upper bound on b at each node (lateral peak and top speed), m^2/s^2.
    ub: Vec<f64>,
    /// Bound on |b_{i+1} - b_i| per interval (2 a_peak ds), m^2/s^2.
    rate: Vec<f64>,
}

impl Grid {
    /// `caps[k]`: segment k's top speed, m/s (a waypoint's node takes the lower of its two).
    fn new<S: Real>(path: &Path<S>, step: f64, peak: f64, caps: &[f64]) -> Grid {
        let mut iv = Vec::new();
        let mut seg = Vec::with_capacity(path.segments().len() + 1);
        // |k| at nodes and interval midpoints, for the bounds.
        let mut node_k = vec![0.0f64];
        let mut node_v2 = vec![f64::INFINITY];
        let mut mid_k = Vec::new();
        for (ps, &cap) in path.segments().iter().zip(caps) {
            let vmax2 = cap * cap;
            let c = &ps.curve;
            let len = c.length().to_f64();
            let n = libm::ceil(len / step).max(MIN_INTERVALS as f64) as usize;
            let ds = len / n as f64;
            let k_at = |s: f64| {
                let s = S::from_f64(s.clamp(0.0, len));
                c.curvature(c.u_at_arc_length_approx(s)).to_f64().abs()
            };
            seg.push(iv.len());
            let mut k_lo = k_at(0.0);
            let last = node_k.len() - 1;
            node_k[last] = node_k[last].max(k_lo);
            node_v2[last] = node_v2[last].min(vmax2);
            for i in 0..n {
                let km = k_at((i as f64 + 0.5) * ds);
                let k_hi = k_at((i + 1) as f64 * ds);
                iv.push(Interval {
                    ds,
                    k2: (k_lo * k_lo + 4.0 * km * km + k_hi * k_hi) / 6.0,
                });
                mid_k.push(km);
                node_k.push(k_hi);
                node_v2.push(vmax2);
                k_lo = k_hi;
            }
        }
        seg.push(iv.len());
        let nodes = iv.len() + 1;
        let ub = (0..nodes)
            .map(|j| {
                let mut k = node_k[j];
                if j > 0 {
                    k = k.max(mid_k[j - 1]);
                }
                if j < iv.len() {
                    k = k.max(mid_k[j]);
                }
                let lat = if k > 0.0 { peak / k } else { f64::INFINITY };
                lat.min(node_v2[j])
            })
            .collect();
        let rate = iv.iter().map(|i| 2.0 * peak * i.ds).collect();
        Grid { iv, seg, ub, rate }
    }

    fn nodes(&self) -> usize {
        self.iv.len() + 1
    }

    /// The largest b the peak bounds allow: forward and backward passes from `b0` (m^2/s^2; 0:
    /// at rest) at the first node, at `fraction` of the bounds. The backward pass may lower the
    /// first node below `b0` (no room to slow down in time): the caller checks.
    fn peaks_only(&self, fraction: f64, b0: f64) -> Vec<f64> {
        let n = self.nodes();
        let mut b: Vec<f64> = self.ub.iter().map(|&u| fraction * u).collect();
        b[0] = b0;
        b[n - 1] = 0.0;
        for i in 0..n - 1 {
            b[i + 1] = b[i + 1].min(b[i] + fraction * self.rate[i]);
        }
        for i in (0..n - 1).rev() {
            b[i] = b[i].min(b[i + 1] + fraction * self.rate[i]);
        }
        b
    }
}

/// Value, gradient and Hessian (pp, pq, qq) of one interval's term in its end values (p, q).
#[derive(Clone, Copy, Debug, Default)]
struct Local {
    f: f64,
    g: [f64; 2],
    h: [f64; 3],
}

/// Time ds / sqrt(m) and square integral (a^2 / sqrt(m) + K m^1.5) ds of one interval.
fn interval_terms(iv: Interval, p: f64, q: f64) -> (Local, Local) {
    let ds = iv.ds;
    let m = 0.5 * (p + q);
    let rs = 1.0 / libm::sqrt(m);
    // Time.
    let t = Local {
        f: ds * rs,
        g: [-0.25 * ds * rs / m; 2],
        h: [0.1875 * ds * rs / (m * m); 3],
    };
    // Longitudinal: c D^2 m^-1/2, D = q - p, c = 1 / (4 ds).
    let c = 0.25 / ds;
    let d = q - p;
    let f_d = 2.0 * d * rs;
    let f_m = -0.5 * d * d * rs / m;
    let f_dd = 2.0 * rs;
    let f_dm = -d * rs / m;
    let f_mm = 0.75 * d * d * rs / (m * m);
    // Lateral: K ds m^1.5.
    let ky = iv.k2 * ds;
    let sm = libm::sqrt(m);
    let g_m = 1.5 * ky * sm;
    let g_mm = 0.75 * ky / sm;
    let q_loc = Local {
        f: c * d * d * rs + ky * m * sm,
        g: [
            c * (-f_d + 0.5 * f_m) + 0.5 * g_m,
            c * (f_d + 0.5 * f_m) + 0.5 * g_m,
        ],
        h: [
            c * (f_dd - f_dm + 0.25 * f_mm) + 0.25 * g_mm,
            c * (-f_dd + 0.25 * f_mm) + 0.25 * g_mm,
            c * (f_dd + f_dm + 0.25 * f_mm) + 0.25 * g_mm,
        ],
    };
    (t, q_loc)
}

/// The barrier problem of the module docs.
struct Problem<'a> {
    grid: &'a Grid,
    /// (aw_segment_max / 1.4)^2 per segment (aimed), m^2/s^4.
    c_seg: f64,
    /// (aw_total_target / 1.4)^2 (aimed), or None without a whole-trip constraint.
    c_total: Option<f64>,
}

/// Per-segment and whole-trip sums.
struct Sums {
    t_seg: Vec<f64>,
    q_seg: Vec<f64>,
}

impl Problem<'_> {
    fn sums(&self, b: &[f64]) -> Option<Sums> {
        let g = self.grid;
        let n = g.seg.len() - 1;
        let mut t_seg = vec![0.0; n];
        let mut q_seg = vec![0.0; n];
        for k in 0..n {
            for i in g.seg[k]..g.seg[k + 1] {
                let (p, q) = (b[i], b[i + 1]);
                if !(p + q > 0.0) {
                    return None;
                }
                let (t, ql) = interval_terms(g.iv[i], p, q);
                t_seg[k] += t.f;
                q_seg[k] += ql.f;
            }
        }
        Some(Sums { t_seg, q_seg })
    }

    /// The barrier objective at `b`, or None outside the strict feasible set.
    fn phi(&self, b: &[f64], t: f64) -> Option<f64> {
        let g = self.grid;
        let n = b.len();
        let mut logs = LogSum::default();
        for j in 1..n - 1 {
            if !(b[j] > 0.0 && b[j] < g.ub[j]) {
                return None;
            }
            logs.add(b[j]);
            if g.ub[j].is_finite() {
                logs.add(g.ub[j] - b[j]);
            }
        }
        for i in 0..n - 1 {
            let d = b[i + 1] - b[i];
            let (rp, rm) = (g.rate[i] - d, g.rate[i] + d);
            if !(rp > 0.0 && rm > 0.0) {
                return None;
            }
            logs.add(rp);
            logs.add(rm);
        }
        let mut acc = -logs.total();
        let s = self.sums(b)?;
        let mut total_t = 0.0;
        let mut total_q = 0.0;
        for k in 0..s.t_seg.len() {
            let gk = s.q_seg[k] - self.c_seg * s.t_seg[k];
            if !(gk < 0.0) {
                return None;
            }
            acc -= libm::log(-gk);
            total_t += s.t_seg[k];
            total_q += s.q_seg[k];
        }
        if let Some(c) = self.c_total {
            let gt = total_q - c * total_t;
            if !(gt < 0.0) {
                return None;
            }
            acc -= libm::log(-gt);
        }
        Some(t * total_t + acc)
    }

    /// Number of barrier terms (for the duality-gap estimate).
    fn barrier_terms(&self) -> usize {
        let g = self.grid;
        let bounded = g.ub.iter().filter(|u| u.is_finite()).count();
        g.nodes() + bounded + 2 * g.iv.len() + g.seg.len() + 1
    }

    /// One damped Newton step at `b` for barrier weight `t`; returns the Newton decrement
    /// squared (0 when no step could be taken).
    fn newton_step(&self, b: &mut [f64], t: f64, ws: &mut Workspace) -> f64 {
        let g = self.grid;
        let nodes = b.len();
        let m = nodes - 2;
        let nseg = g.seg.len() - 1;
        let Some(sums) = self.sums(b) else {
            return 0.0;
        };
        let total_t: f64 = sums.t_seg.iter().sum();
        let total_q: f64 = sums.q_seg.iter().sum();
        let gk: Vec<f64> = (0..nseg)
            .map(|k| sums.q_seg[k] - self.c_seg * sums.t_seg[k])
            .collect();
        let gt = self.c_total.map(|c| total_q - c * total_t);
        let cols = nseg + usize::from(gt.is_some());
        // Full-length (node-indexed) tridiagonal Hessian, gradient and rank-one columns.
        ws.reset(nodes, cols);
        for k in 0..nseg {
            let wk = 1.0 / -gk[k];
            for i in g.seg[k]..g.seg[k + 1] {
                let (tl, ql) = interval_terms(g.iv[i], b[i], b[i + 1]);
                let mut w = wk;
                let mut ct = 0.0;
                if let (Some(c), Some(gt)) = (self.c_total, gt) {
                    w += 1.0 / -gt;
                    ct = c / -gt;
                }
                for e in 0..2 {
                    let node = i + e;
                    // d/db of t T + sum_k -log(-G_k) + -log(-G).
                    ws.grad[node] +=
                        t * tl.g[e] + wk * (ql.g[e] - self.c_seg * tl.g[e]) + (w - wk) * ql.g[e]
                            - ct * tl.g[e];
                    ws.cols[k * nodes + node] += (ql.g[e] - self.c_seg * tl.g[e]) * wk;
                    if let (Some(c), Some(gt)) = (self.c_total, gt) {
                        ws.cols[nseg * nodes + node] += (ql.g[e] - c * tl.g[e]) / -gt;
                    }
                }
                ws.diag[i] += t * tl.h[0] + w * ql.h[0];
                ws.off[i] += t * tl.h[1] + w * ql.h[1];
                ws.diag[i + 1] += t * tl.h[2] + w * ql.h[2];
            }
        }
        for j in 1..nodes - 1 {
            ws.grad[j] -= 1.0 / b[j];
            ws.diag[j] += 1.0 / (b[j] * b[j]);
            if g.ub[j].is_finite() {
                let r = g.ub[j] - b[j];
                ws.grad[j] += 1.0 / r;
                ws.diag[j] += 1.0 / (r * r);
            }
        }
        for i in 0..nodes - 1 {
            let d = b[i + 1] - b[i];
            let (rp, rm) = (g.rate[i] - d, g.rate[i] + d);
            let gd = 1.0 / rp - 1.0 / rm;
            ws.grad[i + 1] += gd;
            ws.grad[i] -= gd;
            let hd = 1.0 / (rp * rp) + 1.0 / (rm * rm);
            ws.diag[i] += hd;
            ws.diag[i + 1] += hd;
            ws.off[i] -= hd;
        }
        // Interior system (nodes 1..nodes-1): H = D + U U^T; Woodbury.
        let d_int = &ws.diag[1..nodes - 1];
        let e_int = &ws.off[1..nodes - 2];
        let fac = Tridiag::factor(d_int, e_int);
        let mut y: Vec<f64> = ws.grad[1..nodes - 1].to_vec();
        fac.solve(&mut y);
        let mut x = vec![0.0; cols * m];
        for c in 0..cols {
            let col = &ws.cols[c * nodes + 1..c * nodes + nodes - 1];
            x[c * m..(c + 1) * m].copy_from_slice(col);
            fac.solve(&mut x[c * m..(c + 1) * m]);
        }
        // S = I + U^T D^-1 U, r = U^T D^-1 g.
        // A segment's column is zero outside its own nodes: dot products over that range only.
        let range = |a: usize| {
            if a < nseg {
                (g.seg[a].saturating_sub(1), g.seg[a + 1].min(m))
            } else {
                (0, m)
            }
        };
        let mut smat = vec![0.0; cols * cols];
        let mut r = vec![0.0; cols];
        for a in 0..cols {
            let (lo, hi) = range(a);
            let ua = &ws.cols[a * nodes + 1 + lo..a * nodes + 1 + hi];
            for c in 0..cols {
                let xc = &x[c * m + lo..c * m + hi];
                smat[a * cols + c] = dot(ua, xc) + f64::from(a == c);
            }
            r[a] = dot(ua, &y[lo..hi]);
        }
        if !cholesky_solve(&mut smat, &mut r, cols) {
            return 0.0;
        }
        // step = -(y - X z).
        let mut step = y;
        for c in 0..cols {
            let z = r[c];
            for (s, xv) in step.iter_mut().zip(&x[c * m..(c + 1) * m]) {
                *s -= xv * z;
            }
        }
        for s in step.iter_mut() {
            *s = -*s;
        }
        let gdot = dot(&ws.grad[1..nodes - 1], &step);
        let decrement = -gdot;
        if !(decrement > 0.0) || !decrement.is_finite() {
            return 0.0;
        }
        // Largest step keeping the linear constraints strict.
        let mut amax: f64 = 1.0;
        for j in 1..nodes - 1 {
            let d = step[j - 1];
            if d < 0.0 {
                amax = amax.min(-0.99 * b[j] / d);
            } else if d > 0.0 && g.ub[j].is_finite() {
                amax = amax.min(0.99 * (g.ub[j] - b[j]) / d);
            }
        }
        let sd = |j: usize| {
            if j == 0 || j == nodes - 1 {
                0.0
            } else {
                step[j - 1]
            }
        };
        for i in 0..nodes - 1 {
            let dd = sd(i + 1) - sd(i);
            let d = b[i + 1] - b[i];
            if dd > 0.0 {
                amax = amax.min(0.99 * (g.rate[i] - d) / dd);
            } else if dd < 0.0 {
                amax = amax.min(0.99 * (g.rate[i] + d) / -dd);
            }
        }
        let Some(phi0) = self.phi(b, t) else {
            return 0.0;
        };
        let mut alpha = amax;
        ws.trial.clear();
        ws.trial.extend_from_slice(b);
        for _ in 0..40 {
            for j in 1..nodes - 1 {
                ws.trial[j] = b[j] + alpha * step[j - 1];
            }
            if let Some(p) = self.phi(&ws.trial, t) {
                if p <= phi0 + 0.25 * alpha * gdot {
                    b.copy_from_slice(&ws.trial);
                    return decrement;
                }
            }
            alpha *= 0.5;
        }
        0.0
    }
}

/// Scratch arrays of the Newton step.
#[derive(Default)]
struct Workspace {
    diag: Vec<f64>,
    off: Vec<f64>,
    grad: Vec<f64>,
    cols: Vec<f64>,
    trial: Vec<f64>,
}

impl Workspace {
    fn reset(&mut self, nodes: usize, cols: usize) {
        for (v, n) in [
            (&mut self.diag, nodes),
            (&mut self.off, nodes - 1),
            (&mut self.grad, nodes),
            (&mut self.cols, cols * nodes),
        ] {
            v.clear();
            v.resize(n, 0.0);
        }
    }
}

/// A sum of logarithms taken as the logarithm of products of a few factors at a time (one `ln`
/// per [`LogSum::BATCH`] terms; the slacks lie within ~1e-12..1e4, so a batch neither
/// overflows nor underflows).
#[derive(Default)]
struct LogSum {
    sum: f64,
    product: f64,
    count: usize,
}

impl LogSum {
    const BATCH: usize = 8;

    fn add(&mut self, x: f64) {
        if self.count == 0 {
            self.product = x;
        } else {
            self.product *= x;
        }
        self.count += 1;
        if self.count == Self::BATCH {
            self.sum += libm::log(self.product);
            self.count = 0;
        }
    }

    fn total(&self) -> f64 {
        if self.count > 0 {
            self.sum + libm::log(self.product)
        } else {
            self.sum
        }
    }
}

fn square(x: f64) -> f64 {
    x * x
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A factored symmetric tridiagonal matrix (Thomas algorithm).
struct Tridiag {
    /// Multipliers e_i / denom_i.
    c: Vec<f64>,
    /// 1 / the elimination's pivots.
    inv_denom: Vec<f64>,
    e: Vec<f64>,
}

impl Tridiag {
    fn factor(d: &[f64], e: &[f64]) -> Tridiag {
        let m = d.len();
        let mut c = vec![0.0; m];
        let mut denom = vec![0.0; m];
        denom[0] = d[0];
        for i in 0..m {
            if i > 0 {
                denom[i] = d[i] - e[i - 1] * c[i - 1];
            }
            c[i] = if i + 1 < m { e[i] / denom[i] } else { 0.0 };
        }
        for d in denom.iter_mut() {
            *d = 1.0 / *d;
        }
        Tridiag {
            c,
            inv_denom: denom,
            e: e.to_vec(),
        }
    }

    fn solve(&self, r: &mut [f64]) {
        let m = r.len();
        r[0] *= self.inv_denom[0];
        for i in 1..m {
            r[i] = (r[i] - self.e[i - 1] * r[i - 1]) * self.inv_denom[i];
        }
        for i in (0..m.saturating_sub(1)).rev() {
            r[i] -= self.c[i] * r[i + 1];
        }
    }
}

/// Solves the symmetric positive definite `a` (n x n, row-major) x = r in place; false if not
/// positive definite.
fn cholesky_solve(a: &mut [f64], r: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = libm::sqrt(d);
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = r[i];
        for k in 0..i {
            s -= a[i * n + k] * r[k];
        }
        r[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = r[i];
        for k in i + 1..n {
            s -= a[k * n + i] * r[k];
        }
        r[i] = s / a[i * n + i];
    }
    true
}

/// The optimised b on the grid (step 2 of the module docs), from `b0` (m^2/s^2) at the first
/// node.
fn optimise(grid: &Grid, config: &PlannerConfig, b0: f64) -> Vec<f64> {
    let c_seg = square(RMS_AIM * config.aw_segment_max / K_XY);
    let c_total = config
        .has_total_target()
        .then(|| square(RMS_AIM * config.aw_total_target / K_XY));
    let problem = Problem {
        grid,
        c_seg,
        c_total,
    };
    // A strictly feasible start: half the peaks-only speed, scaled until every r.m.s. value is
    // below half its limit (aw scales with b).
    let mut b = grid.peaks_only(0.5, 0.0);
    if let Some(s) = problem.sums(&b) {
        let mut worst: f64 = 0.0;
        let (mut tt, mut tq) = (0.0, 0.0);
        for k in 0..s.t_seg.len() {
            worst = worst.max(libm::sqrt(s.q_seg[k] / s.t_seg[k] / c_seg));
            tt += s.t_seg[k];
            tq += s.q_seg[k];
        }
        if let Some(c) = c_total {
            worst = worst.max(libm::sqrt(tq / tt / c));
        }
        let beta = (0.5 / worst).min(1.0);
        for v in b.iter_mut() {
            *v *= beta;
        }
    }
    if b0 > 0.0 {
        // A moving start: the first node is fixed at b0, and the start slows from it at a
        // quarter of the r.m.s. budget's level (a fifth of the peak at most), strictly inside
        // every bound the ramp meets (the speed bound and the rate bound), then follows the
        // scaled start above.
        let a_ramp = (0.25 * libm::sqrt(c_seg)).min(0.2 * config.accel_peak_max);
        let mut ramp = b0;
        b[0] = b0;
        for i in 1..b.len() - 1 {
            ramp -= 2.0 * a_ramp * grid.iv[i - 1].ds;
            if ramp <= b[i] {
                break;
            }
            b[i] = ramp.min(0.99 * grid.ub[i]);
        }
    }
    let mut ws = Workspace::default();
    let terms = problem.barrier_terms() as f64;
    let t0 = problem
        .sums(&b)
        .map_or(1.0, |s| s.t_seg.iter().sum::<f64>());
    let mut t = terms / t0;
    let mut trip = t0;
    // Rounds until the gap estimate terms / t is below GAP of the trip time; within a round,
    // Newton steps until the decrement bounds the objective's suboptimality (decrement / 2t, s)
    // below a tenth of that.
    for _round in 0..12 {
        for _ in 0..MAX_NEWTON {
            let dec = problem.newton_step(&mut b, t, &mut ws);
            if dec < 0.2 * GAP * t * trip {
                break;
            }
        }
        trip = problem.sums(&b).map_or(t0, |s| s.t_seg.iter().sum::<f64>());
        if terms / t < GAP * trip {
            break;
        }
        t *= T_GROWTH;
    }
    b
}

/// One segment's fitted knots (before any uniform slowing): duration and knots.
#[derive(Clone, Copy, Debug)]
struct Fitted {
    duration: f64,
    knots: [f64; MAX_PIECES + 1],
}

/// Fits every segment's grid motion into [`MAX_PIECES`] pieces (step 3 of the module docs),
/// from speed `v_start` (m/s) and first knot `a_start` (m/s^2).
fn fit(grid: &Grid, b: &[f64], lengths: &[f64], v_start: f64, a_start: f64) -> Vec<Fitted> {
    let n = lengths.len();
    let np = MAX_PIECES;
    let mut out = Vec::with_capacity(n);
    let mut v0 = v_start;
    let mut a0 = a_start;
    for k in 0..n {
        let (i0, i1) = (grid.seg[k], grid.seg[k + 1]);
        // Node times and speeds within the segment (constant acceleration per interval).
        let mut times = Vec::with_capacity(i1 - i0 + 1);
        let mut speeds = Vec::with_capacity(i1 - i0 + 1);
        let mut t = 0.0;
        times.push(0.0);
        speeds.push(libm::sqrt(b[i0].max(0.0)));
        for i in i0..i1 {
            let (p, q) = (libm::sqrt(b[i].max(0.0)), libm::sqrt(b[i + 1].max(0.0)));
            t += 2.0 * grid.iv[i].ds / (p + q);
            times.push(t);
            speeds.push(q);
        }
        let tk = t;
        let v1 = if k + 1 == n {
            0.0
        } else {
            speeds[speeds.len() - 1]
        };
        let h = tk / np as f64;
        // Speed of the grid motion at time t (linear between nodes).
        let v_at = |t: f64| {
            let j = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
            let (ta, tb) = (times[j - 1], times[j]);
            let w = if tb > ta {
                ((t - ta) / (tb - ta)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            speeds[j - 1] + w * (speeds[j] - speeds[j - 1])
        };
        let mut knots = [0.0; MAX_PIECES + 1];
        knots[0] = a0;
        for (j, kn) in knots.iter_mut().enumerate().take(np + 1).skip(1) {
            let tj = j as f64 * h;
            let (lo, hi) = ((tj - 0.5 * h).max(0.0), (tj + 0.5 * h).min(tk));
            *kn = (v_at(hi) - v_at(lo)) / (hi - lo);
        }
        let last_fixed = k + 1 == n;
        if last_fixed {
            knots[np] = 0.0;
        }
        let free_end = if last_fixed { np - 1 } else { np };
        // Rows: speed change and distance (module docs of profile.rs), over free knots 1..=free_end.
        let row1 = |j: usize| if j == np { 0.5 * h } else { h };
        let row2 = |j: usize| {
            if j == np {
                h * h / 6.0
            } else {
                (np - j) as f64 * h * h
            }
        };
        let d1 = v1 - v0 - 0.5 * h * a0;
        let d2 = lengths[k] - v0 * tk - a0 * (0.5 * np as f64 * h * h - h * h / 6.0);
        let (mut c11, mut c12, mut c22, mut r1, mut r2) = (0.0, 0.0, 0.0, d1, d2);
        for (j, &kn) in knots.iter().enumerate().take(free_end + 1).skip(1) {
            let (x, y) = (row1(j), row2(j));
            c11 += x * x;
            c12 += x * y;
            c22 += y * y;
            r1 -= x * kn;
            r2 -= y * kn;
        }
        let det = c11 * c22 - c12 * c12;
        let l1 = (c22 * r1 - c12 * r2) / det;
        let l2 = (c11 * r2 - c12 * r1) / det;
        for (j, kn) in knots.iter_mut().enumerate().take(free_end + 1).skip(1) {
            *kn += l1 * row1(j) + l2 * row2(j);
        }
        out.push(Fitted {
            duration: tk,
            knots,
        });
        // The next segment starts where this one ends (exactly, from the same recurrence).
        if let Ok(p) = SpeedProfile::<f64>::from_knots(v0, tk, &knots[..=np]) {
            v0 = p.end_speed();
        }
        a0 = knots[np];
    }
    out
}

/// One built segment: its profile and comfort integrals.
type Planned<S> = (SpeedProfile<S>, ComfortIntegrals<S>);

/// Builds the segments from the fitted knots slowed uniformly by `sigma` (>= 1; 1 for a moving
/// start, which starts at `v_start` m/s).
fn build<S: Real>(
    path: &Path<S>,
    bounds: &[PanelBounds],
    fitted: &[Fitted],
    sigma: f64,
    v_start: f64,
) -> Result<Vec<Planned<S>>, PlanError> {
    let mut out = Vec::with_capacity(fitted.len());
    let mut v0 = S::zero();
    for (k, fk) in fitted.iter().enumerate() {
        let mut knots = [S::zero(); MAX_PIECES + 1];
        for (o, a) in knots.iter_mut().zip(&fk.knots) {
            *o = S::from_f64(a / (sigma * sigma));
        }
        let start = if k == 0 { S::from_f64(v_start) } else { v0 };
        let profile = SpeedProfile::from_knots(start, S::from_f64(fk.duration * sigma), &knots)
            .map_err(|_| PlanError::Uncomfortable { segment: k })?;
        v0 = profile.end_speed();
        let integrals = segment_integrals_bounded(&path.segments()[k].curve, &bounds[k], &profile);
        out.push((profile, integrals));
    }
    Ok(out)
}

/// The slowing factor that brings every constraint back within its limit (1 when none is
/// broken), and the option behind the largest factor: see step 4 of the module docs.
fn slowing<S: Real>(
    plans: &[Planned<S>],
    caps: &[f64],
    config: &PlannerConfig,
    rms: bool,
) -> (f64, &'static str) {
    let keep = 1.0 - CHECK_MARGIN;
    let mut worst = (
        1.0f64,
        if rms {
            "aw_segment_max"
        } else {
            "accel_peak_max"
        },
    );
    let mut raise = |factor: f64, field: &'static str| {
        if factor > worst.0 {
            worst = (factor, field);
        }
    };
    let mut total = ComfortIntegrals::<S>::default();
    for ((p, i), &cap) in plans.iter().zip(caps) {
        total = total.then(*i);
        let c = i.comfort();
        if rms {
            raise(
                libm::sqrt(c.aw.to_f64() / (keep * config.aw_segment_max)),
                "aw_segment_max",
            );
        }
        raise(
            libm::sqrt(c.peak_long.to_f64() / (keep * config.accel_peak_max)),
            "accel_peak_max",
        );
        raise(
            libm::sqrt(c.peak_lat.to_f64() / (keep * config.accel_peak_max)),
            "accel_peak_max",
        );
        if cap.is_finite() {
            raise(p.max_speed().to_f64() / (keep * cap), "speed_max");
        }
        if config.jerk_max.is_finite() {
            raise(
                libm::cbrt(p.peak_jerk().to_f64() / (keep * config.jerk_max)),
                "jerk_max",
            );
        }
    }
    if rms && config.has_total_target() {
        let c = total.comfort();
        let aw = overall(c.awx, c.awy).to_f64();
        raise(
            libm::sqrt(aw / (keep * config.aw_total_target)),
            "aw_total_target",
        );
    }
    worst
}

/// The first option that alone forces a trip of `length` m (from rest to rest) longer than
/// `bound` s: the shortest such trip under top speeds V_k takes sum L_k / V_k (`speed_time`); under |jerk| <= J,
/// (32 L / J)^(1/3) (bang-bang jerk); under |dv/dt| <= A, 2 sqrt(L / A); under an overall aw (its
/// whole-trip value is at most the largest segment's), sqrt(1.4 sqrt(12) L / aw) (the cubic
/// s(t), whose integral of a^2 is the least, 12 L^2 / T^3).
fn too_slow(
    length: f64,
    speed_time: f64,
    bound: f64,
    config: &PlannerConfig,
    rms: bool,
) -> Option<&'static str> {
    let rms_time = |aw: f64| libm::sqrt(K_XY * libm::sqrt(12.0) * length / aw);
    let checks = [
        ("speed_max", speed_time),
        ("jerk_max", libm::cbrt(32.0 * length / config.jerk_max)),
        (
            "accel_peak_max",
            2.0 * libm::sqrt(length / config.accel_peak_max),
        ),
        (
            "aw_total_target",
            if rms && config.has_total_target() {
                rms_time(config.aw_total_target)
            } else {
                0.0
            },
        ),
        (
            "aw_segment_max",
            if rms {
                rms_time(config.aw_segment_max)
            } else {
                0.0
            },
        ),
    ];
    checks.into_iter().find(|&(_, t)| t > bound).map(|(f, _)| f)
}

/// Steps 1-4 of the module docs from a moving start: b_0 = `start_speed`^2 fixed on the grid and
/// `start_accel` the fit's first knot. A uniform slowing would change the start speed, so where
/// the recheck finds a bound broken the grid is solved again with every bound tightened by the
/// slowing factor it asked for (speed caps / sigma, peaks and r.m.s. limits / sigma^2), at most
/// four times. Errors: the start speed above the first node's lateral or zone bound, or no room
/// to slow down from it within the peak bound (`start_speed`); a bound still broken after the
/// re-solves (naming it).
fn moving_start<S: Real>(
    path: &Path<S>,
    bounds: &[PanelBounds],
    caps: &[f64],
    config: &PlannerConfig,
    rms: bool,
    step: f64,
    lengths: &[f64],
) -> Result<Vec<Planned<S>>, PlanError> {
    let (v0, a0) = (config.start_speed, config.start_accel);
    let b0 = v0 * v0;
    let start_error = PlanError::InvalidConfig {
        field: "start_speed",
    };
    let mut tight = 1.0f64;
    let mut last = "accel_peak_max";
    for _ in 0..5 {
        let t2 = tight * tight;
        let tight_caps: Vec<f64> = caps.iter().map(|c| c / tight).collect();
        let grid = Grid::new(
            path,
            step,
            PEAK_AIM * config.accel_peak_max / t2,
            &tight_caps,
        );
        if !(b0 < grid.ub[0]) {
            return Err(start_error);
        }
        let reachable = grid.peaks_only(1.0, b0);
        if reachable[0] < b0 {
            return Err(start_error);
        }
        let b = if rms {
            let tightened = PlannerConfig {
                aw_segment_max: config.aw_segment_max / t2,
                aw_total_target: config.aw_total_target / t2,
                accel_peak_max: config.accel_peak_max / t2,
                ..*config
            };
            optimise(&grid, &tightened, b0)
        } else {
            reachable
        };
        let fitted = fit(&grid, &b, lengths, v0, a0);
        let plans = build(path, bounds, &fitted, 1.0, v0)?;
        let (need, field) = slowing(&plans, caps, config, rms);
        if need <= 1.0 {
            return Ok(plans);
        }
        last = field;
        tight *= need * (1.0 + 1e-3);
    }
    Err(PlanError::InvalidConfig { field: last })
}

/// Plans `path` for the min-time (`rms` true) or the peaks-only objective.
/// `caps[k]`: segment k's top speed, m/s (`f64::INFINITY`: none).
pub(super) fn plan<S: Real>(
    path: Path<S>,
    bounds: &[PanelBounds],
    caps: &[f64],
    config: &PlannerConfig,
    rms: bool,
) -> Result<Trajectory<S>, PlanError> {
    let lengths: Vec<f64> = path
        .segments()
        .iter()
        .map(|p| p.curve.length().to_f64())
        .collect();
    let total_length: f64 = lengths.iter().sum();
    let bound = super::duration_bound(&lengths, config);
    // Before any grid: each bound alone already needs a trip longer than the planner allows?
    // Summed segment by segment only under zones: one cap gives the single division, bit for bit.
    let speed_time = if caps.iter().all(|&c| c == config.speed_max) {
        total_length / config.speed_max
    } else {
        lengths.iter().zip(caps).map(|(l, c)| l / c).sum()
    };
    if let Some(field) = too_slow(total_length, speed_time, bound, config, rms) {
        return Err(PlanError::InvalidConfig { field });
    }
    let step = GRID_STEP_M.max(total_length / MAX_GRID_INTERVALS as f64);
    // The option the trip's length is blamed on if it exceeds the bound.
    let mut binding = if rms && config.has_total_target() {
        "aw_total_target"
    } else if rms {
        "aw_segment_max"
    } else {
        "accel_peak_max"
    };
    let plans = if config.moving_start() {
        moving_start(&path, bounds, caps, config, rms, step, &lengths)?
    } else {
        let grid = Grid::new(&path, step, PEAK_AIM * config.accel_peak_max, caps);
        let b = if rms {
            optimise(&grid, config, 0.0)
        } else {
            grid.peaks_only(1.0, 0.0)
        };
        let fitted = fit(&grid, &b, &lengths, 0.0, 0.0);
        let mut sigma = 1.0;
        let mut plans = build(&path, bounds, &fitted, sigma, 0.0)?;
        for _ in 0..4 {
            let (need, field) = slowing(&plans, caps, config, rms);
            if need <= 1.0 {
                break;
            }
            binding = field;
            sigma *= need * (1.0 + 1e-9);
            plans = build(&path, bounds, &fitted, sigma, 0.0)?;
        }
        plans
    };
    let mut segments = Vec::with_capacity(plans.len());
    let mut total = ComfortIntegrals::default();
    let mut t = S::zero();
    let mut speeds = Vec::with_capacity(plans.len() + 1);
    speeds.push(S::from_f64(config.start_speed));
    for (k, (profile, integrals)) in plans.into_iter().enumerate() {
        if profile.min_speed() < S::from_f64(-1e-9) {
            return Err(PlanError::Uncomfortable { segment: k });
        }
        total = total.then(integrals);
        speeds.push(if k + 1 == lengths.len() {
            S::zero()
        } else {
            profile.end_speed()
        });
        segments.push(SegmentPlan {
            t_start: t,
            length: path.segments()[k].curve.length(),
            nominal_time: S::from_f64(super::nominal_time(lengths[k], config)),
            lengthened: 0,
            profile,
            comfort: integrals.comfort(),
            gear: crate::reference::Gear::Forward,
        });
        t += profile.duration();
    }
    if t.to_f64() > bound {
        return Err(PlanError::InvalidConfig { field: binding });
    }
    let wheelbase = S::from_f64(config.wheelbase);
    Ok(Trajectory::from_parts(
        path,
        segments,
        speeds,
        wheelbase,
        total.comfort(),
    ))
}
