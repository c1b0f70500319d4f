#!/usr/bin/python3
"""Figure of ffrig-study --evaluate-on (task flexibility, against ILC).

    /usr/bin/python3 scripts/flexibility_plots.py OUT_DIR

reads OUT_DIR/flexibility.csv and instruments.json (the IV methods' titles and colours, from the
instrument table) and writes OUT_DIR/flexibility.png: one column per reference
(A, the training one, first), rms of the reference-induced error e_r (top) and of the error with
noise e (bottom) against the training tasks run on A, one line per method.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402


def style(method, instruments):
    """Colour by family, line style by model: IV solid, true-model ILC solid, perturbed dashed.
    An IV method's colour is its instrument's (instruments.json, from the instrument table)."""
    if method.startswith("ilc_no"):
        colour = "tab:red"
    elif method.startswith("ilc_bf"):
        colour = "tab:green"
    else:
        colour = instruments.get(method, {}).get("colour", "k")
    ls = "-"
    if "_m+" in method:
        ls = "--"
    elif "_m-" in method:
        ls = ":"
    return colour, ls


def load_instruments(out):
    """{name: {"title", "colour"}} of the IV methods, as ffrig-study wrote them from the
    instrument table (core/include/ffrig/instrument_table.hpp); {} for an older output."""
    try:
        with open(os.path.join(out, "instruments.json")) as f:
            return json.load(f)
    except FileNotFoundError:
        return {}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    rows = {}
    methods, refs = [], []
    instruments = load_instruments(out)
    with open(os.path.join(out, "flexibility.csv"), newline="") as f:
        for r in csv.DictReader(f):
            m, ref = r["method"], r["reference"]
            if m not in methods:
                methods.append(m)
            if ref not in refs:
                refs.append(ref)
            rows.setdefault((m, ref), []).append(
                (int(r["tasks"]), float(r["rms_e_ref"]), float(r["rms_e"])))
    fig, axes = plt.subplots(2, len(refs), figsize=(4.2 * len(refs), 6.4), squeeze=False,
                             sharex=True)
    for c, ref in enumerate(refs):
        for m in methods:
            pts = sorted(rows.get((m, ref), []))
            if not pts:
                continue
            colour, ls = style(m, instruments)
            j = [p[0] for p in pts]
            # The IV methods wide and pale underneath: basis-function ILC with the true model
            # can lie exactly on them.
            iv = not m.startswith("ilc_")
            kw = dict(color=colour, ls=ls, lw=4.0 if iv else 1.3, alpha=0.45 if iv else 1.0,
                      label=(instruments.get(m, {}).get("title", m) + " (IV, no model)") if iv
                      else m, zorder=1 if iv else 2)
            # Clipped for the log axis (an exact zero would vanish from it).
            axes[0][c].semilogy(j, [max(p[1], 1e-16) for p in pts], **kw)
            axes[1][c].semilogy(j, [p[2] for p in pts], **kw)
        title = "A (training)" if ref == "A" else ref + " (learned on A)"
        axes[0][c].set_title(title, fontsize=10)
        axes[1][c].set_xlabel("training tasks on A")
        for r in range(2):
            axes[r][c].grid(True, which="major", alpha=0.3)
            axes[r][c].xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    axes[0][0].set_ylabel("rms e_r [m] (the task noise-free)")
    axes[1][0].set_ylabel("rms e [m] (with noise)")
    axes[0][-1].legend(fontsize=7, loc="upper right", ncol=1)
    fig.suptitle("Task flexibility: learned on A, run frozen on each reference", fontsize=11)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "flexibility.png"), dpi=110)


if __name__ == "__main__":
    main()
