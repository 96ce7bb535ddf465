"""Baking solved poses into a Blender Action: one key per take frame on whole scene frames."""
import bpy
import numpy

from . import retarget

LINEAR = 1  # bpy.types.Keyframe.interpolation's "LINEAR", as foreach_set takes it


def continuous(q):
    """Quaternions (frames x ... x 4) with each sign chosen nearest the frame before, so curves
    between keys take the short way."""
    if len(q) < 2:
        return q
    dots = numpy.sum(q[1:] * q[:-1], axis=-1)
    flips = numpy.concatenate([numpy.ones((1,) + dots.shape[1:]),
                               numpy.cumprod(numpy.where(dots < 0.0, -1.0, 1.0), axis=0)])
    return q * flips[..., numpy.newaxis]


def scene_frames(times, rate, start):
    """Whole scene frames for take times at the take's rate, the first at `start` (a dropped
    frame leaves its frame without a key); one after another when the times do not give distinct
    frames (no rate, times that repeat or go back)."""
    t = numpy.asarray(times, dtype=numpy.float64)
    if len(t) == 0:
        return numpy.zeros(0)
    frames = numpy.rint((t - t[0]) * rate) if rate > 0 else numpy.zeros(len(t))
    if len(t) > 1 and not numpy.all(numpy.diff(frames) > 0):
        frames = numpy.arange(len(t), dtype=numpy.float64)
    return start + frames


def set_scene_rate(scene, rate):
    """The scene's frame rate made the take's (fps / fps_base = rate)."""
    fps = max(1, int(round(rate)))
    scene.render.fps = fps
    scene.render.fps_base = fps / rate if rate > 0 else 1.0


def _curve(action, path, index, group, frames, values):
    fc = action.fcurves.find(path, index=index)
    if fc is None:
        fc = action.fcurves.new(path, index=index, action_group=group)
    else:
        fc.keyframe_points.clear()
    n = len(frames)
    fc.keyframe_points.add(n)
    co = numpy.empty(2 * n, dtype=numpy.float32)
    co[0::2] = frames
    co[1::2] = values
    fc.keyframe_points.foreach_set("co", co)
    fc.keyframe_points.foreach_set("interpolation", [LINEAR] * n)
    fc.update()


def write_action(armature, binding, poses, frames, name, progress=None, keyed=False):
    """An Action named `name` (a new one; Blender suffixes a taken name) with the keyed bones'
    location, rotation_quaternion and, where it is not 1, scale at `frames`; made the armature's
    active action. `poses`: frames x rig bones x 10 (keyed: only the keyed bones').
    `progress(i, n)` is called per bone."""
    basis = binding.basis(poses, keyed)
    loc, quat, scale = retarget.decompose(basis)
    quat = continuous(quat)
    # A bone's location and rotation are keyed where they move (as `romface bake` writes only
    # the properties the mapping drives); a bone that does not move at all keeps both, at rest.
    moves_loc = numpy.max(numpy.abs(loc), axis=0).max(axis=-1) > 1e-6 if len(loc) else []
    moves_rot = numpy.max(1.0 - numpy.abs(quat[..., 0]), axis=0) > 1e-12 if len(quat) else []
    action = bpy.data.actions.new(name)
    action.id_root = 'OBJECT'
    for i, bone in enumerate(binding.names):
        pb = armature.pose.bones[bone]
        pb.rotation_mode = 'QUATERNION'
        base = 'pose.bones["%s"].' % bpy.utils.escape_identifier(bone)
        still = not moves_loc[i] and not moves_rot[i]
        if moves_loc[i] or still:
            for k in range(3):
                _curve(action, base + "location", k, bone, frames, loc[:, i, k])
        if moves_rot[i] or still:
            for k in range(4):
                _curve(action, base + "rotation_quaternion", k, bone, frames, quat[:, i, k])
        if numpy.max(numpy.abs(scale[:, i, :] - 1.0)) > 1e-6:
            for k in range(3):
                _curve(action, base + "scale", k, bone, frames, scale[:, i, k])
        if progress:
            progress(i + 1, len(binding.names))
    if armature.animation_data is None:
        armature.animation_data_create()
    armature.animation_data.action = action
    return action


def pose_now(armature, binding, pose):
    """One solved frame (rig bones x 10) applied to the pose bones directly (live preview)."""
    loc, quat, scale = retarget.decompose(binding.basis(pose[numpy.newaxis])[0])
    for i, bone in enumerate(binding.names):
        pb = armature.pose.bones[bone]
        pb.rotation_mode = 'QUATERNION'
        pb.location = loc[i]
        pb.rotation_quaternion = quat[i]
        pb.scale = scale[i]
