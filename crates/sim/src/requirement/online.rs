//! The online monitor: one sample per step, bounded buffers, ρ(φ, 0) at the end.
//!
//! A plan of the common shapes (a top-level window over chains of
//! predicates, negations and bounded windows) runs in the fused form of
//! `fused.rs`; this file is the general engine, for every plan.
//!
//! Every operator produces its robustness stream ρ(node, k) for the samples
//! its parent needs, in order of k, with a delay: `always[a, b] φ` knows
//! ρ(k) once φ's value at k + b is in. Each push runs one *round*: every
//! operator, children first, takes at most one new value from each child
//! and emits at most one value. At the end of the trial, rounds without a
//! sample flush what is left, with the windows truncated at the last sample.
//! Windowed min/max use Lemire's monotonic wedge (Lemire 2006, Algorithm 1):
//! a deque of (index, value) whose values increase (for a minimum) from
//! front to back, so the front is the window's minimum and each sample
//! enters and leaves once. Minima and maxima are exact, so the value equals
//! the offline definition's to the bit.

use super::formula::{Comparison, Expr, Formula, canonical, predicate};
use super::fused::Fused;
use super::plan::{DiscretizeError, Op, Plan, discretize};
use super::signal::{Signal, SignalSample};

/// An online requirement monitor for one trial at a time.
///
/// Built once per trial length ([`Monitor::new`] sizes every buffer from the
/// windows, the step and the number of samples); [`Monitor::reset`] makes it
/// ready for the next trial of the same length without allocating.
/// [`Monitor::push`] takes the samples k = 0, 1, … in order and allocates
/// nothing; [`Monitor::finish`] returns ρ(φ, 0), bit-identical to
/// [`super::evaluate`] on the same samples. A trial may end early (a
/// diverged trial): `finish` then truncates at the last sample pushed, as
/// `evaluate` does on the shorter signals, with `end` windows still reaching
/// to the end.
#[derive(Debug, Clone)]
pub struct Monitor {
    /// The fused form, when the plan has one (then `nodes` is empty).
    fused: Option<Fused>,
    nodes: Vec<Node>,
    planned: usize,
    pushed: usize,
    ended: bool,
    result: Option<f64>,
}

#[derive(Debug, Clone)]
struct Node {
    lo: usize,
    hi: usize,
    next_out: usize,
    out: Option<f64>,
    done: bool,
    state: State,
}

#[derive(Debug, Clone)]
enum State {
    Pred {
        lhs: Operand,
        op: Comparison,
        rhs: Operand,
    },
    Not {
        child: usize,
    },
    Binary {
        l: usize,
        r: usize,
        max: bool,
        lq: Ring<f64>,
        rq: Ring<f64>,
    },
    /// Lemire's wedge over child samples k + a ..= k + b.
    Sliding {
        child: usize,
        a: usize,
        b: usize,
        max: bool,
        child_lo: usize,
        next_in: usize,
        wedge: Ring<(usize, f64)>,
    },
    /// `[a, end]`: the child's values for the first outputs' window starts
    /// (lo + a ..= hi + a) and one running min/max of the rest; suffix
    /// minima at the end.
    ToEnd {
        child: usize,
        a: usize,
        max: bool,
        child_lo: usize,
        next_in: usize,
        store: Vec<f64>,
        tail: f64,
        closed: bool,
    },
    /// φ over k ..= k + b and ψ over k + a ..= k + b, scanned per output (O(b)).
    Until {
        l: usize,
        r: usize,
        a: usize,
        b: usize,
        phi: Ring<f64>,
        phi_lo: usize,
        phi_start: usize,
        phi_next: usize,
        psi: Ring<f64>,
        psi_lo: usize,
        psi_start: usize,
        psi_next: usize,
    },
}

/// A fixed-capacity FIFO (a power of two, indices masked): sized once,
/// never grows; overflowing it is a bug in the capacities below, and panics.
#[derive(Debug, Clone)]
struct Ring<T: Copy> {
    buf: Box<[T]>,
    mask: usize,
    head: usize,
    len: usize,
}

