"""The sweep's curves: for each numeric --grid axis, OUT/fig_<key>.png with one panel per
parameter, the Monte Carlo std at the last iteration against the axis per method (the method's
colour and title from the instrument table, as in Fig. 4-6) and Table I's theory std as a dashed
line of the same colour. Other axes, if any, give one curve per combination of their values
(marker and line style)."""
import itertools
import os
import sys


def _labels():
    import ffrig
    sys.path.insert(0, ffrig.data_dir())   # figure_labels.py ships beside paper.toml
    import figure_labels
    return figure_labels


def _number(v):
    try:
        return float(v)
    except ValueError:
        return None


def numeric_axes(axes):
    return [a for a in axes if len(a.values) > 1 and all(_number(v) is not None for v in a.values)]


def draw(out, axes, rows, summary):
    """Writes the figures; returns their paths."""
    if not rows:
        return []
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    fl = _labels()
    names = summary["names"]
    units = fl.units_by_name(names, summary.get("units"))
    instruments = summary.get("instruments", {})
    methods = list(dict.fromkeys(r["method"] for r in rows))
    styles = list(itertools.product(["-", ":", "-."], ["o", "s", "^", "D", "v"]))
    paths = []
    for axis in numeric_axes(axes):
        others = [a for a in axes if a is not axis]
        groups = list(itertools.product(*(a.values for a in others)))
        fig = Figure(figsize=(4.2 * len(names), 3.4))
        for k, name in enumerate(names):
            ax = fig.add_subplot(1, len(names), k + 1)
            for gi, group in enumerate(groups):
                fixed = dict(zip((a.key for a in others), group))
                ls, marker = styles[gi % len(styles)]
                suffix = "".join(f", {key}={v}" for key, v in fixed.items())
                for mi, m in enumerate(methods):
                    sel = [r for r in rows if r["method"] == m and r["parameter"] == name
                           and all(r[key] == v for key, v in fixed.items())]
                    sel.sort(key=lambda r: float(r[axis.key]))
                    x = [float(r[axis.key]) for r in sel]
                    colour = instruments.get(m, {}).get("colour", f"C{mi % 10}")
                    title = instruments.get(m, {}).get("title", m)
                    ax.plot(x, [r["std"] for r in sel], ls, marker=marker, ms=4, color=colour,
                            label=f"{title}{suffix}" if k == 0 else None)
                    th = [r["theory_std"] for r in sel]
                    if any(t == t for t in th):   # NaN where the study has no theory
                        ax.plot(x, th, "--", color=colour, lw=0.8, alpha=0.8)
            values = [float(v) for v in axis.values]
            if min(values) > 0 and max(values) / min(values) >= 10:
                ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(axis.key)
            ax.set_ylabel(fl.axis_label(f"std {fl.theta_symbol(name)}", units.get(name, "")))
            ax.grid(True, which="both", lw=0.3, alpha=0.5)
        fig.suptitle(f"Monte Carlo std at the last iteration against {axis.key} "
                     f"(dashed: Table I's theory)", fontsize=9)
        fig.tight_layout(rect=(0, 0.1, 1, 1))
        fig.legend(loc="lower center", ncol=min(len(methods) * len(groups), 6), fontsize=7,
                   frameon=False)
        path = os.path.join(out, f"fig_{axis.key}.png")
        fig.savefig(path + ".tmp.png", dpi=120)
        os.replace(path + ".tmp.png", path)
        paths.append(path)
    return paths
