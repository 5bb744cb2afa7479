"""Every error path raises the right exception, with the library's status and message."""

from __future__ import annotations

import ctypes
import threading

import numpy as np
import pytest

import gcfseg
from gcfseg import _library as L
from gcfseg.errors import check

from conftest import box_mesh, data_meshes, load_arrays

STATUS_CLASSES = {
    1: gcfseg.NullPointerError,
    2: gcfseg.InvalidMeshError,
    3: gcfseg.InvalidArgumentError,
    4: gcfseg.NotReadyError,
    5: gcfseg.BufferTooSmallError,
    6: gcfseg.TooLargeError,
    7: gcfseg.NumericalFailureError,
    8: gcfseg.CancelledError,
    9: gcfseg.BusyError,
    10: gcfseg.InternalError,
}


@pytest.fixture()
def bunny():
    return load_arrays(data_meshes()[0])  # tests/data/bunny.off, 3485 vertices


def raises(cls, status):
    """pytest.raises for one status class, checking .status and the message."""
    class _Ctx:
        def __enter__(self):
            self._cm = pytest.raises(cls)
            self.info = self._cm.__enter__()
            return self.info

        def __exit__(self, *exc):
            out = self._cm.__exit__(*exc)
            e = self.info.value
            assert type(e) is cls
            assert e.status == status
            assert e.status_name == gcfseg.status_name(status)
            assert str(e).startswith(e.status_name)
            return out
    return _Ctx()


# -- the classes --------------------------------------------------------------------------------

def test_one_class_per_status_with_library_names():
    assert gcfseg.ERRORS_BY_STATUS == STATUS_CLASSES
    names = set()
    for status, cls in STATUS_CLASSES.items():
        assert issubclass(cls, gcfseg.GcfsegError) and cls.STATUS == status
        e = gcfseg.error_for_status(status, "why")
        assert type(e) is cls and e.status == status and e.message == "why"
        assert e.status_name == L.lib.gcfseg_status_str(status).decode()
        names.add(e.status_name)
    assert len(names) == 10
    unknown = gcfseg.error_for_status(99, "x")
    assert type(unknown) is gcfseg.GcfsegError and unknown.status_name == "unknown status"
    # Argument and mesh errors are also ValueErrors, as scipy/numpy users expect.
    assert issubclass(gcfseg.InvalidArgumentError, ValueError)
    assert issubclass(gcfseg.InvalidMeshError, ValueError)


def test_errors_pickle():
    import pickle

    e = gcfseg.InvalidArgumentError(3, "k must be at least 1")
    e2 = pickle.loads(pickle.dumps(e))
    assert type(e2) is type(e) and e2.status == 3 and e2.message == e.message


# -- Python-side validation (before any C call) ---------------------------------------------------

@pytest.mark.parametrize("vertices, faces, what", [
    (np.zeros((4, 2)), [[0, 1, 2]], "vertices must have shape"),
    (np.zeros(12), [[0, 1, 2]], "vertices must have shape"),
    (np.zeros((4, 3)), [[0, 1, 2, 3]], "faces must have shape"),
    (np.zeros((4, 3)), [0, 1, 2], "faces must have shape"),
    (np.zeros((4, 3), dtype=complex), [[0, 1, 2]], "integers or floats"),
    (np.array([["a", "b", "c"]] * 4), [[0, 1, 2]], "integers or floats"),
    (np.zeros((4, 3)), [[0, 1, -1]], "indices must be in"),
    (np.zeros((4, 3)), np.array([[0, 1, 2**32]], dtype=np.int64), "indices must be in"),
    (np.zeros((4, 3)), [[0, 1, 2.5]], "integer indices"),
    (np.zeros((4, 3)), [[0, 1, np.nan]], "integer indices"),
    (np.zeros((4, 3)), np.array([[True, False, True]]), "faces must be an array of integers"),
])
def test_bad_arrays_raise_value_error(vertices, faces, what):
    with pytest.raises(ValueError, match=what) as info:
        gcfseg.Mesh(vertices, faces)
    assert not isinstance(info.value, gcfseg.GcfsegError)


def test_bad_python_arguments(bunny):
    m = gcfseg.Mesh(*bunny)
    with pytest.raises(ValueError, match="weights='laplace'"):
        m.fiedler_segment(weights="laplace")
    with pytest.raises(ValueError, match="filter="):
        m.fiedler_segment(filter="median")
    with pytest.raises(ValueError, match="k = -1 is out of range"):
        m.fiedler_segment(k=-1)
    with pytest.raises(ValueError, match="out of range"):
        m.fiedler_segment(k=2**32)
    with pytest.raises(TypeError, match="k must be an integer"):
        m.fiedler_segment(k=2.5)
    with pytest.raises(ValueError, match="progress="):
        m.fiedler_segment(progress="rich")
    with pytest.raises(TypeError, match="progress must be"):
        m.fiedler_segment(progress=3)
    m.fiedler_segment()
    with pytest.raises(ValueError, match="per="):
        m.labels(per="edge")
    with pytest.raises(ValueError, match="component = -1"):
        m.fiedler_profile(-1)
    with pytest.raises(ValueError, match="bytes = -5"):
        m.set_memory_limit(-5)


