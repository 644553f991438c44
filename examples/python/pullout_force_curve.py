"""The pullout's force curve with its phases, plotted with matplotlib.

    python3 examples/python/pullout_force_curve.py [RUN_DIR] [--png FILE]

With RUN_DIR, the run directory of any pullout (polydem run, or polydem.run); without
it, the tiny preset is run first into out/python-tiny. The phase transitions and the
phase-3 linear fit come from summary.json, where `polydem run` put them.
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt

import polydem


def plot_force_curve(run, png):
    curve = run.pullout
    summary = run.summary
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(curve["dh_m"] * 1e3, curve["force_y_N"], lw=1, label="force on the plate")
    phases = summary.get("force_curve", {}).get("phases", {})
    for key, name in (("dh_1_to_2_m", "phase 1 | 2"), ("dh_2_to_3_m", "phase 2 | 3")):
        if phases.get(key) is not None:
            ax.axvline(phases[key] * 1e3, color="grey", ls="--", lw=0.8)
            ax.text(phases[key] * 1e3, ax.get_ylim()[1], name, rotation=90, va="top", fontsize=8)
    fit = summary.get("force_curve", {}).get("linear_fit", {})
    if fit.get("slope_N_per_m") is not None:
        lo, hi = fit["dh_lo_m"], fit["dh_hi_m"]
        ax.plot(
            [lo * 1e3, hi * 1e3],
            [fit["intercept_N"] + fit["slope_N_per_m"] * lo, fit["intercept_N"] + fit["slope_N_per_m"] * hi],
            color="C3",
            label="phase-3 linear fit",
        )
    ax.set_xlabel("plate displacement dh (mm)")
    ax.set_ylabel("force F_y (N)")
    ax.set_title(f"pullout, preset {run.config['run']['preset']}, mu = {run.config['contact']['mu']}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return phases


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", nargs="?", help="a pullout's run directory (default: run the tiny preset)")
    parser.add_argument("--png", default="force_curve.png", help="the figure (default force_curve.png)")
    args = parser.parse_args()
    run = polydem.Run(args.run) if args.run else polydem.run("tiny", out="out/python-tiny", force=True)
    phases = plot_force_curve(run, args.png)
    print(f"{len(run.pullout)} records, peak {run.summary['peak_force_N']:.4g} N; "
          f"phases: {phases.get('note', 'found')}; figure in {args.png}")


if __name__ == "__main__":
    main()
