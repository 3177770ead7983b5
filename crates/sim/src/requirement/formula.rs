//! The typed syntax tree of a requirement, and what one sample gives a predicate.

use super::signal::{Signal, SignalSample, Unit};
use std::fmt;

/// A numeric expression over the signals at one sample.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Const(f64),
    Signal(Signal),
    Neg(Box<Expr>),
    Abs(Box<Expr>),
    Binary(Arith, Box<Expr>, Box<Expr>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arith {
    Add,
    Sub,
    Mul,
    Div,
}

/// `<`, `<=`, `>`, `>=` (strict and non-strict have the same robustness).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    Lt,
    Le,
    Gt,
    Ge,
}

/// A time window `[start_s, end_s]` relative to the current time; `end_s`
/// `None` is `end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub start_s: f64,
    pub end_s: Option<f64>,
    /// Byte column of the operator in the spec, for messages about the window.
    pub column: usize,
}

impl Window {
    /// `[0, end]`, the window of a bare operator.
    pub fn whole(column: usize) -> Self {
        Self { start_s: 0.0, end_s: None, column }
    }
}

/// A requirement: a formula of the logic.
#[derive(Debug, Clone, PartialEq)]
pub enum Formula {
    Compare(Expr, Comparison, Expr),
    Not(Box<Formula>),
    And(Box<Formula>, Box<Formula>),
    Or(Box<Formula>, Box<Formula>),
    Implies(Box<Formula>, Box<Formula>),
    Always(Window, Box<Formula>),
    Eventually(Window, Box<Formula>),
    Until(Window, Box<Formula>, Box<Formula>),
}

/// The one representation of "no value": NaN becomes −∞ and −0 becomes +0,
/// so every min/max below is a function of the set of its operands' bits,
/// whatever the order (what makes online and offline equal to the bit).
#[inline(always)]
pub(crate) fn canonical(v: f64) -> f64 {
    if v.is_nan() { f64::NEG_INFINITY } else { v + 0.0 }
}

impl Expr {
    #[inline]
    pub fn eval(&self, s: &SignalSample) -> f64 {
        match self {
            Expr::Const(c) => *c,
            Expr::Signal(sig) => s.get(*sig),
            Expr::Neg(e) => -e.eval(s),
            Expr::Abs(e) => e.eval(s).abs(),
            Expr::Binary(op, l, r) => {
                let (a, b) = (l.eval(s), r.eval(s));
                match op {
                    Arith::Add => a + b,
                    Arith::Sub => a - b,
                    Arith::Mul => a * b,
                    Arith::Div => a / b,
                }
            }
        }
    }

    /// [`Expr::eval`] of each sample of `run` into `out` (at most
    /// [`Expr::RUN`] of them): one dispatch per node per run instead of a
    /// tree walk per sample; the same operations, so the same bits.
    pub(crate) fn eval_run(&self, run: &[SignalSample], out: &mut [f64]) {
        assert!(out.len() <= Self::RUN && run.len() >= out.len());
        match self {
            Expr::Const(c) => out.fill(*c),
            Expr::Signal(sig) => SignalSample::read_run(*sig, run, out),
            Expr::Neg(e) => {
                e.eval_run(run, out);
                out.iter_mut().for_each(|o| *o = -*o);
            }
            Expr::Abs(e) => {
                e.eval_run(run, out);
                out.iter_mut().for_each(|o| *o = o.abs());
            }
            Expr::Binary(op, l, r) => {
                l.eval_run(run, out);
                let mut rhs = [0.0; Self::RUN];
                let rhs = &mut rhs[..out.len()];
                r.eval_run(run, rhs);
                let pairs = out.iter_mut().zip(rhs.iter());
                match op {
                    Arith::Add => pairs.for_each(|(a, b)| *a += *b),
                    Arith::Sub => pairs.for_each(|(a, b)| *a -= *b),
                    Arith::Mul => pairs.for_each(|(a, b)| *a *= *b),
                    Arith::Div => pairs.for_each(|(a, b)| *a /= *b),
                }
            }
        }
    }

    /// The longest run [`Expr::eval_run`] takes.
    pub(crate) const RUN: usize = 64;

    /// The same as [`Expr::eval`], reading sample `k` through a closure.
    pub(crate) fn eval_with(&self, get: &dyn Fn(Signal) -> f64) -> f64 {
        match self {
            Expr::Const(c) => *c,
            Expr::Signal(sig) => get(*sig),
            Expr::Neg(e) => -e.eval_with(get),
            Expr::Abs(e) => e.eval_with(get).abs(),
            Expr::Binary(op, l, r) => {
                let (a, b) = (l.eval_with(get), r.eval_with(get));
                match op {
                    Arith::Add => a + b,
                    Arith::Sub => a - b,
                    Arith::Mul => a * b,
                    Arith::Div => a / b,
                }
            }
        }
    }

    fn unit(&self) -> UnitOf {
        match self {
            Expr::Const(_) => UnitOf::Any,
            Expr::Signal(s) => UnitOf::Known(s.unit()),
            Expr::Neg(e) | Expr::Abs(e) => e.unit(),
            Expr::Binary(op, l, r) => match (op, l.unit(), r.unit()) {
                (Arith::Add | Arith::Sub, a, b) => a.join(b),
                // Scaling by a constant keeps the unit; anything else makes a new one.
                (Arith::Mul, UnitOf::Any, b) => b,
                (Arith::Mul | Arith::Div, a, UnitOf::Any) => a,
                _ => UnitOf::Mixed,
            },
        }
    }

