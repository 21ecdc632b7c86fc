"""Loading configuration files into validated models.

Every configuration file (worlds, plant settings, scenarios, bus profiles) is YAML read into a
pydantic model. A bad file is rejected before anything starts, with one message that names the
file, the path of the offending field (``obstacles.2.size``) and the reason.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

import pydantic
import yaml

Model = TypeVar("Model", bound=pydantic.BaseModel)


class ConfigError(ValueError):
    """A configuration file or value that cannot be used; the message says where and why."""


class Strict(pydantic.BaseModel):
    """Base for configuration models: unknown keys are errors, NaN and infinity are refused."""

    model_config = pydantic.ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


def field_path(location: tuple[Any, ...]) -> str:
    """``('obstacles', 2, 'box', 'size')`` -> ``obstacles.2.size`` (union tags left out)."""
    return ".".join(str(part) for part in location if not _is_union_tag(part)) or "<top level>"


def _is_union_tag(part: Any) -> bool:
    # pydantic puts the chosen member of a tagged union in the location, e.g. 'box' or
    # 'function-after[...]'; a user never wrote those.
    return isinstance(part, str) and (part.startswith(("function-", "tagged-union[")) or "[" in part)


def describe(error: pydantic.ValidationError, source: str) -> ConfigError:
    """One readable ConfigError from a pydantic ValidationError, naming ``source``."""
    lines = [
        f"{source}: {field_path(item['loc'])}: {item['msg']}"
        + (f" (got {item['input']!r})" if _short(item.get("input")) else "")
        for item in error.errors()
    ]
    return ConfigError("\n".join(lines))


def _short(value: Any) -> bool:
    return isinstance(value, (int, float, str, bool)) and len(repr(value)) <= 60


def validate(model: type[Model], data: Any, source: str = "<configuration>") -> Model:
    """``model`` built from plain data; errors name ``source`` and the field path."""
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as error:
        raise describe(error, source) from None


def load(model: type[Model], path: str | Path) -> Model:
    """``model`` read from the YAML file at ``path``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except OSError as error:
        raise ConfigError(f"{path}: cannot be read ({error.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{path}: not valid YAML{where}: {getattr(error, 'problem', error)}") from None
    return validate(model, {} if data is None else data, str(path))
