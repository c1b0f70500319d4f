"""`scripts/rig tune` and `compare`: a logged task re-tuned offline by ffrig-tuner --log."""
import json
import math
import os
import subprocess
import tempfile

from . import layout, records
from .errors import RigError, say
from .session import settings
from .tools import task_files


def config_for_log(log, explicit):
    """The config a logged task ran with: --config, else the session folder's rig.toml, else the
    one its index.json names, else the default."""
    if explicit:
        return explicit
    folder = os.path.dirname(os.path.abspath(log))
    if os.path.exists(os.path.join(folder, "rig.toml")):
        return os.path.join(folder, "rig.toml")
    try:
        c = records.load_in(folder, "index")["config"]
        if os.path.exists(c):
            return c
    except OSError:
        pass
    return layout.DEFAULT_CONFIG


def index_entry(log):
    """The index.json entry of the task file `log` (None if its folder has no index or the
    index does not name it) and every entry; RecordError if the index is not what its schema
    says."""
    folder, name = os.path.split(os.path.abspath(log))
    try:
        tasks = records.load_in(folder, "index")["tasks"]
    except OSError:
        return None, []
    return next((t for t in tasks if t["file"] == name), None), tasks


def m2_partner(log):
    """The task file that pairs with `log` for m2: the next (else previous) logged task that
    ran with the same theta, or None."""
    me, tasks = index_entry(log)
    if not me:
        return None
    folder = os.path.dirname(os.path.abspath(log))
    # An entry without theta (a task the logger adopted after a restart) pairs with none.
    same = [t for t in tasks if t["task"] != me["task"] and "theta" in t
            and t["theta"] == me.get("theta") and t["usable"]]
    after = [t for t in same if t["task"] > me["task"]]
    pick = min(after, key=lambda t: t["task"]) if after else \
        (max(same, key=lambda t: t["task"]) if same else None)
    if pick is None:
        return None
    pair = sorted([me, pick], key=lambda t: t["task"])
    return [os.path.join(folder, t["file"]) for t in pair]


def tune(logs, method, config):
    """ffrig-tuner --log on `logs`: (its update, None), or (None, why not). The update is read
    from the file --json-out writes, not from the tuner's output."""
    with tempfile.TemporaryDirectory(prefix="ffrig-tune-") as tmp:
        out = os.path.join(tmp, "update.jsonl")
        cmd = [layout.program("ffrig-tuner"), "--config", config, "--method", method,
               "--json-out", out]
        for log in logs:
            cmd += ["--log", log]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            return None, p.stderr.strip() or f"ffrig-tuner exited {p.returncode}"
        try:
            with open(out) as f:
                return json.loads(f.read().splitlines()[-1]), None
        except (OSError, IndexError, json.JSONDecodeError) as e:
            return None, f"ffrig-tuner wrote no update to --json-out ({e})"


def fmt_update(u):
    parts = [f"{v:.9g} ±{(hi - lo) / 2:.2g}" for v, (lo, hi) in zip(u["theta_next"], u["ci95"])]
    return f"[{', '.join(parts)}]"


def logs_for(method, logs, say_pair=True):
    if method != "m2" or len(logs) >= 2:
        return logs, None
    pair = m2_partner(logs[0])
    if pair is None:
        return None, ("m2 needs two tasks run with the same theta; no other logged task in this "
                      "folder ran with this one's theta (give two files)")
    if say_pair:
        say(f"rig: m2 pairs {os.path.basename(pair[0])} and {os.path.basename(pair[1])} "
            f"(same theta)")
    return pair, None


def cmd_tune(args):
    logs = [task_files(l)[0] if os.path.isdir(l) else l for l in args.log]
    for l in logs:
        task_files(l)
    config = config_for_log(logs[0], args.config)
    method = args.method or settings(config)["tuning"]["method"]
    logs, why = logs_for(method, logs)
    if why:
        raise RigError(why)
    u, err = tune(logs, method, config)
    if err:
        raise RigError(err)
    if args.json:
        say(json.dumps(u))
        return 0
    say(f"task {u['task']} ({method}, {u['samples']} samples, config {config})")
    say(f"  theta_prev = {u['theta_prev']}")
    say(f"  theta_next = {fmt_update(u)} (95%)")
    say(f"  delta      = {u['delta']}")
    say(f"  cond = {u['cond']:.3g}, residual rms = {u['residual_rms']:.3e} m, "
        f"bootstrap steps = {u.get('bootstrap_steps')}"
        + (f", warnings: {'; '.join(u['warnings'])}" if u.get("warnings") else ""))
    return 0


def cmd_compare(args):
    log = args.log[0]
    if os.path.isdir(log):
        raise RigError(f"{log}: give one task file (task_NNNN.lcmlog)")
    task_files(log)
    config = config_for_log(log, args.config)
    rows = []
    for method in settings(config)["methods"]:
        logs, why = logs_for(method, list(args.log), say_pair=False)
        if why:
            rows.append((method, None, why, None))
            continue
        u, err = tune(logs, method, config)
        rows.append((method, u, err, logs))
    say(f"{os.path.basename(log)}: every instrument on the same data (config {config})")
    say(f"{'method':<6}  {'theta_next (± half the 95% interval)':<52} {'cond':>7} {'steps':>5}")
    for method, u, err, logs in rows:
        if u is None:
            say(f"{method:<6}  {err}")
            continue
        note = "" if method != "m2" else \
            f"  (tasks {', '.join(os.path.basename(l) for l in logs)})"
        say(f"{method:<6}  {fmt_update(u):<52} {u['cond']:>7.3g} "
            f"{u.get('bootstrap_steps', 1):>5}{note}")
    for method, u, _, _ in rows:
        for w in (u or {}).get("warnings", []):
            say(f"warning: {w}")
    for line in disagreements([(m, u) for m, u, _, _ in rows if u]):
        say(line)
    if args.json:
        say(json.dumps({m: (u if u else {"error": e}) for m, u, e, _ in rows}))
    return 0 if all(u or m == "m2" for m, u, _, _ in rows) else 1


def disagreements(updates, alpha=0.01):
    """Warnings for pairs of instruments whose theta_next differ beyond their intervals:
    max_i |a_i - b_i| / sqrt(std_a,i^2 + std_b,i^2) above the Bonferroni bound
    z_{1 - alpha / (2 n_theta)} (core's instruments_disagree, residual_diagnostics.hpp). Both
    see the same noise, so their difference varies less than the sum of variances says: the
    flag is conservative. ls is left out: it is biased under noise by design."""
    from statistics import NormalDist
    ivs = [(m, u) for m, u in updates if m != "ls"]
    out = []
    for i, (ma, a) in enumerate(ivs):
        for mb, b in ivs[i + 1:]:
            n = len(a["theta_next"])
            bound = NormalDist().inv_cdf(1 - alpha / (2 * n))
            stats = []
            for k in range(n):
                s = math.hypot(a["std"][k], b["std"][k])
                stats.append(abs(a["theta_next"][k] - b["theta_next"][k]) / s if s > 0 else 0.0)
            k = max(range(n), key=lambda j: stats[j])
            if stats[k] > bound:
                out.append(f"warning: {ma} and {mb} disagree beyond their intervals: theta[{k}] "
                           f"{a['theta_next'][k]:.6g} vs {b['theta_next'][k]:.6g}, "
                           f"{stats[k]:.3g} combined std > {bound:.3g} (level {alpha}): "
                           f"the plant is likely outside the model set")
    return out
