"""The romface Python module (editor_tools/python, docs/python.md) on the bundled sample data.

Run by CTest with PYTHONPATH=<build>/python and ROMFACE_SAMPLE_DATA=samples/data.
"""
import json
import os
import re
import struct
import subprocess
import threading
import time
import warnings

import numpy
import pytest

import romface

DATA = os.environ.get("ROMFACE_SAMPLE_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "samples", "data"))
JAW = os.path.join(DATA, "animface", "AnimFace_JawMoCap.trc")
JAW_TAKE = os.path.join(DATA, "animface", "AnimFace_JawMoCap.take")
BROWS = os.path.join(DATA, "animface", "AnimFace_EyebrowsMoCap.trc")
PROFILE = os.path.join(DATA, "animface.profile.json")
MAPPING = os.path.join(DATA, "animface-makehuman.mapping.json")
MODEL = os.path.join(DATA, "makehuman", "makehuman_head_default_rig.glb")


@pytest.fixture(scope="module")
def take():
    return romface.load_take(JAW)


@pytest.fixture(scope="module")
def rig():
    return romface.Rig.from_model(romface.Profile(PROFILE), romface.Mapping(MAPPING), MODEL)


def test_load_take_reads_names_rate_times_and_float32_positions(take):
    assert len(take.names) == 41 and take.names[0] == "ForeHead_M"
    assert take.rate == 60.0
    assert take.times.dtype == numpy.float64 and take.times.shape == (1590,)
    assert numpy.all(numpy.diff(take.times) > 0)
    assert take.positions.dtype == numpy.float32 and take.positions.shape == (1590, 41, 3)
    assert numpy.isfinite(take.positions).all()


def test_positions_for_reorders_and_fills_nan_for_unknown_names(take):
    picked = take.positions_for(["Chin", "no such marker", "ForeHead_M"])
    assert picked.shape == (1590, 3, 3)
    assert numpy.array_equal(picked[:, 0], take.positions[:, take.names.index("Chin")])
    assert numpy.isnan(picked[:, 1]).all()
    assert numpy.array_equal(picked[:, 2], take.positions[:, 0])


def test_a_missing_take_raises_romface_error_naming_the_file(tmp_path):
    missing = str(tmp_path / "gone.trc")
    with pytest.raises(romface.Error) as caught:
        romface.load_take(missing)
    assert caught.value.code == 0
    assert caught.value.path == missing
    assert "gone.trc" in caught.value.message and "cannot open" in caught.value.message


def test_a_bad_mapping_raises_the_runtimes_code_and_json_path(tmp_path):
    bad = tmp_path / "bad.mapping.json"
    bad.write_text('{"format": "romface.mapping", "version": 1, "bones": [{"bone": 3}]}')
    with pytest.raises(romface.Error) as caught:
        romface.Mapping(str(bad))
    assert caught.value.code != 0
    assert caught.value.path.startswith("bones[0]")
    assert "bad.mapping.json" in caught.value.message


def test_rig_from_model_names_the_skin_bones_and_the_profile_markers(rig):
    assert len(rig.bone_names) == 63 and "jaw" in rig.bone_names
    assert rig.marker_names == romface.Profile(PROFILE).marker_names


def test_solve_gives_frames_by_bones_by_10_finite_unit_quaternions(take, rig):
    solver = romface.Solver(rig, method="rom")
    poses = solver.solve(take.positions_for(rig.marker_names), take.times)
    assert poses.dtype == numpy.float32 and poses.shape == (1590, 63, 10)
    assert numpy.isfinite(poses).all()
    assert numpy.allclose(numpy.linalg.norm(poses[:, :, 3:7], axis=2), 1.0, atol=1e-5)
    jaw = rig.bone_names.index("jaw")
    assert numpy.ptp(poses[:, jaw, 3:7], axis=0).max() > 0.05  # the jaw opens
    info = solver.frame_info
    assert info["stabilised"] and info["missing_markers"] == 0


def test_solve_equals_solve_frame_one_frame_at_a_time_to_the_bit(take, rig):
    positions = take.positions_for(rig.marker_names)[:200]
    batch = romface.Solver(rig, method="solve").solve(positions, take.times[:200])
    live = romface.Solver(rig, method="solve")
    frames = numpy.stack([live.solve_frame(positions[f], float(take.times[f])) for f in range(200)])
    assert numpy.array_equal(batch, frames)
    assert live.frame_info["fit_iterations"] > 0


def test_solve_refuses_wrong_dtypes_and_shapes_naming_the_argument(take, rig):
    solver = romface.Solver(rig)
    positions = take.positions_for(rig.marker_names)
    with pytest.raises(TypeError, match="positions must be float32"):
        solver.solve(positions.astype(numpy.float64), take.times)
    with pytest.raises(TypeError, match="positions must be a numpy array"):
        solver.solve(positions.tolist(), take.times)
    with pytest.raises(ValueError, match="rig's 41 markers"):
        solver.solve(numpy.ascontiguousarray(positions[:, :5]), take.times)
    with pytest.raises(ValueError, match="C-contiguous"):
        solver.solve(positions[::2], take.times[::2])
    with pytest.raises(ValueError, match="one entry per frame"):
        solver.solve(positions, take.times[:10])
    with pytest.raises(ValueError, match="none of the runtime's methods"):
        romface.Solver(rig, method="magic")


def test_arrays_are_shared_not_copied(take, rig):
    # A take's arrays are made once: every access is the same buffer (no copy per access).
    assert take.positions is take.positions and take.times is take.times
    assert numpy.shares_memory(take.positions, take.positions)
    # The solve reads its input in place: what it cannot read in place (another dtype, a strided
    # view) is refused above rather than copied behind the caller's back; the poses are one array
    # the runtime wrote into, owning its memory.
    positions = take.positions_for(rig.marker_names)
    poses = romface.Solver(rig).solve(positions, take.times)
    assert poses.flags.owndata and poses.flags.c_contiguous and poses.dtype == numpy.float32
    assert not numpy.shares_memory(poses, positions)


def test_solve_releases_the_interpreter_lock(take, rig):
    positions = numpy.repeat(take.positions_for(rig.marker_names), 8, axis=0)
    times = numpy.arange(positions.shape[0], dtype=numpy.float64) / 60.0
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())

    solver = romface.Solver(rig, method="solve")
    counter = threading.Thread(target=count)
    counter.start()
    try:
        start = time.perf_counter()
        solver.solve(positions, times)  # about 0.25 s
        end = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    # Ticks well inside the solve: none if it held the lock (the counter then only runs between
    # Python bytecodes of this thread, before and after it).
    inside = [t for t in ticks if start + 0.02 < t < end - 0.02]
    assert end - start > 0.1
    assert len(inside) > 100


