"""User-facing errors.

Everything a user can get wrong (a case value, a file, a time step) raises
:class:`DumpflowError` with a message that names the parameter, the value and
what would be valid.  The CLI prints that message and exits non-zero; only a
bug in dumpflow itself may end in a traceback.
"""


class DumpflowError(Exception):
    """A mistake in the user's input, explained in one message."""


class SimulationDiverged(DumpflowError):
    """The run produced NaN or an unphysical value; the message says when and where."""
