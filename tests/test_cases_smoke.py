"""Every built-in case runs at smoke size through the command line, and a
fuzz of --set overrides never ends in a traceback."""
import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dumpflow.case.loading import builtin_cases
from dumpflow.cli import main

from .test_cli import run_cli

SMOKE = ["--set", "time.end=0.01", "--set", "time.output_interval=0.005", "--set", "settle.max_time=0.05",
         "--set", "output.figures=false"]


@pytest.mark.parametrize("name", sorted(builtin_cases()))
def test_every_builtin_case_runs_at_smoke_size(name, tmp_path):
    code, _, err = run_cli(["run", name, "--out", str(tmp_path), "--no-progress", *SMOKE])
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "completed" and s["case"] == name
    assert s["sim_time_s"] == pytest.approx(0.01, abs=1e-4)          # DEM-only runs end on a whole step


KEYS = ["time.end", "time.output_interval", "fluid.cfl", "fluid.grid.cell_size", "fluid.max_dt",
        "fluid.properties.water_density", "fluid.turbulence.C_mu", "fluid.water", "fluid.sides",
        "gauges", "dam_break.column_width", "dam_break.tank_height", "fluid.pressure.tolerance",
        "fluid.advection.type", "fluid.advection.scheme", "fluid.obstacles", "nonsense.key", "fluid", "time"]
VALUES = st.one_of(st.integers(-10, 10).map(str), st.floats(-1e3, 1e3, allow_nan=False).map(repr),
                   st.sampled_from(["'x'", "true", "[]", "[1, 2]", "{a=1}", "nan", "inf", "-0.0", "1e-300",
                                    "[{type=\"box\"}]", "\"open\"", "{\"+y\"=\"wall\"}", ""]))


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from(KEYS), value=VALUES)
def test_fuzzed_overrides_get_a_message_not_a_traceback(key, value, capsys):
    # in this process (main is the command less its exit): an exception that escapes it fails
    # the test as a traceback would; 50 examples in ~0.6 s where 25 subprocesses took 16-19 s
    code = main(["check", "dam-break", "--set", f"{key}={value}"])
    err = capsys.readouterr().err
    assert code in (0, 2), err
    assert "Traceback" not in err
    if code == 2:
        assert err.startswith("dumpflow: ") and len(err.strip().splitlines()) <= 8