def test_save_take_writes_each_format_atomically_and_reads_back(take, tmp_path):
    baked = str(tmp_path / "jaw.take")
    romface.save_take(take, baked)
    again = romface.load_take(baked)
    assert again.names == take.names
    assert numpy.array_equal(again.positions, take.positions)  # .take stores float32
    trc = str(tmp_path / "jaw.trc")
    romface.save_take(take, trc)
    assert numpy.allclose(romface.load_take(trc).positions, take.positions, atol=1e-5, equal_nan=True)
    with pytest.raises(romface.Error) as caught:
        romface.save_take(take, str(tmp_path / "jaw.xyz"))
    assert "jaw.xyz" in caught.value.message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["jaw.take", "jaw.trc"]  # no temp left


def test_clean_equals_the_take_romface_bake_cleans_to_the_bit(take, rig, tmp_path):
    cleaned = romface.clean(take, romface.Profile(PROFILE))
    assert cleaned.cleaned and not take.cleaned
    assert cleaned.positions.shape == take.positions.shape
    assert not numpy.array_equal(cleaned.positions, take.positions)  # stabilised, filtered
    out = tmp_path / "jaw.glb"
    baked_take = tmp_path / "jaw_cleaned.take"
    subprocess.run(
        [os.environ["ROMFACE_CLI"], "bake", JAW, "--profile", PROFILE, "--mapping", MAPPING,
         "--model", MODEL, "-o", str(out), "--take-out", str(baked_take)],
        check=True, capture_output=True)
    by_bake = romface.load_take(str(baked_take))
    assert by_bake.names == cleaned.names
    assert numpy.array_equal(by_bake.positions, cleaned.positions, equal_nan=True)
    poses = romface.Solver(rig).solve(cleaned.positions_for(rig.marker_names), cleaned.times, cleaned=True)
    assert numpy.isfinite(poses).all()


