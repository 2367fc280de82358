"""Hindered settling (validation/hindered-settling, through fluidisation): the coupled
model carries its drag closure to the suspension speed it predicts, and the default
closure (Di Felice) follows Richardson & Zaki (analytic_richardson_zaki.csv, n = 2.39).
The paper's Ergun / Wen-Yu follows it on its Wen-Yu branch; on its Ergun branch
(a <= 0.8) it is 25-47 % slow: Ergun's packed-bed law over-predicts the drag of an
expanded suspension (the validation report states it; this test pins it)."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation" / "hindered-settling"))


@pytest.mark.slow
def test_suspension_speed_follows_the_closure_and_richardson_zaki():
    from fluidised import closure_speed, fluidisation_velocity, terminal_velocity
    from dumpflow.coupling.drag import DiFelice, ErgunWenYu
    from .conftest import data_file
    rows = [ln.split(",") for ln in data_file("analytic_richardson_zaki.csv").read_text().splitlines()
            if ln and not ln.startswith("#") and not ln.startswith("eps")]
    rz = {float(r[0]): float(r[1]) for r in rows}
    law = DiFelice()                                       # the default
    ut = terminal_velocity(law)
    assert ut == pytest.approx(0.427, rel=0.01)            # Dallavalle's C_D: 10 % below Schiller-Naumann
    for a in (0.6, 0.9):
        U, eps, a_grid = fluidisation_velocity(law, a)
        assert eps == pytest.approx(a, abs=1e-3) and a_grid == pytest.approx(eps, abs=0.005)
        assert U / ut == pytest.approx(rz[a], rel=0.15)
        assert U == pytest.approx(closure_speed(law, eps), rel=0.02)
    paper = ErgunWenYu()
    ut = terminal_velocity(paper)
    assert ut == pytest.approx(0.478, rel=0.01)            # Schiller-Naumann's 0.473 m/s at 998.2 kg/m^3
    U9, eps9, _ = fluidisation_velocity(paper, 0.9)
    assert U9 / ut == pytest.approx(rz[0.9], rel=0.05)     # Wen-Yu: Richardson-Zaki
    U7, eps7, _ = fluidisation_velocity(paper, 0.7)
    assert U7 == pytest.approx(closure_speed(paper, eps7), rel=0.02)
    assert U7 / ut < 0.7 * rz[0.7]                         # the Ergun branch's known miss, as measured
