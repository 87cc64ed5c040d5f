"""Ctrl-C and progress=False stop a running call promptly; the input is untouched."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import pointjet as pj
from conftest import noisy_sphere


@pytest.fixture(scope="module")
def big():
    return noisy_sphere(60000, noise=0.01)


@pytest.fixture
def python_sigint():
    # Ctrl-C at a terminal always reaches Python's handler, but a process that a
    # non-interactive shell starts in the background inherits SIGINT ignored, and Python
    # then installs no handler: give it the default one for the test.
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def test_ctrl_c_raises_keyboard_interrupt_promptly(big, python_sigint):
    before = big.copy()
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        pj.denoise(big, backend="cpu")
    elapsed = time.monotonic() - start
    timer.join()
    # A full run takes many seconds; the cancel lands within about a second of Ctrl-C.
    assert elapsed < 2.0
    np.testing.assert_array_equal(big, before)


def test_progress_false_cancels_promptly(big):
    before = big.copy()
    calls = []
    stopped = {}

    def stop_after_half_a_second(stage, fraction):
        calls.append(stage)
        if time.monotonic() - start > 0.5:
            stopped.setdefault("at", time.monotonic())
            return False
        return None

    start = time.monotonic()
    with pytest.raises(pj.Cancelled):
        pj.denoise(big, backend="cpu", progress=stop_after_half_a_second)
    assert time.monotonic() - stopped["at"] < 1.0
    assert "points" not in calls
    np.testing.assert_array_equal(big, before)


def test_exception_in_progress_propagates(big):
    def boom(stage, fraction):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        pj.jets(big, backend="cpu", progress=boom)


def test_a_call_after_a_cancel_works():
    r = pj.jets(noisy_sphere(500), backend="cpu")
    assert len(r) == 500
