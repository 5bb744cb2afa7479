"""Progress reporting, cancellation and Ctrl-C for long calls.

A long call (segmentation, refinement) runs with a ctypes progress callback installed on the
handle for its duration. The callback:

* forwards ``(fraction, stage)`` to the user's callable (or a tqdm bar), whose ``False`` return
  cancels the call;
* returns ``False`` as soon as SIGINT arrived: on the main thread, while the call runs, SIGINT
  only sets a flag (a handler installed for the duration of the call, then the previous one is
  restored), the library stops at its next report with ``GCFSEG_CANCELLED`` and the binding
  raises :class:`KeyboardInterrupt`;
* never lets an exception reach C: one raised by the user's callable is kept, the call is
  cancelled, and the exception is re-raised once the C call has returned.

The callback runs on the thread that made the call (the library's guarantee) and holds the GIL
only while it runs.
"""

from __future__ import annotations

import signal
import threading
import warnings
from typing import Any, Callable, Optional, Union

from ._library import PROGRESS_FN

ProgressCallable = Callable[[float, str], Optional[bool]]
#: What the ``progress=`` argument of long calls accepts.
ProgressArg = Union[None, bool, str, ProgressCallable]

__all__ = ["ProgressArg", "ProgressCallable", "LongCall"]


class _TqdmProgress:
    """A tqdm bar over 0..100 %, its description the library's stage name."""

    def __init__(self, desc: str):
        from tqdm.auto import tqdm  # ImportError handled by the caller

        self._bar = tqdm(total=100, desc=desc, unit="%", leave=False,
                         bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")
        self._stage = None

    def __call__(self, fraction: float, stage: str) -> None:
        if stage != self._stage:
            self._stage = stage
            self._bar.set_description_str(stage, refresh=False)
        self._bar.n = round(100.0 * min(max(fraction, 0.0), 1.0), 1)
        self._bar.refresh()

    def close(self) -> None:
        self._bar.close()


def _resolve(progress: ProgressArg, desc: str):
    """Turns the ``progress=`` argument into ``(callable or None, closer or None)``."""
    if progress is None or progress is False:
        return None, None
    if progress is True or progress == "tqdm":
        try:
            bar = _TqdmProgress(desc)
        except ImportError:
            if progress == "tqdm":
                raise ImportError(
                    "progress='tqdm' needs tqdm: pip install tqdm") from None
            warnings.warn("progress=True shows a bar only when tqdm is installed "
                          "(pip install tqdm); running without one", stacklevel=4)
            return None, None
        return bar, bar.close
    if isinstance(progress, str):
        raise ValueError(f"progress={progress!r}: use None, True, 'tqdm' or a callable "
                         "(fraction, stage) -> bool | None")
    if not callable(progress):
        raise TypeError(f"progress must be None, True, 'tqdm' or a callable, not "
                        f"{type(progress).__name__}")
    return progress, None


class LongCall:
    """Context of one long C call: the callback, the SIGINT flag and what to raise after.

    Usage::

        with LongCall(progress, "fiedler_segment") as call:
            status = call.run(lambda cb: lib.gcfseg_..., handle)
    """

    def __init__(self, progress: ProgressArg, desc: str):
        self._user, self._closer = _resolve(progress, desc)
        self.interrupted = False
        self.error: Optional[BaseException] = None
        self._previous_handler: Any = None
        self._handler_installed = False
        on_main = threading.current_thread() is threading.main_thread()
        # Ctrl-C is only ours to handle when Python's default handler is in place.
        self._catch_sigint = on_main and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        # Installed on every long call, even with nothing to report to: a call then never
        # runs with the stale callback of an earlier call (another thread's) on its handle.
        self.c_callback = PROGRESS_FN(self._callback)

    # -- the ctypes callback: must never raise -------------------------------------------------
    def _callback(self, _user_data, fraction: float, stage: bytes) -> bool:
        try:
            if self.interrupted or self.error is not None:
                return False
            if self._user is not None:
                answer = self._user(float(fraction), stage.decode("utf-8", "replace"))
                if answer is not None and not answer:
                    return False
            return not self.interrupted
        except BaseException as e:  # KeyboardInterrupt included: kept, re-raised later
            self.error = e
            return False

    def _on_sigint(self, _signum, _frame) -> None:
        self.interrupted = True

    def __enter__(self) -> "LongCall":
        if self._catch_sigint:
            self._previous_handler = signal.signal(signal.SIGINT, self._on_sigint)
            self._handler_installed = True
        return self

    def __exit__(self, *exc) -> None:
        if self._handler_installed:
            signal.signal(signal.SIGINT, self._previous_handler)
            self._handler_installed = False
        if self._closer is not None:
            self._closer()

    def raise_pending(self, cause: Optional[BaseException] = None) -> None:
        """After the C call: raise the callback's exception, or KeyboardInterrupt after Ctrl-C."""
        if self.error is not None:
            error, self.error = self.error, None
            raise error.with_traceback(error.__traceback__) from cause
        if self.interrupted:
            if cause is not None:
                raise KeyboardInterrupt(
                    "gcfseg: interrupted; the call was cancelled and the mesh keeps its "
                    "earlier results") from cause
            raise KeyboardInterrupt("gcfseg: interrupted (the call had just finished)")