def cli(*args, **kwargs):
    return subprocess.run([os.environ["ROMFACE_CLI"], *args], check=True, capture_output=True, **kwargs)


# ---- reading flags (load_take)

ODD_TRC = """PathFileType\t4\t(X/Y/Z)\todd.trc
DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits
100\t100\t3\t3\tmm
Frame#\tTime\tA:Chin\t\t\tA:Nose\t\t\tB:Ear\t\t
\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3

1\t0\t1\t2\t3\t0\t0\t0\t7\t8\t9
2\t0.004\t1\t2\t3\t4\t5\t6\t7\t8\t9
3\t0.008\t1\t2\t3\t4\t5\t6\t7\t8\t9
"""


@pytest.fixture
def odd(tmp_path):
    """A TRC whose Time column (250 Hz) disagrees with its DataRate (100 Hz), with two subjects
    (A:, B:) and one sample at (0, 0, 0); and the same take as C3D."""
    trc = tmp_path / "odd.trc"
    trc.write_text(ODD_TRC)
    c3d = str(tmp_path / "odd.c3d")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        romface.save_take(romface.load_take(str(trc)), c3d)
    return str(trc), c3d


def test_rate_from_takes_the_trc_rate_from_the_header_or_the_time_column(odd):
    trc, _ = odd
    with pytest.warns(UserWarning, match="DataRate is 100 Hz but the Time column steps"):
        assert romface.load_take(trc).rate == 100.0
    with pytest.warns(UserWarning, match="using the Time column, 250 Hz"):
        assert romface.load_take(trc, rate_from="time").rate == 250.0
    with pytest.warns(UserWarning):
        assert romface.load_take(trc, rate_from="header").rate == 100.0


def test_subject_keeps_one_c3d_subjects_points_without_the_prefix(odd):
    _, c3d = odd
    with pytest.warns(UserWarning, match="several subjects"):
        assert romface.load_take(c3d).names == ["A:Chin", "A:Nose", "B:Ear"]
    with pytest.warns(UserWarning, match="read as missing"):
        take = romface.load_take(c3d, subject="A")
    assert take.names == ["Chin", "Nose"]
    assert take.positions.shape == (3, 2, 3)
    with pytest.raises(romface.Error) as caught:
        romface.load_take(c3d, subject="Nobody")
    assert caught.value.path == c3d and 'subject "Nobody" is not in the file' in caught.value.message


def test_keep_origin_keeps_c3d_samples_at_the_origin_as_data(odd):
    _, c3d = odd
    with pytest.warns(UserWarning, match="read as missing"):
        assert numpy.isnan(romface.load_take(c3d, subject="A").positions[0, 1]).all()
    with pytest.warns(UserWarning, match="kept as data"):
        kept = romface.load_take(c3d, subject="A", keep_origin=True)
    assert numpy.array_equal(kept.positions[0, 1], [0, 0, 0])
    assert numpy.isfinite(kept.positions).all()


def test_reading_flags_for_another_format_warn_and_bad_ones_raise_naming_the_flag(odd):
    trc, c3d = odd
    with pytest.warns(UserWarning) as caught:
        romface.load_take(trc, subject="A", keep_origin=True)
    texts = [str(w.message) for w in caught]
    assert "subject is for C3D files; " + trc + " is TRC: ignored" in texts
    assert "keep_origin is for C3D files; " + trc + " is TRC: ignored" in texts
    with pytest.warns(UserWarning, match="rate_from is for TRC files; .* is C3D: ignored"):
        romface.load_take(c3d, rate_from="time", subject="A")
    with pytest.raises(ValueError, match='rate_from="frames": expected "header" or "time"'):
        romface.load_take(trc, rate_from="frames")
    with pytest.raises(ValueError, match='subject="": empty'):
        romface.load_take(c3d, subject="")
    with pytest.raises(TypeError):
        romface.load_take(c3d, subject=3)
    with pytest.raises(TypeError):
        romface.load_take(c3d, no_such_flag=True)


