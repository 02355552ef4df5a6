"""Prints the tables of README.md from the sweeps' results.csv in this folder (and figure 4's
committed table in ../macro/tables): python3 tables.py

Means over networks with their SEMs. "paired" ratios use only the networks (seeds) present in
both sets: the mean of A / B - 1 per network, or, for figure 4(d), the ratio of the two means
with its SEM by the delta method and the two means' covariance (what `springnet reproduce`
writes in peak_stress_ratio.csv). Stresses are -P_yy / mu.
"""

import csv
import glob
import os
import statistics as st

HERE = os.path.dirname(os.path.abspath(__file__))


def load(pattern, tstar=None):
    """{p: {seed: row}} of the runs with a peak in every results.csv matching pattern."""
    out = {}
    for path in sorted(glob.glob(os.path.join(HERE, pattern, "results.csv"))):
        for row in csv.DictReader(open(path)):
            if row["peak_stress"] == "":
                continue
            if tstar is not None and float(row["tstar"]) != tstar:
                continue
            out.setdefault(float(row["p"]), {})[int(row["seed"])] = row
    return out


def mean_sem(values):
    m = st.mean(values)
    return m, (st.stdev(values) / len(values) ** 0.5 if len(values) > 1 else float("nan"))


def paired_ratio(pairs):
    """x / a of two means over the same networks, and its SEM (delta method, covariance)."""
    n = len(pairs)
    x, sx = mean_sem([p[0] for p in pairs])
    a, sa = mean_sem([p[1] for p in pairs])
    cov = sum((p[0] - x) * (p[1] - a) for p in pairs) / ((n - 1) * n)
    r = x / a
    rel = (sx / x) ** 2 + (sa / a) ** 2 - 2 * cov / (x * a)
    return r, abs(r) * max(rel, 0.0) ** 0.5


def set_table(size, sets):
    print(f"L = {size}:\n")
    print("| p | set | networks | sigma_p (mu) | epsilon_p | failure strain | core-seconds per network |")
    print("|---|---|---|---|---|---|---|")
    for p in (0.65, 0.9):
        for label, data in sets:
            rows = list(data.get(p, {}).values())
            if not rows:
                continue
            sp = mean_sem([float(r["peak_stress"]) for r in rows])
            ep = mean_sem([float(r["peak_strain"]) for r in rows])
            fs = [float(r["failure_strain"]) for r in rows if r["failure_strain"]]
            if len(fs) >= 2:
                fsm = mean_sem(fs)
                failure = f"{fsm[0]:.3f} ± {fsm[1]:.3f}"
                if len(fs) < len(rows):
                    failure += f" ({len(fs)} of {len(rows)} failed)"
            else:
                failure = f"{len(fs)} of {len(rows)} failed"
            wall = st.mean(float(r["wall_seconds"]) for r in rows)
            print(
                f"| {p} | {label} | {len(rows)} | {sp[0]:.5f} ± {sp[1]:.5f} | "
                f"{ep[0]:.4f} ± {ep[1]:.4f} | {failure} | {wall:.1f} |"
            )
    print()


def paired_table(size, pairs):
    print(f"L = {size}:\n")
    print("| p | A | B | networks | sigma_p, A / B - 1, paired by network |")
    print("|---|---|---|---|---|")
    for p in (0.65, 0.9):
        for (la, a), (lb, b) in pairs:
            A, B = a.get(p, {}), b.get(p, {})
            seeds = sorted(set(A) & set(B))
            if len(seeds) < 2:
                continue
            d = [float(A[s]["peak_stress"]) / float(B[s]["peak_stress"]) - 1 for s in seeds]
            m, se = mean_sem(d)
            print(f"| {p} | {la} | {lb} | {len(seeds)} | {100 * m:+.1f} ± {100 * se:.1f} % |")
    print()


def figure_4d(size, macro, references):
    print(f"Figure 4(d) at L = {size}: sigma_p / sigma_p,ath, paired by network, ± SEM\n")
    tstars = sorted(macro)
    print("| p | T* | " + " | ".join(f"over {name}" for name, _ in references) + " |")
    print("|---|---|" + "---|" * len(references))
    for p in (0.65, 0.9):
        for t in tstars:
            here = macro.get(t, {}).get(p, {})
            cells = []
            for _, ref in references:
                ath = ref.get(p, {})
                pairs = [
                    (float(here[s]["peak_stress"]), float(ath[s]["peak_stress"]))
                    for s in sorted(set(here) & set(ath))
                ]
                if len(pairs) < 2:
                    cells.append("-")
                    continue
                r, se = paired_ratio(pairs)
                cells.append(f"{r:.3f} ± {se:.3f} ({len(pairs)})")
            print(f"| {p} | {t:g} | " + " | ".join(cells) + " |")
    print()


