"""One HDF5 file per run: time series, snapshots, the scene and software versions.

Series are extendable datasets under ``/series/<reporter>/<name>`` with a ``units``
attribute; snapshots under ``/snapshots/<index>/``; tables such as the break log under
``/tables``. Series rows and attributes are buffered and written on a wall-clock schedule
(``flush_interval_wall_s``), at checkpoints, on SIGTERM and at the end; the file is closed
between writes, so a killed run loses at most the reports of one flush interval.
"""
import os
import platform
import shutil
import time

import h5py
import numpy as np

from base.validate import ParameterError


def software_versions():
    import h5py as _h5
    out = {"python": platform.python_version(), "numpy": np.__version__, "h5py": _h5.__version__}
    try:
        import yade.config
        out["yade"] = str(yade.config.version)
    except Exception:  # plain-Python use (plots, tests) has no YADE
        out["yade"] = "absent"
    return out


class OutputError(OSError):
    """A write to the run's HDF5 file failed (disk full, file removed, permissions)."""


class H5Writer:
    """The file is open only while something is written to it (a flush, a snapshot, a table):
    between writes it is closed and consistent, so a run killed at any other moment (SIGKILL,
    power loss) leaves a file that opens, with every report up to its last flush. A kill inside
    a write itself (milliseconds) can still damage it. Files are opened without HDF5's file
    locking so that a reader (a plot of a running study) never makes a write fail."""

    def __init__(self, path, scene_json, flush_interval_wall_s=30.0):
        self.path = path
        with self._open("w") as f:
            f.attrs["scene"] = scene_json
            for key, value in software_versions().items():
                f.attrs[f"version_{key}"] = value
        self._start(flush_interval_wall_s)

    @classmethod
    def reopen(cls, path, flush_interval_wall_s=30.0):
        """Continue an existing run file's series (a resumed run)."""
        self = cls.__new__(cls)
        self.path = path
        with self._open("a"):
            pass
        self._start(flush_interval_wall_s)
        return self

    def _start(self, flush_interval_wall_s):
        self.flush_interval = flush_interval_wall_s
        self._last_flush = time.time()
        self._pending = {}
        self._units = {}
        self._attrs = {}
        self.closed = False
        self.error = None          # the write failure that stopped the run, if any

    def _open(self, mode="a"):
        try:
            return h5py.File(self.path, mode, locking=False)
        except OSError as err:
            raise OutputError(f"{self.path}: cannot open the run's file for writing: {err}") from err

    def open(self):
        """The file for a direct edit (``with writer.open() as f``), pending rows written first."""
        self.flush()
        return self._open("a")

    def append(self, group, name, values, units):
        """Append one row (a scalar or a fixed-length vector) to a series; written at the next
        ``maybe_flush`` (the dispatcher's, after whole reports) or ``flush``."""
        path = f"series/{group}/{name}"
        self._pending.setdefault(path, []).append(np.atleast_1d(np.asarray(values, dtype=float)))
        self._units[path] = units

    def set_attr(self, key, value, path="/"):
        """Set an attribute of the file (or of the group or dataset ``path``) at the next flush."""
        self._attrs[(path, key)] = value

    def flush(self):
        """Write the buffered rows and attributes, and close the file again."""
        if self.closed:
            return
        n = sum(len(rows) for rows in self._pending.values())
        try:
            self._write_pending()
        except OSError as err:
            self.error = err if isinstance(err, OutputError) else OutputError(
                f"{self.path}: writing {n} buffered report values failed ({err}); "
                "the file holds the reports of the previous flushes")
            raise self.error from err
        self._last_flush = time.time()

    def _write_pending(self):
        with self._open("a") as f:
            for path, rows in self._pending.items():
                if not rows:
                    continue
                if path not in f:
                    shape = rows[0].shape
                    ds = f.create_dataset(path, shape=(0,) + shape, maxshape=(None,) + shape,
                                          dtype="f8", chunks=(256,) + shape)
                    ds.attrs["units"] = self._units[path]
                ds = f[path]
                n = ds.shape[0]
                ds.resize(n + len(rows), axis=0)
                ds[n:] = np.array(rows)
                rows.clear()
            for (path, key), value in self._attrs.items():
                (f[path] if path in f else f.require_group(path)).attrs[key] = value
            self._attrs.clear()

    def write_array(self, path, array, units, **attrs):
        try:
            with self._open("a") as f:
                if path in f:
                    del f[path]
                ds = f.create_dataset(path, data=np.asarray(array))
                ds.attrs["units"] = units
                for key, value in attrs.items():
                    ds.attrs[key] = value
        except OutputError:
            raise
        except OSError as err:
            raise OutputError(f"{self.path}: writing {path} failed: {err}") from err

    def maybe_flush(self):
        if time.time() - self._last_flush >= self.flush_interval:
            self.flush()

    def close(self):
        """Write what is pending and stop; after a write failure, only stop."""
        if not self.closed:
            if self.error is None:
                self.flush()
            self.closed = True


def check_output_folder(scene):
    """Refuse an output folder that is missing or not writable before anything is built."""
    if not scene.outputs.h5_path:
        return
    folder = os.path.dirname(os.path.abspath(scene.outputs.h5_path))
    if not os.path.isdir(folder) or not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(f"outputs.h5_path={scene.outputs.h5_path!r}: the folder {folder!r} "
                             "does not exist or is not writable")


# what a run writes, upper bounds: a report's series rows (all reporters of a barrier scene
# with debris and fluid write about 40 values), a snapshot's per-body arrays, a checkpoint
BYTES_PER_REPORT = 100 * 8
BYTES_PER_BODY_SNAPSHOT = 10 * 8
BYTES_PER_BODY_CHECKPOINT = 2000


def expected_output_bytes(scene, bodies):
    """An upper estimate of the HDF5 file and checkpoints a run will write."""
    reports = scene.run.end_time_s / scene.outputs.report_interval_s
    snapshots = 1 + (scene.run.end_time_s / scene.outputs.snapshot_interval_s
                     if scene.outputs.snapshot_interval_s > 0 else 0)
    checkpoints = 2 if scene.run.checkpoint_interval_s > 0 else 1     # the old one is replaced
    return (reports * BYTES_PER_REPORT + snapshots * bodies * BYTES_PER_BODY_SNAPSHOT
            + checkpoints * bodies * BYTES_PER_BODY_CHECKPOINT)


def check_free_space(scene, bodies):
    """Refuse a run whose output will not fit on its disk (known before the first step)."""
    folder = os.path.dirname(os.path.abspath(scene.outputs.h5_path))
    need = expected_output_bytes(scene, bodies)
    free = shutil.disk_usage(folder).free
    if free < need:
        raise ParameterError(f"outputs.h5_path={scene.outputs.h5_path!r}: {free / 1e6:.3g} MB free in "
                             f"{folder!r}, the run writes up to about {need / 1e6:.3g} MB "
                             f"({bodies} bodies, {scene.run.end_time_s:g} s reported every "
                             f"{scene.outputs.report_interval_s:g} s)")
