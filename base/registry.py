"""A named registry for a model family (drag laws, porosity methods, barrier types, ...):
register by name, look up by name; an unknown name is a ParameterError that lists the valid
names.

A family is declared here, on the ground floor (``base.families``), and filled by the module
that implements it (its ``provider``), which registers its members when imported. The first
lookup imports the provider, so a description can check a name without its package having
imported the implementations, and nothing on the ground floor imports a package above it."""
import importlib

from .validate import ParameterError


class Registry:
    """Name -> object for one family ("drag law", "porosity method", ...)."""

    def __init__(self, kind, provider=None):
        self.kind = kind
        self.provider = provider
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

    def _loaded(self):
        if self.provider is not None:
            importlib.import_module(self.provider)
        return self._items

    def get(self, name):
        items = self._loaded()
        try:
            return items[name]
        except (KeyError, TypeError):
            raise ParameterError(f"{self.kind}={name!r}: valid choices are {self.names()}") from None

    def names(self):
        return sorted(self._loaded())

    def __contains__(self, name):
        return name in self._loaded()

    def __iter__(self):
        return iter(list(self._loaded()))

    def __repr__(self):
        return f"Registry({self.kind!r}, {self.names()})"
