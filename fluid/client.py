"""Coupled mode: one persistent debrisInterFoam process driven through a Unix domain socket.

    with FluidClient(case) as fl:                 # starts the solver, handshake
        state = fl.step(t1, epsf, Ksl, Us)          # advance to exactly t1
        state.U, state.alpha, state.p, state.gradp  # per cell, solver cell order
    # leaving the block stops the solver (kills it if an exception is propagating)

Wire format: fluid/PROTOCOL.md. The solver's Info log goes to <case>/log.debrisInterFoam; every
error raised here (FluidSolverError) carries its last lines. Nothing waits without a deadline:
the solver's death is noticed within poll_s (0.1 s), silence after step_timeout_s.
"""
import os
import select
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .foam import foam_env, solver_path, tail

MAGIC = 0x46495244          # b"DRIF" little endian
VERSION = 1
HELLO, STEP, RESULT, STOP, ERROR, BYE = 1, 2, 3, 4, 5, 6
WRITE_FIELDS, SET_EPSF = 1, 2
HEADER = struct.Struct("<IIIIQ")    # magic, version, type, flags, payload bytes
MAX_PAYLOAD = 1 << 34
SOCKET_BUFFER_BYTES = 4 * 1024 * 1024


class FluidSolverError(RuntimeError):
    """The solver died, diverged, refused a message or stopped answering."""


@dataclass
class FluidState:
    """What the solver sends back at the end of a coupling step (arrays in solver cell order)."""
    time_s: float
    n_fluid_steps: int
    fluid_wall_s: float      # solver wall time spent in fluid steps during this interval
    step_wall_s: float       # Python's wall time for the whole step call
    U: np.ndarray            # (n, 3) interstitial fluid velocity, m/s
    alpha: np.ndarray        # (n,) water fraction
    p: np.ndarray            # (n,) pressure, Pa
    p_rgh: np.ndarray        # (n,) p - rho g.x, Pa
    gradp: np.ndarray        # (n, 3) grad p, Pa/m

    @property
    def exchange_wall_s(self):
        """Coupling overhead of the step: everything but the fluid steps themselves."""
        return self.step_wall_s - self.fluid_wall_s