impl<T: Copy> Ring<T> {
    fn with_capacity(cap: usize, fill: T) -> Self {
        let cap = cap.max(1).next_power_of_two();
        Self { buf: vec![fill; cap].into_boxed_slice(), mask: cap - 1, head: 0, len: 0 }
    }
    #[inline(always)]
    fn capacity(&self) -> usize {
        self.buf.len()
    }
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.len == 0
    }
    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }
    #[inline(always)]
    fn push_back(&mut self, v: T) {
        assert!(self.len < self.buf.len(), "requirement monitor: a buffer overflowed (a bug)");
        self.buf[(self.head + self.len) & self.mask] = v;
        self.len += 1;
    }
    #[inline(always)]
    fn pop_front(&mut self) {
        if self.len > 0 {
            self.head = (self.head + 1) & self.mask;
            self.len -= 1;
        }
    }
    #[inline(always)]
    fn pop_back(&mut self) {
        self.len = self.len.saturating_sub(1);
    }
    #[inline(always)]
    fn front(&self) -> Option<T> {
        if self.len == 0 { None } else { Some(self.buf[self.head]) }
    }
    #[inline(always)]
    fn back(&self) -> Option<T> {
        if self.len == 0 { None } else { Some(self.buf[(self.head + self.len - 1) & self.mask]) }
    }
    /// The `i`-th value from the front.
    #[inline(always)]
    fn get(&self, i: usize) -> T {
        self.buf[(self.head + i) & self.mask]
    }
}

/// A comparison's side, with the common shapes (`4`, `d`, `abs(d)`) read
/// directly rather than through the expression tree. Same operations, same bits.
#[derive(Debug, Clone)]
enum Operand {
    Const(f64),
    Signal(Signal),
    AbsSignal(Signal),
    Expr(Expr),
}

impl Operand {
    fn new(e: &Expr) -> Self {
        match e {
            Expr::Const(c) => Operand::Const(*c),
            Expr::Signal(s) => Operand::Signal(*s),
            Expr::Abs(inner) => match **inner {
                Expr::Signal(s) => Operand::AbsSignal(s),
                _ => Operand::Expr(e.clone()),
            },
            _ => Operand::Expr(e.clone()),
        }
    }

    #[inline(always)]
    fn eval(&self, s: &SignalSample) -> f64 {
        match self {
            Operand::Const(c) => *c,
            Operand::Signal(sig) => s.get(*sig),
            Operand::AbsSignal(sig) => s.get(*sig).abs(),
            Operand::Expr(e) => e.eval(s),
        }
    }
}

#[inline(always)]
fn pick(max: bool, x: f64, y: f64) -> f64 {
    if max { x.max(y) } else { x.min(y) }
}

#[inline(always)]
fn identity(max: bool) -> f64 {
    if max { f64::NEG_INFINITY } else { f64::INFINITY }
}

/// Delay difference between two children, bounded by `len` (a child whose
/// output comes only at the end can be at most `len` behind).
fn gap(x: Option<usize>, y: Option<usize>, len: usize) -> usize {
    match (x, y) {
        (Some(x), Some(y)) => x.abs_diff(y).min(len),
        _ => len,
    }
}

impl Monitor {
    /// A monitor for trials of `samples` samples at `dt_s`.
    pub fn new(formula: &Formula, dt_s: f64, samples: usize) -> Result<Self, DiscretizeError> {
        Ok(Self::from_plan(&discretize(formula, dt_s, samples)?))
    }

