"""The pipeline configuration: one YAML file, scale presets, a JSON schema.

The schema is split by stage (``config/schema/*.yaml``, one top-level key each)
and merged here, so every stage documents its own settings (type, range,
default, description). Loading a configuration:

1. read ``config/config.yaml`` (or the file given) and the command-line overrides
   (Snakemake has already merged ``--config`` into the dictionary it passes); a
   ``set="engine.mpi_ranks=16 contact.friction_deg=30"`` override sets nested keys
   by their dotted path (Snakemake's ``--config`` takes top-level keys only);
2. deep-merge ``scales[<scale>]`` over it, so any setting can depend on the scale;
3. validate against the merged schema, filling defaults;
4. run the cross-field checks handed over by the caller (``checks=``; the stages'
   checks are collected above the stages, in the top-level module
   ``stage_checks``, which imports this module, not the other way round:
   nothing under ``burrow/`` imports a stage).

Errors are raised as :class:`ConfigError` with the key path and the allowed values.
"""
from __future__ import annotations

import copy
import difflib
from pathlib import Path
import shlex
from typing import Any, Callable, Iterable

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


def _unknown_keys(err: jsonschema.ValidationError) -> list[str]:
    """One line per key that the schema does not know (a typo), naming the keys it knows."""
    s = err.schema if isinstance(err.schema, dict) else {}
    known = sorted(s.get("properties", {}))
    extra = [k for k in err.instance if k not in known] if isinstance(err.instance, dict) else []
    lines = []
    for key in extra:
        path = ".".join([*(str(p) for p in err.absolute_path), str(key)])
        close = difflib.get_close_matches(str(key), known, n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        lines.append(f"invalid setting {path}: unknown setting (allowed keys: {', '.join(known)}{hint})")
    return lines


def _describe(err: jsonschema.ValidationError) -> str:
    path = ".".join(str(p) for p in err.absolute_path) or "(top level)"
    s = err.schema if isinstance(err.schema, dict) else {}
    if err.validator == "additionalProperties" and _unknown_keys(err):
        return "\n".join(_unknown_keys(err))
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
    """Register a cross-field check ``fn(cfg)`` that raises ConfigError (see stage_checks)."""
    _CHECKS.append(fn)
    return fn


def registered_checks() -> tuple[Callable[[dict], None], ...]:
    """The checks registered so far (by the stage modules imported so far)."""
    return tuple(_CHECKS)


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


SET_KEY = "set"
_SET_FORM = "space-separated KEY.PATH=VALUE items, e.g. set=\"engine.mpi_ranks=16 contact.friction_deg=30\""


def parse_set(text) -> dict:
    """``"engine.mpi_ranks=16 contact.friction_deg=30"`` -> nested overrides.

    Values are read as YAML (``16`` an integer, ``[1, 2]`` a list, ``null``);
    the keys are validated later, like every other setting.
    """
    if not isinstance(text, str):
        raise ConfigError(f"invalid setting {SET_KEY}: {text!r} (allowed: {_SET_FORM})")
    try:
        items = shlex.split(text)
    except ValueError as err:
        raise ConfigError(f"invalid setting {SET_KEY}: {err} in {text!r} (allowed: {_SET_FORM})") from None
    out: dict = {}
    for item in items:
        key, eq, value = item.partition("=")
        path = key.split(".")
        if not eq or not all(p.strip() for p in path):
            raise ConfigError(f"invalid setting {SET_KEY}: {item!r} (allowed: {_SET_FORM})")
        node = out
        for p in path[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ConfigError(f"invalid setting {SET_KEY}: {key!r} sets a value and a key below it")
        node[path[-1]] = _parse_cli(value)
    return out


def _overrides(overrides: dict | None) -> dict:
    """Command-line overrides with the ``set=`` entry expanded (it wins over the rest)."""
    overrides = dict(overrides or {})
    over = _parse_cli({k: v for k, v in overrides.items() if k != SET_KEY})
    if SET_KEY in overrides:
        over = deep_merge(over, parse_set(overrides[SET_KEY]))
    return over


def all_checks() -> tuple[Callable[[dict], None], ...]:
    """The cross-field checks registered so far: those of the stage modules imported
    so far (``import stage_checks`` registers every stage's; this module imports no
    stage, so it cannot collect them itself; the Snakefile passes ``stage_checks.ALL``)."""
    return registered_checks()


def resolve(raw: dict, overrides: dict | None = None, schema: dict | None = None,
            checks: Iterable[Callable[[dict], None]] | None = None) -> dict:
    """Apply the scale preset, then the user's overrides; validate, fill defaults, check.

    Precedence, lowest first: the configuration file, ``scales.<scale>`` of it,
    the overrides (``snakemake --config``), so a command-line value always wins.
    ``checks``: the cross-field checks to run after the schema, each raising
    ConfigError; None = every check registered so far (:func:`all_checks`;
    every stage's once ``stage_checks`` is imported), ``()`` = schema only.
    """
    raw = dict(raw)
    if SET_KEY in (overrides or {}):
        raw.pop(SET_KEY, None)  # Snakemake has merged --config into the file's keys too
    if SET_KEY in raw:
        raise ConfigError(f"invalid setting {SET_KEY}: a command-line entry, not a file key "
                          f"(allowed: --config {SET_KEY}=\"KEY.PATH=VALUE ...\"; in the file, write the nested keys)")
    overrides = _overrides(overrides)
    raw = deep_merge(raw, overrides)
    scale = raw.get("scale", "quick")
    scales = raw.get("scales", {})
    if not isinstance(scales, dict) or not isinstance(scale, str) or scale not in scales:
        names = ", ".join(sorted(scales)) if isinstance(scales, dict) else ""
        raise ConfigError(f"invalid setting scale: {scale!r} (allowed: one of {names or 'none defined'})")
    if not isinstance(scales[scale], dict):
        raise ConfigError(f"invalid setting scales.{scale}: {scales[scale]!r} (allowed: type object)")
    cfg = deep_merge(deep_merge(raw, scales[scale]), overrides)
    schema = schema or load_schema()
    errors = sorted(_Validator(schema).iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        raise ConfigError("\n".join(_describe(e) for e in errors))
    for fn in all_checks() if checks is None else checks:
        fn(cfg)
    return cfg


def load(path: Path | str = DEFAULT_CONFIG, overrides: dict | None = None,
         checks: Iterable[Callable[[dict], None]] | None = None) -> dict:
    """Read a configuration file and :func:`resolve` it (``checks`` as there)."""
    raw = yaml.safe_load(Path(path).read_text())
    return resolve(raw, overrides, checks=checks)