# ---- profile_from_takes, Profile.save, clean with an in-memory profile

README_FLAGS = dict(max_gap=10, stable=["NoseTop", "NoseHead", "Leye_Inside", "Reye_Inside"],
                    jaw=["Chin", "Chin_L2", "Chin_R2"], lower_lip=["Mouth_Down", "Mouth_DownL", "Mouth_DownR"],
                    rest_range="0:29", range="percentile:0.5")


def cli_flags(flags):
    """profile_from_takes's keywords as romface profile's flags."""
    out = []
    for key, value in flags.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            out.append(flag)
        elif isinstance(value, (list, tuple)) and key == "rest_range":
            out += [flag, "%d:%d" % tuple(value)]
        elif isinstance(value, (list, tuple)):
            out += [flag, ",".join(value)]
        else:
            out += [flag, str(value)]
    return out


@pytest.mark.parametrize("takes, flags", [
    ([JAW, BROWS], README_FLAGS),
    ([JAW], dict(no_filter=True, rest_frame=5)),
    ([BROWS, JAW], dict(cutoff=6.5, order=2, filter="butterworth", range="percentile:1",
                        minmax_markers=["Chin", "Leye_Up"], stable=["NoseTop", "NoseHead", "Leye_Inside"],
                        rest_range=(3, 9))),
    ([JAW], dict(jaw=["Chin", "Chin_L2", "Chin_R2"], lower_lip=["Mouth_Down"], jaw_method="thesis",
                 range="percentile:0.5", minmax_markers="none", max_gap=3)),
])
def test_profile_from_takes_saves_the_bytes_romface_profile_writes(tmp_path, takes, flags):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        profile = romface.profile_from_takes(takes, **flags)
    assert profile.path == ""
    assert profile.marker_names == romface.load_take(takes[0]).names
    mine = tmp_path / "mine.profile.json"
    profile.save(str(mine))
    assert profile.path == str(mine)
    theirs = tmp_path / "cli.profile.json"
    run = cli("profile", *takes, "-o", str(theirs), "-q", *cli_flags(flags), text=True)
    assert mine.read_bytes() == theirs.read_bytes()
    # The command's warnings are the module's.
    assert [str(w.message) for w in caught] == re.findall(r"^warning: (.*)$", run.stderr, re.M)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cli.profile.json", "mine.profile.json"]


def test_profile_from_takes_rebuilds_the_bundled_profile_byte_for_byte(tmp_path, monkeypatch):
    # samples/data/README.md's command, run from the repository's root as it was.
    monkeypatch.chdir(os.path.dirname(os.path.dirname(os.path.abspath(DATA))))
    takes = ["samples/data/animface/%s.trc" % n
             for n in ("AnimFace_JawMoCap", "AnimFace_EyebrowsMoCap", "AnimFace_CheeksMoCap", "AnimFace_NoseMoCap")]
    out = tmp_path / "animface.profile.json"
    romface.profile_from_takes(takes, **README_FLAGS).save(str(out))
    assert out.read_bytes() == open(PROFILE, "rb").read()


