#!/usr/bin/env bash
# Generate the DEM benchmark packing tests/data/bench/dem_packing_3mm.csv (+ .json) with LIGGGHTS 3.8.
#   1. 18,500 spheres (r = 1.5 mm) on a jittered lattice (seeded) with random velocities, in a 93 mm x 30 mm
#      (y periodic) column with walls at x = 0, x = 93 mm and a floor at z = 0 (packing.py).
#   2. Pour/settle with e = 0.5 (faster dissipation), dt = 1.5e-6 s (0.17 Rayleigh time) until E_kin < 1e-6 J.
#   3. Relax with the benchmark model (e = 0.98, dt = 1e-6 s) until E_kin (translational + rotational) < 1e-8 J
#      (the documented settling criterion, docs/collapse.md §4 step 4) or 0.3 s.
# Run time: about 30-40 min on one core. Usage: bench/dem/liggghts/make_packing.sh [workdir]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
work="${1:-$root/bench/work/packing}"
mkdir -p "$work" "$root/tests/data/bench"
cp "$here"/in.header "$here"/in.materials "$here"/in.settle "$work"/
cd "$work"
python3 "$here/packing.py" init pour.data
liggghts -in in.settle -log log.pour -var datafile pour.data -var dumpfile pour.dump \
  -var e_pp 0.5 -var dt 1.5e-6 -var chunk 10000 -var nmax 40 -var ke_stop 1e-6 > out.pour
python3 "$here/packing.py" dump2data pour.dump relax.data
liggghts -in in.settle -log log.relax -var datafile relax.data -var dumpfile relax.dump \
  -var e_pp 0.98 -var dt 1e-6 -var chunk 10000 -var nmax 30 -var ke_stop 1e-8 > out.relax
grep '^settle:' out.pour out.relax
python3 "$here/packing.py" dump2csv relax.dump "$root/tests/data/bench/dem_packing_3mm.csv" \
  "$root/tests/data/bench/dem_packing_3mm.json"
