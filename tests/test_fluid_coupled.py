"""Coupled mode: one persistent debrisInterFoam driven through the socket protocol.

Round trips (the fields sent come back consistent), exact landing on the target times, water
conservation while epsf changes in time, and failures that must surface within seconds with the
solver's log: killed, stopped (hung), diverged, refused input, malformed messages.
"""
import os
import signal
import struct
import time

import numpy as np
import pytest

from base.fluid import FluidSpec
from fluid import FluidClient, FluidSolverError, write_box_case
from fluid.case import Patch
from fluid.client import HEADER, MAGIC, STEP, VERSION
from fluid.testing import require_solver

G = 9.81


def column_case(path, fluid=None, water_height=0.1, n=(10, 20, 1), size=(0.1, 0.2, 0.01)):
    patches = {"ymax": Patch("atmosphere", "atmosphere"),
               "zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    return write_box_case(path, size, n, (0.0, -G, 0.0), fluid or FluidSpec(p_solver="PCG"),
                          patches, water_boxes=[((0, size[0] / 2), (0, water_height),
                                                 (0, size[2]))])


def fields(n, epsf=1.0, ksl=0.0, us=(0.0, 0.0, 0.0)):
    return (np.full(n, float(epsf)), np.full(n, float(ksl)), np.tile(np.asarray(us, float), (n, 1)))


def test_handshake_and_landing_on_target_times(tmp_path):
    require_solver()
    fc = column_case(tmp_path / "c")
    with FluidClient(fc) as fl:
        # the handshake centres were checked against the case writer's prediction
        assert fl.n_cells == fc.n_cells
        assert np.allclose(fl.centres, fc.cell_centres(), atol=1e-12)
        assert np.allclose(fl.volumes, fc.cell_volumes())
        n = fl.n_cells
        targets = [0.01, 0.02, 0.0333, 0.05, 0.07]
        for t in targets:
            st = fl.step(t, *fields(n))
            assert st.time_s == pytest.approx(t, abs=1e-14)   # lands exactly
            assert st.n_fluid_steps >= 1
            assert st.U.shape == (n, 3) and st.gradp.shape == (n, 3)
        # the released half-column has started to fall and spread: free fall g t is 0.7 m/s
        water = st.alpha > 0.5
        assert np.linalg.norm(st.U[water], axis=1).max() > 0.1
        # hydrostatic-ish pressure under water: p at the bed below the column's far side
        assert st.p.max() > 0.3 * 1000 * G * 0.1
        # asked to write: the solver writes after sending the result, so the time directory is
        # complete once the next answer arrives, and holds what was sent back
        st = fl.step(0.08, *fields(n), write=True)
        fl.step(0.085, *fields(n))
        from fluid.testing import read_field
        assert np.allclose(read_field(fc.path / "0.08" / "alpha.water", n), st.alpha, atol=1e-11)
        st = fl.step(0.09, *fields(n))
        # grad p comes back consistent with p (central difference in x in the bottom row)
        nx = fc.n_cells_xyz[0]
        dx = fc.cell_size_m[0]
        fd = (st.p[2] - st.p[0]) / (2 * dx)
        assert st.gradp[1, 0] == pytest.approx(fd, rel=1e-6, abs=1e-6)


def test_ksl_stops_the_flow(tmp_path):
    """Ksl = 1e8 kg/m3/s everywhere: the drag balances gravity at |U| ~ rho g / Ksl = 1e-4 m/s
    (water), so the released half-column must not move (free, it falls at 0.1 m/s after 0.01 s)."""
    require_solver()
    fc = column_case(tmp_path / "c")
    with FluidClient(fc) as fl:
        n = fl.n_cells
        for k in range(1, 11):
            st = fl.step(0.01 * k, *fields(n, ksl=1e8))
        speed = np.linalg.norm(st.U, axis=1)
        assert speed.max() < 2 * 1000 * G / 1e8
        # and nothing of the column moved
        C = fc.cell_centres()
        start = (C[:, 0] < 0.05) & (C[:, 1] < 0.1)
        assert np.abs(st.alpha - start).max() < 1e-3


