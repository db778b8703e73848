"""Validity checks for scene parameters: each failure names the parameter, the value and the range."""
import math


class ParameterError(ValueError):
    """A scene or builder parameter outside its allowed range or choices."""


def check_range(name, value, lo=None, hi=None, lo_open=False, hi_open=False, allow_inf=False):
    """Return ``value`` if lo <= value <= hi (open ends where asked), else raise ParameterError."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}={value!r}: must be a number") from None
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ParameterError(f"{name}={value!r}: must be finite")
    bad_lo = lo is not None and (v <= lo if lo_open else v < lo)
    bad_hi = hi is not None and (v >= hi if hi_open else v > hi)
    if bad_lo or bad_hi:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        raise ParameterError(f"{name}={value!r}: allowed range is {left}{lo_s}, {hi_s}{right}")
    return value


def positive(name, value):
    return check_range(name, value, lo=0.0, lo_open=True)


def non_negative(name, value):
    return check_range(name, value, lo=0.0)


def check_int(name, value, lo=None, hi=None):
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ParameterError(f"{name}={value!r}: must be an integer")
    check_range(name, value, lo, hi)
    return value


def check_choice(name, value, choices):
    if value not in choices:
        raise ParameterError(f"{name}={value!r}: valid choices are {sorted(choices)}")
    return value
