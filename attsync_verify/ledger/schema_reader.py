"""The reader behind :mod:`attsync_verify.ledger.schema`: it collects every problem of a document with
its field path, and raises one :class:`SchemaError` that names them all. It also holds the plain-data
helpers that the schema's dataclasses share (reading fields by annotation, and ``as_dict``).
Standard library and :mod:`attsync_verify.errors` only, like the schema.

>>> r = Reader()
>>> r.text({"a": 1}, "a", "figures[0]"), r.problems
('', ['figures[0].a: must be a string, got an integer'])
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import Field, fields, is_dataclass
from types import MappingProxyType
from typing import Any, ClassVar, Literal, TypeVar, overload

from ..errors import ConfigError

__all__ = ["SchemaError", "Reader", "Plain", "read_fields", "frozen", "plain", "json_problem", "is_number",
           "kind_of", "join_path", "MAX_PROBLEMS"]

MAX_PROBLEMS = 20
_Value = TypeVar("_Value")


class SchemaError(ConfigError):
    """Data that does not match the report schema; ``problems`` lists each one with its field path."""

    def __init__(self, problems: list[str], *, source: str = "") -> None:
        self.problems = list(problems)
        head = f"{source}: " if source else ""
        more = f" (and {len(problems) - MAX_PROBLEMS} more)" if len(problems) > MAX_PROBLEMS else ""
        super().__init__(head + "; ".join(problems[:MAX_PROBLEMS]) + more)


class Reader:
    """Collects problems while reading; every helper returns a usable placeholder on failure."""

    def __init__(self) -> None:
        self.problems: list[str] = []

    def fail(self, path: str, msg: str) -> None:
        self.problems.append(f"{path}: {msg}" if path else msg)

    def obj(self, data: Any, path: str, known: tuple[str, ...]) -> dict:
        if not isinstance(data, dict):
            self.fail(path, f"must be an object, got {kind_of(data)}")
            return {}
        for k in data:
            if k not in known:
                self.fail(join_path(path, k), "unknown key")
        return data

    def text(self, d: dict, key: str, path: str, *, default: str | None = None, nonempty: bool = False) -> str:
        if key not in d:
            if default is None:
                self.fail(join_path(path, key), "missing")
                return ""
            return default
        v = d[key]
        if not isinstance(v, str):
            self.fail(join_path(path, key), f"must be a string, got {kind_of(v)}")
            return ""
        if nonempty and not v.strip():
            self.fail(join_path(path, key), "must not be empty")
        return v

    def opt_str(self, d: dict, key: str, path: str) -> str | None:
        v = d.get(key)
        if v is not None and not isinstance(v, str):
            self.fail(join_path(path, key), f"must be a string or null, got {kind_of(v)}")
            return None
        return v

    def choice(self, d: dict, key: str, path: str, options: tuple[str, ...], *, default: str | None = None) -> str:
        if key not in d:
            if default is None:
                self.fail(join_path(path, key), "missing")
                return options[0]
            return default
        v = d[key]
        if v not in options:
            self.fail(join_path(path, key), f"{v!r} is not one of {', '.join(options)}")
            return default if default is not None else options[0]
        return v

    def number(self, d: dict, key: str, path: str, *, integer: bool = False) -> float | int | None:
        v = d.get(key)
        ok = v is None or (is_number(v) and (not integer or isinstance(v, int)))
        if not ok:
            self.fail(join_path(path, key),
                      f"must be {'an integer' if integer else 'a number'} or null, got {kind_of(v)}")
            return None
        return v

    def seq(self, d: dict, key: str, path: str, *, required: bool = False) -> list:
        if key not in d or (d[key] is None and not required):
            if required:
                self.fail(join_path(path, key), "missing")
            return []
        v = d[key]
        if not isinstance(v, list):
            self.fail(join_path(path, key), f"must be a list, got {kind_of(v)}")
            return []
        return v

    @overload
    def mapping(self, d: dict, key: str, path: str, *, required: bool = False,
                nullable: Literal[False] = False) -> Mapping[str, Any]: ...

    @overload
    def mapping(self, d: dict, key: str, path: str, *, required: bool = False,
                nullable: bool) -> Mapping[str, Any] | None: ...

    def mapping(self, d: dict, key: str, path: str, *, required: bool = False,
                nullable: bool = False) -> Mapping[str, Any] | None:
        if key not in d:
            if required:
                self.fail(join_path(path, key), "missing")
            return None if nullable else frozen({})
        v = d[key]
        if v is None and nullable:
            return None
        if not isinstance(v, dict):
            self.fail(join_path(path, key), f"must be an object{' or null' if nullable else ''}, got {kind_of(v)}")
            return None if nullable else frozen({})
        return frozen(v)

    def axis(self, values: list, path: str, *, allow_text: bool) -> tuple:
        for i, v in enumerate(values):
            if not (v is None or is_number(v) or (allow_text and isinstance(v, str))):
                self.fail(f"{path}[{i}]", f"must be a number{', a string' if allow_text else ''} or null, "
                                          f"got {kind_of(v)}")
                break
        return tuple(values)

    def done(self, value: _Value, *, source: str = "") -> _Value:
        if self.problems:
            raise SchemaError(self.problems, source=source)
        return value


def join_path(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def kind_of(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    return {dict: "an object", list: "a list", str: "a string", int: "an integer", float: "a number"}.get(
        type(v), type(v).__name__)


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def frozen(d: dict) -> Mapping:
    return MappingProxyType(d)


def plain(x: Any) -> Any:
    """A dataclass / mapping / tuple tree as plain JSON data (dicts and lists)."""
    if hasattr(x, "as_dict"):
        return x.as_dict()
    if is_dataclass(x) and not isinstance(x, type):
        return {f.name: plain(getattr(x, f.name)) for f in fields(x)}
    if isinstance(x, Mapping):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    return x


def json_problem(x: Any) -> str | None:
    try:
        json.dumps(x, allow_nan=False)
    except (TypeError, ValueError) as exc:
        return str(exc)
    return None


def read_fields(r: Reader, cls: type, d: dict, path: str, **given: Any) -> dict[str, Any]:
    """Keyword arguments for ``cls`` read from ``d`` by each field's annotation (strings, numbers,
    mappings; required when the field has no default); ``given`` supplies the fields read otherwise."""
    from dataclasses import MISSING

    out = dict(given)
    for f in fields(cls):
        if f.name in out:
            continue
        has_default = f.default is not MISSING or f.default_factory is not MISSING
        if f.name not in d and has_default:
            continue
        kind = f.type
        if kind == "str":
            out[f.name] = r.text(d, f.name, path)
        elif kind == "str | None":
            out[f.name] = r.opt_str(d, f.name, path)
        elif kind in ("int | None", "int"):
            out[f.name] = r.number(d, f.name, path, integer=True)
        elif kind in ("float | None", "int | float"):
            out[f.name] = r.number(d, f.name, path)
        elif kind == "Mapping | None":
            out[f.name] = r.mapping(d, f.name, path, nullable=True)
        elif kind == "Mapping":
            v = r.mapping(d, f.name, path, required=not has_default, nullable=has_default)
            out[f.name] = frozen({}) if v is None else v
        else:  # pragma: no cover - a new field type needs a reader here
            raise TypeError(f"no reader for field {cls.__name__}.{f.name}: {kind}")
        if out[f.name] is None and kind in ("int", "int | float"):
            out.pop(f.name)
    return out


class Plain:
    # every subclass is a dataclass: this tells mypy so (``fields(self)``); no attribute is created here
    __dataclass_fields__: ClassVar[dict[str, Field[Any]]]

    def as_dict(self) -> dict[str, Any]:
        """The plain JSON form (what report.json stores)."""
        return {f.name: plain(getattr(self, f.name)) for f in fields(self)}