def macro_table(path):
    """{T*: {p: {seed: row}}} of figure 4's committed runs at L = 128."""
    out = {}
    for row in csv.DictReader(open(path)):
        if row["peak_stress"] == "":
            continue
        out.setdefault(float(row["tstar"]), {}).setdefault(float(row["p"]), {})[
            int(row["seed"])
        ] = row
    return out


aqs64 = load("L64_aqs_ftol1e-3")
aqs64_tight = load("L64_aqs_ftol1e-4")
dyn64 = load("L64_dynamics_T1e-8")
set_table(64, [("AQS, ftol 1e-3", aqs64), ("AQS, ftol 1e-4", aqs64_tight), ("dynamics, T* = 1e-8", dyn64)])
paired_table(
    64,
    [
        (("AQS, ftol 1e-3", aqs64), ("dynamics, T* = 1e-8", dyn64)),
        (("AQS, ftol 1e-4", aqs64_tight), ("dynamics, T* = 1e-8", dyn64)),
        (("AQS, ftol 1e-4", aqs64_tight), ("AQS, ftol 1e-3", aqs64)),
    ],
)

aqs128 = load("L128_p*_aqs_ftol1e-3*")
dyn128 = load("L128_dynamics_T1e-8")
dyn64_slow = load("L64_dynamics_T1e-8_rate1e-4")
dyn128_slow = load("L128_dynamics_T1e-8_rate1e-4")
dyn128_slower = load("L128_dynamics_T1e-8_rate3e-5")
macro = macro_table(os.path.join(HERE, "..", "macro", "tables", "part1_results.csv"))
dyn128_1e7 = {p: rows for p, rows in macro.get(1e-7, {}).items() if p in (0.65, 0.9)}
set_table(
    128,
    [
        ("AQS, ftol 1e-3", aqs128),
        ("dynamics, T* = 1e-8", dyn128),
        ("dynamics, T* = 1e-7 (figure 4)", dyn128_1e7),
        ("dynamics, T* = 1e-8, rate 1e-4", dyn128_slow),
        ("dynamics, T* = 1e-8, rate 3e-5", dyn128_slower),
    ],
)
paired_table(
    128,
    [
        (("AQS, ftol 1e-3", aqs128), ("dynamics, T* = 1e-8", dyn128)),
        (("dynamics, T* = 1e-7", dyn128_1e7), ("dynamics, T* = 1e-8", dyn128)),
    ],
)
print("The strain rate at p = 0.90 (dynamics at T* = 1e-8; rates in 1 / tau):\n")
slow = [
    (64, ("rate 1e-4", dyn64_slow), ("rate 1e-3", dyn64), ("AQS", aqs64)),
    (128, ("rate 1e-4", dyn128_slow), ("rate 1e-3", dyn128), ("AQS", aqs128)),
    (128, ("rate 3e-5", dyn128_slower), ("rate 1e-3", dyn128), ("AQS", aqs128)),
]
print("| L | A | B | networks | sigma_p, A / B - 1 | A | AQS | networks | sigma_p, AQS / A - 1 |")
print("|---|---|---|---|---|---|---|---|---|")
for size, (la, a), (lb, b), (_, q) in slow:
    A, B, Q = a.get(0.9, {}), b.get(0.9, {}), q.get(0.9, {})
    def paired(X, Y):
        seeds = sorted(set(X) & set(Y))
        if len(seeds) < 2:
            return len(seeds), "-"
        m, se = mean_sem([float(X[k]["peak_stress"]) / float(Y[k]["peak_stress"]) - 1 for k in seeds])
        return len(seeds), f"{100 * m:+.1f} ± {100 * se:.1f} %"
    n1, d1 = paired(A, B)
    n2, d2 = paired(Q, A)
    print(f"| {size} | {la} | {lb} | {n1} | {d1} | {la} | AQS | {n2} | {d2} |")
print()
figure_4d(128, macro, [("T* = 1e-7", dyn128_1e7), ("T* = 1e-8", dyn128), ("AQS", aqs128)])
