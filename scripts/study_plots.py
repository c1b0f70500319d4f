#!/usr/bin/python3
"""Figures of an ffrig-study output folder (the paper's Fig. 4-6), for any basis.

    /usr/bin/python3 scripts/study_plots.py OUT_DIR
    /usr/bin/python3 scripts/study_plots.py --wait     (OUT_DIR on stdin, see below)

reads theta.csv, worst_case.csv and summary.json (the names and units of theta, each
instrument's title and colour) from OUT_DIR and writes fig4_theta.png,
fig5_worst_case_error.png and fig6_cumulative_spectrum.png there; exit 0 only if all three were
written (they are removed first, so that a failed run leaves none behind to be mistaken for its
own).

ffrig-study starts it with --wait before its Monte Carlo, so that Python and matplotlib load
(~0.5 s of CPU) while the study runs: it then reads one line, OUT_DIR, from stdin once the data
files are written, and an end of input without a line (the study failed) ends it drawing
nothing. While it waits it draws a small warm-up figure (fonts, mathtext, PNG writer: their
first-use costs). Fig. 4 is drawn in a forked process beside Fig. 5 and 6 (the modules are loaded
once).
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
# Tick labels' size once for every axis: tick_params on each axis rebuilds its ticks.
matplotlib.rcParams.update({"xtick.labelsize": 7, "ytick.labelsize": 7})
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator, NullLocator  # noqa: E402
import numpy as np  # noqa: E402

FIGURES = ["fig4_theta.png", "fig5_worst_case_error.png", "fig6_cumulative_spectrum.png"]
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
    """{column: array} of a CSV of numbers with a header line (worst_case.csv), parsed by
    numpy's C text reader (a third of the time of splitting it in Python)."""
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
        flat = np.fromstring(f.read().replace("\n", ","), sep=",")
    cols = flat.reshape(-1, len(header))
    return {h: cols[:, i] for i, h in enumerate(header)}


def envelope(x, y, column):
    """The line through (x, y) reduced to the first, lowest, highest and last sample of each run of
    samples with the same `column` (nondecreasing integers: the pixel column each sample falls
    in, or a finer one), in their order. It covers the pixels the full line covers (every sample
    lies between its run's extremes, and consecutive runs join) with a fraction of the points:
    Agg's path simplification cannot thin a noisy e(t), whose every sample turns the line, and
    the 6000-point lines were a third of Fig. 5's drawing."""
    column = np.asarray(column)
    if len(y) < 2:
        return x, y
    first = np.flatnonzero(np.r_[True, column[1:] != column[:-1]])
    last = np.r_[first[1:] - 1, len(y) - 1]
    order = np.lexsort((y, column))  # by column, then by value: runs' min first, max last
    idx = np.unique(np.concatenate([first, last, order[first], order[last]]))
    return x[idx], y[idx]


def pixel_columns(ax, x, per_pixel=2, log=False):
    """`per_pixel` columns a pixel for the samples x on ax's x axis (its width from the figure's
    fixed margins, its limits from x's range)."""
    width = ax.get_position().width * ax.figure.get_figwidth() * ax.figure.dpi
    u = np.log10(x) if log else np.asarray(x, dtype=float)
    span = u[-1] - u[0]
    if not span > 0:
        return np.zeros(len(u), dtype=int)
    return ((u - u[0]) / span * (width * per_pixel)).astype(int)


