//! Exact order statistics of a column that is never held whole: radix
//! selection in passes over values that can be read again (the written
//! trials table), so that a summary's memory does not grow with the number
//! of trials while its percentiles stay the exact sort's.
//!
//! **Why exact, not a sketch.** The summary publishes order statistics with
//! distribution-free intervals (the ranks of Hahn & Meeker's interval,
//! Wilks' order) and promises the same bytes for the same multiset of trials
//! however the run was sharded. A quantile sketch (t-digest, KLL) gives
//! approximate values whose error would have to be carried into every
//! interval, and whose state depends on the arrival order. Selection gives
//! the exact values at the cost of reading the column a few more times.
//!
//! **Method** (the most-significant-digit radix select; Knuth, *TAOCP* vol. 3,
//! §5.2.5, on radix sorting, and §5.3.3 on selection). Each value maps to
//! the u64 key that orders as [`f64::total_cmp`] ([`order_key`]). The first
//! pass keeps the values while there are at most `limit` of them: a column
//! that short is sorted whole and the first pass is the only one. Past that
//! it counts the keys by their top 16 bits. Each wanted rank then lies in one
//! bucket, at a known rank inside it. The next pass collects the keys of a
//! bucket of at most `limit` values (sorted at the end of the pass) and
//! counts a larger bucket's keys by their next 16 bits. A bucket known to 64
//! bits holds one value. So a column takes at most four passes in all (the
//! first, then 16 bits more per pass), and usually two.
//!
//! **Memory**, whatever the number of values: `limit` values in the first
//! pass, then per bucket still being narrowed a 2¹⁶-count histogram
//! (512 kB) or at most `limit` keys. There are at most as many buckets as
//! wanted ranks.

use super::ExactSum;
use std::cell::RefCell;

/// Keys counted per pass: 16 bits, 2¹⁶ buckets.
const DIGIT_BITS: u32 = 16;
const BUCKETS: usize = 1 << DIGIT_BITS;

/// Values a selection keeps (first pass) or collects per bucket (later
/// passes): 2¹⁶, 512 kB.
pub const COLLECT_LIMIT: usize = 1 << 16;

/// The u64 that orders as IEEE 754 total order ([`f64::total_cmp`]: −NaN <
/// −∞ < … < −0 < +0 < … < +∞ < +NaN): positive values with the sign bit set,
/// negative values with every bit flipped. A bijection.
pub fn order_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// The value of an [`order_key`].
pub fn from_order_key(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// What a summary knows of a column without holding it: the count, the
/// exactly rounded sum, and the non-finite values by kind.
#[derive(Debug, Clone, Default)]
pub struct ColumnFacts {
    pub n: u64,
    pub nan: u64,
    pub neg_inf: u64,
    pub pos_inf: u64,
    sum: ExactSum,
}

impl ColumnFacts {
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        self.nan += u64::from(x.is_nan());
        self.neg_inf += u64::from(x == f64::NEG_INFINITY);
        self.pos_inf += u64::from(x == f64::INFINITY);
        self.sum.add(x);
    }

    /// The exactly rounded sum over the count; NaN for no values.
    pub fn mean(&self) -> f64 {
        if self.n == 0 { f64::NAN } else { self.sum.value() / self.n as f64 }
    }

    pub fn has_nan(&self) -> bool {
        self.nan > 0
    }
}

/// A column's facts and its values by rank (0-based, ascending in total
/// order), whether the column is held sorted ([`SortedColumn`]), selected in
/// passes ([`Selection`]), or only being asked which ranks a statistic reads
/// ([`RankRecorder`]). The summaries are written once against this trait, so
/// the in-memory and the streamed summaries are the same code.
pub trait Ranked {
    fn facts(&self) -> &ColumnFacts;
    /// The value of rank `rank` < n.
    fn at(&self, rank: u64) -> f64;
}

/// The `q`-quantile of a column by [`super::quantile_linear_by`].
pub fn quantile(column: &dyn Ranked, q: f64) -> f64 {
    super::quantile_linear_by(column.facts().n, q, |r| column.at(r))
}

/// A column held whole, sorted in total order.
#[derive(Debug, Clone)]
pub struct SortedColumn {
    values: Vec<f64>,
    facts: ColumnFacts,
}

impl SortedColumn {
    pub fn new(values: impl IntoIterator<Item = f64>) -> Self {
        let values = super::sorted(values);
        let mut facts = ColumnFacts::default();
        values.iter().for_each(|&x| facts.push(x));
        Self { values, facts }
    }
}

impl Ranked for SortedColumn {
    fn facts(&self) -> &ColumnFacts {
        &self.facts
    }
    fn at(&self, rank: u64) -> f64 {
        self.values[rank as usize]
    }
}

