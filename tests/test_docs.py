"""The guide (docs/): its reference pages are made from the code and its examples load."""
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from dumpflow.case.reference import case_keys_markdown, columns_markdown, model_sections
from dumpflow.case.schema import Case

from .test_cli import run_cli

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_every_case_key_is_in_the_reference_with_its_description():
    page = case_keys_markdown()
    for path, model in model_sections(Case):
        assert f"## `{path or 'top level'}`: {model.__name__}" in page
        for name, field in model.model_fields.items():
            assert f"| `{name}` |" in page
            if field.description:
                assert field.description.split("\n")[0][:40].replace("|", "\\|") in page, (path, name)
    # every leaf key says what it is (a section points to its own table)
    assert "|  |\n" not in page


def test_every_column_is_in_the_columns_page():
    from dumpflow.diagnostics import probes as pr
    page = columns_markdown()
    for cls in (pr.ParticleProbe, pr.ContactExtentProbe, pr.CloudProbe, pr.WaterProbe, pr.DamBreakProbe,
                pr.DumpProbe):
        for c in cls.columns:
            assert f"| `{c}` |" in page and cls.long_names[c][:30].replace("|", "\\|") in page
    assert "`gauge_NAME_m`" in page and "`point_NAME_p_Pa`" in page


def _blocks(kind):
    return re.findall(rf"```{kind}\n(.*?)```", (DOCS / "writing-cases.md").read_text(), re.S)


def test_the_guide_s_cases_load_and_its_commands_check(tmp_path):
    tomls = _blocks("toml")
    assert len(tomls) >= 2
    for i, text in enumerate(tomls):
        path = tmp_path / f"example{i}.toml"
        path.write_text(text)
        code, _, err = run_cli(["check", str(path)])
        assert code == 0, (i, err)
    checks = [ln for b in _blocks("bash") for ln in b.splitlines() if ln.startswith("dumpflow check ")]
    assert checks
    for line in checks:
        args = shlex.split(line.split("#")[0])[1:]
        if not Path(args[1]).suffix:                 # a built-in case, not a file the guide makes first
            code, _, err = run_cli(args)
            assert code == 0, (line, err)


@pytest.mark.skipif(shutil.which("mkdocs") is None and not (Path(sys.executable).parent / "mkdocs").exists(),
                    reason="mkdocs is not installed (pip install -e '.[docs]')")
def test_the_guide_builds_strictly(tmp_path):
    exe = shutil.which("mkdocs") or str(Path(sys.executable).parent / "mkdocs")
    r = subprocess.run([exe, "build", "--strict", "--site-dir", str(tmp_path / "site")], cwd=DOCS.parent,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "site" / "reference" / "case-keys" / "index.html").exists()
