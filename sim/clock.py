"""The process's CPU time, the cost measure of runs and checkpoints."""
import resource


def cpu_s():
    """CPU seconds of this process and its finished children (the fluid solver once stopped):
    a cost that other jobs on the machine do not inflate as they do wall time."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime
