//! The fused online form of the common requirement shapes: no per-operator
//! rounds, windows by van Herk / Gil–Werman.
//!
//! A plan qualifies when its root is a window over the whole requirement
//! (`always[a, b] body` or `eventually[a, b] body` at the top, so the root
//! needs its value at sample 0 only, a running min/max of `body`) and `body`
//! is a *chain* or the min/max of two chains (`and`, `or`, `->`). A chain is
//! a predicate followed by negations and windows, each applied to the one
//! before. A bounded window (`[a, b]`, b finite) has a constant delay, so
//! the values move through it as they come; an `[a, end]` window keeps the
//! inputs of its outputs' window starts and one running min/max, and emits
//! at the end of the trial. The predicates go into blocks of [`BLOCK`]
//! samples, and once per block each stage runs over the whole block; the
//! faster chain of a pair waits in a ring for the slower one.
//! `always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))`,
//! `always[10, end] (abs(d) <= 4)`, `always (eventually[0, 2]
//! (abs(u_applied) < u_max))` and `eventually[0, 20] always (abs(d) <=
//! band)` all qualify; any other plan (an `until`, a min/max of anything but
//! chains, a formula whose root is not a window) uses the general engine of
//! `online.rs`.
//!
//! A window of w samples uses the van Herk / Gil–Werman algorithm (van Herk
//! 1992, "A fast algorithm for local minimum and maximum filters on
//! rectangular and octagonal kernels", Pattern Recognit. Lett. 13(7);
//! Gil & Werman 1993, "Computing 2-D min, median, and max filters", IEEE
//! TPAMI 15(5)): the input is cut into blocks of w samples; a window
//! [m, m + w − 1] covers the suffix of m's block from m and the prefix of the
//! next block to m + w − 1. A running prefix min/max of the current block is
//! kept per sample; when a block is complete its suffix minima are computed
//! in one backward pass, in place. Each sample costs three comparisons, with
//! no data-dependent branch (Lemire's wedge pops a data-dependent number of
//! values), and w values of storage (see [`Slide`]). At the end of the trial the suffixes
//! of the partial last block give the truncated windows. Minima and maxima
//! are exact and every value is canonical (no NaN, no −0), so the result is
//! the same bits as the offline definition's.

use super::formula::{Comparison, Expr, canonical};
use super::plan::{Op, Plan, PlanNode};
use super::signal::{Signal, SignalSample};

#[inline(always)]
fn pick(max: bool, x: f64, y: f64) -> f64 {
    // Values are never NaN here (canonical), and ±0 never meet (no −0), so
    // the plain comparison is the exact min/max.
    if max {
        if x > y { x } else { y }
    } else if x < y {
        x
    } else {
        y
    }
}

#[inline(always)]
fn identity(max: bool) -> f64 {
    if max { f64::NEG_INFINITY } else { f64::INFINITY }
}

/// A signal read without the general accessor's call.
#[inline(always)]
fn read(s: &SignalSample, sig: Signal) -> f64 {
    match sig {
        Signal::T => s.t,
        Signal::D => s.d,
        Signal::DDot => s.d_dot,
        Signal::U => s.u,
        Signal::UApplied => s.u_applied,
        Signal::UMax => s.u_max,
        Signal::HeadingErrorDeg => s.heading_error_deg,
        Signal::GroundSpeed => s.ground_speed_mps,
        Signal::Airspeed => s.airspeed_mps,
        Signal::WindSpeed => s.wind_speed_mps,
        Signal::Gust => s.gust,
        Signal::Band => s.band,
        Signal::Leg => s.leg,
        Signal::OnLoiter => s.on_loiter,
    }
}

