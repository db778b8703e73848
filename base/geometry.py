"""Channel geometry and the tilted gravity of SPEC "Frame" (x down-slope, y bed normal, z across)."""
import math
from dataclasses import dataclass

from .constants import STANDARD_GRAVITY_M_S2 as G_M_S2
from .validate import check_range, positive


@dataclass(frozen=True)
class Channel:
    """The inclined channel: bed y=0, upstream end x=0, side walls z=0 and z=width_m.

    Defaults are the paper's Table 1; height_m is the CFD domain height (SPEC: 2.0 m)."""
    length_m: float = 9.0          # L3
    width_m: float = 1.2           # W = W1
    height_m: float = 2.0          # H (top F4)
    slope_deg: float = 35.0        # theta
    block_length_m: float = 1.2    # L1, debris block at the upstream end
    block_height_m: float = 1.05   # H1
    barrier_x_m: float = 6.0       # L2

    def __post_init__(self):
        for name in ("length_m", "width_m", "height_m", "block_length_m", "block_height_m"):
            positive(f"channel.{name}", getattr(self, name))
        check_range("channel.slope_deg", self.slope_deg, 0.0, 90.0, hi_open=True)
        check_range("channel.block_length_m", self.block_length_m, hi=self.length_m)
        check_range("channel.block_height_m", self.block_height_m, hi=self.height_m)
        # where a barrier stands: between the block and F3 (strictly, when the scene has
        # one: Scene checks); a tank without a barrier may be filled by its block
        check_range("channel.barrier_x_m", self.barrier_x_m, lo=self.block_length_m, hi=self.length_m)

    def gravity_m_s2(self):
        """g = 9.81 (sin theta, -cos theta, 0) m/s^2."""
        t = math.radians(self.slope_deg)
        return (G_M_S2 * math.sin(t), -G_M_S2 * math.cos(t), 0.0)
