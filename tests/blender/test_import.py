"""Headless Blender (blender -b --factory-startup --python-exit-code 1 --python ...): the add-on's
zip installs and enables; Blender's glTF importer reads the bundled MakeHuman head (the add-on
having restored numpy.bool for Blender 3.4); bpy.ops.romface.import_take bakes the jaw take onto
its armature as `romface bake` poses it."""
import os
import sys

import bpy
import numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test as bt  # noqa: E402

bt.check("bool" not in numpy.__dict__ or bpy.app.version >= (3, 5, 0),
         "numpy.bool is missing before the add-on (Debian 12's NumPy %s)" % numpy.__version__)
addon = bt.install_addon()
bt.check(bpy.app.version >= (3, 5, 0) or "bool" in numpy.__dict__,
         "enabling the add-on restored numpy.bool for Blender %s" % bpy.app.version_string)
armature = bt.import_head()
bt.check(len(armature.pose.bones) > 50, "the head's armature has %d bones" % len(armature.pose.bones))

# Refusals are reports with the runtime's message; nothing is keyed.
def refusal(**arguments):
    """The error report of an import_take that must fail."""
    try:
        bpy.ops.romface.import_take(**arguments)
    except RuntimeError as e:
        return str(e)
    raise AssertionError("import_take(%s) was not refused" % arguments)


bad = os.path.join(bt.WORK, "unknown_bone.mapping.json")
with open(bt.MAPPING) as f:
    text = f.read()
with open(bad, "w") as f:
    f.write(text.replace('"jaw"', '"no_such_bone"', 1))
refused = refusal(filepath=bt.JAW, profile=bt.PROFILE, mapping=bad, model=bt.MODEL)
bt.check("no_such_bone" in refused, "a mapping naming an unknown bone is refused: %s" % refused.strip())
refused = refusal(filepath=bt.JAW, profile=bt.PROFILE, mapping=bt.PROFILE, model=bt.MODEL)
bt.check(bt.PROFILE.split(os.sep)[-1] in refused or "mapping" in refused,
         "a profile given as the mapping is refused: %s" % refused.strip())
other = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "real-c3d",
                     "pyc3d_my-looped-motion.c3d")
refused = refusal(filepath=other, profile=bt.PROFILE, mapping=bt.MAPPING, model=bt.MODEL)
bt.check("none of the profile's markers" in refused and "pyc3d_my-looped-motion.c3d" in refused,
         "a take without the face's markers is refused: %s" % refused.strip())
bt.check(len(bpy.data.actions) == 0, "nothing was keyed by the refusals")

scene = bpy.context.scene
scene.render.fps = 24
result = bpy.ops.romface.import_take(filepath=bt.JAW, profile=bt.PROFILE, mapping=bt.MAPPING,
                                     model=bt.MODEL, method="rom")
bt.check(result == {'FINISHED'}, "import_take finished")
action = armature.animation_data.action
bt.check(action.name == "AnimFace_JawMoCap", "one Action, named after the take: %s" % action.name)
bt.check(scene.render.fps == 60 and abs(scene.render.fps_base - 1.0) < 1e-9,
         "the scene's rate is the take's (%d / %g)" % (scene.render.fps, scene.render.fps_base))
start = scene.frame_start
bt.check(scene.frame_end - start == 1589, "frames %d..%d: one per take frame" % (start, scene.frame_end))

reference, nodes = bt.glb_channels(bt.bake("rom", os.path.join(bt.WORK, "baked_rom.glb")))
driven = sorted({node for node, _ in reference})
keyed = sorted({fc.group.name for fc in action.fcurves})
bt.check(keyed == driven, "the driven bones only are keyed (%d bones)" % len(keyed))
for fc in action.fcurves:
    k = fc.keyframe_points
    frames = numpy.empty(2 * len(k), dtype=numpy.float32)
    k.foreach_get("co", frames)
    if len(k) != 1590 or not numpy.array_equal(frames[0::2], start + numpy.arange(1590)):
        raise AssertionError("%s[%d]: not one key per whole frame" % (fc.data_path, fc.array_index))
bt.check(True, "every curve has a key on each whole frame %d..%d" % (start, start + 1589))

# The reference: the baked GLB through Blender's own importer, whose keys sit at glTF times.
bpy.ops.import_scene.gltf(filepath=os.path.join(bt.WORK, "baked_rom.glb"))
baked = [o for o in scene.objects if o.type == 'ARMATURE' and o != armature][0]
baked_action = baked.animation_data.action


def baked_key(bone, path, index):
    fc = baked_action.fcurves.find('pose.bones["%s"].%s' % (bone, path), index=index)
    return fc.keyframe_points


def pose_at(bone, take_frame):
    scene.frame_set(start + take_frame)
    pb = armature.pose.bones[bone]
    return numpy.array(pb.rotation_quaternion), numpy.array(pb.location)


