#!/usr/bin/env python3
"""Paired before/after comparison of two campaigns that ran the same scenarios and seeds.

    python3 rig/tools/paired_campaigns.py BEFORE_DIR AFTER_DIR [--md] [--all-metrics] [--changed]

BEFORE_DIR and AFTER_DIR are `rig campaign` folders (campaign.json and one run folder per run).
Runs are paired by scenario and repetition (hence seed). For each scenario's headline metric (the
one the thesis tables use; the shaking-table scenarios also get final_position_error) and every
pipeline, it prints for each side the mean, median and Student-t 95 % interval of the mean of
|value|, and the paired difference d = |after| - |before| (positive: after is worse) with its
Student-t 95 % interval. A row is flagged WORSE when that interval lies above 0 and BETTER when it
lies below 0.

--all-metrics compares every numeric metric the records hold, not only the headline ones. An
error, RMSE or drift is judged on |value| as above; a precision or recall is judged on the value,
higher being better, with d = before - after (positive: after is worse, as everywhere); any other
metric (a final angle, a measured frequency) is printed with d = after - before and no verdict.
--changed leaves out the rows whose 30 values are identical on both sides.
"""
import json
import math
import os
import statistics
import sys

HEADLINE = {
    "exp1_x_plus": ["final_position_error"],
    "exp2_x_minus": ["final_position_error"],
    "exp3_y_plus": ["final_position_error"],
    "exp4_y_minus": ["final_position_error"],
    "exp5_yaw_plus": ["max_abs_yaw_error_turns"],
    "exp6_yaw_minus": ["max_abs_yaw_error_turns"],
    "exp7_move_turn": ["final_position_error"],
    "tilt_20deg": ["final_pitch_error"],
    "tilt_40deg": ["final_pitch_error"],
    "tilt_60deg": ["final_pitch_error"],
}
SHAKER = ["peak_to_peak_error_1", "final_position_error"]
ALGORITHMS = ["eskf", "hikz", "ikz", "ikz_cf", "strapdown"]

# Student t, 0.975 quantile, by degrees of freedom (the campaigns here have n = 30, df = 29).
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262, 10: 2.228, 12: 2.179, 15: 2.131, 20: 2.086, 25: 2.060, 29: 2.045, 30: 2.042,
        40: 2.021, 60: 2.000, 120: 1.980}


def t975(df):
    if df in T975:
        return T975[df]
    keys = sorted(T975)
    for a, b in zip(keys, keys[1:]):
        if a < df < b:  # linear in 1/df between table entries
            wa = (1.0 / df - 1.0 / b) / (1.0 / a - 1.0 / b)
            return wa * T975[a] + (1.0 - wa) * T975[b]
    return 1.960


def summary(xs):
    n = len(xs)
    m = statistics.fmean(xs)
    s = statistics.stdev(xs) if n > 1 else float("nan")
    h = t975(n - 1) * s / math.sqrt(n) if n > 1 else float("nan")
    return n, m, statistics.median(xs), m - h, m + h


def sense(metric):
    """+1: lower |value| is better; -1: higher value is better; 0: no better or worse."""
    if any(k in metric for k in ("error", "rmse", "drift")):
        return 1
    if metric.endswith("precision") or metric.endswith("recall"):
        return -1
    return 0


def load(folder):
    c = json.load(open(os.path.join(folder, "campaign.json")))
    out = {}
    for run in c["runs"]:
        rec = json.load(open(os.path.join(folder, run["dir"], "record.json")))
        for alg, a in rec["algorithms"].items():
            for metric, v in a.get("metrics", {}).items():
                if isinstance(v, dict) and isinstance(v.get("value"), (int, float)):
                    out[(run["scenario"], run["repetition"], alg, metric)] = (
                        float(v["value"]), v.get("unit", ""))
    return c, out


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    md = "--md" in sys.argv
    all_metrics = "--all-metrics" in sys.argv
    changed_only = "--changed" in sys.argv
    before_c, before = load(args[0])
    after_c, after = load(args[1])
    scenarios = [s["name"] for s in after_c["scenarios"]]
    rows = []
    for sc in scenarios:
        if all_metrics:
            metrics = sorted({k[3] for k in after if k[0] == sc} & {k[3] for k in before if k[0] == sc})
        else:
            metrics = HEADLINE.get(sc, SHAKER if sc.startswith("shaker") else ["final_position_error"])
        for metric in metrics:
            for alg in ALGORITHMS:
                reps = sorted({k[1] for k in after if k[0] == sc and k[2] == alg and k[3] == metric} &
                              {k[1] for k in before if k[0] == sc and k[2] == alg and k[3] == metric})
                if not reps:
                    continue
                unit = after[(sc, reps[0], alg, metric)][1]
                scale, su = (1e3, "m" + unit) if unit in ("m", "rad") else (1.0, unit)
                sg = sense(metric) if all_metrics else 1
                value = abs if sg == 1 else (lambda x: x)
                b = [value(before[(sc, r, alg, metric)][0]) * scale for r in reps]
                a = [value(after[(sc, r, alg, metric)][0]) * scale for r in reps]
                d = [(y - x) if sg >= 0 else (x - y) for x, y in zip(b, a)]
                sb, sa = summary(b), summary(a)
                n, dm, _, dlo, dhi = summary(d)
                same = all(abs(x) < 1e-12 for x in d)
                if same and changed_only:
                    continue
                if same:
                    flag = "same"
                elif sg == 0:
                    flag = "changed"
                else:
                    flag = "WORSE" if dlo > 0 else ("better" if dhi < 0 else "")
                name = metric + (" (d = before - after)" if sg == -1 else "")
                rows.append((sc, name, alg, su, n, sb, sa, dm, dlo, dhi, flag))
    if md:
        print("| scenario | metric [unit] | pipeline | n | before mean | before median | before 95 % CI "
              "| after mean | after median | after 95 % CI | paired d = after - before | d 95 % CI | verdict |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for sc, metric, alg, su, n, sb, sa, dm, dlo, dhi, flag in rows:
            print(f"| {sc} | {metric} [{su}] | {alg} | {n} | {sb[1]:.4g} | {sb[2]:.4g} | [{sb[3]:.4g}, {sb[4]:.4g}] "
                  f"| {sa[1]:.4g} | {sa[2]:.4g} | [{sa[3]:.4g}, {sa[4]:.4g}] | {dm:+.3g} | [{dlo:+.3g}, {dhi:+.3g}] | {flag} |")
    else:
        for sc, metric, alg, su, n, sb, sa, dm, dlo, dhi, flag in rows:
            print(f"{sc:15s} {metric:24s} {alg:9s} [{su:4s}] n={n} before {sb[1]:9.4g} med {sb[2]:9.4g} "
                  f"after {sa[1]:9.4g} med {sa[2]:9.4g} d {dm:+9.3g} [{dlo:+9.3g}, {dhi:+9.3g}] {flag}")


if __name__ == "__main__":
    main()
