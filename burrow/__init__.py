"""Shared code of the burrowing-DEM pipeline: configuration, LIGGGHTS runner, readers."""
import os
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
# the measured data and gradings the study uses live in the repository (data/README.md);
# BURROW_DATA points the readers at another copy
DATA = Path(os.environ.get("BURROW_DATA", REPO / "data"))

# The engine is linked with Open MPI. Started without mpirun it runs as an MPI
# singleton, which by default spawns a helper daemon (orted); with several
# engines starting at once that handshake can hang. An isolated singleton
# needs no daemon. mpirun launches (ranks > 1) are unaffected.
os.environ.setdefault("OMPI_MCA_ess_singleton_isolated", "1")
