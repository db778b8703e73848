"""The paper's trends as claims with verdict rules: pure functions of the runs' metrics (no
figures, no files). Each study kind's claims take the runs done (dicts with ``p``, the table
row, and ``m``, ``studies.runs.metrics``) and how many the table has; a verdict on fewer runs
says so. The paper's numbers the rules use are in ``PAPER``, once."""
import math

import numpy as np

from .formatting import fmt

HOLDS, FAILS, NA = "holds", "does not hold", "cannot be evaluated"

# the paper's numbers (SPEC "Trends", Table 3, Fig. 8b) that the verdicts test against
PAPER = {
    "threshold_solid_fraction": 0.5508,         # Group II: growth levels off above ~55 %
    "strength_transition_MPa": 19.0,            # breakage disappears above ~19 MPa ...
    "strength_transition_window_MPa": 2.0,      # ... judged within this much
    "strength_transition_stiffness_N_m3": 4e8,  # ... at 400 MN/m
    "retained_percent": {"I": 91.82, "II": 92.24, "III": 96.84},   # phi 23.73 %, H2 1.06 m, 35 deg
    "fig18_kink_behind_line_m": 0.32,           # Fig. 18: the deformed net's kink behind the line
}
THRESHOLD_PHI = PAPER["threshold_solid_fraction"]
LINEAR_R2_MIN = 0.9      # "about linear": the least-squares fit explains 90 % of the variance
RANK_CORRELATION_MIN = 0.8   # a consistent trend: |Spearman rho| at least this


class Claim:
    def __init__(self, text, numbers, verdict, rule):
        self.text, self.numbers, self.verdict, self.rule = text, numbers, verdict, rule

    def md(self):
        return f"- **{self.text}** — {self.numbers}. Rule: {self.rule}. **{self.verdict}**."


def rank_correlation(x, y):
    """Spearman's rank correlation of y with x (no ties expected)."""
    rank = lambda a: np.argsort(np.argsort(a))  # noqa: E731
    return float(np.corrcoef(rank(x), rank(y))[0, 1])


def strictly_increasing(values):
    v = np.asarray(values, dtype=float)
    return bool(len(v) >= 2 and np.all(np.diff(v) > 0))


def on_fewer(verdict, n, expected_n):
    return verdict + (f" (on {n} of {expected_n} runs)" if n < expected_n else "")


def series_claim(text, xs, ys, xunit, yunit, expected_n, rule="strictly increasing over the runs present"):
    pairs = [(x, y) for x, y in zip(xs, ys) if np.isfinite(y)]
    numbers = f"{', '.join(fmt(x) for x, _ in pairs)} {xunit}: {', '.join(fmt(y) for _, y in pairs)} {yunit}"
    if len(pairs) < 2:
        return Claim(text, numbers or "no runs", f"{NA} (fewer than 2 runs)", rule)
    verdict = HOLDS if strictly_increasing([y for _, y in pairs]) else FAILS
    return Claim(text, numbers, on_fewer(verdict, len(pairs), expected_n), rule)


