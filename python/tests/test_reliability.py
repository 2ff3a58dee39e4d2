"""Guards that must hold on real runs: the memory a synthesis is refused by bounds the peak it
would reach (measured on the process itself, independently of the estimate's formula)."""

import re
import subprocess
import sys

import pytest

from conftest import REPO, _cli

_PEAK = (
    "import resource, subprocess, sys\n"
    "p = subprocess.run(sys.argv[1:], capture_output=True)\n"
    "assert p.returncode == 0, p.stderr\n"
    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
)


@pytest.mark.skipif(sys.platform != "linux", reason="ru_maxrss is in KiB on Linux")
@pytest.mark.parametrize("case,duration", [
    ("flat-plate/case.toml", "20000"),        # two points: the Markov chain's states dominate
    ("flat-plate/case.toml", "60000"),
    ("suspension-12-modes/case.toml", "1200"),  # 71 points, ESDU coherence: the dense path
])
def test_the_synthesis_memory_estimate_bounds_the_measured_peak(cli, data, tmp_path, case, duration):
    args = ["synth", data / case, "--speed", "40", "--duration", duration, "--format", "bin",
            "--out", tmp_path / "f.bin"]
    refused = cli(*args, "--max-memory", "0.001", check=False)
    assert refused.returncode == 2, refused.stderr
    need_gib = float(re.search(r"need about ([0-9.]+) GiB", refused.stderr).group(1))
    # The peak of a fresh child only (a session-wide maximum would mix in other tests' runs).
    out = subprocess.run([sys.executable, "-c", _PEAK, str(_cli()), *map(str, args)],
                         capture_output=True, text=True, cwd=REPO, check=True).stdout
    peak_gib = int(out.strip()) / 2**20
    assert peak_gib <= need_gib, (peak_gib, need_gib)
    # And the estimate is a bound, not a refusal of everything: within 4× of the peak.
    assert need_gib <= 4 * peak_gib + 0.05, (peak_gib, need_gib)
