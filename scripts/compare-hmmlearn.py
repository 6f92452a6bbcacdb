#!/usr/bin/env python3
"""Baum-Welch of headmotion against hmmlearn's GMMHMM on the same data and
the same initial model.

    cargo run --release -- bench-model --dump out/bw
    python3 -m venv out/venv && out/venv/bin/pip install hmmlearn
    out/venv/bin/python scripts/compare-hmmlearn.py out/bw

Prints the log-likelihood of both per iteration, the largest relative
difference, and the time of each (best of three fits). hmmlearn's defaults
for diagonal GMM-HMMs (Dirichlet priors of 1, no mean prior, covars_prior
-1.5 with weight 0) make its M-step plain maximum likelihood, as ours is.
"""
import json
import sys
import time

import numpy as np
from hmmlearn.hmm import GMMHMM

folder = sys.argv[1]
data = np.loadtxt(f"{folder}/sequences.csv", delimiter=",", skiprows=1)
ids = data[:, 0].astype(int)
X = data[:, 1:]
lengths = np.bincount(ids)
init = json.load(open(f"{folder}/initial.json"))
ours = json.load(open(f"{folder}/headmotion.json"))
n_iter = ours["iterations"]
S = len(init["start"])
M = len(init["states"][0]["weights"])

results = {}
for implementation in ["scaling", "log"]:
    best = float("inf")
    for _ in range(3):
        model = GMMHMM(n_components=S, n_mix=M, covariance_type="diag",
                       init_params="", params="stmcw", n_iter=n_iter,
                       tol=-1e300, implementation=implementation)
        model.startprob_ = np.array(init["start"])
        model.transmat_ = np.array(init["transitions"])
        model.weights_ = np.array([s["weights"] for s in init["states"]])
        model.means_ = np.array([s["means"] for s in init["states"]])
        model.covars_ = np.array([s["variances"] for s in init["states"]])
        start = time.perf_counter()
        model.fit(X, lengths)
        best = min(best, time.perf_counter() - start)
    results[implementation] = (best, list(model.monitor_.history))

print(f"{len(lengths)} sequences, {len(X)} frames, S={S} M={M}, {n_iter} iterations")
print("iteration | headmotion | hmmlearn (scaling) | relative difference")
worst = 0.0
for i, (a, b) in enumerate(zip(ours["log_likelihood"], results["scaling"][1])):
    rel = abs(a - b) / abs(b)
    worst = max(worst, rel)
    print(f"{i + 1} | {a:.4f} | {b:.4f} | {rel:.2e}")
print(f"largest relative difference: {worst:.2e}")
for impl, (secs, _) in results.items():
    print(f"hmmlearn ({impl}): {secs:.4f} s; headmotion: {ours['seconds']:.4f} s; "
          f"headmotion is {secs / ours['seconds']:.1f}x faster")
