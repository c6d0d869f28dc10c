"""Ctrl-C ends a fit cleanly: KeyboardInterrupt after the round in progress, nothing written;
and the fit runs without the GIL, so other Python threads go on meanwhile."""

import os
import signal
import subprocess
import sys
import threading
import time

import switchdyn

SCRIPT = r"""
import sys, switchdyn
out = sys.argv[1]
data = switchdyn.simulate_pendulum(frames=400)
def progress(round_, elbo, seconds):
    print("round", round_, flush=True)
try:
    model = switchdyn.fit([data], max_rounds=1000000, min_rounds=1000000, progress=progress)
    model.save(out)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
"""


def test_sigint_interrupts_a_fit_and_leaves_nothing(tmp_path):
    out = tmp_path / "never.sdm"
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, str(out)], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    try:
        for line in p.stdout:
            if line.startswith("round 3"):
                break
        p.send_signal(signal.SIGINT)
        rest = p.stdout.read()
        assert p.wait(timeout=120) == 3, rest
    finally:
        if p.poll() is None:
            p.kill()
    assert "interrupted" in rest and "finished" not in rest
    assert os.listdir(tmp_path) == []  # no model, no temporary file


def test_exception_in_progress_ends_the_fit():
    data = switchdyn.simulate_pendulum(frames=200)

    def stop(round_, elbo, seconds):
        if round_ == 2:
            raise KeyboardInterrupt

    try:
        switchdyn.fit([data], max_rounds=500, min_rounds=500, progress=stop)
    except KeyboardInterrupt:
        pass
    else:
        raise AssertionError("the fit ran on after its callback raised")


def test_fit_releases_the_gil():
    data = switchdyn.simulate_pendulum(frames=2000)
    done = threading.Event()
    thread = threading.Thread(target=lambda: (switchdyn.fit([data], max_rounds=40, min_rounds=40), done.set()))
    ticks = 0
    start = time.monotonic()
    thread.start()
    while thread.is_alive():
        ticks += 1
        time.sleep(0.002)
    thread.join()
    elapsed = time.monotonic() - start
    assert done.is_set()
    # With the GIL held through the fit this loop would not run until it ended.
    assert elapsed > 0.3, f"the fit took {elapsed:.3f} s: too short to tell"
    assert ticks >= 0.2 * elapsed / 0.002, (ticks, elapsed)


CHECKPOINTED = r"""
import sys, switchdyn
checkpoint, out = sys.argv[1], sys.argv[2]
data = switchdyn.simulate_pendulum(frames=400)
options = dict(seed=7, max_rounds=150, min_rounds=150, advanced={"prefit_rounds": 5})
def progress(round_, elbo, seconds):
    print("round", round_, flush=True)
try:
    switchdyn.fit([data], checkpoint=checkpoint, checkpoint_every=1000, progress=progress, **options)
    print("finished", flush=True)
except KeyboardInterrupt as e:
    print("interrupted:", e, flush=True)
    switchdyn.fit([data], resume=checkpoint, **options).save(out)
    switchdyn.fit([data], **options).save(out + ".straight")
    sys.exit(3)
"""


def test_sigint_with_a_checkpoint_writes_it_and_resume_gives_the_same_model(tmp_path):
    checkpoint, out = tmp_path / "fit.ck", tmp_path / "resumed.sdm"
    p = subprocess.Popen([sys.executable, "-c", CHECKPOINTED, str(checkpoint), str(out)], stdout=subprocess.PIPE,
                         text=True)
    try:
        for line in p.stdout:
            if line.startswith("round 12"):  # past the 5 rounds of pre-fit, which checkpoint nothing
                break
        p.send_signal(signal.SIGINT)
        rest = p.stdout.read()
        assert p.wait(timeout=300) == 3, rest
    finally:
        if p.poll() is None:
            p.kill()
    assert f"checkpoint written to {checkpoint}" in rest
    with open(out, "rb") as a, open(str(out) + ".straight", "rb") as b:
        assert a.read() == b.read()
