import atexit
import os
import sys

from .cli import main

code = main()
# The command is done and every file it wrote is closed (each written atomically or in a
# with-block; run.log's tee is closed by main).  What remains is the interpreter tearing down
# its modules and arrays (NumPy, Numba, matplotlib, h5py): ~0.6 s of the 2D hopper's command
# on this 2-core machine, and nothing a user waits for.  The exit handlers still run (they
# join threads and close what registered itself); only the teardown after them is skipped.
sys.stdout.flush()
sys.stderr.flush()
atexit._run_exitfuncs()
os._exit(code or 0)