def angle(a, b):
    return float(bt.angles(a, b))


# The jaw at 6.75 s: take frame 405 at 60 Hz; the baked GLB's key 405.
times = reference[("jaw", "rotation")][0]
at = int(numpy.argmin(numpy.abs(numpy.array(times) - 6.75)))
ours, _ = pose_at("jaw", at)
theirs = numpy.array([baked_key("jaw", "rotation_quaternion", k)[at].co[1] for k in range(4)])
jaw_error = angle(ours, theirs)
opened = angle(ours, numpy.array([1.0, 0.0, 0.0, 0.0]))
bt.check(opened > 0.05, "the jaw is open at 6.75 s (%.4f rad from rest)" % opened)
bt.check(jaw_error < 1e-4, "the jaw at %.4f s is romface bake's within 1e-4 rad (%.2g rad)"
         % (times[at], jaw_error))
# The same angle from rest straight from the GLB: its key against the node's rest rotation.
key = numpy.array(reference[("jaw", "rotation")][1][at])
rest = numpy.array(nodes["jaw"].get("rotation", [0.0, 0.0, 0.0, 1.0]))
from_rest = angle(key, rest)
bt.check(abs(from_rest - opened) < 1e-4, "the jaw's angle from rest is the GLB's (%.6f / %.6f rad)"
         % (opened, from_rest))

# Every key of every driven bone, both channels, against the importer's reading of the bake.
worst_angle, worst_move = 0.0, 0.0
quat = {}
for fc in action.fcurves:
    values = numpy.empty(2 * len(fc.keyframe_points), dtype=numpy.float32)
    fc.keyframe_points.foreach_get("co", values)
    quat.setdefault((fc.group.name, fc.data_path.rsplit(".", 1)[1]), {})[fc.array_index] = values[1::2]
for (bone, path), curves in quat.items():
    theirs = numpy.stack([numpy.array([p.co[1] for p in baked_key(bone, path, k)]) for k in sorted(curves)], axis=1)
    ours = numpy.stack([curves[k] for k in sorted(curves)], axis=1)
    if path == "rotation_quaternion":
        worst_angle = max(worst_angle, float(numpy.max(bt.angles(ours, theirs))))
    elif path == "location":
        worst_move = max(worst_move, float(numpy.max(numpy.linalg.norm(ours - theirs, axis=1))))
bt.check(worst_angle < 1e-4, "every driven bone's rotation, every frame, within 1e-4 rad of the bake (%.2g)" % worst_angle)
bt.check(worst_move < 1e-6, "every driven bone's location, every frame, within 1 um of the bake (%.2g m)" % worst_move)

# The panel's summary names the clamped bones; a second import makes a second Action.
settings = scene.romface
bt.check("(" in settings.last_clamped, "the panel lists clamped bones: %s" % settings.last_clamped)
bpy.context.view_layer.objects.active = armature  # the baked head's import made itself active
bpy.ops.romface.import_take(filepath=bt.JAW, profile=bt.PROFILE, mapping=bt.MAPPING,
                            model=bt.MODEL, method="solve")
bt.check(armature.animation_data.action.name == "AnimFace_JawMoCap.001",
         "a second import is a second Action (%s)" % armature.animation_data.action.name)

# Without a model the armature's own bones are the skeleton (Blender's bone axes): it binds
# exactly (every bone at rest gives the identity) and bakes the same bones.
scene.romface.model = ""
bpy.ops.romface.import_take(filepath=bt.JAW, profile=bt.PROFILE, mapping=bt.MAPPING, method="rom")
own = armature.animation_data.action
bt.check(own.name == "AnimFace_JawMoCap.002" and sorted({fc.group.name for fc in own.fcurves}) == driven,
         "without a model, the armature's own bones: %s keys the same %d bones" % (own.name, len(driven)))
character = addon.engine.Character(armature, bt.PROFILE, bt.MAPPING, "", "rom")
at_rest = character.binding.basis(character.rig.rest[numpy.newaxis])
bt.check(numpy.abs(at_rest - numpy.eye(4)).max() < 1e-6,
         "the armature's own rest binds to the identity (%.1g)" % numpy.abs(at_rest - numpy.eye(4)).max())

# File > Import lists the operator; the add-on disables cleanly.
menu = [getattr(f, "__name__", "") for f in bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()]
bt.check("_menu_import" in menu and "import_take" in dir(bpy.ops.romface),
         "File > Import has the romface entry")
bpy.ops.preferences.addon_disable(module="romface_blender")
bt.check("import_take" not in dir(bpy.ops.romface),
         "disabling the add-on removes its operators")
bt.check("_menu_import" not in [getattr(f, "__name__", "") for f in
                                bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()],
         "and its File > Import entry")
print("test_import: passed", flush=True)