def test_drag_carries_the_fluid_with_the_particles(tmp_path):
    """Through-flow box (p = 0 at both x ends, walls elsewhere, no gravity), all water at rest,
    particles moving at Us = (0.05, 0, 0) with a strong drag: the fluid must take up Us. With
    Ksl = 1e6 the response time epsf rho / Ksl is 0.5 ms, so after 0.05 s U = Us to round-off
    (no pressure gradient is needed: Us is uniform and divergence-free). Also checks that epsf
    and Us arrive in the right cells: a slower band of particles, Us = 0.02, in one x-column
    (wall-normal columns move as a whole in a through-flow box: the band spans the channel)."""
    require_solver()
    patches = {"xmin": Patch("in", "pressure", p_Pa=0.0, inlet_alpha=1.0),
               "xmax": Patch("out", "pressure", p_Pa=0.0, inlet_alpha=1.0),
               "ymin": Patch("bottom", "slip"), "ymax": Patch("top", "slip"),
               "zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    fc = write_box_case(tmp_path / "d", (0.2, 0.05, 0.01), (20, 5, 1), (0.0, 0.0, 0.0),
                        FluidSpec(p_solver="PCG", p_tolerance=1e-12), patches, alpha=1.0)
    with FluidClient(fc) as fl:
        n = fl.n_cells
        eps, ksl, us = fields(n, epsf=0.5, ksl=1e6, us=(0.05, 0.0, 0.0))
        for k in range(1, 11):
            st = fl.step(0.005 * k, eps, ksl, us)
        assert np.abs(st.U - us).max() < 1e-6
        # superficial flux continuity: with epsf = 0.5 in a band the interstitial velocity
        # there doubles only if the particles let it; here the drag pins it to Us = 0.05 in
        # the band and to 0.05 outside: the band must be given the same superficial velocity
        band = np.isclose(fc.cell_centres()[:, 0], 0.105)
        eps2 = np.where(band, 0.25, 0.5)
        us2 = us.copy()
        us2[band, 0] = 0.1                    # epsf*Us the same everywhere: 0.025 m/s
        for k in range(11, 21):
            st = fl.step(0.005 * k, eps2, ksl, us2, set_epsf=(k == 11))
        # the fluid accelerates into the band: the convective term rho U dU/dx (one cell,
        # dU = 0.05 over dx = 0.01) is balanced by drag, which allows U - Us up to
        # rho U dU / (Ksl dx) = 5e-4 m/s
        bound = 1000 * 0.1 * 0.05 / (1e6 * 0.01)
        assert np.abs(st.U[band, 0] - 0.1).max() < bound
        assert np.abs(st.U[~band, 0] - 0.05).max() < bound
        assert np.abs(st.U[:, 1]).max() < 1e-9


def test_a_step_handed_over_and_collected_later_is_the_same_step(tmp_path):
    """``send_step`` returns while the solver runs and ``receive_step`` collects its answer:
    the overlapped sequence gives the same fields, to the bit, as ``step``; a second step
    before the answer is refused."""
    require_solver()
    answers = []
    for name, overlapped in (("a", False), ("b", True)):
        fc = column_case(tmp_path / name)
        with FluidClient(fc) as fl:
            eps, ksl, us = fields(fl.n_cells, epsf=0.6, ksl=50.0, us=(0.0, -0.01, 0.0))
            for k in range(1, 6):
                if overlapped:
                    fl.send_step(0.01 * k, eps, ksl, us)
                    if k == 1:
                        with pytest.raises(FluidSolverError, match="not received"):
                            fl.send_step(0.02, eps, ksl, us)
                    st = fl.receive_step()
                else:
                    st = fl.step(0.01 * k, eps, ksl, us)
            answers.append((st.time_s, st.U.copy(), st.alpha.copy(), st.p.copy()))
    (t_a, *a), (t_b, *b) = answers
    assert t_a == t_b == pytest.approx(0.05)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_changing_epsf_conserves_water(tmp_path):
    """Grains entering the lower half of the water layer (epsf 1 -> 0.7 in 10 coupling steps)
    push the water up: the water volume, sum epsf*alpha*V, must stay what it was (to the
    pressure solver's tolerance, the continuity error is div(phi) + d(epsf)/dt), and the free
    surface must rise by the displaced volume over the box area."""
    require_solver()
    fc = write_box_case(tmp_path / "c", (0.1, 0.3, 0.01), (10, 30, 1), (0.0, -G, 0.0),
                        FluidSpec(p_solver="PCG", p_tolerance=1e-10),
                        {"ymax": Patch("atmosphere", "atmosphere"),
                         "zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")},
                        water_boxes=[((0, 0.1), (0, 0.1), (0, 0.01))])
    C = fc.cell_centres()
    V = fc.cell_volumes()
    lower = C[:, 1] < 0.05
    with FluidClient(fc) as fl:
        n = fl.n_cells
        v0 = 0.1 * 0.1 * 0.01
        eps = np.ones(n)
        for k in range(1, 11):
            eps = np.where(lower, 1.0 - 0.03 * k, 1.0)
            st = fl.step(0.02 * k, eps, np.zeros(n), np.zeros((n, 3)))
            v = (eps * st.alpha * V).sum()
            assert abs(v - v0) / v0 < 1e-6, (k, v, v0)
        for k in range(11, 31):        # let it settle
            st = fl.step(0.02 * k, eps, np.zeros(n), np.zeros((n, 3)))
        v = (eps * st.alpha * V).sum()
        assert abs(v - v0) / v0 < 1e-6
        # the surface rose by the grains' volume 0.3 * 0.05 * area / area = 0.015 m
        nx, ny, _ = fc.n_cells_xyz
        # alpha is the water fraction of the fluid, so summing alpha*dy up a column gives the
        # height of the water surface, grains included
        h = (st.alpha.reshape(ny, nx) * fc.cell_size_m[1]).sum(axis=0).mean()
        assert h == pytest.approx(0.1 + 0.3 * 0.05, abs=0.1 * fc.cell_size_m[1])