@pytest.mark.parametrize("flags, message", [
    (dict(max_gap=-1), "max_gap=-1: expected a whole number from 0 to 2147483647"),
    (dict(cutoff=-2.0), "cutoff=-2.0: expected a number of Hz"),
    (dict(cutoff=float("nan")), "cutoff=nan"),
    (dict(cutoff=5.0, no_filter=True), "no_filter and cutoff exclude each other"),
    (dict(no_filter=True, order=2), "order shapes the low-pass, and no_filter=True turns it off"),
    (dict(cutoff=0.0, filter="butterworth"), "filter shapes the low-pass, and cutoff=0 turns it off"),
    (dict(order=13), "order=13: expected a whole number from 1 to 12"),
    (dict(filter="gauss"), 'filter="gauss": expected one of "adaptive", "butterworth"'),
    (dict(stable=["NoseTop", "NoseHead"]), "stable needs at least 3 markers, 2 given"),
    (dict(stable=["NoseTop", "", "Chin"]), "stable: an empty marker name"),
    (dict(stable=["a", "b", "c"], stable_preset="facerobot"), "stable and stable_preset exclude each other"),
    (dict(stable_preset="vicon"), 'stable_preset="vicon": expected one of "facerobot"'),
    (dict(jaw=["Chin", "Chin_L2", "Chin_R2"]), "jaw needs lower_lip"),
    (dict(lower_lip=["Mouth_Down"]), "lower_lip needs jaw"),
    (dict(jaw=["Chin"], lower_lip=["Mouth_Down"]), "jaw needs at least 3 markers"),
    (dict(jaw_preset="facerobot", lower_lip=["Mouth_Down"]), "lower_lip and jaw_preset exclude each other"),
    (dict(jaw_method="hinge"), 'jaw_method="hinge": expected one of "rigid", "thesis"'),
    (dict(rest_frame=1, rest_range="0:5"), "rest_frame and rest_range exclude each other"),
    (dict(rest_frame=-1), "rest_frame=-1"),
    (dict(rest_range="9:2"), "rest_range=9:2: B is before A"),
    (dict(rest_range="0-29"), 'rest_range=0-29: expected "A:B" or \\(A, B\\)'),
    (dict(rest_range=(1, 2, 3)), "rest_range=\\(1, 2, 3\\)"),
    (dict(range="percentile:60"), 'range="percentile:60": expected minmax or percentile:P'),
    (dict(minmax_markers="all"), 'minmax_markers="all": expected one of "auto", "none"'),
    (dict(rate_from="frames"), "rate_from=\"frames\""),
])
def test_profile_from_takes_refuses_a_bad_flag_naming_it(flags, message):
    with pytest.raises(ValueError, match=message):
        romface.profile_from_takes([JAW], **flags)


def test_profile_from_takes_raises_romface_error_naming_the_take_and_the_culprit(tmp_path):
    with pytest.raises(romface.Error) as caught:
        romface.profile_from_takes([JAW], stable=["NoseTop", "NoseHead", "Nosetip"])
    assert caught.value.path == JAW
    assert JAW in caught.value.message and "Nosetip" in caught.value.message
    with pytest.raises(romface.Error) as caught:
        romface.profile_from_takes([JAW], minmax_markers=["Chin", "Nobody"], range="percentile:0.5")
    assert '"Nobody" is not in the take' in caught.value.message
    with pytest.raises(romface.Error) as caught:
        romface.profile_from_takes([JAW, str(tmp_path / "gone.trc")])
    assert caught.value.path == str(tmp_path / "gone.trc")
    with pytest.raises(ValueError, match="no take given"):
        romface.profile_from_takes([])
    with pytest.raises(TypeError):
        romface.profile_from_takes([JAW], stable="NoseTop,NoseHead,Leye_Inside")  # a list, not text
    profile = romface.profile_from_takes([JAW])
    with pytest.raises(romface.Error) as caught:
        profile.save(str(tmp_path / "no such folder" / "p.json"))
    assert caught.value.path == str(tmp_path / "no such folder" / "p.json")
    assert "no such folder" in caught.value.message


def test_an_in_memory_profile_cleans_and_rigs_as_its_saved_file(tmp_path, take):
    profile = romface.profile_from_takes([JAW, BROWS], **README_FLAGS)
    saved = tmp_path / "p.json"
    romface.profile_from_takes([JAW, BROWS], **README_FLAGS).save(str(saved))
    from_file = romface.Profile(str(saved))
    assert profile.units == from_file.units == "mm" and profile.rate == from_file.rate == 60.0
    cleaned = romface.clean(take, profile)
    assert numpy.array_equal(cleaned.positions, romface.clean(take, from_file).positions, equal_nan=True)
    assert not numpy.array_equal(cleaned.positions, take.positions)
    mapping = romface.Mapping(MAPPING)
    poses = []
    for p in (profile, from_file):
        rig = romface.Rig.from_model(p, mapping, MODEL)
        poses.append(romface.Solver(rig).solve(cleaned.positions_for(rig.marker_names), cleaned.times, cleaned=True))
    assert numpy.array_equal(poses[0], poses[1])
    # A file profile saves its own bytes.
    copy = tmp_path / "copy.json"
    romface.Profile(PROFILE).save(str(copy))
    assert copy.read_bytes() == open(PROFILE, "rb").read()


