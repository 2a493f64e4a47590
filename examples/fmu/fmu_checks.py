"""What the FMU check scripts share: a `phsv simulate` run read back from its CSV, and a
list of named checks."""

import csv
import subprocess

import numpy as np


def simulate(phsv, args, out):
    """`phsv simulate ARGS --out OUT`: time and spool position (s, m) from simulate.csv."""
    subprocess.run([str(phsv), "simulate", *args, "--out", str(out), "--json"], check=True,
                   stdout=subprocess.DEVNULL)
    with open(out / "simulate.csv") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    data = np.array(rows[1:], dtype=float)
    return data[:, rows[0].index("t_s")], data[:, rows[0].index("x_s_m")]


class Checks:
    """Named checks, printed as they are made; `failures` lists the failed ones."""

    def __init__(self):
        self.failures = []

    def __call__(self, name, ok, detail):
        print(f"{'ok  ' if ok else 'FAIL'} {name}: {detail}")
        if not ok:
            self.failures.append(name)
