"""Cross-field checks of the configuration (ranges that depend on other settings).

Each stage adds its checks here with ``@register_check``; each raises
ConfigError naming the setting and the allowed range.
"""
from __future__ import annotations

from .config import ConfigError, register_check  # noqa: F401
