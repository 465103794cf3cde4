"""One way the package writes a file (as the CLI's tools/host/output_file.cpp): beside the
target under a temporary name of its own, created exclusively (never a user's PATH.tmp), then
renamed onto it, so a failed write keeps the old file and leaves no temporary behind."""

from __future__ import annotations

import os
import tempfile

# A file name may have 255 bytes; with ".tmp." and mkstemp's suffix around it the temporary's
# would not: the name is shortened in the temporary only.
_MAX_NAME_BYTES_KEPT = 200


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomically(path: str, text: str, newline: str | None = None) -> None:
    """Writes text to path (a new file gets 0666 less the umask, as open() would give it)."""
    name = os.fsencode(os.path.basename(path))[:_MAX_NAME_BYTES_KEPT]
    fd, tmp = tempfile.mkstemp(prefix="." + os.fsdecode(name) + ".tmp.",
                               dir=os.path.dirname(os.path.abspath(path)))
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as f:
            f.write(text)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
