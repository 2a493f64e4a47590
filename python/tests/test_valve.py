"""The valve from Python: stiffness, simulate, step, bode, linear — against the CLI
(the same numbers, exactly) and against the thesis (with the source and tolerance)."""

import threading
import time

import numpy as np
import pytest

import phsv

STATES = ["x_d", "v_d", "x_s", "v_s", "p_pa", "p_pb", "n"]


def test_stiffness_is_phsv_stiffness_json(cli):
    for preset in ["mark1", "mark1-table3-1"]:
        j = cli("stiffness", "--preset", preset, "--json")
        j.pop("figure")
        j.pop("data")  # the figure's data files (CSV, HDF5) beside it
        assert phsv.stiffness(preset) == j


def test_stiffness_reproduces_table_3_2():
    # Table 3-2's analytic column with the printed L_d = 6 mm (preset mark1-table3-1):
    # k1*30 V = 0.177 mm, k2 = 0.142 mm/N, k3 = 0.284 mm/N, n1*30 V = 0.368 mm,
    # n2 = 0.282 mm/N, n3 = 0.947 mm/N. The table prints three digits, and its k3 breaks
    # the reciprocity k3 = n2 by 0.7 % (THESIS-NOTES): 1 % covers both.
    a = phsv.stiffness("mark1-table3-1")["analytic"]
    thesis = {"k1": 0.177e-3 / 30, "k2": 0.142e-3, "k3": 0.284e-3, "n1": 0.368e-3 / 30, "n2": 0.282e-3, "n3": 0.947e-3}
    for k, v in thesis.items():
        assert a[k] == pytest.approx(v, rel=0.01), k
    # Maxwell-Betti reciprocity: k3 = n2 (the analytic Eqs 32-45 keep it exactly).
    assert a["k3"] == pytest.approx(a["n2"], rel=1e-12)


def ramp_to(volts, t_end, fs=20_000.0, rise=1e-4):
    t = np.linspace(0.0, t_end, int(round(t_end * fs)) + 1)
    v = volts * np.clip(t / rise, 0.0, 1.0)
    return t, v


def test_simulate_returns_float64_arrays_of_every_state():
    t, v = ramp_to(30.0, 0.01)
    r = phsv.simulate(None, t, v)
    assert set(r) == {"t", "v", *STATES, "solver"}
    for k in ["t", "v", *STATES]:
        assert isinstance(r[k], np.ndarray) and r[k].dtype == np.float64 and r[k].shape == t.shape, k
    np.testing.assert_array_equal(r["t"], t)
    assert set(r["solver"]) == {
        "steps", "error_test_failures", "newton_iterations", "jacobian_setups", "rhs_evaluations", "jacobian_evaluations",
    }
    assert r["solver"]["steps"] > 0


def test_simulate_applies_the_amplifier_delay():
    # The model sees V(t - tau) with tau = 2 ms (section 3.5): the recorded demand is the
    # input shifted by the delay, and the valve does not move before it arrives.
    t, v = ramp_to(30.0, 0.01, rise=2e-3)
    r = phsv.simulate(None, t, v)
    tau = phsv.Params()["drive.delay"]
    np.testing.assert_allclose(r["v"], np.interp(t - tau, t, v, left=0.0), rtol=0, atol=1e-9)
    assert np.all(r["x_s"][t < tau] == 0.0)


