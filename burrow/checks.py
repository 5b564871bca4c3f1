"""Cross-field checks of the configuration (ranges that depend on other settings).

Each stage adds its checks here with ``@register_check``; each raises
ConfigError naming the setting and the allowed range.
"""
from __future__ import annotations

from .config import ConfigError, register_check  # noqa: F401
from meshes import checks as _mesh_checks  # noqa: E402,F401
from discrepancy import checks as _discrepancy_checks  # noqa: E402,F401
from sample_prep import checks as _sample_checks  # noqa: E402,F401
from study_runs import checks as _study_checks  # noqa: E402,F401
from sweep import shapes as _sweep_checks  # noqa: E402,F401
