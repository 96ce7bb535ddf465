"""What the add-on's Blender tests share: paths from CTest's environment, a clean user folder,
the add-on installed from its zip and enabled, the bundled head imported with Blender's own glTF
importer, the GLB and .take readers for comparing with `romface bake`."""
import json
import os
import shutil
import struct
import subprocess
import sys

import bpy
import numpy

DATA = os.environ["ROMFACE_SAMPLE_DATA"]
ZIP = os.environ["ROMFACE_BLENDER_ZIP"]
CLI = os.environ["ROMFACE_CLI"]
WORK = os.environ["ROMFACE_TEST_DIR"]
JAW = os.path.join(DATA, "animface", "AnimFace_JawMoCap.trc")
PROFILE = os.path.join(DATA, "animface.profile.json")
MAPPING = os.path.join(DATA, "animface-makehuman.mapping.json")
MODEL = os.path.join(DATA, "makehuman", "makehuman_head_default_rig.glb")


def check(ok, what):
    if not ok:
        raise AssertionError(what)
    print("ok:", what, flush=True)


def install_addon():
    """Installs the zip into this test's user folder (BLENDER_USER_SCRIPTS) and enables it."""
    user = bpy.utils.user_resource('SCRIPTS')
    check(os.path.realpath(user).startswith(os.path.realpath(WORK)),
          "Blender's user scripts folder is the test's (%s)" % user)
    shutil.rmtree(os.path.join(user, "addons", "romface_blender"), ignore_errors=True)
    check("romface" not in sys.modules, "no romface module was imported before the add-on")
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="romface_blender")
    import romface_blender
    check(romface_blender.engine.romface.__name__ == "romface_blender.romface",
          "the add-on runs the module bundled in its zip")
    return romface_blender


def import_head():
    """The bundled MakeHuman head through Blender's glTF importer: its armature, made active."""
    bpy.ops.import_scene.gltf(filepath=MODEL)
    armature = [o for o in bpy.context.scene.objects if o.type == 'ARMATURE'][-1]
    bpy.context.view_layer.objects.active = armature
    armature.select_set(True)
    return armature


def bake(method, out):
    """`romface bake` of the jaw take onto the head (the reference)."""
    subprocess.run([CLI, "bake", JAW, "--profile", PROFILE, "--mapping", MAPPING, "--model", MODEL,
                    "--method", method, "-o", out], check=True, stdout=subprocess.DEVNULL)
    return out


def angles(a, b):
    """Rotation angles (radians) between quaternions a and b (... x 4, any sign, any order of
    components as long as both share it), accurate at small angles (not acos of a dot)."""
    a = numpy.asarray(a, dtype=numpy.float64)
    b = numpy.asarray(b, dtype=numpy.float64)
    a = a / numpy.linalg.norm(a, axis=-1, keepdims=True)
    b = b / numpy.linalg.norm(b, axis=-1, keepdims=True)
    b = b * numpy.where(numpy.sum(a * b, axis=-1, keepdims=True) < 0.0, -1.0, 1.0)
    return 4.0 * numpy.arctan2(numpy.linalg.norm(a - b, axis=-1), numpy.linalg.norm(a + b, axis=-1))


def glb_channels(path):
    """{(node name, path): (times, values)} of the GLB's first animation, and {name: node}."""
    with open(path, "rb") as f:
        data = f.read()
    length = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + length])
    binary = data[20 + length + 8:]
    def accessor(i):
        a = doc["accessors"][i]
        view = doc["bufferViews"][a["bufferView"]]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a["type"]]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        values = struct.unpack_from("<%df" % (a["count"] * width), binary, start)
        return [values[k * width:(k + 1) * width] for k in range(a["count"])]
    anim = doc["animations"][0]
    out = {}
    for ch in anim["channels"]:
        s = anim["samplers"][ch["sampler"]]
        node = doc["nodes"][ch["target"]["node"]]["name"]
        out[(node, ch["target"]["path"])] = ([t[0] for t in accessor(s["input"])],
                                             accessor(s["output"]))
    return out, {n.get("name"): n for n in doc["nodes"]}
