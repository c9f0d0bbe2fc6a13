"""The Python package against independent oracles: VTK's probe values of the PyFR fixture, the
exact renderer's frame, the PNG format, and the library's own errors."""

import csv
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import ihos

ROOT = pathlib.Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data"
PYFR = DATA / "pyfr-tgv-hex-p4.vtu"


def probes(name):
    with open(DATA / name) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, rows = rows[0], rows[1:]
    pts = np.array([[float(r[0]), float(r[1]), float(r[2])] for r in rows])
    vals = np.array([float(r[header.index("value")]) for r in rows])
    return pts, vals


def test_info_names_the_cells_the_range_and_the_bounds():
    ds = ihos.read(PYFR)
    info = ds.info
    assert info["cells"] == 512
    assert info["curved_cells"] == 0
    assert set(info["degrees"]) == {4}
    lo, hi = info["range"]
    assert lo < 1.02 < hi
    (x0, y0, z0), (x1, y1, z1) = info["bounds"]
    assert x0 < x1 and y0 < y1 and z0 < z1


def test_probe_gives_the_producing_tools_values():
    # VTK's own interpolation of the file, written by the fixture's maker.
    pts, want = probes("pyfr-tgv-hex-p4.probes.csv")
    got = ihos.read(PYFR).probe(pts)
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) < 1e-9
    # No cell holds a point far outside: NaN.
    assert np.isnan(ihos.read(PYFR).probe([[100.0, 100.0, 100.0]])[0])


def test_a_render_is_the_exact_renderers_picture():
    ds = ihos.read(PYFR)
    img = ds.render(iso=1.02, size=(64, 48), backend="cpu")
    exact = ds.render(iso=1.02, size=(64, 48), method="exact")
    assert img.rgba.shape == (48, 64, 4) and img.rgba.dtype == np.uint8
    assert img.depth.shape == (48, 64) and img.normal.shape == (48, 64, 3)
    assert img.cell.dtype == np.uint32 and img.surface.dtype == np.uint8
    hit = img.hit
    assert hit.sum() > 500
    # Against the exact renderer: nearly the same pixels, the same depths.
    assert np.mean(hit != exact.hit) < 0.005
    both = hit & exact.hit
    diameter = np.linalg.norm(np.subtract(*reversed(ds.info["bounds"])))
    assert np.median(np.abs(img.depth[both] - exact.depth[both])) < 1e-8 * diameter
    # Normals of unit length where hit, zero elsewhere; surfaces and cells named where hit.
    n = np.linalg.norm(img.normal[hit], axis=1)
    assert np.allclose(n, 1.0, atol=1e-3)
    assert np.all(img.normal[~hit] == 0)
    assert np.all(img.surface[hit] == 0) and np.all(img.surface[~hit] == 255)
    assert np.all(img.cell[hit] < 512)
    assert img.report["hits"] == hit.sum()
    assert img.report["backend"].startswith("cpu")


def test_two_isovalues_and_a_camera():
    ds = ihos.builtin("tangle")
    near = dict(size=(48, 48), eye=[4.0, 3.0, 2.0], target=[0.0, 0.0, 0.0], backend="cpu")
    both = ds.render(iso=[0.0, 1.0], **near)
    one = ds.render(iso=1.0, **near)
    assert set(np.unique(both.surface[both.hit])) <= {0, 1}
    # Each pixel of one surface is a pixel of the two (the nearer one wins).
    assert np.all(both.hit[one.hit])
    # A camera twice as far sees the surfaces smaller.
    far = ds.render(iso=1.0, size=(48, 48), eye=[8.0, 6.0, 4.0], target=[0.0, 0.0, 0.0])
    assert 0 < far.hit.sum() < one.hit.sum()


