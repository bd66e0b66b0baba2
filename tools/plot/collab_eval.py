#!/usr/bin/env python3
"""Plot an hrc-collab evaluation report: collab_eval.py report.json out.png

Panels: trigger detection error histogram, per-group 80 % quantile of the error, and (when the
report has them) progress error histogram (eval, eval-generated) or progress error by actual
progress with the clock references (eval-msrc12).
"""
import json
import sys


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("warning: matplotlib not available; no plot written", file=sys.stderr)
        return 0
    with open(sys.argv[1]) as f:
        rep = json.load(f)
    block = rep.get("test", rep)  # eval-msrc12 reports the held-out split under "test"
    samples = rep.get("samples", {})
    err = samples.get("trigger_signed_error_ms", samples.get("trigger_abs_error_ms_test", []))
    perr = samples.get("progress_error_pct_every_4th", [])
    by_actual = rep.get("test_progress_by_actual_pct")  # eval-msrc12
    panels = 3 if perr or by_actual else 2
    fig, ax = plt.subplots(1, panels, figsize=(5 * panels, 4))
    trig = block["triggers"]
    ax[0].hist(err, bins=60, color="tab:blue")
    ax[0].set_xlabel("detection time - labelled end (ms)" if "trigger_signed_error_ms" in samples
                     else "|detection time - action point| (ms)")
    ax[0].set_ylabel("triggers")
    ax[0].set_title(f"detected {trig['detected']}/{trig['total']} ({trig['detected_pct']:.1f} %), "
                    f"mean {trig['error_ms']['mean']:.0f} ms", fontsize=9)
    groups = trig.get("per_group_error_ms", {})
    names = sorted(groups, key=lambda g: (len(g), g))
    ax[1].bar(names, [groups[g]["q80"] for g in names], color="tab:orange")
    ax[1].set_ylabel("80 % quantile of |error| (ms)")
    ax[1].set_title("per group", fontsize=9)
    ax[1].tick_params(axis="x", rotation=45)
    if perr:
        pe = block["progress"]["error_pct"]
        ax[2].hist(perr, bins=50, color="tab:green")
        ax[2].set_xlabel("|estimated - actual progress| (%)")
        ax[2].set_title(f"progress error mean {pe['mean']:.2f} %, q80 {pe['q80']:.2f} %", fontsize=9)
    elif by_actual:
        pg = block["progress"]
        x = list(range(1, len(by_actual["mean_abs_error_pct"]) + 1))
        ax[2].plot(x, by_actual["mean_abs_error_pct"], color="tab:green", label="mean |error|")
        ax[2].plot(x, by_actual["mean_signed_error_pct"], color="tab:gray", label="mean signed error")
        ax[2].axhline(0.0, color="black", linewidth=0.5)
        ax[2].set_xlabel("actual progress (%)")
        ax[2].set_ylabel("progress error (%)")
        ax[2].legend(fontsize=8)
        refs = f"authored clock {pg['clock_reference_error_pct']['mean']:.2f} %"
        if "last_cycle_clock_reference_error_pct" in pg:
            refs += f", last-cycle clock {pg['last_cycle_clock_reference_error_pct']['mean']:.2f} %"
        ax[2].set_title(f"progress error mean {pg['error_pct']['mean']:.2f} % ({refs})", fontsize=8)
    fig.suptitle(rep.get("command", "hrc-collab"), fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
