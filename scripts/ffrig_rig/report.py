"""A session's report and its figures. session.json and servo.csv are made by ffrig-report from
the session folder alone (session.lcmlog and the task files); this module only runs it and draws
theta.png, error.png and error_rms.png from what it wrote."""
import os
import subprocess
import sys

from . import layout, loop_figure, mimo_figures, records
from .errors import RigError, say
from .outcome import session_state

FIGURES = ["theta.png", "error.png", "error_rms.png"]


def make_report(session_dir):
    """Runs ffrig-report on the folder and returns session.json; RigError if it made none."""
    p = subprocess.run([layout.program("ffrig-report"), session_dir], capture_output=True,
                       text=True)
    if p.returncode not in (0, 1):  # 1: a report of a session that did not tune
        raise RigError(p.stderr.strip() or f"ffrig-report exited {p.returncode}")
    return records.load_in(session_dir, "session")


def _figure_labels():
    """scripts/figure_labels.py (share/ffrig/ when installed), the figures' units and formats,
    beside this package."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if here not in sys.path:
        sys.path.insert(0, here)
    import figure_labels
    return figure_labels


def _theta_names(session_dir, report):
    names = report.get("theta_names") or []
    n = len(report["theta0"])
    if len(names) != n:
        names = _figure_labels().basis_names(os.path.join(session_dir, "rig.toml"))
    return names if len(names) == n else [str(i) for i in range(n)]


def plot(session_dir, report):
    """The figures from session.json and servo.csv, for any basis (any n_theta, theta0 entries of
    0, units from session.json's theta_units); returns the names written."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator
    import numpy as np
    fl = _figure_labels()

    def file(name):
        return os.path.join(session_dir, name)

    tasks = report["tasks"]
    ids = [t["task"] for t in tasks]
    theta0 = report["theta0"]
    names = _theta_names(session_dir, report)
    units = fl.units_by_name(names, report.get("theta_units"))
    out = []
    n = len(theta0)
    fig = Figure(figsize=(10, 2.3 * n + 0.9), dpi=80)
    axes = fig.subplots(n, 2, sharex=True, squeeze=False)
    for i in range(n):
        t0, name, unit = theta0[i], names[i], units[names[i]]
        sym = fl.theta_symbol(name)
        ax = axes[i][0]
        values = [t["theta"][i] for t in tasks]
        power = fl.scale_power(min(values + [t0]), max(values + [t0]))
        scale = 10.0 ** -power
        ax.plot(ids, [v * scale for v in values], "o-", label="θ of task j")
        ax.axhline(t0 * scale, color="k", ls="--", lw=1, label="θ0")
        ax.set_ylabel(fl.axis_label(sym, unit, power), fontsize=9)
        fl.plain_ticks(ax.yaxis, 0)
        ax.grid(alpha=0.3)
        # Right: how far from theta0, next to the 95 % half-width of the update that gave it, in
        # theta's own unit (a relative distance has no meaning for theta0 = 0).
        ax = axes[i][1]
        # An exact 0 (theta_init = theta0, as for theta_j = 0) has no place on a log axis: left out.
        ax.semilogy(ids, [abs(v - t0) or float("nan") for v in values], "o-", label="|θ − θ0|")
        up = [(t["task"] + 1, t["update"]) for t in tasks if t.get("update")]
        if up:
            ax.semilogy([j for j, _ in up],
                        [(u["ci95"][i][1] - u["ci95"][i][0]) / 2 for _, u in up], "v--",
                        color="C1", label="95% half-width of the update")
        ax.set_ylabel(fl.axis_label(f"|{sym} − θ0|", unit), fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0][0].legend(fontsize=8)
    axes[0][1].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("task j")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    fig.suptitle(f"θ per task ({report['method']}, {report['clock']}, seed {report['seed']})",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(file("theta.png"))
    out.append("theta.png")

    csv = file("servo.csv")
    if os.path.exists(csv) and os.path.getsize(csv) > 30:
        data = np.atleast_2d(np.loadtxt(csv, delimiter=",", skiprows=1))
        present = sorted(set(data[:, 0].astype(int)))
        n = len(present)
        cols = 2 if n > 1 else 1
        rows = (n + cols - 1) // cols
        fig = Figure(figsize=(10, 1.7 * rows + 0.9), dpi=80)
        axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
        for ax, j in zip(axes.flat, present):
            d = data[data[:, 0] == j]
            e = d[:, 5]
            factor, unit = fl.length_unit(np.abs(e).max())
            ax.plot(d[:, 2], e * factor, lw=0.6, color="C0")
            ax.set_ylabel(f"e [{unit}]", fontsize=8, color="C0")
            fl.plain_ticks(ax.yaxis, 0)
            # The reference on a second axis, behind e: where in the move the error arises.
            ref = ax.twinx()
            ax.set_zorder(ref.get_zorder() + 1)
            ax.patch.set_visible(False)
            ref.plot(d[:, 2], d[:, 3], lw=0.8, color="0.55")
            ref.set_ylabel("r [m]", fontsize=8, color="0.4")
            fl.plain_ticks(ref.yaxis, 0)
            ref.tick_params(labelsize=7)
            ax.set_title(f"task {j}: rms {np.sqrt(np.mean(e ** 2)):.2e} m", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        for ax in axes[-1]:
            ax.set_xlabel("t [s]", fontsize=8)
        fig.suptitle("servo error e(t) per task (blue, left axis) and the reference r(t) (grey, "
                     "right axis)", fontsize=10)
        fig.tight_layout()
        fig.savefig(file("error.png"))
        out.append("error.png")
    rms = [(t["task"], t["rms_e"], t["max_abs_e"]) for t in tasks if t["rms_e"] is not None]
    if rms:
        fig = Figure(figsize=(6, 3.5), dpi=90)
        ax = fig.subplots()
        ax.semilogy([r[0] for r in rms], [r[1] for r in rms], "o-", label="rms(e)")
        ax.semilogy([r[0] for r in rms], [r[2] for r in rms], "s-", label="max |e|")
        ax.set_xlabel("task j")
        ax.set_ylabel("rms(e), max |e| [m]")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        ax.set_title("servo error per task")
        fig.tight_layout()
        fig.savefig(file("error_rms.png"))
        out.append("error_rms.png")
    return out


def report_and_plot(session_dir):
    """(session.json, the figures written or why none)."""
    report = make_report(session_dir)
    try:
        if mimo_figures.is_multi_axis(report):  # a panel per axis and per entry of Cff
            return report, ", ".join(mimo_figures.plot(session_dir, report))
        figures = plot(session_dir, report)
        figures += [f for f in [loop_figure.plot_loop(session_dir)] if f]  # loop.png
        return report, ", ".join(figures) or "no figures (no task data)"
    except ImportError as e:
        return report, f"no figures: {e} (python3-matplotlib)"
    except Exception as e:  # noqa: BLE001 - a figure that fails must not hide the outcome
        return report, f"no figures: plotting failed ({type(e).__name__}: {e})"


def theta0_words(report):
    """Where theta0 lies against the last update: in every parameter's 95% interval (the words
    of a session.json without a covariance), or else against the joint 95% region, which holds
    theta0 in 95% of the sessions whatever the number of parameters (the intervals of five
    correlated ones all hold it in about 85%)."""
    chi2 = report.get("theta0_chi2")
    if report["theta0_in_last_ci95"]:
        return ", theta0 inside the last 95% interval"
    if chi2 is None:
        return ""
    updates = [t["update"] for t in report["tasks"] if t.get("update")]
    names = report.get("theta_names") or [str(i) for i in range(len(report["theta0"]))]
    outside = [n for n, t0, (lo, hi) in zip(names, report["theta0"], updates[-1]["ci95"])
               if not lo <= t0 <= hi] if updates else []
    where = "inside" if report.get("theta0_in_last_region95") else "outside"
    return (f", theta0 {where} the last update's joint 95% region (chi2 {chi2:.2f} over "
            f"{len(report['theta0'])} parameters), outside the 95% interval of "
            f"{', '.join(outside) or 'none'}")


def say_report(report, session_dir, figures, wall_s):
    f = report["final_theta"] or []
    # Relative where theta0_i != 0; the absolute error (in theta_i's unit) where it is 0.
    err = [f"{abs(v - t0) / abs(t0):.1e}" if t0 else f"abs {abs(v - t0):.1e}"
           for v, t0 in zip(f, report["theta0"])]
    say(f"rig: session {session_state(report)}: final theta = "
        f"[{', '.join(f'{v:.9g}' for v in f)}], theta0 = {report['theta0']}, relative error "
        f"[{', '.join(err)}]"
        f"{theta0_words(report)}")
    say(f"rig: wrote {os.path.join(session_dir, 'session.json')} and {figures}; {wall_s:.1f} s")


def cmd_report(args):
    """`scripts/rig report SESSION_DIR`: the report and the figures again; exit 0 if the
    session tuned."""
    if not os.path.isdir(args.session_dir):
        raise RigError(f"{args.session_dir}: no such folder")
    report, figures = report_and_plot(args.session_dir)
    say(f"rig: {report['outcome']}")
    say(f"rig: wrote {os.path.join(args.session_dir, 'session.json')} and {figures}")
    return 0 if report.get("tuned") else 1