# -- GCFSEG_NULL_POINTER ----------------------------------------------------------------------------

def test_null_pointer_closed_mesh_and_raw_call(bunny):
    m = gcfseg.Mesh(*bunny)
    m.fiedler_segment()
    m.close()
    m.close()  # idempotent
    assert m.closed and "closed" in repr(m)
    for call in (m.info, m.labels, m.fiedler_vector, m.fiedler_segment, lambda: m.segment_count,
                 lambda: m.refine(0), m.fiedler_profile, lambda: m.set_memory_limit(10)):
        with raises(gcfseg.NullPointerError, 1) as info:
            call()
        assert "mesh is NULL" in info.value.message and "closed" in info.value.message
    # The raw C API: an out pointer that is NULL.
    with gcfseg.Mesh(*box_mesh()) as box:
        with raises(gcfseg.NullPointerError, 1) as info:
            check(L.lib.gcfseg_segment_count(box._handle, None))
        assert info.value.message == "out is NULL"


def test_context_manager_frees_the_handle():
    with gcfseg.Mesh(*box_mesh()) as m:
        m.fiedler_segment(k=2)
    assert m.closed
    with pytest.raises(gcfseg.NullPointerError):
        m.labels()


# -- GCFSEG_INVALID_MESH -----------------------------------------------------------------------------

@pytest.mark.parametrize("vertices, faces, needle", [
    (np.zeros((0, 3)), np.zeros((0, 3), int), "vert"),
    (np.eye(3), np.zeros((0, 3), int), "triangle"),
    (np.eye(3), [[0, 1, 2], [0, 1, 3]], "triangle 1"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]]), [[0, 1, 2]], "vertex 2"),
    (np.array([[0, 0, 0], [1, 0, 0], [0, np.inf, 0]]), [[0, 1, 2]], "vertex 2"),
])
def test_invalid_mesh(vertices, faces, needle):
    with raises(gcfseg.InvalidMeshError, 2) as info:
        gcfseg.Mesh(vertices, faces)
    assert needle in info.value.message
    assert isinstance(info.value, ValueError)


# -- GCFSEG_INVALID_ARGUMENT ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, needle", [
    (dict(window=2.0), "window"),  # (a k above what the mesh allows is best effort)
    (dict(window=0.0), "window"),
    (dict(window=1.0), "window"),
    (dict(window=float("nan")), "window"),
    (dict(thresholds=[0.01, -0.01]), "increasing"),
    (dict(thresholds=[float("nan")]), "finite"),
])
def test_invalid_argument(bunny, kwargs, needle):
    m = gcfseg.Mesh(*bunny)
    with raises(gcfseg.InvalidArgumentError, 3) as info:
        m.fiedler_segment(**kwargs)
    assert needle in info.value.message
    with pytest.raises(gcfseg.NotReadyError):  # a failed call leaves no result
        m.labels()


def test_invalid_argument_after_segmentation(bunny):
    m = gcfseg.Mesh(*bunny)
    before = m.fiedler_segment(k=3)
    with raises(gcfseg.InvalidArgumentError, 3) as info:
        m.fiedler_profile(component=1)
    assert "component 1" in info.value.message
    with raises(gcfseg.InvalidArgumentError, 3):
        m.refine(99)
    with raises(gcfseg.InvalidArgumentError, 3):
        m.fiedler_segment(window=1.0)
    np.testing.assert_array_equal(m.labels(), before)  # earlier results kept
    # The raw C API: an unknown element value.
    out = np.empty(m.n_faces, dtype=np.uint32)
    with raises(gcfseg.InvalidArgumentError, 3) as info:
        check(L.lib.gcfseg_get_labels(m._handle, 7, out.ctypes.data_as(
            ctypes.POINTER(ctypes.c_uint32)), out.size))
    assert "element = 7" in info.value.message


# -- GCFSEG_NOT_READY -----------------------------------------------------------------------------------

def test_not_ready_before_a_segmentation(bunny):
    m = gcfseg.Mesh(*bunny)
    for call in (m.labels, lambda: m.labels("vertex"), m.fiedler_vector, m.fiedler_profile,
                 lambda: m.segment_count, lambda: m.fiedler_component_count, lambda: m.refine(0)):
        with raises(gcfseg.NotReadyError, 4) as info:
            call()
        assert "gcfseg_fiedler_segment" in info.value.message
    assert m.info().n_vertices == bunny[0].shape[0]  # info needs no segmentation


# -- GCFSEG_BUFFER_TOO_SMALL -------------------------------------------------------------------------

