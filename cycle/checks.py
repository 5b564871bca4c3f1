"""Cross-field checks of the cycle settings (registered with burrow.config):
refused before any job starts, naming the setting and the allowed range."""
from __future__ import annotations

from burrow.config import register_check

from . import driver as cycle


@register_check
def check_cycle(cfg: dict) -> None:
    cycle.check_settings(cfg)
