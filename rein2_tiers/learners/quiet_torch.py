"""Import ``torch._dynamo`` without the compile-cache folder its import makes in TMPDIR.

Every torch optimizer imports ``torch._dynamo`` (``Optimizer.add_param_group`` and ``step`` are
wrapped to disable it), and that import calls ``torch._inductor``'s ``cache_dir()``, which creates
``<TMPDIR>/torchinductor_<user>`` for a cache that only ``torch.compile`` uses, and rein2_tiers
never compiles. So it is imported once, first, with the cache folder pointed at TMPDIR itself (it
exists: nothing is created), and the variable is put back: a later ``torch.compile`` in the same
process computes (and creates) its usual folder when it needs one.
"""

from __future__ import annotations

import os
import sys
import tempfile

CACHE_DIR = "TORCHINDUCTOR_CACHE_DIR"


def import_dynamo_quietly() -> None:
    """``import torch._dynamo`` leaving TMPDIR as it was (a cache folder the user set is used as set)."""
    if "torch._dynamo" in sys.modules or CACHE_DIR in os.environ:
        return
    os.environ[CACHE_DIR] = tempfile.gettempdir()
    try:
        import torch._dynamo  # noqa: F401
    finally:
        os.environ.pop(CACHE_DIR, None)  # cache_dir() also wrote it: a compile finds its own default
