"""`phsv.Params`: the CLI's parameter resolution (`--preset`, FILE, `--set`) from Python."""

import math
import pickle

import numpy as np
import pytest

import phsv


def test_presets_are_the_cli_presets():
    names = phsv.presets()
    assert names[0] == "mark1"
    assert set(names) == {"mark1", "mark1-table3-1", "mark2"}
    assert phsv.Params() == phsv.Params.preset("mark1")


@pytest.mark.parametrize(
    "preset, overrides",
    [
        ("mark1", []),
        ("mark2", [("operating.supply_pressure", 100e5)]),
        ("mark1-table3-1", [("deflector.damping", 6.75), ("hysteresis.model", "bouc-wen"), ("hysteresis.alpha", 0.3)]),
    ],
)
def test_to_dict_is_what_phsv_params_resolves(cli, preset, overrides):
    p = phsv.Params.preset(preset)
    args = ["params", "--preset", preset, "--json"]
    for k, v in overrides:
        p = p.set(k, v)
        args += ["--set", f"{k}={v!r}" if isinstance(v, str) else f"{k}={v}"]
    expected = cli(*args)["parameters"]
    assert p.to_dict() == expected


def test_set_returns_a_new_set_and_chains():
    base = phsv.Params.preset("mark2")
    p = base.set("operating.supply_pressure", 100e5)
    assert p.get("operating.supply_pressure") == 100e5
    assert base.get("operating.supply_pressure") == 140e5
    assert p != base
    q = p.set("operating.supply_pressure", 140e5)
    assert q == base
    assert p.overrides == ["operating.supply_pressure=10000000.0"]
    assert p.source == "preset mark2"


def test_set_accepts_numpy_scalars_and_ints():
    p = phsv.Params().set("operating.supply_pressure", np.float64(70e5))
    assert p.get("operating.supply_pressure") == 70e5
    q = phsv.Params().set("bimorph.layers_per_segment", 12)
    assert q.get("bimorph.layers_per_segment") == 12.0


def test_update_is_a_chain_of_sets():
    p = phsv.Params().update({"operating": {"supply_pressure": 70e5}, "deflector.damping": 2.0})
    q = phsv.Params().set("operating.supply_pressure", 70e5).set("deflector.damping", 2.0)
    assert p == q


def test_unknown_key_raises_value_error_naming_it():
    with pytest.raises(ValueError, match=r"operating\.supply_presure.*allowed keys here.*supply_pressure"):
        phsv.Params().set("operating.supply_presure", 1e7)


@pytest.mark.parametrize(
    "key, value, pattern",
    [
        ("operating.supply_pressure", -1.0, r"`operating\.supply_pressure` = -1: must be finite and >= 100000 and <= 1e9"),
        ("operating.supply_pressure", math.nan, r"`operating\.supply_pressure` = NaN"),
        ("bimorph.free_length", math.inf, r"`bimorph\.free_length` = inf"),
        ("first_stage.slot_width", 0.2e-3, r"first_stage\.slot_width"),
        ("hysteresis.model", "preisach", r"`hysteresis\.model`.*unknown variant `preisach`"),
        ("operating.supply_pressure", [1.0], r"operating\.supply_pressure"),
    ],
)
def test_invalid_values_raise_value_error_naming_the_key(key, value, pattern):
    with pytest.raises(ValueError, match=pattern):
        phsv.Params().set(key, value)


def test_a_dict_value_is_refused_by_set():
    with pytest.raises(ValueError, match="update"):
        phsv.Params().set("operating", {"supply_pressure": 1e7})


def test_unknown_preset_lists_the_presets():
    with pytest.raises(ValueError, match=r"unknown preset `mark3`; available presets: mark1, mark1-table3-1, mark2"):
        phsv.Params.preset("mark3")


