#!/usr/bin/python3
"""Figures of an ffrig-study output folder (the paper's Fig. 4-6), for any basis.

    /usr/bin/python3 scripts/study_plots.py OUT_DIR
    /usr/bin/python3 scripts/study_plots.py --wait     (OUT_DIR on stdin, see below)

reads theta.csv, worst_case.csv, summary.json and config.toml (the basis: names and units of
theta) from OUT_DIR and writes fig4_theta.png, fig5_worst_case_error.png and
fig6_cumulative_spectrum.png there; exit 0 only if all three were written (they are removed
first, so that a failed run leaves none behind to be mistaken for its own).

ffrig-study starts it with --wait before its Monte Carlo, so that Python and matplotlib load
(~0.5 s of CPU) while the study runs: it then reads one line, OUT_DIR, from stdin once the data
files are written, and an end of input without a line (the study failed) ends it drawing
nothing. Fig. 4 is drawn in a forked process beside Fig. 5 and 6 (the modules are loaded once).
It can be re-run on its own on a folder to redraw.

Where the time went (README, "The study's figures"): tight_layout drew every axis' ticks twice,
so the margins are fixed here; one LineCollection per panel draws all realizations.
"""
import json
import os
import sys
import time

import figure_labels as fl

import matplotlib  # noqa: E402

matplotlib.use("Agg")
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator, NullLocator  # noqa: E402
import numpy as np  # noqa: E402

FIGURES = ["fig4_theta.png", "fig5_worst_case_error.png", "fig6_cumulative_spectrum.png"]
LABELS = {"ls": "least squares", "m1": "Method 1: z = Psi r", "m2": "Method 2: 2nd task",
          "prop": "proposed: z_p", "opt": "optimal: z_opt"}
COLOURS = {"ls": "tab:gray", "m1": "tab:purple", "m2": "tab:olive", "prop": "tab:blue",
           "opt": "tab:cyan"}
DPI = 100
# zlib level 1: a third of the time of the default 6, for files ~1.3x larger.
PNG = {"compress_level": 1}


def load_theta(path, names):
    """{method: array realizations x iterations x n_theta} from theta.csv (its first column is the
    method; the rest are numbers, converted in one call: a csv.DictReader took 0.1 s)."""
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
        lines = f.read().splitlines()
    out = {}
    if not lines:
        return out
    heads = [line.split(",", 1) for line in lines]
    methods = np.array([h[0] for h in heads])
    num = np.array(",".join(h[1] for h in heads).split(","), dtype=float).reshape(len(lines), -1)
    col = {h: i - 1 for i, h in enumerate(header)}  # numeric columns start at header[1]
    real = num[:, col["realization"]].astype(int)
    it = num[:, col["iteration"]].astype(int)
    values = num[:, [col["theta_" + n] for n in names]]
    for m in dict.fromkeys(methods.tolist()):
        sel = methods == m
        r0 = real[sel].min()
        arr = np.full((real[sel].max() - r0 + 1, it[sel].max() + 1, len(names)), np.nan)
        arr[real[sel] - r0, it[sel]] = values[sel]
        out[m] = arr
    return out


def load_columns(path):
    """{column: array} of a CSV of numbers with a header line (worst_case.csv)."""
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
        flat = np.array(f.read().replace("\n", ",").rstrip(",").split(","), dtype=float)
    cols = flat.reshape(-1, len(header))
    return {h: cols[:, i] for i, h in enumerate(header)}


