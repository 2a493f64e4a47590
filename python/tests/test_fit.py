"""`phsv.fit`: the CLI's fit from Python, and a round trip through the valve model."""

import numpy as np
import pytest

import phsv

YAN9A = ("t_s_assumed_200Hz", "control_input_V", "cap_sensor_displacement_um_offset")


def load_yan9a(repo, name):
    path = repo / "data" / "measured" / "yan9a" / name
    d = np.genfromtxt(path, delimiter=",", names=True)
    return path, d[YAN9A[0]], d[YAN9A[1]], d[YAN9A[2]]


def cli_fit(cli, path, *extra):
    return cli(
        "fit", path, "--input-column", YAN9A[1], "--output-column", YAN9A[2], "--time-column", YAN9A[0],
        *extra, "--json",
    )


def assert_same_fit(r, j):
    assert r["model"] == j["model"]
    assert r["parameters"] == j["parameters"]
    assert r["standard_errors"] == j["standard_errors"]
    assert r["correlation"].tolist() == j["correlation"]
    assert r["combinations"] == j["combinations"]
    for k in ["rms", "nrmse", "relative_rms", "samples", "cost", "iterations", "evaluations", "at_bounds", "warnings", "fitted_max_input"]:
        assert r[k] == j[k], k
    assert r["preprocessing"] == j["preprocessing"]["steps"]


def test_fit_of_a_measured_loop_is_phsv_fit(repo, cli):
    path, t, u, y = load_yan9a(repo, "Model_Vi_Do.csv")
    vpath, vt, vu, vy = load_yan9a(repo, "Test_Vi_Do_Di.csv")
    # The CLI's defaults (the output mean kept), the thesis form.
    r = phsv.fit(t, u, y, model="thesis", validate=(vt, vu, vy))
    j = cli_fit(cli, path, "--validate", vpath, "--model", "thesis")
    assert r["model"] == "thesis"
    assert_same_fit(r, j)
    assert r["validation"]["rms"] == j["validation"][0]["rms"]
    # The arrays are the data as fitted and the model's output.
    assert r["fitted"].shape == r["y"].shape == t.shape and r["fitted"].dtype == np.float64
    assert np.sqrt(np.mean((r["fitted"] - r["y"]) ** 2)) == pytest.approx(r["rms"], rel=1e-9)
    assert np.array_equal(r["y"], y)
    # --remove-mean is remove_mean=True, with the same numbers.
    rm = phsv.fit(t, u, y, model="thesis", remove_mean=True)
    jm = cli_fit(cli, path, "--model", "thesis", "--remove-mean")
    assert_same_fit(rm, jm)
    assert rm["y"].mean() == pytest.approx(0.0, abs=1e-9 * np.ptp(y))
    # The overrides a valve parameter set takes (alpha, beta, gamma of Eq 64), with the
    # input range they were fitted on.
    h = r["hysteresis"]
    assert h["hysteresis.model"] == "bouc-wen"
    assert h["hysteresis.fitted_max_input_v"] == pytest.approx(np.abs(u).max())
    p = phsv.Params().update(h)
    assert p["hysteresis.alpha"] == r["parameters"]["alpha"]


@pytest.mark.parametrize("model", ["prandtl-ishlinskii", "auto"])
def test_every_cli_model_fits_the_same_from_python(repo, cli, model):
    # Issue 32 item 5: Python refused prandtl-ishlinskii; every phsv fit model is the
    # CLI's fit of the same samples, and the default is the CLI's (auto).
    path, t, u, y = load_yan9a(repo, "Model_Vi_Do.csv")
    r = phsv.fit(t, u, y) if model == "auto" else phsv.fit(t, u, y, model=model)
    j = cli_fit(cli, path) if model == "auto" else cli_fit(cli, path, "--model", model)
    assert_same_fit(r, j)
    if model == "auto":
        assert r["selection"]["chosen"] == j["selection"]["chosen"]
        timeless = lambda scores: [{k: v for k, v in sc.items() if k != "seconds"} for sc in scores]
        assert timeless(r["selection"]["scores"]) == timeless(j["selection"]["scores"])