def test_from_toml_merges_over_its_base_like_the_cli(tmp_path, cli):
    f = tmp_path / "valve.toml"
    f.write_text('base = "mark2"\n[operating]\nsupply_pressure = 70e5\n')
    p = phsv.Params.from_toml(f)
    assert p == phsv.Params.preset("mark2").set("operating.supply_pressure", 70e5)
    assert p.to_dict() == cli("params", f, "--json")["parameters"]
    q = p.set("deflector.damping", 2.0)
    assert q.to_dict() == cli("params", f, "--set", "deflector.damping=2.0", "--json")["parameters"]


def test_from_toml_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        phsv.Params.from_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[operating\n")
    with pytest.raises(ValueError, match=r"cannot parse .*bad\.toml"):
        phsv.Params.from_toml(bad)


def test_relative_table_paths_are_relative_to_the_file(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text('[flow_force]\nmodel = "table"\ntable = "forces.csv"\n')
    p = phsv.Params.from_toml(f)
    assert p.get("flow_force.table") == str(tmp_path / "forces.csv")


def test_dict_round_trip_and_toml_round_trip(tmp_path):
    p = phsv.Params.preset("mark2").set("deflector.damping", 6.75)
    assert phsv.Params.from_dict(p.to_dict()) == p
    f = tmp_path / "full.toml"
    f.write_text(p.to_toml())
    assert phsv.Params.from_toml(f) == p
    assert phsv.Params.from_str(p.to_toml()) == p


def test_get_and_getitem():
    p = phsv.Params.preset("mark2")
    assert p["bimorph.free_length"] == 20e-3
    assert p.get("operating") == {"supply_pressure": 140e5, "return_pressure": 5e5}
    with pytest.raises(KeyError, match="bimorph.nope"):
        p["bimorph.nope"]
    with pytest.raises(ValueError, match="is a value, not a section"):
        p.get("bimorph.free_length.x")


def test_ratios_of_chapter_5():
    # L_r = L_b / L_f (Eq 143) with Table 3-1's L_b = 12 mm, L_f = 12.85 mm; the mark1
    # preset's L_d = 0.7 L_f.
    p = phsv.Params()
    assert p.length_ratio == pytest.approx(12.0 / 12.85, rel=1e-12)
    assert p.guide_ratio == pytest.approx(0.7, rel=1e-3)


@pytest.mark.parametrize(
    "make",
    [
        lambda tmp: phsv.Params.preset("mark2").set("operating.supply_pressure", 100e5),
        lambda tmp: phsv.Params.from_dict({"base": "mark2", "deflector": {"damping": 3.0}}),
        lambda tmp: phsv.Params.from_str("[operating]\nsupply_pressure = 7e6\n"),
    ],
)
def test_pickle_round_trip(make, tmp_path):
    p = make(tmp_path)
    q = pickle.loads(pickle.dumps(p))
    assert q == p
    assert q.overrides == p.overrides
    assert q.source == p.source


def test_pickle_of_a_file_set_keeps_the_text(tmp_path):
    f = tmp_path / "v.toml"
    f.write_text("[operating]\nsupply_pressure = 7e6\n")
    p = phsv.Params.from_toml(f)
    blob = pickle.dumps(p)
    f.unlink()  # a worker without the file still gets the same parameters
    assert pickle.loads(blob) == p


def test_params_where_a_function_wants_them():
    # A preset name or None stands for the parameter set.
    a = phsv.linear("mark2")["reduced"]["pole"]
    b = phsv.linear(phsv.Params.preset("mark2"))["reduced"]["pole"]
    assert a == b
    assert phsv.linear(None)["reduced"] == phsv.linear(phsv.Params())["reduced"]
    with pytest.raises(ValueError, match="phsv.Params or a preset name"):
        phsv.linear(3.0)


def test_params_hash_by_value():
    a = phsv.Params.preset("mark2").set("operating.supply_pressure", 100e5)
    b = phsv.Params.from_dict(a.to_dict())
    assert a == b and hash(a) == hash(b)
    assert len({a, b, phsv.Params()}) == 2
    with pytest.raises(AttributeError):
        a.overrides = []
