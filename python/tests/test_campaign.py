"""Distributed verification campaigns on a LocalCluster of two worker processes: the merged
report is the serial `spanwind verify` report byte for byte, an interrupted campaign resumes
without recomputing, a killed worker costs only its tasks, a failing task is reported with its
case, speed and seeds, and a bad case is rejected before anything is submitted."""

import json
import os
import signal
import threading
import time

import pytest
from dask.distributed import Client, LocalCluster

import spanwind as sw
from spanwind.campaign import Campaign, CaseSpec, run_task

SPEEDS = [6.0, 10.0]
SEEDS = [1, 2, 3, 4]


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def campaign(data, **kw):
    args = dict(
        cases=[CaseSpec(file=str(data / "typical-section/case.toml"), speeds_m_s=SPEEDS,
                        name="typical")],
        seeds=SEEDS, record_s=100.0, dt_s=0.2, checks=["buffeting", "flutter"],
        seeds_per_task=1, name="test",
    )
    args.update(kw)
    return Campaign(**args)


def test_the_merged_report_is_the_serial_clis(cli, data, tmp_path, client):
    a = tmp_path / "serial"
    cli("verify", data / "typical-section/case.toml", "--speeds", "6,10", "--seeds", 4,
        "--record", 100, "--dt", 0.2, "--checks", "buffeting,flutter", "--out", a, check=False)
    r = campaign(data).run(tmp_path / "store", client=client, progress=False)
    assert not r.failures and not r.missing
    assert len(r.computed) == len(SPEEDS) * len(SEEDS) + 1
    b = tmp_path / "store" / "reports" / "typical"
    for name in ("verify.json", "verify.md"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    # The columnar result set: one row per record with its RMS per output DOF.
    t = r.records_table(tmp_path / "store").to_pylist()
    recs = [x for x in t if x["kind"] == "records"]
    assert sorted((x["speed_m_s"], x["seed"]) for x in recs) == sorted(
        (u, s) for u in SPEEDS for s in SEEDS)
    v = json.loads((a / "verify.json").read_text())
    line = v["buffeting"][0]
    got = sorted((x["seed"], x["rms"]) for x in recs if x["speed_m_s"] == line["speed_m_s"])
    assert [g[1][1] for g in got] == line["records"]  # η of the output node, seed order


def test_an_interrupted_campaign_resumes_without_recomputing(data, tmp_path, client):
    store = tmp_path / "store"
    first = campaign(data).run(store, client=client, progress=False)
    gone = sorted(os.listdir(store / "tasks"))[:3]
    for n in gone:
        os.remove(store / "tasks" / n)
    again = campaign(data).run(store, client=client, progress=False)
    assert sorted(again.computed) == sorted(n[: -len(".parquet")] for n in gone)
    assert again.verifications[0].report == first.verifications[0].report
    # Nothing left to do: nothing computed, the same report.
    third = campaign(data).run(store, client=client, progress=False)
    assert third.computed == [] and third.verifications[0].report == first.verifications[0].report
    # Another campaign in the same store is refused.
    with pytest.raises(sw.SpanwindError, match="another campaign"):
        campaign(data, seeds=[1, 2]).run(store, client=client, progress=False)


def test_a_killed_worker_costs_only_its_tasks(data, tmp_path):
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    client = Client(cluster)
    try:
        camp = campaign(data, cases=[CaseSpec(file=str(data / "typical-section/case.toml"),
                                              speeds_m_s=[4.0, 6.0, 8.0, 10.0], name="typical")],
                        seeds=[1, 2, 3, 4, 5, 6], record_s=400.0, checks=["buffeting"])
        store = tmp_path / "store"
        out = {}
        th = threading.Thread(target=lambda: out.setdefault(
            "r", camp.run(store, client=client, progress=False)))
        th.start()
        pids = client.run(os.getpid)
        t0 = time.time()
        while not (store / "tasks").exists() or not os.listdir(store / "tasks"):
            assert time.time() - t0 < 120, "no task finished"
            time.sleep(0.05)
        victim = sorted(pids.values())[0]
        os.kill(victim, signal.SIGKILL)
        th.join(timeout=600)
        r = out["r"]
        assert not r.failures and not r.missing
        serial = sw.Case.load(data / "typical-section/case.toml").verify(
            [4.0, 6.0, 8.0, 10.0], checks=["buffeting"], seeds=6, record_s=400.0, dt_s=0.2)
        assert r.verifications[0].report == serial.report
        assert victim not in client.run(os.getpid).values()
    finally:
        client.close()
        cluster.close()


def _poison(file, plan):
    """Runs on a worker: its cached setup of one case raises (a worker-side fault)."""
    import spanwind.campaign as c

    class Broken:
        def records(self, *a):
            raise RuntimeError("injected fault")

    c._SETUPS[(file, plan)] = Broken()


def test_a_failing_task_is_reported_and_the_others_finish(data, tmp_path, client):
    other = tmp_path / "other.toml"
    text = (data / "typical-section/case.toml").read_text()
    # The same section in another file: a second case whose tasks are poisoned.
    other.write_text(text.replace('reference_height_m = 50.0', 'reference_height_m = 50.0  # copy'))
    # Its relative CSV paths must still resolve: copy the section table beside it.
    (tmp_path / "section.csv").write_text((data / "typical-section/section.csv").read_text())
    camp = campaign(data, cases=[
        CaseSpec(file=str(data / "typical-section/case.toml"), speeds_m_s=SPEEDS, name="good"),
        CaseSpec(file=str(other), speeds_m_s=[6.0], name="bad")], checks=["buffeting"])
    tasks = camp.tasks()
    bad = [t for t in tasks if t["case_index"] == 1][0]
    client.run(_poison, bad["file"], bad["plan"])
    try:
        r = camp.run(tmp_path / "store", client=client, progress=False)
    finally:
        client.restart()  # clean workers for the other tests
    assert len(r.failures) == len(SEEDS)
    f = r.failures[0]
    assert f.case == str(other) and f.speed_m_s == 6.0 and f.seeds
    assert "injected fault" in str(f) and "6.0 m/s" in str(f) and "seeds" in str(f)
    assert 0 in r.verifications and 1 not in r.verifications
    assert (tmp_path / "store" / "reports" / "good" / "verify.md").exists()


def test_a_bad_case_is_rejected_before_anything_is_submitted(data, tmp_path, client):
    bad = tmp_path / "bad.toml"
    bad.write_text((data / "typical-section/case.toml").read_text().replace(
        "width_m = ", "width_m = -", 1))
    camp = campaign(data, cases=[CaseSpec(file=str(data / "typical-section/case.toml"),
                                          speeds_m_s=[6.0]),
                                 CaseSpec(file=str(bad), speeds_m_s=[6.0])])
    with pytest.raises(sw.SpanwindError, match="width_m"):
        camp.run(tmp_path / "store", client=client, progress=False)
    assert not (tmp_path / "store").exists()


def test_a_campaign_file(data, tmp_path):
    p = tmp_path / "campaign.toml"
    p.write_text(f'''
name = "from a file"
seeds = 3
record_s = 100.0
dt_s = 0.2
checks = ["buffeting", "flutter"]
seeds_per_task = 2
[[cases]]
file = "{data / 'typical-section/case.toml'}"
speeds_m_s = [6.0, 10.0]
''')
    c = Campaign.load(p)
    t = c.tasks()
    assert [x["kind"] for x in t].count("records") == 2 * 2  # seeds [1, 2], [3]
    assert [x["seeds"] for x in t if x["kind"] == "records"][:2] == [[1, 2], [3]]
    p.write_text("nonsense = 1\n")
    with pytest.raises(sw.SpanwindError, match="nonsense"):
        Campaign.load(p)
    # A task runs the same anywhere: here, in this process.
    rec = run_task(t[0])
    assert len(rec) == 2 and json.loads(rec[0])["seed"] == 1


def test_a_campaign_sized_by_resolution_runs_the_seeds_the_serial_sizing_chooses(data, tmp_path, client):
    # resolve=0.2 on the flat plate at 40 m/s: the campaign's plan is the one
    # Case.verify(resolve=0.2) sizes, and its merged lines are that run's, every one at 20 %.
    c = Campaign(cases=[CaseSpec(file=str(data / "flat-plate/case.toml"), speeds_m_s=[40.0],
                                 name="plate")],
                 checks=["buffeting"], resolve=0.2, seeds_per_task=4, name="sized")
    r = c.run(tmp_path / "store", client=client, progress=False)
    assert not r.failures and not r.missing
    serial = sw.Case.load(data / "flat-plate/case.toml").verify([40.0], checks=["buffeting"],
                                                              resolve=0.2)
    plan = json.loads(c._plans[0])
    assert len(plan["seeds"]) == serial.report["resolve"]["seeds"] >= 8
    assert plan["record_s"] == serial.report["resolve"]["record_s"]
    merged = r.verifications[0].report
    assert merged["buffeting"] == serial.report["buffeting"]
    assert all(line["resolution"] <= 0.2 + 1e-12 for line in merged["buffeting"])


def test_a_bad_resolution_is_refused_before_anything_runs(data):
    for bad in ("2%", 0.0, 5.0, True):
        c = Campaign(cases=[CaseSpec(file=str(data / "flat-plate/case.toml"),
                                     speeds_m_s=[40.0])],
                     checks=["buffeting"], resolve=bad, name="bad")
        with pytest.raises(sw.SpanwindError, match="resolve"):
            c.tasks()


def test_a_campaign_file_with_a_bad_value_exits_2_with_a_located_message(data, tmp_path, capsys):
    from spanwind.campaign import main
    p = tmp_path / "campaign.toml"
    for bad, said in (('record_s = "long"', "record_s: 'long'; expected a record length in s"),
                      ('seeds = "x"', "seeds: 'x'; expected a count N"),
                      ("seeds = [1, -2]", "seeds[1]: -2; expected a whole-number seed")):
        p.write_text(f'''
{bad}
checks = ["buffeting"]
[[cases]]
file = "{data / 'typical-section/case.toml'}"
speeds_m_s = [6.0]
''')
        assert main([str(p), "--store", str(tmp_path / "store")]) == 2
        assert said in capsys.readouterr().err
        assert not (tmp_path / "store").exists()
