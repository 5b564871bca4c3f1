"""Cross-field checks of the ``cases`` and ``meshes`` settings (run by burrow.config).

The schema checks types and ranges of each key; these check what depends on
several keys (w1 = w3 for a spheroid, keys a shape needs, increasing profile z,
min < max element size). The generator runs the same checks on direct calls.
"""
from __future__ import annotations

from burrow.config import register_check

from .generate import settings
from .profile import penetrators


@register_check
def check_penetrator_cases(cfg: dict) -> None:
    m = settings(cfg.get("meshes"), cfg.get("sample"))
    penetrators({"cases": cfg.get("cases"), "meshes": m})
