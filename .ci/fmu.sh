#!/usr/bin/env bash
# The valve FMU checked by a real FMI client: FMPy validates it, simulates a 30 V step
# and a 50 Hz sine against `phsv simulate` (within 1e-4 of the peak spool displacement)
# and co-simulates the valve with an actuator in a position loop
# (examples/fmu/check_fmu.py). Called from .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== FMPy"
python3 -m pip install --quiet --disable-pip-version-check fmpy==0.3.32 numpy
python3 -c "import fmpy; print('fmpy', fmpy.__version__)"

echo "== build the FMU library and phsv"
cargo build --release -p phsv-fmu -p phsv-cli
mkdir -p target/ci-fmu
target/release/phsv fmu --out target/ci-fmu/valve.fmu
python3 -m fmpy.cli validate target/ci-fmu/valve.fmu

echo "== FMPy checks"
python3 examples/fmu/check_fmu.py target/release/phsv target/ci-fmu/valve.fmu target/ci-fmu/work

echo "== FMU co-simulation contract (step sizes 1e-7..1e-1 s, variable steps, long delay, reset, bad input)"
python3 examples/fmu/contract.py target/release/phsv target/ci-fmu/contract

echo "== linear export read back by scipy"
python3 -m pip install --quiet --disable-pip-version-check scipy
target/release/phsv linear --export target/ci-fmu/valve.mat --demand 10 --out target/ci-fmu
target/release/phsv linear --export target/ci-fmu/valve.json --demand 10 --out target/ci-fmu
python3 - <<'PY'
import json, numpy as np, scipy.io
m = scipy.io.loadmat("target/ci-fmu/valve.mat")
j = json.load(open("target/ci-fmu/valve.json"))
for k in "abcd":
    assert np.array_equal(m[k.upper()], np.array(j[k])), k
names = [s.strip() for s in m["input_names"]]
assert names == [i["name"] for i in j["inputs"]], names
print("linear export: .mat read by scipy equals the JSON export;", m["A"].shape, m["B"].shape, m["C"].shape, m["D"].shape)
PY
