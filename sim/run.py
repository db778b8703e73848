"""Run a built scene to its end time (or to rest), printing progress, then close its file."""
import contextlib
import gc
import math
import os
import sys
import signal
import time

from .clock import cpu_s
from base.host import threads
from .params import max_steps


class Progress:
    """Prints simulated time, % done, wall time, ETA and steps per second."""

    def __init__(self, end_time_s, static_check=None, stream=sys.stdout):
        from yade import O
        self.end_time_s = end_time_s
        self.static_check = static_check
        self.stream = stream
        self.t0_wall = time.time()
        self.iter0 = O.iter
        self.time0 = O.time

    def __call__(self):
        from yade import O
        wall = time.time() - self.t0_wall
        done = (O.time - self.time0) / max(self.end_time_s - self.time0, 1e-300)
        rate = (O.iter - self.iter0) / wall if wall > 0 else 0.0
        eta = wall * (1 - done) / done if done > 0 else math.inf
        if self.static_check is not None:   # a relaxation: progress is the residual, not time
            sc = self.static_check
            print(f"[progress] step {O.iter} wall={wall:.1f} s {rate:.0f} steps/s "
                  f"unbalanced={sc.unbalanced_ratio:.3g} (target {sc.run.static_unbalanced_ratio:g}) "
                  f"kinetic={sc.kinetic_energy_J:.3g} J", file=self.stream, flush=True)
            return
        print(f"[progress] t={O.time:.4g} s ({100 * done:.1f} %) wall={wall:.1f} s "
              f"ETA={eta:.0f} s {rate:.0f} steps/s", file=self.stream, flush=True)


# the run hands control back to Python every POLL_STEPS steps (no cost to measure): a SIGTERM
# is acted on there, between two steps
POLL_STEPS = 500


class Terminated(RuntimeError):
    """The run stopped on SIGTERM after writing its checkpoint and closing its file."""


def _catch_sigterm(signals):
    """Record SIGTERM instead of dying; returns the previous handler (None off the main thread)."""
    try:
        return signal.signal(signal.SIGTERM, lambda signum, frame: signals.append(signum))
    except ValueError:
        return None


def _checkpoint_on_sigterm(built, ckpt_every, unit, save_checkpoint):
    """Write the checkpoint a SIGTERM leaves, and say which one a resume continues from.
    A DEM-only run with periodic checkpoints keeps its last one: resumed from it, the run is
    the uninterrupted run to the bit (``sim.checkpoint.reload``)."""
    from yade import O
    if built.writer is None:
        return "nothing saved (the scene has no output file)"
    if ckpt_every and built.coupling is None and O.iter >= ckpt_every:
        built.writer.flush()
        return (f"{built.scene.outputs.h5_path} written; sim.checkpoint.resume(scene) continues from the "
                f"last periodic checkpoint (step {O.iter - O.iter % ckpt_every})")
    if O.iter % unit:
        return "no checkpoint written (not at an exchange)"
    if built.coupling is not None:
        built.coupling.stop(write=True)     # the solver's fields at this time
    save_checkpoint(built)
    return f"checkpoint and {built.scene.outputs.h5_path} written, continue with sim.checkpoint.resume(scene)"


@contextlib.contextmanager
def heap_frozen():
    """Keep what exists now (the scene's handles, the modules) out of Python's cyclic collector
    until the block ends: its full passes walk every object the process holds, and the engines'
    Python allocates enough to set one off every few exchanges (``gc.freeze``)."""
    gc.collect()
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def run(built, end_time_s=None, progress=True):
    """Advance ``O`` to ``end_time_s`` (the scene's by default), or until the static check
    pauses it, writing a checkpoint every ``run.checkpoint_interval_s`` between steps (never
    inside one); report the final state and close the HDF5 file. On SIGTERM: checkpoint,
    file closed, ``Terminated`` raised."""
    from yade import O
    import __main__
    from .checkpoint import reload, save_checkpoint
    scene = built.scene
    end = scene.run.end_time_s if end_time_s is None else end_time_s
    __main__._debrisflow_progress = Progress(end, built.static_check)
    O.labeledEngine("progress").dead = not progress
    steps = max(0, int(math.ceil((end - O.time) / O.dt - 1e-9)))
    cap = max_steps()
    if cap is not None:
        steps = min(steps, cap)
    # a coupled run stops only where an exchange is due (the fluid then stands at the DEM's
    # time), so that a checkpoint there holds both
    unit = built.coupling_interval_steps if built.coupling is not None else 1
    poll = unit * max(1, math.ceil(POLL_STEPS / unit))
    ckpt_every = 0
    if scene.run.checkpoint_interval_s > 0:
        if built.writer is None:
            from base.validate import ParameterError
            raise ParameterError(f"run.checkpoint_interval_s={scene.run.checkpoint_interval_s!r}: needs "
                                 f"outputs.h5_path (checkpoints are written beside the HDF5 file)")
        ckpt_every = unit * max(1, int(round(scene.run.checkpoint_interval_s / O.dt / unit)))
    t0, cpu0 = time.time(), cpu_s()
    done = 0
    signals = []
    previous = _catch_sigterm(signals)
    try:
        with heap_frozen():
            while done < steps and not built.static_reached:
                n = min(poll - O.iter % poll, steps - done)
                if ckpt_every:
                    n = min(n, ckpt_every - O.iter % ckpt_every)
                    if built.coupling is not None and (O.iter + n) % ckpt_every == 0:
                        built.coupling.write_fields_at_iter = O.iter + n
                iter0 = O.iter
                O.run(n, True)
                done += O.iter - iter0
                for error in (built.coupling and built.coupling.error, built.watchdog and built.watchdog.error):
                    if error:
                        if built.writer is not None:   # the state it stopped in, for a post-mortem
                            save_checkpoint(built, "postmortem")
                        raise error
                # the periodic checkpoint first: a SIGTERM in a chunk that ends on one names it
                if ckpt_every and O.iter % ckpt_every == 0 and done < steps and not built.static_reached:
                    save_checkpoint(built)
                    if built.coupling is None:
                        reload(built)
                if signals:
                    raise Terminated(f"SIGTERM at t = {O.time:.6g} s (step {O.iter}): stopped between steps; "
                                     + _checkpoint_on_sigterm(built, ckpt_every, unit, save_checkpoint))
    except BaseException:
        if built.coupling is not None:
            built.coupling.client.kill()
        if built.writer is not None:
            built.writer.close()   # intact up to the last report
            if built.writer.error is not None:   # YADE reports it as "PyRunner error."
                raise built.writer.error from None
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    if built.coupling is not None:
        built.coupling.stop()
    wall = time.time() - t0 + built.clock.wall_before_resume_s
    cpu = cpu_s() - cpu0 + built.clock.cpu_before_resume_s
    if built.dispatcher is not None:
        built.dispatcher.finish()
        if built.breakage is not None:
            from .engines.breakage import CRITERIA, LOG_FIELDS
            built.writer.write_array("tables/break_log", built.breakage.log.as_array(), "see fields",
                                     fields=",".join(LOG_FIELDS), criteria=",".join(CRITERIA))
        built.writer.set_attr("wall_time_s", wall)
        built.writer.set_attr("cpu_time_s", cpu)
        built.writer.set_attr("steps", O.iter)
        built.writer.set_attr("omp_threads", threads())
        built.writer.set_attr("omp_wait_policy", os.environ.get("OMP_WAIT_POLICY", ""))
        built.writer.set_attr("static_reached", built.static_reached)
        built.writer.close()
    return wall
