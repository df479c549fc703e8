#!/usr/bin/env bash
# The default sweep (`make run`'s) on 2 CPU cores, two code versions side by side, each pinned to
# its own 2 cores of an otherwise idle many-core host (taskset), each with an empty JAX
# compilation cache: A = the tree in $BASE (e.g. `git archive REV | tar x -C .bench/base`),
# B = this tree (or $HEAD_TREE). Prints the wall time of each and the table of each (untimed columns compared).
# Run from the repo root with the wheels installed into PYTHONPATH (see gpu_issue17.sh):
#   BASE=.bench/base CORES_A=0,1 CORES_B=2,3 bash benchmarks/cpu2_default_sweep.sh
set -u
export PYTHONUNBUFFERED=1 JAX_PLATFORMS=cpu
OUT=${OUT:-/tmp/out}
BASE=${BASE:-.bench/base}
site=${PYTHONPATH%%:*}
mkdir -p "$OUT"
root=$PWD
one() {  # name tree cores
    local name=$1 tree=$2 cores=$3
    rm -rf "/tmp/cache_$name" "/tmp/run_$name"
    (cd "$tree" && /usr/bin/time -f "$name wall %e s user %U s" env PYTHONPATH="$site:$PWD" \
        JAX_COMPILATION_CACHE_DIR="/tmp/cache_$name" taskset -c "$cores" \
        python3 -m ladderjax.cli sweep --out "/tmp/run_$name" --device cpu --workers 2) \
        >"$OUT/$name.log" 2>&1
}
one A "$BASE" "${CORES_A:-0,1}" &
one B "${HEAD_TREE:-$root}" "${CORES_B:-2,3}" &
wait
grep -h "wall" "$OUT/A.log" "$OUT/B.log"
python3 - <<'PY'
import pandas as pd
cols = ["variant", "incline_deg", "rung_spacing_m", "n_planned", "fully_solved", "attempts",
        "blocking_primitive", "blocking_constraint", "plan_time_s"]
a = pd.read_csv("/tmp/run_A/results.csv").sort_values(cols[:3]).reset_index(drop=True)
b = pd.read_csv("/tmp/run_B/results.csv").sort_values(cols[:3]).reset_index(drop=True)
print(a[cols].to_string()); print(b[cols].to_string())
print("same untimed columns:", a[cols[:-1]].equals(b[cols[:-1]]))
PY
