"""MkDocs hook: the reference pages are made from the code before each build
(``dumpflow.case.reference``), so the guide's keys and columns cannot drift."""
from pathlib import Path


def on_pre_build(config, **kwargs):
    from dumpflow.case.reference import write_reference
    write_reference(Path(config["docs_dir"]) / "reference")
