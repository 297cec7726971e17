"""The names of ``import heli`` say what they are: the configuration section
``ControllerConfig``, the factory ``controller`` and the class of what it
makes, ``Controller``, are three different things (likewise ``simulator``
and ``Simulator``), and the former names still work with a
DeprecationWarning."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

import heli
import heli.config
import heli.config.control
from heli import _core

ROOT = Path(__file__).resolve().parent.parent
BASE = heli.preset("case_b_proposed")


def test_controller_config_factory_and_class_are_three_different_things() -> None:
    assert heli.ControllerConfig is heli.config.ControllerConfig is heli.config.control.ControllerConfig
    assert heli.Controller is _core.Controller
    assert inspect.isfunction(heli.controller)
    assert len({id(heli.ControllerConfig), id(heli.Controller), id(heli.controller)}) == 3
    assert isinstance(BASE.controller, heli.ControllerConfig)
    assert isinstance(heli.controller(BASE), heli.Controller)
    assert heli.ControllerConfig.__name__ == "ControllerConfig"
    assert "ControllerConfig" in heli.__all__ and "ControllerConfig" in heli.config.__all__
    assert "Controller" not in heli.config.__all__


def test_simulator_is_the_class_of_what_heli_simulator_returns() -> None:
    assert heli.Simulator is _core.Simulator and "Simulator" in heli.__all__
    assert isinstance(heli.simulator(BASE), heli.Simulator)


@pytest.mark.parametrize("module", [heli.config, heli.config.control])
def test_the_former_name_of_the_section_warns_and_is_the_same_class(module) -> None:
    with pytest.warns(DeprecationWarning, match="ControllerConfig") as caught:
        assert module.Controller is heli.ControllerConfig
    assert caught[0].filename == __file__  # the warning points at the line that used the name
    with pytest.raises(AttributeError, match="Controler"):
        module.Controler


def test_the_former_name_imports_with_a_warning() -> None:
    with pytest.warns(DeprecationWarning, match=r"heli\.config\.Controller is deprecated"):
        from heli.config import Controller
    assert Controller is heli.ControllerConfig


def test_the_reference_pages_say_which_is_which() -> None:
    core = (ROOT / "docs" / "reference" / "core.md").read_text()
    for name in ("heli.Simulator", "heli.Controller", "heli.ControllerConfig"):
        assert f"- `{name}` is" in core, name
    assert "`heli.ControllerConfig`" in (ROOT / "docs" / "reference" / "config.md").read_text()
    doc = heli.__doc__ or ""
    for name in ("heli.ControllerConfig", "heli.controller", "heli.Controller", "heli.Simulator"):
        assert name in doc, name


def test_the_api_page_says_what_makes_the_classes() -> None:
    api = (ROOT / "docs" / "api.md").read_text()
    assert "What `heli.simulator(scenario)` returns." in api
    assert "What `heli.controller(scenario)` returns." in api
    assert "`heli.run_sweep` is the function `heli.sweep.sweep`" in api
