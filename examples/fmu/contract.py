"""The valve FMU's co-simulation contract, checked through FMPy (issue 30, item 4):

* communication steps from 1e-7 to 1e-1 s, and a run of random variable steps, against
  `phsv simulate` of the same demand (a true 30 V step at t = 0, which the FMU's held
  input reproduces exactly at any step size);
* a long amplifier delay (0.2 s) with 10 us steps (the delay history must reach back a
  whole delay: 20 000 knots);
* fmi2Reset and a fresh instance repeat a run bit for bit;
* out-of-range inputs and calls (demands past ten times the rated signal, NaN, inf,
  pressures past 1e9 Pa, steps that are not positive, finite or at the current time) are
  refused with fmi2Error, the instance stays usable, and nothing of the FMU's reaches the
  host's stderr (no panic text, no backtrace).

    python3 examples/fmu/contract.py PHSV WORKDIR

Exit status 0 when every check passes; each check prints its numbers, and the last line
the worst difference from `phsv simulate` over the whole sweep.
"""
import math
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmu_checks import Checks, simulate

AMPLITUDE = 30.0
TOLERANCE = 1e-4  # of the step's steady state, as examples/fmu/check_fmu.py
MAX_STEPS = 50_000  # communication steps per run (a Python loop: ~1 s)


def export(phsv, work, name, sets):
    fmu = work / f"{name}.fmu"
    args = [phsv, "fmu", "--out", str(fmu)]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    return fmu


def native(phsv, work, name, duration, sets):
    args = ["--input", "step", "--rise", "0", "--amplitude", str(AMPLITUDE),
            "--duration", repr(duration), "--rate", "100000"]
    for s in sets:
        args += ["--set", s]
    return simulate(phsv, args, work / f"native-{name}")


class Valve:
    def __init__(self, fmu, name="valve"):
        self.md = read_model_description(fmu)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(fmu)
        self.name = name
        self.slave = None

    def start(self):
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=self.name)
        self.slave.instantiate()
        self.init()
        return self

    def init(self):
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def run(self, steps, demand=AMPLITUDE):
        """Communication steps `steps` from t = 0 with the demand held: times and x_s."""
        s, vr = self.slave, self.vr
        s.setReal([vr["demand_voltage"]], [demand])
        t, ts, xs = 0.0, [0.0], [s.getReal([vr["spool_position"]])[0]]
        for h in steps:
            s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            ts.append(t)
            xs.append(s.getReal([vr["spool_position"]])[0])
        return np.array(ts), np.array(xs)

    def stop(self):
        self.slave.terminate()
        self.slave.freeInstance()


