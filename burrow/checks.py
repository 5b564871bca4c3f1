"""Cross-field checks of the configuration (ranges that depend on other settings).

Each stage keeps its checks in its own ``checks.py`` (registered with
``burrow.config.register_check``; each raises ConfigError naming the setting and
the allowed range). This module imports them all and hands them over as
:data:`ALL`. :mod:`burrow.config` does not import it at import time (only
:func:`burrow.config.all_checks`, late, when a caller names no checks), so the
import graph has no circle and importing the configuration loads no stage code.
The Snakefile hands the checks over itself::

    from burrow import checks, config
    cfg = config.resolve(raw, overrides, checks=checks.ALL)
"""
from __future__ import annotations

from . import config
from meshes import checks as _mesh_checks  # noqa: F401
from discrepancy import checks as _discrepancy_checks  # noqa: F401
from sample_prep import checks as _sample_checks  # noqa: F401
from study_runs import checks as _study_checks  # noqa: F401
from sweep import shapes as _sweep_checks  # noqa: F401
from burrow_cycle import checks as _cycle_checks  # noqa: F401

#: every stage's cross-field checks, in registration order
ALL = config.registered_checks()

