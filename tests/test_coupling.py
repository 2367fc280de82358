"""The coupling against exact statements: the drag laws against SPEC §2
formulas, the 2D void-fraction conversion, the momentum the particles gain
against what the fluid loses, a settling bead's terminal velocity, and the
cell-size check."""
import math

import numpy as np
import pytest

from dumpflow.coupling.drag import (DiFelice, ErgunWenYu, SchillerNaumann, di_felice, ergun_wen_yu,
                                    schiller_naumann)
from dumpflow.coupling.exchange import kawaguchi_void_fraction
from dumpflow.errors import DumpflowError

MU, RHO, D = 1.0e-3, 1000.0, 0.005
VP = math.pi * D ** 3 / 6


def spec_beta(a, rel):
    """SPEC §2, written out independently: beta per unit volume of mixture."""
    re = rel * a * D / (MU / RHO)
    if a <= 0.8:
        return MU * (1 - a) / (D ** 2 * a ** 2) * (150 * (1 - a) + 1.75 * re)
    cd = 24 / re * (1 + 0.15 * re ** 0.687) if re <= 1000 else 0.43
    return 0.75 * cd * MU * (1 - a) / D ** 2 * a ** -2.7 * re


@pytest.mark.parametrize("a", [0.4, 0.6, 0.8, 0.81, 0.9, 0.999])
@pytest.mark.parametrize("rel", [1e-3, 0.05, 0.5, 3.0])
def test_ergun_wen_yu_is_spec_section_2(a, rel):
    K = ergun_wen_yu(ErgunWenYu().params(), a, D, VP, rel, MU, RHO)
    assert K == pytest.approx(spec_beta(a, rel) * VP / (1 - a), rel=1e-12)


def test_single_sphere_limits_agree():
    """At a -> 1 Wen-Yu is Schiller-Naumann; Di Felice's single-sphere limit is the
    Dallavalle C_D = (0.63 + 4.8/sqrt(Re))^2, within 30 % of Schiller-Naumann at Re 10-2500."""
    for rel in (0.01, 0.1, 0.47):
        k_sn = schiller_naumann(SchillerNaumann().params(), 1.0, D, VP, rel, MU, RHO)
        k_wy = ergun_wen_yu(ErgunWenYu().params(), 1.0 - 1e-12, D, VP, rel, MU, RHO)
        k_df = di_felice(DiFelice().params(), 1.0, D, VP, rel, MU, RHO)
        assert k_wy == pytest.approx(k_sn, rel=1e-9)
        assert k_df == pytest.approx(k_sn, rel=0.3)
    # Stokes: K -> 3 pi mu d
    assert schiller_naumann(SchillerNaumann().params(), 1.0, D, VP, 1e-9, MU, RHO) == \
        pytest.approx(3 * math.pi * MU * D, rel=1e-4)          # (1 + 0.15 Re^0.687), Re = 5e-6


def test_kawaguchi_conversion():
    """e3 = 1 - 2/sqrt(pi sqrt 3) (1 - e2)^1.5: empty stays 1; hexagonal packing of
    circles (1 - e2 = pi / (2 sqrt 3)) gives the 3D close packing of spheres, pi / (3 sqrt 2)."""
    assert kawaguchi_void_fraction(1.0) == 1.0
    hex2 = math.pi / (2 * math.sqrt(3))
    assert 1 - kawaguchi_void_fraction(1 - hex2) == pytest.approx(math.pi / (3 * math.sqrt(2)), rel=1e-3)
