"""A small named registry for the coupling's model families (drag laws, porosity methods,
buoyancy models): register by name, look up by name; an unknown name is a ParameterError that
lists the valid names."""
from sim.validate import ParameterError


class Registry:
    """Name -> object for one family ("drag law", "porosity method", ...)."""

    def __init__(self, kind):
        self.kind = kind
        self._items = {}

    def register(self, name, obj=None):
        """Register obj under name; without obj, a decorator."""
        if not isinstance(name, str) or not name:
            raise ParameterError(f"{self.kind} name={name!r}: must be a non-empty string")

        def add(o):
            if name in self._items:
                raise ParameterError(f"{self.kind} {name!r} is already registered")
            self._items[name] = o
            return o
        return add if obj is None else add(obj)

    def get(self, name):
        try:
            return self._items[name]
        except (KeyError, TypeError):
            raise ParameterError(f"{self.kind}={name!r}: valid choices are {self.names()}") from None

    def names(self):
        return sorted(self._items)

    def __contains__(self, name):
        return name in self._items

    def __repr__(self):
        return f"Registry({self.kind!r}, {self.names()})"
