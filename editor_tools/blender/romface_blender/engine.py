"""What the operators do, without the UI: load, bind, solve, bake; one live session."""
import os
import time

import numpy

from . import keys, retarget

try:  # the module bundled in the add-on's zip, else an installed one
    from . import romface
except ImportError:
    import romface


class Refusal(Exception):
    """Shown to the user as an error report: the runtime's or the binding's message."""


def _call(what, fn, *args, **kw):
    try:
        return fn(*args, **kw)
    except romface.Error as e:
        raise Refusal(e.message) from e
    except retarget.BindError as e:
        raise Refusal(str(e)) from e
    except (OSError, ValueError, TypeError) as e:
        raise Refusal("%s: %s" % (what, e)) from e


def _need(path, what):
    if not path:
        raise Refusal("no %s file given (the romface panel's %s, or the operator's %s=)"
                      % (what, what, what))
    path = os.path.abspath(os.path.expanduser(path))
    return path


class Character:
    """A profile and mapping bound to one armature: the rig, the binding and a solver."""

    def __init__(self, armature, profile, mapping, model="", method="default"):
        if armature is None or armature.type != 'ARMATURE':
            raise Refusal("select the character's armature first (the active object is %s)"
                          % ("none" if armature is None else "\"%s\", a %s" % (armature.name,
                                                                                armature.type.lower())))
        profile = _need(profile, "profile")
        mapping = _need(mapping, "mapping")
        self.profile = _call(profile, romface.Profile, profile)
        self.mapping = _call(mapping, romface.Mapping, mapping)
        if model:
            self.rig = _call(model, romface.Rig.from_model, self.profile, self.mapping,
                             _need(model, "model"))
        else:
            names, parents, rest = retarget.armature_skeleton(armature)
            self.rig = _call(armature.name, romface.Rig, self.profile, self.mapping, names,
                             parents, rest)
        self.binding = _call(armature.name, retarget.bind, self.rig, armature)
        self.armature = armature
        self.method = method
        self.solver = _call("method", romface.Solver, self.rig, method=method)

    def status_summary(self, status):
        """{"clamped": [(bone, frames)], "constrained": [...]} over frames x bones status."""
        status = numpy.asarray(status).reshape(-1, len(self.rig.bone_names))
        out = {}
        for key, bit in (("clamped", romface.BONE_CLAMPED), ("constrained", romface.BONE_CONSTRAINED)):
            counts = numpy.count_nonzero(status & bit, axis=0)
            out[key] = [(self.rig.bone_names[b], int(counts[b])) for b in numpy.argsort(-counts, kind="stable")
                        if counts[b] > 0]
        return out


