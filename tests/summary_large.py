"""summary.parquet and requirements.parquet of a run with more trials per law than the summary holds
(65 536: past that it selects its order statistics in several passes over the written table,
crates/campaign/src/stats/selection.rs), checked against numpy and Python on the whole column.

Exact where the reference is exact: means against math.fsum (the exactly rounded sum the summary
promises, CPython's own algorithm) over the count; maxima, minima, Wilks bounds (the wilks_order-th
value of the sorted column) and the percentile intervals' ends (values of the column, bracketing
the percentile) to the bit; the percentiles against numpy's default (linear, Hyndman & Fan type 7)
to 1e-12 relative, as numpy interpolates in a different order of operations.

Usage: summary_large.py RESULT_DIR
"""

import math
import sys

import numpy as np
import pyarrow.parquet as pq

LIMIT = 65_536
out = sys.argv[1]
t = pq.read_table(f"{out}/trials.parquet").to_pydict()
s = pq.read_table(f"{out}/summary.parquet").to_pylist()
rq = pq.read_table(f"{out}/requirements.parquet").to_pylist()
checked = 0


def fail(what):
    sys.exit(f"FAIL {what}")


def same(a, b, what):
    global checked
    checked += 1
    if not (a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))):
        fail(f"{what}: {a!r} != {b!r}")


def quantile(v, q):
    """numpy's linear quantile, with the summary's rule for infinite neighbours (stats.rs)."""
    h = (len(v) - 1) * q
    lo, hi = math.floor(h), math.ceil(h)
    a, b = v[lo], v[hi]
    if h == lo or a == b:
        return a
    if a == -math.inf and b < math.inf:
        return -math.inf
    if math.isinf(a) or math.isinf(b):
        return a + (h - lo) * (b - a)
    return float(np.quantile(np.array(v), q))


def near(a, b, what):
    global checked
    checked += 1
    if math.isinf(a) or math.isinf(b):
        if a != b:
            fail(f"{what}: {a!r} != {b!r}")
    elif abs(a - b) > 1e-12 * max(1.0, abs(b)):
        fail(f"{what}: {a!r} vs numpy {b!r}")


def rows_of(law):
    return [i for i, name in enumerate(t["law"]) if name == law]


for r in s:
    rows = rows_of(r["law"])
    n = len(rows)
    if n <= LIMIT or r["trials"] != n:
        fail(f"{r['law']}: {r['trials']} trials in the summary, {n} rows; the check needs > {LIMIT}")
    peak = sorted(t["peak_abs_error_m"][i] for i in rows)
    effort = sorted(t["effort_u2"][i] for i in rows)
    same(r["peak_mean_m"], math.fsum(peak) / n, f"{r['law']} peak_mean_m (math.fsum)")
    same(r["effort_u2_mean"], math.fsum(effort) / n, f"{r['law']} effort_u2_mean (math.fsum)")
    sat = [t["saturated_fraction"][i] for i in rows]
    same(r["saturated_fraction_mean"], math.fsum(sat) / n, f"{r['law']} saturated_fraction_mean (math.fsum)")
    same(r["peak_max_m"], peak[-1], f"{r['law']} peak_max_m")
    same(r["wilks_95_95_m"], peak[n - r["wilks_order"]], f"{r['law']} wilks_95_95_m")
    values = set(peak)
    for name, q in [("median", 0.5), ("p95", 0.95), ("p99", 0.99)]:
        p = r[f"peak_{name}_m"]
        near(p, quantile(peak, q), f"{r['law']} peak_{name}_m")
        lo, hi = r[f"peak_{name}_lo95_m"], r[f"peak_{name}_hi95_m"]
        if lo not in values or hi not in values or not lo <= p <= hi:
            fail(f"{r['law']} peak_{name} interval [{lo}, {hi}] around {p}: not values of the column around it")
        checked += 1
    near(r["effort_u2_p95"], quantile(effort, 0.95), f"{r['law']} effort_u2_p95")

for r in rq:
    rows = rows_of(r["law"])
    m = sorted(t[r["margin_column"]][i] for i in rows)
    n = len(m)
    same(r["trials"], n, f"{r['law']} {r['requirement']} trials")
    same(r["satisfied"], sum(1 for i in rows if t[f"req_{r['requirement']}_ok"][i]), f"{r['requirement']} satisfied")
    same(r["margin_min"], m[0], f"{r['law']} {r['requirement']} margin_min")
    same(r["margin_wilks_95_95_lower"], m[r["margin_wilks_order"] - 1], f"{r['law']} {r['requirement']} wilks")
    same(r["margin_pos_inf"], sum(1 for x in m if x == math.inf), f"{r['requirement']} margin_pos_inf")
    same(r["margin_neg_inf"], sum(1 for x in m if x == -math.inf), f"{r['requirement']} margin_neg_inf")
    if r["margin_pos_inf"] == 0 and r["margin_neg_inf"] == 0:
        same(r["margin_mean"], math.fsum(m) / n, f"{r['law']} {r['requirement']} margin_mean (math.fsum)")
    for col, q in [("margin_p1", 0.01), ("margin_p5", 0.05), ("margin_median", 0.5)]:
        near(r[col], quantile(m, q), f"{r['law']} {r['requirement']} {col}")

print(f"summary_large: {checked} checks on {len(s)} laws x {len(t['law']) // len(s)} trials, {len(rq)} requirement rows")
