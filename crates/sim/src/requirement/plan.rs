//! Discrete time: windows in steps, and the sample range each operator must produce.

use super::formula::{Comparison, Expr, Formula, Window};

/// Tolerance, in steps, of the window rounding: a bound within 10⁻⁹·dt of a
/// sample time includes that sample (so `[0.3, 0.6]` at dt = 0.1 s is steps
/// 3..=6 although 0.3/0.1 = 2.9999999999999996 in floating point).
pub const ROUNDING_EPS_STEPS: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiscretizeError {
    #[error("the time step must be positive and finite, found {0} s")]
    BadStep(f64),
    #[error("a requirement needs at least one sample")]
    NoSamples,
    #[error("column {}: the window {window} holds no sample at dt = {dt_s} s", .column + 1)]
    EmptyWindow { column: usize, window: String, dt_s: f64 },
}

impl DiscretizeError {
    /// The byte column of the operator whose window is empty, if that is the error.
    pub fn column(&self) -> Option<usize> {
        match self {
            DiscretizeError::EmptyWindow { column, .. } => Some(*column),
            _ => None,
        }
    }
}

/// A formula for one time step and number of samples: windows in whole
/// steps, operators in post-order (children first, the root last), each
/// with the inclusive range `lo..=hi` of sample indices its parent reads
/// (empty when `lo > hi`). The root needs only sample 0; a child of
/// `always[a, b]` needs `lo + a ..= hi + b`; so `always[10, end] φ` at the
/// top evaluates φ from 10 s on and keeps one running minimum.
#[derive(Debug, Clone)]
pub struct Plan {
    pub(crate) nodes: Vec<PlanNode>,
    pub(crate) samples: usize,
}

#[derive(Debug, Clone)]
pub(crate) struct PlanNode {
    pub op: Op,
    pub lo: usize,
    pub hi: usize,
    /// Samples after which the output for sample k is known (k + delay);
    /// `None`: only at the end of the trial.
    pub delay: Option<usize>,
}

impl PlanNode {
    /// The number of outputs the node produces.
    pub fn len(&self) -> usize {
        if self.lo > self.hi { 0 } else { self.hi - self.lo + 1 }
    }
}

#[derive(Debug, Clone)]
pub(crate) enum Op {
    Pred(Expr, Comparison, Expr),
    Not(usize),
    /// min (`max = false`) or max of two children.
    Binary {
        l: usize,
        r: usize,
        max: bool,
    },
    /// min/max over k + a ..= k + b; `b = None` is to the end.
    Window {
        child: usize,
        a: usize,
        b: Option<usize>,
        max: bool,
    },
    /// `l until[a, b] r`, b ≤ samples − 1.
    Until {
        l: usize,
        r: usize,
        a: usize,
        b: usize,
    },
}

/// Discretises `formula` at `dt_s` for `samples` samples (t_k = k·dt,
/// k = 0 … samples − 1). Windows become steps ⌈a/dt − ε⌉ ..= ⌊b/dt + ε⌋
/// ([`ROUNDING_EPS_STEPS`]); a window holding no step is an error; an end
/// beyond the last sample is the same as `end` (windows are truncated there).
pub fn discretize(formula: &Formula, dt_s: f64, samples: usize) -> Result<Plan, DiscretizeError> {
    if !(dt_s > 0.0 && dt_s.is_finite()) {
        return Err(DiscretizeError::BadStep(dt_s));
    }
    if samples == 0 {
        return Err(DiscretizeError::NoSamples);
    }
    let mut b = Builder { nodes: Vec::new(), dt_s, n: samples };
    b.build(formula, 0, 0)?;
    Ok(Plan { nodes: b.nodes, samples })
}

impl Plan {
    /// The number of samples the plan was made for.
    pub fn samples(&self) -> usize {
        self.samples
    }
}

struct Builder {
    nodes: Vec<PlanNode>,
    dt_s: f64,
    n: usize,
}

fn max_delay(a: Option<usize>, b: Option<usize>) -> Option<usize> {
    Some(a?.max(b?))
}

impl Builder {
    fn steps(&self, w: &Window) -> Result<(usize, Option<usize>), DiscretizeError> {
        let last = self.n - 1;
        let a = (w.start_s / self.dt_s - ROUNDING_EPS_STEPS).ceil().max(0.0);
        let b = w.end_s.map(|b| (b / self.dt_s + ROUNDING_EPS_STEPS).floor());
        if let Some(b) = b
            && a > b
        {
            return Err(DiscretizeError::EmptyWindow { column: w.column, window: w.to_string(), dt_s: self.dt_s });
        }
        // `as` saturates; a start past the end leaves every window empty.
        let a = if a >= self.n as f64 { self.n } else { a as usize };
        let b = b.filter(|&b| b < last as f64).map(|b| b as usize);
        Ok((a, b))
    }

    fn push(&mut self, op: Op, lo: usize, hi: usize, delay: Option<usize>) -> usize {
        self.nodes.push(PlanNode { op, lo, hi, delay });
        self.nodes.len() - 1
    }

    /// Builds `f` for outputs `lo..=hi` (hi ≤ n − 1 or lo > hi) and returns its index.
    fn build(&mut self, f: &Formula, lo: usize, hi: usize) -> Result<usize, DiscretizeError> {
        let last = self.n - 1;
        let clamp = |x: usize| x.min(last);
        Ok(match f {
            Formula::Compare(l, op, r) => self.push(Op::Pred(l.clone(), *op, r.clone()), lo, hi, Some(0)),
            Formula::Not(a) => {
                let c = self.build(a, lo, hi)?;
                let d = self.nodes[c].delay;
                self.push(Op::Not(c), lo, hi, d)
            }
            Formula::And(x, y) | Formula::Or(x, y) => {
                let l = self.build(x, lo, hi)?;
                let r = self.build(y, lo, hi)?;
                let d = max_delay(self.nodes[l].delay, self.nodes[r].delay);
                self.push(Op::Binary { l, r, max: matches!(f, Formula::Or(..)) }, lo, hi, d)
            }
            Formula::Implies(x, y) => {
                let nx = self.build(x, lo, hi)?;
                let dx = self.nodes[nx].delay;
                let l = self.push(Op::Not(nx), lo, hi, dx);
                let r = self.build(y, lo, hi)?;
                let d = max_delay(dx, self.nodes[r].delay);
                self.push(Op::Binary { l, r, max: true }, lo, hi, d)
            }
            Formula::Always(w, body) | Formula::Eventually(w, body) => {
                let (a, b) = self.steps(w)?;
                let child_hi = match b {
                    Some(b) => clamp(hi.saturating_add(b)),
                    None => last,
                };
                let c = self.build(body, lo.saturating_add(a), child_hi)?;
                let d = match b {
                    Some(b) => self.nodes[c].delay.map(|d| d + b),
                    None => None,
                };
                self.push(Op::Window { child: c, a, b, max: matches!(f, Formula::Eventually(..)) }, lo, hi, d)
            }
            Formula::Until(w, x, y) => {
                let (a, b) = self.steps(w)?;
                let b = b.unwrap_or(last);
                let child_hi = clamp(hi.saturating_add(b));
                let l = self.build(x, lo, child_hi)?;
                let r = self.build(y, lo.saturating_add(a), child_hi)?;
                let d = max_delay(self.nodes[l].delay, self.nodes[r].delay).map(|d| d + b);
                self.push(Op::Until { l, r, a, b }, lo, hi, d)
            }
        })
    }
}
