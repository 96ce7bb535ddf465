"""Blender's UI under Xvfb (a modal operator needs its event loop; started with
--enable-event-simulate): the add-on from its zip, the bundled head, `romface stream
--natnet-server` replaying the jaw take; the live preview (romface.live, a modal operator on a
timer) drives the armature for 60 frames, each pose the runtime's for that frame, and what was
recorded becomes an Action. Then the panel's screenshot (panel.png in the test's folder;
docs/images/blender_panel.png is one). The script's checks run in timers; it exits with os._exit
(1 on a failed check)."""
import os
import subprocess
import sys
import time
import traceback

import bpy
import numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_test as bt  # noqa: E402

FRAMES = 60
START = 330  # the take's row the server starts at: 5.5 s, the jaw opening (open by row 350)
state = {"server": None, "started": None, "phase": "start"}


def finish(code):
    server = state["server"]
    if server is not None and server.poll() is None:
        server.terminate()
        server.wait(5)
    print("test_live: %s" % ("passed" if code == 0 else "FAILED"), flush=True)
    sys.stdout.flush()
    os._exit(code)


def guarded(fn):
    def run():
        try:
            return fn()
        except Exception:
            traceback.print_exc()
            finish(1)
    return run


def view3d():
    win = bpy.context.window_manager.windows[0]
    area = [a for a in win.screen.areas if a.type == 'VIEW_3D'][0]
    region = [r for r in area.regions if r.type == 'WINDOW'][0]
    return win, area, region


