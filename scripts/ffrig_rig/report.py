"""A session's report and its figures. session.json and servo.csv are made by ffrig-report from
the session folder alone (session.lcmlog and the task files); this module only runs it and draws
theta.png, error.png and error_rms.png from what it wrote."""
import json
import os
import subprocess

from . import layout, loop_figure
from .errors import RigError, say
from .outcome import session_state

FIGURES = ["theta.png", "error.png", "error_rms.png"]


def make_report(session_dir):
    """Runs ffrig-report on the folder and returns session.json; RigError if it made none."""
    p = subprocess.run([layout.program("ffrig-report"), session_dir], capture_output=True,
                       text=True)
    if p.returncode not in (0, 1):  # 1: a report of a session that did not tune
        raise RigError(p.stderr.strip() or f"ffrig-report exited {p.returncode}")
    with open(os.path.join(session_dir, "session.json")) as f:
        return json.load(f)


def plot(session_dir, report):
    """The figures from session.json and servo.csv; returns the names written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    def file(name):
        return os.path.join(session_dir, name)

    tasks = report["tasks"]
    ids = [t["task"] for t in tasks]
    names = [f"theta_{n}" for n in report.get("theta_names", [])]
    out = []
    n = len(report["theta0"])
    fig, axes = plt.subplots(n, 2, figsize=(10, 2.6 * n + 0.6), sharex=True, squeeze=False)
    for i in range(n):
        t0 = report["theta0"][i]
        label = names[i] if i < len(names) else f"theta_{i}"
        ax = axes[i][0]
        ax.plot(ids, [t["theta"][i] for t in tasks], "o-", label="theta of task j")
        ax.axhline(t0, color="k", ls="--", lw=1, label="theta0")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        # Right: how far from theta0, next to the 95 % half-width of the update that gave it.
        ax = axes[i][1]
        ax.semilogy(ids, [max(abs(t["theta"][i] - t0) / abs(t0), 1e-17) for t in tasks], "o-",
                    label="|theta - theta0| / theta0")
        up = [(t["task"] + 1, t["update"]) for t in tasks if t.get("update")]
        if up:
            ax.semilogy([j for j, _ in up],
                        [(u["ci95"][i][1] - u["ci95"][i][0]) / 2 / abs(t0) for _, u in up], "v--",
                        color="C1", label="95% half-width of the update / theta0")
        ax.set_ylabel("relative")
        ax.grid(alpha=0.3, which="both")
    axes[0][0].legend(fontsize=8)
    axes[0][1].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("task j")
    fig.suptitle(f"theta per task ({report['method']}, {report['clock']}, seed {report['seed']})",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(file("theta.png"), dpi=80)
    plt.close(fig)
    out.append("theta.png")

    csv = file("servo.csv")
    if os.path.exists(csv) and os.path.getsize(csv) > 30:
        data = np.atleast_2d(np.loadtxt(csv, delimiter=",", skiprows=1))
        present = sorted(set(data[:, 0].astype(int)))
        n = len(present)
        cols = 2 if n > 1 else 1
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(9, 1.6 * rows + 0.8), sharex=True,
                                 squeeze=False)
        for ax, j in zip(axes.flat, present):
            d = data[data[:, 0] == j]
            ax.plot(d[:, 2], d[:, 5], lw=0.6)
            ax.set_title(f"task {j}: rms {np.sqrt(np.mean(d[:, 5] ** 2)):.2e} m", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        for ax in axes[-1]:
            ax.set_xlabel("t [s]", fontsize=8)
        fig.suptitle("servo error e(t) [m] per task", fontsize=10)
        fig.tight_layout()
        fig.savefig(file("error.png"), dpi=80)
        plt.close(fig)
        out.append("error.png")
    rms = [(t["task"], t["rms_e"], t["max_abs_e"]) for t in tasks if t["rms_e"] is not None]
    if rms:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.semilogy([r[0] for r in rms], [r[1] for r in rms], "o-", label="rms(e)")
        ax.semilogy([r[0] for r in rms], [r[2] for r in rms], "s-", label="max |e|")
        ax.set_xlabel("task j")
        ax.set_ylabel("[m]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        ax.set_title("servo error per task")
        fig.tight_layout()
        fig.savefig(file("error_rms.png"), dpi=90)
        plt.close(fig)
        out.append("error_rms.png")
    return out


def report_and_plot(session_dir):
    """(session.json, the figures written or why none)."""
    report = make_report(session_dir)
    try:
        figures = plot(session_dir, report)
        figures += [f for f in [loop_figure.plot_loop(session_dir)] if f]  # loop.png
        return report, ", ".join(figures) or "no figures (no task data)"
    except ImportError as e:
        return report, f"no figures: {e} (python3-matplotlib)"
    except Exception as e:  # noqa: BLE001 - a figure that fails must not hide the outcome
        return report, f"no figures: plotting failed ({type(e).__name__}: {e})"


def say_report(report, session_dir, figures, wall_s):
    f = report["final_theta"]
    err = report["relative_error"]
    say(f"rig: session {session_state(report)}: final theta = "
        f"[{', '.join(f'{v:.9g}' for v in f)}], theta0 = {report['theta0']}, relative error "
        f"[{', '.join(f'{e:.1e}' if e is not None else 'n/a' for e in err)}]"
        f"{', theta0 inside the last 95% interval' if report['theta0_in_last_ci95'] else ''}")
    say(f"rig: wrote {os.path.join(session_dir, 'session.json')} and {figures}; {wall_s:.1f} s")
