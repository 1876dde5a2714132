#!/usr/bin/env bash
# bench_live_test.sh: `pond bench --live` end to end on the CPU at a small
# grid: a pebbles row and a short drag (both phases), each on stdout's table
# and in the CSV with every figure positive and finite, the drag's impulses
# counted as made, the renderer on stderr, bad input refused naming the
# option. Times are checked for being numbers, never for their size.
set -u
pond="$1"
. "$(dirname "${BASH_SOURCE[0]}")/check.sh"

"$pond" bench --live --backends cpu --grids 32 --pebbles 3 --runs 1 --scenes pebbles,drag \
  --drag-seconds 1 --watch-seconds 1 --csv "$dir/live.csv" >"$dir/out" 2>"$dir/err"
check "bench --live exits 0" test $? = 0
check "the CPU renderer is logged" grep -q "cpu = CPU (" "$dir/err"
check "table header" grep -q "| backend | method | grid | scene | frames | median ms | max ms | frames/s | 30 fps viewer | heightfield ms | live impulses | sources | source·cells | evaluated | heightfield source·cells/s |" "$dir/out"
check "table rows, every figure a positive number" $py - "$dir/out" <<'PY'
import math, sys
rows = [l.split("|")[1:-1] for l in open(sys.argv[1]) if l.startswith("| cpu |")]
rows = {r[3].strip(): [c.strip() for c in r] for r in rows}
assert set(rows) == {"3 pebbles", "drag: while dragging", "drag: after"}, rows
for name, r in rows.items():
    assert r[1:3] == ["splat", "32"], r
    nums = [float(c) for c in r[4:13] + r[14:15]]  # frames .. source·cells, and the throughput
    assert all(math.isfinite(x) and x > 0 for x in nums), (name, r)
    assert r[13] == "-" or float(r[13]) >= 0, r  # evaluated, where the backend reports it
PY
check "CSV rows: frames, counts and every figure positive and finite" $py - "$dir/live.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
header = ("backend,method,grid,scene,frames,median_ms,max_ms,fps,viewer_fps,heightfield_ms,live_impulses,"
          "sources,source_cells,evaluated,source_cells_per_s,note").split(",")
assert list(rows[0].keys()) == header, rows[0].keys()
by = {r["scene"]: r for r in rows}
assert set(by) == {"3 pebbles", "drag: while dragging", "drag: after"}, by.keys()
for r in rows:
    assert (r["backend"], r["method"], r["grid"], r["note"]) == ("cpu", "splat", "32", ""), r
    for k in ("median_ms", "max_ms", "fps", "viewer_fps", "heightfield_ms", "live_impulses", "sources",
              "source_cells", "source_cells_per_s"):
        x = float(r[k])
        assert math.isfinite(x) and x > 0, (k, r)
    assert float(r["max_ms"]) >= float(r["median_ms"]), r
    assert float(r["viewer_fps"]) <= 30 and float(r["viewer_fps"]) == min(30, float(r["fps"])), r
    if r["evaluated"]:  # sources x cells counts every pair before culling
        assert 0 <= float(r["evaluated"]) <= float(r["source_cells"]), r
# One warm-up, then --runs frames; the drag renders every frame at 30 fps: 1 s each phase.
assert by["3 pebbles"]["frames"] == "1", by["3 pebbles"]
assert by["drag: while dragging"]["frames"] == "30" and by["drag: after"]["frames"] == "30", by
assert 1 <= float(by["3 pebbles"]["live_impulses"]) <= 3, by["3 pebbles"]
# 20 impulses a second for 1 s, none of them dead within 2 s.
assert float(by["drag: while dragging"]["live_impulses"]) < 20, by
assert float(by["drag: after"]["live_impulses"]) == 20, by
PY

"$pond" bench --live --help >"$dir/help"
check "--live --help" grep -q "usage: pond bench --live" "$dir/help"
"$pond" bench --help >"$dir/help2"
check "pond bench --help names --live" grep -q "pond bench --live" "$dir/help2"
"$pond" bench --live --scenes ripples 2>"$dir/e1" >/dev/null
check "an unknown scene exits 2 naming --scenes" bash -c "test $? = 2 && grep -q -- --scenes '$dir/e1'"
"$pond" bench --live --pebbles 0 2>"$dir/e2" >/dev/null
check "--pebbles 0 exits 2 naming --pebbles" bash -c "test $? = 2 && grep -q -- --pebbles '$dir/e2'"
"$pond" bench --live --drag-seconds -1 2>"$dir/e3" >/dev/null
check "a negative drag exits 2 naming --drag-seconds" bash -c "test $? = 2 && grep -q -- --drag-seconds '$dir/e3'"

summary
