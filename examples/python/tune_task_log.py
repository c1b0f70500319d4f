#!/usr/bin/python3
"""Tune one logged task with every instrument from Python, plot theta and e, and check ffrig's
m1 update against eq. (4) written out in a few lines of NumPy.

    examples/python/tune_task_log.py [TASK_LOG [SECOND_LOG]] [--config rig.toml] [--out DIR]

TASK_LOG: a task file of a rig session (sessions/X/task_0000.lcmlog; its bus key is found as
every program finds it: --config's [lcm] key_file, the rig.toml beside the file, then
~/.config/ffrig/bus.key). m2 needs the pair's second task
(SECOND_LOG, run with the same theta). Without a file, the example makes its own: two tasks of
the in-process session (the numbers the rig logs for the same config and seed), written as task
logs the way ffrig-logger writes them, then read back like any logged task.

Writes DIR/theta.png (each instrument's theta^{j+1} with its 95 % interval, and theta over a
short session per instrument) and DIR/error.png (e of the logged task and of the session's
last task per instrument). Needs PYTHONPATH to hold the ffrig module
(build/lib/python3/dist-packages in the build tree; nothing once python3-ffrig is installed).
"""
import argparse
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    import numpy as np  # noqa: E402
    from scipy.signal import lfilter, sosfilt, tf2zpk, zpk2sos  # noqa: E402

    import ffrig  # noqa: E402
except ImportError as e:
    # Another python3 first on PATH (a pyenv shim, a virtualenv) may see the ffrig module on
    # PYTHONPATH but not Debian's NumPy, SciPy and matplotlib: say so in one line.
    missing = "ffrig (PYTHONPATH=build/lib/python3/dist-packages, or python3-ffrig)" \
        if e.name == "ffrig" else (e.name or str(e))
    how = (f"run it with Debian's /usr/bin/python3: /usr/bin/python3 {sys.argv[0]}"
           if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3")
           else "scripts/setup.sh installs python3-numpy, python3-scipy, python3-matplotlib")
    sys.exit(f"tune_task_log.py: {sys.executable} has no module {missing}; {how}")


def logged_tasks(args, config):
    """The task (and m2's second task) as ffrig.Task objects, read by the rig's own reader."""
    if args.log:
        tasks = [ffrig.read_task_log(p, config, insecure=args.insecure) for p in args.log]
        return tasks[0], (tasks[1] if len(tasks) > 1 else None)
    # No recording at hand: tasks 0 and 1 of an m2 session (both run with theta_init).
    session = ffrig.Session(config, method="m2")
    paths = []
    for _ in range(2):
        session.run_next_task()
        paths.append(os.path.join(args.out, f"task_{session.last_task.task:04d}.lcmlog"))
        ffrig.write_task_log(paths[-1], session.last_task, config)
    print(f"wrote {paths[0]} and {paths[1]} (in-process session, unsigned)")
    first, second = (ffrig.read_task_log(p, config, insecure=True) for p in paths)
    return first, second


def polyadd(a, b):
    n = max(len(a), len(b))
    return np.pad(a, (0, n - len(a))) + np.pad(b, (0, n - len(b)))


