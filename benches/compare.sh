#!/usr/bin/env bash
# Runs whirl's benchmarks and the peer tools on the same problems and prints the side-by-side
# table (benches/README.md). Usage, from the repository root:
#
#     benches/compare.sh            # Fig. 14 solvers, Campbell, Fig. 7 sweep, rayon scaling
#     benches/compare.sh --hb       # also the harmonic-balance fold curve vs time-marching
#
# PYTHON (default /work/venv/bin/python, else python3) needs numpy and scipy
# (benches/scipy/requirements.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET=${CARGO_TARGET_DIR:-target}
PY=${PYTHON:-/work/venv/bin/python}
[ -x "$PY" ] || PY=python3
mkdir -p "$TARGET"

# Ours: one thread first (the rayon baseline), then all threads.
RAYON_NUM_THREADS=1 cargo bench -q -p whirl-benches --bench linear -- --noplot --save-baseline threads1
cargo bench -q -p whirl-benches --bench linear -- --noplot
cargo bench -q -p whirl-benches --bench time_domain -- --noplot
if [ "${1:-}" = "--hb" ]; then
  RAYON_NUM_THREADS=1 cargo bench -q -p whirl-benches --bench hb_fold -- --noplot --save-baseline threads1 lateral_curves
  cargo bench -q -p whirl-benches --bench hb_fold -- --noplot | tee "$TARGET/hb_fold.log"
  grep -o 'hb_fold: [0-9]* curve points; time-marching every [0-9]*th: [0-9]* points' "$TARGET/hb_fold.log" \
    | sed -E 's/hb_fold: ([0-9]+) curve points; time-marching every ([0-9]+)th: ([0-9]+) points/{"points": \1, "stride": \2, "marched": \3}/' \
    > "$TARGET/hb_fold_points.json"
fi
cargo run -q --release -p whirl-benches --example fig14_counts > "$TARGET/fig14_counts.json"

# Theirs.
(cd benches/scipy && "$PY" fig14_peers.py 3) > "$TARGET/fig14_peers.json"
(cd benches/scipy && "$PY" campbell_numpy.py --json) > "$TARGET/campbell_numpy.json"

"$PY" benches/scipy/table.py "$TARGET"
