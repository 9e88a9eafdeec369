"""Ctrl-C stops a long solve: KeyboardInterrupt within a second, and the next solve is clean."""

import signal
import subprocess
import sys
import textwrap
import time

from conftest import REPO

# A closed walk through pcb442's 442 cities: about 20 s of branch and cut here.
SCRIPT = textwrap.dedent(
    """
    import sys, time, agvplan
    g = agvplan.Graph.read(sys.argv[1])
    print("ready", flush=True)
    started = time.perf_counter()
    try:
        agvplan.solve(g, "1", "1", "all", objective="distance")
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", round(time.perf_counter() - started, 3), flush=True)
    # The request ended with the call: the next solve runs to its optimum.
    small = agvplan.Graph.read(sys.argv[2])
    print(agvplan.solve(small, "1", "1", "all", objective="distance").distance, flush=True)
    """
)


def test_ctrl_c_interrupts_a_long_solve():
    pcb442 = REPO / "instances" / "tsplib" / "pcb442.tsp"
    berlin = REPO / "instances" / "tsplib" / "berlin52.tsp"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(pcb442), str(berlin)],
                            stdout=subprocess.PIPE, text=True, cwd=REPO)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(2.0)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    first = proc.stdout.readline().split()
    latency = time.perf_counter() - sent
    rest = proc.stdout.read().split()
    assert proc.wait(timeout=60) == 0
    assert first[0] == "interrupted", first
    # Noticed within a second of the signal (the searches check every few milliseconds).
    assert latency < 1.0, latency
    assert rest == ["7542.0"]
