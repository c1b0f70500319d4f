"""loop.png: the feedback loop of the session's config, from loop.csv (ffrig-report) and
session.json's "feedback" (the margins): Bode magnitude of L, S and T with max|S|, max|T| and the
crossovers marked, the phase of L, and the Nyquist plot of L near -1 with the modulus-margin
circle."""
import os

from . import records

FIGURE = "loop.png"


def plot_loop(session_dir):
    """Writes loop.png; returns its name, or None if ffrig-report wrote no loop.csv."""
    csv = os.path.join(session_dir, "loop.csv")
    if not os.path.exists(csv):
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    import numpy as np

    d = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    f, abs_l, phase_l, re_l, im_l, abs_s, abs_t = d.T
    fb = records.load_in(session_dir, "session").get("feedback", {})

    def db(x):
        return 20 * np.log10(np.maximum(x, 1e-300))

    fig = plt.figure(figsize=(11, 6.4))
    grid = fig.add_gridspec(2, 2, width_ratios=[1.7, 1])
    mag = fig.add_subplot(grid[0, 0])
    pha = fig.add_subplot(grid[1, 0], sharex=mag)
    nyq = fig.add_subplot(grid[:, 1])

    mag.semilogx(f, db(abs_l), label="|L| = |P Cfb|", color="C0")
    mag.semilogx(f, db(abs_s), label="|S| = |1/(1+L)|", color="C1")
    mag.semilogx(f, db(abs_t), label="|T| = |L/(1+L)|", color="C2")
    mag.axhline(0, color="k", lw=0.6)
    if fb:
        lim = fb["limits"]["max_sensitivity"]
        mag.axhline(20 * np.log10(lim), color="C1", ls=":", lw=1,
                    label=f"|S| limit {lim:g} ({20 * np.log10(lim):.0f} dB)")
        mag.plot(fb["f_max_sensitivity_hz"], fb["max_sensitivity_db"], "v", color="C1",
                 label=f"max|S| = {fb['max_sensitivity']:.3g} ({fb['max_sensitivity_db']:.1f} dB)"
                 f" at {fb['f_max_sensitivity_hz']:.3g} Hz")
        if fb["f_max_complementary_hz"] > 0:
            mag.plot(fb["f_max_complementary_hz"], fb["max_complementary_db"], "^", color="C2",
                     label=f"max|T| = {fb['max_complementary']:.3g} "
                     f"({fb['max_complementary_db']:.1f} dB) at {fb['f_max_complementary_hz']:.3g} Hz")
    top = max(40.0, min(120.0, float(np.nanmax(db(abs_l)))))
    mag.set_ylim(max(-120.0, float(np.nanmin(db(abs_s))) - 5), top + 5)
    mag.set_ylabel("magnitude [dB]")
    mag.grid(alpha=0.3, which="both")
    mag.legend(fontsize=7, loc="lower left")

    # The phase unwrapped, shifted by whole turns so that the gain crossover lies in (-360, 0]:
    # the distance to the -180 deg line there is the phase margin.
    phase = np.degrees(np.unwrap(np.radians(phase_l)))
    at = fb.get("f_phase_margin_hz") if fb else None
    ref = np.interp(at, f, phase) if at is not None else phase[0]
    phase -= 360.0 * np.ceil(ref / 360.0)
    pha.semilogx(f, phase, color="C0", label="arg L (unwrapped)")
    pha.axhline(-180, color="k", lw=0.6)
    if fb and fb.get("f_phase_margin_hz") is not None:
        x = fb["f_phase_margin_hz"]
        pha.axvline(x, color="C3", ls="--", lw=0.8,
                    label=f"|L| = 1: PM {fb['phase_margin_deg']:.1f} deg at {x:.3g} Hz")
        mag.axvline(x, color="C3", ls="--", lw=0.8)
    if fb and fb.get("f_gain_margin_hz") is not None:
        x = fb["f_gain_margin_hz"]
        pha.axvline(x, color="C4", ls="--", lw=0.8,
                    label=f"arg L = -180 deg: GM {fb['gain_margin_db']:.1f} dB at {x:.3g} Hz")
        mag.axvline(x, color="C4", ls="--", lw=0.8)
    pha.yaxis.set_major_locator(matplotlib.ticker.MultipleLocator(90))
    pha.set_ylabel("phase of L [deg]")
    pha.set_xlabel("f [Hz] (up to Nyquist)")
    pha.grid(alpha=0.3, which="both")
    pha.legend(fontsize=7, loc="lower left")

    # Nyquist near -1: L itself is huge at low frequency (the plant's integrators).
    near = np.hypot(re_l, im_l) < 6
    nyq.plot(np.where(near, re_l, np.nan), np.where(near, im_l, np.nan), color="C0",
             label="L(e^{j w Ts}), 0 < f <= f_N")
    nyq.plot(np.where(near, re_l, np.nan), -np.where(near, im_l, np.nan), color="C0", ls=":",
             lw=0.8, label="mirror (negative f)")
    nyq.plot([-1], [0], "k+", ms=10)
    if fb:
        mm = fb["modulus_margin"]
        a = np.linspace(0, 2 * np.pi, 200)
        nyq.plot(-1 + mm * np.cos(a), mm * np.sin(a), color="C1", lw=1,
                 label=f"modulus margin {mm:.3g} = 1/max|S|")
    a = np.linspace(0, 2 * np.pi, 200)
    nyq.plot(np.cos(a), np.sin(a), color="0.6", lw=0.6, ls="--", label="|L| = 1")
    nyq.set_xlim(-3, 2)
    nyq.set_ylim(-3, 3)
    nyq.set_aspect("equal")
    nyq.set_xlabel("Re L")
    nyq.set_ylabel("Im L")
    nyq.grid(alpha=0.3)
    nyq.legend(fontsize=7, loc="lower right")

    title = "feedback loop L = P Cfb of the session's config"
    if fb:
        title += ": " + ("closed loop stable" if fb["closed_loop_stable"] else "closed loop UNSTABLE")
        if fb["warnings"]:
            title += f", {len(fb['warnings'])} warning(s) (session.json feedback)"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(session_dir, FIGURE), dpi=90)
    plt.close(fig)
    return FIGURE
