site_name: dumpflow
site_description: particles dumped into water, by DEM and volume-averaged free-surface flow
docs_dir: docs
strict: true
hooks:
  - docs/hooks.py
nav:
  - Home: index.md
  - Writing a case: writing-cases.md
  - Case keys: reference/case-keys.md
  - Outputs: outputs.md
  - Time-series columns: reference/columns.md
exclude_docs: |
  hooks.py
  figures/
