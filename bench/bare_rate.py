"""The host's bare-YADE rate now, to quote beside a whole run timed on this (shared) host.

    /usr/bin/python3 -m bench.bare_rate [--state DIR] [--repeats 3] [--label TEXT]
        -> appends one entry to bench/bare_rate_log.json

Issue 17's goal is stated for a machine whose bare rate on the bench is 2.5 M particle-steps
per second; this host's varies about 2x from day to day, so a whole run's wall time says
little without the rate measured just before and after it. The measurement is
``bench.dem_overhead``'s bare variant (the dry `quick` impact from t = 1 s, YADE's collider,
contact laws and integrator alone, 20,000 steps) on 1 OpenMP thread, ``--repeats`` fresh
processes; the entry keeps every rate, their median, the time and ``--label``. ``--state``
reuses a prepared checkpoint directory (prepared there when it holds none)."""
import argparse
import datetime
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

from bench.dem_overhead import STEPS, _run

LOG = pathlib.Path(__file__).with_name("bare_rate_log.json")


def prepared_state(state=None):
    """A checkpoint directory of bench.dem_overhead.prepare: ``state`` (prepared there when it
    holds none) or a new temporary one."""
    state = state or tempfile.mkdtemp(prefix="bare_rate_")
    os.makedirs(state, exist_ok=True)
    if not any(name.endswith(".checkpoint.pkl") for name in os.listdir(state)):
        subprocess.run([sys.executable, "-c", f"from bench.dem_overhead import prepare; prepare({state!r})"],
                       check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    return state


def bare_rates(state, repeats):
    """Bare YADE's particle-steps per second on 1 thread from ``state``, one per fresh process."""
    return [_run(state, 1, "bare")["particle_steps_per_s"] for _ in range(repeats)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--state", help="checkpoint directory of bench.dem_overhead.prepare (reused)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--label", default="", help="what the entry is measured beside")
    a = ap.parse_args(argv)
    state = prepared_state(a.state)
    start = datetime.datetime.now(datetime.timezone.utc)
    rates = bare_rates(state, a.repeats)
    entry = {"start": start.isoformat(timespec="seconds"),
             "end": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
             "label": a.label, "steps": STEPS, "threads": 1,
             "bare_M_particle_steps_s": [r / 1e6 for r in rates],
             "median_M_particle_steps_s": statistics.median(rates) / 1e6}
    log = json.loads(LOG.read_text()) if LOG.exists() else []
    log.append(entry)
    LOG.write_text(json.dumps(log, indent=2) + "\n")
    print(f"[bare_rate] {a.label or 'now'}: median {entry['median_M_particle_steps_s']:.2f} M "
          f"particle-steps/s (1 thread; {', '.join(f'{r / 1e6:.2f}' for r in rates)})", flush=True)


if __name__ == "__main__":
    main()
