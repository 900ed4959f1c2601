"""Files of a sweep: content hashes, atomic JSON writes, the private cache and the manifest.

Everything a sweep writes is JSON written atomically (a temporary file in the same folder, then
``os.replace``), so a reader sees either the old file or the new one, never half of one. Nothing
here unpickles or executes what it reads.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ..cache import cache_dir
from ..errors import ParameterError

MANIFEST = "manifest.json"
MANIFEST_SCHEMA = 1
STATES = ("pending", "done", "failed")


def sha256_text(text: str) -> str:
    """Hex SHA-256 of ``text`` encoded as UTF-8."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def canonical_json(obj: Any) -> str:
    """Deterministic JSON (sorted keys, no spaces) of ``obj``: the text case identities are hashed from."""
    return json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy arrays and scalars turned into lists and numbers, non-finite floats into None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def atomic_write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as JSON to ``path`` atomically (temporary file in the same folder, fsync, rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(jsonable(obj), fh, indent=1, allow_nan=False)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_json(path: Path) -> Any | None:
    """The JSON content of ``path``, or None when the file is missing or not valid JSON."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None


def cached_text(text: str, suffix: str) -> Path:
    """A file in the private cache whose name is the SHA-256 of ``text`` (written once, atomically)."""
    folder = cache_dir() / "content"
    folder.mkdir(mode=0o700, exist_ok=True)
    path = folder / f"{sha256_text(text)}{suffix}"
    try:
        intact = sha256_text(path.read_text(encoding="utf-8")) == path.stem
    except (OSError, UnicodeDecodeError):
        intact = False
    if not intact:
        fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    return path


def bundle_sha256(text: str, files: tuple[tuple[str, str], ...]) -> str:
    """The identity of a turbine file with the files it references (relative path, text): the
    SHA-256 of the text alone when it references none, else of the canonical JSON of both."""
    return sha256_text(text) if not files else sha256_text(canonical_json({"turbine": text, "files": files}))


def cached_bundle(text: str, files: tuple[tuple[str, str], ...]) -> Path:
    """The turbine file ``text`` in the private cache with the files it references beside it at
    their relative paths (the polar tables of a turbine file), in a folder named by
    :func:`bundle_sha256`; each file written once, atomically. Returns the turbine file's path.

    Raises
    ------
    ParameterError
        A relative path that leaves the bundle's folder.
    """
    folder = cache_dir() / "content" / bundle_sha256(text, files)
    for rel, content in (("turbine.toml", text), *files):
        path = (folder / rel).resolve()
        if folder.resolve() not in path.parents:
            raise ParameterError(f"turbine bundle: the file '{rel}' lies outside the turbine file's folder")
        try:
            intact = path.read_text(encoding="utf-8") == content
        except (OSError, UnicodeDecodeError):
            intact = False
        if not intact:
            path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=path.parent)
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(content)
            os.replace(tmp, path)
    return folder / "turbine.toml"
