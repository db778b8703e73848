"""One HDF5 file per run: time series, snapshots, the scene and software versions.

Series are extendable datasets under ``/series/<reporter>/<name>`` with a ``units``
attribute; snapshots under ``/snapshots/<index>/``; tables such as the break log under
``/tables``. Series rows are buffered and written, with an HDF5 flush, on a wall-clock
schedule (``flush_interval_wall_s``) and at checkpoints and the end, so a killed run loses at
most the reports of the last flush interval.
"""
import platform
import time

import h5py
import numpy as np


def software_versions():
    import h5py as _h5
    out = {"python": platform.python_version(), "numpy": np.__version__, "h5py": _h5.__version__}
    try:
        import yade.config
        out["yade"] = str(yade.config.version)
    except Exception:  # plain-Python use (plots, tests) has no YADE
        out["yade"] = "absent"
    return out


class H5Writer:
    def __init__(self, path, scene_json, flush_interval_wall_s=30.0):
        self.path = path
        self.file = h5py.File(path, "w")
        self.file.attrs["scene"] = scene_json
        for key, value in software_versions().items():
            self.file.attrs[f"version_{key}"] = value
        self.flush_interval = flush_interval_wall_s
        self._last_flush = time.time()
        self._pending = {}

    @classmethod
    def reopen(cls, path, flush_interval_wall_s=30.0):
        """Open an existing run file to continue its series (a resumed run)."""
        self = cls.__new__(cls)
        self.path = path
        self.file = h5py.File(path, "a")
        self.flush_interval = flush_interval_wall_s
        self._last_flush = time.time()
        self._pending = {}
        return self

    def append(self, group, name, values, units):
        """Append one row (a scalar or a fixed-length vector) to a series."""
        row = np.atleast_1d(np.asarray(values, dtype=float))
        path = f"series/{group}/{name}"
        if path not in self._pending:
            if path not in self.file:
                ds = self.file.create_dataset(path, shape=(0,) + row.shape, maxshape=(None,) + row.shape,
                                              dtype="f8", chunks=(256,) + row.shape)
                ds.attrs["units"] = units
            self._pending[path] = []
        self._pending[path].append(row)
        self.maybe_flush()

    def flush(self):
        """Write the buffered rows and flush the file."""
        for path, rows in self._pending.items():
            if rows:
                ds = self.file[path]
                n = ds.shape[0]
                ds.resize(n + len(rows), axis=0)
                ds[n:] = np.array(rows)
                rows.clear()
        self.file.flush()
        self._last_flush = time.time()

    def write_array(self, path, array, units, **attrs):
        if path in self.file:
            del self.file[path]
        ds = self.file.create_dataset(path, data=np.asarray(array))
        ds.attrs["units"] = units
        for key, value in attrs.items():
            ds.attrs[key] = value
        return ds

    def set_attr(self, key, value):
        self.file.attrs[key] = value

    def maybe_flush(self):
        if time.time() - self._last_flush >= self.flush_interval:
            self.flush()

    def close(self):
        if self.file.id.valid:
            self.flush()
            self.file.close()
