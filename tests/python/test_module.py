"""The romface Python module (editor_tools/python, docs/python.md) on the bundled sample data.

Run by CTest with PYTHONPATH=<build>/python and ROMFACE_SAMPLE_DATA=samples/data.
"""
import os
import subprocess
import threading
import time

import numpy
import pytest

import romface

DATA = os.environ.get("ROMFACE_SAMPLE_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "samples", "data"))
JAW = os.path.join(DATA, "animface", "AnimFace_JawMoCap.trc")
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
