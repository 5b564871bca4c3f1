"""The pipeline configuration: one YAML file, scale presets, a JSON schema.

The schema is split by stage (``config/schema/*.yaml``, one top-level key each)
and merged here, so every stage documents its own settings (type, range,
default, description). Loading a configuration:

1. read ``config/config.yaml`` (or the file given) and the command-line overrides
   (Snakemake has already merged ``--config`` into the dictionary it passes);
2. deep-merge ``scales[<scale>]`` over it, so any setting can depend on the scale;
3. validate against the merged schema, filling defaults;
4. run the cross-field checks (``check_*`` functions registered by stages).

Errors are raised as :class:`ConfigError` with the key path and the allowed values.
"""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Callable

import jsonschema
import yaml

from . import REPO

SCHEMA_DIR = REPO / "config" / "schema"
DEFAULT_CONFIG = REPO / "config" / "config.yaml"


class ConfigError(ValueError):
    """An invalid setting: the message names the key and the allowed values."""


def deep_merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in (over or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_schema(schema_dir: Path = SCHEMA_DIR) -> dict:
    """Merge the per-stage schema files into one object schema."""
    schema: dict[str, Any] = {
        "$schema": "http://json-schema.org/draft-07/schema#",
        "type": "object",
        "properties": {},
        "required": [],
        "additionalProperties": False,
    }
    for f in sorted(schema_dir.glob("*.yaml")):
        part = yaml.safe_load(f.read_text())
        for key in part.get("properties", {}):
            if key in schema["properties"]:
                raise RuntimeError(f"schema key {key!r} defined twice ({f.name})")
        schema["properties"].update(part.get("properties", {}))
        schema["required"] += part.get("required", [])
        schema.setdefault("definitions", {}).update(part.get("definitions", {}))
    return schema


def _extend_with_default(validator_class):
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for prop, sub in properties.items():
                if isinstance(sub, dict) and "default" in sub and prop not in instance:
                    instance[prop] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


_Validator = _extend_with_default(jsonschema.Draft7Validator)


def _describe(err: jsonschema.ValidationError) -> str:
    path = ".".join(str(p) for p in err.absolute_path) or "(top level)"
    s = err.schema if isinstance(err.schema, dict) else {}
    allowed = []
    if "enum" in s:
        allowed.append("one of " + ", ".join(map(str, s["enum"])))
    lo = s.get("minimum", s.get("exclusiveMinimum"))
    hi = s.get("maximum", s.get("exclusiveMaximum"))
    if lo is not None or hi is not None:
        lb = "(" if "exclusiveMinimum" in s else "["
        ub = ")" if "exclusiveMaximum" in s else "]"
        allowed.append(f"range {lb}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{ub}")
    if "type" in s and err.validator == "type":
        allowed.append(f"type {s['type']}")
    if err.validator == "additionalProperties":
        allowed.append("allowed keys: " + ", ".join(sorted(s.get("properties", {}))))
    tail = f" (allowed: {'; '.join(allowed)})" if allowed else ""
    return f"invalid setting {path}: {err.message}{tail}"


_CHECKS: list[Callable[[dict], None]] = []


def register_check(fn: Callable[[dict], None]) -> Callable[[dict], None]:
    """Register a cross-field check ``fn(cfg)`` that raises ConfigError."""
    _CHECKS.append(fn)
    return fn


def _parse_cli(value):
    """Command-line values may arrive as strings ('0', 'true'): read them as YAML."""
    if isinstance(value, dict) or hasattr(value, "items"):
        return {k: _parse_cli(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_parse_cli(v) for v in value]
    if isinstance(value, str):
        try:
            return yaml.safe_load(value)
        except yaml.YAMLError:
            return value
    return value


def resolve(raw: dict, overrides: dict | None = None, schema: dict | None = None) -> dict:
    """Apply the scale preset, then the user's overrides; validate, fill defaults, check.

    Precedence, lowest first: the configuration file, ``scales.<scale>`` of it,
    the overrides (``snakemake --config``), so a command-line value always wins.
    """
    overrides = _parse_cli(dict(overrides or {}))
    raw = deep_merge(raw, overrides)
    scale = raw.get("scale", "quick")
    scales = raw.get("scales", {})
    if not isinstance(scales, dict) or scale not in scales:
        raise ConfigError(
            f"invalid setting scale: {scale!r} (allowed: one of {', '.join(sorted(scales)) or 'none defined'})"
        )
    cfg = deep_merge(deep_merge(raw, scales[scale]), overrides)
    schema = schema or load_schema()
    errors = sorted(_Validator(schema).iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        raise ConfigError("\n".join(_describe(e) for e in errors))
    # import the stages' cross-field checks
    from . import checks  # noqa: F401

    for fn in _CHECKS:
        fn(cfg)
    return cfg


def load(path: Path | str = DEFAULT_CONFIG, overrides: dict | None = None) -> dict:
    raw = yaml.safe_load(Path(path).read_text())
    return resolve(raw, overrides)