# ---- rig skeleton, bone status

def read_glb(path):
    """The JSON chunk and the binary chunk of a GLB."""
    data = open(path, "rb").read()
    magic, _, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF"
    chunks, offset = {}, 12
    while offset < length:
        size, kind = struct.unpack_from("<II", data, offset)
        chunks[kind] = data[offset + 8:offset + 8 + size]
        offset += 8 + size
    return json.loads(chunks[0x4E4F534A]), chunks.get(0x004E4942, b"")


def accessor(gltf, binary, index):
    a = gltf["accessors"][index]
    assert a["componentType"] == 5126  # float
    view = gltf["bufferViews"][a["bufferView"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a["type"]]
    assert view.get("byteStride", 4 * width) == 4 * width
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    return numpy.frombuffer(binary, dtype="<f4", count=a["count"] * width, offset=start).reshape(a["count"], width)


def test_rig_from_model_gives_the_skins_parents_rest_and_driven_bones(rig):
    gltf, _ = read_glb(MODEL)
    skin = gltf["skins"][0]
    joints = skin["joints"]
    assert rig.bone_names == [gltf["nodes"][j]["name"] for j in joints]
    parent_of = {c: n for n, node in enumerate(gltf["nodes"]) for c in node.get("children", [])}
    assert rig.parents == [joints.index(parent_of[j]) if parent_of.get(j) in joints else -1 for j in joints]
    assert rig.parents[0] == -1 and all(p < b for b, p in enumerate(rig.parents))
    assert rig.rest.dtype == numpy.float32 and rig.rest.shape == (63, 10) and not rig.rest.flags.writeable
    for b, j in enumerate(joints):
        node = gltf["nodes"][j]
        assert numpy.array_equal(rig.rest[b, 0:3], numpy.float32(node.get("translation", [0, 0, 0])))
        assert numpy.array_equal(rig.rest[b, 3:7], numpy.float32(node.get("rotation", [0, 0, 0, 1])))
        assert numpy.array_equal(rig.rest[b, 7:10], numpy.float32(node.get("scale", [1, 1, 1])))
    mapped = {entry["bone"] for entry in json.load(open(MAPPING))["bones"]}
    assert rig.driven == [name in mapped for name in rig.bone_names]
    assert 0 < sum(rig.driven) < 63


def test_rig_from_a_skeleton_keeps_the_parents_and_rest_it_was_given():
    mapping = json.load(open(MAPPING))
    names = [entry["bone"] for entry in mapping["bones"]] + ["spare"]
    parents = [-1] * (len(names) - 1) + [0]
    rest = numpy.zeros((len(names), 10), numpy.float32)
    rest[:, 0] = numpy.arange(len(names))
    rest[:, 6] = 1.0
    rest[:, 7:10] = 1.0
    rig = romface.Rig(romface.Profile(PROFILE), romface.Mapping(MAPPING), names, parents, rest)
    assert rig.parents == parents
    assert numpy.array_equal(rig.rest, rest) and rig.rest is not rest
    assert rig.driven == [True] * (len(names) - 1) + [False]


def test_solve_with_status_gives_each_frames_bone_bits(take, rig):
    positions = take.positions_for(rig.marker_names)
    solver = romface.Solver(rig, method="rom")
    poses, status = solver.solve(positions, take.times, status=True)
    assert status.dtype == numpy.uint32 and status.shape == (1590, 63)
    assert numpy.array_equal(poses, romface.Solver(rig, method="rom").solve(positions, take.times))
    assert numpy.array_equal(status[-1], solver.bone_status)
    driven = numpy.array(rig.driven)
    assert numpy.array_equal((status & romface.BONE_DRIVEN) != 0, numpy.broadcast_to(driven, status.shape))
    clamped = (status & romface.BONE_CLAMPED) != 0
    assert clamped.any() and not clamped[:, ~driven].any()
    assert clamped[-1].sum() == solver.frame_info["clamped_bones"]
    # Frame by frame: the same bits after each frame.
    live = romface.Solver(rig, method="rom")
    for f in range(901):
        live.solve_frame(positions[f], float(take.times[f]))
        if f in (0, 400, 900):
            assert numpy.array_equal(live.bone_status, status[f])
    assert [romface.BONE_DRIVEN, romface.BONE_CLAMPED, romface.BONE_HELD, romface.BONE_EASING,
            romface.BONE_UNSTABILISED, romface.BONE_CONSTRAINED] == [1, 2, 4, 8, 16, 32]


# ---- the poses of romface bake, to the bit

@pytest.mark.parametrize("method", ["rom", "solve"])
def test_solve_gives_the_keys_romface_bake_writes_to_the_bit(tmp_path, take, rig, method):
    out = str(tmp_path / ("jaw_%s.glb" % method))
    cli("bake", JAW, "--profile", PROFILE, "--mapping", MAPPING, "--model", MODEL, "-o", out, "--method", method)
    gltf, binary = read_glb(out)
    (animation,) = [a for a in gltf["animations"] if a["name"] == "AnimFace_JawMoCap"]
    cleaned = romface.clean(take, romface.Profile(PROFILE))
    times = cleaned.times - cleaned.times[0]  # bake's key times start at 0 (these already do)
    poses = romface.Solver(rig, method=method).solve(
        cleaned.positions_for(rig.marker_names), times, cleaned=True, normalize=True)
    driven = {rig.bone_names[b] for b, d in enumerate(rig.driven) if d}
    seen = set()
    for channel in animation["channels"]:
        sampler = animation["samplers"][channel["sampler"]]
        assert sampler["interpolation"] == "LINEAR"
        keys = accessor(gltf, binary, sampler["output"])
        assert numpy.array_equal(accessor(gltf, binary, sampler["input"])[:, 0], times.astype(numpy.float32))
        name = gltf["nodes"][channel["target"]["node"]]["name"]
        bone = rig.bone_names.index(name)
        path = channel["target"]["path"]
        columns = slice(0, 3) if path == "translation" else slice(3, 7)
        assert numpy.array_equal(poses[:, bone, columns], keys), (name, path)
        seen.add(name)
    assert seen == driven


# ---- NatNetClient against romface stream --natnet-server

@pytest.fixture
def natnet_server():
    """romface stream --natnet-server on the bundled jaw take (.take: the floats the take holds),
    on free ports the server picks (port 0), sending 60 frames once a client is there. Yields its
    command address."""
    server = subprocess.Popen(
        [os.environ["ROMFACE_CLI"], "stream", JAW_TAKE, "--natnet-server", "--command-port", "0",
         "--data-port", "0", "--frames", "60"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        while "command port" not in line:
            line = server.stdout.readline()
            assert line, server.stderr.read()
        port = int(re.search(r"command port (\d+)", line).group(1))
        yield "127.0.0.1:%d" % port
    finally:
        server.kill()
        server.communicate()


def test_natnet_client_binds_the_set_and_receives_60_frames_of_the_take(natnet_server):
    take = romface.load_take(JAW_TAKE)
    # What the server sends: the take's floats in metres, as floats; the client scales them to mm.
    expected = (take.positions.astype(numpy.float64) * 0.001).astype(numpy.float32) * numpy.float32(1000.0)
    with romface.NatNetClient(natnet_server, "Face", connect_timeout=5.0) as client:
        assert client.state == "connecting" and natnet_server in client.message
        assert client.marker_names == [] and client.rate == 0.0
        frames = []
        deadline = time.monotonic() + 10.0
        while len(frames) < 60 and time.monotonic() < deadline:
            frame = client.next(timeout=1.0)
            if frame is not None:
                frames.append(frame)
        assert client.state == "streaming" and client.message == "", client.message
        assert client.marker_names == take.names
        assert client.rate == 60.0
        numbers = [f.frame_number for f in frames]
        assert numbers == list(range(60))  # next() hands out every frame, none skipped
        for f in frames:
            assert f.positions.dtype == numpy.float32 and f.positions.shape == (41, 3)
            assert numpy.array_equal(f.positions, expected[f.frame_number]), f.frame_number
            assert f.time == pytest.approx(f.frame_number / 60.0) and f.occluded == 0
        assert frames[0].positions is not frames[1].positions and frames[0].positions.flags.owndata
        counters = client.counters
        assert counters["frames"] >= 60 and counters["malformed"] == 0 and counters["foreign"] == 0
        assert client.poll() is None  # nothing pending: the server sent its 60 frames
        assert client.poll() is None


def test_natnet_poll_all_hands_out_every_queued_frame_and_poll_only_the_newest(natnet_server):
    with romface.NatNetClient(natnet_server, "Face", connect_timeout=5.0) as client:
        first = client.next(timeout=5.0)
        assert first is not None and first.frame_number == 0
        time.sleep(0.4)  # about 24 frames queue up in the socket
        queued = client.poll_all()
        numbers = [f.frame_number for f in queued]
        assert len(numbers) >= 10 and numbers == list(range(1, len(numbers) + 1)), numbers
        assert len(client.poll_all()) <= 2  # only what came in the last microseconds
        time.sleep(0.3)
        newest = client.poll()  # the frames queued since: only the newest is handed out
        assert newest is not None and newest.frame_number >= numbers[-1] + 10


def test_natnet_client_orders_markers_as_asked_and_in_metres(natnet_server):
    take = romface.load_take(JAW_TAKE)
    client = romface.NatNetClient(natnet_server, units="m", connect_timeout=5.0)
    client.set_marker_order(["Chin", "no such marker", "ForeHead_M"])
    assert client.marker_names == ["Chin", "no such marker", "ForeHead_M"]
    frame = next(iter(client))
    chin = take.names.index("Chin")
    sent = (take.positions[frame.frame_number].astype(numpy.float64) * 0.001).astype(numpy.float32)
    assert numpy.array_equal(frame.positions[0], sent[chin])
    assert numpy.isnan(frame.positions[1]).all()
    assert frame.occluded == 0  # of the set's markers: a name it lacks is not one
    assert numpy.array_equal(frame.positions[2], sent[0])
    client.close()
    with pytest.raises(ValueError, match="closed"):
        client.poll()
    assert list(client) == []


def test_natnet_client_says_no_answer_when_no_server_is_there():
    import socket
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:  # a free port nobody serves
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    client = romface.NatNetClient("127.0.0.1:%d" % port, connect_timeout=0.3)
    start = time.monotonic()
    assert client.poll() is None and client.state == "connecting"
    ticks, stop = [], threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())

    counter = threading.Thread(target=count)
    counter.start()
    try:
        assert client.next(timeout=0.6) is None
    finally:
        stop.set()
        counter.join()
    end = time.monotonic()
    assert 0.55 < end - start < 2.0
    assert len([t for t in ticks if start + 0.1 < t < end - 0.1]) > 100  # the lock was released
    assert client.state == "no_answer"
    assert "127.0.0.1:%d" % port in client.message and "0.3 s" in client.message
    assert client.counters["connects_sent"] >= 1
    client.close()


def test_natnet_client_refuses_bad_arguments_naming_them():
    with pytest.raises(romface.Error) as caught:
        romface.NatNetClient("999.1.2.3")
    assert caught.value.path == "999.1.2.3" and "999.1.2.3" in caught.value.message
    with pytest.raises(romface.Error) as caught:
        romface.NatNetClient("127.0.0.1", local="10.255.255.254")  # not this machine's
    assert "10.255.255.254" in caught.value.message
    with pytest.raises(ValueError, match='units="in": expected "mm", "cm" or "m"'):
        romface.NatNetClient(units="in")
    with pytest.raises(ValueError, match="connect_timeout=0.0"):
        romface.NatNetClient(connect_timeout=0.0)
    with romface.NatNetClient(connect_timeout=0.5) as client:
        with pytest.raises(ValueError, match="timeout=-1.0"):
            client.next(timeout=-1.0)


def test_natnet_iteration_raises_romface_error_when_the_client_fails(natnet_server):
    with romface.NatNetClient(natnet_server, "Nobody", connect_timeout=5.0) as client:
        with pytest.raises(romface.Error) as caught:
            for _ in client:
                pass
        assert client.state == "failed"
        assert caught.value.path == natnet_server
        assert '"Nobody"' in caught.value.message and caught.value.message == client.message
        assert client.marker_names == []
