"""Exceptions: one :class:`GcfsegError` subclass per ``gcfseg_status`` code.

Every failed C call raises the subclass of its status, carrying ``.status`` (the integer code),
``.status_name`` (the library's ``gcfseg_status_str``) and ``.message`` (the library's
``gcfseg_last_error_message``, which names the offending element or argument). A segmentation
that did its best instead of what was asked succeeds and issues a :class:`GcfsegWarning`.
"""

from __future__ import annotations

import ctypes
from typing import Dict, Optional, Type

from ._library import LibraryNotFoundError, lib

__all__ = [
    "GcfsegWarning",
    "GcfsegError",
    "NullPointerError",
    "InvalidMeshError",
    "InvalidArgumentError",
    "NotReadyError",
    "BufferTooSmallError",
    "TooLargeError",
    "NumericalFailureError",
    "CancelledError",
    "BusyError",
    "InternalError",
    "LibraryNotFoundError",
    "ERRORS_BY_STATUS",
    "error_for_status",
    "status_name",
]


def status_name(status: int) -> str:
    """The library's English name of a status code (``gcfseg_status_str``)."""
    return lib.gcfseg_status_str(int(status)).decode("utf-8", "replace")


def last_error_message() -> str:
    """The message of the last failed call on this thread (``gcfseg_last_error_message``)."""
    needed = lib.gcfseg_last_error_message(None, 0)
    if needed == 0:
        return ""
    buf = ctypes.create_string_buffer(needed + 1)
    lib.gcfseg_last_error_message(buf, len(buf))
    return buf.value.decode("utf-8", "replace")


class GcfsegWarning(UserWarning):
    """What a segmentation did instead of what was asked, issued with :func:`warnings.warn`.

    The library does the best it can when asked for more than the mesh allows (a k above the
    vertex count, above the separated maxima of the Fiedler profile or the distinct points of
    the GCF embedding): it segments with the most it allows, succeeds, and leaves a warning
    (``gcfseg_warning_count``, ``gcfseg_get_warning``) such as ``"k = 200 is more than the
    mesh allows: ...; segmented with k = 12"``. Every segmentation method of
    :class:`~gcfseg.Mesh` issues each as a :class:`GcfsegWarning` and keeps them in
    :attr:`Mesh.warnings <gcfseg.Mesh.warnings>`. ``warnings.simplefilter("error",
    GcfsegWarning)`` turns them into exceptions; ``"ignore"`` silences them.
    """


class GcfsegError(Exception):
    """Base class of every error the library reports.

    Attributes:
        status: the ``gcfseg_status`` code (``GCFSEG_OK`` is never raised).
        status_name: the library's name of that code.
        message: the library's message for the failed call (may be empty).
    """

    #: The status code this class stands for (``None`` on the base class).
    STATUS: Optional[int] = None

    def __init__(self, status: int, message: str = ""):
        self.status = int(status)
        self.status_name = status_name(self.status)
        self.message = message
        text = f"{self.status_name}: {message}" if message else self.status_name
        super().__init__(text)

    def __reduce__(self):  # picklable (e.g. across multiprocessing)
        return (type(self), (self.status, self.message))


class NullPointerError(GcfsegError):
    """``GCFSEG_NULL_POINTER``: a required pointer was NULL (in Python: a closed mesh)."""

    STATUS = 1


class InvalidMeshError(GcfsegError, ValueError):
    """``GCFSEG_INVALID_MESH``: no vertex, no triangle, a non-finite coordinate, an index out of
    range. Also a :class:`ValueError`."""

    STATUS = 2


class InvalidArgumentError(GcfsegError, ValueError):
    """``GCFSEG_INVALID_ARGUMENT``: a parameter out of its documented range (k, window,
    thresholds, weights, component...). Also a :class:`ValueError`."""

    STATUS = 3


class NotReadyError(GcfsegError):
    """``GCFSEG_NOT_READY``: results asked for before a segmentation."""

    STATUS = 4


class BufferTooSmallError(GcfsegError):
    """``GCFSEG_BUFFER_TOO_SMALL``: an output buffer shorter than the result (the binding sizes
    its buffers itself, so this means the mesh changed between two calls of another thread)."""

    STATUS = 5


class TooLargeError(GcfsegError):
    """``GCFSEG_TOO_LARGE``: over the handle's memory limit (see ``Mesh.set_memory_limit``),
    or memory could not be had."""

    STATUS = 6


class NumericalFailureError(GcfsegError):
    """``GCFSEG_NUMERICAL_FAILURE``: a solver did not converge, or weights overflowed."""

    STATUS = 7


class CancelledError(GcfsegError):
    """``GCFSEG_CANCELLED``: the progress callback asked to stop; the mesh stays usable and
    keeps its earlier results."""

    STATUS = 8


class BusyError(GcfsegError):
    """``GCFSEG_BUSY``: another call is running on the same mesh (another thread, or the
    progress callback of the running call)."""

    STATUS = 9


class InternalError(GcfsegError):
    """``GCFSEG_INTERNAL_ERROR``: a bug in gcfseg (a caught panic); please report it."""

    STATUS = 10


#: The exception class of each status code.
ERRORS_BY_STATUS: Dict[int, Type[GcfsegError]] = {
    cls.STATUS: cls
    for cls in (
        NullPointerError,
        InvalidMeshError,
        InvalidArgumentError,
        NotReadyError,
        BufferTooSmallError,
        TooLargeError,
        NumericalFailureError,
        CancelledError,
        BusyError,
        InternalError,
    )
}


def error_for_status(status: int, message: str = "") -> GcfsegError:
    """The exception (not raised) for a non-zero status; unknown codes give the base class."""
    return ERRORS_BY_STATUS.get(int(status), GcfsegError)(status, message)


def check(status: int) -> None:
    """Raises the exception of ``status`` with this thread's last error message; returns on 0.

    Must be called right after the failing C call: any later successful call clears the
    library's message.
    """
    if status != 0:
        raise error_for_status(status, last_error_message())
