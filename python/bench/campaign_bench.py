"""Campaign throughput: the serial `Case.verify` against the same plan as a campaign on a
LocalCluster, tasks per second and the overhead per task (run by hand; the numbers are in the
README). python python/bench/campaign_bench.py [WORKERS]"""

import pathlib
import sys
import tempfile
import time

from dask.distributed import Client, LocalCluster

import spanwind as sw
from spanwind.campaign import Campaign, CaseSpec

DATA = pathlib.Path(__file__).resolve().parents[2] / "data"
CASE = DATA / "typical-section" / "case.toml"
SPEEDS = [4.0, 6.0, 8.0, 10.0]
SEEDS = list(range(1, 9))
RECORD, DT = 600.0, 0.1


def main():
    workers = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    t = time.perf_counter()
    serial = sw.Case.load(CASE).verify(SPEEDS, checks=["buffeting"], seeds=len(SEEDS),
                                       record_s=RECORD, dt_s=DT)
    t_serial = time.perf_counter() - t
    print(f"serial verify: {len(SPEEDS) * len(SEEDS)} records in {t_serial:.2f} s")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    client = Client(cluster)
    try:
        for per_task in (1, 4):
            camp = Campaign(cases=[CaseSpec(file=str(CASE), speeds_m_s=SPEEDS)], seeds=SEEDS,
                            record_s=RECORD, dt_s=DT, checks=["buffeting"],
                            seeds_per_task=per_task, name="bench")
            with tempfile.TemporaryDirectory() as d:
                t = time.perf_counter()
                r = camp.run(d, client=client, progress=False, reports=False)
                wall = time.perf_counter() - t
            n = len(r.computed)
            assert r.verifications[0].report == serial.report
            overhead = (wall * workers - t_serial) / n
            print(f"{workers} workers, {per_task} seed(s) per task: {n} tasks in {wall:.2f} s, "
                  f"{n / wall:.1f} tasks/s, speed-up {t_serial / wall:.2f}x, overhead "
                  f"{1e3 * overhead:.0f} ms per task (worker-seconds beyond the serial work)")
    finally:
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
