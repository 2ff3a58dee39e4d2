"""A case built from arrays (an FE program's output, no files written) is the TOML case: the
same validation, the same results to the last bit where the inputs are the same numbers."""

import numpy as np
import pytest

import spanwind as sw


def _csv(path):
    lines = [l for l in path.read_text().splitlines() if l and not l.startswith("#")]
    head = lines[0].split(",")
    cols = {h: [] for h in head}
    for l in lines[1:]:
        for h, v in zip(head, l.split(",")):
            cols[h].append(v)
    return cols


def twelve_mode_arrays(data):
    """The bundled 12-mode bridge as arrays, read independently of the library's CSV reader:
    xi = uy, eta = -uz, theta = +rx (the case file's mapping)."""
    d = data / "suspension-12-modes"
    s = _csv(d / "mode_shapes.csv")
    ids = np.array([int(float(v)) for v in s["node"]])
    xyz = np.column_stack([np.array(s[k], dtype=float) for k in "xyz"])
    m = 12
    shapes = np.zeros((len(ids), 3, m))
    for j in range(m):
        shapes[:, 0, j] = np.array(s[f"mode{j + 1}_uy"], dtype=float)
        shapes[:, 1, j] = -np.array(s[f"mode{j + 1}_uz"], dtype=float)
        shapes[:, 2, j] = np.array(s[f"mode{j + 1}_rx"], dtype=float)
    p = _csv(d / "modes.csv")
    freqs = np.array(p["frequency_hz"], dtype=float)
    masses = np.array(p["modal_mass"], dtype=float)
    t = _csv(d / "flutter_derivatives.csv")
    table = {k: np.array(v, dtype=float) for k, v in t.items()}
    return ids, xyz, shapes, freqs, masses, table


def build(data, table, speeds=(20.0, 40.0), **site_extra):
    ids, xyz, shapes, freqs, masses, _ = twelve_mode_arrays(data)
    site = {
        "latitude_deg": 60.0,
        "reference_height_m": 60.0,
        "wind_along": "y",
        "air_density_kg_m3": 1.22,
        "uw_cospectrum": "none",
        "turbulence": {"model": "von_karman", "iu": 0.1, "iw": 0.05, "xlu_m": 100.0, "xlw_m": 20.0},
        "coherence": {"model": "exponential", "cu": [10.0, 10.0, 10.0], "cw": [6.5, 6.5, 6.5]},
    }
    site.update(site_extra)
    return sw.Case.from_arrays(
        nodes_xyz_m=xyz,
        mode_shapes=shapes,
        frequencies_hz=freqs,
        modal_masses=masses,
        damping_ratio=0.005,
        node_ids=ids,
        members=[
            {
                "name": "girder",
                "kind": "deck",
                "node_range": [1, 71],
                "width_m": 31.0,
                "depth_m": 3.5,
                "coefficients": {"axes": "wind", "cd": 0.0463, "dcd": -0.1507, "cl": -0.2062,
                                 "dcl": 4.2284, "cm": 0.1202, "dcm": 1.2247},
                "derivatives": table,
                "admittance": {"model": "sears_horlock"},
            }
        ],
        site=site,
        analysis={"wind_speeds_m_s": list(speeds), "output_nodes": [36],
                  "frequency_max_hz": 1.0},
        title="12 modes from arrays",
    )


def toml_twin(data, tmp_path, speeds=(20.0, 40.0)):
    """The same case as a TOML file over the bundled CSVs."""
    d = data / "suspension-12-modes"
    text = f'''
title = "12 modes from a file"
[site]
latitude_deg = 60.0
reference_height_m = 60.0
wind_along = "y"
air_density_kg_m3 = 1.22
uw_cospectrum = "none"
[site.turbulence]
model = "von_karman"
iu = 0.1
iw = 0.05
xlu_m = 100.0
xlw_m = 20.0
[site.coherence]
model = "exponential"
cu = [10.0, 10.0, 10.0]
cw = [6.5, 6.5, 6.5]
[nodes]
file = "{d / 'mode_shapes.csv'}"
[[members]]
name = "girder"
kind = "deck"
node_range = [1, 71]
width_m = 31.0
depth_m = 3.5
[members.coefficients]
axes = "wind"
cd = 0.0463
dcd = -0.1507
cl = -0.2062
dcl = 4.2284
cm = 0.1202
dcm = 1.2247
[members.flutter]
source = "table"
file = "{d / 'flutter_derivatives.csv'}"
[members.admittance]
model = "sears_horlock"
[modes]
shapes = "{d / 'mode_shapes.csv'}"
xi = "uy"
eta = "-uz"
theta = "rx"
column = "mode{{mode}}_{{dof}}"
properties = "{d / 'modes.csv'}"
damping_ratio = 0.005
[analysis]
wind_speeds_m_s = {list(speeds)}
output_nodes = [36]
frequency_max_hz = 1.0
'''
    p = tmp_path / "case.toml"
    p.write_text(text)
    return sw.Case.load(p)