    /// A monitor for a plan (see [`discretize`]).
    pub fn from_plan(plan: &Plan) -> Self {
        let p = &plan.nodes;
        if let Some(f) = Fused::from_plan(plan) {
            return Self {
                fused: Some(f),
                nodes: Vec::new(),
                planned: plan.samples,
                pushed: 0,
                ended: false,
                result: None,
            };
        }
        let nodes = p
            .iter()
            .map(|n| {
                let state = match &n.op {
                    Op::Pred(l, op, r) => State::Pred { lhs: Operand::new(l), op: *op, rhs: Operand::new(r) },
                    Op::Not(c) => State::Not { child: *c },
                    Op::Binary { l, r, max } => {
                        // The faster child's values wait for the slower one's.
                        let (dl, dr) = (p[*l].delay, p[*r].delay);
                        let wait = gap(dl, dr, n.len()) + 1;
                        let (lcap, rcap) = match (dl, dr) {
                            (Some(dl), Some(dr)) if dl < dr => (wait, 2),
                            (Some(dl), Some(dr)) if dr < dl => (2, wait),
                            _ => (wait, wait),
                        };
                        State::Binary {
                            l: *l,
                            r: *r,
                            max: *max,
                            lq: Ring::with_capacity(lcap, 0.0),
                            rq: Ring::with_capacity(rcap, 0.0),
                        }
                    }
                    Op::Window { child, a, b: Some(b), max } => State::Sliding {
                        child: *child,
                        a: *a,
                        b: *b,
                        max: *max,
                        child_lo: p[*child].lo,
                        next_in: p[*child].lo,
                        wedge: Ring::with_capacity((b - a.min(b) + 2).min(p[*child].len() + 1), (0, 0.0)),
                    },
                    Op::Window { child, a, b: None, max } => State::ToEnd {
                        child: *child,
                        a: *a,
                        max: *max,
                        child_lo: p[*child].lo,
                        next_in: p[*child].lo,
                        store: Vec::with_capacity(n.len().max(1)),
                        tail: identity(*max),
                        closed: false,
                    },
                    Op::Until { l, r, a, b } => {
                        let (dl, dr) = (p[*l].delay, p[*r].delay);
                        let phi_ahead = match (dl, dr) {
                            (Some(dl), Some(dr)) => dr.saturating_sub(dl),
                            _ => p[*l].len(),
                        };
                        let psi_ahead = match (dl, dr) {
                            (Some(dl), Some(dr)) => dl.saturating_sub(dr),
                            _ => p[*r].len(),
                        };
                        let phi_cap = (b + 1 + phi_ahead).min(p[*l].len()) + 1;
                        let psi_cap = (b.saturating_sub(*a) + 1 + psi_ahead).min(p[*r].len()) + 1;
                        State::Until {
                            l: *l,
                            r: *r,
                            a: *a,
                            b: *b,
                            phi: Ring::with_capacity(phi_cap, 0.0),
                            phi_lo: p[*l].lo,
                            phi_start: p[*l].lo,
                            phi_next: p[*l].lo,
                            psi: Ring::with_capacity(psi_cap, 0.0),
                            psi_lo: p[*r].lo,
                            psi_start: p[*r].lo,
                            psi_next: p[*r].lo,
                        }
                    }
                };
                Node { lo: n.lo, hi: n.hi, next_out: n.lo, out: None, done: false, state }
            })
            .collect();
        Self { fused: None, nodes, planned: plan.samples, pushed: 0, ended: false, result: None }
    }

    /// Ready for a new trial of the same length; allocates nothing.
    pub fn reset(&mut self) {
        if let Some(f) = &mut self.fused {
            f.reset();
        }
        for n in &mut self.nodes {
            n.next_out = n.lo;
            n.out = None;
            n.done = false;
            match &mut n.state {
                State::Pred { .. } | State::Not { .. } => {}
                State::Binary { lq, rq, .. } => {
                    lq.clear();
                    rq.clear();
                }
                State::Sliding { child_lo, next_in, wedge, .. } => {
                    *next_in = *child_lo;
                    wedge.clear();
                }
                State::ToEnd { max, child_lo, next_in, store, tail, closed, .. } => {
                    *next_in = *child_lo;
                    store.clear();
                    *tail = identity(*max);
                    *closed = false;
                }
                State::Until { phi, phi_lo, phi_start, phi_next, psi, psi_lo, psi_start, psi_next, .. } => {
                    phi.clear();
                    psi.clear();
                    (*phi_start, *phi_next, *psi_start, *psi_next) = (*phi_lo, *phi_lo, *psi_lo, *psi_lo);
                }
            }
        }
        self.pushed = 0;
        self.ended = false;
        self.result = None;
    }

    /// Whether the monitor runs in the fused form (for tests).
    #[cfg(test)]
    pub(crate) fn is_fused(&self) -> bool {
        self.fused.is_some()
    }

    /// The number of samples the monitor was sized for.
    pub fn planned_samples(&self) -> usize {
        self.planned
    }

