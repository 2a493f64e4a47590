#!/usr/bin/env bash
# CI of the OpenFOAM path (crates/cfd), called from .ci/run: install OpenFOAM if it is
# missing, run one coarse case end to end through `phsv cfd` (two mirror-image
# positions, the 10 µm study mesh, about a minute), tabulate it, read the table back
# through the valve's flow-force model, and run the tests that need OpenFOAM (they are
# ignored, visibly, where OpenFOAM is absent).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

echo "== openfoam"
if ! command -v simpleFoam >/dev/null 2>&1; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openfoam >/dev/null
fi
for rc in /usr/share/openfoam/etc/bashrc /usr/lib/openfoam/openfoam1912/etc/bashrc; do
  if [ -f "$rc" ]; then export PHSV_OPENFOAM_BASHRC="$rc"; break; fi
done
: "${PHSV_OPENFOAM_BASHRC:?no OpenFOAM etc/bashrc found after installing openfoam}"
echo "OpenFOAM environment: $PHSV_OPENFOAM_BASHRC"

echo "== coarse case end to end (phsv cfd sweep, collect, import)"
out=target/ci-cfd
rm -rf "$out"
start=$(date +%s)
cargo run --release -q -p phsv-cli -- cfd sweep --quiet --out "$out" \
  --x-d=-50e-6,50e-6 --pressures 140 --jobs 2 --fit-max-x-d 50e-6 \
  --cfd-set mesh.refinement=1 --cfd-set solver.start_iterations=300 \
  --cfd-set solver.end_time_s=2e-5 --cfd-set solver.average_fraction=0.5 \
  --cfd-set solver.monitor_tolerance=1e-2
echo "coarse case: $(( $(date +%s) - start )) s"
# Resume: the finished cases are found, not rerun.
cargo run --release -q -p phsv-cli -- cfd collect --out "$out" --fit-max-x-d 50e-6 --json >/dev/null
# Import: the valve's flow-force model reads the table.
cargo run --release -q -p phsv-cli -- jet --quiet --out "$out/jet" \
  --set flow_force.model=table --set "flow_force.table=$out/openfoam-table.h5"

echo "== one wall-resolved case (HLP-32, laminar, steady; about two minutes)"
wall=target/ci-cfd-wall
rm -rf "$wall"
cargo run --release -q -p phsv-cli -- cfd run --quiet --out "$wall" --x-d 10e-6 --pressure 70 \
  --cfd data/cfd/wall-resolved-hlp32.toml --json > "$wall.json"
python3 - "$wall.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
# Converged, wall-resolved (y+ < 1 on the deflector), loop flow conserved, the
# statistics and the cavitation check present.
assert r["converged"], r["not_converged_because"]
assert r["y_plus_max"] < 1.0, r["y_plus_max"]
qa, qb = r["receiver_a_flow_m3_s"], r["receiver_b_flow_m3_s"]
assert abs(qa + qb) < 1e-3 * r["supply_flow_m3_s"], (qa, qb)
assert r["force_standard_error_n"] < 0.02 * r["force_n"]
assert r["cavitating_area_fraction_1"] is not None and r["cavitation_number_1"] > 0
print(f"wall-resolved case: F = {r['force_n']:.4e} N (shear {r['force_viscous_n']:.3e} N), "
      f"y+ max {r['y_plus_max']:.2f}, cavitating {100 * r['cavitating_area_fraction_1']:.3f} % of the area, "
      f"{r['execution_time_s']:.0f} s CPU")
PY

echo "== tests that need OpenFOAM"
cargo test --release -p phsv-cfd
