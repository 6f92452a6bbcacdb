"""Reads `headmotion export` USD files back through Pixar's OpenUSD (`pxr`,
the usd-core wheel) for tests/usd.rs.

    python check.py validate FILE...
        Runs OpenUSD's validators (what `usdchecker` runs) on each file;
        prints every finding and exits 1 on any error.

    python check.py animation FILE TRACK.csv
        Reads the SkelAnimation through UsdSkel (the skeleton's animation
        query for a whole stage, the default prim of an animation layer)
        and compares every frame with the track CSV the export was made
        from (`--track`), sampled at t = k / fps by the track's rule (the
        CSV's times are rounded to 10 us, so frame k falls a hair beside
        row k: weights linearly between rows): canonical weights within
        1e-6, and the head joint's rotation within 0.01 degrees of
        R = Ry(yaw) Rx(pitch) Rz(roll), built here from the documented
        convention.

    python check.py points STAGE OUT_DIR FRAME...
        For each frame, the points of every skinned mesh after UsdSkel's
        blend shapes and skinning, written as little-endian float32
        x y z triples to OUT_DIR/<mesh>-<frame>.f32 (the test compares them
        with its own morph).
"""
import csv
import math
import sys
from array import array

from pxr import Usd, UsdGeom, UsdSkel, UsdValidation


def validate(paths):
    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    errors = 0
    for path in paths:
        stage = Usd.Stage.Open(path)
        if stage is None:
            print(f"FAIL {path}: does not open")
            errors += 1
            continue
        found = context.Validate(stage)
        for e in found:
            kind = e.GetType()
            print(f"{path}: {kind.displayName}: {e.GetName()}: {e.GetMessage()}")
            if kind == UsdValidation.ValidationErrorType.Error:
                errors += 1
        print(f"{path}: {len(found)} findings, {sum(1 for e in found if e.GetType() == UsdValidation.ValidationErrorType.Error)} errors")
    if errors:
        sys.exit(1)
    print("validate: OK")


def rotation(pitch, yaw, roll):
    """R = Ry(yaw) Rx(pitch) Rz(roll) (column vectors), 3x3 nested lists."""
    p, y, r = (math.radians(v) for v in (pitch, yaw, roll))
    rx = [[1, 0, 0], [0, math.cos(p), -math.sin(p)], [0, math.sin(p), math.cos(p)]]
    ry = [[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]]
    rz = [[math.cos(r), -math.sin(r), 0], [math.sin(r), math.cos(r), 0], [0, 0, 1]]
    return mul(mul(ry, rx), rz)


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def quat_matrix(q):
    """Rotation matrix (column vectors) of a Gf quaternion."""
    w = q.GetReal()
    x, y, z = q.GetImaginary()
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def angle_between(a, b):
    """Angle of the rotation between two rotation matrices, degrees:
    |A - B|_F = 2 sqrt(2) sin(angle / 2), precise for small angles."""
    f = math.sqrt(sum((a[i][j] - b[i][j]) ** 2 for i in range(3) for j in range(3)))
    return math.degrees(2 * math.asin(min(1.0, f / (2 * math.sqrt(2)))))


def sample(rows, times, t):
    """The track at time t: every column linearly between the rows around
    it (held at the ends)."""
    i = max(0, min(len(times) - 2, next((j for j in range(len(times)) if times[j] > t), len(times)) - 1))
    f = 0.0 if len(times) < 2 else min(1.0, max(0.0, (t - times[i]) / (times[i + 1] - times[i])))
    a, b = rows[i], rows[min(i + 1, len(rows) - 1)]
    return {n: float(a[n]) + (float(b[n]) - float(a[n])) * f for n in a if a[n] != ""}


def anim_query(stage):
    """The animation query: the skeleton's bound animation for a stage with
    a SkelRoot, else the layer's default prim as a SkelAnimation."""
    cache = UsdSkel.Cache()
    for prim in stage.Traverse():
        if prim.IsA(UsdSkel.Skeleton):
            root = UsdSkel.Root.Find(prim)
            cache.Populate(root, Usd.PrimDefaultPredicate)
            query = cache.GetSkelQuery(UsdSkel.Skeleton(prim)).GetAnimQuery()
            if not query:
                sys.exit(f"FAIL {prim.GetPath()}: no bound animation")
            return query
    anim = UsdSkel.Animation(stage.GetDefaultPrim())
    if not anim:
        sys.exit("FAIL: no Skeleton and the default prim is not a SkelAnimation")
    return cache.GetAnimQuery(anim)


