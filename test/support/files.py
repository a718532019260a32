"""File helpers of the tests (standard library only)."""

from __future__ import annotations

from pathlib import Path


def write_key(path: Path, key: bytes, mode: int = 0o600) -> Path:
    """Write a signing key file with permissions ``mode``; its path."""
    path.write_bytes(key)
    path.chmod(mode)
    return path
