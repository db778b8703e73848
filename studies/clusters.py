"""Clusters on this one machine, to try ``studies.runner``'s executors (the tests and
``bench/runner_bench.py`` use them): a loopback Dask cluster, and a one-host Slurm.

    with LoopbackDask(workers=2, folder=d) as c:    # scheduler and workers on 127.0.0.1
        runner.run(plan, "dask", scheduler=c.address)
    with LocalSlurm(folder=d) as env:                # munged, slurmctld, slurmd (root only)
        ... env is os.environ with SLURM_CONF set: sbatch, squeue, sinfo find this cluster

Their ports are the cluster's, all on 127.0.0.1 (Slurm's by CommunicationParameters
NoCtldInAddrAny and NoInAddrAny: by default slurmctld and slurmd bind every interface).
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import time

PYTHON = "/usr/bin/python3"
START_TIMEOUT_S = 60.0


class ClusterUnavailable(RuntimeError):
    """The cluster cannot be started here (what is missing, or what did not come up)."""


class LoopbackDask:
    """A Dask scheduler and ``workers`` workers of ``threads`` threads each, every server bound
    to 127.0.0.1 (the dashboards too); workers without a nanny, so that killing one kills it."""

    def __init__(self, folder, workers=2, threads=1):
        self.folder, self.n_workers, self.threads = str(folder), workers, threads
        self.scheduler, self.workers, self.address = None, [], None

    def _start(self, args, log):
        return subprocess.Popen([PYTHON, "-m", *args], stdout=open(os.path.join(self.folder, log), "w"),
                                stderr=subprocess.STDOUT)

    def __enter__(self):
        try:
            import distributed
        except ImportError as err:
            raise ClusterUnavailable(f"no Dask here ({err}; tools/setup.sh installs python3-distributed)") from None
        os.makedirs(self.folder, exist_ok=True)
        loop = ["--host", "127.0.0.1", "--dashboard-address", "127.0.0.1:0"]
        info = os.path.join(self.folder, "scheduler.json")
        if os.path.exists(info):
            os.remove(info)
        self.scheduler = self._start(["distributed.cli.dask_scheduler", "--port", "0", *loop, "--scheduler-file", info],
                                     "scheduler.log")
        try:
            deadline = time.time() + START_TIMEOUT_S
            while not os.path.isfile(info):
                if time.time() > deadline or self.scheduler.poll() is not None:
                    raise ClusterUnavailable(f"the Dask scheduler did not start (see {self.folder}/scheduler.log)")
                time.sleep(0.2)
            time.sleep(0.2)   # the file is written whole, but give the writer its close
            self.address = json.load(open(info))["address"]
            self.workers = [self._start(["distributed.cli.dask_worker", self.address, "--nthreads", str(self.threads),
                                         "--no-nanny", *loop, "--name", f"w{k}"], f"worker{k}.log")
                            for k in range(1, self.n_workers + 1)]
            with distributed.Client(self.address, timeout=START_TIMEOUT_S) as client:
                client.wait_for_workers(self.n_workers, timeout=START_TIMEOUT_S)
        except BaseException:
            self.__exit__()
            raise
        return self

    @property
    def pids(self):
        return [p.pid for p in [self.scheduler, *self.workers] if p is not None]

    def __exit__(self, *exc):
        procs = [p for p in [self.scheduler, *self.workers] if p is not None]
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LocalSlurm:
    """munged, slurmctld and slurmd for this host, with their state, spool, logs and
    configuration in ``folder``; the node has this machine's cores. Needs root (slurmd runs
    jobs as their users) and the ``munge`` key Debian's package makes."""

    def __init__(self, folder):
        self.folder = str(folder)
        self.env = None

    def _pid_files(self):
        return [os.path.join(self.folder, n) for n in ("slurmd.pid", "slurmctld.pid", "munged.pid")]

    @property
    def pids(self):
        """The daemons' pids (slurmd first: the jobs' processes are its descendants)."""
        out = []
        for path in self._pid_files():
            try:
                out.append(int(open(path).read().split()[0]))
            except (OSError, ValueError, IndexError):
                pass
        return out

    def __enter__(self):
        missing = [b for b in ("munged", "slurmctld", "slurmd", "sbatch", "sinfo") if shutil.which(b) is None]
        if missing:
            raise ClusterUnavailable(f"no Slurm here ({', '.join(missing)} missing; tools/setup.sh installs slurm-wlm)")
        if os.geteuid() != 0:
            raise ClusterUnavailable("a local Slurm needs root (slurmd)")
        if not os.path.isfile("/etc/munge/munge.key"):
            raise ClusterUnavailable("no /etc/munge/munge.key (Debian's munge package writes it)")
        d = self.folder
        for sub in ("state", "spool"):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        conf = os.path.join(d, "slurm.conf")
        with open(conf, "w") as f:
            f.write(f"""ClusterName=debrisflow
SlurmctldHost=localhost(127.0.0.1)
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
AuthType=auth/munge
AuthInfo=socket={d}/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs={os.cpu_count()} State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
""")
        self.env = dict(os.environ, SLURM_CONF=conf)
        try:
            # --force: munged refuses a folder under /tmp it does not own otherwise
            for cmd in (["munged", f"--socket={d}/munge.socket", f"--pid-file={d}/munged.pid", "--force",
                         f"--log-file={d}/munged.log", f"--seed-file={d}/munged.seed"],
                        ["slurmctld", "-f", conf], ["slurmd", "-f", conf]):
                out = subprocess.run(cmd, env=self.env, capture_output=True, text=True)
                if out.returncode:
                    raise ClusterUnavailable(f"{cmd[0]} did not start: {out.stderr.strip()[-300:]}")
            deadline, state = time.time() + START_TIMEOUT_S, ""
            while state != "idle":
                if time.time() > deadline:
                    raise ClusterUnavailable(f"Slurm's node did not become idle within {START_TIMEOUT_S:.0f} s "
                                             f"(state {state!r}; see {d}/slurmd.log)")
                time.sleep(0.5)
                state = subprocess.run(["sinfo", "-h", "-o", "%T"], env=self.env, capture_output=True,
                                       text=True).stdout.strip()
        except BaseException:
            self.__exit__()
            raise
        return self.env

    def __exit__(self, *exc):
        for pid in self.pids:
            try:
                os.kill(pid, signal.SIGTERM)
            except OSError:
                pass
