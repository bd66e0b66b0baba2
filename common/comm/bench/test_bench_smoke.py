#!/usr/bin/env python3
"""test_bench_smoke: bench_dds --quick --sizes 64 prints valid JSON with all four vendor pairs and non-zero
figures for hrc and raw. Timing goals (the ratios) are not checked here: they belong to the benchmark."""
import json
import subprocess
import sys

PAIRS = ["fastdds_to_fastdds", "cyclonedds_to_cyclonedds", "fastdds_to_cyclonedds", "cyclonedds_to_fastdds"]
FIGURES = ["median_us", "p99_us", "samples_per_s", "mb_per_s"]


def main():
    driver = sys.argv[1]
    proc = subprocess.run([driver, "--quick", "--sizes", "64", "--no-ddsperf"], stdout=subprocess.PIPE, text=True,
                          timeout=110)
    doc = json.loads(proc.stdout)  # raises on invalid JSON
    errors = []
    for pair in PAIRS:
        entry = doc.get("results", {}).get(pair, {}).get("64B")
        if not entry:
            errors.append(f"{pair}: no 64B entry")
            continue
        for impl in ("hrc", "raw"):
            figs = entry.get(impl)
            if not figs:
                errors.append(f"{pair}/{impl}: missing")
                continue
            for f in FIGURES:
                if not isinstance(figs.get(f), (int, float)) or figs[f] <= 0:
                    errors.append(f"{pair}/{impl}: {f} = {figs.get(f)!r}")
        ratio = entry.get("ratio") or {}
        if len(ratio.get("latency_per_repetition", [])) != 1 or not ratio.get("latency", 0) > 0:
            errors.append(f"{pair}: ratio per repetition missing or zero: {ratio!r}")
    if proc.returncode != 0:
        errors.append(f"driver exit code {proc.returncode}")
    for e in errors:
        print("FAIL:", e)
    if not errors:
        print(f"OK: {len(PAIRS)} pairs, hrc and raw, non-zero figures ({doc.get('elapsed_s')} s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
