"""Data conventions of the tables: every xarray variable and coordinate has
CF ``units`` and ``long_name``, channels read pitch / yaw, and
``Result.to_pandas`` is a tidy (long) frame of the time series."""

from __future__ import annotations

import re

import numpy as np
import pytest

import heli
from heli import _core
from heli.run.result import SIGNALS
from heli.run.units import STATE_COMPONENTS
from heli.sweep import load, save

#: One UDUNITS unit: a product of known symbols with integer powers, over
#: at most one such product ("1" a pure number): what pint and UDUNITS both read.
_SYMBOL = r"(?:rad|s|V|A|kg|m|N|Hz)(?:\^-?\d+)?"
_PRODUCT = rf"(?:{_SYMBOL}(?: {_SYMBOL})*|1)"
UDUNITS = re.compile(rf"^{_PRODUCT}(?:/{_PRODUCT})?$")


def assert_unit(unit: str) -> None:
    """``unit`` is one unit: parsed by pint when it is installed, else by the grammar above."""
    assert UDUNITS.match(unit), unit
    try:
        import pint
    except ImportError:
        return
    pint.UnitRegistry().parse_units(unit)


#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_tables")

BASE = heli.preset("case_b_proposed").with_({"simulation.t_end": 0.3, "fault.Tf": 0.1})


@pytest.fixture(scope="module")
def result() -> heli.Result:
    return heli.simulate(BASE)


def assert_cf(ds) -> None:
    for name in [*ds.data_vars, *ds.coords]:
        attrs = ds[name].attrs
        assert attrs.get("long_name") and attrs.get("units"), (name, attrs)


def test_result_dataset_has_units_and_channels(result) -> None:
    ds = result.to_xarray()
    assert_cf(ds)
    assert list(ds["channel"].values) == ["pitch", "yaw"]
    units = {name: ds[name].attrs["units"] for name in ds.data_vars}
    for unit in units.values():
        assert_unit(unit)
    for name in ("x", "x_hat"):  # per component, each its own unit (pint-xarray reads one per variable)
        assert [units[f"{name}_{c}"] for c in STATE_COMPONENTS] == ["rad", "rad", "rad/s", "rad/s"]
        for k, c in enumerate(STATE_COMPONENTS):
            np.testing.assert_array_equal(ds[f"{name}_{c}"].values, getattr(result, name)[:, k])
    assert "x" not in ds and "state" not in ds.dims
    assert units["u"] == units["u_applied"] == "V" and units["x_d"] == units["y_f"] == "rad"
    assert units["lambda_hat"] == "1" and ds["time"].attrs["units"] == "s"


def test_sweep_dataset_has_units_through_its_files(tmp_path) -> None:
    ds = heli.run_sweep(BASE, {"fault.Tf": [0.1, 0.2]}, keep="trajectories", progress=False)
    assert_cf(ds)
    for name in ds.data_vars:
        assert_unit(ds[name].attrs["units"])
    assert ds["x_hat_theta_dot"].attrs["units"] == "rad/s" and "state" not in ds.dims
    assert list(ds["channel"].values) == ["pitch", "yaw"]
    assert ds["fault.Tf"].attrs["units"] == "s" and ds["tracking_rms_post_0"].attrs["units"] == "rad"
    assert ds["observer_rms_post_2"].attrs["units"] == "rad/s"  # theta_dot
    assert ds["peak_u_1"].attrs == {"long_name": "largest |u|, the command, yaw", "units": "V"}
    for name in ("r.nc", "r.zarr"):  # NetCDF-4 through h5netcdf: int64 as int64, attrs kept
        save(ds, tmp_path / name)
        back = load(tmp_path / name)
        assert back["seed"].dtype == np.int64 and back["run"].dtype == np.int64
        assert_cf(back)
        assert back["u"].attrs == ds["u"].attrs


def test_to_pandas_is_a_tidy_frame_of_every_signal(result) -> None:
    df = result.to_pandas()
    assert list(df.columns) == ["time", "signal", "channel", "value", "unit"]
    n = len(result.t)
    width = sum(max(1, len(c)) for name, c in SIGNALS.items() if name != "t")
    assert len(df) == n * width
    u_yaw = df[(df.signal == "u_applied") & (df.channel == "yaw")]
    np.testing.assert_array_equal(u_yaw["value"], result.u_applied[:, 1])
    np.testing.assert_array_equal(u_yaw["time"], result.t)
    assert set(u_yaw["unit"]) == {"V"}
    rates = df[(df.signal == "x") & (df.channel == "theta_dot")]
    assert set(rates["unit"]) == {"rad/s"}
    np.testing.assert_array_equal(rates["value"], result.x[:, 2])
    lam = df[df.signal == "lambda_hat"]
    assert set(lam["channel"]) == {""} and set(lam["unit"]) == {"1"}
    assert set(df[df.signal == "y_f"]["channel"]) == {"pitch", "yaw"}
    # wide again, the way a tidy frame is used
    wide = df[df.signal == "u"].pivot(index="time", columns="channel", values="value")
    np.testing.assert_array_equal(wide[["pitch", "yaw"]].to_numpy(), result.u)


def test_every_column_of_a_saved_sweep_table_has_its_unit(tmp_path) -> None:
    import pyarrow.parquet as pq

    df = heli.run_sweep(BASE, {"fault.Tf": [0.1, 0.2], "fault.lam[0]": [0.5]}, progress=False)
    save(df, tmp_path / "r.parquet")
    schema = pq.read_schema(tmp_path / "r.parquet")
    units = {f.name: (f.metadata or {}).get(b"units", b"").decode() for f in schema}
    assert list(units) == list(df.columns)
    for unit in units.values():
        assert_unit(unit)
    # a metric's components have the core's units, exactly
    core = {e["name"]: e["units"] for e in _core.metric_table()}
    for column, unit in units.items():
        if column in core:
            assert [unit] == core[column], column
        elif column.rsplit("_", 1)[0] in core:
            name, k = column.rsplit("_", 1)
            assert unit == core[name][int(k)], column
    assert units["peak_u_1"] == "V" and units["observer_rms_post_2"] == "rad/s"
    assert units["fault.Tf"] == "s" and units["fault.lam[0]"] == "1" and units["status"] == "1"
    assert load(tmp_path / "r.parquet").equals(df)
