"""The paper's figures (SPEC §6), drawn with matplotlib from a run's outputs."""
