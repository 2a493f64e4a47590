"""`phsv.cfd.run_cases`: the case list of `phsv cfd ... --executor write` run one task per
case on a Dask `LocalCluster` (and in this process), finished cases not run again, bad
lists refused naming the line. The cases are the CLI's own (written by
`phsv cfd mesh-study --executor write`); their `Allrun` is replaced by a stand-in that
writes a normal solver log, as OpenFOAM is not needed to test the scheduling."""

import json
import subprocess
import sys

import pytest

from phsv import cfd

distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")
cloudpickle.register_pickle_by_value(sys.modules[__name__])

STAND_IN = """#!/bin/sh
cd "${0%/*}" || exit 1
echo $$ >> runs
printf 'Time = 1\\n\\nEnd\\n' > log.simpleFoam
"""


@pytest.fixture
def cases(cli_path, tmp_path):
    out = tmp_path / "study"
    subprocess.run(
        [
            str(cli_path), "cfd", "mesh-study", "--out", str(out), "--x-d", "10e-6", "--pressure", "70",
            "--refinements", "1,2,3", "--executor", "write", "--cfd-set", "solver.mode=steady", "--quiet",
        ],
        check=True,
        capture_output=True,
    )
    listed = (out / "cases.txt").read_text().split()
    assert listed == ["refinement-1", "refinement-2", "refinement-3"]
    for name in listed:
        spec = json.loads((out / name / "phsv-case.json").read_text())
        assert spec["settings"]["mesh"]["refinement"] == int(name.split("-")[1])
        (out / name / "Allrun").write_text(STAND_IN)
    return out


def test_cases_run_once_each_on_two_workers(cases):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0"
    ) as c, distributed.Client(c) as client:
        done = cfd.run_cases(cases, client)
        assert [d["ran"] for d in done] == [True, True, True]
        assert all(d["returncode"] == 0 for d in done)
        again = cfd.run_cases(cases, client)
        assert [d["ran"] for d in again] == [False, False, False]
    for name in ("refinement-1", "refinement-2", "refinement-3"):
        assert len((cases / name / "runs").read_text().split()) == 1


def test_in_process_and_bad_lists(cases, tmp_path):
    (cases / "refinement-2" / "log.simpleFoam").unlink(missing_ok=True)
    done = cfd.run_cases(cases)
    assert [d["ran"] for d in done] == [True, True, True]
    with pytest.raises(ValueError, match="nice"):
        cfd.run_cases(cases, nice=40)
    (cases / "cases.txt").write_text("refinement-1\nnot-a-case\n")
    with pytest.raises(ValueError, match="line 2"):
        cfd.case_list(cases)
    (cases / "cases.txt").write_text("../../elsewhere\n")
    with pytest.raises(ValueError, match="outside"):
        cfd.case_list(cases)
    with pytest.raises(OSError):
        cfd.case_list(tmp_path / "missing")
