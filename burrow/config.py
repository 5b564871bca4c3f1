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
import math
import re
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


# ----------------------------------------------------------------- reading YAML
#: a number as users write it: 16, 0.5, 2e8, 1e-3, 2.0e+8, -.5 (YAML 1.1 reads 2e8 as a string)
NUMBER_RE = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")


class StrictLoader(yaml.SafeLoader):
    """YAML's safe loader that refuses a key given twice in one mapping (plain YAML keeps
    the last silently) and reads ``2e8`` and ``1e-3`` as numbers (YAML 1.2), not strings."""


def _strict_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                "while reading a mapping", node.start_mark,
                f"found the key {key!r} twice (first on line {seen[key] + 1}); a key may be given once",
                key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _strict_mapping)
StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)[eE][-+]?\d+$"), list("-+0123456789."))


def yaml_error_line(err: yaml.YAMLError, source: str) -> str:
    """One line for a YAML error: the file, the line and column, what is wrong."""
    mark = getattr(err, "problem_mark", None) or getattr(err, "context_mark", None)
    where = f", line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    what = " ".join(str(x) for x in (getattr(err, "context", None), getattr(err, "problem", None)) if x) or str(err)
    return f"{source}{where}: {' '.join(what.split())}"


def read_yaml(path: Path | str) -> dict:
    """A configuration file, read strictly (:class:`StrictLoader`); ConfigError in one line
    naming the file (and the line) when it is missing, not a file, not text, or not YAML."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"configuration file {path} does not exist")
    if not path.is_file():
        raise ConfigError(f"configuration file {path} is not a file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"configuration file {path} is not a text (UTF-8 YAML) file") from None
    try:
        data = yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as err:
        raise ConfigError(f"invalid configuration file {yaml_error_line(err, str(path))}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"configuration file {path}: the top level is a {type(data).__name__}, not a mapping of settings")
    return data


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
            return yaml.load(value, Loader=StrictLoader)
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


def merge_set_entries(entries: Iterable[str]) -> str | None:
    """Several ``set=`` entries as one: merged, or refused naming both when they give
    one key two values (Snakemake's ``--config`` keeps only the last silently)."""
    entries = list(entries)
    if not entries:
        return None
    seen: dict[str, tuple[object, str]] = {}
    for entry in entries:
        for path, value in _leaves(parse_set(entry)):
            key = ".".join(path)
            if key in seen and seen[key][0] != value:
                raise ConfigError(
                    f"invalid setting {key}: set twice, to {seen[key][0]!r} in set={seen[key][1]!r} and to "
                    f"{value!r} in set={entry!r} (allowed: one value per key; give it in one set= entry)")
            seen.setdefault(key, (value, entry))
    return " ".join(entries)


def _leaves(d: dict, path: tuple = ()):
    """(key path, value) of every leaf of nested dicts (a dict value is a branch)."""
    for k, v in d.items():
        if isinstance(v, dict) and v:
            yield from _leaves(v, (*path, str(k)))
        else:
            yield (*path, str(k)), v


def _get(d, path):
    for p in path:
        if not isinstance(d, dict) or p not in d:
            return _MISSING
        d = d[p]
    return d


_MISSING = object()


def _subschema(s: dict, root: dict) -> dict:
    while isinstance(s, dict) and "$ref" in s:
        s = root.get("definitions", {}).get(s["$ref"].rsplit("/", 1)[-1], {})
    return s if isinstance(s, dict) else {}


def _types(s: dict) -> set:
    t = s.get("type")
    return set(t) if isinstance(t, list) else ({t} if t else set())


def coerce(value, s: dict, root: dict):
    """Read values as the schema expects them: a number written ``2e8``, ``1e-3`` or
    ``2.0e+8`` (a string to YAML 1.1) as a number where a number is expected, an integral
    float (``2.0e+3``) as an integer where an integer is, and a number (``2024``) as a
    string where only a string is (a folder name). Works in place on dicts and lists."""
    s = _subschema(s, root)
    t = _types(s)
    numeric = t & {"number", "integer"}
    if isinstance(value, str) and numeric and "string" not in t and NUMBER_RE.match(value.strip()):
        x = float(value)
        return int(x) if "integer" in t and "number" not in t and x.is_integer() else x
    if (isinstance(value, float) and t == {"integer"} or t == {"integer", "null"}) and isinstance(value, float) \
            and math.isfinite(value) and value.is_integer():
        return int(value)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and "string" in t and not numeric \
            and "enum" not in s and math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        props = s.get("properties", {})
        extra = s.get("additionalProperties")
        for k in list(value):
            sub = props.get(k, extra if isinstance(extra, dict) else None)
            if isinstance(sub, dict):
                value[k] = coerce(value[k], sub, root)
    elif isinstance(value, list) and isinstance(s.get("items"), dict):
        for i, v in enumerate(value):
            value[i] = coerce(v, s["items"], root)
    return value


def non_finite(cfg, path: tuple = ()) -> list[str]:
    """One line per NaN or +-inf anywhere in the settings (every numeric key)."""
    out = []
    if isinstance(cfg, dict):
        for k, v in cfg.items():
            out += non_finite(v, (*path, str(k)))
    elif isinstance(cfg, list):
        for i, v in enumerate(cfg):
            out += non_finite(v, (*path, str(i)))
    elif isinstance(cfg, float) and not math.isfinite(cfg):
        out.append(f"invalid setting {'.'.join(path)}: {cfg} is not a finite number (allowed: a finite number)")
    return out


def _partial(schema):
    """The schema with nothing required and no defaults: what a scale preset may set."""
    if isinstance(schema, dict):
        return {k: _partial(v) for k, v in schema.items() if k not in ("required", "default")}
    if isinstance(schema, list):
        return [_partial(v) for v in schema]
    return schema


def check_scales(scales, schema: dict) -> list[str]:
    """Every preset under ``scales:`` (not only the one in use): its name one of the
    scales, its keys and types those of the schema (a typo under ``scales:`` is refused)."""
    if not isinstance(scales, dict):
        return [f"invalid setting scales: {scales!r} (allowed: type object)"]
    names = sorted(schema["properties"]["scale"].get("enum", []))
    partial = _partial(schema)
    lines = []
    for name, preset in scales.items():
        if names and name not in names:
            close = difflib.get_close_matches(str(name), names, n=1)
            hint = f"; did you mean {close[0]}?" if close else ""
            lines.append(f"invalid setting scales.{name}: unknown scale preset (allowed keys: {', '.join(names)}{hint})")
            continue
        if not isinstance(preset, dict):
            lines.append(f"invalid setting scales.{name}: {preset!r} (allowed: type object)")
            continue
        preset = coerce(copy.deepcopy(preset), schema, schema)
        for err in sorted(jsonschema.Draft7Validator(partial).iter_errors(preset), key=lambda e: list(e.absolute_path)):
            err.path.appendleft(name)
            err.path.appendleft("scales")
            lines.append(_describe(err))
        lines += non_finite(preset, ("scales", str(name)))
    return lines


def precedence(file_cfg: dict, overrides: dict | None, scale: str, source: str = "config/config.yaml") -> list[str]:
    """One line per value of the configuration file that the scale preset or the command
    line (``--config``, ``set=``) overrides: which value wins, and from where."""
    file_cfg = file_cfg or {}
    over = _overrides(overrides)
    preset = ((file_cfg.get("scales") or {}).get(scale) or {}) if isinstance(file_cfg.get("scales"), dict) else {}
    keys = {}
    for path, value in _leaves(preset) if isinstance(preset, dict) else ():
        keys[path] = (value, f"scales.{scale}")
    for path, value in _leaves(over):
        if path[0] not in ("results_root", "scale", "measured", SET_KEY) and path[0] != "scales":
            keys[path] = (value, "the command line")
    lines = []
    for path, (value, where) in keys.items():
        base = _get(file_cfg, path)
        if base is _MISSING or base == value or isinstance(base, dict):
            continue
        via = ""
        if where == "the command line" and _get(preset, path) is not _MISSING and _get(preset, path) != value:
            via = f", scales.{scale} {_get(preset, path)!r}"
        lines.append(f"setting {'.'.join(path)} = {value!r} from {where} (overrides {base!r} in {source}{via})")
    return lines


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
    schema = schema or load_schema()
    cli_scales = overrides.get("scales")
    if isinstance(cli_scales, dict) and any(k != scale for k in cli_scales):
        other = sorted(str(k) for k in cli_scales if k != scale)
        raise ConfigError(f"invalid setting scales.{other[0]}: set on the command line, but the scale in use is "
                          f"{scale!r}, so it would change nothing (allowed: scales.{scale}.KEY, or the key itself)")
    lines = check_scales(scales, schema)
    if lines:  # the preset's own lines, not again as the merged settings' errors
        raise ConfigError("\n".join(dict.fromkeys(lines)))
    cfg = deep_merge(deep_merge(raw, scales[scale]), overrides)
    cfg = coerce(cfg, schema, schema)
    lines = non_finite({k: v for k, v in cfg.items() if k != "scales"})
    bad = {ln.split(":", 1)[0] for ln in lines}
    errors = sorted(_Validator(schema).iter_errors(cfg), key=lambda e: list(e.absolute_path))
    lines += [_describe(e) for e in errors if not (e.absolute_path and e.absolute_path[0] == "scales")
              and f"invalid setting {'.'.join(str(x) for x in e.absolute_path)}" not in bad]
    if lines:
        raise ConfigError("\n".join(dict.fromkeys(lines)))
    for fn in all_checks() if checks is None else checks:
        fn(cfg)
    return cfg


def load(path: Path | str = DEFAULT_CONFIG, overrides: dict | None = None,
         checks: Iterable[Callable[[dict], None]] | None = None) -> dict:
    """Read a configuration file and :func:`resolve` it (``checks`` as there)."""
    return resolve(read_yaml(path), overrides, checks=checks)
