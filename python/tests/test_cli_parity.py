"""The Python package gives the command line's results: the same files byte for byte where
the path is the same (the report layer is the library's, shared by both)."""

import json
import pathlib

import numpy as np
import pytest

import spanwind as sw

CASES = ["typical-section/case.toml", "flat-plate/case.toml", "suspension-12-modes/uniform.toml"]


def _files(d: pathlib.Path):
    # The folder's lock names the process that held it: not an output.
    return sorted(p.name for p in d.iterdir() if p.name != ".spanwind.lock")


@pytest.mark.parametrize("case", CASES)
def test_run_writes_the_same_files_as_the_cli(cli, data, tmp_path, case):
    a, b = tmp_path / "cli", tmp_path / "py"
    cli("run", data / case, "--out", a)
    sw.Case.load(data / case).sweep().write(b)
    assert _files(a) == _files(b)
    assert "INCOMPLETE" not in _files(b)
    for name in _files(a):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.mark.parametrize("case", CASES)
def test_arrays_equal_the_cli_tables(cli, data, tmp_path, case):
    """The arrays are the numbers in rms.csv and modes.csv (not only the same files)."""
    cli("run", data / case, "--out", tmp_path)
    r = sw.Case.load(data / case).sweep()
    rows = (tmp_path / "rms.csv").read_text().splitlines()[1:]
    dofs = {d: k for k, d in enumerate(sw.DOFS)}
    nodes = {int(n): k for k, n in enumerate(r.node_ids)}
    speeds = {float(u): k for k, u in enumerate(r.speeds_m_s)}
    for line in rows:
        c = line.split(",")
        i, n, d = speeds[float(c[0])], nodes[int(c[1])], dofs[c[2]]
        for g in range(3):
            want = float(c[3 + g]) if c[3 + g] else np.nan
            got = r.rms[i, n, d, g]
            assert (np.isnan(want) and np.isnan(got)) or want == got
    df = r.to_dataframe()
    assert len(df) == len(rows)
    modes = (tmp_path / "modes.csv").read_text().splitlines()[1:]
    for line in modes:
        u, m, f, z = line.split(",")
        k = int(np.flatnonzero(r.mode_speeds_m_s == float(u))[0])
        if f:
            assert r.modal_frequency_hz[k, int(m) - 1] == float(f)
            assert r.modal_damping[k, int(m) - 1] == float(z)


@pytest.mark.parametrize("case", CASES)
def test_flutter_json_is_the_cli_json(cli, data, case):
    out = cli("flutter", data / case, "--json").stdout
    f = sw.Case.load(data / case).flutter()
    assert out == f.to_json() + "\n"
    d = json.loads(out)
    assert f.speed_m_s == d["speed_m_s"] and f.mode == d["mode"]
    text = cli("flutter", data / case).stdout
    assert text == str(f)


def test_synth_is_the_cli_field_for_the_same_seed(cli, data, tmp_path):
    case = data / "suspension-12-modes/uniform.toml"
    out = tmp_path / "field.csv"
    cli("synth", case, "--speed", 30, "--duration", 60, "--dt", 0.2, "--seed", 7, "--out", out)
    f = sw.synth(sw.Case.load(case), 30.0, 60.0, 0.2, seed=7)
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    header = out.read_text().splitlines()[0].split(",")
    n = len(f.node)
    assert header[1 : 1 + n] == [f"u_{k}" for k in f.node]
    assert table.shape == (f.u.shape[1], 1 + 2 * n)
    assert np.allclose(table[:, 0], f.time_s)
    # The CLI prints six decimals: equal to its printed precision.
    assert np.max(np.abs(table[:, 1 : 1 + n].T - f.u)) <= 5.000001e-7
    assert np.max(np.abs(table[:, 1 + n :].T - f.w)) <= 5.000001e-7
    assert f.seed == 7 and f.report["seed"] == 7
    # Another seed is another field.
    g = sw.synth(sw.Case.load(case), 30.0, 60.0, 0.2, seed=8)
    assert np.max(np.abs(g.u - f.u)) > 0.1


def test_rig_records_and_identification_are_the_clis(cli, data, tmp_path):
    rig_file = data / "karkinen-rig/rig.toml"
    a = tmp_path / "cli"
    cli("rig", rig_file, "--speeds", "2,6", "--repeats", 2, "--record", 4, "--out", a)
    recs = sw.rig(rig_file, [2.0, 6.0], repeats=2, record_s=4.0)
    cli_recs = sorted(a.glob("record_*.csv"))
    assert len(recs) == len(cli_recs) == 4
    for r, p in zip(recs, cli_recs):
        assert r.to_csv() == p.read_text()
    # identify: the CLI writes into the record folder; Python into a copy of it.
    b = tmp_path / "py"
    b.mkdir()
    for p in cli_recs:
        (b / p.name).write_text(p.read_text())
    table_cli = cli("identify", a).stdout
    ident = sw.identify(sw.read_records(b))
    table_py = ident.write(b)
    assert table_py == table_cli
    for name in ["identified.csv", "derivatives.csv", "accuracy.csv", "identify.json"]:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert ident.derivatives.shape == (4, 8) and ident.truth.shape == (4, 8)
    # The standard errors are the *_se columns of identified.csv (read independently here).
    import csv

    with open(a / "identified.csv") as f:
        rows_csv = list(csv.DictReader(f))
    se_csv = np.array([[float(r[f"{n}_se"]) for n in ident.names] for r in rows_csv])
    assert ident.standard_error is not None and ident.standard_error.shape == (4, 8)
    assert np.all(ident.standard_error > 0)
    np.testing.assert_allclose(ident.standard_error, se_csv, rtol=0, atol=5.1e-7)  # 6 decimals
    assert sw.identify(sw.read_records(b), method="iv").standard_error is None
    # Low noise, short records: the IV estimate is near the truth for the well-determined
    # derivatives (the README's accuracy campaign states the bounds; here a sanity margin).
    h1 = ident.derivatives[:, 0]
    assert np.all(np.sign(h1) == np.sign(ident.truth[:, 0]))


def test_verify_flutter_check_is_the_clis(cli, data, tmp_path):
    case = data / "typical-section/case.toml"
    a, b = tmp_path / "cli", tmp_path / "py"
    p = cli("verify", case, "--checks", "flutter", "--out", a, check=False)
    assert p.returncode in (0, 1), p.stderr
    v = sw.Case.load(case).verify(checks=["flutter"])
    v.write(b)
    assert (a / "verify.json").read_bytes() == (b / "verify.json").read_bytes()
    assert (a / "verify.md").read_bytes() == (b / "verify.md").read_bytes()
    assert v.passed == (p.returncode == 0)


@pytest.mark.parametrize("fmt", ["csv", "bin"])
def test_a_field_written_from_python_is_the_clis_file(cli, data, tmp_path, fmt):
    case = data / "typical-section/case.toml"
    a, b = tmp_path / f"cli.{fmt}", tmp_path / f"py.{fmt}"
    cli("synth", case, "--speed", 20, "--duration", 30, "--dt", 0.1, "--seed", 11,
        "--out", a, "--format", fmt)
    f = sw.synth(sw.Case.load(case), 20.0, 30.0, 0.1, seed=11)
    f.write(b, fmt)
    assert a.read_bytes() == b.read_bytes()
    ja = json.loads((tmp_path / f"cli.{fmt}.json").read_text())
    jb = json.loads((tmp_path / f"py.{fmt}.json").read_text())
    assert ja["report"] == jb["report"] and ja["points"] == jb["points"]
    assert jb["report"]["seed"] == 11
