"""`phsv.tolerance`: the CLI's study in this process and on a Dask `LocalCluster` of 2
worker processes, bit for bit."""

import os

import pytest

import phsv

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
SPEC = os.path.join(ROOT, "data", "tolerances", "mark1.toml")
PVP1 = os.path.join(ROOT, "data", "measurements", "pvp1.toml")


@pytest.fixture(scope="module")
def cli_study(cli):
    study = cli("tolerance", "--spec", SPEC, "--samples", 32, "--seed", 5, "--measurements", PVP1, "--json")
    del study["files"], study["warnings"]
    return study


def test_local_study_is_the_cli_study(cli_study):
    s = phsv.tolerance(None, SPEC, 32, seed=5, measurements=[PVP1])
    assert s == cli_study
    assert s["samples"] == 32 and s["infeasible"] == 0
    ix = s["sensitivity"]["bw-70bar-22.5V"]["bimorph.d31"]
    assert 0.0 <= ix["sobol_total"] <= 1.0
    assert {m["id"] for m in s["measured"]} >= {"PVP1/bw-70bar-22.5V"}


def test_dask_study_is_the_local_one():
    distributed = pytest.importorskip("distributed")
    local = phsv.tolerance_json(None, SPEC, 32, seed=5, measurements=[PVP1])
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0"
    ) as c, distributed.Client(c) as client:
        remote = phsv.tolerance_json(None, SPEC, 32, seed=5, measurements=[PVP1], client=client, chunk=7)
    assert remote == local


def test_bad_specification_names_its_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[tolerance]]\nkey = "first_stage.jet_width"\ndistribution = "normal"\nsigma = "60um"\n')
    with pytest.raises(ValueError, match=r"bad.toml:1: `tolerance\[0\].distribution`.*physical range"):
        phsv.tolerance(None, bad, 16)