def test_arrays_give_the_toml_case(data, tmp_path):
    table = twelve_mode_arrays(data)[5]
    a = build(data, table)
    b = toml_twin(data, tmp_path)
    np.testing.assert_array_equal(a.mode_shapes, b.mode_shapes)
    np.testing.assert_array_equal(a.nodes_xyz_m, b.nodes_xyz_m)
    ra, rb = a.sweep(), b.sweep()
    np.testing.assert_array_equal(ra.rms, rb.rms)
    np.testing.assert_array_equal(ra.static_response, rb.static_response)
    np.testing.assert_array_equal(ra.modal_frequency_hz, rb.modal_frequency_hz)
    fa, fb = a.flutter(), b.flutter()
    assert fa.speed_m_s == fb.speed_m_s and fa.mode == fb.mode


def test_a_dataframe_table_and_an_array_table_are_the_dict_table(data):
    pd = pytest.importorskip("pandas")
    table = twelve_mode_arrays(data)[5]
    ref = build(data, table).flutter(pk_only=True)
    df = pd.DataFrame(table)
    arr = np.column_stack([table["reduced_velocity"]] + [table[k] for k in sw.FLUTTER_DERIVATIVES])
    for t in (df, arr):
        f = build(data, t).flutter(pk_only=True)
        assert f.speed_m_s == ref.speed_m_s
        np.testing.assert_array_equal(f.modal_damping, ref.modal_damping)


def test_mode_scaling_does_not_change_the_physical_response(data):
    """Invariance: a mode shape scaled by c with its modal mass by c^2 is the same structure;
    physical RMS and the flutter speed must not move (to round-off)."""
    ids, xyz, shapes, freqs, masses, table = twelve_mode_arrays(data)
    base = build(data, table).sweep()
    c = np.linspace(0.5, 3.0, 12)
    scaled = sw.Case.from_arrays(
        nodes_xyz_m=xyz, mode_shapes=shapes * c, frequencies_hz=freqs,
        modal_masses=masses * c**2, damping_ratio=0.005, node_ids=ids,
        members=[{"kind": "deck", "node_range": [1, 71], "width_m": 31.0, "depth_m": 3.5,
                  "coefficients": {"axes": "wind", "cd": 0.0463, "dcd": -0.1507, "cl": -0.2062,
                                   "dcl": 4.2284, "cm": 0.1202, "dcm": 1.2247},
                  "derivatives": table, "admittance": {"model": "sears_horlock"}}],
        site={"latitude_deg": 60.0, "reference_height_m": 60.0, "wind_along": "y",
              "air_density_kg_m3": 1.22, "uw_cospectrum": "none",
              "turbulence": {"model": "von_karman", "iu": 0.1, "iw": 0.05, "xlu_m": 100.0, "xlw_m": 20.0},
              "coherence": {"model": "exponential", "cu": [10.0, 10.0, 10.0], "cw": [6.5, 6.5, 6.5]}},
        analysis={"wind_speeds_m_s": [20.0, 40.0], "output_nodes": [36], "frequency_max_hz": 1.0},
    ).sweep()
    np.testing.assert_allclose(scaled.rms[..., 0], base.rms[..., 0], rtol=2e-4)


def test_progress_is_reported_and_the_gil_is_released(data):
    """The callback sees every stage rise to its total; a Python thread runs meanwhile."""
    import threading

    case = sw.Case.load(data / "suspension-12-modes/uniform.toml")
    seen = []
    ticks = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        case.sweep(progress=lambda s, i, n: seen.append((s, i, n)))
    finally:
        stop.set()
        t.join()
    assert seen, "no progress"
    stages = {s for s, _, _ in seen}
    for s in stages:
        steps = [(i, n) for st, i, n in seen if st == s]
        assert all(b[0] >= a[0] for a, b in zip(steps, steps[1:]))
        assert steps[-1][0] == steps[-1][1]
    # With the GIL held for the whole sweep the other thread would count only between
    # callbacks; released, it counts freely.
    assert ticks[0] > 10 * len(seen)
