"""Hindered settling (validation/hindered-settling, through fluidisation): the coupled
model carries its drag closure to the suspension speed it predicts, and the default
closure follows Richardson & Zaki (analytic_richardson_zaki.csv, n = 2.39) on its
Wen-Yu branch.  On the Ergun branch (a <= 0.8) the default is 35-54 % below
Richardson-Zaki: Ergun's packed-bed law over-predicts the drag of an expanded
suspension; the validation report states it, this test pins the model's own value."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation" / "hindered-settling"))


@pytest.mark.slow
def test_suspension_speed_follows_the_closure_and_richardson_zaki():
    from fluidised import closure_speed, fluidisation_velocity, terminal_velocity
    from dumpflow.coupling.drag import ErgunWenYu
    from .conftest import data_file
    law = ErgunWenYu()
    ut = terminal_velocity(law)
    assert ut == pytest.approx(0.478, rel=0.01)          # Schiller-Naumann's 0.473 m/s at 998.2 kg/m^3
    rows = [ln.split(",") for ln in data_file("analytic_richardson_zaki.csv").read_text().splitlines()
            if ln and not ln.startswith("#") and not ln.startswith("eps")]
    rz = {float(r[0]): float(r[1]) for r in rows}
    U, eps, a_grid = fluidisation_velocity(law, 0.9)
    assert eps == pytest.approx(0.9, abs=1e-3) and a_grid == pytest.approx(eps, abs=0.005)
    assert U / ut == pytest.approx(rz[0.9], rel=0.05)
    assert U == pytest.approx(closure_speed(law, eps), rel=0.02)
    U7, eps7, _ = fluidisation_velocity(law, 0.7)
    assert U7 == pytest.approx(closure_speed(law, eps7), rel=0.02)
    assert U7 / ut < 0.7 * rz[0.7]                        # the Ergun branch's known miss, as measured
