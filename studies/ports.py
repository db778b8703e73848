"""Listening TCP sockets and the processes that hold them, read from /proc (Linux): what the
tests and ``bench/runner_bench.py`` use to show that a run opens no port.

    with PortWatch([os.getpid()]) as watch:   # samples until the block ends
        ...                                    # start the runs
    watch.tree      # listening sockets held by this process or its descendants
    watch.new       # every listening socket that appeared on the machine meanwhile
    watch.commands  # {pid: command line} of the processes the watch saw in the trees
"""
import os
import re
import threading

LISTEN = "0A"   # TCP_LISTEN in /proc/net/tcp's "st" column


def _address(hex_addr):
    """'0100007F:1F90' -> ('127.0.0.1', 8080); IPv6 addresses as 32 hex digits, '::' shortened."""
    host, port = hex_addr.split(":")
    if len(host) == 8:
        ip = ".".join(str(b) for b in reversed(bytes.fromhex(host)))
    else:
        words = [bytes.fromhex(host[i:i + 8])[::-1].hex() for i in range(0, 32, 8)]
        ip = ":".join(w[j:j + 4] for w in words for j in (0, 4))
        ip = "::" if set(ip) <= {"0", ":"} else ip
    return ip, int(port, 16)


def listening():
    """{socket inode: (address, port)} of every listening TCP socket (IPv4 and IPv6)."""
    out = {}
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = open(name).read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[3] == LISTEN:
                out[int(f[9])] = _address(f[1])
    return out


def _pids():
    return [int(p) for p in os.listdir("/proc") if p.isdigit()]


def socket_owners():
    """{socket inode: pid} over the processes whose descriptors this user may read."""
    out = {}
    for pid in _pids():
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                m = re.fullmatch(r"socket:\[(\d+)\]", os.readlink(f"/proc/{pid}/fd/{fd}"))
                if m:
                    out.setdefault(int(m.group(1)), pid)
        except OSError:
            continue
    return out


def descendants(root):
    """``root`` and every process below it."""
    children = {}
    for pid in _pids():
        try:
            stat = open(f"/proc/{pid}/stat").read()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        children.setdefault(ppid, []).append(pid)
    out, todo = set(), [root]
    while todo:
        p = todo.pop()
        if p not in out:
            out.add(p)
            todo.extend(children.get(p, []))
    return out


def command(pid):
    try:
        return open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return "?"


def snapshot():
    """[(address, port, pid, command)] of every listening socket now."""
    socks = listening()
    owners = socket_owners() if socks else {}
    return [(a, p, owners.get(i), command(owners[i]) if i in owners else "?") for i, (a, p) in socks.items()]


class PortWatch:
    """Samples the machine's listening sockets every ``interval_s`` in a thread; ``tree`` keeps
    those held by the process trees of ``roots`` (less the processes ``exclude``: a cluster's
    own daemons), ``new`` those absent when the watch started."""

    def __init__(self, roots, exclude=(), interval_s=0.2):
        self.roots, self.exclude, self.interval_s = list(roots), set(exclude), interval_s
        self.tree, self.new, self.samples, self.commands = set(), set(), 0, {}
        self._before = {(a, p) for a, p, _, _ in snapshot()}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self):
        while not self._stop.is_set():
            self.sample()
            self._stop.wait(self.interval_s)

    def sample(self):
        tree = set().union(*(descendants(r) for r in self.roots)) - self.exclude
        for pid in tree - set(self.commands):
            self.commands[pid] = command(pid)
        for a, p, pid, cmd in snapshot():
            if pid in tree:
                self.tree.add((a, p, cmd))
            if (a, p) not in self._before:
                self.new.add((a, p, cmd))
        self.samples += 1

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.sample()
