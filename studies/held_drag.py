"""What the held drag does to the net's own vibrations (why a net node's tau_p does not say
which coupling interval is safe for the net).

    /usr/bin/python3 -m studies.held_drag [--tau-steps 9.55]   -> markdown on stdout

The exchange holds each body's drag F = -m w_n / tau_p (w the slip, linearised about its
balance) over the interval dt_c = a tau_p. For a free body that is a forward-Euler step,
w_{n+1} = (1 - a) w_n: monotone up to a = 1, stable up to 2 (``coupling.drag
.relaxation_time_s``). A net node is not free: each of the net's modes is an oscillator of
its own frequency omega, and with the same tau_p on every node the held drag acts on each mode
alone. Over one interval (theta = omega dt_c) the mode's exact motion under the held force is

    [x, v]_{n+1} = [[cos, sin/omega - a (1 - cos)/(omega theta)],
                    [-omega sin, cos - a sin/theta]] [x, v]_n,

whose determinant is 1 - a sin(theta)/theta: modes whose period lies between one and two
intervals (pi < theta < 2 pi) grow for every a > 0, and those just under two intervals
(theta a little below pi) grow fastest. ``mode_growth_per_tau`` is that matrix's largest
eigenvalue as a growth rate in units of 1/tau_p; ``chain_growth_per_tau`` checks it on an
anchored chain of masses and springs stepped as YADE's NewtonIntegrator does (leapfrog, the
top of its spectrum at omega dt = 1, i.e. dt_safety 0.5), with the drag held over
``interval_steps`` steps."""
import argparse

import numpy as np


def mode_matrix(a, theta):
    """The held-drag update of one mode over an interval, in (x omega, v) so it is
    dimensionless: a = dt_c / tau_p, theta = omega dt_c."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, s - a * (1 - c) / theta], [-s, c - a * s / theta]])


def mode_growth_per_tau(a, theta):
    """ln(spectral radius) per interval over a: the mode's amplitude growth rate x tau_p."""
    return float(np.log(np.max(np.abs(np.linalg.eigvals(mode_matrix(a, theta))))) / a)


def worst_mode(a, theta_max, samples=20000):
    """(growth x tau_p, theta) of the fastest-growing mode with theta in (0, theta_max]."""
    thetas = np.linspace(theta_max / samples, theta_max, samples)
    g = np.array([mode_growth_per_tau(a, t) for t in thetas])
    k = int(np.argmax(g))
    return float(g[k]), float(thetas[k])


def chain_growth_per_tau(interval_steps, tau_steps, per_step=0.0, nodes=40, steps=60000, seed=0):
    """The slowest-decaying (or fastest-growing) amplitude of an anchored chain's free
    vibration, x tau_p, from random initial velocities: springs k and masses m with
    omega_max = 2 sqrt(k/m) and dt = 1 / omega_max, drag -m v / tau_p held over each
    interval. ``per_step`` b tau_p / m: the drag's response -b v taken every step instead and
    the rest, -(m / tau_p - b) v, held (``Coupling.drag_response`` "per_step"). Rescaled every
    50 intervals (the system is linear)."""
    k = m = 1.0
    dt = 1.0 / (2.0 * np.sqrt(k / m))
    tau = tau_steps * dt
    b = per_step * m / tau
    rng = np.random.default_rng(seed)
    x, v = np.zeros(nodes), rng.normal(size=nodes)
    force = np.zeros(nodes)
    log_energy, samples = 0.0, []
    for step in range(steps):
        if step % interval_steps == 0:
            force = -(m / tau - b) * v
            if step % (50 * interval_steps) == 0:
                ext = np.concatenate([[0.0], x, [0.0]])
                energy = 0.5 * m * v @ v + 0.5 * k * np.sum(np.diff(ext) ** 2)
                log_energy += np.log(energy)
                samples.append((step * dt / tau, log_energy))
                scale = 1.0 / np.sqrt(energy)
                x, v, force = x * scale, v * scale, force * scale
        ext = np.concatenate([[0.0], x, [0.0]])
        v = v + (k * (ext[2:] - 2.0 * x + ext[:-2]) + force - b * v) / m * dt
        x = x + v * dt
    t, le = np.array(samples).T
    half = len(t) // 2
    return float(np.polyfit(t[half:], le[half:], 1)[0] / 2.0)


def report(tau_steps, intervals=(1, 2, 3, 5, 9, 14, 16, 19)):
    lines = [f"tau_p = {tau_steps:g} DEM steps; the net's spectrum up to omega dt = 1 (dt_safety 0.5).", "",
             "| interval [steps] | a = dt_c / tau_p | free body: slip factor 1 - a | worst mode: growth x tau_p "
             "(period / interval) | chain of 40 nodes: growth x tau_p | the same, the response every step "
             "(b tau_p / m 0.84, 1, 1.19) |", "|---|---|---|---|---|---|"]
    for n in intervals:
        a = n / tau_steps
        g, theta = worst_mode(a, theta_max=float(n))
        worst = f"{g:+.3f} ({2 * np.pi / theta:.2f})" if g > 1e-9 else "none grows"
        per_step = ", ".join(f"{chain_growth_per_tau(n, tau_steps, q):+.3f}"
                             for q in (2 ** -0.25, 1.0, 2 ** 0.25))
        lines.append(f"| {n} | {a:.2f} | {1 - a:+.2f} | {worst} | "
                     f"{chain_growth_per_tau(n, tau_steps):+.3f} | {per_step} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tau-steps", type=float, default=9.55,
                    help="tau_p in DEM steps (paper_fast's nodes at dt_safety 0.5: 0.594 ms / 6.22e-5 s)")
    print(report(ap.parse_args(argv).tau_steps))


if __name__ == "__main__":
    main()