def import_take(scene, armature, filepath, profile, mapping, model="", method="default",
                start=None, progress=None):
    """Bakes the take onto the armature: one Action, a key per take frame on whole scene frames
    from `start` (default: the scene's start), the scene's rate made the take's. Returns a
    summary dict. Raises Refusal with the message to report."""
    character = Character(armature, profile, mapping, model, method)
    path = _need(filepath, "take")
    take = _call(path, romface.load_take, path)
    if len(take.times) == 0:
        raise Refusal("%s: the take has no frames" % path)
    cleaned = _call(path, romface.clean, take, character.profile)
    positions = cleaned.positions_for(character.rig.marker_names)
    lacking = [n for n in character.rig.marker_names if n not in take.names]
    if len(lacking) == len(character.rig.marker_names):
        raise Refusal("%s: the take has none of the profile's markers (e.g. \"%s\")"
                      % (path, lacking[0]))
    started = time.perf_counter()
    frames = len(take.times)
    chunk = max(1, frames // 20)
    poses, status = [], []
    # As `romface bake` solves: at the take's times from 0, rotations normalised as its keys.
    times = cleaned.times - cleaned.times[0]
    for at in range(0, frames, chunk):  # in chunks for the progress bar: the same solver state
        p, s = _call(path, character.solver.solve, positions[at:at + chunk],
                     times[at:at + chunk], cleaned=True, status=True, normalize=True)
        poses.append(p)
        status.append(s)
        if progress:
            progress(0.8 * min(frames, at + chunk) / frames)
    poses = numpy.concatenate(poses)
    status = numpy.concatenate(status)
    solved = time.perf_counter() - started
    if start is None:
        start = scene.frame_start
    keys.set_scene_rate(scene, take.rate)
    frame_numbers = keys.scene_frames(take.times, take.rate, start)
    name = os.path.splitext(os.path.basename(path))[0]
    action = keys.write_action(armature, character.binding, poses, frame_numbers, name,
                               (lambda i, n: progress(0.8 + 0.2 * i / n)) if progress else None)
    scene.frame_start = int(frame_numbers[0])
    scene.frame_end = int(frame_numbers[-1])
    summary = character.status_summary(status)
    summary.update(action=action.name, frames=frames, bones=len(character.binding.names),
                   rate=take.rate, lacking=lacking, solve_seconds=solved,
                   method=method, take=path)
    return summary


class LiveSession:
    """One live preview: a NatNet client polled from Blender's timer, each new frame solved and
    posed; what is recorded becomes an Action when recording stops."""

    def __init__(self, armature, profile, mapping, model, method, server, marker_set):
        self.character = Character(armature, profile, mapping, model, method)
        # Frames in the profile's units (NatNet streams metres).
        self.client = _call("NatNet " + server, romface.NatNetClient, server, marker_set,
                            units=self.character.profile.units)
        self.client.set_marker_order(self.character.rig.marker_names)
        self.frames = 0
        self.polls = 0
        self.last_status = None
        self.recording = False
        self.recorded = []  # (frame number, time, the keyed bones' transforms)

    @property
    def state(self):
        return self.client.state

    @property
    def message(self):
        return self.client.message

    def step(self):
        """Polls once: every frame that came since is solved in order (the solver sees the whole
        stream, and a recording keeps every frame), the newest one posed. Returns how many came."""
        self.polls += 1
        frames = self.client.poll_all()
        if not frames:
            if self.client.state == "failed":
                raise Refusal("NatNet: " + (self.client.message or "the client failed"))
            return 0
        solver = self.character.solver
        for frame in frames:
            pose = _call("NatNet frame", solver.solve_frame, frame.positions, frame.time)
            if self.recording:  # the keyed bones only: an hour at 120 Hz of 19 bones is 330 MB
                self.recorded.append((frame.frame_number, frame.time,
                                      retarget.keyed_only(self.character.binding, pose)))
        self.last_status = numpy.array(solver.bone_status)
        keys.pose_now(self.character.armature, self.character.binding, pose)
        self.frames += len(frames)
        return len(frames)

    def record(self, on, scene, name="romface live"):
        """Starts recording, or stops it and bakes what was recorded into an Action (returned;
        None when nothing was)."""
        if on:
            self.recorded = []
            self.recording = True
            return None
        self.recording = False
        if not self.recorded:
            return None
        numbers = numpy.array([n for n, _, _ in self.recorded], dtype=numpy.float64)
        times = numpy.array([t for _, t, _ in self.recorded])
        poses = numpy.stack([p for _, _, p in self.recorded])
        if numpy.any(numpy.diff(numbers) <= 0):  # the source restarted (a looped take)
            numbers = numpy.arange(len(numbers), dtype=numpy.float64)
        rate = self.client.rate
        if not rate and numbers[-1] > numbers[0] and times[-1] > times[0]:
            rate = (numbers[-1] - numbers[0]) / (times[-1] - times[0])  # the server's clock
        rate = rate or 60.0
        keys.set_scene_rate(scene, rate)
        # The source's frame numbers place the keys (a dropped frame leaves a gap, no key).
        frames = scene.frame_start + (numbers - numbers[0])
        action = keys.write_action(self.character.armature, self.character.binding, poses,
                                   frames, name, keyed=True)
        scene.frame_end = int(frames[-1])
        self.recorded = []
        return action

    def close(self):
        self.client.close()
