"""From the runtime's local poses (glTF convention, parent space) to an armature's pose bones.

The rig is the runtime's (romface.Rig): made from the glTF model the armature was imported from
(its node frames are the ones the mapping's axes and limits are written in), or from the
armature's own bones when no model is given. Blender keeps a bone's pose as `matrix_basis`,
relative to its rest in its own bone axes, which an importer may have turned (glTF's bone
heuristics) and put into another up axis. So for every bone b with parent p:

    matrix_basis_b = inv(ml_b) @ T @ R_p @ L_b @ inv(R_b) @ inv(T) @ ml_b

with L_b the solved local pose, R the model's rest in model space (R_p = identity for a root),
ml the armature's rest bone matrices (armature space) and T the similarity transform from model to
armature space, fitted to the bones' heads (it holds the importer's axis conversion and any
transform above the skeleton). A bone at rest gives the identity. Everything is float64 NumPy.
"""
import numpy

# The runtime's romface_transform: translation xyz, rotation xyzw, scale xyz.
TRANSFORM_FLOATS = 10


class BindError(Exception):
    """The armature does not fit the rig (missing bones, another hierarchy or rest pose)."""


def matrices_from_transforms(t):
    """... x 10 transforms -> ... x 4 x 4 matrices (T @ R @ S)."""
    t = numpy.asarray(t, dtype=numpy.float64)
    x, y, z, w = t[..., 3], t[..., 4], t[..., 5], t[..., 6]
    n = numpy.sqrt(x * x + y * y + z * z + w * w)
    n = numpy.where(n > 0.0, n, 1.0)
    x, y, z, w = x / n, y / n, z / n, w / n
    m = numpy.zeros(t.shape[:-1] + (4, 4))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - z * w)
    m[..., 0, 2] = 2 * (x * z + y * w)
    m[..., 1, 0] = 2 * (x * y + z * w)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - x * w)
    m[..., 2, 0] = 2 * (x * z - y * w)
    m[..., 2, 1] = 2 * (y * z + x * w)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    m[..., :3, :3] *= t[..., numpy.newaxis, 7:10]
    m[..., :3, 3] = t[..., 0:3]
    m[..., 3, 3] = 1.0
    return m


def decompose(m):
    """... x 4 x 4 -> (location ... x 3, quaternion wxyz ... x 4, scale ... x 3)."""
    loc = m[..., :3, 3].copy()
    scale = numpy.linalg.norm(m[..., :3, :3], axis=-2)
    r = m[..., :3, :3] / numpy.where(scale > 0.0, scale, 1.0)[..., numpy.newaxis, :]
    # Shepperd's method: the largest of w, x, y, z first, for accuracy at every angle.
    tr = r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2]
    cand = numpy.stack([tr, r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]], axis=-1)
    pick = numpy.argmax(cand, axis=-1)
    q = numpy.zeros(m.shape[:-2] + (4,))
    for k in range(4):
        sel = pick == k
        if not numpy.any(sel):
            continue
        rs = r[sel]
        d = numpy.sqrt(numpy.maximum(1.0 + 2.0 * cand[sel][:, k] - tr[sel], 1e-300))
        if k == 0:
            w = 0.5 * d
            qs = [w, (rs[:, 2, 1] - rs[:, 1, 2]) / (4 * w), (rs[:, 0, 2] - rs[:, 2, 0]) / (4 * w),
                  (rs[:, 1, 0] - rs[:, 0, 1]) / (4 * w)]
        else:
            i = k - 1
            j, l = (i + 1) % 3, (i + 2) % 3
            v = numpy.zeros((rs.shape[0], 3))
            v[:, i] = 0.5 * d
            v[:, j] = (rs[:, j, i] + rs[:, i, j]) / (2 * d)
            v[:, l] = (rs[:, l, i] + rs[:, i, l]) / (2 * d)
            w = (rs[:, l, j] - rs[:, j, l]) / (2 * d)
            qs = [w, v[:, 0], v[:, 1], v[:, 2]]
        q[sel] = numpy.stack(qs, axis=-1)
    q *= numpy.where(q[..., :1] < 0.0, -1.0, 1.0)  # w >= 0; made continuous per curve later
    return loc, q, scale


def world_rest(rest, parents):
    """Model-space rest matrices of a skeleton (bones x 4 x 4) from local rests and parents."""
    local = matrices_from_transforms(rest)
    world = numpy.empty_like(local)
    done = [False] * len(parents)

    def solve(b, depth=0):
        if done[b]:
            return world[b]
        if depth > len(parents):
            raise BindError("the skeleton's parents form a cycle")
        p = parents[b]
        world[b] = local[b] if p < 0 else solve(p, depth + 1) @ local[b]
        done[b] = True
        return world[b]

    for b in range(len(parents)):
        solve(b)
    return world