/// Answers every rank with 0 and remembers which ranks were asked: run a
/// statistic on it first to learn the ranks a [`Selection`] must find. A
/// statistic reads the same ranks whatever the values, or fewer (a NaN
/// short-cuts a percentile), so the recorded ranks are always enough.
#[derive(Debug)]
pub struct RankRecorder<'a> {
    facts: &'a ColumnFacts,
    ranks: RefCell<Vec<u64>>,
}

impl<'a> RankRecorder<'a> {
    pub fn new(facts: &'a ColumnFacts) -> Self {
        Self { facts, ranks: RefCell::new(Vec::new()) }
    }

    /// The ranks asked so far, ascending, without repeats.
    pub fn ranks(&self) -> Vec<u64> {
        let mut r = self.ranks.borrow().clone();
        r.sort_unstable();
        r.dedup();
        r
    }
}

impl Ranked for RankRecorder<'_> {
    fn facts(&self) -> &ColumnFacts {
        self.facts
    }
    fn at(&self, rank: u64) -> f64 {
        assert!(rank < self.facts.n, "rank {rank} of {} values", self.facts.n);
        self.ranks.borrow_mut().push(rank);
        0.0
    }
}

/// One bucket still being narrowed: the keys whose top `bits` bits are
/// `prefix`, and the wanted ranks inside it.
#[derive(Debug)]
struct Bucket {
    prefix: u64,
    bits: u32,
    /// (rank in the column, rank among this bucket's keys).
    ranks: Vec<(u64, u64)>,
    work: Work,
}

#[derive(Debug)]
enum Work {
    /// Counts of the next 16 bits.
    Count(Vec<u64>),
    /// The keys themselves (at most `limit` of them).
    Collect(Vec<u64>),
}

impl Bucket {
    fn push(&mut self, key: u64) -> bool {
        if key >> (64 - self.bits) != self.prefix {
            return false;
        }
        match &mut self.work {
            Work::Count(h) => h[((key >> (64 - self.bits - DIGIT_BITS)) as usize) & (BUCKETS - 1)] += 1,
            Work::Collect(k) => k.push(key),
        }
        true
    }
}

/// Exact order statistics of a column pushed once to learn its facts, then
/// again as many times as [`Selection::needs_pass`] says, always the same
/// multiset of values (in any order).
///
/// ```text
/// for x in column { s.push(x) }                 // pass 1
/// s.plan(&ranks);                               // ranks < s.facts().n
/// while s.needs_pass() { for x in column { s.push(x) } s.end_pass() }
/// s.at(rank)
/// ```
#[derive(Debug)]
pub struct Selection {
    facts: ColumnFacts,
    limit: usize,
    /// First pass: every value, while there are at most `limit`.
    head: Option<Vec<f64>>,
    /// First pass past `limit`: counts of the keys' top 16 bits.
    root: Option<Vec<u64>>,
    planned: bool,
    buckets: Vec<Bucket>,
    /// (rank, value), ascending by rank once every bucket is resolved.
    answers: Vec<(u64, f64)>,
    passes: u32,
}

impl Default for Selection {
    fn default() -> Self {
        Self::with_limit(COLLECT_LIMIT)
    }
}

impl Selection {
    /// A selection that keeps or collects at most `limit` ≥ 1 values at a
    /// time (tests use small limits to reach the later passes cheaply).
    pub fn with_limit(limit: usize) -> Self {
        Self {
            facts: ColumnFacts::default(),
            limit: limit.max(1),
            head: Some(Vec::new()),
            root: None,
            planned: false,
            buckets: Vec::new(),
            answers: Vec::new(),
            passes: 1,
        }
    }

    /// A value of the current pass.
    pub fn push(&mut self, x: f64) {
        if self.planned {
            let key = order_key(x);
            // Buckets are disjoint: at most one takes the key.
            let _ = self.buckets.iter_mut().any(|b| b.push(key));
            return;
        }
        self.facts.push(x);
        if let Some(head) = &mut self.head {
            if head.len() < self.limit {
                head.push(x);
                return;
            }
            let mut root = vec![0u64; BUCKETS];
            head.iter().for_each(|&v| root[(order_key(v) >> (64 - DIGIT_BITS)) as usize] += 1);
            self.root = Some(root);
            self.head = None;
        }
        if let Some(root) = &mut self.root {
            root[(order_key(x) >> (64 - DIGIT_BITS)) as usize] += 1;
        }
    }

    /// The first pass's facts (complete once it has ended).
    pub fn facts(&self) -> &ColumnFacts {
        &self.facts
    }

