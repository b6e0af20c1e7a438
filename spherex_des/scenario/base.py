"""Shared pieces of the scenario schema: the strict base model and the field helper.

Every key of a scenario carries its unit in its name and, for the generated reference
(``docs/scenarios.md``), in the ``unit`` entry of its field metadata.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field
from pydantic.config import JsonDict


class StrictModel(BaseModel):
    """Base of every scenario section: unknown keys, NaN/inf and type coercion are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False,
                              validate_default=True)


def field(default: Any, description: str, unit: str = "", **constraints: Any) -> Any:
    """Declare a scenario key with its default, meaning and unit.

    Parameters
    ----------
    default : Any
        Default value (use ``...`` for required keys).
    description : str
        One-line meaning, shown in ``docs/scenarios.md``.
    unit : str
        Unit symbol (``m``, ``s``, ``kg``, ``Hz``, ``dBm``...), empty for dimensionless keys.
    **constraints
        Passed to :func:`pydantic.Field` (``gt``, ``ge``, ``le``, ``min_length``...).
    """
    extra: JsonDict | None = {"unit": unit} if unit else None
    if isinstance(default, list | dict):
        return Field(default_factory=lambda: type(default)(default), description=description,
                     json_schema_extra=extra, **constraints)
    return Field(default, description=description, json_schema_extra=extra, **constraints)
