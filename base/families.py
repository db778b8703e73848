"""The model families a scene chooses from by name, and their defaults. Each registry is filled
by its provider module (``base.registry``); every family has a ``none`` member where doing
nothing is a valid model."""
from .registry import Registry

DRAG_LAWS = Registry("drag law", provider="coupling.drag")
POROSITY_METHODS = Registry("porosity method", provider="coupling.porosity")
BUOYANCY_MODELS = Registry("buoyancy model", provider="coupling.buoyancy")
SMOOTHING_MODELS = Registry("smoothing model", provider="coupling.smoothing")
BARRIER_TYPES = Registry("barrier type", provider="barrier_builders.barrier_types")
BOND_LAWS = ("parallel_bond", "wire")      # barrier_builders.place
DRAG_RESPONSES = ("held", "per_step")       # sim.engines.coupling

DEFAULT_DRAG = "koch_hill"
DEFAULT_POROSITY = "caps"
DEFAULT_BUOYANCY = "archimedes"
DEFAULT_SMOOTHING = "none"
DEFAULT_DRAG_RESPONSE = "held"
