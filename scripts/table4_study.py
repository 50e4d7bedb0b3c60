#!/usr/bin/env python3
"""Study of Table 4's unstated choices (issue 12): which configuration reproduces the paper's error
magnitudes?

For each of the 12 A-F error cells (max lateral, max angular error) it computes the ratio of our
value to the paper's and counts the cells within a factor 2, for every combination of the swept
choices, and checks the comfort claim (whole-trip overall r.m.s. aw < 0.315 m/s^2 in A-F).

Every run is a `cybercar sweep` with `--set` overrides; D-F always run the printed laws
(`controller.path_rotation=false`, Eq. 34 / 35 without the curvature feed-forward) unless a stage
says otherwise. Noise cases (C, E) use seeds 1..SEEDS (mean over seeds of the per-run max).

Usage: scripts/table4_study.py [--bin PATH] [--out DIR] [--seeds N] [--stage NAME ...]
Stages: period (period x switching, all cases), noise (entry x hold x period, C and E),
fcar, fcar_ff (F's angle at the car: needs a binary with max_angular_error_at_car_rad),
wheelbase (wheelbase x period, all cases), substeps (integration at coarse periods),
tail (duration without the 5 s rest), ff (path_rotation=true reference), findings.
Results: DIR/<stage>.json (raw sweep JSON per case) and a table on stdout.
"""

import argparse
import itertools
import json
import os
import subprocess
import sys

REF = "/work/shared/reference/solea-nunes-2006.json"
CASES = ["A", "B", "C", "D", "E", "F"]
NOISY = {"C", "E"}
CELLS = ["max_lateral_error_m", "max_angular_error_rad"]
PERIODS = ["0.001", "0.005", "0.01", "0.02", "0.05", "0.1"]
SWITCHING = ["sign", "saturation", "boundary-layer"]
# Trajectory duration of the Solea plan (duration_s of a run minus the 5 s rest tail), s.
TRAJ_S = "138.209"

STAGES = {
    # stage: (cases, {key: values})
    "period": (CASES, {"period_s": PERIODS, "controller.switching": SWITCHING}),
    "noise": (
        ["C", "E"],
        {
            "noise.entry": ["steering", "speed", "both"],
            "noise.hold_s": ["0.001", "0.01", "0.05"],
            "period_s": ["0.001", "0.01", "0.05"],
        },
    ),
    "wheelbase": (
        CASES,
        {"car.wheelbase_m": ["1.0", "2.0", "3.0"], "period_s": ["0.001", "0.01", "0.05"]},
    ),
    "substeps": (CASES, {"substeps": ["1", "10"], "period_s": ["0.05", "0.1"]}),
    "tail": (CASES, {"duration_s": [TRAJ_S]}),
    "ff": (["D", "E", "F"], {"controller.path_rotation": ["true"], "period_s": PERIODS}),
    # Needs a binary with `max_angular_error_at_car_rad` (issue 12): F's angle at the rear axle.
    "fcar": (["F"], {"controller.switching": SWITCHING, "period_s": ["0.001", "0.01", "0.05"]}),
    "fcar_ff": (["F"], {"controller.path_rotation": ["true", "false"]}),
}
# F's angle at the car (the rear axle against the tangent at its own closest point), when the
# binary reports it: the column "Fc" and the second count use it instead of the control point's.
AT_CAR = "max_angular_error_at_car_rad"


def sweep(binary, case, sets, seeds, printed=True):
    args = [binary, "sweep", f"solea-{case.lower()}", "--json", "--first-seed", "1"]
    args += ["--seeds", str(seeds if case in NOISY else 1)]
    if printed and case in "DEF" and "controller.path_rotation" not in sets:
        args += ["--set", "controller.path_rotation=false"]
    for k, vs in sets.items():
        args += ["--set", f"{k}={','.join(vs)}"]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def key_of(s):
    # The printed law (path_rotation=false, added for D-F) is every stage's default: not a key.
    return tuple(sorted((k, v) for k, v in s.items()
                        if not (k == "controller.path_rotation" and v == "false")))


def table(stage_results, paper):
    """Rows: one per combination of the swept values; columns: 12 ratios, count, max aw."""
    combos = {}
    for case, res in stage_results.items():
        for c in res["combinations"]:
            m = c["metrics"]
            row = combos.setdefault(key_of(c["set"]), {})
            row[case] = {
                k: (m[k]["mean"] if m.get(k) else None)
                for k in CELLS + [AT_CAR, "overall_rms_accel_m_s2", "rms_lateral_accel_m_s2",
                                  "rms_longitudinal_accel_m_s2", "max_lateral_accel_m_s2"]
            }
            row[case]["failed"] = c["failed"]
    lines = []
    for key, row in sorted(combos.items()):
        ratios, within, within_car = [], 0, 0
        for case in CASES:
            for cell in CELLS:
                v = row.get(case, {}).get(cell)
                if v is None:
                    ratios.append("  -  ")
                    continue
                r = v / paper[cell][case]
                within += 0.5 <= r <= 2.0
                car = row[case].get(AT_CAR) if cell == "max_angular_error_rad" else None
                rc = car / paper[cell][case] if car is not None else r
                within_car += 0.5 <= rc <= 2.0
                ratios.append(f"{r:5.2f}")
        fc = row.get("F", {}).get(AT_CAR)
        ratios.append(f"{fc / paper['max_angular_error_rad']['F']:5.2f}" if fc else "  -  ")
        aws = [row[c]["overall_rms_accel_m_s2"] for c in CASES if c in row
               and row[c]["overall_rms_accel_m_s2"] is not None]
        label = " ".join(f"{k.split('.')[-1]}={v}" for k, v in key)
        lines.append((f"{within}/{within_car}", label, ratios, max(aws) if aws else float("nan")))
    return combos, lines


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/cybercar")
    ap.add_argument("--out", default="/tmp/table4_study")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--stage", nargs="*", default=list(STAGES))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    paper = json.load(open(REF))["table4"]["metrics"]
    hdr = " ".join(f"{c}{w}" for c in CASES for w in ("y", "t"))
    for stage in a.stage:
        cases, sets = STAGES[stage]
        path = os.path.join(a.out, f"{stage}.json")
        if os.path.exists(path):
            results = json.load(open(path))
        else:
            results = {c: sweep(a.bin, c, sets, a.seeds) for c in cases}
            json.dump(results, open(path, "w"))
        _, lines = table(results, paper)
        print(f"\n## stage {stage}: ratio ours/paper (y: max lateral, t: max angular; Fc: F's angle"
              " at the car); within2: cells within a factor 2 (F's angle at the control point /"
              " at the car); max aw: largest whole-run overall r.m.s. of the cases run")
        hs = "  ".join(f"{h:>3}" for h in hdr.split() + ["Fc"])
        print(f"{'within2':>7} | {'config':<44} | {hs} | max aw")
        for within, label, ratios, aw in sorted(lines, key=lambda x: -sum(map(int, x[0].split("/")))):
            print(f"{within:>7} | {label:<44} | {' '.join(ratios)} | {aw:.4f}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
