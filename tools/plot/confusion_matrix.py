#!/usr/bin/env python3
"""Render the confusion matrix of an hrc::ml JSON report to a PNG.

Usage: confusion_matrix.py report.json out.png [--normalize row|col|none]

The report is the JSON written by hrc::ml::to_json (keys "classes", "confusion" [truth][pred],
"accuracy"). Cells show row-normalised percentages (recall) by default, with counts below.
Exit codes: 0 ok, 2 bad arguments or report, 3 matplotlib missing.
"""
import json
import sys


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    norm = "row"
    if "--normalize" in argv:
        norm = argv[argv.index("--normalize") + 1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not available", file=sys.stderr)
        return 3
    try:
        with open(argv[1]) as f:
            rep = json.load(f)
        classes, cm = rep["classes"], rep["confusion"]
    except (OSError, KeyError, ValueError) as e:
        print(f"bad report {argv[1]}: {e}", file=sys.stderr)
        return 2
    n = len(classes)
    pct = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            den = sum(cm[i]) if norm == "row" else sum(cm[k][j] for k in range(n)) if norm == "col" else 1
            pct[i][j] = 100.0 * cm[i][j] / den if den else 0.0
    fig, ax = plt.subplots(figsize=(1.1 * n + 2.5, 1.0 * n + 2))
    ax.imshow(pct, cmap="Blues", vmin=0, vmax=100 if norm != "none" else None)
    for i in range(n):
        for j in range(n):
            label = f"{pct[i][j]:.1f}\n({cm[i][j]})" if norm != "none" else str(cm[i][j])
            ax.text(j, i, label, ha="center", va="center", fontsize=8,
                    color="white" if pct[i][j] > 60 else "black")
    ax.set_xticks(range(n), classes, rotation=45, ha="right")
    ax.set_yticks(range(n), classes)
    ax.set_xlabel("Predicted label")
    ax.set_ylabel("True label")
    title = rep.get("title", "")
    ax.set_title(f"{title} acc={rep.get('accuracy', 0):.3f}".strip())
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
