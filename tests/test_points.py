"""Point probes: the water velocity and pressure at named points."""
import json

import numpy as np
import pytest

from .test_cli import run_cli


def test_point_probes_read_the_hydrostatic_pressure_of_still_water(tmp_path):
    # still water 0.17 m deep under air to the top of the grid at 0.3 m: p = rho_w g (h - y) + rho_a g (H - h)
    code, _, err = run_cli(["run", "still-water", "--out", str(tmp_path), "--no-progress", "--set", "time.end=0.1",
                            "--set", 'points=[{name="P", x=0.1, y=0.05}, {name="Q", x=-0.3, y=0.12}]'])
    assert code == 0, err
    rows = np.genfromtxt(tmp_path / "timeseries.csv", delimiter=",", names=True)
    g, h, H = 9.81, 0.17, 0.3
    for name, y in (("P", 0.05), ("Q", 0.12)):
        expect = 1000.0 * g * (h - y) + 1.2 * g * (H - h)
        np.testing.assert_allclose(rows[f"point_{name}_p_Pa"][1:], expect, rtol=2e-4)
        assert np.abs(rows[f"point_{name}_u_m_s"]).max() < 1e-6 and np.abs(rows[f"point_{name}_v_m_s"]).max() < 1e-6
    s = json.loads((tmp_path / "summary.json").read_text())["points"]
    assert s["P"]["y_m"] == 0.05 and s["P"]["max_speed_m_s"] < 1e-6
    assert s["Q"]["p_max_Pa"] == pytest.approx(1000.0 * g * (h - 0.12) + 1.2 * g * (H - h), rel=2e-4)


@pytest.mark.parametrize("case, points, says", [
    ("still-water", '[{name="P", x=0.1, y=0.5}]', "points.0 (P): y = 0.5 m is outside the fluid grid"),
    ("still-water", '[{name="P", x=0.1, y=0.05}, {name="P", x=0.2, y=0.05}]', "used twice"),
    ("settle-slab", '[{name="P", x=0.1, y=0.05}]', "the case has no [fluid]"),
    ("still-water", '[{name="P p", x=0.1, y=0.05}]', "points.0.name"),
])
def test_bad_points_are_one_message(tmp_path, case, points, says):
    code, _, err = run_cli(["check", case, "--set", f"points={points}"])
    assert code == 2 and says in err and "Traceback" not in err, err