def start_server():
    server = subprocess.Popen(
        [bt.CLI, "stream", bt.JAW, "--natnet-server", "--command-port", "0", "--data-port", "0",
         "--start", str(START), "--frames", "120", "--marker-set", "Face"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    state["server"] = server
    port = None
    deadline = time.time() + 10
    while time.time() < deadline:
        line = server.stdout.readline()
        if "command port " in line:
            port = int(line.split("command port ")[1].split(",")[0])
        if "waiting for a NatNet client" in line:
            break
    bt.check(port, "romface stream --natnet-server serves on port %s" % port)
    return port


@guarded
def begin():
    for name in ("Cube", "Light", "Camera"):  # the default scene's
        if name in bpy.data.objects:
            bpy.data.objects.remove(bpy.data.objects[name])
    addon = bt.install_addon()
    armature = bt.import_head()
    bpy.ops.object.mode_set(mode='POSE')
    s = bpy.context.scene.romface
    s.profile, s.mapping, s.model, s.method = bt.PROFILE, bt.MAPPING, bt.MODEL, "rom"
    s.server = "127.0.0.1:%d" % start_server()
    s.marker_set = "Face"
    win, area, region = view3d()
    with bpy.context.temp_override(window=win, area=area, region=region):
        result = bpy.ops.romface.live()
    bt.check(result == {'RUNNING_MODAL'}, "the live preview runs (%s)" % result)
    s.record = True
    state["addon"], state["armature"] = addon, armature
    state["started"] = time.time()
    state["poses"] = []
    bpy.app.timers.register(watch, first_interval=0.05)
    return None


@guarded
def watch():
    addon, armature = state["addon"], state["armature"]
    s = bpy.context.scene.romface
    session = addon.ui._live["session"]
    if time.time() - state["started"] > 60:
        raise AssertionError("no %d frames within 60 s: state %s, %d frames in %d polls, %s" % (
            FRAMES, s.live_state, s.live_frames, session.polls if session else -1,
            session.message if session else "stopped") + " %s" % (session.client.counters if session else ""))
    if session is None:
        raise AssertionError("the live preview stopped by itself")
    jaw = armature.pose.bones["jaw"]
    state["poses"].append((session.frames, tuple(jaw.rotation_quaternion)))
    if session.recorded and "first" not in state:
        state["first"] = session.recorded[0][0]
    if session.frames < FRAMES:
        return 0.02
    bt.check(s.live_state == "streaming", "the panel shows the connection: %s" % s.live_state)
    bt.check(len(session.recorded) >= FRAMES, "%d frames recorded" % len(session.recorded))
    s.record = False  # the modal operator bakes them at its next tick
    bpy.app.timers.register(after_record, first_interval=0.2)
    return None


@guarded
def after_record():
    armature = state["armature"]
    s = bpy.context.scene.romface
    action = armature.animation_data.action if armature.animation_data else None
    bt.check(action is not None and action.name == s.last_action,
             "recording stopped: Action %s" % (action.name if action else None))
    fc = action.fcurves.find('pose.bones["jaw"].rotation_quaternion', index=0)
    n = len(fc.keyframe_points)
    bt.check(n >= FRAMES, "the recorded Action has %d jaw keys" % n)
    frames = [k.co[0] for k in fc.keyframe_points]
    bt.check(frames == [float(bpy.context.scene.frame_start + i) for i in range(n)],
             "one key per received frame, on consecutive scene frames")
    bt.check(state.get("first") == START, "recorded from the server's first frame (%s)" % state.get("first"))
    # The recorded poses are the runtime's for those take frames: the same take solved offline
    # frame by frame, as the live solver saw it (raw frames, in order from the server's first).
    import romface_blender
    rf = romface_blender.engine.romface
    rig = rf.Rig.from_model(rf.Profile(bt.PROFILE), rf.Mapping(bt.MAPPING), bt.MODEL)
    take = rf.load_take(bt.JAW)
    offline = rf.Solver(rig, method="rom").solve(
        take.positions_for(rig.marker_names)[START:START + n], take.times[START:START + n])
    session = romface_blender.ui._live["session"]
    binding = session.character.binding
    loc, quat, _ = romface_blender.retarget.decompose(binding.basis(offline))
    jaw = binding.names.index("jaw")
    recorded = numpy.array([[action.fcurves.find('pose.bones["jaw"].rotation_quaternion', index=k)
                             .keyframe_points[i].co[1] for k in range(4)] for i in range(n)])
    worst = float(numpy.max(bt.angles(recorded, quat[:, jaw])))
    widest = float(numpy.max(bt.angles(quat[:, jaw], [1.0, 0.0, 0.0, 0.0])))
    bt.check(worst < 1e-3, "the recorded jaw is the offline solve of the same %d frames within "
             "1e-3 rad (%.2g; the jaw moves up to %.3f rad)" % (n, worst, widest))
    seen = numpy.array(sorted({q for _, q in state["poses"]}))
    spread = float(numpy.max(bt.angles(seen, seen[:1]))) if len(seen) else 0.0
    bt.check(len(seen) >= 3 and spread > 0.05, "the armature moved while previewing (%d distinct "
             "jaw poses seen, %.3f rad apart)" % (len(seen), spread))
    bpy.app.timers.register(screenshot, first_interval=0.1)
    return None


@guarded
def screenshot():
    """The panel in its sidebar tab (Ctrl+wheel over the sidebar cycles its tabs to it)."""
    bpy.ops.object.mode_set(mode='OBJECT')  # its sidebar tabs: Item, Tool, View, romface
    win, area, region = view3d()
    space = area.spaces[0]
    space.show_region_ui = True
    space.overlay.show_bones = False
    space.overlay.show_floor = False
    space.overlay.show_axis_x = space.overlay.show_axis_y = False
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.view3d.view_axis(type='FRONT')
        bpy.ops.view3d.view_all()
    ui = [r for r in area.regions if r.type == 'UI'][0]
    x, y = ui.x + 2, ui.y + ui.height // 2  # the sidebar made wider by dragging its edge
    win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    win.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
    win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x - 90, y=y)
    win.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x - 90, y=y)
    bpy.app.timers.register(open_tab, first_interval=0.3)
    return None


@guarded
def open_tab():
    win, area, region = view3d()
    ui = [r for r in area.regions if r.type == 'UI'][0]
    # The sidebar's tabs run down its right edge: the fourth is romface.
    x, y = ui.x + ui.width - 10, ui.y + ui.height - 175
    win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    win.event_simulate(type='LEFTMOUSE', value='PRESS', x=x, y=y)
    win.event_simulate(type='LEFTMOUSE', value='RELEASE', x=x, y=y)
    bpy.app.timers.register(save_screenshot, first_interval=0.5)
    return None


@guarded
def save_screenshot():
    win, area, region = view3d()
    path = os.path.join(bt.WORK, "panel.png")
    if os.path.exists(path):
        os.remove(path)
    with bpy.context.temp_override(window=win, area=area):
        bpy.ops.screen.screenshot_area(filepath=path)
    bt.check(os.path.getsize(path) > 10000, "the panel's screenshot: %s" % path)
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.romface.live_stop()
    finish(0)


bpy.context.preferences.view.show_splash = False
bpy.app.timers.register(begin, first_interval=0.5)