def test_buffer_too_small_through_the_raw_api(bunny):
    """The binding sizes its buffers itself; the status is reached through the raw C call."""
    m = gcfseg.Mesh(*bunny)
    m.fiedler_segment()
    short = np.empty(10, dtype=np.uint32)
    with raises(gcfseg.BufferTooSmallError, 5) as info:
        check(L.lib.gcfseg_get_labels(m._handle, 2, short.ctypes.data_as(
            ctypes.POINTER(ctypes.c_uint32)), short.size))
    assert str(m.n_faces) in info.value.message
    p = L.FiedlerProfileStruct()
    p.struct_size = ctypes.sizeof(p)
    buf = np.empty(3, dtype=np.float64)
    p.sorted = buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    p.capacity = buf.size
    with raises(gcfseg.BufferTooSmallError, 5):
        check(L.lib.gcfseg_get_fiedler_profile(m._handle, 0, ctypes.byref(p)))


# -- GCFSEG_TOO_LARGE ---------------------------------------------------------------------------------

def test_too_large_over_the_memory_limit(bunny):
    m = gcfseg.Mesh(*bunny)
    m.set_memory_limit(1000)
    with raises(gcfseg.TooLargeError, 6) as info:
        m.fiedler_segment()
    assert info.value.message
    m.set_memory_limit(0)  # back to the default
    m.fiedler_segment()
    assert m.segment_count == 3


# -- GCFSEG_NUMERICAL_FAILURE -------------------------------------------------------------------------

def test_numerical_failure_when_cotangent_weights_overflow(bunny):
    v, f = bunny
    m = gcfseg.Mesh(v * 1e100 / np.abs(v).max(), f)
    with raises(gcfseg.NumericalFailureError, 7) as info:
        m.fiedler_segment(weights="cotangent")
    assert "overflow" in info.value.message
    m.fiedler_segment(weights="unit")  # topology only: fine
    assert m.segment_count == 3


# -- GCFSEG_CANCELLED ---------------------------------------------------------------------------------

def test_cancelled_by_the_progress_callable(bunny):
    m = gcfseg.Mesh(*bunny)
    before = m.fiedler_segment(k=2)
    stages = []

    def stop_at_lanczos(fraction, stage):
        stages.append(stage)
        return stage != "lanczos"

    with raises(gcfseg.CancelledError, 8) as info:
        m.fiedler_segment(k=4, weights="cotangent", progress=stop_at_lanczos)
    assert "lanczos" in info.value.message and stages[-1] == "lanczos"
    np.testing.assert_array_equal(m.labels(), before)  # earlier results kept
    assert m.segment_count == 2
    m.fiedler_segment(k=4, weights="cotangent")  # and the mesh is usable
    assert m.segment_count == 4
    with raises(gcfseg.CancelledError, 8):
        m.fiedler_segment(progress=lambda f, s: 0)  # any false value but None cancels


def test_an_exception_in_the_callable_propagates_and_cancels(bunny):
    m = gcfseg.Mesh(*bunny)

    def broken(fraction, stage):
        raise ZeroDivisionError("inside progress")

    with pytest.raises(ZeroDivisionError, match="inside progress") as info:
        m.fiedler_segment(progress=broken)
    assert isinstance(info.value.__cause__, gcfseg.CancelledError)
    with pytest.raises(gcfseg.NotReadyError):
        m.labels()
    m.fiedler_segment()
    assert m.segment_count == 3


# -- GCFSEG_BUSY ----------------------------------------------------------------------------------

def test_busy_from_inside_the_progress_callable(bunny):
    m = gcfseg.Mesh(*bunny)

    def reenter(fraction, stage):
        m.labels()  # the handle is busy with the running call

    with raises(gcfseg.BusyError, 9) as info:
        m.fiedler_segment(progress=reenter)
    assert "another call is running" in info.value.message
    m.fiedler_segment()
    assert m.segment_count == 3


def test_busy_from_another_thread(bunny):
    """Deterministic: the worker's callable blocks inside the call until the main thread has
    tried the same mesh."""
    m = gcfseg.Mesh(*bunny)
    inside, tried = threading.Event(), threading.Event()
    errors = []

    def hold(fraction, stage):
        inside.set()
        tried.wait(10)

    def worker():
        try:
            m.fiedler_segment(progress=hold)
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    t = threading.Thread(target=worker)
    t.start()
    assert inside.wait(10)
    try:
        for call in (m.labels, m.info, lambda: m.fiedler_segment(k=2), m.close):
            with raises(gcfseg.BusyError, 9):
                call()
    finally:
        tried.set()
        t.join(20)
    assert not errors
    assert m.segment_count == 3 and not m.closed


# -- GCFSEG_INTERNAL_ERROR ---------------------------------------------------------------------------

def test_internal_error_mapping():
    """A caught panic cannot be provoked through valid calls; the mapping is checked."""
    with raises(gcfseg.InternalError, 10) as info:
        check(10)
    assert info.value.status_name == "internal error"


# -- the GCF API: see test_gcf.py ------------------------------------------------------------------

def test_gcf_weights_without_a_metric_are_not_ready(bunny):
    m = gcfseg.Mesh(*bunny)
    with raises(gcfseg.NotReadyError, 4) as info:
        m.fiedler_segment(weights="gcf")
    assert "GCF" in info.value.message