def fit_similarity(src, dst):
    """The similarity transform (4 x 4) taking points src (n x 3) to dst best (Umeyama), with
    the largest distance left over."""
    cs, cd = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - cs, dst - cd
    var = (a * a).sum() / len(src)
    u, s, vt = numpy.linalg.svd(b.T @ a / len(src))
    d = numpy.eye(3)
    if numpy.linalg.det(u) * numpy.linalg.det(vt) < 0:
        d[2, 2] = -1.0
    rot = u @ d @ vt
    scale = (s * numpy.diag(d)).sum() / var if var > 0 else 1.0
    t = numpy.eye(4)
    t[:3, :3] = scale * rot
    t[:3, 3] = cd - scale * rot @ cs
    moved = src @ t[:3, :3].T + t[:3, 3]
    return t, float(numpy.max(numpy.linalg.norm(moved - dst, axis=1))) if len(src) else 0.0


class Binding:
    """Which pose bone each driven rig bone is, and the two matrices of the formula above."""

    def __init__(self, bones, names, left, right):
        self.bones = bones  # rig bone indices that are keyed (driven, in the armature)
        self.names = names  # their pose bone names
        self.left = left    # len(bones) x 4 x 4: inv(ml_b) @ T @ R_p
        self.right = right  # len(bones) x 4 x 4: inv(R_b) @ inv(T) @ ml_b

    def basis(self, poses, keyed=False):
        """frames x rig bones x 10 (keyed: frames x keyed bones x 10, as `keyed_only` makes)
        -> frames x keyed bones x 4 x 4 matrix_basis."""
        poses = numpy.asarray(poses)
        local = matrices_from_transforms(poses if keyed else poses[:, self.bones, :])
        return self.left @ local @ self.right


def keyed_only(binding, pose):
    """The keyed bones' transforms of one solved frame (a recording keeps only these)."""
    return numpy.asarray(pose)[binding.bones]


def armature_skeleton(armature):
    """The armature's own bones as a skeleton: names, parents, rest locals (bones x 10, float32)
    in Blender's bone axes; for a rig made without a model."""
    bones = list(armature.data.bones)
    index = {b.name: i for i, b in enumerate(bones)}
    parents = [index[b.parent.name] if b.parent else -1 for b in bones]
    rest = numpy.zeros((len(bones), TRANSFORM_FLOATS), dtype=numpy.float32)
    for i, b in enumerate(bones):
        m = b.matrix_local if b.parent is None else b.parent.matrix_local.inverted() @ b.matrix_local
        loc, rot, scale = m.decompose()
        rest[i] = [loc.x, loc.y, loc.z, rot.x, rot.y, rot.z, rot.w, scale.x, scale.y, scale.z]
    return [b.name for b in bones], parents, rest


def bind(rig, armature, tolerance=1e-3):
    """The Binding of a romface.Rig to a Blender armature object, or BindError naming the culprit.

    Every bone the mapping drives must be a bone of the armature with the same parent as in the
    rig's skeleton, and the armature's rest heads must be the skeleton's up to one similarity
    transform (within `tolerance` of the skeleton's size)."""
    names, parents, driven = rig.bone_names, rig.parents, rig.driven
    arm_bones = armature.data.bones
    missing = [n for n, d in zip(names, driven) if d and n not in arm_bones]
    if missing:
        raise BindError("the armature \"%s\" has no bone \"%s\" that the mapping drives%s" % (
            armature.name, missing[0], " (and %d more)" % (len(missing) - 1) if len(missing) > 1 else ""))
    for b, (n, d) in enumerate(zip(names, driven)):
        if not d:
            continue
        want = names[parents[b]] if parents[b] >= 0 else None
        have = arm_bones[n].parent.name if arm_bones[n].parent else None
        if want != have:
            raise BindError("bone \"%s\": its parent is \"%s\" in the armature but \"%s\" in the "
                            "rig's skeleton" % (n, have, want))
    rest_world = world_rest(rig.rest, parents)
    common = [b for b, n in enumerate(names) if n in arm_bones]
    ml = {n: numpy.array(arm_bones[n].matrix_local, dtype=numpy.float64) for n in names if n in arm_bones}
    src = numpy.array([rest_world[b][:3, 3] for b in common])
    dst = numpy.array([ml[names[b]][:3, 3] for b in common])
    t, worst = fit_similarity(src, dst)
    size = float(numpy.max(numpy.linalg.norm(dst - dst.mean(axis=0), axis=1))) if len(dst) else 0.0
    if len(common) >= 3 and worst > tolerance * max(size, 1e-9):
        far = common[int(numpy.argmax(numpy.linalg.norm(src @ t[:3, :3].T + t[:3, 3] - dst, axis=1)))]
        raise BindError("the armature's rest pose is not the model's: bone \"%s\" is %.4g from "
                        "where the model's rest puts it (re-import the model with the glTF "
                        "importer's \"Guess Original Bind Pose\" off)" % (names[far], worst))
    keyed = [b for b, d in enumerate(driven) if d]
    t_inv = numpy.linalg.inv(t)
    left, right = [], []
    for b in keyed:
        m = ml[names[b]]
        rp = rest_world[parents[b]] if parents[b] >= 0 else numpy.eye(4)
        left.append(numpy.linalg.inv(m) @ t @ rp)
        right.append(numpy.linalg.inv(rest_world[b]) @ t_inv @ m)
    return Binding(keyed, [names[b] for b in keyed], numpy.array(left).reshape(-1, 4, 4),
                   numpy.array(right).reshape(-1, 4, 4))