/// A predicate's robustness in closed form for the common shapes
/// (`abs(x) <= c`, `abs(x) < y`, `x > c`, …), with one dispatch per sample
/// instead of an expression walk. The same operations in the same order as
/// [`Expr::eval`] and `predicate`, so the same bits.
#[derive(Debug, Clone)]
enum Pred {
    /// c − |x|
    ConstMinusAbs(f64, Signal),
    /// y − |x|
    SignalMinusAbs(Signal, Signal),
    /// x − c
    SignalMinusConst(Signal, f64),
    /// c − x
    ConstMinusSignal(f64, Signal),
    /// rhs − lhs (`lhs < rhs`) or lhs − rhs.
    General { lhs: Expr, less: bool, rhs: Expr },
}

impl Pred {
    fn new(lhs: &Expr, op: Comparison, rhs: &Expr) -> Self {
        let less = matches!(op, Comparison::Lt | Comparison::Le);
        // The robustness is `hi − lo`: rhs − lhs for `<`, lhs − rhs for `>`.
        let (lo, hi) = if less { (lhs, rhs) } else { (rhs, lhs) };
        let abs_signal = |e: &Expr| match e {
            Expr::Abs(inner) => match **inner {
                Expr::Signal(s) => Some(s),
                _ => None,
            },
            _ => None,
        };
        match (abs_signal(lo), lo, hi) {
            (Some(x), _, Expr::Const(c)) => Pred::ConstMinusAbs(*c, x),
            (Some(x), _, Expr::Signal(y)) => Pred::SignalMinusAbs(*y, x),
            (None, Expr::Const(c), Expr::Signal(x)) => Pred::SignalMinusConst(*x, *c),
            (None, Expr::Signal(x), Expr::Const(c)) => Pred::ConstMinusSignal(*c, *x),
            _ => Pred::General { lhs: lhs.clone(), less, rhs: rhs.clone() },
        }
    }

