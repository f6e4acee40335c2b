"""The building blocks of the config models: a strict, frozen base model and the
number and name fields every section uses."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field

__all__ = ["Number", "PositiveFloat", "Integer", "Name"]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _not_a_bool(value):
    if isinstance(value, bool):
        raise ValueError("expected a number, got a boolean")
    return value


#: A number (YAML's true/false are not numbers here).
Number = Annotated[float, BeforeValidator(_not_a_bool)]
PositiveFloat = Annotated[Number, Field(gt=0)]
Integer = Annotated[int, BeforeValidator(_not_a_bool)]
#: A law's name, which names its CSV file.
Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")]
