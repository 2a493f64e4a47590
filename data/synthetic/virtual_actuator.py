"""A virtual piezo actuator, driven by nested rising triangles at three frequencies.

Writes ``triangles-20hz.csv``, ``triangles-40hz.csv`` and ``triangles-100hz.csv``
(columns ``t_s, voltage_V, displacement_um``, 10 kHz) beside this script: a fit file and
two validation files at higher rates for ``phsv fit`` (docs/commands.md, "Fitting a
measured hysteresis loop"). The data are synthetic and made by this script alone
(numpy, a fixed seed): no measurement and none of phsv's model classes.

The actuator, in the order the signal passes:

* the amplifier, a first-order lag of 0.2 ms (a 0.8 kHz bandwidth);
* a continuous Preisach density of hysterons over the normalised drive (the classical
  picture of ferroelectric domain switching; 160 x 160 relays, density Gaussian in the
  coercive and interaction coordinates, skewed towards high drive), plus a reversible
  quadratic (electrostriction);
* logarithmic-type creep: three first-order lags (20 ms, 0.2 s, 2 s) of the quasi-static
  displacement, 3 %, 2 % and 1.5 %;
* the stack's first mode, 3 kHz, damping ratio 0.25;
* sensor noise, 0.1 % of the stroke (white, seeded).

Loops close at 0 V (every hysteron switches down there), as a unipolar-driven stack's do.
"""
import numpy as np
from pathlib import Path

FS = 10_000.0
N_RELAY = 160


def triangles(f, levels=8, reps=5, top=100.0):
    per = int(round(FS / f))
    ph = np.arange(per) / per
    tri = np.where(ph < 0.5, 2 * ph, 2 - 2 * ph)
    v = np.concatenate([top * (lvl / levels) * tri for lvl in range(1, levels + 1) for _ in range(reps)])
    return np.arange(len(v)) / FS, v


def density():
    g = (np.arange(N_RELAY) + 0.5) / N_RELAY
    a, b = np.meshgrid(g, g, indexing="ij")  # up threshold a, down threshold b
    valid = b <= a
    hc = 0.5 * (a - b)  # coercive half-width
    hu = 0.5 * (a + b)  # interaction (centre)
    mu = np.exp(-((hc - 0.08) ** 2) / (2 * 0.07**2)) * np.exp(-((hu - 0.6) ** 2) / (2 * 0.3**2))
    mu *= valid
    return a, b, mu / mu.sum()


def actuator(t, v, seed):
    rng = np.random.default_rng(seed)
    a, b, mu = density()
    up = np.zeros_like(mu, dtype=bool)
    h = 1.0 / FS
    sub = 10
    hs = h / sub
    x = v[0]
    wn, zeta = 2 * np.pi * 3000.0, 0.25
    tc = np.array([0.02, 0.2, 2.0])
    cw = np.array([0.03, 0.02, 0.015])
    c = np.zeros(3)
    ym = yd = 0.0
    out = np.empty_like(v)
    vp = v[0]
    for k in range(len(v)):
        xs = x + (v[k] - x) * (1 - np.exp(-h / 2e-4))
        xn = xs / 100.0
        up |= a <= xn
        up &= ~(b >= xn)
        hyst = (mu * np.where(up, 1.0, -1.0)).sum()
        qs = 8.0 * xn + 1.2 * xn**2 + 3.0 * (hyst + 1.0)  # um
        for _ in range(sub):
            c += hs * (qs - c) / tc
            target = qs + (cw * c).sum()
            acc = wn * wn * (target - ym) - 2 * zeta * wn * yd
            yd += hs * acc
            ym += hs * yd
        x = xs
        vp = v[k]
        out[k] = ym
    stroke = out.max() - out.min()
    return out + rng.normal(0.0, 1e-3 * stroke, len(out))


def main():
    here = Path(__file__).resolve().parent
    for f, reps, seed in [(20, 5, 1), (40, 5, 2), (100, 5, 3)]:
        t, v = triangles(f, reps=reps)
        y = actuator(t, v, seed)
        np.savetxt(
            here / f"triangles-{f}hz.csv",
            np.c_[t, v, y],
            delimiter=",",
            header="t_s,voltage_V,displacement_um",
            comments="",
            fmt=["%.4f", "%.6f", "%.6f"],
        )


if __name__ == "__main__":
    main()
