"""Errors in scenario files: a TOML syntax error is a ConfigError naming the
file and the line; a misspelled key says which known keys it may mean."""

from __future__ import annotations

import pytest

import heli
from heli.errors import ConfigError
from heli.config.suggestions import did_you_mean
from heli.sweep import load_spec


def error_of(tmp_path, text: str, loader=heli.load_scenario) -> ConfigError:
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as e:
        loader(path)
    return e.value


def test_a_syntax_error_names_the_file_and_the_line(tmp_path) -> None:
    e = error_of(tmp_path, '[observer]\nP11 = 500.0\nr1 = 0.8 0.9\n')
    assert e.field == "file" and str(tmp_path / "s.toml") in str(e) and "line 3" in str(e)


@pytest.mark.parametrize("text, field, suggestion", [
    ("[observer]\nr_1 = 0.8\n", "observer.r_1", "did you mean 'observer.r1'?"),
    ("[obsrever]\nr1 = 0.8\n", "obsrever", "did you mean 'observer'?"),
    ("[simulation]\ntend = 3.0\n", "simulation.tend", "did you mean 'simulation.t_end'?"),
    ("[fault]\nTF = 3.0\n", "fault.TF", "did you mean 'fault.Tf'?"),
    ("[rbf.controler]\nwidth = 0.5\n", "rbf.controler", "did you mean 'rbf.controller'?"),
    ("[observer]\nr3 = 0.8\n", "observer.r3", "did you mean 'observer.r2' or 'observer.r1'?"),
])
def test_a_misspelled_key_gets_a_suggestion(tmp_path, text, field, suggestion) -> None:
    e = error_of(tmp_path, text)
    assert e.field == field
    assert str(e) == f"{tmp_path / 's.toml'}: unknown key '{field}'; {suggestion}"


def test_a_key_like_no_other_gets_none(tmp_path) -> None:
    e = error_of(tmp_path, "[observer]\nfoo = 1\n")
    assert str(e).endswith("unknown key 'observer.foo'")


def test_overrides_sweeps_and_specs_suggest_too(tmp_path) -> None:
    with pytest.raises(ConfigError, match=r"unknown key 'fault.lamda'; did you mean 'fault.lam'\?"):
        heli.preset("case_b_proposed").with_({"fault.lamda": 0.5})
    with pytest.raises(ConfigError, match=r"vary: unknown key 'observer.P1'; did you mean .*'observer.P11'"):
        heli.run_sweep(heli.preset("case_b_proposed"), {"observer.P1": [1.0]})
    e = error_of(tmp_path, 'bsae = "case_b_proposed"\n[vary]\n"observer.r1" = [0.8]\n', load_spec)
    assert "unknown key 'bsae' in the sweep spec; did you mean 'base'?" in str(e)


def test_did_you_mean() -> None:
    assert did_you_mean("widht", ["width", "layout"], "rbf.observer.") == "; did you mean 'rbf.observer.width'?"
    assert did_you_mean("zzz", ["width", "layout"]) == ""
