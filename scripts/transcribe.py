#!/usr/bin/env python3
"""Writes a transcript of recognised words for each recording of a corpus.

    target/tools/bin/python scripts/transcribe.py CORPUS_DIR OUT_DIR

For each X.wav under CORPUS_DIR (searched recursively, as `headmotion eval`
finds takes), writes OUT_DIR/X.txt: the words the CMU Sphinx US English
model (the `pocketsphinx` 5.x package from PyPI: its acoustic model,
dictionary and trigram language model, all shipped in the package, nothing
downloaded) recognises in it, lower case, one line. The audio is resampled
to 16 kHz mono 16-bit by ffmpeg first (pocketsphinx's model is 16 kHz).

These are automatic transcripts with an unknown word error rate (no
reference transcripts exist for the corpus): `headmotion eval --transcripts
OUT_DIR` aligns them to the audio for lexical stress. OUT_DIR may not lie
inside CORPUS_DIR (keep the shared data read-only). Install the package
with `target/tools/bin/python -m pip install pocketsphinx==5.1.1` (no test
needs it). On this project's machine it takes about 3.5 min for the 282 s
of `../shared/data/headmotion`.
"""

import os
import subprocess
import sys


def pcm16k(path):
    """The recording as 16 kHz mono signed 16-bit little-endian samples."""
    out = subprocess.run(
        ["ffmpeg", "-nostdin", "-loglevel", "error", "-i", path,
         "-ac", "1", "-ar", "16000", "-f", "s16le", "-acodec", "pcm_s16le", "-"],
        check=True, stdout=subprocess.PIPE)
    return out.stdout


def words(decoder, pcm):
    """The recognised words of one recording (fillers and silences left out)."""
    decoder.start_utt()
    decoder.process_raw(pcm, no_search=False, full_utt=True)
    decoder.end_utt()
    out = []
    for seg in decoder.seg():
        w = seg.word
        if w.startswith("<") or w.startswith("[") or w.startswith("+"):
            continue
        # Alternative pronunciations read "word(2)".
        out.append(w.split("(")[0].lower())
    return out


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: transcribe.py CORPUS_DIR OUT_DIR\n")
        return 2
    corpus, out_dir = argv[1], argv[2]
    if not os.path.isdir(corpus):
        sys.stderr.write(f"{corpus}: not a folder\n")
        return 2
    real_corpus, real_out = os.path.realpath(corpus), os.path.realpath(out_dir)
    if os.path.commonpath([real_corpus, real_out]) == real_corpus:
        sys.stderr.write(f"{out_dir}: write transcripts outside the corpus\n")
        return 2
    try:
        from pocketsphinx import Decoder
    except ImportError:
        sys.stderr.write("pocketsphinx is not installed: "
                         "target/tools/bin/python -m pip install pocketsphinx==5.1.1\n")
        return 2
    wavs = sorted(
        os.path.join(d, f)
        for d, _, files in os.walk(corpus)
        for f in files
        if f.lower().endswith(".wav"))
    if not wavs:
        sys.stderr.write(f"{corpus}: no .wav recordings\n")
        return 2
    os.makedirs(out_dir, exist_ok=True)
    for wav in wavs:
        stem = os.path.splitext(os.path.basename(wav))[0]
        pcm = pcm16k(wav)
        # A fresh decoder per recording: one decoder carries its cepstral
        # mean over from the previous recording, so a file's words would
        # depend on the ones before it. The package's default
        # configuration: the en-us acoustic model, cmudict-en-us.dict and
        # en-us.lm.bin from its own model folder.
        decoder = Decoder(loglevel="ERROR")
        text = " ".join(words(decoder, pcm))
        with open(os.path.join(out_dir, stem + ".txt"), "w") as f:
            f.write(text + "\n")
        seconds = len(pcm) / 2 / 16000
        print(f"{stem}: {seconds:.1f} s, {len(text.split())} words", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
