#!/usr/bin/env bash
# bench/compare_commits.sh BEFORE [AFTER] [--rounds N] — grainflow against an earlier grainflow, in one run.
#
# Builds the three grainflow benchmark programs (gf_bench_dem, gf_bench_coupling, bench_fluid_cavity3d) of two
# commits (AFTER defaults to the working tree) in their own Release build trees under bench/work/compare/, then
# runs them interleaved, BEFORE then AFTER, N rounds (default 3) on one thread, so that the load of a shared
# machine falls on both alike. Prints every run, the medians and, as its last line,
#   compare: dem <after/before rate>, coupling <before/after time>, fluid <before/after time> (>1 = AFTER faster)
# as the medians over the rounds of each round's ratio (a round runs BEFORE then AFTER back to back).
# The cases are those of `bench/run dem` (EPSD2, the 3 mm packing, 1000 + 5000 steps), `bench/run coupling`
# (the 18,500-sphere bed) and `bench/run fluid` (46³ cavity, 20 steps), each at a reduced length by default
# (--full for the bench/run lengths). Timings never decide a test; this is a tool for the before/after figures in
# bench/RESULTS.md.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
before="${1:?usage: bench/compare_commits.sh BEFORE [AFTER] [--rounds N] [--full]}"; shift
after=""
if [[ $# -gt 0 && "$1" != --* ]]; then after="$1"; shift; fi
rounds=3 full=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --full) full=1; shift ;;
    *) echo "unknown option $1" >&2; exit 1 ;;
  esac
done
work="$ROOT/bench/work/compare"
mkdir -p "$work"
targets=(gf_bench_dem gf_bench_coupling bench_fluid_cavity3d)

build_tree() {  # build_tree NAME SRC: configure and build the targets of source tree SRC into $work/NAME
  local name="$1" src="$2"
  cmake -S "$src" -B "$work/build-$name" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGF_BUILD_PYTHON=OFF \
        -DGF_BUILD_TESTS=OFF >/dev/null
  cmake --build "$work/build-$name" --target "${targets[@]}" >/dev/null
}

src_before="$work/src-before"
rm -rf "$src_before"; git -C "$ROOT" worktree prune
git -C "$ROOT" worktree add --detach "$src_before" "$before" >/dev/null 2>&1
trap 'git -C "$ROOT" worktree remove --force "$src_before" >/dev/null 2>&1 || true' EXIT
if [[ -n "$after" ]]; then
  src_after="$work/src-after"; rm -rf "$src_after"
  git -C "$ROOT" worktree add --detach "$src_after" "$after" >/dev/null 2>&1
  trap 'git -C "$ROOT" worktree remove --force "$src_before" >/dev/null 2>&1 || true;
        git -C "$ROOT" worktree remove --force "$src_after" >/dev/null 2>&1 || true' EXIT
else
  src_after="$ROOT"
fi
echo "compare: building $before and ${after:-the working tree}" >&2
build_tree before "$src_before"
build_tree after "$src_after"

packing="$ROOT/tests/data/bench/dem_packing_3mm.csv"
if [[ $full -eq 1 ]]; then dem_args=(--warmup 1000 --steps 5000); cpl_args=(); fl_args=(46 20)
else dem_args=(--warmup 200 --steps 1500); cpl_args=(--warmup 1 --intervals 3 --smoothing-intervals 1); fl_args=(32 10); fi

figure() {  # figure KIND OUTPUT -> the run's figure (the same patterns bench/run reads)
  GF_KIND="$1" GF_OUT="$2" python3 -c '
import os, re
kind, t = os.environ["GF_KIND"], os.environ["GF_OUT"]
pat = {"dem": r"particle-steps/cpu-s\s*[:=]\s*([0-9][0-9.eE+-]*)",
       "coupling": r"^coupling: ([0-9.eE+-]+) us/particle/interval",
       "fluid": r"\bcpu_per_step_s\s*[=:]?\s*([0-9.eE+-]+)"}[kind]
m = re.findall(pat, t, re.M)
print(m[-1] if m else "", end="")'
}
run_one() {  # run_one KIND TREE
  local b="$work/build-$2"
  case "$1" in
    dem) OMP_NUM_THREADS=1 "$b/gf_bench_dem" "$packing" --rolling epsd2 "${dem_args[@]}" 2>&1 ;;
    coupling) OMP_NUM_THREADS=1 "$b/gf_bench_coupling" "$packing" "${cpl_args[@]}" 2>&1 | grep -v '^\[grainflow warning\]' ;;
    fluid) OMP_NUM_THREADS=1 "$b/bench/fluid/bench_fluid_cavity3d" "${fl_args[@]}" 1e-6 1e-6 2>&1 ;;
  esac
}

echo "compare: machine $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)," \
     "$(date -u '+%Y-%m-%d %H:%M UTC'); before $(git -C "$src_before" rev-parse --short HEAD), after" \
     "$(git -C "$src_after" describe --always --dirty)"
declare -A vals
for kind in dem coupling fluid; do
  for ((r = 1; r <= rounds; ++r)); do
    for tree in before after; do
      out=$(run_one "$kind" "$tree") || { echo "$out" >&2; echo "compare: $kind ($tree) failed" >&2; exit 1; }
      v=$(figure "$kind" "$out")
      [[ -n "$v" ]] || { echo "$out" >&2; echo "compare: no figure in the $kind ($tree) output" >&2; exit 1; }
      vals[$kind.$tree]+="$v "
      echo "  [$kind round $r] $tree: $v"
    done
  done
done
python3 - "${vals[dem.before]}" "${vals[dem.after]}" "${vals[coupling.before]}" "${vals[coupling.after]}" \
          "${vals[fluid.before]}" "${vals[fluid.after]}" <<'EOF'
import statistics as st, sys
v = [list(map(float, a.split())) for a in sys.argv[1:]]
m = [st.median(x) for x in v]
print(f"medians: dem {m[0]:.4g} -> {m[1]:.4g} particle-steps/cpu-s; coupling {m[2]:.4g} -> {m[3]:.4g} us/particle/interval; "
      f"fluid {m[4]:.4g} -> {m[5]:.4g} cpu-s/step")
# Paired ratios (each round's AFTER against the BEFORE run just before it) cancel the machine's slow drift.
p = [st.median(a / b for a, b in zip(v[1], v[0])), st.median(b / a for a, b in zip(v[3], v[2])),
     st.median(b / a for a, b in zip(v[5], v[4]))]
print(f"ratio of the medians: dem {m[1] / m[0]:.3f}, coupling {m[2] / m[3]:.3f}, fluid {m[4] / m[5]:.3f}")
print(f"compare: dem {p[0]:.3f}, coupling {p[1]:.3f}, fluid {p[2]:.3f} (median of paired rounds; >1 = after faster)")
EOF
