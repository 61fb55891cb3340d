#!/usr/bin/env python3
"""`avpuppet analyze` against independent implementations on the same answers.csv.

Generates a balanced two-group experiment with real effects (noise, modality, vowel, a
vowel x modality interaction, participants who differ in how noise hurts them, so sphericity
does not hold), runs `avpuppet analyze`, then for every group and effect compares:
  - F, df (num, den) and p with statsmodels' AnovaRM (python3-statsmodels), to 1e-6;
  - the Greenhouse-Geisser epsilon, its p, and Mauchly's W and p with numpy/scipy from the
    textbook formulas on the covariance of orthonormalised contrasts (another basis: SVD null
    space instead of Helmert), to 1e-6; effects with one df must have epsilon exactly 1.
It also checks the report's cell scores against pandas' own means.
Usage: anova_reference_test.py AVPUPPET_BINARY
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import pandas as pd
    import scipy.linalg
    import scipy.stats
    from statsmodels.stats.anova import AnovaRM
except ImportError as e:  # a missing package is a failure, not a skip: scripts/setup installs it
    sys.exit(f"FAILED: {e} (install python3-statsmodels: scripts/setup)")

TOL = 1e-6
CONSONANTS = ["b", "d", "g", "v", "z"]
VOWELS = ["a", "i", "u"]
SNRS = ["", "-6", "-12", "-18"]  # "" = Clear
GROUPS = {"human": ("HAO", "HAV"), "avatar": ("AAO", "AAV")}


def generate(path, participants=10, repetitions=2, seed=7):
    rng = np.random.default_rng(seed)
    base = {"": 3.5, "-6": 1.2, "-12": 0.2, "-18": -0.8}
    vowel_effect = {"a": 0.35, "i": -0.25, "u": 0.0}
    rows = []
    for group, modalities in GROUPS.items():
        av_gain = 1.3 if group == "human" else 0.5
        for p in range(participants):
            who = f"{group[0]}{p + 1:02d}"
            ability = rng.normal(0, 0.4)
            noise_slope = rng.normal(0, 0.35)  # per participant: non-spherical noise effect
            for t in range(3):
                c = CONSONANTS[t]
                rows.append([who, group, "practice", t + 1, "a", c, f"a{c}a_1", modalities[1], "",
                             c, 1, 900])
            for block, vowel in enumerate(VOWELS, start=1):
                trial = 0
                for modality in modalities:
                    for level, snr in enumerate(SNRS):
                        for c in CONSONANTS:
                            for item in (1, 2):
                                for _ in range(repetitions):
                                    logit = (base[snr] + ability + noise_slope * level
                                             + vowel_effect[vowel]
                                             + (av_gain if modality.endswith("AV") else 0)
                                             + (0.4 if (vowel == "i" and modality.endswith("AV"))
                                                else 0))
                                    trial += 1
                                    if rng.random() < 0.02:  # time-out
                                        rows.append([who, group, block, trial, vowel, c,
                                                     f"{vowel}{c}{vowel}_{item}", modality, snr,
                                                     "", 0, ""])
                                        continue
                                    right = rng.random() < 1 / (1 + math.exp(-logit))
                                    r = c if right else rng.choice([x for x in CONSONANTS if x != c])
                                    rows.append([who, group, block, trial, vowel, c,
                                                 f"{vowel}{c}{vowel}_{item}", modality, snr, r,
                                                 int(r == c), int(rng.integers(300, 4000))])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["participant", "group", "block", "trial", "vowel", "consonant", "item",
                    "modality", "snr_db", "response", "correct", "rt_ms", "note"])
        for r in rows:
            w.writerow(r + ["extra column"])


def close(a, b, what, failures):
    if not (abs(a - b) <= TOL * max(1.0, abs(b))):
        failures.append(f"{what}: avpuppet {a!r} vs reference {b!r}")
    return abs(a - b)


def contrasts(levels, in_effect):
    if in_effect:
        return scipy.linalg.null_space(np.ones((1, levels))).T  # orthonormal, not Helmert
    return np.ones((1, levels)) / math.sqrt(levels)


def main():
    binary = sys.argv[1]
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        answers = os.path.join(tmp, "answers.csv")
        generate(answers)
        report = os.path.join(tmp, "report")
        run = subprocess.run([binary, "analyze", answers, "-o", report], capture_output=True,
                             text=True)
        if run.returncode != 0:
            sys.exit(f"FAILED: avpuppet analyze exited {run.returncode}: {run.stderr}")
        print(run.stdout, end="")
        ours = pd.read_csv(os.path.join(report, "anova.csv"), keep_default_na=False)
        data = pd.read_csv(answers, dtype=str, keep_default_na=False)
        data = data[data["block"] != "practice"].copy()
        data["noise"] = data["snr_db"].replace("", "Clear")
        data["correct"] = data["correct"].astype(float)
        # Cell scores: the report's against pandas' means.
        cells = pd.read_csv(os.path.join(report, "scores_participants.csv"), dtype=str,
                            keep_default_na=False)
        cells["noise"] = cells["snr_db"].replace("", "Clear")
        mean = data.groupby(["participant", "modality", "vowel", "noise"])["correct"].mean()
        worst_cell = 0.0
        for _, c in cells.iterrows():
            worst_cell = max(worst_cell, close(float(c["score"]),
                                               mean[(c["participant"], c["modality"], c["vowel"],
                                                     c["noise"])], "cell score", failures))
        print(f"{len(cells)} cell scores agree with pandas (max |diff| {worst_cell:.2e})")
        for group in GROUPS:
            g = data[data["group"] == group]
            table = AnovaRM(g, depvar="correct", subject="participant",
                            within=["modality", "vowel", "noise"],
                            aggregate_func="mean").fit().anova_table
            mine = ours[ours["group"] == group].set_index("effect")
            if set(mine.index) != set(table.index):
                failures.append(f"{group}: effects {sorted(mine.index)} vs {sorted(table.index)}")
                continue
            pivot = g.pivot_table(index="participant", columns=["modality", "vowel", "noise"],
                                  values="correct", aggfunc="mean")
            y = pivot.to_numpy()
            n = y.shape[0]
            levels = [len(pivot.columns.levels[i]) for i in range(3)]
            names = ["modality", "vowel", "noise"]
            worst = {"F": 0.0, "p": 0.0, "eps": 0.0, "gg_p": 0.0, "W": 0.0, "mauchly_p": 0.0}
            print(f"group {group}: {n} participants")
            for effect, ref in table.iterrows():
                m = mine.loc[effect]
                d = {}
                d["F"] = close(float(m["F"]), ref["F Value"], f"{group} {effect} F", failures)
                close(float(m["df_num"]), ref["Num DF"], f"{group} {effect} df_num", failures)
                close(float(m["df_den"]), ref["Den DF"], f"{group} {effect} df_den", failures)
                d["p"] = close(float(m["p"]), ref["Pr > F"], f"{group} {effect} p", failures)
                members = effect.split(":")
                c = np.ones((1, 1))
                for name, k in zip(names, levels):
                    c = np.kron(c, contrasts(k, name in members))
                z = y @ c.T
                q = z.shape[1]
                s = np.cov(z, rowvar=False).reshape(q, q)
                eps = np.trace(s) ** 2 / (q * np.trace(s @ s))
                if q == 1 and float(m["gg_epsilon"]) != 1.0:
                    failures.append(f"{group} {effect}: one df but epsilon {m['gg_epsilon']}")
                d["eps"] = close(float(m["gg_epsilon"]), eps, f"{group} {effect} GG epsilon",
                                 failures)
                gg_p = scipy.stats.f.sf(ref["F Value"], eps * ref["Num DF"], eps * ref["Den DF"])
                d["gg_p"] = close(float(m["gg_p"]), gg_p, f"{group} {effect} GG p", failures)
                line = (f"  {effect:22s} F({ref['Num DF']:.0f},{ref['Den DF']:.0f}) = "
                        f"{ref['F Value']:9.4f} p = {ref['Pr > F']:.3g}  eps = {eps:.4f}")
                if q > 1:
                    w = np.linalg.det(s) / (np.trace(s) / q) ** q
                    chi2 = -(n - 1 - (2 * q * q + q + 2) / (6 * q)) * math.log(w)
                    mp = scipy.stats.chi2.sf(chi2, q * (q + 1) / 2 - 1)
                    d["W"] = close(float(m["mauchly_w"]), w, f"{group} {effect} Mauchly W",
                                   failures)
                    d["mauchly_p"] = close(float(m["mauchly_p"]), mp,
                                           f"{group} {effect} Mauchly p", failures)
                    line += f"  Mauchly W = {w:.4f} p = {mp:.3g}"
                print(line)
                for k, v in d.items():
                    worst[k] = max(worst[k], v)
            print("  max |diff|: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    if failures:
        print("\n".join("FAILED: " + f for f in failures))
        sys.exit(1)
    print("ok: F, df, p agree with statsmodels AnovaRM; GG epsilon, GG p and Mauchly with numpy")


if __name__ == "__main__":
    main()
