"""Outputs: summary.json, timeseries.csv, the resolved case.toml, particle tables."""