    /// Feeds sample k = the number of samples pushed so far.
    ///
    /// # Panics
    /// After [`Monitor::finish`] (call [`Monitor::reset`] first), or beyond
    /// the planned number of samples: both are errors of the caller's loop,
    /// not of any input.
    #[inline]
    pub fn push(&mut self, sample: &SignalSample) {
        assert!(!self.ended, "Monitor::push after finish (reset first)");
        assert!(self.pushed < self.planned, "Monitor::push beyond the planned {} samples", self.planned);
        let j = self.pushed;
        self.pushed += 1;
        match &mut self.fused {
            Some(f) => f.push(sample, j),
            None => self.push_general(sample, j),
        }
    }

    /// [`Monitor::push`] of each sample of `run`, in order (the same
    /// result): the fused form evaluates the run's predicates with one
    /// dispatch.
    ///
    /// # Panics
    /// As [`Monitor::push`].
    #[inline]
    pub fn push_run(&mut self, run: &[SignalSample]) {
        assert!(!self.ended, "Monitor::push after finish (reset first)");
        assert!(run.len() <= self.planned - self.pushed, "Monitor::push beyond the planned {} samples", self.planned);
        let j0 = self.pushed;
        self.pushed += run.len();
        match &mut self.fused {
            Some(f) => f.push_run(run, j0),
            None => {
                for (k, s) in run.iter().enumerate() {
                    self.push_general(s, j0 + k);
                }
            }
        }
    }

    /// A trial that stopped early (diverged) after `last` was pushed: the
    /// samples it did not fly are `last` held, with t = k·dt advancing
    /// ([`super::held_sample`]), up to the planned number. So a window
    /// after the divergence judges the diverged state instead of being
    /// empty (an empty `always` would be +∞: a trial that diverged before
    /// `always[10, end]` opens would pass). Nothing happens for a trial
    /// that ran its planned samples.
    pub fn hold_to_end(&mut self, last: &SignalSample, dt_s: f64) {
        for k in self.pushed..self.planned {
            self.push(&super::held_sample(last, k, dt_s));
        }
    }

    // Out of line: the general engine's round is large, and inlined here it
    // would make every fused push pay its prologue.
    #[inline(never)]
    fn push_general(&mut self, sample: &SignalSample, j: usize) {
        self.round::<false>(Some((sample, j)));
    }

    /// ρ(φ, 0) over the samples pushed; `None` if none was. Windows reaching
    /// past the last sample are truncated there.
    pub fn finish(&mut self) -> Option<f64> {
        if self.pushed == 0 {
            return None;
        }
        self.ended = true;
        if let Some(f) = &mut self.fused {
            if self.result.is_none() {
                self.result = Some(f.finish(self.pushed - 1));
            }
            return self.result;
        }
        // Each round moves at least one pending value one operator up, and
        // no operator holds more than `planned` values: a bound for a bug.
        let bound = (self.nodes.len() + 1) * (self.planned + 2);
        let mut rounds = 0;
        while self.result.is_none() {
            self.round::<true>(None);
            rounds += 1;
            assert!(rounds <= bound, "requirement monitor made no progress at the end of the trial");
        }
        self.result
    }

    /// The total capacity of the buffers, in values (for tests: unchanged by
    /// `push`, `finish` and `reset`).
    #[doc(hidden)]
    pub fn buffer_capacity(&self) -> usize {
        self.fused.as_ref().map_or(0, Fused::capacity)
            + self
                .nodes
                .iter()
                .map(|n| match &n.state {
                    State::Pred { .. } | State::Not { .. } => 0,
                    State::Binary { lq, rq, .. } => lq.capacity() + rq.capacity(),
                    State::Sliding { wedge, .. } => wedge.capacity(),
                    State::ToEnd { store, .. } => store.capacity(),
                    State::Until { phi, psi, .. } => phi.capacity() + psi.capacity(),
                })
                .sum::<usize>()
    }

