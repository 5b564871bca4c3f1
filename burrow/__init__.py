"""Shared code of the burrowing-DEM pipeline: configuration, LIGGGHTS runner, readers."""
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
