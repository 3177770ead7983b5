#!/usr/bin/env bash
# Opens crosswind's Parquet tables with the tools users analyse them with:
# today's pyarrow, pandas, polars and DuckDB, and pyarrow 14 with pandas 2.1
# (the oldest pyarrow still common; it cannot decode polars' string_view
# schema, see output::parquet_writer). Each is pinned and installed from PyPI
# into a virtual environment under $HOME/.cache/crosswind-py, reused while
# its pins are unchanged. tests/interop.py does the checking.
#
# Usage: tests/interop.sh PATH/TO/crosswind
set -euo pipefail
bin="$(realpath "${1:?usage: tests/interop.sh PATH/TO/crosswind}")"
cd "$(dirname "$0")/.."

fail() { echo "INTEROP TEST FAILED: $*" >&2; exit 1; }
. tests/pinned_venv.sh
cache="${CROSSWIND_PY_CACHE:-$HOME/.cache/crosswind-py}"
# pyarrow 14 / numpy 1.26 wheels exist up to Python 3.12.
pinned_venv current 3.10 3.15 'import pyarrow, pandas, polars, duckdb' \
    pyarrow==26.0.1 pandas==3.1.2 polars==2.2.0 duckdb==2.0.1 numpy==2.4.6
pinned_venv pyarrow14 3.8 3.13 'import pyarrow, pandas' pyarrow==14.0.2 pandas==2.1.4 numpy==1.26.4

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin" run campaigns/ci-smoke.toml --out "$tmp/single" --no-progress >/dev/null 2>&1
for k in 0 1 2; do
    "$bin" run campaigns/ci-smoke.toml --out "$tmp/sharded" --shard "$k/3" --no-progress 2>/dev/null
done
"$bin" replay "$tmp/single" --trial 0 >/dev/null

# Each environment with the readers it must have (a missing one fails).
for e in current:pandas,polars,duckdb pyarrow14:pandas; do
    require="${e#*:}"
    e="${e%%:*}"
    echo "== $e (requires pyarrow,$require)"
    "$cache/$e/bin/python" tests/interop.py "$tmp/single" "$tmp/sharded" "$tmp/single/replay/trial-0.parquet" --require "$require"
done
# More trials per law than the summary holds (65 536): its order statistics
# come from several passes over the written table. 12 s flights of
# high-wind-line (its requirements' margins include +inf: windows that start
# after the end).
sed 's/^duration_s = 60.0/duration_s = 12.0/' campaigns/high-wind-line.toml >"$tmp/large.toml"
grep -q '^duration_s = 12.0' "$tmp/large.toml" || fail "high-wind-line.toml: no duration_s = 60.0 line to shorten"
"$bin" run "$tmp/large.toml" --trials 70000 --out "$tmp/large" --no-progress >/dev/null 2>&1
"$cache/current/bin/python" tests/summary_large.py "$tmp/large"
echo "INTEROP TEST PASSED"