def margins(fig, left=0.8, right=0.15, bottom=0.5, top=0.55, wspace=0.06, hspace=0.1):
    """Fixed margins in inches, the gaps between panels as fractions of a panel (tight_layout
    would draw every tick once more to measure them)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        wspace=wspace, hspace=hspace)


def suptitle(fig, text):
    """The figure's title a fixed 0.08 in below its top edge, whatever the figure's height."""
    fig.suptitle(text, y=1 - 0.08 / fig.get_size_inches()[1], va="top", fontsize=9)


def title(summary, m):
    """The instrument's title, from the instrument table (summary.json "instruments", as
    ffrig-study wrote it from core/include/ffrig/instrument_table.hpp); else its name."""
    return summary.get("instruments", {}).get(m, {}).get("title", m)


def colour(summary, m):
    """The instrument's colour, "#rrggbb", from the instrument table (as title); else black."""
    return summary.get("instruments", {}).get(m, {}).get("colour", "k")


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
                                                 colors=colour(summary, m)))
            stats = summary["methods"].get(m, {}).get("iterations", [])
            pts = [(s["iteration"], s["mean"][r], s["std"][r]) for s in stats
                   if s.get("mean") is not None and s["mean"][r] is not None]
            if pts:
                it, mu, sd = (np.array(v, dtype=float) for v in zip(*pts))
                sd = np.nan_to_num(sd)
                # Over the realization lines, so that the spread reads at a glance.
                # One polygon (fill_between builds a PolyCollection: ~4x the time).
                ax.fill(np.r_[it, it[::-1]], np.r_[mu - sd, (mu + sd)[::-1]] * scale, color="k",
                        alpha=0.3, lw=0.6, label="mean ± std", zorder=3)
                ax.plot(it, mu * scale, color="k", lw=1.2, label="mean", zorder=4)
            ax.axhline(theta0[r] * scale, color="tab:red", ls="--", lw=1.0, label="θ0", zorder=5)
            ax.set_ylim(lo * scale, hi * scale)
            ax.set_xlim(0, summary["study"]["iterations"])
            if r == 0:
                ax.set_title(title(summary, m), fontsize=9, y=1.0)
            if r == n - 1:
                ax.set_xlabel(f"iteration [{summary['study']['iteration_unit']}s]", fontsize=8)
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
    margins(fig, top=0.65)  # first: the panels' pixel widths thin the lines below
    axes = fig.subplots(1, len(methods), squeeze=False, sharex=True, sharey=True)[0]
    t = wc["t"]
    columns = pixel_columns(axes[0], t) if len(axes) else None
    for ax, m in zip(axes, methods):
        info = summary["worst_case"].get(m, {})
        ax.plot(*envelope(t, wc[m + "_wc"] * 1e9, columns), lw=0.5, color="tab:red",
                label="e_wc (measured)")
        ax.plot(*envelope(t, wc[m + "_wc_reference"] * 1e9, columns), lw=1.0, color="k",
                label="reference-induced part")
        d = info.get("distance")
        dev = f", distance {d:.2g}" if isinstance(d, (int, float)) else ""  # summary.json says how
        ax.set_title(f"{title(summary, m)}\nrealization {info.get('realization', '?')}{dev}",
                     fontsize=8, y=1.0)
        ax.set_xlabel("t [s]", fontsize=8)
    if len(axes):
        ax.set_xlim(t[0], t[-1])
        axes[0].set_ylabel("e [nm]", fontsize=8)
        fl.plain_ticks(axes[0].yaxis)
        axes[0].yaxis.set_major_locator(MaxNLocator(nbins=5))
        axes[0].xaxis.set_major_locator(MaxNLocator(nbins=4))
        axes[0].legend(fontsize=6, loc="upper right")
    suptitle(fig, "Fig. 5: servo error in the task after the first update, worst-case realization")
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
    margins(fig)  # first: the panels' pixel widths thin the lines below
    axes = fig.subplots(1, len(methods), squeeze=False, sharex=True, sharey=True)[0]
    columns = None
    for ax, m in zip(axes, methods):
        f, pm = cumulative_spectrum(wc[m + "_mean"], Ts)
        _, pw = cumulative_spectrum(wc[m + "_wc"], Ts)
        f = f[1:]
        if columns is None:
            columns = pixel_columns(ax, f, log=True)
        ax.semilogx(*envelope(f, pm[1:] * 1e18, columns), color="tab:blue", label="mean θ")
        ax.semilogx(*envelope(f, pw[1:] * 1e18, columns), color="tab:red", label="worst-case θ")
        ax.set_title(title(summary, m), fontsize=9, y=1.0)
        ax.set_xlabel("f [Hz]", fontsize=8)
        ax.grid(True, which="major", alpha=0.3)
    if len(axes):
        ax.set_xlim(f[0], f[-1])
        axes[0].xaxis.set_minor_locator(NullLocator())  # decades only: 40 minor ticks an axis
        axes[0].set_ylabel("cumulative power of e [nm$^2$]", fontsize=8)
        fl.plain_ticks(axes[0].yaxis)
        axes[0].yaxis.set_major_locator(MaxNLocator(nbins=5))
        axes[0].legend(fontsize=6, loc="upper left")
    suptitle(fig, "Fig. 6: cumulative power spectrum of e in the task after the first update")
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


