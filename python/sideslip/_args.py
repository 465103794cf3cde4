"""Command-line argument types shared by the package's programs (report, fleet)."""

from __future__ import annotations

import argparse


def count(text: str) -> int:
    """A count option (--window, --lag, --workers): decimal digits, no leading zero, as the CLI's
    counts (int() took "-1", which reached the extension as a TypeError, and " 010")."""
    if not text.isascii() or not text.isdigit() or (len(text) > 1 and text[0] == "0"):
        raise argparse.ArgumentTypeError(
            f"expected a count (decimal digits, no leading zero), got '{text}'")
    return int(text)
