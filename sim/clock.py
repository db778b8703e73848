"""The process's CPU time, the cost measure of runs and checkpoints, and a run's clock."""
import resource
import time
from dataclasses import dataclass, field


def cpu_s():
    """CPU seconds of this process and its finished children (the fluid solver once stopped):
    a cost that other jobs on the machine do not inflate as they do wall time."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


@dataclass
class RunClock:
    """A run's wall and CPU time across its resumes: what ran before the last resume, and when
    this process's part began."""
    started_wall_s: float = field(default_factory=time.time)
    started_cpu_s: float = field(default_factory=cpu_s)
    wall_before_resume_s: float = 0.0
    cpu_before_resume_s: float = 0.0
    resumed_at_s: float = None      # the simulated time the run was resumed at (None: from the start)

    def wall_s(self):
        return self.wall_before_resume_s + (time.time() - self.started_wall_s)

    def cpu_s(self):
        return self.cpu_before_resume_s + (cpu_s() - self.started_cpu_s)
