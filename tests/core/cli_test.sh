#!/usr/bin/env bash
# cli_test.sh: `pond render` and `pond plan` as a user runs them: outputs that
# decode, formats by extension, a heightfield from .npy, and bad input answered
# with exit 2, the validator's message and no file left behind.
set -u
pond="$1"
proto="$2"
. "$(dirname "${BASH_SOURCE[0]}")/check.sh"

"$pond" render --backend cpu --set grid=64 --out "$dir/a.png" 2>"$dir/log"
check "png written" test -s "$dir/a.png"
check "png signature" bash -c "head -c 8 '$dir/a.png' | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a'"
check "log names the method and backend" grep -q "splat 64x64 on cpu" "$dir/log"

"$pond" render --backend cpu --set grid=48 --method exact --out "$dir/e.npy" 2>/dev/null
check "npy by extension" $py -c "import numpy as n; a=n.load('$dir/e.npy'); assert a.shape==(48,48) and a.dtype=='<f4' and (a>=0).all()"

"$pond" render --backend cpu --set grid=48 --view height --out "$dir/h.npy" 2>/dev/null
check "height view" $py -c "import numpy as n; a=n.load('$dir/h.npy'); assert abs(a).max()>1e-4 and abs(a).max()<0.05"

$py -c "import numpy as n; x=n.linspace(0,1,40); h=0.003*n.sin(12*x)[None,:]*n.ones((40,1)); n.save('$dir/in.npy', h.astype('<f8'))"
"$pond" render --backend cpu --heightfield "$dir/in.npy" --out "$dir/from_h.npy" 2>/dev/null
check "heightfield from npy sets the grid" $py -c "import numpy as n; assert n.load('$dir/from_h.npy').shape==(40,40)"

"$pond" render --backend cpu --set grid=32 --format png16 --out "$dir/g.png" 2>/dev/null
check "png16" test -s "$dir/g.png"

"$pond" plan --set effects.scattering=false --set method=splat > "$dir/plan.json"
check "plan is JSON without the blur" $py -c "import json; p=json.load(open('$dir/plan.json')); names=[q['name'] for q in p['passes']]; assert 'splat.deposit' in names and 'splat.blur' not in names, names"

"$pond" render --backend cpu --scene "$proto/examples/invalid/negative-scattering.json" --out "$dir/bad.png" 2>"$dir/err"
code=$?
check "bad scene exits 2" test "$code" = 2
check "bad scene names the field" grep -q "water.scattering: must be > 0, got -3" "$dir/err"
check "no partial output" test ! -e "$dir/bad.png"

"$pond" render --backend cpu --set grid=nan --out "$dir/bad2.png" 2>"$dir/err2"
check "a word where a number belongs exits 2" test $? = 2
check "and says so" grep -q "grid: must be an integer, got string" "$dir/err2"

"$pond" render --backend cpu --out "$dir/x.png" --bogus 2>/dev/null
check "unknown option exits 2" test $? = 2

"$pond" render --backend cpu --heightfield /nonexistent.npy --out "$dir/x.png" 2>/dev/null
check "missing heightfield exits 2" test $? = 2

# pond bench accuracy at a small grid: every row measured, exact close to the
# reference, splat and paper well off it, the reference cached for a rerun.
"$pond" bench accuracy --backends cpu --scenes default,slanted --grids 32 --methods reference,exact,splat,paper \
  --runs 1 --cache "$dir/refcache" --csv "$dir/acc.csv" --markdown "$dir/acc.md" >/dev/null 2>"$dir/acc.log"
check "bench accuracy exits 0" test $? = 0
check "bench accuracy rows and errors" $py - "$dir/acc.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert {r["scene"] for r in rows} == {"default", "slanted"}, rows
by = {(r["scene"], r["method"], r["kernel"]): r for r in rows}
for sc in ("default", "slanted"):
    assert float(by[(sc, "reference", "7")]["rel_rms"]) == 0
    ex, sp, pa = (float(by[(sc, m, "7")]["rel_rms"]) for m in ("exact", "splat", "paper"))
    assert ex < 1e-4 and sp > 10 * ex and pa > 10 * ex, (sc, ex, sp, pa)
    assert all(float(r["median_ms"]) > 0 for r in rows if r["scene"] == sc)
PY
check "bench accuracy markdown" grep -q "| default | 32 | cpu | exact |" "$dir/acc.md"
"$pond" bench accuracy --backends cpu --scenes default --grids 32 --methods exact --runs 1 \
  --cache "$dir/refcache" --csv "$dir/acc2.csv" >/dev/null 2>"$dir/acc2.log"
check "bench accuracy reuses the cached reference" grep -q "reference .* (cached)" "$dir/acc2.log"

summary
