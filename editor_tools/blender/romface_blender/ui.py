"""The add-on's Blender side: settings, operators, the sidebar panel and the import menu."""
import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty, PointerProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import engine

METHODS = [
    ("default", "Mapping's", "Each bone's method in the mapping"),
    ("rom", "ROM", "ROM matching per bone (the thesis' method, corrected)"),
    ("solve", "Solve", "All bones fitted together to the markers on the character's skin"),
    ("rom_thesis", "ROM (thesis)", "The thesis' ROM matching as published"),
    ("displacement", "Displacement", "Marker displacement scaled to the bone's range"),
    ("direct", "Direct", "Marker displacement as the bone's"),
]

_live = {"session": None, "timer": None}  # the one live session (Blender has one UI thread)


def _issues(summary, key, at_most=6):
    rows = summary.get(key, [])
    text = ", ".join("%s (%d)" % row for row in rows[:at_most])
    return text + (" and %d more" % (len(rows) - at_most) if len(rows) > at_most else "")


FILES = {  # the panel's file settings, which the import operator's arguments default to
    "profile": ("Profile", "Performance profile (romface profile's .json)"),
    "mapping": ("Mapping", "Mapping (.json): which marker drives which bone"),
    "model": ("Model", "The glTF the armature was imported from: the mapping's bone axes are its "
                       "nodes'. Empty: the armature's own bones"),
}


def _file(prop, operator=False):
    name, description = FILES[prop]
    return StringProperty(name=name, subtype='FILE_PATH',
                          description="Empty: the romface panel's. " + description if operator
                          else description)


class RomfaceSettings(bpy.types.PropertyGroup):
    profile: _file("profile")
    mapping: _file("mapping")
    model: _file("model")
    method: EnumProperty(name="Method", items=METHODS, default="default")
    server: StringProperty(name="Server", default="127.0.0.1",
                           description="NatNet server (Motive's machine), HOST or HOST:PORT")
    marker_set: StringProperty(name="Marker set", default="",
                               description="Motive's marker set of the face; empty: the only one")
    record: BoolProperty(name="Record", default=False,
                         description="Record the live preview; an Action when it stops")
    live_state: StringProperty(name="State", default="stopped")
    live_frames: IntProperty(name="Frames", default=0)
    last_action: StringProperty(name="Action")
    last_clamped: StringProperty(name="Clamped")
    last_constrained: StringProperty(name="Constrained")


def _settings(context):
    return context.scene.romface


class ROMFACE_OT_import_take(bpy.types.Operator, ImportHelper):
    """Bake a face mocap take onto the active armature through romface (one Action)"""
    bl_idname = "romface.import_take"
    bl_label = "Import Face Mocap"
    bl_options = {'REGISTER', 'UNDO'}

    filter_glob: StringProperty(default="*.trc;*.c3d;*.take", options={'HIDDEN'})
    profile: _file("profile", operator=True)
    mapping: _file("mapping", operator=True)
    model: _file("model", operator=True)
    method: EnumProperty(name="Method", items=[("PANEL", "Panel's", "The romface panel's")] + METHODS,
                         default="PANEL")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == 'ARMATURE'

    def execute(self, context):
        s = _settings(context)
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        try:
            summary = engine.import_take(
                context.scene, context.active_object, self.filepath, self.profile or s.profile,
                self.mapping or s.mapping, self.model or s.model, s.method if self.method == "PANEL" else self.method,
                progress=lambda f: wm.progress_update(int(1000 * f)))
        except engine.Refusal as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        s.last_action = summary["action"]
        s.last_clamped = _issues(summary, "clamped")
        s.last_constrained = _issues(summary, "constrained")
        self.report({'INFO'}, "romface: %d frames at %g Hz, %d bones keyed into \"%s\"%s" % (
            summary["frames"], summary["rate"], summary["bones"], summary["action"],
            "; the take lacks %d of the profile's markers" % len(summary["lacking"])
            if summary["lacking"] else ""))
        return {'FINISHED'}


def _stop_live(context, report=None):
    session, timer = _live["session"], _live["timer"]
    _live["session"] = _live["timer"] = None
    s = _settings(context)
    action = None
    if session is not None:
        action = session.record(False, context.scene) if session.recording else None
        session.close()
    if timer is not None:
        context.window_manager.event_timer_remove(timer)
    s.live_state = "stopped"
    s.record = False
    if action is not None:
        s.last_action = action.name
        if report:
            report({'INFO'}, "romface: recorded \"%s\"" % action.name)
    return action


