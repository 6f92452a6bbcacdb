#!/usr/bin/env python3
"""Small seed inputs for the fuzz targets (scripts/fuzz.sh CORPUS_DIR)."""
import json, math, struct, sys

out = sys.argv[1]

def riff(fmt, data):
    body = b"WAVEfmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body

def fmt(tag, ch, rate, bits):
    return struct.pack("<HHIIHH", tag, ch, rate, rate * ch * bits // 8, ch * bits // 8, bits)

n = 800
sine = [0.3 * math.sin(i * 0.2) for i in range(n)]
seeds = {
    "pcm8.wav": riff(fmt(1, 1, 8000, 8), bytes(int(128 + 100 * s) for s in sine)),
    "pcm16-stereo.wav": riff(fmt(1, 2, 16000, 16), b"".join(struct.pack("<hh", int(s * 32767), -int(s * 32767)) for s in sine)),
    "pcm24.wav": riff(fmt(1, 1, 22050, 24), b"".join(struct.pack("<i", int(s * 8388607))[:3] for s in sine)),
    "float32.wav": riff(fmt(3, 1, 44100, 32), b"".join(struct.pack("<f", s) for s in sine)),
}
for name, data in seeds.items():
    open(f"{out}/wav/{name}", "wb").write(data)

open(f"{out}/bvh/two-joints.bvh", "w").write(
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    " JOINT Head\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 1 2 3 4 5 6\n0 0 0 6 5 4 3 2 1\n")
open(f"{out}/csv/livelink.csv", "w").write(
    "Timecode,BlendshapeCount,EyeBlinkLeft,JawOpen,HeadYaw,HeadPitch,HeadRoll\n"
    "10:13:39:01.936,61,0.1,0.2,0.01,0.05,0.0\n10:13:39:02.938,61,0.2,0.3,0.02,0.04,0.01\n")
open(f"{out}/csv/markers.trc", "w").write(
    "PathFileType\t4\t(X/Y/Z)\tm.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t2\t3\tm\n"
    "Frame#\tTime\tNose\t\t\tLEar\t\t\tREar\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n\n"
    "1\t0\t0\t0\t0.1\t0.07\t0.02\t0\t-0.07\t0.02\t0\n2\t0.01\t0\t0\t0.1\t0.07\t0.03\t0\t-0.07\t0.01\t0\n")

# A one-triangle GLB with one morph target named like a canonical shape.
pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
tgt = struct.pack("<9f", 0, 0, 0.1, 0, 0, 0, 0, 0, 0)
idx = struct.pack("<3I", 0, 1, 2)
binary = pos + tgt + idx
doc = {
    "asset": {"version": "2.0"},
    "buffers": [{"byteLength": len(binary)}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 72, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0.1]},
                  {"bufferView": 2, "componentType": 5125, "count": 3, "type": "SCALAR"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 2, "targets": [{"POSITION": 1}]}],
                "extras": {"targetNames": ["AU26_JawDrop"]}}],
    "nodes": [{"name": "HeadPivot", "children": [1]}, {"name": "Head", "mesh": 0}],
    "scenes": [{"nodes": [0]}], "scene": 0,
}
j = json.dumps(doc).encode()
j += b" " * (-len(j) % 4)
glb = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(j) + 8 + len(binary))
glb += struct.pack("<I", len(j)) + b"JSON" + j + struct.pack("<I", len(binary)) + b"BIN\0" + binary
open(f"{out}/rig/triangle.glb", "wb").write(glb)
