#!/usr/bin/env python3
"""Plot the grasp-window trade-off of an `hrc-hoi eval --vote ...` report to a PNG.

Usage: grasp_windows.py report.json out.png

For every window of the report's "votes" that has a back-to-back "stream": stream arg-max accuracy
(%) against the mean switch latency (s). Boxes (N frames) and exponential windows (e<alpha>) are two
labelled curves; the paper's per-frame 90.5 % is a dashed line for reference.
Exit codes: 0 ok, 2 bad arguments or report (or no window with a stream), 3 matplotlib missing.
"""
import json
import sys


def points(rep):
    box, exp = [], []
    for v in rep.get("votes", []):
        s = v.get("stream")
        if not s:
            continue
        name = str(v.get("window", v["frames"]))
        p = (s["argmax_latency"]["mean_s"], 100.0 * s["argmax_accuracy"], name)
        (exp if name.startswith("e") else box).append(p)
    return sorted(box), sorted(exp)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        with open(argv[1]) as f:
            rep = json.load(f)
        box, exp = points(rep)
    except (OSError, KeyError, ValueError, TypeError) as e:
        print(f"bad report {argv[1]}: {e}", file=sys.stderr)
        return 2
    if not box and not exp:
        print(f"{argv[1]}: no window with a stream (run hrc-hoi eval --vote ... with --stream-orders > 0)", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not available", file=sys.stderr)
        return 3
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for pts, style, label in ((box, "o-", "box of N frames"), (exp, "s-", "exponential, alpha")):
        if not pts:
            continue
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=label)
        for x, y, name in pts:
            ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, -10), fontsize=8)
    ax.axhline(90.5, linestyle="--", color="grey", linewidth=1, label="paper, per frame (90.5 %)")
    ax.set_xlabel("mean switch latency (s): frames until a new object is the answer")
    ax.set_ylabel("stream arg-max accuracy (%)")
    ax.set_title(rep.get("argmax", {}).get("title", "grasp window"), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