def test_png_bytes_decode_to_the_pixels(tmp_path):
    img = ihos.builtin("tangle").render(size=(32, 24), backend="cpu")
    data = img._repr_png_()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    out = tmp_path / "tangle.png"
    img.save(str(out))
    assert out.read_bytes() == data
    # The same render by the CLI, read back by its frame-diff: the same picture.
    ihos_bin = ROOT / "target" / "debug" / "ihos"
    if ihos_bin.exists():
        cli = tmp_path / "cli.png"
        args = ["render", "--builtin", "tangle", "--size", "32x24", "--backend", "cpu", "-o", str(cli)]
        r = subprocess.run([str(ihos_bin), *args], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        r = subprocess.run([str(ihos_bin), "frame-diff", str(out), str(cli)], capture_output=True, text=True)
        assert r.returncode == 0 and "same frames" in r.stdout, r.stdout + r.stderr


def test_errors_are_one_line_python_exceptions():
    with pytest.raises(ihos.IhosOSError) as e:
        ihos.read(DATA / "no-such-file.vtu")
    assert isinstance(e.value, OSError) and isinstance(e.value, ihos.Error)
    assert "no-such-file.vtu" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(ihos.IhosValueError) as e:
        ihos.read(PYFR, field="NoSuchField")
    assert isinstance(e.value, ValueError) and "NoSuchField" in str(e.value)
    with pytest.raises(ihos.IhosValueError, match="method"):
        ihos.builtin("tangle").render(method="marching-cubes")
    with pytest.raises(ihos.Error):
        ihos.builtin("no-such-builtin")
    with pytest.raises(ihos.IhosValueError, match=r"\(N, 3\)"):
        ihos.builtin("tangle").probe(np.zeros((2, 2)))


def test_the_documented_example_runs(tmp_path):
    example = ROOT / "docs" / "examples" / "quickstart.py"
    r = subprocess.run([sys.executable, str(example), str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "tgv.png").exists()


# The vertices of VTK's hexahedron, in VTK's order, on the lattice of a degree-2 cell.
HEX_VERTICES = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2)]


def sphere_blocks(r2=lambda p: np.sum(p * p, axis=-1)):
    """A 2x2x2 grid of degree-2 hexahedra over [-1, 1]^3 carrying |x|^2 (exact in Q(2)): each
    cell's vertices first, in VTK's order, then its other nodes in lattice order."""
    lattice = [(i, j, k) for k in range(3) for j in range(3) for i in range(3)]
    order = HEX_VERTICES + [ijk for ijk in lattice if ijk not in HEX_VERTICES]
    cells = []
    for corner in [(x, y, z) for z in (-1, 0) for y in (-1, 0) for x in (-1, 0)]:
        cells.append([[corner[a] + 0.5 * ijk[a] for a in range(3)] for ijk in order])
    points = np.array(cells)
    return points, r2(points)


def test_from_arrays_carries_the_field_and_draws_its_sphere():
    points, values = sphere_blocks()
    ds = ihos.from_arrays("hexahedron", points, values, field="r2")
    assert ds.info["cells"] == 8 and ds.info["field"] == "r2" and set(ds.info["degrees"]) == {2}
    rng = np.random.default_rng(7)
    p = rng.uniform(-1, 1, size=(200, 3))
    assert np.max(np.abs(ds.probe(p) - np.sum(p * p, axis=1))) < 1e-12
    # The sphere |x| = 0.8 seen from (0, 0, 5): the centre pixel's ray meets it at 4.2.
    camera = ihos.Camera(eye=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0))
    for method in ["exact", "ihos"]:
        img = ds.render(iso=0.64, size=(65, 65), method=method, backend="cpu", camera=camera)
        assert abs(img.depth[32, 32] - 4.2) < 1e-9, (method, img.depth[32, 32])
        assert img.hit.sum() > 1000
    # Blocks of several kinds are one list; a node count of no degree names its block.
    with pytest.raises(ihos.IhosValueError, match="block 1: 5 nodes per cell"):
        ihos.from_arrays([("hex", points, values), ("tetra", points[:, :5], values[:, :5])])
    with pytest.raises(ihos.IhosValueError, match="cell kind"):
        ihos.from_arrays("pyramid", points, values)
    with pytest.raises(ihos.IhosValueError, match=r"\(cells, nodes, 3\)"):
        ihos.from_arrays("hex", points[:, :, :2], values)
    bad = values.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ihos.IhosValueError, match="cell 3: value NaN at node 4"):
        ihos.from_arrays("hex", points, bad)