def test_simulate_steady_state_is_the_step_response_and_the_thesis_stroke():
    # A ramp to 30 V in 0.1 ms, like the step's raised cosine: after 50 ms the spool has
    # settled where phsv.step says (the input shapes differ only during the first 0.1 ms)
    # and at the thesis's 0.2 mm steady stroke at 30 V (section 3.6, Fig 3.20; the
    # re-derivation gives 0.200 mm). 1 %: the thesis quotes one significant digit.
    t, v = ramp_to(30.0, 0.05)
    r = phsv.simulate(None, t, v)
    s = phsv.step(None, amplitude=30.0, duration=0.05)
    tail = r["x_s"][-len(t) // 20 :].mean()
    assert tail == pytest.approx(s["steady_state"], rel=1e-4)
    assert tail == pytest.approx(0.2e-3, rel=0.01)


def test_simulate_accepts_lists_ints_and_output_times():
    r = phsv.simulate("mark1", [0, 1e-3, 2e-2], [0, 30, 30], t_out=[0.0, 0.01, 0.02])
    assert r["t"].tolist() == [0.0, 0.01, 0.02]
    assert r["x_s"].shape == (3,)


def test_simulate_initial_state():
    t, v = ramp_to(0.0, 1e-3)
    x0 = phsv.simulate(None, t, v)  # null state throughout
    r = phsv.simulate(None, t, v, initial=[x0[k][-1] for k in STATES])
    for k in STATES:
        np.testing.assert_allclose(r[k], x0[k][-1], rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match="initial.*7 states"):
        phsv.simulate(None, t, v, initial=[0.0, 0.0])


@pytest.mark.parametrize(
    "t, v, kw, pattern",
    [
        ([[0.0, 1.0]], [[0.0, 1.0]], {}, r"`t` must be one-dimensional"),
        ([0.0, 1.0, 2.0], [0.0, 1.0], {}, r"same length"),
        ([0.0, 1.0, 1.0], [0.0, 1.0, 2.0], {}, r"not strictly increasing at sample 2"),
        ([0.0, 1.0], [0.0, np.nan], {}, r"sample 1 .* not finite"),
        ([0.0, 1.0], [0.0, 1.0], {"t_out": [-1.0, 0.5]}, r"`t_out`\[0\] = -1"),
        ([0.0, 1.0], [0.0, 1.0], {"max_steps": 0}, r"max_steps"),
        (["a", "b"], [0.0, 1.0], {}, r"`t` is not a float array"),
    ],
)
def test_simulate_bad_input_raises_value_error(t, v, kw, pattern):
    with pytest.raises(ValueError, match=pattern):
        phsv.simulate(None, t, v, **kw)


def test_simulate_gives_up_with_a_solver_error():
    t, v = ramp_to(30.0, 0.01)
    with pytest.raises(phsv.SolverError, match=r"solver failed at t = .* s, state"):
        phsv.simulate(None, t, v, max_steps=3)
    assert issubclass(phsv.SolverError, RuntimeError)


def test_simulate_as_a_data_frame():
    pd = pytest.importorskip("pandas")
    t, v = ramp_to(30.0, 0.005)
    df = phsv.simulate(None, t, v, frame=True)
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["v", *STATES]
    assert df.index.name == "t"
    np.testing.assert_array_equal(df.index.to_numpy(), t)
    assert df.attrs["units"]["p_pa"] == "Pa"
    assert df.attrs["solver"]["steps"] > 0


def test_step_contract_and_cli(cli):
    s = phsv.step(phsv.Params(), amplitude=30.0)
    assert {"t", "x_s", "steady_state"} <= set(s)
    assert s["t"].dtype == np.float64 and s["t"].shape == s["x_s"].shape == s["x_d"].shape
    assert s["t"][-1] == pytest.approx(0.05)
    j = cli("step", "--amplitude", 30, "--json")
    for k in ["steady_state", "time_constant", "overshoot_percent", "delay", "amplitude"]:
        assert s[k] == j[k], k
    assert s["rise"] == j["rise_s"] == 1e-4
    # The ramp is a documented, settable parameter (issue 32 item 4): a true step.
    s0 = phsv.step(phsv.Params(), amplitude=30.0, rise=0.0)
    j0 = cli("step", "--amplitude", 30, "--rise", 0, "--json")
    assert s0["time_constant"] == j0["time_constant"] and j0["rise_s"] == 0.0
    assert s0["time_constant"] < s["time_constant"]
    with pytest.raises(ValueError, match="duration"):
        phsv.step(None, duration=1e6)
    with pytest.raises(ValueError, match="step rise -1 s"):
        phsv.step(None, rise=-1.0)


def test_bode_contract_is_phsv_bode_json(cli):
    p = phsv.Params.preset("mark2").set("operating.supply_pressure", 100e5)
    b = phsv.bode(p, amplitude=30.0, points=30)
    j = cli("bode", "--preset", "mark2", "--set", "operating.supply_pressure=100e5", "--amplitude", 30, "--points", 30, "--json")
    assert b["bandwidth_3db_hz"] == j["bandwidth_3db_hz"]
    assert b["phase_90_hz"] == j["phase_90_hz"]
    assert b["low_frequency_gain"] == j["low_frequency_gain"]
    assert b["supply_pressure"] == j["supply_pressure"] == 100e5
    for k in ["frequency_hz", "magnitude", "phase_deg"]:
        assert b[k].dtype == np.float64 and b[k].shape == (30,)
        assert b[k].tolist() == [pt[k] for pt in j["points"]], k


def test_bode_chirp_is_phsv_bode_chirp(cli):
    b = phsv.bode("mark1", amplitude=3.0, method="chirp")
    j = cli("bode", "--amplitude", 3, "--method", "chirp", "--json")
    assert b["method"] == j["method"] == "chirp"
    assert b["bandwidth_3db_hz"] == j["bandwidth_3db_hz"]
    assert b["magnitude"].tolist() == [pt["magnitude"] for pt in j["points"]]


def test_bode_reproduces_fig_3_18_at_140_bar():
    # Fig 3.18 / Table 6-1, 30 V at 140 bar: -3 dB at 40 Hz and -90 deg (with the 2 ms
    # delay) at 50 Hz; the re-derivation gives 39.2 and 50.2 Hz (THESIS-NOTES). 3 %
    # covers reading the thesis's figure to the hertz.
    b = phsv.bode(None, amplitude=30.0, points=30)
    assert b["bandwidth_3db_hz"] == pytest.approx(40.0, rel=0.03)
    assert b["phase_90_hz"] == pytest.approx(50.0, rel=0.03)


def test_bode_bad_arguments():
    with pytest.raises(ValueError, match=r"unknown method `sweep` \(allowed: stepped, chirp\)"):
        phsv.bode(None, method="sweep")
    with pytest.raises(ValueError, match="points"):
        phsv.bode(None, points=10**6)


def test_long_calls_release_the_gil():
    # While bode runs in a thread, this thread keeps running Python: the longest pause
    # between two of its loop turns stays far below the call's duration. A binding that
    # held the GIL would stall this loop for the whole call. The sweep has the most
    # frequencies allowed so that the call lasts long against the loop's 1 ms sleep and
    # the scheduler's jitter however fast the solver gets (about 0.3 s on the CI machine);
    # 50 ms is the least for which half the call still clearly exceeds that jitter.
    done = threading.Event()
    span = {}

    def work():
        t0 = time.perf_counter()
        phsv.bode(None, amplitude=30.0, points=1000)
        span["call"] = time.perf_counter() - t0
        done.set()

    th = threading.Thread(target=work)
    th.start()
    last, gap = time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
        time.sleep(0.001)
    th.join()
    assert span["call"] > 0.05, span["call"]
    assert gap < 0.5 * span["call"], (gap, span["call"])


def test_linear_shapes_and_identities():
    lin = phsv.linear(None)
    A, B, C, D = lin["A"], lin["B"], lin["C"], lin["D"]
    assert (A.shape, B.shape, C.shape, D.shape) == ((6, 6), (6, 1), (1, 6), (1, 1))
    assert all(m.dtype == np.float64 for m in (A, B, C, D))
    assert lin["poles"].dtype == np.complex128
    assert lin["states"] == ["x_d", "v_d", "x_s", "v_s", "p_pa", "p_pb"]
    # The poles are the eigenvalues of A; the DC gain is D - C A^-1 B.
    eig = np.linalg.eigvals(A)
    key = lambda z: (abs(z), z.imag)  # noqa: E731
    np.testing.assert_allclose(sorted(eig, key=key), sorted(lin["poles"], key=key), rtol=1e-9)
    dc = (D - C @ np.linalg.solve(A, B))[0, 0]
    assert dc == pytest.approx(lin["dc_gain"], rel=1e-9)
    assert np.all(lin["poles"].real < 0)


def test_linear_analytic_and_jacobian_agree():
    a = phsv.linear(None, "analytic")
    j = phsv.linear(None, "jacobian")
    key = lambda z: (abs(z), z.imag)  # noqa: E731
    np.testing.assert_allclose(sorted(a["poles"], key=key), sorted(j["poles"], key=key), rtol=1e-6)
    assert j["dc_gain"] == pytest.approx(a["dc_gain"], rel=1e-6)
    with pytest.raises(ValueError, match="analytic"):
        phsv.linear(None, "exact")


def test_linear_is_phsv_linear_json_and_eq_141(cli):
    lin = phsv.linear(None)
    j = cli("linear", "--json")
    assert lin["reduced"] == j["reduced"]
    assert lin["dc_gain"] == j["dc_gain"]
    assert lin["bandwidth_3db_hz"] == j["bandwidth_3db_hz"]
    assert lin["numerator"].tolist() == j["numerator"]
    assert [complex(p["re"], p["im"]) for p in j["poles"]] == lin["poles"].tolist()
    # Eq 141: x_s/V = 1.97/(s + 284.4) mm/V; 2 % (the re-derivation gives 1.95/(s + 282),
    # THESIS-NOTES, and Eq 131's printed coefficients do not follow from the parameters).
    r = lin["reduced"]
    assert r["pole"] == pytest.approx(284.4, rel=0.02)
    assert r["gain"] == pytest.approx(1.97e-3, rel=0.02)


def test_linear_statespace_from_python_control():
    control = pytest.importorskip("control")
    lin = phsv.linear(None)
    ss = lin["statespace"]
    assert isinstance(ss, control.StateSpace)
    assert float(np.real(control.dcgain(ss))) == pytest.approx(lin["dc_gain"], rel=1e-9)
    assert "statespace" not in phsv.linear(None, statespace=False)


def test_vortex_compare_is_phsv_vortex_compare_json(cli):
    v = phsv.vortex_compare()
    j = cli("vortex", "compare", "--json")
    for concept, demand in [("conventional", "control_flow_m3_s"), ("rotary", "angle_deg")]:
        got = dict(v[concept])
        assert got.pop(demand).shape == got.pop("engine_flow_m3_s").shape == (61,)
        assert got == j[concept], concept
    # The calibration targets of the paper's CFD (Appendix A): 300 l/min at 140/134 bar,
    # shut off by 33 l/min of control flow; the calibration meets them to 1 %. SI keys.
    lpm = 1e-3 / 60.0
    c = v["conventional"]
    assert c["max_flow_m3_s"] == pytest.approx(300.0 * lpm, rel=0.01)
    assert c["shutoff_control_flow_m3_s"] == pytest.approx(33.0 * lpm, rel=0.01)
    assert c["engine_flow_m3_s"][0] == pytest.approx(c["max_flow_m3_s"])
    # The characteristic runs from no control flow to shut-off (1 % of the maximum flow).
    assert c["control_flow_m3_s"][0] == 0.0
    assert c["control_flow_m3_s"][-1] == pytest.approx(c["shutoff_control_flow_m3_s"], rel=1e-12)
    assert c["engine_flow_m3_s"][-1] == pytest.approx(0.01 * c["max_flow_m3_s"], rel=1e-3)
