"""The dispatcher's contract with reporters: declared needs only, each quantity read once."""
import pytest

from sim import reporters as rep


class CountingState(rep.State):
    reads = 0

    def _read_kinetic_energy_J(self):
        CountingState.reads += 1
        return 1.5


class Needs(rep.Reporter):
    name = "needs_energy"
    needs = ("kinetic_energy_J",)

    def report(self, state, writer):
        writer.append(self.name, "kinetic_energy_J", state.kinetic_energy_J, "J")


class Sneaky(rep.Reporter):
    name = "sneaky"
    needs = ()

    def report(self, state, writer):
        writer.append(self.name, "kinetic_energy_J", state.kinetic_energy_J, "J")


class ListWriter:
    def __init__(self):
        self.rows = []

    def append(self, group, key, value, unit):
        self.rows.append((group, key, value, unit))


def test_a_quantity_is_read_once_per_step_for_all_reporters():
    CountingState.reads = 0
    state, writer = CountingState(built=None), ListWriter()
    for r in (Needs(0.1), Needs(0.1)):
        r.report(state.view(r), writer)
    assert CountingState.reads == 1
    assert [row[2] for row in writer.rows] == [1.5, 1.5]


def test_reading_an_undeclared_quantity_names_it():
    state = CountingState(built=None)
    with pytest.raises(AttributeError, match="'sneaky' reads 'kinetic_energy_J'"):
        Sneaky(0.1).report(state.view(Sneaky(0.1)), ListWriter())


def test_unknown_need_is_refused_with_the_valid_ones():
    class Typo(rep.Reporter):
        name = "typo"
        needs = ("kinetic_energy",)

    with pytest.raises(ValueError, match=r"needs \['kinetic_energy'\].*kinetic_energy_J"):
        rep.Dispatcher(None, [Typo(0.1)], ListWriter(), 0.01)


def test_every_default_reporter_declares_real_quantities():
    known = rep.State.quantities()
    for cls in (rep.EnergyReporter, rep.AnchorReactionReporter, rep.BondForceReporter,
                rep.NetDeformationReporter, rep.ImpactReporter, rep.DebrisReporter,
                rep.FluidReporter, rep.SnapshotReporter):
        assert set(cls.needs) <= known, cls.name
