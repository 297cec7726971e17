"""The core's defaults are the only defaults: every field of heli.config's
dataclasses equals the Rust `Default` (``_core.default_scenario()``), and
both sides know the same fields."""

from __future__ import annotations

import json
from typing import Any

import heli
from heli import _core


def differences(mine: Any, core: Any, path: str = "") -> list[str]:
    if isinstance(core, dict):
        if not isinstance(mine, dict):
            return [f"{path}: {mine!r} is not a table"]
        out = [f"{path}.{k}: only in the core" for k in core.keys() - mine.keys()]
        out += [f"{path}.{k}: only in Python" for k in mine.keys() - core.keys()]
        for k in core.keys() & mine.keys():
            out += differences(mine[k], core[k], f"{path}.{k}" if path else k)
        return out
    if isinstance(core, list):
        if not isinstance(mine, list) or len(mine) != len(core):
            return [f"{path}: {mine!r} != {core!r}"]
        return [d for i, (a, b) in enumerate(zip(mine, core)) for d in differences(a, b, f"{path}[{i}]")]
    return [] if mine == core else [f"{path}: Python {mine!r}, core {core!r}"]


def test_python_defaults_are_the_cores_field_by_field() -> None:
    core = json.loads(_core.default_scenario())
    assert differences(heli.Scenario().to_dict(), core) == []


def test_the_comparison_sees_a_changed_default() -> None:
    core = json.loads(_core.default_scenario())
    core["observer"]["r1"] += 1.0
    del core["fault"]["Tf"]
    found = differences(heli.Scenario().to_dict(), core)
    assert any(d.startswith("observer.r1: Python") for d in found), found
    assert "fault.Tf: only in Python" in found, found


def test_to_json_is_what_the_core_reads() -> None:
    s = heli.preset("exp_b_proposed")
    assert json.loads(s.to_json()) == s.to_dict()
    assert heli.Scenario.from_dict(json.loads(s.to_json())) == s
