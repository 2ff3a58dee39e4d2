"""Bad input raises SpanwindError (a ValueError) with the command line's located message:
the file or array, the field, the value and what is expected."""

import numpy as np
import pytest

import spanwind as sw
from test_arrays import build, twelve_mode_arrays


def test_a_bad_case_file_names_the_file_and_the_field(cli, data, tmp_path):
    text = (data / "typical-section/case.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("width_m = ", "width_m = -", 1))
    with pytest.raises(sw.SpanwindError) as e:
        sw.Case.load(bad)
    msg = str(e.value)
    assert str(bad) in msg and "width_m" in msg
    p = cli("check", bad, check=False)
    assert p.returncode == 2
    # The same problems as the command line reports.
    for line in msg.splitlines():
        assert line.strip() in p.stderr
    assert isinstance(e.value, ValueError)


def test_missing_file(tmp_path):
    with pytest.raises(sw.SpanwindError, match="file: does not exist; expected a TOML case file"):
        sw.Case.load(tmp_path / "none.toml")


def test_a_nan_in_the_mode_shapes_is_located(data):
    ids, xyz, shapes, freqs, masses, table = twelve_mode_arrays(data)
    shapes = shapes.copy()
    shapes[10, 1, 2] = np.nan
    with pytest.raises(sw.SpanwindError) as e:
        sw.Case.from_arrays(
            nodes_xyz_m=xyz, mode_shapes=shapes, frequencies_hz=freqs, modal_masses=masses,
            node_ids=ids, members=[{"kind": "deck", "node_range": [1, 71], "width_m": 31.0}],
            site={"latitude_deg": 60.0, "reference_height_m": 60.0, "wind_along": "y"},
            name="my FE model",
        )
    msg = str(e.value)
    assert "my FE model: mode_shapes[10, 1, 2] (node 11, eta, mode 3): nan" in msg


def test_array_shapes_are_checked(data):
    ids, xyz, shapes, freqs, masses, table = twelve_mode_arrays(data)
    with pytest.raises(sw.SpanwindError, match="expected one per mode"):
        sw.Case.from_arrays(nodes_xyz_m=xyz, mode_shapes=shapes, frequencies_hz=freqs[:5],
                            members=[], site={})
    with pytest.raises(sw.SpanwindError, match=r"expected \(N, 3, M\)"):
        sw.Case.from_arrays(nodes_xyz_m=xyz, mode_shapes=shapes[:, :2], frequencies_hz=freqs,
                            members=[], site={})


def test_a_bad_member_field_is_named(data):
    table = twelve_mode_arrays(data)[5]
    table = dict(table)
    table["H1"] = table["H1"][:-1]
    with pytest.raises(sw.SpanwindError, match="columns of different lengths"):
        build(data, table)


def test_bad_arguments(data):
    c = sw.Case.load(data / "typical-section/case.toml")
    with pytest.raises(sw.SpanwindError, match="speeds_m_s"):
        c.sweep([-5.0])
    with pytest.raises(sw.SpanwindError, match="grid_refine"):
        c.sweep(grid_refine=100.0)
    with pytest.raises(sw.SpanwindError, match="pk_step_m_s"):
        c.flutter(pk_step_m_s=float("nan"))
    with pytest.raises(sw.SpanwindError, match="speed_m_s"):
        sw.synth(c, float("inf"))
    with pytest.raises(sw.SpanwindError, match="checks"):
        c.verify([20.0], checks=["nonsense"])
    with pytest.raises(sw.SpanwindError, match="simulator"):
        sw.rig(data / "karkinen-rig/rig.toml", [2.0], simulator="abaqus")
    with pytest.raises(sw.SpanwindError, match="method"):
        sw.identify([], method="magic")


def test_verify_resolution_is_sized_and_refused_as_the_cli_does(data):
    c = sw.Case.load(data / "flat-plate/case.toml")
    # A coarse resolution: the choice is in the report and every judged line reaches it.
    v = c.verify([40.0], checks=["buffeting"], resolve=0.2)
    r = v.report["resolve"]
    assert abs(r["target"] - 0.2) < 1e-12 and r["seeds"] >= 8
    assert all(line["resolution"] <= 0.2 + 1e-12 for line in v.report["buffeting"])
    # Fixed seeds: no sizing, the resolution still stated.
    v = c.verify([40.0], checks=["buffeting"], seeds=4, record_s=300.0)
    assert v.report["resolve"] is None and all(l["resolution"] > 0 for l in v.report["buffeting"])
    with pytest.raises(sw.SpanwindError, match="seeds and resolve"):
        c.verify([40.0], checks=["buffeting"], seeds=4, resolve=0.02)
    with pytest.raises(sw.SpanwindError, match="resolve: .*above the limit"):
        c.verify([40.0], checks=["buffeting"], resolve=0.001, max_minutes=0.01)
    with pytest.raises(sw.SpanwindError, match="resolution 5: expected"):
        c.verify([40.0], checks=["buffeting"], resolve=5.0)
    with pytest.raises(sw.SpanwindError, match="dofs"):
        c.verify([40.0], checks=["buffeting"], dofs=["zeta"])


def _members(table, **over):
    m = {"name": "girder", "kind": "deck", "node_range": [1, 71], "width_m": 31.0,
         "coefficients": {"axes": "wind", "cd": 0.0463, "dcd": -0.1507, "cl": -0.2062,
                          "dcl": 4.2284, "cm": 0.1202, "dcm": 1.2247},
         "derivatives": table}
    m.update(over)
    return [m]


def _from(data, members):
    ids, xyz, shapes, freqs, masses, _ = twelve_mode_arrays(data)
    return sw.Case.from_arrays(
        nodes_xyz_m=xyz, mode_shapes=shapes, frequencies_hz=freqs, modal_masses=masses,
        node_ids=ids, members=members, name="my FE model",
        site={"latitude_deg": 60.0, "reference_height_m": 60.0, "wind_along": "y", "z0_m": 0.05},
        analysis={"wind_speeds_m_s": [20.0], "output_nodes": [36], "frequency_max_hz": 1.0})


def test_a_node_range_past_the_last_node_is_refused_not_shortened(data):
    table = twelve_mode_arrays(data)[5]
    with pytest.raises(sw.SpanwindError, match=r"members\[0\]\.node_range: \[30, 99\]: node 99 is not defined"):
        _from(data, _members(table, node_range=[30, 99]))


def test_a_derivative_table_with_another_source_or_an_extra_column_is_refused(data):
    table = dict(twelve_mode_arrays(data)[5])
    with pytest.raises(sw.SpanwindError, match=r"members\[0\]\.flutter\.source: 'none' given with"):
        _from(data, _members(table, flutter={"source": "none"}))
    extra = dict(table)
    extra["h1"] = table["H1"]
    with pytest.raises(sw.SpanwindError, match="unknown column h1"):
        _from(data, _members(extra))


def test_missing_coefficients_are_warned_about(data):
    table = twelve_mode_arrays(data)[5]
    c = _from(data, _members(table, coefficients={"axes": "wind", "cd": 0.05}))
    w = c.warnings()
    assert any("dcd, cl, dcl, cm, dcm not given, taken as 0" in x for x in w), w


def test_case_warnings_are_emitted_on_load_as_the_cli_prints_them(data, cli):
    with pytest.warns(sw.SpanwindWarning, match="frequency_min_hz"):
        c = sw.Case.load(data / "flat-plate/case.toml")
    p = cli("check", data / "flat-plate/case.toml")
    for w in c.warnings():
        assert w in p.stderr or w in p.stdout


def test_bad_python_arguments_get_located_messages_not_python_internals(data):
    ids, xyz, shapes, freqs, masses, table = twelve_mode_arrays(data)
    ok = dict(nodes_xyz_m=xyz, mode_shapes=shapes, frequencies_hz=freqs, modal_masses=masses,
              node_ids=ids, members=_members(table), name="my FE model",
              site={"latitude_deg": 60.0, "reference_height_m": 60.0, "wind_along": "y", "z0_m": 0.05},
              analysis={"wind_speeds_m_s": [20.0], "output_nodes": [36], "frequency_max_hz": 1.0})

    def refused(match, **over):
        with pytest.raises(sw.SpanwindError, match=match):
            sw.Case.from_arrays(**{**ok, **over})

    # NaN in a scalar or a list is named by its field path, not a JSON column.
    refused(r"my FE model: members\[0\]\.width_m: nan; expected a finite number",
            members=_members(table, width_m=float("nan")))
    refused(r"my FE model: site\.turbulence\.iu: nan",
            site={**ok["site"], "turbulence": {"model": "esdu85020", "iu": float("nan")}})
    f = freqs.copy(); f[3] = np.nan
    refused(r"frequencies_hz\[3\]: nan; expected finite frequencies in Hz", frequencies_hz=f)
    refused(r"damping_ratio: nan", damping_ratio=float("nan"))
    # NaN in a shape: one message at the cell, no false "zero shape" or "modal mass" after it.
    s = shapes.copy(); s[0, 1, 0] = np.nan
    with pytest.raises(sw.SpanwindError) as e:
        sw.Case.from_arrays(**{**ok, "mode_shapes": s})
    assert "mode_shapes[0, 1, 0] (node 1, eta, mode 1): nan" in str(e.value)
    assert "zero at every node" not in str(e.value) and "modal mass" not in str(e.value)
    # Text where numbers go, in either place, is refused alike.
    refused(r"frequencies_hz: holds text values; expected frequencies in Hz",
            frequencies_hz=[str(v) for v in freqs])
    refused(r"members\[0\]\.width_m.*expected", members=_members(table, width_m="30"))
    # Members as a dict, a member that is not a dict.
    refused(r"members: a dict; expected a list of dicts", members={"kind": "deck"})
    refused(r"members\[0\]: a str; expected a dict", members=["deck"])
    # No "(line N)" of an internal document in any message.
    with pytest.raises(sw.SpanwindError) as e:
        sw.Case.from_arrays(**{**ok, "members": _members(table, width_m=[1, 2])})
    assert "line" not in str(e.value) and "members[0].width_m" in str(e.value)
    # Arguments of the analyses: a negative seed, a text index, a scalar where a list goes.
    c = sw.Case.from_arrays(**ok)
    with pytest.raises(sw.SpanwindError, match=r"seed: -1; expected a whole number ≥ 0"):
        sw.synth(c, 20.0, duration_s=60.0, seed=-1)
    assert len(c.with_speeds(30.0).wind_speeds_m_s) == 1
    with pytest.raises(sw.SpanwindError, match=r"pk_step_m_s: 'big'"):
        c.flutter(pk_step_m_s="big")


def test_errors_pickle_through_a_process_pool():
    import pickle
    e = sw.SpanwindError("case.toml: members[0].width_m: -3 is out of range")
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is sw.SpanwindError and str(back) == str(e)


def test_cases_pickle_and_work_in_a_process_pool(data):
    import pickle
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing

    loaded = sw.Case.load(data / "flat-plate/case.toml").with_speeds([40.0, 60.0])
    ids, xyz, shapes, freqs, masses, table = twelve_mode_arrays(data)
    built = _from(data, _members(table))
    for c in (loaded, built):
        back = pickle.loads(pickle.dumps(c))
        assert back.title == c.title
        np.testing.assert_array_equal(back.mode_shapes, c.mode_shapes)
        np.testing.assert_array_equal(back.wind_speeds_m_s, c.wind_speeds_m_s)
    # A bad value raised in a worker reaches the caller with its message.
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        onset = pool.submit(_onset, loaded).result()
        assert onset == loaded.flutter(pk_only=True).speed_m_s
        with pytest.raises(sw.SpanwindError, match="pk_step_m_s"):
            pool.submit(_onset, loaded, "big").result()


def _onset(case, step=2.0):
    return case.flutter(pk_only=True, pk_step_m_s=step).speed_m_s


@pytest.mark.parametrize("field,flag,value", [
    ("speed_m_s", "--speed", 1e300), ("speed_m_s", "--speed", 0.0),
    ("duration_s", "--duration", 1e-3), ("duration_s", "--duration", 1e30),
    ("dt_s", "--dt", 100.0), ("dt_s", "--dt", 1e-9),
    ("max_memory_gib", "--max-memory", 1e9),
])
def test_a_synthesis_request_is_checked_once_the_cli_and_python_say_the_same(cli, data, tmp_path, field, flag, value):
    """One table of bad values for both front ends: the library checks the request, each
    front end only names the field its own way."""
    case = data / "flat-plate/case.toml"
    kw = {"speed_m_s": 20.0, "duration_s": 60.0, "dt_s": 0.1, "max_memory_gib": 8.0, field: value}
    args = {"--speed": 20.0, "--duration": 60.0, "--dt": 0.1, "--max-memory": 8.0, flag: value}
    p = cli("synth", case, *[str(x) for kv in args.items() for x in kv], "--out", tmp_path / "f.csv",
            check=False)
    assert p.returncode == 2
    line = [l for l in p.stderr.splitlines() if l.startswith(flag + ":")]
    assert line, p.stderr
    expected = line[0].split("; expected ", 1)[1]
    c = sw.Case.load(case)
    with pytest.raises(sw.SpanwindError) as e:
        sw.synth(c, kw["speed_m_s"], kw["duration_s"], kw["dt_s"], max_memory_gib=kw["max_memory_gib"])
    msg = str(e.value)
    assert msg.startswith(field + ":") and msg.split("; expected ", 1)[1] == expected, (msg, line)
    assert line[0][len(flag):] == msg[len(field):]
    assert not (tmp_path / "f.csv").exists()


@pytest.mark.parametrize("value", [0.0, -1.0, 1e300, 20.0])
def test_a_flutter_request_is_checked_once_the_cli_and_python_say_the_same(cli, data, value):
    case = data / "flat-plate/case.toml"
    p = cli("flutter", case, "--pk-only", "--pk-step", str(value), check=False)
    assert p.returncode == 2
    line = [l for l in p.stderr.splitlines() if l.startswith("--pk-step:")][0]
    with pytest.raises(sw.SpanwindError) as e:
        sw.Case.load(case).flutter(pk_only=True, pk_step_m_s=value)
    assert str(e.value) == "pk_step_m_s" + line[len("--pk-step"):]


def test_flutter_warnings_are_the_clis(cli, data):
    import json as _json
    case = data / "flat-plate/case.toml"
    js = _json.loads(cli("flutter", case, "--json").stdout)
    r = sw.Case.load(case).flutter()
    assert r.warnings == js["warnings"] == []
