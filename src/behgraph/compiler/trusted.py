"""Building pydantic models from values the compiler made itself, without re-validating them.

The parser and the planner create tens of thousands of small models whose every field they
have just computed, with the declared types. Validating them again costs about as much as the
lark parse itself; `trusted` does what pydantic's `model_construct` does, minus its handling of
defaults and aliases (every field must be given, by field name). Tests compare the results with
validated models (the JSON round-trip tests of the AST and the Schedule).
"""

from __future__ import annotations

from typing import Any, TypeVar

from pydantic import BaseModel

Model = TypeVar("Model", bound=BaseModel)

_new_object = object.__new__
_set_slot = object.__setattr__


# One fields-set per class, shared by its trusted instances: every field is given, so the set
# is all of them, and the only thing pydantic does to it (add the name of a field being
# assigned) leaves it unchanged.
_FIELDS_SET: dict[type, set[str]] = {}


def trusted(cls: type[Model], values: dict[str, Any]) -> Model:
    obj = _new_object(cls)
    _set_slot(obj, "__dict__", values)
    fields_set = _FIELDS_SET.get(cls)
    if fields_set is None:
        fields_set = _FIELDS_SET[cls] = set(cls.model_fields)
    _set_slot(obj, "__pydantic_fields_set__", fields_set)
    _set_slot(obj, "__pydantic_extra__", None)
    _set_slot(obj, "__pydantic_private__", None)
    return obj