    /// One round; `END` (the flush at the end of the trial) is a constant
    /// so that the per-step rounds carry none of its tests.
    #[inline(always)]
    fn round<const END: bool>(&mut self, input: Option<(&SignalSample, usize)>) {
        let ended = END;
        let last = self.pushed.saturating_sub(1);
        for i in 0..self.nodes.len() {
            let (before, rest) = self.nodes.split_at_mut(i);
            let node = &mut rest[0];
            if END && node.done {
                // Nothing left to emit (and its children are done too).
                node.out = None;
                continue;
            }
            let limit = node.hi.min(if ended { last } else { node.hi });
            let can_emit = node.next_out <= limit;
            let k = node.next_out;
            let out = match &mut node.state {
                State::Pred { lhs, op, rhs } => match input {
                    Some((s, j)) if j >= node.lo && j <= node.hi => Some(predicate(lhs.eval(s), *op, rhs.eval(s))),
                    _ => None,
                },
                State::Not { child } => before[*child].out.map(|v| canonical(-v)),
                State::Binary { l, r, max, lq, rq } => {
                    if let Some(v) = before[*l].out {
                        lq.push_back(v);
                    }
                    if let Some(v) = before[*r].out {
                        rq.push_back(v);
                    }
                    if !lq.is_empty() && !rq.is_empty() {
                        let (x, y) = (lq.get(0), rq.get(0));
                        lq.pop_front();
                        rq.pop_front();
                        Some(pick(*max, x, y))
                    } else {
                        None
                    }
                }
                State::Sliding { child, a, b, max, next_in, wedge, .. } => {
                    let c = &before[*child];
                    let mut ready = false;
                    if let Some(v) = c.out {
                        let j = *next_in;
                        *next_in += 1;
                        // Lemire's wedge: drop the values the new one dominates.
                        while wedge.back().is_some_and(|(_, w)| if *max { w <= v } else { w >= v }) {
                            wedge.pop_back();
                        }
                        wedge.push_back((j, v));
                        ready = j >= k + *b;
                    }
                    if can_emit && (ready || (ended && c.done)) {
                        while wedge.front().is_some_and(|(idx, _)| idx < k + *a) {
                            wedge.pop_front();
                        }
                        Some(wedge.front().map_or(identity(*max), |(_, w)| w))
                    } else {
                        None
                    }
                }
                State::ToEnd { child, a, max, child_lo: _, next_in, store, tail, closed } => {
                    let c = &before[*child];
                    if let Some(v) = c.out {
                        let j = *next_in;
                        *next_in += 1;
                        if j <= node.hi.saturating_add(*a) {
                            store.push(v);
                        } else {
                            *tail = pick(*max, *tail, v);
                        }
                    }
                    if can_emit && ended && c.done {
                        if !*closed {
                            let mut acc = *tail;
                            for x in store.iter_mut().rev() {
                                acc = pick(*max, acc, *x);
                                *x = acc;
                            }
                            *closed = true;
                        }
                        Some(store.get(k - node.lo).copied().unwrap_or(identity(*max)))
                    } else {
                        None
                    }
                }
                State::Until { l, r, a, b, phi, phi_start, phi_next, psi, psi_start, psi_next, .. } => {
                    let (cl, cr) = (&before[*l], &before[*r]);
                    if let Some(v) = cl.out {
                        phi.push_back(v);
                        *phi_next += 1;
                    }
                    if let Some(v) = cr.out {
                        psi.push_back(v);
                        *psi_next += 1;
                    }
                    let need = k + *b;
                    let phi_ready = *phi_next > need || (ended && cl.done);
                    let psi_ready = *psi_next > need || (ended && cr.done);
                    if can_emit && phi_ready && psi_ready {
                        let mut phi_min = f64::INFINITY;
                        let mut best = f64::NEG_INFINITY;
                        for j in k..=need {
                            if j >= *phi_next {
                                break;
                            }
                            phi_min = phi_min.min(phi.get(j - *phi_start));
                            if j >= k + *a {
                                if j >= *psi_next {
                                    break;
                                }
                                best = best.max(psi.get(j - *psi_start).min(phi_min));
                            }
                        }
                        while *phi_start <= k && !phi.is_empty() {
                            phi.pop_front();
                            *phi_start += 1;
                        }
                        while *psi_start <= k + *a && !psi.is_empty() {
                            psi.pop_front();
                            *psi_start += 1;
                        }
                        Some(best)
                    } else {
                        None
                    }
                }
            };
            if out.is_some() {
                node.next_out += 1;
            }
            node.out = out;
            node.done = ended && node.next_out > limit;
        }
        if let Some(root) = self.nodes.last()
            && let Some(v) = root.out
            && self.result.is_none()
        {
            self.result = Some(v);
        }
    }
}
