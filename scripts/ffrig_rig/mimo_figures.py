"""The figures of a multi-axis session (issue 26), the one-axis rig's figures with a panel per
axis and per entry of Cff, from the session folder alone: session.json (ffrig-report's, with
"axes"), each axis's SESSION/NAME/session.json and servo.csv, the config rig.toml (for the
entries of Cff, through ffrig-config).

  error_rms.png  a panel per axis: rms(e) and max |e| per task against the axis's lambda
  error.png      a panel per axis: e(t) of the last task, the axis's reference behind it
  theta.png      a panel per entry of Cff: the diagonal entries (one per axis) first, then each
                 coupling entry in a panel of its own; each of the entry's parameters per task
                 as its distance to theta0, beside the 95 % half-width of the update that gave it
  NAME/loop.png  each axis's feedback loop (loop_figure.py on the axis's folder)

Every panel's Axes carries a label ("axis x", "entry x,y") so that a test reads the figure's own
data back (draw() returns the Figures, not only files)."""
import math
import os

from . import loop_figure, records
from .session import settings

FIGURES = ["theta.png", "error.png", "error_rms.png"]


def is_multi_axis(report):
    return len(report.get("axes") or []) >= 2


def entries_of(config):
    """The entries of Cff of a multi-axis config, in the file's order: [(drive, reference,
    [parameter names])], a parameter named <function>[<drive>,<reference>] as θ names it."""
    out = []
    for e in settings(config).get("feedforward", []):
        d, r = e["drive"], e["reference"]
        out.append((d, r, [f"{f['name']}[{d},{r}]" for f in e["functions"]]))
    return out


def panel_order(entries, axes):
    """The diagonal entries in the axes' order, then the coupling entries in the file's."""
    diagonal = [e for a in axes for e in entries if e[0] == a and e[1] == a]
    return diagonal + [e for e in entries if e[0] != e[1]]


def axis_report(session_dir, axis):
    """SESSION/NAME/session.json: the axis's one-axis report (its row's updates and intervals)."""
    return records.load_in(os.path.join(session_dir, axis), "session")


def last_task_samples(session_dir, axis):
    """(task, columns of its servo.csv rows) of the axis's last task with samples, or None."""
    import numpy as np
    csv = os.path.join(session_dir, axis, "servo.csv")
    if not os.path.exists(csv) or os.path.getsize(csv) <= 30:
        return None
    with open(csv) as f:
        header = f.readline().strip().split(",")
    data = np.atleast_2d(np.loadtxt(csv, delimiter=",", skiprows=1))
    last = int(data[:, 0].max())
    rows = data[data[:, 0] == last]
    return last, {name: rows[:, i] for i, name in enumerate(header)}


def half_widths(axis_reports):
    """{parameter name: {task j + 1: the 95 % half-width of the update from task j}} from each
    axis's session.json (its row's updates, named by its theta_names)."""
    out = {}
    for rep in axis_reports.values():
        names = rep.get("theta_names") or []
        for t in rep["tasks"]:
            u = t.get("update")
            if not u:
                continue
            for name, (lo, hi) in zip(names, u["ci95"]):
                out.setdefault(name, {})[t["task"] + 1] = (hi - lo) / 2
    return out


def integer_ticks():
    from matplotlib.ticker import MaxNLocator  # matplotlib only where a figure is drawn
    return MaxNLocator(integer=True)


def draw_error_rms(Figure, report):
    axes = report["axes"]
    fig = Figure(figsize=(6.5, 2.6 * len(axes) + 0.6), dpi=90)
    panels = fig.subplots(len(axes), 1, sharex=True, squeeze=False)[:, 0]
    ids = [t["task"] for t in report["tasks"]]
    for ax, a in zip(panels, axes):
        ax.set_label(f"axis {a['name']}")
        rms = a["rms_e"]
        ax.semilogy(ids[:len(rms)], rms, "o-", label="rms(e)")
        max_e = a.get("max_abs_e")
        if max_e:
            ax.semilogy(ids[:len(max_e)], max_e, "s-", color="C2", label="max |e|")
        lam = a["lambda"]
        ax.axhline(lam, color="k", ls="--", lw=1, label=f"λ = {lam:.3g} m")
        ax.axhline(1.25 * lam, color="0.5", ls=":", lw=1, label="1.25 λ")
        ratio = rms[-1] / lam if rms and lam else float("nan")
        ax.set_title(f"axis {a['name']}: rms(e) of the last task {rms[-1]:.3g} m = "
                     f"{ratio:.3g} λ" if rms else f"axis {a['name']}: no task", fontsize=9)
        ax.set_ylabel("[m]", fontsize=8)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    panels[-1].set_xlabel("task j")
    panels[-1].xaxis.set_major_locator(integer_ticks())
    fig.suptitle("servo error per task and axis", fontsize=10)
    fig.tight_layout()
    return fig


