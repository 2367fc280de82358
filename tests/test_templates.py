"""Cases a user can write: check prints TOML that loads, new writes a commented template that
loads as it is, schema prints the JSON schema."""
import json
import tomllib

import pytest

from dumpflow.case import load_case

from .test_cli import run_cli


@pytest.mark.parametrize("case", ["hopper", "sloshing", "settle-slab"])
def test_check_prints_a_case_file_that_loads_without_a_warning(tmp_path, case):
    code, out, err = run_cli(["check", case])
    assert code == 0, err
    f = tmp_path / "my.toml"
    f.write_text(out)
    tomllib.loads(out)                                        # the derived numbers are comments
    assert "# derived numbers" in out
    if case != "sloshing":                                    # a case with particles: the DEM's step
        assert "# DEM time step" in out
    code, _, err = run_cli(["check", str(f)])
    assert code == 0 and "warning" not in err, err             # no section the case cannot use
    assert load_case(str(f)).model_dump() == load_case(case).model_dump()


def test_new_writes_a_commented_template_that_loads(tmp_path):
    f = tmp_path / "mine.toml"
    code, out, err = run_cli(["new", "mine", "--from", "dam-break", "--out", str(f)])
    assert code == 0, err
    text = f.read_text()
    assert "# sphere diameter" not in text                     # no particle keys in a dam break
    assert "# largest Courant number summed over axes [-]\ncfl = 0.9" in text   # the schema's words above the key
    c = load_case(str(f))
    assert c.name == "mine" and c.fluid.cfl == load_case("dam-break").fluid.cfl
    code, _, err = run_cli(["new", "mine", "--from", "dam-break", "--out", str(f)])
    assert code == 2 and "exists" in err                     # nothing replaced without --force
    code, _, err = run_cli(["new", "../x", "--out", str(tmp_path / "y.toml")])
    assert code == 2 and "must be letters" in err


def test_schema_is_the_json_schema_of_a_case():
    code, out, _ = run_cli(["schema"])
    s = json.loads(out)
    assert code == 0 and {"particles", "fluid", "time", "coupling"} <= set(s["properties"])
    assert s["$defs"]["CouplingSpec"]["properties"]["void_fraction_min"]["default"] == 0.25