    /// Ends the first pass: the ranks to find (each < n, any order).
    pub fn plan(&mut self, ranks: &[u64]) {
        assert!(!self.planned, "a selection is planned once");
        self.planned = true;
        let mut ranks = ranks.to_vec();
        ranks.sort_unstable();
        ranks.dedup();
        if let Some(&r) = ranks.last() {
            assert!(r < self.facts.n, "rank {r} of {} values", self.facts.n);
        }
        if let Some(mut head) = self.head.take() {
            head.sort_unstable_by(f64::total_cmp);
            self.answers = ranks.iter().map(|&r| (r, head[r as usize])).collect();
            return;
        }
        let root = self.root.take().unwrap_or_else(|| vec![0; BUCKETS]);
        let within: Vec<(u64, u64)> = ranks.iter().map(|&r| (r, r)).collect();
        self.split(0, 0, &root, within);
        self.finish_if_done();
    }

    /// Whether another pass over the same values is needed.
    pub fn needs_pass(&self) -> bool {
        self.planned && !self.buckets.is_empty()
    }

    /// Ends a later pass.
    pub fn end_pass(&mut self) {
        assert!(self.planned, "plan the selection before its later passes");
        self.passes += 1;
        for b in std::mem::take(&mut self.buckets) {
            match b.work {
                Work::Collect(mut keys) => {
                    keys.sort_unstable();
                    for (r, within) in b.ranks {
                        self.answers.push((r, from_order_key(keys[within as usize])));
                    }
                }
                Work::Count(h) => self.split(b.prefix, b.bits, &h, b.ranks),
            }
        }
        self.finish_if_done();
    }

    /// How many passes the values have been read: 1 + later passes.
    pub fn passes(&self) -> u32 {
        self.passes
    }

    /// The buckets the ranks fall in, one digit further down.
    fn split(&mut self, prefix: u64, bits: u32, counts: &[u64], mut ranks: Vec<(u64, u64)>) {
        ranks.sort_unstable_by_key(|&(_, within)| within);
        let (mut digit, mut below) = (0usize, 0u64);
        let mut ranks = ranks.into_iter().peekable();
        while let Some(&(_, within)) = ranks.peek() {
            while below + counts[digit] <= within {
                below += counts[digit];
                digit += 1;
            }
            let mut inside = Vec::new();
            while let Some(&(r, w)) = ranks.peek() {
                if w >= below + counts[digit] {
                    break;
                }
                inside.push((r, w - below));
                ranks.next();
            }
            let (prefix, bits, count) = ((prefix << DIGIT_BITS) | digit as u64, bits + DIGIT_BITS, counts[digit]);
            if bits == 64 {
                // Every bit known: the bucket is one value, however many times.
                self.answers.extend(inside.iter().map(|&(r, _)| (r, from_order_key(prefix))));
            } else {
                let work = if count as usize <= self.limit {
                    Work::Collect(Vec::with_capacity(count as usize))
                } else {
                    Work::Count(vec![0; BUCKETS])
                };
                self.buckets.push(Bucket { prefix, bits, ranks: inside, work });
            }
        }
    }

    fn finish_if_done(&mut self) {
        if self.buckets.is_empty() {
            self.answers.sort_unstable_by_key(|&(r, _)| r);
        }
    }
}

