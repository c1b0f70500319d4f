#!/usr/bin/python3
"""Figures of an ffrig-study output folder (the paper's Fig. 4-6).

    /usr/bin/python3 scripts/study_plots.py OUT_DIR

reads theta.csv, worst_case.csv and summary.json from OUT_DIR and writes
fig4_theta.png, fig5_worst_case_error.png and fig6_cumulative_spectrum.png there.
ffrig-study calls it at the end of every run (and merge); it can be re-run on its own.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
import numpy as np  # noqa: E402

CYCLE = plt.rcParams["axes.prop_cycle"].by_key()["color"]
LABELS = {"ls": "least squares", "m1": "Method 1: z = Psi r", "m2": "Method 2: 2nd task",
          "prop": "proposed: z_p", "opt": "optimal: z_opt"}


def load_theta(path, names):
    data = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["method"], int(row["realization"]))
            data.setdefault(row["method"], {}).setdefault(key[1], []).append(
                (int(row["iteration"]), [float(row["theta_" + n]) for n in names]))
    return data


def fig4(out, summary, theta):
    names = summary["names"]
    methods = summary["study"]["methods"]
    theta0 = summary["theta0"]
    unit = summary["study"]["iteration_unit"]
    fig, axes = plt.subplots(len(names), len(methods), figsize=(3.2 * len(methods), 2.6 * len(names)),
                             squeeze=False, sharex=True)
    for c, m in enumerate(methods):
        runs = theta.get(m, {})
        for r, name in enumerate(names):
            ax = axes[r][c]
            # One collection of all realizations' lines (2000 separate plot() calls took ~2 s),
            # coloured by the default colour cycle as plot() would.
            segments = [np.array([(k, v[r]) for k, v in sorted(rows)]) for rows in runs.values()]
            if segments:
                lines = LineCollection(segments, linewidths=0.6, alpha=0.35,
                                       colors=[CYCLE[i % len(CYCLE)] for i in range(len(segments))])
                ax.add_collection(lines)
                ax.autoscale_view()
            ax.axhline(theta0[r], color="k", ls="--", lw=1.0, label="theta0")
            # Zoom on the converged spread; iteration 0 (theta_init) is off the scale.
            late = [v[r] for rows in runs.values() for k, v in rows if k >= 1]
            if late:
                lo, hi = np.percentile(late, [0.5, 99.5])
                pad = max(hi - lo, 1e-12 * abs(theta0[r])) * 0.6
                ax.set_ylim(min(lo, theta0[r]) - pad, max(hi, theta0[r]) + pad)
            if r == 0:
                ax.set_title(LABELS.get(m, m), fontsize=9)
            if c == 0:
                ax.set_ylabel("theta_" + name)
            if r == len(names) - 1:
                ax.set_xlabel("iteration (" + unit + "s)")
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
            ax.tick_params(labelsize=7)
            ax.yaxis.get_offset_text().set_fontsize(7)
    m = summary["study"]["realizations"]["count"]
    fig.suptitle(f"Fig. 4: theta per iteration, {m} realizations per method "
                 "(iteration 0 = theta_init, off scale)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_theta.png"), dpi=110)
    plt.close(fig)


def load_columns(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        cols = np.array([[float(x) for x in row] for row in reader])
    return {h: cols[:, i] for i, h in enumerate(header)}


def fig5(out, summary, wc):
    methods = [m for m in summary["study"]["methods"] if m + "_wc" in wc]
    fig, axes = plt.subplots(1, len(methods), figsize=(3.4 * len(methods), 3.0), squeeze=False,
                             sharey=True)
    t = wc["t"]
    for c, m in enumerate(methods):
        ax = axes[0][c]
        info = summary["worst_case"][m]
        ax.plot(t, wc[m + "_wc"] * 1e9, lw=0.5, color="tab:red", label="e_wc (measured)")
        ax.plot(t, wc[m + "_wc_reference"] * 1e9, lw=1.0, color="k",
                label="reference-induced part")
        ax.set_title(f"{LABELS.get(m, m)}\nrealization {info['realization']}, "
                     f"max rel. dev. {info['distance']:.2g}", fontsize=8)
        ax.set_xlabel("t [s]")
        if c == 0:
            ax.set_ylabel("e [nm]")
            ax.legend(fontsize=7, loc="upper right")
        ax.tick_params(labelsize=7)
    fig.suptitle("Fig. 5: servo error in the task after the first update, worst-case realization",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_worst_case_error.png"), dpi=110)
    plt.close(fig)


def cumulative_spectrum(e, Ts):
    """Cumulative one-sided power spectrum: at the last frequency it equals mean(e^2)."""
    n = len(e)
    E = np.fft.rfft(e)
    p = np.abs(E) ** 2 / n ** 2
    p[1:] *= 2.0
    if n % 2 == 0:
        p[-1] /= 2.0
    f = np.fft.rfftfreq(n, Ts)
    return f, np.cumsum(p)


def fig6(out, summary, wc):
    methods = [m for m in summary["study"]["methods"] if m + "_wc" in wc]
    Ts = summary["study"]["Ts"]
    fig, axes = plt.subplots(1, len(methods), figsize=(3.4 * len(methods), 3.0), squeeze=False,
                             sharey=True)
    for c, m in enumerate(methods):
        ax = axes[0][c]
        f, pm = cumulative_spectrum(wc[m + "_mean"], Ts)
        _, pw = cumulative_spectrum(wc[m + "_wc"], Ts)
        ax.semilogx(f[1:], pm[1:] * 1e18, color="tab:blue", label="mean theta")
        ax.semilogx(f[1:], pw[1:] * 1e18, color="tab:red", label="worst-case theta")
        ax.set_title(LABELS.get(m, m), fontsize=9)
        ax.set_xlabel("f [Hz]")
        if c == 0:
            ax.set_ylabel("cumulative power of e [nm^2]")
            ax.legend(fontsize=7, loc="upper left")
        ax.tick_params(labelsize=7)
    fig.suptitle("Fig. 6: cumulative power spectrum of e in the task after the first update",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig6_cumulative_spectrum.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    theta = load_theta(os.path.join(out, "theta.csv"), summary["names"])
    wc = load_columns(os.path.join(out, "worst_case.csv"))
    fig4(out, summary, theta)
    fig5(out, summary, wc)
    fig6(out, summary, wc)


if __name__ == "__main__":
    main()
