"""Scene-script parameters from YADE's ``readParamsFromTable``: a ``yade-batch`` table row or
the defaults, unknown columns rejected, presets applied under explicit columns."""
import os

from base.validate import ParameterError, check_choice

MAX_STEPS_ENV = "DEBRISFLOW_MAX_STEPS"   # caps a run's steps (the scene smoke tests set it)


def read_params(defaults, presets=None):
    """Return {name: value}. ``defaults`` names every accepted column; a ``preset`` column
    (if ``presets`` is given) selects a dict of values that explicit columns override."""
    import yade.params
    from yade.utils import readParamsFromTable
    try:
        readParamsFromTable(noTableOk=True, unknownOk=False, **defaults)
    except NameError as err:
        raise ParameterError(f"{err}; valid columns are {sorted(defaults)}") from None
    values = {k: getattr(yade.params.table, k) for k in defaults}
    if presets is None:
        return values
    check_choice("preset", values["preset"], presets)
    explicit = set()
    if os.environ.get("YADE_BATCH"):
        from yade.utils import TableParamReader
        file_name, line = os.environ["YADE_BATCH"].split(":")
        explicit = set(TableParamReader(file_name).paramDict()[int(line)])
    merged = dict(values)
    for key, value in presets[values["preset"]].items():
        if key not in defaults:
            raise ParameterError(f"preset {values['preset']!r} sets unknown parameter {key!r}")
        if key not in explicit:
            merged[key] = value
    return merged


def max_steps():
    """The step cap from DEBRISFLOW_MAX_STEPS, or None."""
    raw = os.environ.get(MAX_STEPS_ENV, "")
    if not raw:
        return None
    if not raw.isdigit() or int(raw) < 1:
        raise ParameterError(f"{MAX_STEPS_ENV}={raw!r}: must be a positive integer")
    return int(raw)
