"""Write a dataset folder all at once: build it in a hidden sibling, move it into place only when complete."""

from __future__ import annotations

import os
import shutil
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def staged_dir(dst: str | Path, overwrite: bool = False) -> Iterator[Path]:
    """Yield an empty temporary folder beside `dst`; if the block completes, it becomes `dst`.

    An existing `dst` raises FileExistsError unless `overwrite`, and is replaced only after the new folder is
    complete. On any error nothing is left behind and `dst` is untouched.
    """
    dst = Path(dst)
    if dst.exists() and not overwrite:
        raise FileExistsError(f"{dst} already exists; pass overwrite=True (CLI: --overwrite) to replace it")
    dst.parent.mkdir(parents=True, exist_ok=True)
    tag = uuid.uuid4().hex[:8]
    work, old = dst.with_name(f".{dst.name}.tmp-{tag}"), dst.with_name(f".{dst.name}.old-{tag}")
    try:
        yield work
        if dst.exists():
            os.replace(dst, old)
        os.replace(work, dst)
    finally:
        shutil.rmtree(work, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