def m1_by_numpy(config, task):
    """Eq. (4) for m1 with L = 1, W = I: z = Psi r, phi = Psi (Cfb + Cff)^-1 y,
    delta = (Z^T Phi)^-1 Z^T e, with columns scaled to unit RMS (theta_a ~ 22, theta_s ~ 3e-5).
    (Cfb + Cff)^-1 = Dc / (Nc + Dc F) as one filter in second-order sections: its poles sit
    next to z = 1, where one direct-form filter in double loses digits."""
    psi = config.basis.psi
    nc, dc = config.feedback.num, config.feedback.den
    den = polyadd(nc, np.convolve(dc, config.basis.feedforward(task.theta)))
    g = sosfilt(zpk2sos(*tf2zpk(dc, den)), task.y)
    z = np.column_stack([lfilter(p, [1.0], task.r) for p in psi])
    phi = np.column_stack([lfilter(p, [1.0], g) for p in psi])
    sz, sp = np.sqrt(np.mean(z**2, axis=0)), np.sqrt(np.mean(phi**2, axis=0))
    delta = np.linalg.solve((z / sz).T @ (phi / sp), (z / sz).T @ task.e) / sp
    return task.theta + delta


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log", nargs="*", help="task log, and m2's second task log")
    ap.add_argument("--config", help="rig config (default: the shipped paper.toml)")
    ap.add_argument("--insecure", action="store_true", help="read logs without the bus key")
    ap.add_argument("--out", default="python-example", help="output folder")
    ap.add_argument("--tasks", type=int, default=4, help="tasks of each instrument's session")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    config = ffrig.Config.load(args.config)
    task, second = logged_tasks(args, config)
    print(f"task {task.task}: {task.samples} samples, theta {task.theta}")

    # Every instrument on the same task (the list comes from the module, i.e. from the core).
    updates = {}
    for method in ffrig.methods():
        if ffrig.tasks_per_update(method) == 2 and second is None:
            print(f"  {method:4s} skipped: needs the pair's second task")
            continue
        updates[method] = ffrig.estimate_task(task, second if method == "m2" else None,
                                              method=method, config=config)
        u = updates[method]
        half = 1.959963984540054 * u.std
        print(f"  {method:4s} theta_next = [{u.theta_next[0]:.9g} ± {half[0]:.2g}, "
              f"{u.theta_next[1]:.9g} ± {half[1]:.2g}]  cond {u.cond:.3g}  steps {u.steps}"
              + "".join(f"  warning: {w}" for w in u.warnings))

    # ffrig's m1 against eq. (4) in NumPy: the difference, in units of the update's std.
    if "m1" in updates and np.all(config.prefilter.num == [1.0]) \
            and np.all(config.prefilter.den == [1.0]):
        ours, mine = updates["m1"].theta_next, m1_by_numpy(config, task)
        in_std = np.abs(ours - mine) / updates["m1"].std
        print(f"m1 by NumPy: theta_next = {mine}; ffrig - NumPy = {ours - mine} "
              f"(relative {np.abs(ours - mine) / np.abs(ours)}, {in_std} std)")
        # The NumPy filters (sosfilt, lfilter in double) differ from the core's (extended
        # precision) by ~1e-7 relative on the snap column: far inside the update's own spread.
        if not np.all(in_std < 1e-2):
            print("m1 by NumPy disagrees with ffrig by more than 1e-2 std", file=sys.stderr)
            return 1

    # A short in-process session per instrument from the config's theta_init.
    sessions = {m: ffrig.Session(config, method=m).run(args.tasks) for m in ffrig.methods()}
    theta0 = config.theta0

    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    names = config.names
    for i, name in enumerate(names):
        ax = axes[0, i]
        ms = list(updates)
        x = np.arange(len(ms))
        vals = np.array([updates[m].theta_next[i] for m in ms])
        half = np.array([1.959963984540054 * updates[m].std[i] for m in ms])
        ax.errorbar(x, vals, yerr=half, fmt="o", capsize=4)
        ax.axhline(theta0[i], color="k", lw=0.8, ls="--", label=f"theta0 = {theta0[i]:g}")
        ax.set_xticks(x, ms)
        ax.set_title(f"theta_{name}^(j+1) from task {task.task}, 95% interval")
        ax.legend(fontsize=8)
        ax = axes[1, i]
        for m, res in sessions.items():
            th = np.concatenate([res["theta"][:, i], res["theta_after"][-1:, i]])
            ax.semilogy(np.arange(len(th)), np.abs(th - theta0[i]) / abs(theta0[i]), marker=".",
                        label=m)
        ax.set_xlabel("task j")
        ax.set_title(f"|theta_{name} - theta0| / theta0 per task, in-process sessions")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "theta.png"), dpi=90)

    t = np.arange(task.samples) * config.Ts
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    axes[0].plot(t, task.e, lw=0.7)
    axes[0].set_ylabel("e [m]")
    axes[0].set_title(f"servo error of task {task.task} (theta {task.theta})")
    for m, res in sessions.items():
        axes[1].plot(t, res["e"][-1], lw=0.6, label=f"{m}: rms {res['rms_e'][-1]:.2e} m")
    axes[1].set_ylabel("e [m]")
    axes[1].set_xlabel("t [s]")
    axes[1].set_title(f"servo error of task {args.tasks - 1} of each instrument's session")
    axes[1].legend(fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "error.png"), dpi=90)
    print(f"wrote {args.out}/theta.png and {args.out}/error.png")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ffrig.Error as e:  # a bad file, config or key: named in one line, not a traceback
        sys.exit(f"tune_task_log.py: {type(e).__name__}: {e}")