class FluidClient:
    """Start, handshake, step, stop a coupled debrisInterFoam.

    case: a FluidCase (its predicted cell centres are checked against the handshake) or a case
    directory. solver: binary (default fluid.solver_path()). step_timeout_s bounds every wait for
    the solver; connect_timeout_s its start-up; niceness is added to the solver process's."""

    def __init__(self, case, solver=None, *, step_timeout_s=30.0, connect_timeout_s=60.0,
                 poll_s=0.1, centre_tol_m=1e-6, niceness=0):
        self.case = case if hasattr(case, "cell_centres") else None
        self.case_dir = Path(case.path if self.case is not None else case)
        self.solver = Path(solver or solver_path())
        self.step_timeout_s = float(step_timeout_s)
        self.connect_timeout_s = float(connect_timeout_s)
        self.poll_s = float(poll_s)
        self.centre_tol_m = float(centre_tol_m)
        self.niceness = int(niceness)
        self.log_path = self.case_dir / "log.debrisInterFoam"
        self.proc = None
        self.sock = None
        self._tmp = None
        self.n_cells = None
        self.centres = None
        self.volumes = None
        self.time_s = None
        self.sent_at = None         # perf_counter time of the step sent and not yet received

    # ------------------------------------------------------------------ life cycle
    def start(self):
        if not self.solver.is_file():
            raise FluidSolverError(f"solver {self.solver} not built: run fluid/build_solver.sh")
        self._tmp = tempfile.mkdtemp(prefix="dif-")       # short path: sun_path <= 107 bytes
        path = os.path.join(self._tmp, "s")
        srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            srv.bind(path)
            srv.listen(1)
            self._log = open(self.log_path, "a")      # a resumed run appends
            self.proc = subprocess.Popen(
                [str(self.solver), "-case", str(self.case_dir), "-coupled", path],
                stdout=self._log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                env=foam_env(), start_new_session=True)
            if self.niceness:
                os.setpriority(os.PRIO_PROCESS, self.proc.pid, os.getpriority(os.PRIO_PROCESS, 0) + self.niceness)
            deadline = time.monotonic() + self.connect_timeout_s
            while True:
                r, _, _ = select.select([srv], [], [], self.poll_s)
                if r:
                    self.sock, _ = srv.accept()
                    break
                self._check_alive("while starting")
                if time.monotonic() > deadline:
                    self._fail(f"solver did not connect within {self.connect_timeout_s} s")
        finally:
            srv.close()
        # whole messages fit in the kernel buffers: no waiting for the peer per chunk
        for opt in (socket.SO_SNDBUF, socket.SO_RCVBUF):
            self.sock.setsockopt(socket.SOL_SOCKET, opt, SOCKET_BUFFER_BYTES)
        self.sock.setblocking(False)
        self._handshake()
        return self

    def _handshake(self):
        typ, _, payload = self._recv_message(self.connect_timeout_s)
        if typ != HELLO:
            self._fail(f"expected HELLO, got message type {typ}")
        if len(payload) < 16:
            self._fail(f"HELLO of {len(payload)} bytes")
        n, t0 = struct.unpack_from("<qd", payload, 0)
        if len(payload) != 16 + 32 * n:
            self._fail(f"HELLO of {len(payload)} bytes for {n} cells, expected {16 + 32 * n}")
        self.n_cells = n
        self.time_s = t0
        self.centres = np.frombuffer(payload, "<f8", 3 * n, 16).reshape(n, 3)
        self.volumes = np.frombuffer(payload, "<f8", n, 16 + 24 * n)
        if self.case is not None:
            self.check_mapping(self.case.cell_centres(), self.case.cell_volumes())

    def check_mapping(self, centres, volumes=None):
        """Raise unless the solver's cells are these centres (and volumes), in this order."""
        centres = np.asarray(centres, float)
        if centres.shape != (self.n_cells, 3):
            self._fail(f"cell mapping: solver has {self.n_cells} cells, the case writer "
                       f"predicts {centres.shape[0]}")
        err = float(np.abs(centres - self.centres).max())
        if err > self.centre_tol_m:
            bad = int(np.abs(centres - self.centres).max(axis=1).argmax())
            self._fail(f"cell mapping: cell {bad} centre {self.centres[bad]} in the solver, "
                       f"{centres[bad]} predicted (max deviation {err:g} m)")
        if volumes is not None:
            rel = np.abs(np.asarray(volumes) - self.volumes) / self.volumes
            if float(rel.max()) > 1e-9:
                self._fail(f"cell mapping: volumes differ by up to {rel.max():g} (relative)")

    def step(self, target_time_s, epsf, Ksl, Us, *, write=False, set_epsf=False):
        """Advance to exactly target_time_s with these exchange fields, return a FluidState.

        epsf (n,) fluid fraction at target_time_s (ramped linearly from the current one unless
        set_epsf), Ksl (n,) drag coefficient kg/m3/s, Us (n, 3) mean particle velocity m/s."""
        self.send_step(target_time_s, epsf, Ksl, Us, write=write, set_epsf=set_epsf)
        return self.receive_step()

    def send_step(self, target_time_s, epsf, Ksl, Us, *, write=False, set_epsf=False):
        """``step``'s first half: hand the solver its step and return while it runs;
        ``receive_step`` collects the answer. One step at a time."""
        if self.sock is None:
            raise FluidSolverError("solver not running (start() first)")
        if self.sent_at is not None:
            raise FluidSolverError("send_step: the last step's answer was not received yet")
        n = self.n_cells
        e = np.ascontiguousarray(epsf, "<f8").reshape(-1)
        k = np.ascontiguousarray(Ksl, "<f8").reshape(-1)
        u = np.ascontiguousarray(Us, "<f8").reshape(-1)
        if e.size != n or k.size != n or u.size != 3 * n:
            raise ValueError(f"step: epsf {e.size}, Ksl {k.size}, Us {u.size} values; "
                             f"the mesh has {n} cells (Us needs {3 * n})")
        t_call = time.perf_counter()
        flags = (WRITE_FIELDS if write else 0) | (SET_EPSF if set_epsf else 0)
        payload = struct.pack("<dII", float(target_time_s), flags, 0)
        self._send(STEP, 0, [payload, memoryview(e).cast("B"), memoryview(k).cast("B"),
                             memoryview(u).cast("B")])
        self.sent_at = t_call

    def receive_step(self):
        """``step``'s second half: wait for the answer to the step sent, return a FluidState."""
        if self.sent_at is None:
            raise FluidSolverError("receive_step: no step was sent")
        n = self.n_cells
        typ, _, data = self._recv_message(self.step_timeout_s)
        if typ != RESULT:
            self._fail(f"expected RESULT, got message type {typ}")
        if len(data) != 24 + 72 * n:
            self._fail(f"RESULT of {len(data)} bytes, expected {24 + 72 * n}")
        t, nsteps, fluid_s = struct.unpack_from("<dqd", data, 0)
        # views into this step's own receive buffer (no copies; the buffer is not reused)
        a = np.frombuffer(data, "<f8", 9 * n, 24)
        state = FluidState(
            time_s=t, n_fluid_steps=int(nsteps), fluid_wall_s=fluid_s,
            step_wall_s=time.perf_counter() - self.sent_at,
            U=a[0:3 * n].reshape(n, 3), alpha=a[3 * n:4 * n],
            p=a[4 * n:5 * n], p_rgh=a[5 * n:6 * n],
            gradp=a[6 * n:9 * n].reshape(n, 3))
        self.time_s = t
        self.sent_at = None
        return state

    def stop(self, write=False, timeout_s=30.0):
        """Ask the solver to finish (writing the current time first if asked); wait for it."""
        if self.proc is None:
            return
        try:
            if self.sock is not None and self.proc.poll() is None:
                if self.sent_at is not None:      # the step under way ends first
                    self.receive_step()
                self._send(STOP, WRITE_FIELDS if write else 0, [])
                typ, _, _ = self._recv_message(timeout_s)
                if typ != BYE:
                    self._fail(f"expected BYE, got message type {typ}")
                self.proc.wait(timeout=timeout_s)
        finally:
            self._cleanup()

    def kill(self):
        """End the solver at once (its whole process group)."""
        self._cleanup()

    def __enter__(self):
        return self.start()

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.stop()
        else:
            self.kill()
        return False

    def log_tail(self, n=30):
        return tail(self.log_path, n)

    # ------------------------------------------------------------------ transport
    def _cleanup(self):
        if self.sock is not None:
            self.sock.close()
            self.sock = None
        if self.proc is not None and self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait(timeout=10)
        if getattr(self, "_log", None) is not None:
            self._log.close()
            self._log = None
        if self._tmp:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def _check_alive(self, what):
        if self.proc is not None and self.proc.poll() is not None:
            rc = self.proc.returncode
            self._cleanup()
            raise FluidSolverError(f"solver exited (code {rc}) {what}; last log lines of "
                                   f"{self.log_path}:\n{self.log_tail()}")

    def _fail(self, msg):
        self.kill()
        raise FluidSolverError(f"{msg}; last log lines of {self.log_path}:\n{self.log_tail()}")

    def _send(self, typ, flags, parts):
        """Gather-send header + parts (bytes-like, byte-cast) without joining them."""
        parts = [memoryview(p).cast("B") for p in parts]
        length = sum(p.nbytes for p in parts)
        bufs = [memoryview(HEADER.pack(MAGIC, VERSION, typ, flags, length))] + parts
        deadline = time.monotonic() + self.step_timeout_s
        while bufs:
            try:
                sent = self.sock.sendmsg(bufs)
            except BlockingIOError:
                sent = 0
            except (BrokenPipeError, ConnectionResetError):
                self._died_or_fail("while sending")
            while bufs and sent >= bufs[0].nbytes:
                sent -= bufs[0].nbytes
                bufs.pop(0)
            if bufs and sent:
                bufs[0] = bufs[0][sent:]
            if bufs and not select.select([], [self.sock], [], self.poll_s)[1]:
                self._check_alive("while receiving a message")
                if time.monotonic() > deadline:
                    self._fail(f"solver did not read for {self.step_timeout_s} s")

    def _died_or_fail(self, what):
        if self.proc is not None:
            try:
                self.proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                pass
        self._check_alive(what)
        self._fail(f"connection lost {what}")

    def _recv_exact(self, n, deadline):
        buf = bytearray(n)
        view = memoryview(buf)
        got = 0
        while got < n:
            try:
                k = self.sock.recv_into(view[got:], n - got)
                if k == 0:
                    self._died_or_fail("(connection closed)")
                got += k
                continue
            except BlockingIOError:
                pass
            except ConnectionResetError:
                self._died_or_fail("(connection reset)")
            if not select.select([self.sock], [], [], self.poll_s)[0]:
                self._check_alive("while Python waited for it")
                if time.monotonic() > deadline:
                    self._fail(f"no answer from the solver for {self.step_timeout_s} s")
        return buf

    def _recv_message(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        magic, version, typ, flags, length = HEADER.unpack(
            bytes(self._recv_exact(HEADER.size, deadline)))
        if magic != MAGIC or version != VERSION:
            self._fail(f"bad header from the solver: magic {magic:#x}, version {version}")
        if length > MAX_PAYLOAD:
            self._fail(f"message of {length} bytes announced")
        payload = self._recv_exact(length, deadline) if length else bytearray()
        if typ == ERROR:
            text = bytes(payload).decode(errors="replace")
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass
            self._fail(f"solver error: {text}")
        return typ, flags, payload