impl Ranked for Selection {
    fn facts(&self) -> &ColumnFacts {
        &self.facts
    }
    /// The value of a planned rank, once [`Selection::needs_pass`] is false.
    fn at(&self, rank: u64) -> f64 {
        assert!(!self.needs_pass(), "the selection needs another pass");
        match self.answers.binary_search_by_key(&rank, |&(r, _)| r) {
            Ok(i) => self.answers[i].1,
            Err(_) => panic!("rank {rank} was not planned"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Selects `ranks` of `values` by pushing the values (in a different,
    /// fixed order every pass) until done; the values at the ranks and the
    /// number of passes.
    fn select(values: &[f64], ranks: &[u64], limit: usize) -> (Vec<f64>, u32) {
        let mut s = Selection::with_limit(limit);
        let mut order: Vec<usize> = (0..values.len()).collect();
        values.iter().for_each(|&x| s.push(x));
        s.plan(ranks);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        while s.needs_pass() {
            for i in (1..order.len()).rev() {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                order.swap(i, (state % (i as u64 + 1)) as usize);
            }
            order.iter().for_each(|&i| s.push(values[i]));
            s.end_pass();
        }
        (ranks.iter().map(|&r| s.at(r)).collect(), s.passes())
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn columns() -> Vec<(&'static str, Vec<f64>)> {
        let n = 5_000;
        let smooth: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.618_034).fract() * 40.0 + 2.0).collect();
        let narrow: Vec<f64> = (0..n).map(|i| 12.5 + ((i * 7919) % n) as f64 * 1e-13).collect();
        let equal = vec![3.25; n];
        let mut special: Vec<f64> = (0..n).map(|i| ((i % 97) as f64 - 48.0) * 10f64.powi(i as i32 % 40 - 20)).collect();
        special.extend([
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            0.0,
            -0.0,
            f64::MIN_POSITIVE / 8.0,
            -f64::MIN_POSITIVE / 8.0,
            f64::NAN,
            -f64::NAN,
            f64::MAX,
        ]);
        let mut ties: Vec<f64> = (0..n).map(|i| (i % 3) as f64).collect();
        ties.push(-1.0);
        vec![("smooth", smooth), ("narrow", narrow), ("equal", equal), ("special", special), ("ties", ties)]
    }

    #[test]
    fn every_rank_is_the_sorts_value_to_the_bit() {
        for (name, v) in columns() {
            let sorted = crate::stats::sorted(v.iter().copied());
            let ranks: Vec<u64> = (0..v.len() as u64).step_by(7).chain([v.len() as u64 - 1]).collect();
            let want: Vec<f64> = ranks.iter().map(|&r| sorted[r as usize]).collect();
            for limit in [1, 3, 64, 1000, COLLECT_LIMIT] {
                let (got, passes) = select(&v, &ranks, limit);
                assert_eq!(bits(&got), bits(&want), "{name}, limit {limit}");
                assert!(passes <= 4, "{name}, limit {limit}: {passes} passes");
                if limit >= v.len() {
                    assert_eq!(passes, 1, "{name}: a short column is sorted in its one pass");
                }
            }
        }
    }

    #[test]
    fn equal_values_take_the_four_narrowing_passes_and_no_more() {
        // 64 bits of one key, 16 a pass: the bound is reached, not passed.
        let (got, passes) = select(&[7.0; 100], &[0, 50, 99], 10);
        assert_eq!((got, passes), (vec![7.0; 3], 4));
        // A smooth column past the limit: one counting pass, then its
        // buckets are small enough to collect.
        let v: Vec<f64> = (0..20_000).map(|i| ((i as f64) * 0.618_034).fract()).collect();
        assert_eq!(select(&v, &[10, 10_000, 19_990], 4_096).1, 2);
    }

    #[test]
    fn the_order_key_orders_as_total_cmp_and_inverts() {
        let v = [f64::NEG_INFINITY, -1.0, -f64::MIN_POSITIVE / 2.0, -0.0, 0.0, 1e-300, 1.0, f64::INFINITY, f64::NAN];
        for a in v.iter().chain(&[-f64::NAN]) {
            assert_eq!(from_order_key(order_key(*a)).to_bits(), a.to_bits());
            for b in &v {
                assert_eq!(order_key(*a).cmp(&order_key(*b)), a.total_cmp(b), "{a} vs {b}");
            }
        }
    }

    #[test]
    fn facts_count_and_sum_exactly() {
        let mut f = ColumnFacts::default();
        [0.1; 10].iter().for_each(|&x| f.push(x));
        assert_eq!((f.n, f.mean()), (10, 0.1));
        [f64::INFINITY, f64::NEG_INFINITY, f64::NAN].iter().for_each(|&x| f.push(x));
        assert_eq!((f.pos_inf, f.neg_inf, f.nan, f.has_nan()), (1, 1, 1, true));
        assert!(f.mean().is_nan() && ColumnFacts::default().mean().is_nan());
    }

    #[test]
    fn the_recorder_learns_the_ranks_a_quantile_reads() {
        let mut f = ColumnFacts::default();
        (0..11).for_each(|i| f.push(i as f64));
        let rec = RankRecorder::new(&f);
        quantile(&rec, 0.95);
        quantile(&rec, 0.5);
        assert_eq!(rec.ranks(), vec![5, 9, 10]);
        // Those ranks are enough for the real column.
        let col = SortedColumn::new((0..11).rev().map(|i| i as f64 * 1.5));
        let mut s = Selection::with_limit(2);
        (0..11).for_each(|i| s.push(i as f64 * 1.5));
        s.plan(&rec.ranks());
        while s.needs_pass() {
            (0..11).for_each(|i| s.push(i as f64 * 1.5));
            s.end_pass();
        }
        assert_eq!(quantile(&s, 0.95).to_bits(), quantile(&col, 0.95).to_bits());
        assert_eq!(quantile(&s, 0.5), 7.5);
    }
}