def test_killed_solver_raises_within_seconds(tmp_path):
    require_solver()
    fc = column_case(tmp_path / "c")
    fl = FluidClient(fc, step_timeout_s=60).start()
    n = fl.n_cells
    fl.step(0.01, *fields(n))
    os.kill(fl.proc.pid, signal.SIGKILL)
    t0 = time.monotonic()
    with pytest.raises(FluidSolverError, match=r"solver exited.*last log lines") as e:
        fl.step(0.02, *fields(n))
    assert time.monotonic() - t0 < 3.0
    assert "Time = 0.01" in str(e.value)      # the log tail came along
    fl.kill()


def test_hung_solver_times_out(tmp_path):
    require_solver()
    fc = column_case(tmp_path / "c")
    fl = FluidClient(fc, step_timeout_s=2.0).start()
    n = fl.n_cells
    fl.step(0.01, *fields(n))
    os.kill(fl.proc.pid, signal.SIGSTOP)
    t0 = time.monotonic()
    with pytest.raises(FluidSolverError, match=r"no answer from the solver"):
        fl.step(0.02, *fields(n))
    assert time.monotonic() - t0 < 4.0
    assert fl.proc is None or fl.proc.poll() is not None


def test_divergence_is_reported(tmp_path):
    require_solver()
    fc = column_case(tmp_path / "c", FluidSpec(p_solver="PCG", max_velocity_m_s=0.05))
    with pytest.raises(FluidSolverError, match=r"diverged at t = .*max\|U\|"):
        with FluidClient(fc) as fl:
            for k in range(1, 50):
                fl.step(0.01 * k, *fields(fl.n_cells))


def test_bad_fields_are_refused(tmp_path):
    require_solver()
    fc = column_case(tmp_path / "c")
    with FluidClient(fc) as fl:
        n = fl.n_cells
        with pytest.raises(ValueError, match="cells"):
            fl.step(0.01, np.ones(n - 1), np.zeros(n), np.zeros((n, 3)))
    with pytest.raises(FluidSolverError, match=r"epsf = 1.5.* in cell 7"):
        with FluidClient(fc) as fl:
            e, k, u = fields(fl.n_cells)
            e[7] = 1.5
            fl.step(0.01, e, k, u)
    with pytest.raises(FluidSolverError, match=r"Ksl = -1.* must be"):
        with FluidClient(fc) as fl:
            e, k, u = fields(fl.n_cells)
            k[3] = -1.0
            fl.step(0.01, e, k, u)
    with pytest.raises(FluidSolverError, match=r"not after the current time"):
        with FluidClient(fc) as fl:
            fl.step(0.01, *fields(fl.n_cells))
            fl.step(0.005, *fields(fl.n_cells))


@pytest.mark.parametrize("what", ["magic", "version", "size"])
def test_malformed_message_ends_the_solver_with_a_clear_error(tmp_path, what):
    require_solver()
    fc = column_case(tmp_path / "c")
    fl = FluidClient(fc).start()
    n = fl.n_cells
    length = 16 + 40 * n
    if what == "magic":
        head = HEADER.pack(0xDEADBEEF, VERSION, STEP, 0, length)
        expect = "bad magic"
    elif what == "version":
        head = HEADER.pack(MAGIC, VERSION + 1, STEP, 0, length)
        expect = "protocol version 2"
    else:
        head = HEADER.pack(MAGIC, VERSION, STEP, 0, length - 8)
        expect = f"expected {length} for {n} cells"
    fl.sock.setblocking(True)
    fl.sock.sendall(head + struct.pack("<dII", 0.01, 0, 0))
    fl.sock.setblocking(False)
    t0 = time.monotonic()
    with pytest.raises(FluidSolverError, match="malformed message") as e:
        fl._recv_message(10)
    assert expect in str(e.value)
    assert time.monotonic() - t0 < 5.0
    fl.kill()
    assert "malformed message" in (fc.path / "log.debrisInterFoam").read_text()


