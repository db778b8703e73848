"""The study kinds by name (``studies/<name>/`` says its kind, ``studies.runs.STUDIES``): each
draws its figures from the runs (``figures``) and states the paper's trends about them
(``claims``, pure: ``studies.claims``)."""
from dataclasses import dataclass

from base.registry import Registry

from .. import claims as C
from . import barrier_types, cables, drag_law, failure_stiffness, failure_strength, slope, solid_fraction, twins


@dataclass(frozen=True)
class StudyKind:
    figures: object      # (done, out_dir, written) -> None; appends the figures' paths to written
    claims: object       # (done, expected_n) -> [Claim]


STUDY_KINDS = Registry("study kind")
STUDY_KINDS.register("slope", StudyKind(slope.figures, C.slope_claims))
STUDY_KINDS.register("solid_fraction", StudyKind(solid_fraction.figures, C.solid_fraction_claims))
STUDY_KINDS.register("failure_strength", StudyKind(failure_strength.figures, C.failure_strength_claims))
STUDY_KINDS.register("failure_stiffness", StudyKind(failure_stiffness.figures, C.failure_stiffness_claims))
STUDY_KINDS.register("barrier_types", StudyKind(barrier_types.figures, C.barrier_types_claims))
STUDY_KINDS.register("cables", StudyKind(cables.figures, C.cables_claims))
STUDY_KINDS.register("drag_law", StudyKind(drag_law.figures, C.drag_law_claims))
STUDY_KINDS.register("twins", StudyKind(twins.figures, C.twins_claims))
