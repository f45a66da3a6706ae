"""The public API's boundary: pybind11's own argument errors become mccd errors.

When no overload of a compiled function accepts the arguments (a string where a number or an
array belongs, an integer beyond 64 bits), pybind11 raises a bare ``TypeError`` before any mccd
code runs. `guard` wraps a function of ``mccd._core`` so that this error is an
`InvalidInputError` (code ``invalid-argument``) naming the function and what it was given; every
other error passes through unchanged. Values that convert (NaN, out-of-range numbers) are checked
by the C++ core itself.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

from mccd import _core

__all__ = ["guard", "guard_class", "integer", "is_argument_error", "real"]

F = TypeVar("F", bound=Callable[..., Any])

# The messages of pybind11's dispatcher when no overload accepts the arguments.
_ARGUMENT_ERRORS = ("incompatible function arguments", "incompatible constructor arguments")


def is_argument_error(exc: BaseException) -> bool:
    """Whether ``exc`` is pybind11's refusal of a call's arguments."""
    return type(exc) is TypeError and any(text in str(exc) for text in _ARGUMENT_ERRORS)


def _describe(args: tuple[Any, ...], kwargs: dict[str, Any]) -> str:
    def short(value: Any) -> str:
        text = repr(value)
        return f"{type(value).__name__} {text[:40]}{'...' if len(text) > 40 else ''}"

    return ", ".join([short(a) for a in args] + [f"{k}={short(v)}" for k, v in kwargs.items()])


def guard(function: F, name: str | None = None, method: bool = False) -> F:
    """``function`` with pybind11's argument TypeError raised as InvalidInputError. For a method
    (``method=True``) the first argument, ``self``, is left out of the message: in ``__init__`` it
    is not constructed yet, and its repr would read uninitialised memory."""
    label = name or getattr(function, "__name__", "function")

    @functools.wraps(function)
    def guarded(*args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except TypeError as exc:
            if not is_argument_error(exc):
                raise
            signature = str(exc).split("\n", 1)[-1].split("\n\nInvoked with", 1)[0].strip()
            given = _describe(args[1:] if method else args, kwargs)
            raise _core.InvalidInputError(
                f"{label}: arguments of the wrong type ({given}); accepted: {signature}",
                _core.ErrorCode.INVALID_ARGUMENT,
            ) from None

    return guarded  # type: ignore[return-value]


# pybind11's own members of every class, not part of the API.
_INTERNAL_MEMBERS = frozenset({"_pybind11_conduit_v1_"})


def guard_class(cls: type) -> None:
    """Guard, in place, a compiled class's constructor, methods and property setters (`guard`).
    Dunder methods other than ``__init__`` are left alone (pybind11 and Python call them)."""
    for member, value in list(vars(cls).items()):
        label = f"{cls.__name__}.{member}" if member != "__init__" else cls.__name__
        if member in _INTERNAL_MEMBERS or (member.startswith("__") and member != "__init__"):
            continue
        if type(value).__name__ == "instancemethod":
            setattr(cls, member, guard(value, label, method=True))
        elif isinstance(value, property) and value.fset is not None:
            setattr(cls, member, property(value.fget, guard(value.fset, label, method=True), value.fdel, value.__doc__))


#: The range of the core's 64-bit integer settings.
INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1


def integer(value: Any, field: str, low: int = INT64_MIN, high: int = INT64_MAX) -> int:
    """``value`` as an int in [low, high] (a bool is not an integer); InvalidInputError otherwise."""
    if isinstance(value, bool) or (not isinstance(value, int) and not hasattr(value, "__index__")):
        raise _core.InvalidInputError(
            f"{field} must be an integer, got {type(value).__name__} {value!r}",
            _core.ErrorCode.INVALID_ARGUMENT,
            field=field,
        )
    number = int(value.__index__())
    if not low <= number <= high:
        raise _core.InvalidInputError(
            f"{field} must be in [{low}, {high}], got {number}", _core.ErrorCode.OUT_OF_RANGE, field=field
        )
    return number


def real(value: Any, field: str) -> float:
    """``value`` as a float that is not NaN (ranges are the core's to check); InvalidInputError otherwise."""
    if isinstance(value, bool) or (not isinstance(value, (int, float)) and not hasattr(value, "__float__")):
        raise _core.InvalidInputError(
            f"{field} must be a number, got {type(value).__name__} {value!r}",
            _core.ErrorCode.INVALID_ARGUMENT,
            field=field,
        )
    try:
        number = float(value)
    except (OverflowError, ValueError, TypeError):
        raise _core.InvalidInputError(
            f"{field} must be a number, got {value!r}", _core.ErrorCode.OUT_OF_RANGE, field=field
        ) from None
    if number != number:
        raise _core.InvalidInputError(f"{field} must not be NaN", _core.ErrorCode.NOT_FINITE, field=field)
    return number
