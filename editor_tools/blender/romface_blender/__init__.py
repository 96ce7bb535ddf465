"""romface for Blender: bakes face mocap (TRC, C3D, .take) onto an armature through romface's
runtime, and previews and records a live NatNet stream. docs/blender.md is the manual."""

bl_info = {
    "name": "romface face mocap",
    "author": "romface",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > Face mocap (romface); View3D > Sidebar > romface",
    "description": "Bake optical face mocap onto bone-based faces by ROM matching, or preview "
                   "a live NatNet stream",
    "category": "Animation",
}


def _restore_numpy_bool():
    """Blender 3.4's glTF importer uses numpy.bool, which NumPy 1.24 (Debian 12's) removed
    (KhronosGroup/glTF-Blender-IO#1844, fixed in Blender 3.5): every skinned glTF then fails to
    import. On such a Blender the alias is put back, as it was (the builtin bool)."""
    import numpy
    import bpy
    if bpy.app.version >= (3, 5, 0) or "bool" in numpy.__dict__:
        return False
    numpy.bool = bool
    print("romface: restored numpy.bool (removed in NumPy %s) for Blender %s's glTF importer "
          "(KhronosGroup/glTF-Blender-IO#1844)" % (numpy.__version__, bpy.app.version_string))
    return True


if "ui" in locals():  # Blender's "Reload Scripts": the submodules again, in their order
    import importlib
    for _m in (retarget, keys, engine, ui):  # noqa: F821
        importlib.reload(_m)
else:
    from . import retarget, keys, engine, ui  # noqa: F401


def register():
    _restore_numpy_bool()
    ui.register()


def unregister():
    ui.unregister()
