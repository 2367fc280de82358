import math
from pathlib import Path

import numpy as np
import pytest

SHARED = Path(__file__).resolve().parents[2] / "shared"
VALIDATION_DATA = SHARED / "validation-data"
LOCAL_DATA = Path(__file__).resolve().parent / "data"
VALIDATION = Path(__file__).resolve().parents[1] / "validation"

R = 0.0025                                   # bead radius [m]
RHO = 2500.0                                 # glass [kg/m^3]
MASS = RHO * 4.0 / 3.0 * math.pi * R ** 3    # bead mass [kg]


def pytest_configure(config):
    """dumpflow's bytecode written before any test runs (``dumpflow._bytecode``): the suite starts
    ~45 processes (runs, sweeps' workers, the figure process), and where PYTHONDONTWRITEBYTECODE is
    set each compiled the package's sources again, ~0.3-0.6 s of CPU apiece on this machine."""
    from dumpflow._bytecode import compile_package
    compile_package()


def data_file(name: str) -> Path:
    """Reference data: the project's copy (tests/data) or ../shared/validation-data."""
    for base in (LOCAL_DATA, *sorted(VALIDATION.glob("*")), VALIDATION_DATA):
        if (base / name).exists():
            return base / name
    pytest.skip(f"reference data {name} not found")


@pytest.fixture(params=[2, 3], ids=["2D", "3D"])
def dimension(request):
    return request.param


def read_csv_comments(path: Path) -> dict:
    """Columns of a CSV whose comment lines start with '#' (source and caveats)."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    rows = [[float(v) for v in ln.split(",")] for ln in lines[1:]]
    return {n: np.array(col) for n, col in zip(names, zip(*rows))}


def fluid_case(**sections):
    """A validated fluid-only case from keyword sections (dicts), 2D by default."""
    from dumpflow.case.loading import validate_case
    data = {"name": "test", "dimension": 2, "time": {"end": 0.1, "output_interval": 0.05}}
    data.update(sections)
    return validate_case(data)


def tank_case(nx=30, ny=12, level=0.17, amplitude=0.0, turbulence="laminar", dimension=2, nz=1, **fluid):
    """The hopper tank (0.9 x 0.3 m) with water to ``level``."""
    f = {"grid": {"cells": [nx, ny, nz]}, "water": [{"type": "level", "level": level, "amplitude": amplitude}],
         "turbulence": {"type": turbulence}}
    f.update(fluid)
    dz = 0.13 if dimension == 3 else 0.0
    return fluid_case(dimension=dimension, domain={"lower": [-0.45, 0, 0], "upper": [0.45, 0.3, dz]}, fluid=f)
