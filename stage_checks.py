"""Every stage's cross-field checks of the configuration, collected above the stages.

``burrow/`` is the ground every stage imports, so it imports no stage: each stage
keeps its checks in its own module (registered with
:func:`burrow.config.register_check`; each raises ConfigError naming the setting
and the allowed range), and this top-level module imports them all and hands
them over as :data:`ALL`. The Snakefile and the tests import it::

    import stage_checks
    from burrow import config
    cfg = config.resolve(raw, overrides, checks=stage_checks.ALL)

(:func:`load` and :func:`resolve` below do just that.)
"""
from __future__ import annotations

from burrow import config
from meshes import checks as _mesh_checks  # noqa: F401
from discrepancy import checks as _discrepancy_checks  # noqa: F401
from sample import checks as _sample_checks  # noqa: F401
from study import checks as _study_checks  # noqa: F401
from sweep import shapes as _sweep_checks  # noqa: F401
from cycle import checks as _cycle_checks  # noqa: F401

#: every stage's cross-field checks, in registration order
ALL = config.registered_checks()


def resolve(raw: dict, overrides: dict | None = None, **kw) -> dict:
    """:func:`burrow.config.resolve` with every stage's checks."""
    return config.resolve(raw, overrides, checks=ALL, **kw)


def load(path=config.DEFAULT_CONFIG, overrides: dict | None = None) -> dict:
    """:func:`burrow.config.load` with every stage's checks."""
    return config.load(path, overrides, checks=ALL)