def test_a_camera_orbits_about_its_target_as_the_viewer_does():
    ds = ihos.read(PYFR)
    cam = ihos.Camera.framing(ds)
    assert cam.target == tuple(np.mean(ds.info["bounds"], axis=0))
    offset = np.subtract(cam.eye, cam.target)
    turned = cam.orbit(90, 0)
    moved = np.subtract(turned.eye, turned.target)
    # About the up axis (z): the height and the distance kept, the horizontal part turned 90°.
    assert abs(moved[2] - offset[2]) < 1e-9
    assert abs(np.linalg.norm(moved) - np.linalg.norm(offset)) < 1e-9
    assert abs(np.dot(moved[:2], offset[:2])) < 1e-9 * np.dot(offset, offset)
    assert offset[0] * moved[1] - offset[1] * moved[0] > 0  # counter-clockwise from above
    back = cam.orbit(360, 0)
    assert np.allclose(back.eye, cam.eye, atol=1e-9)
    # Up stops short of the pole.
    top = cam.orbit(0, 180)
    assert np.subtract(top.eye, top.target)[2] < np.linalg.norm(offset)


def test_a_session_reuses_phase_1_and_draws_what_a_render_draws():
    ds = ihos.read(PYFR)
    s = ds.session(iso=1.02, size=(48, 40), backend="cpu")
    first = s.render()
    view = s.camera.orbit(40, 15)
    second = s.render(view)
    assert first.report["phase1_s"] > 0 and second.report["phase1_s"] == 0
    fresh = ds.render(iso=1.02, size=(48, 40), backend="cpu", camera=view)
    assert np.array_equal(second.rgba, fresh.rgba)
    assert np.array_equal(second.depth, fresh.depth)
    assert not np.array_equal(first.depth, second.depth)
    # Two threads drawing from one session take turns (no deadlock on its lock and the GIL).
    import threading

    frames = []
    threads = [threading.Thread(target=lambda: frames.append(s.render(view))) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert len(frames) == 2 and all(np.array_equal(f.depth, fresh.depth) for f in frames)


def test_ctrl_c_stops_a_long_render_and_progress_is_reported():
    import os
    import signal
    import threading

    ds = ihos.read(PYFR)
    seen = []
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ds.render(iso=1.02, size=(2048, 2048), method="exact", progress=lambda *a: seen.append(a))
    finally:
        timer.cancel()
    # The exact renderer reported its rows, and the state it ended in is short of the last:
    # it stopped at the rows in flight.
    assert seen, "no progress reported"
    what, done, total = seen[-1]
    assert isinstance(what, str) and total > 0
    assert done < total


def test_bad_isovalues_and_sizes_are_value_errors():
    ds = ihos.builtin("tangle")
    with pytest.raises(ihos.IhosValueError, match="isovalue"):
        ds.render(iso=float("nan"), size=(16, 16), backend="cpu")
    with pytest.raises(ihos.IhosValueError):
        ds.render(size=(0, 16), backend="cpu")
    with pytest.raises(ihos.IhosValueError, match="camera"):
        ds.render(size=(16, 16), backend="cpu", camera=ihos.Camera(eye=(1, 1, 1), target=(1, 1, 1)))


def test_a_render_on_one_thread_leaves_python_running_on_another():
    import threading

    ds = ihos.read(PYFR)
    done = threading.Event()
    out = {}

    def work():
        out["img"] = ds.render(iso=1.02, size=(256, 256), method="exact")
        done.set()

    t = threading.Thread(target=work)
    t.start()
    # With the GIL held through the render this loop would not run until it ended.
    turns = 0
    while not done.is_set():
        turns += 1
        done.wait(0.001)
    t.join()
    assert turns > 10, turns
    assert out["img"].hit.sum() > 1000


def test_many_renders_do_not_grow_the_process():
    import resource

    ds = ihos.builtin("tangle")
    for _ in range(10):
        ds.render(size=(64, 64), backend="cpu")
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for _ in range(100):
        ds.render(size=(64, 64), backend="cpu")
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    # A 64x64 frame's arrays are 160 KiB; 100 of them kept would be 16 MiB.
    assert grown_kib < 8 * 1024, grown_kib


def test_a_scene_file_renders_as_the_cli_renders_it(tmp_path):
    scene = ROOT / "examples" / "scenes" / "tangle.toml"
    img = ihos.render_scene(scene, size=(48, 40), backend="cpu")
    assert img.rgba.shape == (40, 48, 4) and img.hit.sum() > 100
    # The CLI's render of the same scene, read back by its frame-diff: the same picture.
    ihos_bin = ROOT / "target" / "debug" / "ihos"
    if ihos_bin.exists():
        ours, cli = tmp_path / "py.png", tmp_path / "cli.png"
        img.save(str(ours))
        args = ["render", "--scene", str(scene), "--size", "48x40", "--backend", "cpu", "-o", str(cli)]
        r = subprocess.run([str(ihos_bin), *args], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        r = subprocess.run([str(ihos_bin), "frame-diff", str(ours), str(cli)], capture_output=True, text=True)
        assert r.returncode == 0 and "same frames" in r.stdout, r.stdout + r.stderr
    with pytest.raises(ihos.IhosOSError):
        ihos.render_scene(tmp_path / "missing.toml")


def test_a_scene_dict_renders_as_its_file_does(tmp_path):
    # The scene of examples/scenes/tangle.toml, with an outline and a clip plane, as a dict
    # and as the file scene_toml writes of it: the same picture.
    scene = {
        "data": {"builtin": "tangle"},
        "surface": [{"iso": 0.0, "color": [0.2, 0.6, 0.9]}],
        "clip": [{"point": [0.0, 0.0, 0.0], "normal": [1.0, 0.0, 0.0]}],
        "effects": {"outline": True},
    }
    text = ihos.scene_toml(scene)
    assert "[[surface]]" in text and "[effects]" in text and "outline = true" in text
    path = tmp_path / "dict.toml"
    path.write_text(text)
    from_dict = ihos.render_scene(scene, size=(48, 40), backend="cpu")
    from_file = ihos.render_scene(path, size=(48, 40), backend="cpu")
    assert from_dict.hit.sum() > 100
    assert np.array_equal(from_dict.rgba, from_file.rgba)
    # The clip plane took effect: fewer pixels hit than without it.
    unclipped = ihos.render_scene({**scene, "clip": []}, size=(48, 40), backend="cpu")
    assert unclipped.hit.sum() > from_dict.hit.sum()
    # Bad values: one line naming the line of scene_toml's text and quoting it.
    with pytest.raises(ihos.IhosValueError, match=r'<scene dict>:4: .*`iso = "high"`'):
        ihos.render_scene({"data": {"builtin": "tangle"}, "surface": [{"iso": "high"}]})
    with pytest.raises(ihos.IhosValueError, match=r"surface\[0\]\.iso"):
        ihos.scene_toml({"surface": [{"iso": float("nan")}]})
    with pytest.raises(ihos.IhosValueError, match="data"):
        ihos.scene_toml({"data": 3})


def test_a_sweep_measures_every_method_as_the_cli_does(tmp_path):
    ds = ihos.builtin("tangle")
    calls = []
    sweep = ds.sweep(iso=0.0, size=(32, 32), backend="cpu", progress=lambda *a: calls.append(a))
    methods = {(r["method"], r["backend"]) for r in sweep.rows}
    assert methods == {("ihos", "cpu"), ("exact", "cpu"), ("certified", "cpu"), ("linear", "cpu")}
    # The exact renderer against itself: no error at all; every row measured and timed.
    exact = next(r for r in sweep.rows if r["method"] == "exact")
    assert exact["holes_pct"] == 0.0 and exact["error_p99"] == 0.0
    assert all(r["time_s"] > 0 and r["phase2_s"] >= 0 for r in sweep.rows)
    # The Pareto front: a row is on it exactly when no other row is both at most as slow and
    # at most as wrong, and better in one.
    for r in sweep.rows:
        beaten = any(
            o["time_s"] <= r["time_s"] and o["error_p99"] <= r["error_p99"]
            and (o["time_s"] < r["time_s"] or o["error_p99"] < r["error_p99"])
            for o in sweep.rows
        )
        assert r["pareto"] == (not beaten), r
    # Settings only where the method has them; the table, the plot.
    linear = [r for r in sweep.rows if r["method"] == "linear"]
    assert all(r["subdiv"] >= 1 and r["n_s"] is None for r in linear)
    assert "★" in sweep.markdown and sweep.markdown.count("\n|") >= len(sweep.rows)
    assert sweep.pareto.rgba.shape[2] == 4 and sweep.pareto.png()[:4] == b"\x89PNG"
    table = sweep.table
    assert len(table) == len(sweep.rows)
    # Progress counted the settings (and the reference), to the end.
    assert calls and calls[-1][1] == calls[-1][2] == len(sweep.rows) + 1, calls[-3:]
    with pytest.raises(ihos.IhosValueError, match="outside the field's range"):
        ds.sweep(iso=1e9, size=(16, 16), backend="cpu")
    assert "Curved cells" not in sweep.markdown


def test_a_sweep_of_curved_cells_reports_their_cost_against_their_affine_fits():
    shell = DATA / "curved" / "shell-hex-g3"
    ds = ihos.read(f"{shell}.mesh", gf=f"{shell}.gf")
    sweep = ds.sweep(iso=2.5, size=(24, 24), backend="cpu", quick=True, reps=1)
    line = next(l for l in sweep.markdown.splitlines() if l.startswith("Curved cells:"))
    assert "the same cells' best affine fits" in line, line


def test_probes_equal_the_clis(tmp_path):
    # Seeded points over the PyFR fixture's box and past it: `ihos probe` of the same file
    # gives the same values to the last bit, and no value where no cell holds a point.
    ihos_bin = ROOT / "target" / "debug" / "ihos"
    if not ihos_bin.exists():
        pytest.skip("the CLI is not built (cargo test --workspace builds it)")
    ds = ihos.read(PYFR)
    lo, hi = (np.asarray(b) for b in ds.info["bounds"])
    rng = np.random.default_rng(7)
    pts = lo + (hi - lo) * rng.uniform(-0.1, 1.1, size=(200, 3))
    csv_path = tmp_path / "points.csv"
    csv_path.write_text("x,y,z\n" + "".join(",".join(repr(float(c)) for c in p) + "\n" for p in pts))
    r = subprocess.run(
        [str(ihos_bin), "probe", str(PYFR), "--points", str(csv_path)],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(r.stdout.splitlines()))
    cli = np.array([float(row["value"]) if row["value"] else np.nan for row in rows])
    ours = ds.probe(pts)
    assert len(cli) == len(pts) and np.isnan(ours).sum() > 10 and np.isfinite(ours).sum() > 100
    assert np.array_equal(np.isnan(cli), np.isnan(ours))
    assert np.array_equal(cli[np.isfinite(cli)], ours[np.isfinite(ours)])



def test_pyfr_native_files_read_as_pyfr_wrote_them():
    # PyFR's own shape and solution bases at random reference points (tests/data/pyfr/probes.py).
    case = DATA / "pyfr" / "curved"
    with open(case / "curved.probes.csv") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))][1:]
    pts = np.array([[float(v) for v in r[:3]] for r in rows])
    want = np.array([float(r[4]) for r in rows])
    ds = ihos.read(case / "annulus.pyfrm", soln=case / "curved-0.02.pyfrs")
    assert np.max(np.abs(ds.probe(pts) - want) / np.abs(want)) < 1e-10
    info = ds.info
    assert info["curved_cells"] == 12 and info["field"] == "rho"
    assert "order 2, t = 0.02" in info["about"][0]
    # A solution alone finds its mesh; a derived quantity by name.
    alone = ihos.read(case / "curved-0.02.pyfrs", field="velocity", component="magnitude")
    assert alone.info["field"] == "velocity magnitude"
    with pytest.raises(ihos.Error, match="no field \"T\""):
        ihos.read(case / "curved-0.02.pyfrs", field="T")


def test_a_series_lists_its_times_and_reads_each_step_when_reached():
    run = DATA / "pyfr" / "hexseries"
    s = ihos.series(run / "box3.pyfrm", soln=run / "hex-*.pyfrs")
    assert len(s) == 4
    assert np.allclose(s.times, [0.0, 0.1, 0.2, 0.3])
    # Each step is its file read alone: the same probe values.
    pts = np.array([[0.3, -0.2, 0.1], [1.0, 2.0, -2.5]])
    alone = ihos.read(run / "box3.pyfrm", soln=run / "hex-0.20.pyfrs")
    assert np.array_equal(s[2].probe(pts), alone.probe(pts))
    steps = [(t, ds.info["about"][0]) for t, ds in s]
    assert [t for t, _ in steps] == s.times and "t = 0.3" in steps[-1][1]
    # A collection, and data of one step.
    assert ihos.series(DATA / "series.pvd").times == [0.0, 0.5, 1.0]
    assert len(ihos.series(PYFR)) == 1
    with pytest.raises(ihos.Error, match="no step 9"):
        s._native.load(9)
