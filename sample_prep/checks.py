"""Cross-field checks of the `sample` settings, run when the configuration loads.

Bad settings stop here, before LIGGGHTS starts, with the setting named:
porosity outside (0.3, 0.6), a scale factor <= 0, a chamber no wider than the
largest shell (or shorter than the penetrator), a particle count that does not
fit the given chamber, an expansion porosity not above the target.
"""
from __future__ import annotations

from burrow.config import register_check
from sample_prep.plan import check_settings


@register_check
def check_sample(cfg: dict) -> None:
    if "sample" in cfg:
        check_settings(cfg)