    /// `eval` over a run of samples into `out`: one dispatch per run, the
    /// loop inside each arm (the same operations, so the same bits).
    #[inline(always)]
    fn eval_into(&self, run: &[SignalSample], out: &mut [f64]) {
        macro_rules! each {
            (|$s:ident| $e:expr) => {
                for (o, $s) in out.iter_mut().zip(run) {
                    *o = canonical($e);
                }
            };
        }
        match self {
            Pred::ConstMinusAbs(c, x) => each!(|s| c - read(s, *x).abs()),
            Pred::SignalMinusAbs(y, x) => each!(|s| read(s, *y) - read(s, *x).abs()),
            Pred::SignalMinusConst(x, c) => each!(|s| read(s, *x) - c),
            Pred::ConstMinusSignal(c, x) => each!(|s| c - read(s, *x)),
            Pred::General { lhs, less, rhs } => {
                let mut r = [0.0; Expr::RUN];
                for (run, out) in run.chunks(Expr::RUN).zip(out.chunks_mut(Expr::RUN)) {
                    let r = &mut r[..out.len()];
                    lhs.eval_run(run, out);
                    rhs.eval_run(run, r);
                    for (l, r) in out.iter_mut().zip(r.iter()) {
                        *l = canonical(if *less { r - *l } else { *l - r });
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn eval(&self, s: &SignalSample) -> f64 {
        canonical(match self {
            Pred::ConstMinusAbs(c, x) => c - read(s, *x).abs(),
            Pred::SignalMinusAbs(y, x) => read(s, *y) - read(s, *x).abs(),
            Pred::SignalMinusConst(x, c) => read(s, *x) - c,
            Pred::ConstMinusSignal(c, x) => c - read(s, *x),
            Pred::General { lhs, less, rhs } => {
                let (l, r) = (lhs.eval(s), rhs.eval(s));
                if *less { r - l } else { l - r }
            }
        })
    }
}

/// Suffix min/max of `x`, in place. A running min is a chain of dependent
/// comparisons (each waits for the one before: its latency, not the
/// processor's throughput, sets the pace), so the block is cut in four
/// quarters scanned side by side, and the three first are then combined
/// with the minimum of what follows them (independent comparisons). The
/// same minima of the same values, so the same bits.
fn suffixes_as<const MAX: bool>(x: &mut [f64]) {
    let n = x.len();
    let q = n / 4;
    if q < 8 {
        let mut acc = identity(MAX);
        for v in x.iter_mut().rev() {
            acc = pick(MAX, acc, *v);
            *v = acc;
        }
        return;
    }
    let (a, rest) = x.split_at_mut(q);
    let (b, rest) = rest.split_at_mut(q);
    let (c, d) = rest.split_at_mut(q);
    // d is the longest (n − 3q ≥ q): its extra head first, from the end.
    let mut acc_d = identity(MAX);
    for v in d[q..].iter_mut().rev() {
        acc_d = pick(MAX, acc_d, *v);
        *v = acc_d;
    }
    let (mut acc_a, mut acc_b, mut acc_c) = (identity(MAX), identity(MAX), identity(MAX));
    for i in (0..q).rev() {
        acc_a = pick(MAX, acc_a, a[i]);
        a[i] = acc_a;
        acc_b = pick(MAX, acc_b, b[i]);
        b[i] = acc_b;
        acc_c = pick(MAX, acc_c, c[i]);
        c[i] = acc_c;
        acc_d = pick(MAX, acc_d, d[i]);
        d[i] = acc_d;
    }
    let after_c = d[0];
    for v in c.iter_mut() {
        *v = pick(MAX, *v, after_c);
    }
    let after_b = c[0];
    for v in b.iter_mut() {
        *v = pick(MAX, *v, after_b);
    }
    let after_a = b[0];
    for v in a.iter_mut() {
        *v = pick(MAX, *v, after_a);
    }
}

/// The steady state of a window over `data` (every input emits, in place):
/// with `buf` the block's slots from the current position (`buf[j + 1]` is
/// the previous block's suffix for input j, `buf[j]` takes input j) and `p`
/// the block's prefix so far; returns the new prefix. The running prefix is
/// a chain of dependent comparisons, so the two halves of `data` run side by
/// side, the second from the identity, and its outputs then take the first
/// half's prefix too (min is associative: the same minima, the same bits).
#[inline(always)]
fn two_lanes<const MAX: bool>(data: &mut [f64], buf: &mut [f64], p: f64) -> f64 {
    let n = data.len();
    let h = n / 2;
    // The second half writes slot h before the first half's last input reads it.
    let edge = buf[h];
    let (mut p1, mut p2) = (p, identity(MAX));
    for j in 0..h - 1 {
        let x1 = data[j];
        p1 = pick(MAX, p1, x1);
        let o1 = pick(MAX, buf[j + 1], p1);
        buf[j] = x1;
        data[j] = o1;
        let x2 = data[h + j];
        p2 = pick(MAX, p2, x2);
        let o2 = pick(MAX, buf[h + j + 1], p2);
        buf[h + j] = x2;
        data[h + j] = o2;
    }
    let x1 = data[h - 1];
    p1 = pick(MAX, p1, x1);
    buf[h - 1] = x1;
    data[h - 1] = pick(MAX, edge, p1);
    for j in 2 * h - 1..n {
        let x2 = data[j];
        p2 = pick(MAX, p2, x2);
        let o2 = pick(MAX, buf[j + 1], p2);
        buf[j] = x2;
        data[j] = o2;
    }
    for v in data[h..].iter_mut() {
        *v = pick(MAX, *v, p1);
    }
    pick(MAX, p1, p2)
}

/// The min/max of `x` in four interleaved accumulators (see
/// `suffixes_as`): the same minimum, the same bits.
#[inline(always)]
fn reduce(max: bool, x: &[f64]) -> f64 {
    if max { reduce_as::<true>(x) } else { reduce_as::<false>(x) }
}

fn reduce_as<const MAX: bool>(x: &[f64]) -> f64 {
    let mut acc = [identity(MAX); 4];
    let chunks = x.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, &v) in acc.iter_mut().zip(c) {
            *a = pick(MAX, *a, v);
        }
    }
    for &v in rest {
        acc[0] = pick(MAX, acc[0], v);
    }
    pick(MAX, pick(MAX, acc[0], acc[1]), pick(MAX, acc[2], acc[3]))
}

/// One stage of a chain.
#[derive(Debug, Clone)]
enum Stage {
    Neg,
    Slide(Slide),
    ToEnd(ToEnd),
}

/// `[a, end]` inside a chain: output m is the min/max of the inputs from m
/// to the last, so every output waits for the end of the trial. The inputs
/// of the first `len` outputs' window starts are kept, the rest folded into
/// one running min/max; suffix minima of the kept ones at the end.
#[derive(Debug, Clone)]
struct ToEnd {
    max: bool,
    lo: usize,
    buf: Box<[f64]>,
    tail: f64,
    fed: usize,
    emitted: usize,
    closed: bool,
}

impl ToEnd {
    fn new(max: bool, lo: usize, len: usize) -> Self {
        Self { max, lo, buf: vec![0.0; len].into_boxed_slice(), tail: identity(max), fed: 0, emitted: 0, closed: false }
    }

    fn reset(&mut self) {
        (self.tail, self.fed, self.emitted, self.closed) = (identity(self.max), 0, 0, false);
    }

    fn run(&mut self, data: &[f64]) {
        for &x in data {
            match self.buf.get_mut(self.fed) {
                Some(slot) => *slot = x,
                None => self.tail = pick(self.max, self.tail, x),
            }
            self.fed += 1;
        }
    }

    /// As [`Slide::flush`].
    fn flush(&mut self, limit: usize, out: &mut [f64]) -> usize {
        let max = self.max;
        let kept = self.fed.min(self.buf.len());
        if !self.closed {
            let mut acc = self.tail;
            for x in self.buf[..kept].iter_mut().rev() {
                acc = pick(max, acc, *x);
                *x = acc;
            }
            self.closed = true;
        }
        let from = self.emitted;
        let to = limit.min(self.buf.len()).min(from + out.len());
        if from >= to {
            return 0;
        }
        for (o, m) in out.iter_mut().zip(from..to) {
            *o = if m < kept { self.buf[m] } else { identity(max) };
        }
        self.emitted = to;
        to - from
    }
}

/// The van Herk / Gil–Werman min/max over the windows [m, m + w − 1] of the
/// stage's input (m counted from the input's first value), for `len`
/// outputs.
///
/// One buffer of w values serves both blocks: at position p of the current
/// block the window needs the previous block's suffix from p + 1 on, so the
/// new input takes slot p, whose suffix was last needed one input earlier.
#[derive(Debug, Clone)]
struct Slide {
    max: bool,
    w: usize,
    /// The sample index of the first output, and the number of outputs.
    lo: usize,
    len: usize,
    /// Slots `..pos`: the current block's inputs; `pos..`: the previous
    /// block's suffix minima (maxima).
    buf: Box<[f64]>,
    pos: usize,
    /// min/max of the current block so far.
    prefix: f64,
    fed: usize,
    emitted: usize,
    closed: bool,
}

impl Slide {
    fn new(max: bool, w: usize, lo: usize, len: usize) -> Self {
        Self {
            max,
            w,
            lo,
            len,
            buf: vec![0.0; w].into_boxed_slice(),
            pos: 0,
            prefix: identity(max),
            fed: 0,
            emitted: 0,
            closed: false,
        }
    }

    fn reset(&mut self) {
        (self.pos, self.prefix, self.fed, self.emitted, self.closed) = (0, identity(self.max), 0, 0, false);
    }

    /// Suffix min/max of `buf[..to]`, in place.
    fn suffixes(&mut self, to: usize) {
        if self.max { suffixes_as::<true>(&mut self.buf[..to]) } else { suffixes_as::<false>(&mut self.buf[..to]) }
    }

    #[inline(always)]
    fn feed(&mut self, x: f64) -> Option<f64> {
        let (w, max, pos) = (self.w, self.max, self.pos);
        self.prefix = if pos == 0 { x } else { pick(max, self.prefix, x) };
        self.fed += 1;
        let out = if pos == w - 1 {
            // The block is complete: its window is the block itself.
            self.buf[pos] = x;
            self.suffixes(w);
            Some(self.prefix)
        } else if self.fed >= w {
            // The previous block's suffix from pos + 1, this one's prefix.
            let suffix = self.buf[pos + 1];
            self.buf[pos] = x;
            Some(pick(max, suffix, self.prefix))
        } else {
            self.buf[pos] = x;
            None
        };
        self.pos = if pos + 1 == w { 0 } else { pos + 1 };
        match out {
            Some(v) if self.emitted < self.len => {
                self.emitted += 1;
                Some(v)
            }
            _ => None,
        }
    }

    /// Feeds `data` in order and writes the outputs over its front (an
    /// output never runs ahead of its input); returns their number.
    #[inline(always)]
    fn run(&mut self, data: &mut [f64]) -> usize {
        if self.max { self.run_as::<true>(data) } else { self.run_as::<false>(data) }
    }

    fn run_as<const MAX: bool>(&mut self, data: &mut [f64]) -> usize {
        let w = self.w;
        let n = data.len();
        let (mut i, mut m) = (0, 0);
        while i < n {
            // Inputs that stay inside the current block without completing
            // it, each of which emits: one store, two comparisons.
            let seg = (w - 1 - self.pos).min(n - i);
            if seg > 0 && self.fed + 1 >= w && self.emitted + seg <= self.len {
                let pos = self.pos;
                let buf = &mut self.buf[pos..pos + seg + 1];
                let p = if pos == 0 { identity(MAX) } else { self.prefix };
                self.prefix = if m == i && seg >= 16 {
                    two_lanes::<MAX>(&mut data[i..i + seg], buf, p)
                } else {
                    let mut p = p;
                    for j in 0..seg {
                        let x = data[i + j];
                        p = pick(MAX, p, x);
                        let out = pick(MAX, buf[j + 1], p);
                        buf[j] = x;
                        data[m + j] = out;
                    }
                    p
                };
                self.pos += seg;
                self.fed += seg;
                self.emitted += seg;
                i += seg;
                m += seg;
            } else {
                if let Some(y) = self.feed(data[i]) {
                    data[m] = y;
                    m += 1;
                }
                i += 1;
            }
        }
        m
    }

    /// The next outputs after the input ended, into `out` (as many as fit),
    /// for outputs up to `limit` (exclusive; at most `len`): windows
    /// truncated at the last input, empty ones the identity. Returns their
    /// number.
    fn flush(&mut self, limit: usize, out: &mut [f64]) -> usize {
        let (w, max, pos) = (self.w, self.max, self.pos);
        let from = self.emitted;
        let to = limit.min(self.len).min(from + out.len());
        if from >= to {
            return 0;
        }
        if !self.closed {
            self.suffixes(pos);
            self.closed = true;
        }
        let start = self.fed - pos; // of the partial block
        for (o, m) in out.iter_mut().zip(from..to) {
            *o = if m >= self.fed {
                identity(max)
            } else if m >= start {
                self.buf[m - start]
            } else {
                // In the previous, complete block, at a slot after `pos` (m
                // is at least fed − w + 1, the first output not yet emitted).
                let s = self.buf[m + w - start];
                if pos > 0 { pick(max, s, self.prefix) } else { s }
            };
        }
        self.emitted = to;
        to - from
    }
}

/// A predicate and the stages applied to it; its outputs come in order of
/// sample, from the first its parent needs.
#[derive(Debug, Clone)]
struct Chain {
    pred: Pred,
    pred_lo: usize,
    pred_hi: usize,
    stages: Vec<Stage>,
    /// The chain's output for sample k is known after sample k + delay;
    /// `None`: at the end of the trial (an `[a, end]` stage).
    delay: Option<usize>,
    /// The number of outputs.
    len: usize,
    /// Predicate values not yet run through the stages.
    block: Box<[f64]>,
    filled: usize,
}

/// Samples per block: the stages run once per block, each over the whole
/// block, so the per-sample work is a predicate and a store.
pub(crate) const BLOCK: usize = 64;

impl Chain {
    /// The chain whose top is plan node `i`, if it is one.
    fn from_plan(p: &[PlanNode], mut i: usize) -> Option<Self> {
        let (delay, len) = (p[i].delay, p[i].len());
        let mut stages = Vec::new();
        loop {
            let n = &p[i];
            match &n.op {
                Op::Pred(l, op, r) => {
                    stages.reverse();
                    return Some(Chain {
                        pred: Pred::new(l, *op, r),
                        pred_lo: n.lo,
                        pred_hi: n.hi,
                        stages,
                        delay,
                        len,
                        block: vec![0.0; BLOCK].into_boxed_slice(),
                        filled: 0,
                    });
                }
                Op::Not(c) => {
                    stages.push(Stage::Neg);
                    i = *c;
                }
                Op::Window { child, a, b: Some(b), max } => {
                    stages.push(Stage::Slide(Slide::new(*max, b - a + 1, n.lo, n.len())));
                    i = *child;
                }
                Op::Window { child, b: None, max, .. } => {
                    stages.push(Stage::ToEnd(ToEnd::new(*max, n.lo, n.len())));
                    i = *child;
                }
                _ => return None,
            }
        }
    }

    fn reset(&mut self) {
        self.filled = 0;
        for s in &mut self.stages {
            match s {
                Stage::Neg => {}
                Stage::Slide(s) => s.reset(),
                Stage::ToEnd(s) => s.reset(),
            }
        }
    }

    fn capacity(&self) -> usize {
        self.block.len()
            + self
                .stages
                .iter()
                .map(|s| match s {
                    Stage::Neg => 0,
                    Stage::Slide(s) => s.buf.len(),
                    Stage::ToEnd(s) => s.buf.len(),
                })
                .sum::<usize>()
    }

    /// Evaluates the predicate at sample `j` into the block.
    #[inline(always)]
    fn push(&mut self, s: &SignalSample, j: usize) {
        if j >= self.pred_lo && j <= self.pred_hi {
            self.block[self.filled] = self.pred.eval(s);
            self.filled += 1;
        }
    }

    /// [`Chain::push`] of samples `j0, j0 + 1, …`: those of `run` inside
    /// [pred_lo, pred_hi]. The caller cuts runs at block ends.
    #[inline(always)]
    fn push_run(&mut self, run: &[SignalSample], j0: usize) {
        let lo = self.pred_lo.saturating_sub(j0).min(run.len());
        let hi = self.pred_hi.saturating_sub(j0).saturating_add(1).min(run.len());
        if self.pred_hi < j0 || lo >= hi {
            return;
        }
        let n = hi - lo;
        self.pred.eval_into(&run[lo..hi], &mut self.block[self.filled..self.filled + n]);
        self.filled += n;
    }

    /// Runs the block's predicate values through the stages and gives the
    /// chain's outputs to `sink`.
    #[inline(always)]
    fn process(&mut self, sink: impl FnMut(&mut [f64])) {
        let n = self.filled;
        self.filled = 0;
        self.run_from(0, n, sink);
    }

    /// Runs `block[..n]` through the stages from `from` on, one stage at a
    /// time over the whole block, in place (a stage emits at most one output
    /// per input, never ahead of it).
    #[inline(always)]
    fn run_from(&mut self, from: usize, mut n: usize, mut sink: impl FnMut(&mut [f64])) {
        let block = &mut self.block[..n];
        for stage in &mut self.stages[from..] {
            match stage {
                Stage::Neg => {
                    for x in block[..n].iter_mut() {
                        *x = canonical(-*x);
                    }
                }
                Stage::Slide(s) => n = s.run(&mut block[..n]),
                Stage::ToEnd(s) => {
                    s.run(&block[..n]);
                    n = 0;
                }
            }
        }
        if n > 0 {
            sink(&mut block[..n]);
        }
    }

    /// Every output left after sample `last`, in order, to `sink`.
    fn finish(&mut self, last: usize, mut sink: impl FnMut(&mut [f64])) {
        self.process(&mut sink);
        for i in 0..self.stages.len() {
            let lo = match &self.stages[i] {
                Stage::Neg => continue,
                Stage::Slide(s) => s.lo,
                Stage::ToEnd(s) => s.lo,
            };
            // This stage's outputs for samples up to `last`, a block at a
            // time through the stages above it, as in a push.
            let n = if lo > last { 0 } else { last - lo + 1 };
            loop {
                let filled = match &mut self.stages[i] {
                    Stage::Slide(s) => s.flush(n, &mut self.block),
                    Stage::ToEnd(s) => s.flush(n, &mut self.block),
                    Stage::Neg => 0,
                };
                if filled == 0 {
                    break;
                }
                self.run_from(i + 1, filled, &mut sink);
            }
        }
    }
}

/// What the root reduces: one chain, or the min/max of two.
#[derive(Debug, Clone)]
enum Body {
    One(Chain),
    /// `fast` has the smaller delay; its outputs wait in `ring` for `slow`'s.
    Two {
        max: bool,
        fast: Chain,
        slow: Chain,
        ring: Ring,
    },
}

/// The faster chain's outputs, in order, until the slower one's come out.
#[derive(Debug, Clone)]
struct Ring {
    buf: Box<[f64]>,
    write: usize,
    read: usize,
}

impl Ring {
    /// Appends `values`, in at most two contiguous copies.
    #[inline(always)]
    fn put(&mut self, values: &[f64]) {
        let cap = self.buf.len();
        let first = values.len().min(cap - self.write);
        self.buf[self.write..self.write + first].copy_from_slice(&values[..first]);
        let rest = values.len() - first;
        self.buf[..rest].copy_from_slice(&values[first..]);
        self.write = if rest > 0 || self.write + first == cap { rest } else { self.write + first };
    }

    /// Takes the oldest values, as many as `out` holds, each combined with
    /// the value in `out` by min (`max = false`) or max.
    #[inline(always)]
    fn take_into(&mut self, max: bool, out: &mut [f64]) {
        let cap = self.buf.len();
        let first = out.len().min(cap - self.read);
        let (a, b) = out.split_at_mut(first);
        for (v, &r) in a.iter_mut().zip(&self.buf[self.read..self.read + first]) {
            *v = pick(max, r, *v);
        }
        let wrapped = b.len();
        for (v, &r) in b.iter_mut().zip(&self.buf[..wrapped]) {
            *v = pick(max, r, *v);
        }
        self.read = if wrapped > 0 || self.read + first == cap { wrapped } else { self.read + first };
    }
}

/// A plan in fused form: the root's running min/max over its body's outputs.
#[derive(Debug, Clone)]
pub(crate) struct Fused {
    max: bool,
    acc: f64,
    body: Body,
}

impl Fused {
    /// The fused form of `plan`, if it has one of the shapes of the module doc.
    pub(crate) fn from_plan(plan: &Plan) -> Option<Self> {
        let p = &plan.nodes;
        let root = p.last()?;
        let Op::Window { child, max, .. } = root.op else { return None };
        if root.lo != 0 || root.hi != 0 {
            return None;
        }
        let body = match p[child].op {
            Op::Binary { l, r, max } => {
                let (l, r) = (Chain::from_plan(p, l)?, Chain::from_plan(p, r)?);
                let later = |c: &Chain| c.delay.unwrap_or(usize::MAX);
                let (fast, slow) = if later(&l) <= later(&r) { (l, r) } else { (r, l) };
                // The slower chain's output k comes `slow.delay − fast.delay`
                // samples after the faster one's, plus up to a block; at the
                // end of the trial the faster one runs ahead by all its
                // pending outputs, at most `slow.delay` + a block.
                // If the slower one comes out at the end only, the ring holds
                // all of the faster one's outputs.
                let cap = slow.delay.map_or(slow.len, |d| d.min(slow.len)) + BLOCK + 2;
                Body::Two { max, fast, slow, ring: Ring { buf: vec![0.0; cap].into_boxed_slice(), write: 0, read: 0 } }
            }
            _ => Body::One(Chain::from_plan(p, child)?),
        };
        Some(Self { max, acc: identity(max), body })
    }

    pub(crate) fn reset(&mut self) {
        self.acc = identity(self.max);
        match &mut self.body {
            Body::One(c) => c.reset(),
            Body::Two { fast, slow, ring, .. } => {
                fast.reset();
                slow.reset();
                (ring.write, ring.read) = (0, 0);
            }
        }
    }

    pub(crate) fn capacity(&self) -> usize {
        match &self.body {
            Body::One(c) => c.capacity(),
            Body::Two { fast, slow, ring, .. } => fast.capacity() + slow.capacity() + ring.buf.len(),
        }
    }

    #[inline(always)]
    pub(crate) fn push(&mut self, s: &SignalSample, j: usize) {
        let at_block_end = (j + 1).is_multiple_of(BLOCK);
        match &mut self.body {
            Body::One(c) => {
                c.push(s, j);
                if at_block_end {
                    self.process();
                }
            }
            Body::Two { fast, slow, .. } => {
                fast.push(s, j);
                slow.push(s, j);
                if at_block_end {
                    self.process();
                }
            }
        }
    }

    /// [`Fused::push`] of samples `j0, j0 + 1, …`, a block's part at a time.
    pub(crate) fn push_run(&mut self, run: &[SignalSample], j0: usize) {
        let mut start = 0;
        while start < run.len() {
            let j = j0 + start;
            let end = (start + (BLOCK - j % BLOCK)).min(run.len());
            let part = &run[start..end];
            match &mut self.body {
                Body::One(c) => c.push_run(part, j),
                Body::Two { fast, slow, .. } => {
                    fast.push_run(part, j);
                    slow.push_run(part, j);
                }
            }
            if (j0 + end).is_multiple_of(BLOCK) {
                self.process();
            }
            start = end;
        }
    }

    /// Runs the blocks; the faster chain first, so that its outputs are in
    /// the ring when the slower one's come out.
    #[inline(never)]
    fn process(&mut self) {
        let rmax = self.max;
        let acc = &mut self.acc;
        match &mut self.body {
            Body::One(c) => c.process(|out| *acc = pick(rmax, *acc, reduce(rmax, out))),
            Body::Two { max, fast, slow, ring } => {
                let max = *max;
                fast.process(|out| ring.put(out));
                slow.process(|out| {
                    ring.take_into(max, out);
                    *acc = pick(rmax, *acc, reduce(rmax, out));
                });
            }
        }
    }

    /// ρ(φ, 0) once sample `last` was the last one pushed.
    pub(crate) fn finish(&mut self, last: usize) -> f64 {
        let rmax = self.max;
        let acc = &mut self.acc;
        match &mut self.body {
            Body::One(c) => c.finish(last, |out| *acc = pick(rmax, *acc, reduce(rmax, out))),
            Body::Two { max, fast, slow, ring } => {
                let max = *max;
                fast.finish(last, |out| ring.put(out));
                slow.finish(last, |out| {
                    ring.take_into(max, out);
                    *acc = pick(rmax, *acc, reduce(rmax, out));
                });
            }
        }
        *acc
    }
}