def test_channel_with_saturated_debris_block(tmp_path):
    """The default channel (6,240 cells, slope 35 deg) coupled, with grains held fixed in the
    debris block (epsf = 0.6, Ksl = 2e4 kg/m3/s, Us = 0) and water filling it. The water drains
    down-slope through the grains: Darcy's balance rho g sin(theta) = Ksl U gives U ~ 0.28 m/s
    in the block, far below the free-fall speed of the grain-free dam break (g t sin(theta)
    ~ 1.7 m/s at t = 0.3 s). No water leaves in 0.3 s, so its volume must be kept."""
    require_solver()
    from base.geometry import Channel
    from fluid import write_channel_case
    ch = Channel()
    fc = write_channel_case(tmp_path / "ch", ch, FluidSpec())
    C = fc.cell_centres()
    V = fc.cell_volumes()
    block = (C[:, 0] < ch.block_length_m) & (C[:, 1] < ch.block_height_m)
    eps = np.where(block, 0.6, 1.0)
    ksl = np.where(block, 2e4, 0.0)
    with FluidClient(fc) as fl:
        n = fl.n_cells
        fl.step(0.01, eps, ksl, np.zeros((n, 3)), set_epsf=True)
        from fluid.testing import read_field
        a0 = read_field(fc.path / "0" / "alpha.water", n)
        v0 = (eps * a0 * V).sum()
        for k in range(2, 31):
            st = fl.step(0.01 * k, eps, ksl, np.zeros((n, 3)))
        v = (eps * st.alpha * V).sum()
        assert abs(v - v0) / v0 < 1e-6
        u_in_block = np.linalg.norm(st.U[block & (st.alpha > 0.99)], axis=1)
        darcy = 1000 * 9.81 * np.sin(np.radians(ch.slope_deg)) / 2e4
        print(f"\nwater volume drift {abs(v - v0) / v0:.1e}; |U| in the saturated block: median "
              f"{np.median(u_in_block):.3f}, max {u_in_block.max():.3f} m/s (Darcy {darcy:.3f})")
        # the drag holds the water to Darcy's order (the draining surface adds some head)
        assert np.median(u_in_block) < 2 * darcy


def test_grains_leaving_through_an_open_end_keep_alpha_bounded(tmp_path):
    """Issue 16, found at the paper's scale: grains leaving through the open end F3 raise the
    last cells' eps_f by a grain's volume in one exchange (water or air must come in through F3),
    and when they come back the flux turns out again. The continuity match that lets the VOF
    step carry d(eps_f)/dt turns the outlet faces' fluxes, and their inletOutlet alpha must
    follow (a stale inflow value let the volume leave without its water: alpha 1.016). The
    solver stops past 1e-6, so a run through the whole sequence is the check."""
    require_solver()
    theta = np.radians(35.0)
    patches = {"xmin": Patch("upstream", "wall"), "ymin": Patch("bed", "wall"),
               "ymax": Patch("atmosphere", "atmosphere"),
               "xmax": Patch("outlet", "pressure", p_Pa=0.0, inlet_alpha=0.0),
               "zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    fc = write_box_case(tmp_path / "o", (0.3, 0.1, 0.01), (30, 10, 1),
                        (G * np.sin(theta), -G * np.cos(theta), 0.0), FluidSpec(p_solver="PCG"),
                        patches, water_boxes=[((0, 0.3), (0, 0.06), (0, 0.01))])
    C = fc.cell_centres()
    exit_cells = (C[:, 0] > 0.27) & (C[:, 1] < 0.05)
    with FluidClient(fc) as fl:
        n = fl.n_cells
        for k in range(1, 61):
            eps = np.where(exit_cells, 0.5 if k % 2 else 0.65, 1.0)    # grains out, then in
            st = fl.step(0.004 * k, eps, np.zeros(n), np.zeros((n, 3)))
            assert st.alpha.max() <= 1.0 + 1e-6 and st.alpha.min() >= -1e-6, k


def test_the_solver_runs_at_the_niceness_asked_above_its_parent(tmp_path):
    require_solver()
    own = os.getpriority(os.PRIO_PROCESS, 0)
    for niceness in (0, 7):
        with FluidClient(column_case(tmp_path / f"n{niceness}"), niceness=niceness) as fl:
            assert os.getpriority(os.PRIO_PROCESS, fl.proc.pid) == min(19, own + niceness)


def test_a_run_on_more_than_one_thread_lowers_the_solvers_priority():
    from sim.engines.coupling import SOLVER_NICENESS_BESIDE_THREADS, solver_niceness
    assert solver_niceness(1) == 0
    assert solver_niceness(2) == solver_niceness(4) == SOLVER_NICENESS_BESIDE_THREADS > 0
