"""Ctrl-C during long calls: the call runs with the GIL released and ends soon after SIGINT with
KeyboardInterrupt; the interpreter goes on (the next call works). Each case runs a child interpreter,
waits for it to start the call, sends SIGINT and times how long the call takes to stop."""
import json
import signal
import subprocess
import sys
import time

import pytest

from conftest import SOURCE_DIR, examples

CHILD = r"""
import json, sys, threading, time
import m2r
{setup}
ticks = []
def tick():  # runs only while the call has released the GIL
    while True:
        ticks.append(time.monotonic())
        time.sleep(0.01)
threading.Thread(target=tick, daemon=True).start()
print("started", flush=True)
t0 = time.monotonic()
try:
    {call}
    print(json.dumps({{"outcome": "returned", "seconds": time.monotonic() - t0}}), flush=True)
except KeyboardInterrupt:
    t1 = time.monotonic()
    during = sum(1 for t in ticks if t0 < t < t1)
    {after}
    print(json.dumps({{"outcome": "interrupted", "seconds": t1 - t0, "ticks": during, "after": "ok"}}), flush=True)
"""


def run_interrupted(python_env, setup, call, after="pass", wait=1.0):
    code = CHILD.format(setup=setup, call=call, after=after)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=python_env, cwd=str(SOURCE_DIR))
    try:
        assert p.stdout.readline().strip() == "started", p.stderr.read()
        time.sleep(wait)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=20)
        stopped = time.monotonic() - sent
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, err
    result = json.loads(out.strip().splitlines()[-1])
    assert result["outcome"] == "interrupted", f"the call finished before SIGINT: {result}"
    assert stopped < 5, f"took {stopped:.2f} s to stop after SIGINT"
    # Another thread ran during the call: the GIL was released.
    assert result["ticks"] >= 10, result
    return result


def test_enumeration_stops_on_sigint(python_env):
    run_interrupted(python_env, "", "m2r.enumerate_counts(12, level='non_isomorphic', threads=2)",
                    after="assert m2r.enumerate_counts(3)['non_isomorphic'] > 0")


def test_representative_iterator_stops_on_sigint(python_env):
    run_interrupted(python_env, "", "list(m2r.representatives(11, level='non_isomorphic'))")


def test_simulation_stops_on_sigint(python_env, m2r_cli, tmp_path):
    world = tmp_path / "wander.yaml"
    m2r_cli("world", "--random", 300, "--seed", 4, "--group", 0, "--behaviour", "wander", "-o", world)
    rec = tmp_path / "rec.jsonl"
    setup = f"w = m2r.load_world({str(world)!r})"
    run_interrupted(python_env, setup, f"m2r.simulate(w, duration=1000, record={str(rec)!r})",
                    after=f"assert m2r.read_recording({str(rec)!r}).end['modules'] == 300")


def test_planning_stops_on_sigint(python_env):
    # Six free modules towards the snake: the search runs to its time limit (no plan within 10 s here).
    setup = (f"start = m2r.load_scene({examples('scenes', 'six-free.yaml')!r}); "
             f"goal = m2r.load_scene_or_assembly({examples('assemblies', 'snake.yaml')!r})")
    run_interrupted(python_env, setup, "m2r.plan(start, goal, time_limit=300)", wait=1.5)