def margins(fig, left=0.8, right=0.15, bottom=0.5, top=0.55, wspace=0.06, hspace=0.1):
    """Fixed margins in inches, the gaps between panels as fractions of a panel (tight_layout
    would draw every tick once more to measure them)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        wspace=wspace, hspace=hspace)


def suptitle(fig, text):
    """The figure's title a fixed 0.08 in below its top edge, whatever the figure's height."""
    fig.suptitle(text, y=1 - 0.08 / fig.get_size_inches()[1], va="top", fontsize=9)


def title(m):
    return LABELS.get(m, m)


def fig4(out, summary, theta, units):
    """theta per iteration: every realization's line, mean +- std band, theta0; one row per
    parameter with one y scale across the methods (a row compares them)."""
    names, theta0 = summary["names"], summary["theta0"]
    methods = summary["study"]["methods"]
    n, k = len(names), len(methods)
    fig = Figure(figsize=(max(1.0 + 2.7 * k, 7.0), 1.1 + 2.1 * n), dpi=DPI)
    axes = fig.subplots(n, k, squeeze=False, sharex=True, sharey="row")
    for r, name in enumerate(names):
        late = np.concatenate([theta[m][:, 1:, r].ravel() for m in methods if m in theta] or
                              [np.array([])])
        lo, hi = fl.padded_limits(late.tolist(), theta0[r])
        power = fl.scale_power(lo, hi)
        scale = 10.0 ** -power
        for c, m in enumerate(methods):
            ax = axes[r][c]
            if m in theta:
                runs = theta[m][:, :, r] * scale
                its = np.arange(runs.shape[1], dtype=float)
                segs = np.stack([np.broadcast_to(its, runs.shape), runs], axis=-1)
                # Paler the more lines there are, so that a few stay visible and many do not
                # hide the band.
                alpha = min(0.8, max(0.15, 10.0 / max(len(segs), 1)))
                ax.add_collection(LineCollection(segs, linewidths=0.5, alpha=alpha,
                                                 colors=COLOURS.get(m, "tab:blue")))
            stats = summary["methods"].get(m, {}).get("iterations", [])
            pts = [(s["iteration"], s["mean"][r], s["std"][r]) for s in stats
                   if s.get("mean") is not None and s["mean"][r] is not None]
            if pts:
                it, mu, sd = (np.array(v, dtype=float) for v in zip(*pts))
                sd = np.nan_to_num(sd)
                # Over the realization lines, so that the spread reads at a glance.
                ax.fill_between(it, (mu - sd) * scale, (mu + sd) * scale, color="k", alpha=0.3,
                                lw=0.6, edgecolor="k", label="mean ± std", zorder=3)
                ax.plot(it, mu * scale, color="k", lw=1.2, label="mean", zorder=4)
            ax.axhline(theta0[r] * scale, color="tab:red", ls="--", lw=1.0, label="θ0", zorder=5)
            ax.set_ylim(lo * scale, hi * scale)
            ax.set_xlim(0, summary["study"]["iterations"])
            if r == 0:
                ax.set_title(title(m), fontsize=9, y=1.0)
            if r == n - 1:
                ax.set_xlabel(f"iteration [{summary['study']['iteration_unit']}s]", fontsize=8)
            ax.tick_params(labelsize=7)
        axes[r][0].set_ylabel(fl.axis_label(fl.theta_symbol(name), units[name], power),
                              fontsize=8)
        fl.plain_ticks(axes[r][0].yaxis, 0)
        # Few ticks: each one is a handful of matplotlib artists, made per axis (~1/4 of the time).
        axes[r][0].yaxis.set_major_locator(MaxNLocator(nbins=4))
        axes[r][0].xaxis.set_major_locator(MaxNLocator(nbins=5, integer=True))
    axes[0][-1].legend(fontsize=6, loc="upper right")
    m = summary["study"]["realizations"]["count"]
    suptitle(fig, f"Fig. 4: θ per iteration, {m} realizations per method\n(iteration 0 = θ_init, "
                 "off scale; band: mean ± std over the realizations)")
    margins(fig, left=0.95, top=0.75, hspace=0.1)
    fig.savefig(os.path.join(out, FIGURES[0]), pil_kwargs=PNG)


def worst_case_methods(summary, wc):
    return [m for m in summary["study"]["methods"] if m + "_wc" in wc]


def fig5(out, summary, wc):
    methods = worst_case_methods(summary, wc)
    fig = Figure(figsize=(1.0 + 2.8 * len(methods), 3.0), dpi=DPI)
    axes = fig.subplots(1, len(methods), squeeze=False, sharey=True)[0]
    t = wc["t"]
    for ax, m in zip(axes, methods):
        info = summary["worst_case"].get(m, {})
        ax.plot(t, wc[m + "_wc"] * 1e9, lw=0.5, color="tab:red", label="e_wc (measured)")
        ax.plot(t, wc[m + "_wc_reference"] * 1e9, lw=1.0, color="k",
                label="reference-induced part")
        d = info.get("distance")
        dev = f", distance {d:.2g}" if isinstance(d, (int, float)) else ""  # summary.json says how
        ax.set_title(f"{title(m)}\nrealization {info.get('realization', '?')}{dev}", fontsize=8,
                     y=1.0)
        ax.set_xlabel("t [s]", fontsize=8)
        ax.tick_params(labelsize=7)
    if len(axes):
        axes[0].set_ylabel("e [nm]", fontsize=8)
        fl.plain_ticks(axes[0].yaxis)
        axes[0].yaxis.set_major_locator(MaxNLocator(nbins=5))
        axes[0].xaxis.set_major_locator(MaxNLocator(nbins=4))
        axes[0].legend(fontsize=6, loc="upper right")
    suptitle(fig, "Fig. 5: servo error in the task after the first update, worst-case realization")
    margins(fig, top=0.65)
    fig.savefig(os.path.join(out, FIGURES[1]), pil_kwargs=PNG)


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
    methods = worst_case_methods(summary, wc)
    Ts = summary["study"]["Ts"]
    fig = Figure(figsize=(1.0 + 2.8 * len(methods), 3.0), dpi=DPI)
    axes = fig.subplots(1, len(methods), squeeze=False, sharey=True)[0]
    for ax, m in zip(axes, methods):
        f, pm = cumulative_spectrum(wc[m + "_mean"], Ts)
        _, pw = cumulative_spectrum(wc[m + "_wc"], Ts)
        ax.semilogx(f[1:], pm[1:] * 1e18, color="tab:blue", label="mean θ")
        ax.semilogx(f[1:], pw[1:] * 1e18, color="tab:red", label="worst-case θ")
        ax.set_title(title(m), fontsize=9, y=1.0)
        ax.set_xlabel("f [Hz]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.xaxis.set_minor_locator(NullLocator())  # decades only: 40 minor ticks an axis cost 1/3
        ax.grid(True, which="major", alpha=0.3)
    if len(axes):
        axes[0].set_ylabel("cumulative power of e [nm$^2$]", fontsize=8)
        fl.plain_ticks(axes[0].yaxis)
        axes[0].legend(fontsize=6, loc="upper left")
    suptitle(fig, "Fig. 6: cumulative power spectrum of e in the task after the first update")
    margins(fig)
    fig.savefig(os.path.join(out, FIGURES[2]), pil_kwargs=PNG)


class Times:
    """FFRIG_PLOT_TIMES=1: CPU seconds of each step on stderr (README, "The study's figures")."""

    def __init__(self):
        self.on = os.environ.get("FFRIG_PLOT_TIMES") == "1"
        self.last = time.process_time()

    def say(self, what):
        now = time.process_time()
        if self.on:
            print(f"study_plots: {what}: {now - self.last:.3f} s CPU", file=sys.stderr)
        self.last = now


def draw(out, parallel=True):
    """All three figures (Fig. 4 in a forked process if parallel); True if all were written."""
    times = Times()
    for name in FIGURES:
        try:
            os.unlink(os.path.join(out, name))
        except FileNotFoundError:
            pass
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = summary["names"]
    units = fl.basis_units(os.path.join(out, summary["study"].get("config", "config.toml")), names)
    wc = load_columns(os.path.join(out, "worst_case.csv"))
    times.say("summary.json, worst_case.csv")
    pid = os.fork() if parallel and hasattr(os, "fork") else -1
    if pid == 0:  # the child: Fig. 4, the largest
        times.last = 0.0  # its CPU clock starts at the fork
        code = 1
        try:
            fig4(out, summary, load_theta(os.path.join(out, "theta.csv"), names), units)
            times.say("theta.csv and fig4 (forked)")
            code = 0
        except Exception as e:  # reported, and the parent sees the exit code
            print(f"study_plots: fig4: {type(e).__name__}: {e}", file=sys.stderr)
        finally:
            os._exit(code)
    ok = True
    if pid < 0:
        fig4(out, summary, load_theta(os.path.join(out, "theta.csv"), names), units)
    for fig in (fig5, fig6):
        try:
            fig(out, summary, wc)
            times.say(fig.__name__)
        except Exception as e:
            print(f"study_plots: {fig.__name__}: {type(e).__name__}: {e}", file=sys.stderr)
            ok = False
    if pid > 0:
        ok = os.waitpid(pid, 0)[1] == 0 and ok
    return ok and all(os.path.exists(os.path.join(out, n)) for n in FIGURES)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    start = Times()
    start.last = 0.0  # CPU since the process started
    start.say("Python start and imports")
    if out == "--wait":
        out = sys.stdin.readline().rstrip("\n")
        if not out:
            return 0  # the study ended without data: nothing to draw
    return 0 if draw(out) else 1


if __name__ == "__main__":
    sys.exit(main())
