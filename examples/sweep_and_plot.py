"""A small temperature sweep with springnet: its summary table and two plots.

Six native runs (L = 16, the fast scheme, each run until the network fails; T* = 1e-6, 1e-5 and
1e-4, two networks each) go into a sweep folder. The script then prints the summary table. When
matplotlib is installed it also plots the stress-strain curve of one run per T*, and the peak
stress against T*. Run it from the repository root, after `make python`:

    .venv/bin/python examples/sweep_and_plot.py [DIR]

DIR is the sweep folder (default runs/example-sweep). Running the script again only does the runs
that have not finished. The PNG files go beside DIR (DIR_stress_strain.png, DIR_peak_stress.png).
pandas and matplotlib are optional. Without pandas the table is printed as plain text, and
without matplotlib nothing is plotted. Units: stress sigma = -P_yy / mu, kinetic part included;
strain (Ly - Ly0) / Ly0; T* = kT / (mu l0^2).
"""

import os
import sys

import springnet


def print_table(table):
    """Print a dict of equal-length columns as right-aligned text."""
    names = list(table)
    cells = [[v if isinstance(v, str) else f"{v:.4g}" for v in table[n]] for n in names]
    widths = [max([len(n)] + [len(c) for c in col]) for n, col in zip(names, cells)]
    print("  ".join(n.rjust(w) for n, w in zip(names, widths)))
    for row in zip(*cells):
        print("  ".join(c.rjust(w) for c, w in zip(row, widths)))


def plot_curves(runs, path, plt):
    """Plot sigma(strain) of the first run found at each T*."""
    by_tstar = {}
    for run in runs:
        tstar = ((run.summary or {}).get("scene") or {}).get("tstar")
        if tstar is None:
            print(f"skipping {run.out}: its summary.json gives no scene T*")
            continue
        by_tstar.setdefault(tstar, run)
    if not by_tstar:
        print("no finished run gives its T*: no stress-strain plot")
        return
    fig, ax = plt.subplots()
    for tstar in sorted(by_tstar):
        trace = by_tstar[tstar].trace
        ax.plot(trace["strain"], trace["stress"], label=f"T* = {tstar:g}")
    ax.set_xlabel("strain (Ly - Ly0) / Ly0")
    ax.set_ylabel("stress sigma / mu")
    ax.set_title("L = 16, one network per T*")
    ax.legend()
    fig.savefig(path, dpi=150)
    plt.close(fig)
    print(f"wrote {path}")


def plot_peak(table, path, plt):
    """Plot the mean peak stress sigma_p against T*, with its standard error."""
    means = [n for n in table if "peak_stress" in n and "mean" in n]
    if not means and "peak_stress" in table:
        means = ["peak_stress"]  # summary.csv names each mean after its quantity
    if not means or "tstar" not in table:
        print("no peak-stress mean column to plot; the columns are:", ", ".join(table))
        return
    mean = means[0]
    sem = next((n for n in (mean + "_sem", "peak_stress_sem") if n in table), None)
    fig, ax = plt.subplots()
    ax.errorbar(table["tstar"], table[mean], yerr=table[sem] if sem else None,
                marker="o", capsize=3)
    ax.set_xscale("log")
    ax.set_xlabel("T* = kT / (mu l0^2)")
    ax.set_ylabel("peak stress sigma_p / mu")
    ax.set_title("L = 16, mean of 2 networks per T*")
    fig.savefig(path, dpi=150)
    plt.close(fig)
    print(f"wrote {path}")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "runs/example-sweep"
    scene = springnet.Scene(size=16, scheme="fast", until_failure=True)
    table = springnet.sweep(scene, out, tstar=[1e-6, 1e-5, 1e-4], seeds=2)

    try:
        import pandas as pd
    except ImportError:
        print_table(table)
    else:
        print(pd.DataFrame(table).to_string(index=False))

    try:
        import matplotlib

        matplotlib.use("Agg")  # write files; open no window
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plots")
        return
    stem = os.path.abspath(out)  # the PNG files go beside the sweep folder
    plot_curves(springnet.load_sweep(out).runs, stem + "_stress_strain.png", plt)
    plot_peak(table, stem + "_peak_stress.png", plt)


if __name__ == "__main__":
    main()
