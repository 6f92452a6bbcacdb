#!/usr/bin/env python3
"""Active speech level of a WAV file, dB re full scale, by ITU-T P.56 method B.

The envelope of |x| is smoothed twice with a 30 ms time constant; for each
threshold 2^-k (k = 0..15 re full scale) a sample counts as active while the
envelope is at or above the threshold or was within the last 200 ms
(hangover). The active level is the level of the signal over the active
samples at the threshold where that level lies 15.9 dB above the threshold
(the recommendation's margin M), interpolated between thresholds.

Used by scripts/pitch-conditions.sh to add white noise a given number of dB
below the speech. Plain Python (no numpy): about a second per minute of
20 kHz audio. Prints one number.
"""

import math
import struct
import sys
import wave

TIME_CONSTANT_S = 0.03  # P.56 envelope time constant
HANGOVER_S = 0.2  # P.56 hangover
MARGIN_DB = 15.9  # P.56 margin M between active level and threshold
THRESHOLDS = 16  # thresholds 2^0 .. 2^-15 re full scale


def samples(path):
    with wave.open(path, "rb") as w:
        if w.getsampwidth() != 2:
            sys.exit(f"{path}: expected 16-bit PCM")
        channels = w.getnchannels()
        raw = w.readframes(w.getnframes())
        rate = w.getframerate()
    values = struct.unpack(f"<{len(raw) // 2}h", raw)
    return rate, [v / 32768.0 for v in values[::channels]]


def active_level_db(rate, x):
    g = math.exp(-1.0 / (rate * TIME_CONSTANT_S))
    hangover = int(round(HANGOVER_S * rate))
    thresholds = [2.0**-k for k in range(THRESHOLDS)]
    active = [0] * THRESHOLDS
    # Sample index at which each threshold was last exceeded.
    last = [-(hangover + 1)] * THRESHOLDS
    p = q = 0.0
    energy = 0.0
    for n, v in enumerate(x):
        energy += v * v
        p = g * p + (1.0 - g) * abs(v)
        q = g * q + (1.0 - g) * p
        # Thresholds are descending; the envelope exceeds all from index k on.
        if q > 0.0:
            k = max(0, min(THRESHOLDS, math.ceil(-math.log2(q))))
            for j in range(k, THRESHOLDS):
                last[j] = n
        for j in range(THRESHOLDS):
            if n - last[j] <= hangover:
                active[j] += 1
    if energy <= 0.0:
        sys.exit("silent input: no active level")
    # Level over active samples minus the threshold, per threshold (dB).
    levels = []
    for j in range(THRESHOLDS):
        if active[j] == 0:
            levels.append(None)
            continue
        levels.append(10.0 * math.log10(energy / active[j]))
    # The difference grows as the threshold falls: the active level is
    # where it first reaches the margin.
    prev = None
    for j in range(THRESHOLDS):
        if levels[j] is None:
            continue
        diff = levels[j] - 20.0 * math.log10(thresholds[j])
        if diff >= MARGIN_DB:
            if prev is None:
                return levels[j]
            pj, pdiff = prev
            t = (MARGIN_DB - pdiff) / (diff - pdiff)
            return levels[pj] + t * (levels[j] - levels[pj])
        prev = (j, diff)
    # Never reaches the margin: the whole signal counts as active.
    return 10.0 * math.log10(energy / len(x))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: active-level.py FILE.wav")
    rate, x = samples(sys.argv[1])
    print(f"{active_level_db(rate, x):.2f}")