def animation(path, track_csv):
    stage = Usd.Stage.Open(path)
    rows = list(csv.DictReader(open(track_csv)))
    query = anim_query(stage)
    joints = list(query.GetJointOrder())
    shapes = list(query.GetBlendShapeOrder())
    head = joints.index("Root/Head")
    first, last = stage.GetStartTimeCode(), stage.GetEndTimeCode()
    if (first, last) != (0, len(rows) - 1):
        sys.exit(f"FAIL {path}: time codes {first}..{last}, the track has {len(rows)} rows")
    checked = [s for s in shapes if s in rows[0]]
    if not checked:
        sys.exit(f"FAIL {path}: no blend shape is named as a track column: {shapes[:5]}")
    failures = []
    worst_w = worst_r = 0.0
    times = [float(r["time_s"]) for r in rows]
    rate = stage.GetTimeCodesPerSecond()
    for k in range(len(rows)):
        row = sample(rows, times, k / rate)
        weights = query.ComputeBlendShapeWeights(k)
        for i, name in enumerate(shapes):
            if name in row:
                d = abs(weights[i] - row[name])
                worst_w = max(worst_w, d)
                if d > 1e-6:
                    failures.append(f"frame {k}: {name} is {weights[i]}, track says {row[name]}")
        _, rotations, _ = query.ComputeJointLocalTransformComponents(k)
        got = quat_matrix(rotations[head])
        want = rotation(row["pitch_deg"], row["yaw_deg"], row["roll_deg"])
        err = angle_between(got, want)
        worst_r = max(worst_r, err)
        if err > 0.01:
            failures.append(f"frame {k}: head rotation off by {err:.5f} degrees")
    for f in failures[:20]:
        print("FAIL", f)
    if failures:
        sys.exit(1)
    print(f"{path}: {len(rows)} frames, {len(checked)} shapes; worst weight {worst_w:.2e}, worst head rotation {worst_r:.2e} degrees: OK")


def points(path, out_dir, frames):
    stage = Usd.Stage.Open(path)
    cache = UsdSkel.Cache()
    written = 0
    for root_prim in stage.Traverse():
        if not root_prim.IsA(UsdSkel.Root):
            continue
        root = UsdSkel.Root(root_prim)
        cache.Populate(root, Usd.PrimDefaultPredicate)
        for binding in cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate):
            skel_query = cache.GetSkelQuery(binding.GetSkeleton())
            anim = skel_query.GetAnimQuery()
            for target in binding.GetSkinningTargets():
                prim = target.GetPrim()
                mesh = UsdGeom.Mesh(prim)
                for frame in frames:
                    pts = mesh.GetPointsAttr().Get(frame)
                    if target.HasBlendShapes():
                        weights = anim.ComputeBlendShapeWeights(frame)
                        mapper = target.GetBlendShapeMapper()
                        if mapper is not None and not mapper.IsNull():
                            weights = mapper.Remap(weights)
                        shapes = UsdSkel.BlendShapeQuery(UsdSkel.BindingAPI(prim))
                        sub_weights, shape_indices, sub_indices = shapes.ComputeSubShapeWeights(weights)
                        ok = shapes.ComputeDeformedPoints(
                            sub_weights, shape_indices, sub_indices,
                            shapes.ComputeBlendShapePointIndices(),
                            shapes.ComputeSubShapePointOffsets(), pts)
                        if not ok:
                            sys.exit(f"FAIL {prim.GetPath()}: blend shapes did not apply")
                    xforms = skel_query.ComputeSkinningTransforms(frame)
                    if target.IsRigidlyDeformed():
                        m = target.ComputeSkinnedTransform(xforms, frame)
                        pts = [m.Transform(p) for p in pts]
                    elif not target.ComputeSkinnedPoints(xforms, pts, frame):
                        sys.exit(f"FAIL {prim.GetPath()}: skinning failed")
                    flat = array("f", [c for p in pts for c in p])
                    if sys.byteorder != "little":
                        flat.byteswap()
                    with open(f"{out_dir}/{prim.GetName()}-{frame}.f32", "wb") as f:
                        flat.tofile(f)
                    written += 1
    print(f"points: wrote {written} meshes x frames")


if __name__ == "__main__":
    command, rest = sys.argv[1], sys.argv[2:]
    if command == "validate":
        validate(rest)
    elif command == "animation":
        animation(rest[0], rest[1])
    elif command == "points":
        points(rest[0], rest[1], [int(f) for f in rest[2:]])
    else:
        sys.exit(f"unknown command {command}")
