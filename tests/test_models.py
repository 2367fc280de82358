"""The model contract (``models.contract``): the three models expose the same clock, parts, phases
and timing; the coupled step is one ordered list of named phases; fluid-only runs get a
"no coupling" input object; the markers are an end-of-step callback; old variant keys are refused."""
import numpy as np
import pytest

from dumpflow.case import build_model, load_case
from dumpflow.errors import DumpflowError
from dumpflow.models import CoupledModel, DEMModel, FluidModel, NoCoupling, VoidFractionInput
from dumpflow.models.contract import callback

from .test_cli import run_cli

SHORT = ["settle.enabled=false", "output.markers=500"]


def models():
    dem = build_model(load_case("settle-slab", ["time.end=0.01"]))
    fluid = build_model(load_case("sloshing", ["output.markers=500"]))
    coupled = build_model(load_case("hopper", SHORT))
    return dem, fluid, coupled


def test_every_model_keeps_the_contract_and_times_each_phase_by_the_loop():
    dem, fluid, coupled = models()
    assert isinstance(dem, DEMModel) and isinstance(fluid, FluidModel) and isinstance(coupled, CoupledModel)
    assert (dem.dem, dem.fluid) == (dem, None)
    assert (fluid.dem, fluid.fluid) == (None, fluid)
    assert coupled.dem is not None and coupled.fluid is not None
    for m in (dem, fluid, coupled):
        t = 2 * (m.dt if m is dem else 1e-3)
        m.advance_to(t)
        assert m.time == pytest.approx(t, rel=1e-9) and m.steps > 0 and m.dt > 0
        assert tuple(m.phase_time) == m.phases
        assert all(v > 0 for v in m.phase_time.values()), m.phase_time     # every phase ran and was timed


def test_the_coupled_step_is_one_ordered_list_of_phases_with_the_fluids_in_it():
    _, fluid, coupled = models()
    assert coupled.phases == ("exchange", "time step", "dem sub-steps", "void fraction", "reaction",
                              "free surface", "properties", "viscosity", "momentum", "projection", "turbulence",
                              "end of step")
    assert fluid.phases == ("time step", "free surface", "properties", "viscosity", "momentum", "projection",
                            "turbulence", "end of step")
    # no forwarding: the coupled model is not its fluid
    with pytest.raises(AttributeError):
        coupled.water_outflow                    # noqa: B018  (a fluid attribute)
    assert coupled.fluid.water_outflow == 0.0


def test_no_coupling_is_an_object_and_markers_are_a_callback():
    _, fluid, coupled = models()
    assert isinstance(fluid.coupling, NoCoupling) and isinstance(coupled.fluid.coupling, VoidFractionInput)
    for m in (fluid, coupled):
        markers = callback(m, "markers")
        assert markers is not None and not hasattr(m.fluid, "markers")
        before = markers.pos.copy()
        m.advance_to(0.02)
        assert len(markers.pos) == 500 and np.all(np.isfinite(markers.pos))
        if m is coupled:                       # the beads fall in from above: the water under them moves
            continue
        assert not np.array_equal(before, markers.pos)      # the sloshing water carries them


@pytest.mark.parametrize("old,new", [
    ("dem.contact.law='linear'", "dem.contact.type = 'linear'"),
    ("fluid.turbulence.model='laminar'", "fluid.turbulence.type = 'laminar'"),
    ("fluid.pressure.solver='hsmac'", "fluid.pressure.type = 'hsmac'"),
    ("fluid.advection.scheme='tvd'", "fluid.advection.type = 'tvd'"),
    ("fluid.free_surface.method='thinc'", "fluid.free_surface.type = 'thinc'"),
    ("coupling.drag.law='di-felice'", "coupling.drag.type = 'di-felice'"),
    ("coupling.alpha_min=0.3", "coupling.void_fraction_min")])
def test_the_keys_of_earlier_versions_are_refused_with_what_to_write(old, new):
    code, _, err = run_cli(["check", "hopper", "--set", old])
    assert code == 2 and new in err and "Traceback" not in err, err
    with pytest.raises(DumpflowError, match="earlier dumpflow version"):
        load_case("hopper", [old])