def linear_fit(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    a, b = np.polyfit(x, y, 1)
    ss_res = float(np.sum((y - (a * x + b)) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    return a, b, r2


def velocity_force_fit(done):
    """(max mean flow velocities, peak forces, finite mask, fit or None) of Group I's runs."""
    v = np.array([r["m"]["max_mean_velocity_x_m_s"] for r in done])
    f = np.array([r["m"]["peak_impact_N"] for r in done])
    ok = np.isfinite(v) & np.isfinite(f)
    fit = linear_fit(v[ok], f[ok]) if ok.sum() >= 2 and np.ptp(v[ok]) > 0 else None
    return v, f, ok, fit


def slope_claims(done, expected_n):
    done = sorted(done, key=lambda r: r["p"]["slope_deg"])
    th = [r["p"]["slope_deg"] for r in done]
    claims = [
        series_claim("Peak impact force grows with slope angle (20-35 deg)", th,
                     [r["m"]["peak_impact_N"] for r in done], "deg", "N", expected_n),
        series_claim("Stationary impact force grows with slope angle (20-35 deg)", th,
                     [r["m"]["stationary_impact_N"] for r in done], "deg", "N", expected_n),
    ]
    v, f, ok, fit = velocity_force_fit(done)
    rule = (f"linear least-squares fit of peak force on max flow velocity; holds if R^2 >= "
            f"{LINEAR_R2_MIN:g} (needs >= 3 runs)")
    text = "Peak force grows about linearly with the maximum flow velocity"
    if fit is None or ok.sum() < 3:
        claims.append(Claim(text, f"{int(ok.sum())} runs", f"{NA} (fewer than 3 runs)", rule))
    else:
        nums = (f"v = {', '.join(fmt(x) for x in v[ok])} m/s, F = {', '.join(fmt(x) for x in f[ok])} N; "
                f"slope {fit[0]:.4g} N s/m, R^2 = {fit[2]:.3f}")
        verdict = HOLDS if fit[0] > 0 and fit[2] >= LINEAR_R2_MIN else FAILS
        claims.append(Claim(text, nums, on_fewer(verdict, int(ok.sum()), expected_n), rule))
    return claims


def growth_then_level(phis, vals):
    """(verdict, rule) for "grows with phi up to ~55 %, then levels off"."""
    rule = ("below the threshold (phi <= 55.08 %) the values rise with phi (Spearman rank correlation "
            f">= {RANK_CORRELATION_MIN:g}; with two runs there, the higher phi's value is the larger), "
            "and above it the slope dv/dphi from the last run at or below 55.08 % (the pivot) to the highest phi is less than half "
            "the mean slope below it (v(pivot) - v(lowest phi)) / (pivot - lowest phi)")
    phis, vals = np.asarray(phis, float), np.asarray(vals, float)
    ok = np.isfinite(vals)
    phis, vals = phis[ok], vals[ok]
    below = phis <= THRESHOLD_PHI + 1e-9
    if below.sum() < 2 or not np.any(~below):
        return f"{NA} (needs >= 2 runs up to 55.08 % and one above)", rule
    rho = (rank_correlation(phis[below], vals[below]) if below.sum() >= 3
           else float(np.sign(vals[below][np.argmax(phis[below])] - vals[below][np.argmin(phis[below])])))
    i_t = int(np.flatnonzero(below)[np.argmax(phis[below])])
    lo = int(np.argmin(np.where(below, phis, np.inf)))
    slope_below = (vals[i_t] - vals[lo]) / (phis[i_t] - phis[lo])
    above = np.flatnonzero(~below)
    j = int(above[np.argmax(phis[above])])
    slope_above = (vals[j] - vals[i_t]) / (phis[j] - phis[i_t])
    grows = rho >= RANK_CORRELATION_MIN
    levels = slope_below > 0 and abs(slope_above) < 0.5 * slope_below
    verdict = HOLDS if grows and levels else FAILS
    pivot = "" if np.isclose(phis[i_t], THRESHOLD_PHI) else f"; pivot {100 * phis[i_t]:.2f} %, no run at 55.08 %"
    return (f"{verdict} (rank correlation up to 55.08 % {rho:.2f}, needs >= {RANK_CORRELATION_MIN:g}; "
            f"slope per unit phi {slope_below:.3g} up to it and {slope_above:.3g} above, needs |above| < half the slope up to it{pivot})",
            rule)


def by_fluid(done):
    out = {}
    for r in sorted(done, key=lambda r: r["p"]["solid_fraction"]):
        out.setdefault(r["p"]["fluid"], []).append(r)
    return out


def solid_fraction_value(run, key):
    """A Group II run's value: ``peak_norm`` its peak force over F_T, else the metric ``key``."""
    return run["m"]["peak_impact_N"] / run["m"]["F_T_N"] if key == "peak_norm" else run["m"][key]


def solid_fraction_claims(done, expected_n):
    claims = []
    for fluid, rs in by_fluid(done).items():
        phi = [r["p"]["solid_fraction"] for r in rs]
        for what, key in (("Normalised peak force", "peak_norm"), ("Retained mass", "retained_fraction")):
            vals = [solid_fraction_value(r, key) for r in rs]
            verdict, rule = growth_then_level(phi, vals)
            nums = ", ".join(f"{100 * p:.2f} %: {fmt(v, 3)}" for p, v in zip(phi, vals))
            if key == "peak_norm" and fluid == "mixture":
                old = [r["m"]["peak_impact_N"] / r["m"]["F_T_grains_N"] for r in rs]
                nums += (" (F_T = m_T g sin theta, m_T grains plus water; over the grains' F_T alone: "
                         + ", ".join(f"{100 * p:.2f} %: {fmt(v, 3)}" for p, v in zip(phi, old)) + ")")
            claims.append(Claim(f"{what} ({fluid}) grows with solid fraction up to ~55 %, then levels off",
                                nums, verdict, rule))
    pairs = {}
    for r in done:
        pairs.setdefault(round(r["p"]["solid_fraction"], 6), {})[r["p"]["fluid"]] = r
    twins = [(phi, d["mixture"], d["dry"]) for phi, d in sorted(pairs.items()) if "mixture" in d and "dry" in d]
    for text, key, sign in (("A mixture's peak force exceeds its dry twin's", "peak_impact_N", 1),
                            ("A mixture's retained mass is lower than its dry twin's", "retained_fraction", -1)):
        rule = "mixture vs dry at every solid fraction where both ran; holds if it is so at all of them"
        if not twins:
            claims.append(Claim(text, "no mixture/dry pair ran", f"{NA} (no pair)", rule))
            continue
        nums = "; ".join(f"{100 * phi:.2f} %: mixture {fmt(m['m'][key])} vs dry {fmt(d['m'][key])}" for phi, m, d in twins)
        ok = [sign * (m["m"][key] - d["m"][key]) > 0 for _, m, d in twins]
        verdict = HOLDS if all(ok) else f"{FAILS} ({sum(ok)} of {len(ok)} pairs)"
        claims.append(Claim(text, nums, verdict, rule))
    return claims


def strength_transition_verdict(strengths_MPa, broken_bonds):
    """Verdict on "breakage disappears above about 19 MPa" (rule in failure_strength_claims)."""
    centre, window = PAPER["strength_transition_MPa"], PAPER["strength_transition_window_MPa"]
    lo, hi = centre - window, centre + window
    broke = [x for x, n in zip(strengths_MPa, broken_bonds) if n > 0]
    if not broke:
        return f"{FAILS} (no run broke, down to {min(strengths_MPa):g} MPa)"
    s_b = max(broke)
    above = [x for x in strengths_MPa if x > s_b]
    s_0 = min(above) if above else math.inf
    if s_b >= hi or s_0 < lo:
        verdict = FAILS
    elif s_b >= lo and s_0 <= hi:
        verdict = HOLDS
    else:
        verdict = f"{NA} (runs too far apart)" if above else f"{NA} (no intact run above it)"
    return verdict + (f" (last breaking strength {s_b:g} MPa, intact from {s_0:g} MPa)" if above
                      else f" (every run up to {max(strengths_MPa):g} MPa broke)")


def implied_note(runs, label):
    """Which of the runs (``label(run)`` each) were not run: an intact run at a lower strength
    stands for them (studies.summarize.implied_by_intact)."""
    implied = [label(r) for r in runs if "implied_by" in r]
    if not implied:
        return ""
    return f" ({', '.join(implied)} not run: they stand on an intact run at a lower strength)"


def failure_strength_claims(done, expected_n):
    rs = sorted(done, key=lambda r: r["p"]["bond_strength_Pa"])
    s = [r["p"]["bond_strength_Pa"] / 1e6 for r in rs]
    rule = ("the largest strength at which some bond broke, s_b, and the next strength run, s_0 (intact, "
            "as every run above s_b): the transition lies in (s_b, s_0]; holds if that bracket lies within "
            "17-21 MPa (s_b >= 17 and s_0 <= 21 MPa: within 2 MPa of 19 MPa), does not hold if it lies "
            "outside (s_0 < 17 or s_b >= 21 MPa), else the runs are too far apart to decide")
    k = {r["p"]["bond_k_n_per_area_N_m3"] for r in rs}
    text = "Breakage disappears above a bond strength of about 19 MPa at 400 MN/m stiffness"
    nums = ", ".join(f"{x:g} MPa: {r['m']['broken_bonds']}" for x, r in zip(s, rs)) + " broken bonds"
    sig = [r["m"].get("max_sigma_Pa", np.nan) for r in rs]
    if np.any(np.isfinite(sig)):
        nums += (f"; the largest bond stress of Eq. 22 reached {np.nanmax(sig) / 1e6:.3g} MPa "
                 f"(largest utilisation {np.nanmax([r['m'].get('max_utilisation', np.nan) for r in rs]):.3g})")
    nums += implied_note(rs, lambda r: f"{r['p']['bond_strength_Pa'] / 1e6:g} MPa")
    if len(rs) < 2:
        return [Claim(text, nums or "no runs", f"{NA} (fewer than 2 runs)", rule)]
    verdict = on_fewer(strength_transition_verdict(s, [r["m"]["broken_bonds"] for r in rs]), len(rs), expected_n)
    if k != {PAPER["strength_transition_stiffness_N_m3"]}:
        verdict += f" (stiffness {sorted(k)}, not 4e8 only)"
    return [Claim(text, nums, verdict, rule)]


# The paper's Figs. 15-16 (Section 3.4.2), one statement per bond strength: how the maximum total
# tensile force goes with the bond stiffness (sign of the rank correlation, 0 for "no consistent
# trend") and the failure modes seen. Keyed by the strength in MPa.
STIFFNESS_STATEMENTS = {
    5.0: (-1, "every stiffness breaks in Mode I (bottom edge to lateral edges)", {"I"}),
    13.0: (0, "the failure modes differ between stiffnesses (I, II and IV all appear)", None),
    20.0: (1, "every stiffness deforms without breaking (Mode IV)", {"IV"}),
}


def failure_stiffness_claims(done, expected_n):
    """Figs. 15-16: at each of the paper's three strengths, the maximum total tensile force against
    the bond stiffness, and the failure modes."""
    claims = []
    trend_words = {-1: "falls with", 0: "shows no consistent trend with", 1: "rises with"}
    for strength, (sign, modes_text, modes) in STIFFNESS_STATEMENTS.items():
        rs = sorted((r for r in done if np.isclose(r["p"]["bond_strength_Pa"] / 1e6, strength)),
                    key=lambda r: r["p"]["bond_k_n_per_area_N_m3"])
        k = [r["p"]["bond_k_n_per_area_N_m3"] for r in rs]
        force = [r["m"]["max_tensile_N"] for r in rs]
        text = f"At {strength:g} MPa the maximum total tensile force {trend_words[sign]} the bond stiffness (Fig. 16)"
        rule = (f"Spearman rank correlation rho of the maximum total tensile force with the stiffness over the runs "
                f"at {strength:g} MPa (needs >= 3); a consistent trend is |rho| >= {RANK_CORRELATION_MIN:g}")
        nums = (", ".join(f"{x:.3g} N/m^3: {fmt(f)} N ({r['m']['mode']})" for x, f, r in zip(k, force, rs))
                or f"no run at {strength:g} MPa")
        nums += implied_note(rs, lambda r: f"{r['p']['bond_k_n_per_area_N_m3']:.3g} N/m^3")
        if len(rs) < 3:
            claims.append(Claim(text, nums, f"{NA} (fewer than 3 runs)", rule))
        else:
            rho = rank_correlation(k, force)
            nums += f"; rho {rho:.2f}, range (max - min) / mean {100 * np.ptp(force) / np.mean(force):.0f} %"
            ok = abs(rho) < RANK_CORRELATION_MIN if sign == 0 else sign * rho >= RANK_CORRELATION_MIN
            claims.append(Claim(text, nums, HOLDS if ok else FAILS, rule))
        text = f"At {strength:g} MPa {modes_text} (Fig. 15)"
        rule = ("the mode of every run at this strength is " + " or ".join(sorted(modes)) if modes
                else "the runs at this strength show at least two of the modes I-IV (an intact net with "
                     "moderate deformation is none of them)")
        seen = [r["m"]["mode"] for r in rs]
        nums = ", ".join(f"{x:.3g} N/m^3: {m}" for x, m in zip(k, seen)) or f"no run at {strength:g} MPa"
        if len(rs) < 2:
            claims.append(Claim(text, nums, f"{NA} (fewer than 2 runs)", rule))
        else:
            ok = set(seen) <= modes if modes else len(set(seen) & {"I", "II", "III", "IV"}) > 1
            claims.append(Claim(text, nums, HOLDS if ok else FAILS, rule))
    return claims


def components_of(run):
    return [c for c in str(run["bonds_attrs"].get("components", "")).split(",") if c]


BARRIER_ORDER = {"I": 0, "II": 1, "III": 2}


def barrier_types_claims(done, expected_n):
    rs = sorted(done, key=lambda r: BARRIER_ORDER.get(r["p"]["barrier_type"], 9))
    types = [r["p"]["barrier_type"] for r in rs]
    rule_dec = "strictly decreasing from Barrier I to II to III over the runs present"

    def decreasing(text, key, unit):
        vals = [r["m"][key] for r in rs]
        nums = ", ".join(f"{t}: {fmt(v)} {unit}" for t, v in zip(types, vals))
        if len(rs) < 2:
            return Claim(text, nums or "no runs", f"{NA} (fewer than 2 runs)", rule_dec)
        verdict = HOLDS if strictly_increasing(-np.asarray(vals, float)) else FAILS
        return Claim(text, nums, on_fewer(verdict, len(rs), expected_n), rule_dec)

    claims = [decreasing("Double twists and cables reduce deformation (max elongation)", "max_elongation_m", "m"),
              decreasing("Double twists and cables reduce the peak impact force", "peak_impact_N", "N")]
    three = [r for r in rs if r["p"]["barrier_type"] == "III"]
    rule = "Barrier III: the peak over time of the mean force per bond, per component; holds if the cable's is the largest"
    if not three:
        claims.append(Claim("Cables carry the largest average force per bond", "no Barrier III run", f"{NA}", rule))
        claims.append(Claim("The lower cable peaks first", "no Barrier III run", f"{NA}", "peak times of the cables"))
    else:
        m = three[0]["m"]
        per = {c: m.get(f"max_mean_force_per_bond_{c}_N", np.nan) for c in components_of(three[0]["run"])}
        per = {c: v for c, v in per.items() if np.isfinite(v)}
        nums = ", ".join(f"{c}: {fmt(v)} N" for c, v in per.items())
        verdict = (HOLDS if per and max(per, key=per.get) == "cable" else FAILS) if "cable" in per else f"{NA} (no cable series)"
        claims.append(Claim("Cables carry the largest average force per bond", nums, verdict, rule))
        tk = sorted((k for k in m if k.startswith("t_peak_cable_")), key=lambda k: int(k.split("_")[3]))
        times = [m[k] for k in tk]
        nums = ", ".join(f"cable No. {k.split('_')[3]}: {fmt(t)} s" for k, t in zip(tk, times))
        rule = "time of each cable's peak force, cables numbered from the bottom; holds if No. 1 peaks strictly before every other"
        if len(times) < 2:
            claims.append(Claim("The lower cable peaks first", nums or "no cable series", f"{NA}", rule))
        else:
            claims.append(Claim("The lower cable peaks first", nums,
                                HOLDS if all(times[0] < t for t in times[1:]) else FAILS, rule))
    paper = PAPER["retained_percent"]
    nums = ", ".join(f"{t}: {fmt(100 * r['m']['retained_fraction'])} % (paper {paper.get(t, 'n/a')} %)" for t, r in zip(types, rs))
    claims.append(Claim("Retained mass rises from Barrier I to III (SPEC's measured numbers, Fig. 8b: not in its "
                        "trend list)", nums,
                        (HOLDS if strictly_increasing([r["m"]["retained_fraction"] for r in rs]) else FAILS)
                        if len(rs) >= 2 else f"{NA} (fewer than 2 runs)", "strictly increasing from I to III"))
    return claims


def cables_claims(done, expected_n):
    """The paper (Section 3.3): "the loaded cable sustains the largest deformation in each loading case"."""
    text = "The loaded cable sustains the largest deformation in each loading case"
    rule = "in each run, the cable with the largest out-of-plane displacement is the loaded one"
    parts, ok = [], []
    for r in sorted(done, key=lambda r: r["p"]["loaded_cable"]):
        disp = {int(k.split("_")[3]): v for k, v in r["m"].items() if k.startswith("max_displacement_cable_")}
        if not disp:
            continue
        largest = max(disp, key=disp.get)
        loaded = int(r["p"]["loaded_cable"])
        ok.append(largest == loaded)
        parts.append(f"cable No. {loaded} loaded: largest No. {largest}, "
                     + ", ".join(f"No. {c} {1e3 * v:.3g} mm" for c, v in sorted(disp.items())))
    if not ok:
        return [Claim(text, "no run with cable profiles", f"{NA}", rule)]
    verdict = HOLDS if all(ok) else f"{FAILS} ({sum(ok)} of {len(ok)} runs)"
    return [Claim(text, "; ".join(parts), on_fewer(verdict, len(ok), expected_n), rule)]


def drag_law_claims(done, expected_n):
    rs = sorted(done, key=lambda r: r["p"]["drag_law"])
    nums = "; ".join(f"{r['p']['drag_law']}: peak {fmt(r['m']['peak_impact_N'])} N, 50 ms peak "
                     f"{fmt(r['m']['peak_impact_smoothed_N'])} N, stationary {fmt(r['m']['stationary_impact_N'])} N, "
                     f"retained {fmt(100 * r['m']['retained_fraction'])} %, max mean v_x "
                     f"{fmt(r['m']['max_mean_velocity_x_m_s'])} m/s" for r in rs)
    return [Claim("(No trend of SPEC's list is about the drag law: the laws side by side)", nums or "no runs",
                  "not applicable", "none")]


def twins_claims(done, expected_n):
    keys = (("peak_impact_N", "peak force"), ("peak_impact_smoothed_N", "50 ms peak"),
            ("stationary_impact_N", "stationary force"), ("retained_fraction", "retained fraction"),
            ("max_elongation_m", "max elongation"))
    nums = []
    for k, label in keys:
        v = np.array([r["m"][k] for r in done], float)
        if len(v) >= 2 and np.all(np.isfinite(v)) and v.mean():
            nums.append(f"{label} {fmt(v.mean())} (spread {100 * np.ptp(v) / abs(v.mean()):.1f} %)")
    return [Claim("(No trend of SPEC's list: the twins' mean and spread, (max - min) / mean)",
                  "; ".join(nums) or "fewer than 2 runs", "not applicable", "none")]