    fn signals(&self, out: &mut Vec<Signal>) {
        match self {
            Expr::Const(_) => {}
            Expr::Signal(s) => {
                if !out.contains(s) {
                    out.push(*s)
                }
            }
            Expr::Neg(e) | Expr::Abs(e) => e.signals(out),
            Expr::Binary(_, l, r) => {
                l.signals(out);
                r.signals(out);
            }
        }
    }
}

/// The robustness of `lhs op rhs` for two evaluated sides (Donzé & Maler
/// 2010, Def. 3: a predicate μ ≡ f(x) ≥ 0 has robustness f(x)).
#[inline(always)]
pub(crate) fn predicate(lhs: f64, op: Comparison, rhs: f64) -> f64 {
    canonical(match op {
        Comparison::Lt | Comparison::Le => rhs - lhs,
        Comparison::Gt | Comparison::Ge => lhs - rhs,
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum UnitOf {
    /// A constant: takes the unit of what it is combined with.
    Any,
    Known(Unit),
    Mixed,
}

impl UnitOf {
    fn join(self, other: UnitOf) -> UnitOf {
        match (self, other) {
            (UnitOf::Any, x) | (x, UnitOf::Any) => x,
            (UnitOf::Known(a), UnitOf::Known(b)) if a == b => self,
            _ => UnitOf::Mixed,
        }
    }
}

impl Formula {
    /// The unit of the requirement's margin: the one unit of every predicate
    /// (constants adapt; `band` and `d` are both metres), or `None` when
    /// predicates of different units meet in one min/max (their margins then
    /// are not comparable: the "scale problem" of mixed-unit robustness) or a
    /// product or quotient of signals makes a unit of its own.
    pub fn unit(&self) -> Option<Unit> {
        match self.unit_of() {
            UnitOf::Known(u) => Some(u),
            UnitOf::Any | UnitOf::Mixed => None,
        }
    }

    fn unit_of(&self) -> UnitOf {
        match self {
            Formula::Compare(l, _, r) => l.unit().join(r.unit()),
            Formula::Not(f) | Formula::Always(_, f) | Formula::Eventually(_, f) => f.unit_of(),
            Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) | Formula::Until(_, a, b) => {
                a.unit_of().join(b.unit_of())
            }
        }
    }

    /// The signals the formula reads, in order of first appearance.
    pub fn signals(&self) -> Vec<Signal> {
        let mut out = Vec::new();
        self.collect_signals(&mut out);
        out
    }

    fn collect_signals(&self, out: &mut Vec<Signal>) {
        match self {
            Formula::Compare(l, _, r) => {
                l.signals(out);
                r.signals(out);
            }
            Formula::Not(f) | Formula::Always(_, f) | Formula::Eventually(_, f) => f.collect_signals(out),
            Formula::And(a, b) | Formula::Or(a, b) | Formula::Implies(a, b) | Formula::Until(_, a, b) => {
                a.collect_signals(out);
                b.collect_signals(out);
            }
        }
    }
}

fn fmt_num(v: f64, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    // `{}` of an f64 is the shortest string that reads back to the same bits.
    write!(f, "{v}")
}

impl fmt::Display for Window {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        fmt_num(self.start_s, f)?;
        f.write_str(", ")?;
        match self.end_s {
            Some(b) => fmt_num(b, f)?,
            None => f.write_str("end")?,
        }
        f.write_str("]")
    }
}

/// Fully parenthesised, so the printed form shows how a spec was grouped
/// (and parses back to the same tree).
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Const(c) if *c < 0.0 => write!(f, "({c})"),
            Expr::Const(c) => fmt_num(*c, f),
            Expr::Signal(s) => f.write_str(s.name()),
            Expr::Neg(e) => write!(f, "(-{e})"),
            Expr::Abs(e) => write!(f, "abs({e})"),
            Expr::Binary(op, l, r) => {
                let o = match op {
                    Arith::Add => "+",
                    Arith::Sub => "-",
                    Arith::Mul => "*",
                    Arith::Div => "/",
                };
                write!(f, "({l} {o} {r})")
            }
        }
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Formula::Compare(l, op, r) => {
                let o = match op {
                    Comparison::Lt => "<",
                    Comparison::Le => "<=",
                    Comparison::Gt => ">",
                    Comparison::Ge => ">=",
                };
                write!(f, "({l} {o} {r})")
            }
            Formula::Not(a) => write!(f, "(not {a})"),
            Formula::And(a, b) => write!(f, "({a} and {b})"),
            Formula::Or(a, b) => write!(f, "({a} or {b})"),
            Formula::Implies(a, b) => write!(f, "({a} -> {b})"),
            Formula::Always(w, a) => write!(f, "(always{w} {a})"),
            Formula::Eventually(w, a) => write!(f, "(eventually{w} {a})"),
            Formula::Until(w, a, b) => write!(f, "({a} until{w} {b})"),
        }
    }
}
