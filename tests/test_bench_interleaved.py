"""Tier 1: bench.paper_profile.interleaved, the windows of the interleaved benches as result rows."""
import pytest

from bench.paper_profile import interleaved


def test_each_variant_gets_its_median_window_and_the_ratios_to_the_first_variant_per_repeat():
    times = {None: [10.0, 12.0, 11.0], 16: [20.0, 18.0, 33.0]}       # ms a step, by round
    calls = []

    def window(v):
        calls.append(v)
        return {"wall_ms_step": times[v][sum(c == v for c in calls) - 1]}
    rows = interleaved([None, 16], window, 3, "over_first", name=lambda v: "auto" if v is None else str(v))
    assert calls == [None, 16] * 3                                     # round by round
    assert rows["auto"]["wall_ms_step"] == 11.0 and rows["auto"]["over_first"] == 1.0
    assert rows["16"]["wall_ms_step"] == 20.0 and rows["16"]["wall_ms_step_all"] == [20.0, 18.0, 33.0]
    assert rows["16"]["over_first"] == pytest.approx(2.0)             # 20/10, 18/12, 33/11: 2.0, 1.5, 3.0
    assert rows["16"]["over_first_range"] == pytest.approx([1.5, 3.0])
