"""stdout for a run: where printing fails (a full device, a closed pipe), the run does not."""

from __future__ import annotations

import contextlib
import io
import os
import sys
from typing import TextIO


class StopPrintingOnFailure(io.TextIOBase):
    """stdout for a run: a write that fails (``> /dev/full``, a closed pipe) stops the printing, not
    the run, and is never mistaken for a full run disk; the run and its directory carry on."""

    def __init__(self, stream: TextIO) -> None:
        self._stream: TextIO | None = stream

    def write(self, text: str) -> int:
        if self._stream is not None:
            try:
                self._stream.write(text)
                self._stream.flush()
            except (OSError, ValueError):  # ENOSPC, EPIPE, EIO; ValueError: the stream was closed
                failed, self._stream = self._stream, None
                if failed is sys.__stdout__:  # what it still buffers must not fail again at exit
                    with contextlib.suppress(OSError, ValueError):
                        os.dup2(os.open(os.devnull, os.O_WRONLY), failed.fileno())
        return len(text)

    def isatty(self) -> bool:
        return self._stream is not None and self._stream.isatty()

    @property
    def encoding(self) -> str:  # type: ignore[override]
        return "utf-8"
