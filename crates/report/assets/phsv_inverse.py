#!/usr/bin/env python3
"""Feed-forward compensator of a hysteresis model fitted by ``phsv fit --inverse``.

Reads ``inverse.json`` (the fitted model and the input range it was fitted on) and turns
a desired output trajectory into the demand for the actuator, sample by sample: at each
sample the input is solved from the desired output by bisection on the model's own step
over the fitted input range, then the model's memory is advanced with it (the rule of
``phsv_fit::inverse``; desired outputs out of reach get the nearer end of the range).
Plain Python 3, no dependencies.

    python3 phsv_inverse.py inverse.json desired.csv --output-column y [--time-column t]

prints ``t_s,demand,model_output`` (CSV). As a module: ``Compensator(json.load(f))``
and ``.demand(t, desired)``.
"""
import argparse
import csv
import json
import math
import sys

BISECTIONS = 60


def signum(x):
    """Rust's f64::signum: +0 -> 1, -0 -> -1."""
    return math.copysign(1.0, x)


def lag_step(tau, h, x, u0, u1):
    """First-order lag over h for an input linear from u0 to u1 (phsv_fit::dynamics)."""
    if tau <= 0.0:
        return u1
    r = h / tau
    a = math.exp(-r)
    g = 1.0 - 0.5 * r if r < 1e-8 else (1.0 - a) / r
    return a * x + (1.0 - a) * u0 + (u1 - u0) * (1.0 - g)