class ROMFACE_OT_live(bpy.types.Operator):
    """Preview a live NatNet stream on the active armature (stop it in the romface panel)"""
    bl_idname = "romface.live"
    bl_label = "Start Live Preview"

    interval: bpy.props.FloatProperty(name="Interval", default=1.0 / 120.0, min=0.001,
                                      description="Seconds between polls of the stream")

    @classmethod
    def poll(cls, context):
        return _live["session"] is None and context.active_object is not None \
            and context.active_object.type == 'ARMATURE'

    def execute(self, context):
        s = _settings(context)
        try:
            session = engine.LiveSession(context.active_object, s.profile, s.mapping, s.model,
                                         s.method, s.server, s.marker_set)
        except engine.Refusal as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        _live["session"] = session
        _live["timer"] = context.window_manager.event_timer_add(self.interval, window=context.window)
        context.window_manager.modal_handler_add(self)
        s.live_state = session.state
        s.live_frames = 0
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        session = _live["session"]
        if session is None:  # stopped from the panel
            return {'FINISHED'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        s = _settings(context)
        try:
            if s.record != session.recording:
                action = session.record(s.record, context.scene)
                if action is not None:
                    s.last_action = action.name
                    self.report({'INFO'}, "romface: recorded \"%s\"" % action.name)
            moved = session.step()
        except engine.Refusal as e:
            self.report({'ERROR'}, str(e))
            _stop_live(context)
            return {'CANCELLED'}
        s.live_state = session.state
        if moved:
            s.live_frames = session.frames
            summary = session.character.status_summary(session.last_status)
            s.last_clamped = _issues(summary, "clamped")
            s.last_constrained = _issues(summary, "constrained")
            if context.area:
                context.area.tag_redraw()
        return {'PASS_THROUGH'}


class ROMFACE_OT_live_stop(bpy.types.Operator):
    """Stop the live preview (and bake what was recorded)"""
    bl_idname = "romface.live_stop"
    bl_label = "Stop Live Preview"

    @classmethod
    def poll(cls, context):
        return _live["session"] is not None

    def execute(self, context):
        _stop_live(context, self.report)
        return {'FINISHED'}


class ROMFACE_PT_panel(bpy.types.Panel):
    bl_label = "romface"
    bl_idname = "ROMFACE_PT_panel"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "romface"

    def draw(self, context):
        s = _settings(context)
        layout = self.layout
        col = layout.column(align=True)
        for prop in ("profile", "mapping", "model"):
            col.label(text=s.bl_rna.properties[prop].name)
            col.prop(s, prop, text="")
        col.label(text="Method")
        col.prop(s, "method", text="")
        layout.operator(ROMFACE_OT_import_take.bl_idname, icon='IMPORT')
        box = layout.box()
        box.label(text="Live (NatNet)", icon='REC' if s.record else 'PLAY')
        col = box.column(align=True)
        for prop in ("server", "marker_set"):
            col.label(text=s.bl_rna.properties[prop].name)
            col.prop(s, prop, text="")
        row = box.row(align=True)
        if _live["session"] is None:
            row.operator(ROMFACE_OT_live.bl_idname, text="Start", icon='PLAY')
        else:
            row.operator(ROMFACE_OT_live_stop.bl_idname, text="Stop", icon='PAUSE')
        row.prop(s, "record", text="Record", toggle=True, icon='REC')
        box.label(text="%s, %d frames" % (s.live_state.replace("_", " "), s.live_frames),
                  icon='CHECKMARK' if s.live_state == "streaming" else 'INFO')
        box = layout.box()
        box.label(text="Last solve", icon='BONE_DATA')
        if s.last_action:
            box.label(text=s.last_action, icon='ACTION')
        for title, text in (("Clamped", s.last_clamped), ("Constrained", s.last_constrained)):
            box.label(text="%s:%s" % (title, "" if text else " none"))
            for bone in text.split(", ") if text else []:
                box.label(text="    " + bone)


def _menu_import(self, context):
    self.layout.operator(ROMFACE_OT_import_take.bl_idname,
                         text="Face Mocap via romface (.trc/.c3d/.take)")


_classes = (RomfaceSettings, ROMFACE_OT_import_take, ROMFACE_OT_live, ROMFACE_OT_live_stop,
            ROMFACE_PT_panel)


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.romface = PointerProperty(type=RomfaceSettings)
    bpy.types.TOPBAR_MT_file_import.append(_menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu_import)
    del bpy.types.Scene.romface
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
