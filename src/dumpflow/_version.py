"""The version of dumpflow, importable from the lowest layer (the checkpoint manifest and the
summary name it)."""
__version__ = "0.1.0"