class Basis:
    def __init__(self, spec):
        ((kind, p),) = spec.items()
        self.kind = kind
        self.p = p
        if kind == "PrandtlIshlinskii":
            self.columns = len(p["thresholds"]) + max(p["degree"] - 1, 0) + 1
        elif kind == "Preisach":
            k = p["levels"]
            self.columns = k * (k + 1) // 2 + 2
            self.nf = k * p["sub"]
            self.h = (p["upper"] - p["lower"]) / self.nf
        else:
            raise ValueError(f"unknown operator basis {kind}")

    def envelope(self, v):
        """The generalised model's input envelope (phsv_fit::operators)."""
        p = self.p
        a = p.get("envelope")
        if a is None:
            return v
        c, s = p["centre"], p["scale"]
        x = (v - c) / s
        if x > 1.0:
            return c + s + a * s + (1.0 + 2.0 * a) * (v - c - s)
        if x < -1.0:
            return c - s + a * s + (1.0 - 2.0 * a) * (v - c + s)
        return v + a * s * x * x

    def start(self, v0):
        if self.kind == "PrandtlIshlinskii":
            return [self.envelope(v0)] * len(self.p["thresholds"])
        lo, h, nf = self.p["lower"], self.h, self.nf
        up = []
        for a in range(nf):
            aa = lo + (a + 0.5) * h
            bmax = (2.0 * v0 - aa - lo) / h - 0.5
            up.append(0 if bmax <= 0.0 else min(math.ceil(bmax), a + 1))
        return up

    def step(self, state, v, row):
        """Advance state (a list, in place) to input v; fill row."""
        p = self.p
        if self.kind == "PrandtlIshlinskii":
            th = p["thresholds"]
            g = self.envelope(v)
            for i, r in enumerate(th):
                state[i] = max(g - r, min(g + r, state[i]))
                row[i] = state[i]
            s = (v - p["centre"]) / p["scale"]
            q = s
            n = len(th)
            for j in range(2, p["degree"] + 1):
                q *= s
                row[n + j - 2] = q
            row[-1] = 1.0
            return
        lo, h, nf, k, sub = p["lower"], self.h, self.nf, p["levels"], p["sub"]
        x = (v - lo) / h - 0.5
        if x >= 0.0:
            amax = min(math.floor(x), nf - 1)
            for a in range(amax + 1):
                state[a] = a + 1
        bmin = 0 if x < 0.0 else math.ceil(x)
        if bmin < nf:
            for a in range(bmin, nf):
                state[a] = min(state[a], bmin)
        cells = k * (k + 1) // 2
        for c in range(cells):
            row[c] = 0.0
        for a, u in enumerate(state):
            ci = a // sub
            base = ci * (ci + 1) // 2
            for cj in range(ci + 1):
                b0 = cj * sub
                b1 = min((cj + 1) * sub, a + 1)
                if b1 <= b0:
                    continue
                n_up = min(max(u, b0), b1) - b0
                row[base + cj] += 2.0 * n_up - (b1 - b0)
        for ci in range(k):
            for cj in range(ci + 1):
                count = sub * (sub + 1) // 2 if ci == cj else sub * sub
                row[ci * (ci + 1) // 2 + cj] /= count
        c = h * sub
        lower, upper = lo, lo + h * nf
        if v > upper:
            top = (k - 1) * k // 2
            for cj in range(k):
                row[top + cj] += (4.0 if cj == k - 1 else 2.0) / c * (v - upper)
        elif v < lower:
            for ci in range(k):
                row[ci * (ci + 1) // 2] -= (4.0 if ci == 0 else 2.0) / c * (lower - v)
        row[cells] = v
        row[cells + 1] = 1.0


class Operators:
    """phsv_fit::weights::WeightedOperators stepped as RowStepper does."""

    def __init__(self, spec, v0):
        self.basis = Basis(spec["basis"])
        self.creep_tau = spec["creep"]
        self.tau = spec["tau"]
        self.w = spec["weights"]
        mb = self.basis.columns
        m = mb + len(self.creep_tau)
        self.state = self.basis.start(v0)
        self.braw = [0.0] * mb
        self.prev = [0.0] * m
        self.out = [0.0] * m
        self.creep = [v0] * len(self.creep_tau)
        self.last = None

    def copy(self):
        c = object.__new__(Operators)
        c.__dict__ = dict(self.__dict__)
        for k in ("state", "prev", "out", "creep"):
            c.__dict__[k] = list(self.__dict__[k])
        c.braw = [0.0] * len(self.braw)
        return c

    def step(self, t, v):
        mb = len(self.braw)
        self.basis.step(self.state, v, self.braw)
        if self.last is not None:
            h = t - self.last[0]
            self.creep = [lag_step(tc, h, c, self.last[1], v) for c, tc in zip(self.creep, self.creep_tau)]
        raw = self.braw[: mb - 1] + self.creep + [self.braw[mb - 1]]
        if self.tau is not None and self.last is not None:
            h = t - self.last[0]
            out = [lag_step(self.tau, h, o, p, r) for o, p, r in zip(self.out[:-1], self.prev[:-1], raw[:-1])]
            out.append(raw[-1])
            self.out = out
        else:
            self.out = list(raw)
        self.prev = raw
        self.last = (t, v)
        return sum(a * w for a, w in zip(self.out, self.w))


class Thesis:
    """The thesis's quasi-static Bouc-Wen (Eq 64), y = d_v V - n + y0, stepped exactly."""

    def __init__(self, p, v0):
        self.p = p
        self.n = 0.0
        self.last = None

    def copy(self):
        c = Thesis(self.p, 0.0)
        c.n, c.last = self.n, self.last
        return c

    def _advance(self, n, v0, v1):
        p = self.p
        dv = v1 - v0
        s = signum(dv)
        for _ in range(3):
            if dv == 0.0:
                break
            a = p["alpha"] * p["d_v"]
            sn = 1.0 if n > 0.0 else (-1.0 if n < 0.0 else signum(a * s))
            b = p["beta"] * signum(s) + p["gamma"] * sn
            if abs(b) < 1e-300:
                n1 = n + a * dv
            else:
                n1 = a / b + (n - a / b) * math.exp(-b * dv)
            if n != 0.0 and signum(n1) != signum(n):
                if abs(b) < 1e-300:
                    d = -n / a
                else:
                    try:
                        d = math.log((n - a / b) / (-a / b)) / b
                    except (ValueError, ZeroDivisionError):
                        d = math.nan
                if math.isfinite(d) and abs(d) < abs(dv) and d * dv > 0.0:
                    n = 0.0
                    dv -= d
                    continue
            return n1
        return n

    def step(self, t, v):
        if self.last is not None:
            self.n = self._advance(self.n, self.last, v)
        self.last = v
        p = self.p
        return p["d_v"] * v - self.n + p["offset"]


def _model(fitted, v0):
    ((kind, spec),) = fitted.items()
    if kind == "Operators":
        return Operators(spec, v0)
    if kind == "Thesis":
        return Thesis(spec, v0)
    raise ValueError(f"unknown model {kind}")


def _solve(f, target, lo, hi):
    ylo, yhi = f(lo), f(hi)
    rising = yhi >= ylo
    ymin, ymax = (ylo, yhi) if rising else (yhi, ylo)
    if target <= ymin or target >= ymax:
        at_lo = (target <= ymin) == rising
        tol = 1e-12 * max(ymax - ymin, abs(target))
        outside = target < ymin - tol or target > ymax + tol
        return (lo, ylo, outside) if at_lo else (hi, yhi, outside)
    a, b, ya, yb = lo, hi, ylo, yhi
    for _ in range(BISECTIONS):
        m = 0.5 * (a + b)
        if m <= a or m >= b:
            break
        ym = f(m)
        if (ym < target) == rising:
            a, ya = m, ym
        else:
            b, yb = m, ym
    return (a, ya, False) if abs(ya - target) <= abs(yb - target) else (b, yb, False)


class Compensator:
    def __init__(self, inverse_json):
        self.fitted = inverse_json["fitted"]
        self.lo, self.hi = inverse_json["input_range"]

    def demand(self, t, desired):
        """Returns (demand, model output, saturated samples)."""
        if len(t) != len(desired) or len(t) < 2:
            raise ValueError("t and desired must have the same length, at least 2")
        first = lambda v: _model(self.fitted, v).step(t[0], v)
        v0, y0, sat = _solve(first, desired[0], self.lo, self.hi)
        saturated = int(sat)
        m = _model(self.fitted, v0)
        m.step(t[0], v0)
        demand, achieved = [v0], [y0]
        for k in range(1, len(t)):
            tk = t[k]
            v, _, sat = _solve(lambda v: m.copy().step(tk, v), desired[k], self.lo, self.hi)
            saturated += int(sat)
            achieved.append(m.step(tk, v))
            demand.append(v)
        return demand, achieved, saturated


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("inverse_json")
    ap.add_argument("desired_csv")
    ap.add_argument("--output-column", required=True, help="column of the desired output")
    ap.add_argument("--time-column", help="time column, s (else --sample-rate)")
    ap.add_argument("--sample-rate", type=float, help="Hz, when there is no time column")
    a = ap.parse_args()
    with open(a.inverse_json) as f:
        comp = Compensator(json.load(f))
    with open(a.desired_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or a.output_column not in rows[0]:
        sys.exit(f"{a.desired_csv}: no column {a.output_column!r}")
    y = [float(r[a.output_column]) for r in rows]
    if a.time_column:
        t = [float(r[a.time_column]) for r in rows]
    elif a.sample_rate:
        t = [k / a.sample_rate for k in range(len(y))]
    else:
        sys.exit("give --time-column or --sample-rate")
    d, m, sat = comp.demand(t, y)
    w = csv.writer(sys.stdout)
    w.writerow(["t_s", "demand", "model_output"])
    for row in zip(t, d, m):
        w.writerow([repr(x) for x in row])
    if sat:
        print(f"{sat} samples out of the model's reach: demand held at the input range's end", file=sys.stderr)


if __name__ == "__main__":
    main()
