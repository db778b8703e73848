"""Finished rows kept in the checkout, so that a study spans sessions and machines.

A results folder is not committed (it holds checkpoints, fluid cases and snapshots), so a
paper-scale study whose rows take hours each would lose its finished rows with the machine.
``studies.runner run --keep`` (``run_study.sh`` passes it) therefore writes each finished row's
HDF5 file, compressed and without its snapshots but the last (the grains where the run ends:
``studies.runs.held_fraction``), to the study's ``kept/`` folder (``kept_<stem>/``
for a table other than ``params.table``): everything the summaries read. Commit that folder as
rows finish; the runner counts a kept row as done and the summaries read it like a result.
"""
import os

import h5py

SNAPSHOTS = "snapshots"           # the grains' and nodes' states: for ParaView; the summaries read the last
COMPRESS_MIN_ELEMENTS = 64        # smaller datasets stay contiguous: gzip's header would outweigh them


def _copy_attrs(src, dst):
    for key, value in src.attrs.items():
        dst.attrs[key] = value


def keep_run(src_path, dst_path):
    """Write ``src_path`` (a complete run) to ``dst_path`` with only its last snapshot, its
    datasets gzip-compressed; atomic (a copy cut short is never taken for a kept row)."""
    os.makedirs(os.path.dirname(dst_path) or ".", exist_ok=True)
    tmp = dst_path + ".tmp"
    with h5py.File(src_path, "r") as src, h5py.File(tmp, "w") as dst:
        _copy_attrs(src, dst)
        last = max(src[SNAPSHOTS]) if SNAPSHOTS in src and len(src[SNAPSHOTS]) else None

        def copy(name, obj):
            parts = name.split("/")
            if parts[0] == SNAPSHOTS and len(parts) > 1 and parts[1] != last:
                return
            if isinstance(obj, h5py.Group):
                _copy_attrs(obj, dst.require_group(name))
                return
            data = obj[()]
            big = obj.shape is not None and obj.size >= COMPRESS_MIN_ELEMENTS
            ds = dst.create_dataset(name, data=data, **(dict(compression="gzip", shuffle=True) if big else {}))
            _copy_attrs(obj, ds)

        src.visititems(copy)
    os.replace(tmp, dst_path)
    return dst_path