def warm_up():
    """Draw a small figure with the figures' fonts, mathtext, collections and PNG writer once, so
    that the first-use costs (font files, the mathtext parser, PIL's PNG plugin) are paid while
    ffrig-study computes and, with draw's forks, once rather than in each process."""
    import io

    fig = Figure(figsize=(2.0, 1.5), dpi=DPI)
    ax = fig.subplots()
    ax.add_collection(LineCollection([[(0, 0), (1, 1)]], linewidths=0.5, alpha=0.5))
    ax.fill([0, 1, 1], [0, 0, 1], color="k", alpha=0.3, lw=0.6, label="mean ± std")
    ax.semilogx([1, 10], [0, 1], label="θ0")
    ax.set_title("warm-up", fontsize=9)
    ax.set_xlabel("t [s]", fontsize=8)
    ax.set_ylabel(fl.axis_label(fl.theta_symbol("a"), "kg s^2", -5), fontsize=8)
    ax.legend(fontsize=6)
    suptitle(fig, "warm-up")
    fig.savefig(io.BytesIO(), format="png", pil_kwargs=PNG)


def _in_child(what, job):
    """Fork; the child runs job() and exits 0 if it succeeded (else says why, exit 1). The pid."""
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            job()
            code = 0
        except Exception as e:  # reported, and the parent sees the exit code
            print(f"study_plots: {what}: {type(e).__name__}: {e}", file=sys.stderr)
        finally:
            os._exit(code)
    return pid


def draw(out, parallel=True):
    """All three figures, Fig. 4 in a forked process if parallel (the modules, fonts and parser
    load once); True if all were written."""
    times = Times()
    for name in FIGURES:
        try:
            os.unlink(os.path.join(out, name))
        except FileNotFoundError:
            pass
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = summary["names"]
    units = fl.units_by_name(names, summary.get("units"))
    wc = load_columns(os.path.join(out, "worst_case.csv"))
    times.say("summary.json, worst_case.csv")
    jobs = [("fig4", lambda: fig4(out, summary, load_theta(os.path.join(out, "theta.csv"), names),
                                  units)),
            ("fig5", lambda: fig5(out, summary, wc)), ("fig6", lambda: fig6(out, summary, wc))]
    # Two processes, for two cores: Fig. 4 (the largest, ~half the work) forked, Fig. 5 and 6
    # here. A third process costs more than it gains: each fork redoes the caches the figures
    # share (text layout, glyphs) and copies the pages it touches.
    ok, children = True, []
    if parallel and hasattr(os, "fork"):
        children.append(_in_child(*jobs[0]))
        jobs = jobs[1:]
    for what, job in jobs:
        try:
            job()
            times.say(what)
        except Exception as e:
            print(f"study_plots: {what}: {type(e).__name__}: {e}", file=sys.stderr)
            ok = False
    for pid in children:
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
        warm_up()
        start.say("warm-up")
        out = sys.stdin.readline().rstrip("\n")
        if not out:
            return 0  # the study ended without data: nothing to draw
    return 0 if draw(out) else 1


if __name__ == "__main__":
    sys.exit(main())
