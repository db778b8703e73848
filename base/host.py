"""What a benchmark or a study's reference records about the host it ran on, and the OpenMP
threads YADE runs with on it."""
import os
import pathlib
import platform


def cpu_model():
    """The CPU's model name (/proc/cpuinfo)."""
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown cpu"


def stolen_cpu_s():
    """CPU time the hypervisor gave to other guests, summed over this machine's CPUs (/proc/stat)."""
    fields = pathlib.Path("/proc/stat").read_text().split("\n", 1)[0].split()
    return int(fields[8]) / os.sysconf("SC_CLK_TCK")


def threads():
    """The OpenMP threads YADE runs with here."""
    return int(os.environ.get("OMP_NUM_THREADS", "1") or 1)
