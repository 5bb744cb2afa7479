"""The GIL is released during C calls (threads run meshes in parallel, with the same results as
serial runs), and Ctrl-C cancels a long run, raising KeyboardInterrupt with the mesh usable."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

import gcfseg

from conftest import big_mesh, load_arrays, sample_meshes, shared_meshes


def second_mesh():
    """A second, different mesh for the thread test: armadillo (43k vertices) when the shared
    collection is there, else pymeshlab's 28k bunny."""
    for p in shared_meshes():
        if p.name == "armadillo.obj":
            return load_arrays(p)
    return load_arrays(sample_meshes()[0])


def timed_segment(arrays, reports=None, **params):
    """Segments a new mesh; returns labels, Fiedler vector and the call's (start, end)."""
    m = gcfseg.Mesh(*arrays)
    progress = None if reports is None else (lambda f, s: reports.append(time.perf_counter()))
    start = time.perf_counter()
    labels = m.fiedler_segment(progress=progress, **params)
    end = time.perf_counter()
    return labels, m.fiedler_vector(), (start, end)


def test_two_threads_give_the_serial_results_and_overlap():
    """Two meshes in two threads: the same labels and Fiedler vectors as serial runs, and the
    two C calls overlap: one thread's progress reports (Python code, which needs the GIL) run
    while the other thread is inside its C call. Were the GIL held during a call, no other
    Python code could run until it returned. The speed-up is printed, not asserted: it depends
    on what else the machine runs."""
    jobs = [(big_mesh(), dict(k=4)), (second_mesh(), dict(k=3, weights="cotangent"))]
    serial = [timed_segment(a, **p) for a, p in jobs]
    serial_time = sum(e - s for _, _, (s, e) in serial)

    results = [None, None]
    reports = [[], []]
    barrier = threading.Barrier(2)

    def work(i):
        barrier.wait()
        results[i] = timed_segment(jobs[i][0], reports[i], **jobs[i][1])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    t = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    wall = time.perf_counter() - t
    for (labels, fiedler, _), (s_labels, s_fiedler, _) in zip(results, serial):
        np.testing.assert_array_equal(labels, s_labels)
        np.testing.assert_array_equal(fiedler, s_fiedler)
    during_other = 0
    for mine, other in ((0, 1), (1, 0)):
        start, end = results[other][2]
        during_other += int(np.sum((np.array(reports[mine]) > start) & (np.array(reports[mine]) < end)))
    assert during_other >= 3, "no progress report ran while the other thread was in its C call"
    print(f"\nthreads: {wall:.2f} s wall for {serial_time:.2f} s of serial work "
          f"(speed-up {serial_time / wall:.2f}, load average {os.getloadavg()[0]:.1f}); "
          f"{during_other} reports ran during the other thread's call")


def test_the_main_thread_runs_python_during_a_call():
    """While a worker thread is inside the C call, the main thread keeps executing bytecode
    (no long gap between its heartbeats): the GIL is not held by the call."""
    m = gcfseg.Mesh(*big_mesh())
    started = threading.Event()
    done = threading.Event()

    failures = []

    def worker():
        started.set()
        try:
            m.fiedler_segment()
        except BaseException as e:  # reported below
            failures.append(e)
        finally:
            done.set()

    t = threading.Thread(target=worker)
    t.start()
    started.wait()
    beats = [time.perf_counter()]
    while not done.is_set():
        x = 0
        for i in range(2000):
            x += i
        beats.append(time.perf_counter())
    t.join()
    assert not failures, failures
    duration = beats[-1] - beats[0]
    assert duration > 0.3, "the call was too short to tell"
    assert max(np.diff(beats)) < 0.25 * duration, max(np.diff(beats))
    assert len(beats) > 100


# -- Ctrl-C ---------------------------------------------------------------------------------------

def _kill_when(event: threading.Event, delay: float = 0.0):
    def run():
        event.wait(30)
        time.sleep(delay)
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def test_sigint_from_another_thread_cancels_and_raises_keyboard_interrupt():
    arrays = big_mesh()
    expected = gcfseg.Mesh(*arrays).fiedler_segment(k=3)

    m = gcfseg.Mesh(*arrays)
    first_report = threading.Event()
    reports = []

    def progress(fraction, stage):
        reports.append((fraction, stage))
        if stage == "lanczos":
            first_report.set()

    killer = _kill_when(first_report)
    with pytest.raises(KeyboardInterrupt) as info:
        m.fiedler_segment(k=3, progress=progress)
    killer.join(5)
    assert isinstance(info.value.__cause__, gcfseg.CancelledError)
    first = next(i for i, (_, stage) in enumerate(reports) if stage == "lanczos")
    assert len(reports) <= first + 3, reports  # stopped within a report or two of the signal
    assert reports[-1][1] == "lanczos"  # long before the profile stage
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    with pytest.raises(gcfseg.NotReadyError):
        m.labels()
    np.testing.assert_array_equal(m.fiedler_segment(k=3), expected)  # usable, same result


def test_sigint_without_a_progress_argument_keeps_earlier_results():
    """No progress= given: the binding still watches for Ctrl-C during the call."""
    m = gcfseg.Mesh(*big_mesh())
    earlier = m.fiedler_segment(k=2)  # unit weights
    go = threading.Event()
    killer = _kill_when(go, delay=0.3)
    go.set()
    with pytest.raises(KeyboardInterrupt):
        m.fiedler_segment(k=4, weights="cotangent")  # not cached: a full second of work
    killer.join(5)
    np.testing.assert_array_equal(m.labels(), earlier)
    assert m.segment_count == 2
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_raise_signal_inside_the_callable():
    m = gcfseg.Mesh(*load_arrays(sample_meshes()[0]))

    def progress(fraction, stage):
        if stage == "lanczos":
            signal.raise_signal(signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        m.fiedler_segment(progress=progress)
    m.fiedler_segment()
    assert m.segment_count == 3


def test_a_custom_sigint_handler_is_left_alone():
    """Only Python's default handler is replaced during a call; a program's own handler keeps
    receiving SIGINT and the call runs to its end."""
    seen = []
    previous = signal.signal(signal.SIGINT, lambda s, f: seen.append(s))
    try:
        m = gcfseg.Mesh(*load_arrays(sample_meshes()[0]))

        def progress(fraction, stage):
            if stage == "lanczos" and not seen:
                signal.raise_signal(signal.SIGINT)

        m.fiedler_segment(progress=progress)
        assert seen == [signal.SIGINT] and m.segment_count == 3
    finally:
        signal.signal(signal.SIGINT, previous)


def test_progress_reports_and_tqdm(capsys):
    m = gcfseg.Mesh(*load_arrays(sample_meshes()[0]))
    reports = []
    assert m.fiedler_segment(progress=lambda f, s: reports.append((f, s))) is not None
    fractions = [f for f, _ in reports]
    assert fractions == sorted(fractions) and 0.0 <= fractions[0] and fractions[-1] == 1.0
    assert [s for _, s in reports][-1] == "labels"
    assert {"laplacian", "factorize", "lanczos", "profile"} <= {s for _, s in reports}
    pytest.importorskip("tqdm")
    for arg in (True, "tqdm"):
        m2 = gcfseg.Mesh(*load_arrays(sample_meshes()[0]))
        np.testing.assert_array_equal(m2.fiedler_segment(progress=arg), m.labels())
        err = capsys.readouterr().err
        assert "%" in err and "lanczos" in err
