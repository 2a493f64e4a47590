#!/usr/bin/env bash
# Wall-clock time of the main job on the embedded default (release build), three runs.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p phsv-cli
TIMEFORMAT="phsv report: %R s wall, %U s user"
for i in 1 2 3; do
  time ./target/release/phsv report --quiet --out target/time-report
done
