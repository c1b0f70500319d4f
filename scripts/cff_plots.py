#!/usr/bin/python3
"""Figure of ffrig-study with a rational basis (Cff = B/A, issue 25).

    /usr/bin/python3 scripts/cff_plots.py OUT_DIR

reads OUT_DIR/cff_response.csv (written by ffrig-study: frequency [Hz], |P^-1| of the true
stage, |B/A| at theta0 and at each method's mean last iterate, and |Cff| of the best polynomial
of the numerator functions) and writes OUT_DIR/cff_response.png: the magnitudes on log axes.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    with open(os.path.join(out, "cff_response.csv"), newline="") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
    col = {name: [r[i] for r in data] for i, name in enumerate(head)}
    f_hz = col["frequency_hz"]
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    ax.loglog(f_hz, col["inverse_plant"], color="k", lw=4.0, alpha=0.3,
              label="|P$^{-1}$| (the true stage)")
    for name in head:
        if name.startswith("rational_"):
            which = name[len("rational_"):]
            ax.loglog(f_hz, col[name], lw=1.2, ls="--" if which == "theta0" else "-",
                      label="|B/A| at " + ("$\\theta_0$" if which == "theta0"
                                           else which + "'s mean last $\\theta$"))
    ax.loglog(f_hz, col["polynomial"], color="k", lw=1.2, ls=":",
              label="|$\\Psi\\theta$|, the best polynomial (numerator functions alone)")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|C$_{ff}$(e$^{j\\omega T_s}$)| [N/m]")
    ax.set_title("Feedforward against the stage's inverse", fontsize=11)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "cff_response.png"), dpi=110)


if __name__ == "__main__":
    main()