def main(phsv, work):
    work.mkdir(parents=True, exist_ok=True)
    check = Checks()
    failures = check.failures

    fmu = export(phsv, work, "valve", [])
    # The scale: the 30 V step's steady state.
    _, x_long = native(phsv, work, "scale", 0.1, [])
    scale = abs(x_long[-1])
    worst = (0.0, "")

    def compare(name, valve, steps, sets=()):
        nonlocal worst
        duration = float(np.sum(steps))
        tn, xn = native(phsv, work, name, duration, list(sets))
        tf, xf = valve.run(steps)
        # At the communication points, the native record (10 us apart, smooth on that
        # scale) interpolated there.
        err = np.max(np.abs(xf - np.interp(tf, tn, xn)))
        rel = err / scale
        if rel > worst[0]:
            worst = (rel, name)
        check(name, rel <= TOLERANCE,
              f"{len(steps)} steps to t = {duration:.4g} s, largest |x_s - native| {err:.3e} m = {rel:.2e} of the 30 V stroke {scale:.4e} m (limit {TOLERANCE:g})")

    valve = Valve(fmu).start()
    for h in [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1]:
        duration = min(max(0.05, 10 * h), MAX_STEPS * h)
        n = round(duration / h)
        valve.stop()
        valve.start()
        compare(f"step-h{h:g}", valve, [h] * n)
    rng = random.Random(7)
    steps, total = [], 0.0
    while total < 0.05:
        h = math.exp(rng.uniform(math.log(1e-6), math.log(1e-2)))
        steps.append(h)
        total += h
    valve.stop()
    valve.start()
    compare("variable-steps", valve, steps)
    valve.stop()

    # A long delay: 0.2 s held in the history at 10 us steps.
    long = Valve(export(phsv, work, "valve-delay", ["drive.delay=0.2"]), "delay").start()
    compare("delay-0.2s-h1e-5", long, [1e-5] * 25_000, ["drive.delay=0.2"])
    long.stop()

    # Reset and a fresh instance repeat a run bit for bit.
    valve = Valve(fmu).start()
    steps = [1e-4] * 200
    _, first = valve.run(steps)
    valve.slave.reset()
    valve.init()
    _, again = valve.run(steps)
    valve.stop()
    valve.start()
    _, fresh = valve.run(steps)
    valve.stop()
    check("fmi2Reset repeats the run", np.array_equal(first, again),
          f"largest difference {np.max(np.abs(first - again)):.1e} m over {len(steps)} steps")
    check("a new instance repeats the run", np.array_equal(first, fresh),
          f"largest difference {np.max(np.abs(first - fresh)):.1e} m")

    # Out-of-range inputs in a child process whose stderr is read.
    child = subprocess.run([sys.executable, __file__, "--bad", str(fmu)], capture_output=True,
                           text=True)
    print(child.stdout, end="")
    check("out-of-range inputs refused", child.returncode == 0,
          f"child exit {child.returncode}")
    leaked = [l for l in child.stderr.splitlines() if "panic" in l or "backtrace" in l.lower()
              or "RUST_" in l]
    check("nothing of the FMU on the host's stderr", not leaked,
          f"{len(child.stderr.splitlines())} stderr lines, panic/backtrace lines: {leaked[:3]}")

    print(f"worst difference from phsv simulate over the sweep: {worst[0]:.2e} of the stroke ({worst[1]})")
    print(f"{len(failures)} failed")
    return 1 if failures else 0


def bad_inputs(fmu):
    """Each call must raise (fmi2Error) and leave the instance usable."""
    valve = Valve(Path(fmu), "bad").start()
    s, vr = valve.slave, valve.vr
    refused = 0
    cases = [
        ("demand 1e6 V", lambda: s.setReal([vr["demand_voltage"]], [1e6])),
        ("demand NaN", lambda: s.setReal([vr["demand_voltage"]], [float("nan")])),
        ("demand inf", lambda: s.setReal([vr["demand_voltage"]], [float("inf")])),
        ("load pressure 1e12 Pa", lambda: s.setReal([vr["load_pressure_b"]], [1e12])),
        ("load pressure -1 Pa", lambda: s.setReal([vr["load_pressure_a"]], [-1.0])),
        ("step size 0", lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.0)),
        ("step size -1e-3", lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=-1e-3)),
        ("step size NaN", lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=float("nan"))),
        ("step size inf", lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=float("inf"))),
        ("step from the wrong time", lambda: s.doStep(currentCommunicationPoint=1.0, communicationStepSize=1e-3)),
    ]
    for name, call in cases:
        try:
            call()
            print(f"FAIL {name}: accepted")
        except Exception as e:
            refused += 1
            print(f"ok   {name}: refused ({type(e).__name__})")
    # Still usable: a step at the current time with an in-range demand.
    s.setReal([vr["demand_voltage"]], [AMPLITUDE])
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-2)
    x = s.getReal([vr["spool_position"]])[0]
    usable = math.isfinite(x)
    print(f"{'ok  ' if usable else 'FAIL'} usable after the refusals: spool at {x:.3e} m after 10 ms")
    valve.stop()
    return 0 if refused == len(cases) and usable else 1


if __name__ == "__main__":
    if sys.argv[1] == "--bad":
        sys.exit(bad_inputs(sys.argv[2]))
    sys.exit(main(sys.argv[1], Path(sys.argv[2])))