def draw_error(Figure, fl, session_dir, report):
    axes = [a["name"] for a in report["axes"]]
    fig = Figure(figsize=(10, 2.2 * len(axes) + 0.8), dpi=80)
    panels = fig.subplots(len(axes), 1, sharex=True, squeeze=False)[:, 0]
    for ax, a in zip(panels, axes):
        ax.set_label(f"axis {a}")
        got = last_task_samples(session_dir, a)
        if got is None:
            ax.set_title(f"axis {a}: no samples (no servo.csv)", fontsize=9)
            continue
        task, d = got
        e = d["e"]
        factor, unit = fl.length_unit(max(float(abs(e).max()), 1e-300))
        ax.plot(d["t"], e * factor, lw=0.6, color="C0", label="e")
        ax.set_ylabel(f"e [{unit}]", fontsize=8, color="C0")
        fl.plain_ticks(ax.yaxis, 0)
        ref = ax.twinx()  # the reference behind e: where in the move the error arises
        ref.set_label(f"reference {a}")
        ax.set_zorder(ref.get_zorder() + 1)
        ax.patch.set_visible(False)
        ref.plot(d["t"], d["r"], lw=0.8, color="0.55")
        ref.set_ylabel("r [m]", fontsize=8, color="0.4")
        ref.tick_params(labelsize=7)
        rms = math.sqrt(float((e ** 2).mean()))
        ax.set_title(f"axis {a}: task {task}, rms(e) {rms:.3g} m", fontsize=9)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    panels[-1].set_xlabel("t [s]", fontsize=8)
    fig.suptitle("servo error e(t) of the last task per axis (blue, left) and its reference "
                 "(grey, right)", fontsize=10)
    fig.tight_layout()
    return fig


def distance_to_theta0(values, t0):
    """|θ - θ0| / |θ0| where θ0 != 0 (comparable across units), |θ - θ0| where it is 0; an
    exact 0 has no place on a log axis (nan)."""
    scale = abs(t0) if t0 else 1.0
    return [abs(v - t0) / scale or float("nan") for v in values]


def draw_theta(Figure, session_dir, report, entries):
    names = report["theta_names"]
    theta0 = report.get("theta0") or [float("nan")] * len(names)
    index = {n: i for i, n in enumerate(names)}
    tasks = report["tasks"]
    ids = [t["task"] for t in tasks]
    axis_names = [a["name"] for a in report["axes"]]
    widths = half_widths({a: axis_report(session_dir, a) for a in axis_names})
    order = panel_order(entries, axis_names)
    fig = Figure(figsize=(8, 2.6 * len(order) + 0.8), dpi=80)
    panels = fig.subplots(len(order), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (drive, ref, params) in zip(panels, order):
        ax.set_label(f"entry {drive},{ref}")
        for c, p in enumerate(params):
            i = index[p]
            t0 = theta0[i]
            rel = "" if not t0 else " / |θ0|"
            ax.semilogy(ids, distance_to_theta0([t["theta"][i] for t in tasks], t0), "o-",
                        color=f"C{c}", label=f"|{p} − θ0|{rel}")
            w = sorted(widths.get(p, {}).items())
            if w:
                scale = abs(t0) if t0 else 1.0
                ax.semilogy([j for j, _ in w], [h / scale for _, h in w], "v--", color=f"C{c}",
                            alpha=0.6, label=f"95% half-width{rel}")
        kind = (f"axis {drive}: Cff[{drive},{ref}]" if drive == ref else
                f"coupling Cff[{drive},{ref}]: drive {drive} from reference {ref}")
        ax.set_title(f"{kind} ({', '.join(params)})", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    panels[-1].set_xlabel("task j")
    panels[-1].xaxis.set_major_locator(integer_ticks())
    fig.suptitle(f"θ per task and entry of Cff ({report['method']}, {report['clock']}, seed "
                 f"{report['seed']}): the distance to θ0 (relative where θ0 ≠ 0)", fontsize=10)
    fig.tight_layout()
    return fig


def with_max_abs_e(session_dir, report):
    """The stacked report's axes with each axis's max |e| per task (its own session.json)."""
    for a in report["axes"]:
        try:
            a["max_abs_e"] = [t["max_abs_e"] for t in axis_report(session_dir, a["name"])["tasks"]
                              if t.get("max_abs_e") is not None]
        except (OSError, records.RecordError):
            a["max_abs_e"] = []
    return report


def draw(session_dir, report=None):
    """{file name: matplotlib Figure} of the session's figures (not saved)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from .report import _figure_labels
    if report is None:
        report = records.load_in(session_dir, "session")
    report = with_max_abs_e(session_dir, dict(report))
    entries = entries_of(os.path.join(session_dir, "rig.toml"))
    return {"theta.png": draw_theta(Figure, session_dir, report, entries),
            "error.png": draw_error(Figure, _figure_labels(), session_dir, report),
            "error_rms.png": draw_error_rms(Figure, report)}


def plot(session_dir, report):
    """Writes the figures into the session folder (and each axis's loop.png into its folder);
    returns the names written."""
    out = []
    for name, fig in draw(session_dir, report).items():
        fig.savefig(os.path.join(session_dir, name))
        out.append(name)
    for a in report["axes"]:
        loop = loop_figure.plot_loop(os.path.join(session_dir, a["name"]))
        if loop:
            out.append(os.path.join(a["name"], loop))
    return out