def test_round_trip_params_simulate_fit():
    # A valve with known Bouc-Wen hysteresis (Eq 64) is simulated under a slow sine; the
    # thesis form (Eqs 64-65, y = d_v V - n) is then fitted to the demand the model saw
    # and the hysteresis state it integrated, and must give the parameters back. Eq 64 is
    # rate independent, so the quasi-static form is exact for n; the valve's integrator
    # and the fitter's exact segments differ only at the reversals, by an amount that
    # halves with the sample spacing (at 5 kHz: gamma, the least determined, 0.26 % off),
    # well inside the 1 % allowed.
    truth = {"d_v": 6e-6, "alpha": 0.3, "beta": 0.02, "gamma": 0.01}
    p = phsv.Params().update({"hysteresis": {"model": "bouc-wen", **truth}})
    t = np.linspace(0.0, 4.0, 20001)
    v = 30.0 * np.sin(2 * np.pi * 0.5 * t)
    sim = phsv.simulate(p, t, v)
    y = truth["d_v"] * sim["v"] - sim["n"]
    assert np.ptp(sim["n"]) > 0.05 * np.ptp(y)  # the loop is open: there is hysteresis
    r = phsv.fit(sim["t"], sim["v"], y, model="thesis")
    for k, want in truth.items():
        assert r["parameters"][k] == pytest.approx(want, rel=0.01), k
    assert r["nrmse"] < 1e-3


def test_fit_models_and_errors():
    names = [m[0] for m in phsv.fit_models()]
    assert names == ["auto", "thesis", "prandtl-ishlinskii", "preisach", "rate-dependent", "creep", "generalised-pi", "general"]
    t = np.linspace(0.0, 1.0, 50)
    u = np.sin(2 * np.pi * t)
    with pytest.raises(ValueError, match=r'model = "bouc": allowed models are auto, thesis, prandtl-ishlinskii'):
        phsv.fit(t, u, u, model="bouc")
    with pytest.raises(ValueError, match=r"input column `u` is constant"):
        phsv.fit(t, np.ones_like(t), u)
    with pytest.raises(ValueError, match=r"columns differ in length"):
        phsv.fit(t, u, u[:-1])
    with pytest.raises(ValueError, match=r"time is not strictly increasing at sample 1"):
        phsv.fit(np.zeros_like(t), u, u)
    with pytest.raises(ValueError, match=r"column `y` sample 3 is NaN"):
        y = u.copy()
        y[3] = np.nan
        phsv.fit(t, u, y)


def test_compensator_is_phsv_fit_inverse(repo, cli, tmp_path):
    """fit(..., inverse=True) is `phsv fit --inverse` (its checks field by field);
    phsv.compensate on its compensator gives the same demand; and the plain-Python
    evaluator the CLI writes beside inverse.json gives the same demand, for each model
    family's stepping (thesis form, Prandtl-Ishlinskii with creep, Preisach, the lag, the
    generalised envelope)."""
    import csv
    import json
    import subprocess
    import sys

    path, t, u, y = load_yan9a(repo, "Model_Vi_Do.csv")
    vpath, vt, vu, vy = load_yan9a(repo, "Test_Vi_Do_Di.csv")
    r = phsv.fit(t, u, y, model="thesis", validate=(vt, vu, vy), inverse=True)
    j = cli_fit(cli, path, "--validate", vpath, "--model", "thesis", "--inverse")
    inv = r["inverse"]
    assert inv["on"] == "validation" and j["inverse"]["on"] == "validation"
    for k in ["demand_rms", "demand_nrmse", "tracking_nrmse", "tracking_max_fraction", "saturated", "samples"]:
        assert inv["checks"][0][k] == j["inverse"]["checks"][0][k], k
    assert list(inv["input_range"]) == j["inverse"]["input_range"]
    c = phsv.compensate(inv, vt, vy)
    assert np.array_equal(c["demand"], inv["demand"])
    assert np.array_equal(c["model_output"], inv["model_output"])
    # The demand is the voltage that produced the measured displacement, to 2 % of the
    # input range (seen 1.5 %).
    assert np.sqrt(np.mean((c["demand"] - vu) ** 2)) / np.ptp(vu) < 0.02
    with pytest.raises(ValueError, match="input_range"):
        phsv.compensate({"fitted": inv["fitted"]}, vt, vy)
    # The evaluator on a short desired trajectory (the first 300 samples).
    desired = tmp_path / "desired.csv"
    with open(desired, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "y"])
        for a, b in zip(vt[:300], vy[:300]):
            w.writerow([repr(float(a)), repr(float(b))])
    for model in ["thesis", "creep", "preisach", "rate-dependent", "generalised-pi"]:
        jm = cli_fit(cli, path, "--model", model, "--inverse")
        files = {pathlib_name(p): p for p in jm["inverse"]["files"]}
        spec = json.load(open(files["inverse.json"]))
        out = subprocess.run(
            [sys.executable, files["phsv_inverse.py"], files["inverse.json"], str(desired),
             "--output-column", "y", "--time-column", "t"],
            capture_output=True, text=True, check=True,
        ).stdout.splitlines()
        rows = list(csv.DictReader(out))
        py = np.array([float(x["demand"]) for x in rows])
        rs = phsv.compensate(spec, vt[:300], vy[:300])["demand"]
        assert np.array_equal(py, rs), model


def pathlib_name(p):
    import pathlib

    return pathlib.Path(p).name
