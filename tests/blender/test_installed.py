"""Headless Blender on the installed package (`cmake --install`, then moved: the package tests'
fixture): Blender finds the add-on in the install's add-ons folder (<prefix>/share/blender/scripts,
given as BLENDER_USER_SCRIPTS: Debian's Blender has its system folder fixed) and the module in its
Python package folder (PYTHONPATH=<prefix>/lib/python3/dist-packages), as on a /usr install; the
add-on enables and bakes the jaw take."""
import os
import sys

import addon_utils
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test as bt  # noqa: E402

prefix = os.environ["ROMFACE_INSTALL_PREFIX"]
addon_utils.enable("romface_blender", default_set=True, handle_error=None)
import romface_blender  # noqa: E402

bt.check(os.path.realpath(romface_blender.__file__).startswith(os.path.realpath(prefix)),
         "the add-on is the installed one: %s" % romface_blender.__file__)
module = romface_blender.engine.romface
bt.check(module.__name__ == "romface" and os.path.realpath(module.__file__).startswith(
    os.path.realpath(os.path.join(prefix, "lib", "python3", "dist-packages"))),
    "it runs the installed module: %s" % module.__file__)
armature = bt.import_head()
result = bpy.ops.romface.import_take(filepath=bt.JAW, profile=bt.PROFILE, mapping=bt.MAPPING,
                                     model=bt.MODEL, method="rom")
action = armature.animation_data.action
keys = {len(fc.keyframe_points) for fc in action.fcurves}
bt.check(result == {'FINISHED'} and keys == {1590},
         "import_take baked %d curves of 1590 keys" % len(action.fcurves))
print("test_installed: passed", flush=True)
