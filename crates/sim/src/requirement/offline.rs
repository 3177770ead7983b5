//! The offline evaluator: the definitions, on whole recorded signals.

use super::formula::{Formula, canonical, predicate};
use super::plan::{DiscretizeError, Op, Plan, discretize};
use super::signal::{Signal, SignalSource};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Discretize(#[from] DiscretizeError),
    #[error("signal `{signal}` has {len} samples, the others {expected}")]
    LengthMismatch { signal: &'static str, len: usize, expected: usize },
}

/// ρ(φ, 0) of `formula` on recorded signals sampled every `dt_s` (sample k
/// at t = k·dt; the number of samples is the longest signal's, and every
/// signal the formula reads must have that many).
///
/// Each operator is evaluated by its definition on the samples its parent
/// needs (cost O(n·w) for a window of w samples): the reference the online
/// [`super::Monitor`] is tested against, equal to it to the bit.
pub fn evaluate<S: SignalSource + ?Sized>(formula: &Formula, dt_s: f64, signals: &S) -> Result<f64, EvalError> {
    let n = Signal::ALL.iter().map(|&s| signals.len(s)).max().unwrap_or(0);
    for s in formula.signals() {
        let len = signals.len(s);
        if len != n {
            return Err(EvalError::LengthMismatch { signal: s.name(), len, expected: n });
        }
    }
    let plan = discretize(formula, dt_s, n)?;
    Ok(run(&plan, signals))
}

/// Evaluates a plan made for `signals`' length.
pub(crate) fn run<S: SignalSource + ?Sized>(plan: &Plan, signals: &S) -> f64 {
    let last = plan.samples - 1;
    // values[i][k - lo] = ρ(node i, k) for k in lo..=hi.
    let mut values: Vec<Vec<f64>> = Vec::with_capacity(plan.nodes.len());
    for node in &plan.nodes {
        let get = |values: &[Vec<f64>], c: usize, k: usize| values[c][k - plan.nodes[c].lo];
        let out: Vec<f64> = (node.lo..=node.hi)
            .take(node.len())
            .map(|k| match &node.op {
                Op::Pred(l, op, r) => {
                    let at = |s: Signal| signals.value(s, k);
                    predicate(l.eval_with(&at), *op, r.eval_with(&at))
                }
                Op::Not(c) => canonical(-get(&values, *c, k)),
                Op::Binary { l, r, max } => {
                    let (x, y) = (get(&values, *l, k), get(&values, *r, k));
                    if *max { x.max(y) } else { x.min(y) }
                }
                Op::Window { child, a, b, max } => {
                    let from = k.saturating_add(*a);
                    let to = b.map_or(last, |b| (k + b).min(last));
                    let mut acc = if *max { f64::NEG_INFINITY } else { f64::INFINITY };
                    for j in from..=to {
                        let v = get(&values, *child, j);
                        acc = if *max { acc.max(v) } else { acc.min(v) };
                    }
                    acc
                }
                Op::Until { l, r, a, b } => {
                    let mut phi_min = f64::INFINITY;
                    let mut best = f64::NEG_INFINITY;
                    for j in k..=(k + b).min(last) {
                        phi_min = phi_min.min(get(&values, *l, j));
                        if j >= k + a {
                            best = best.max(get(&values, *r, j).min(phi_min));
                        }
                    }
                    best
                }
            })
            .collect();
        values.push(out);
    }
    values.last().and_then(|v| v.first()).copied().unwrap_or(f64::NAN)
}
