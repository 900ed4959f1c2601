"""The one module cache: a bounded least-recently-used map keyed by the content of its arguments.

A key is built from the arguments by :func:`content_key`: numbers, strings, arrays (dtype, shape
and bytes), tuples, lists and dicts by value, frozen dataclasses with value equality (the
turbine's parameters) field by field, so two turbines that differ in one parameter never share an
entry and two equal ones do. Any other object (a built model, a polar with cached tables) is keyed
by identity through a weak reference: its entries go when it is garbage-collected, and a new object
at the same address never sees them.

The compiled functions (:func:`compile_functions`) are a cache on disk: CasADi's generated C code of a
model's functions, compiled once into a shared library named by the content hash of the
functions, the CasADi version and the compiler. Computed values that cost seconds and depend only
on a turbine's parameters (the aerodynamic surface) are kept on disk too (:func:`stored`), named
by the content of their arguments, the package's source code and the numerical libraries' versions.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import os
import pickle
import shutil
import subprocess
import tempfile
import weakref
from collections import OrderedDict
from collections.abc import Callable, Collection, Hashable, Sequence
from pathlib import Path
from typing import Generic, TypeVar

import casadi as ca
import numpy as np
import scipy

from .errors import ParameterError, WecsError

V = TypeVar("V")


class _Identity:
    """An object in a key, by identity; a weak reference where the object allows one."""

    __slots__ = ("_id", "_ref", "__weakref__")

    def __init__(self, obj: object) -> None:
        self._id = id(obj)
        try:
            self._ref: Callable[[], object | None] = weakref.ref(obj)
        except TypeError:   # not weakly referenceable: held strongly (the entry keeps it alive)
            self._ref = lambda: obj

    def target(self) -> object | None:
        return self._ref()

    def __hash__(self) -> int:
        return self._id

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, _Identity) or other._id != self._id:
            return False
        mine = self._ref()
        return mine is not None and mine is other._ref()


def _value_dataclass(value: object) -> bool:
    params = getattr(value, "__dataclass_params__", None)
    return dataclasses.is_dataclass(value) and not isinstance(value, type) and params.frozen and params.eq


def content_key(value: object) -> Hashable:
    """A hashable key equal for equal content (see the module docstring)."""
    if value is None or isinstance(value, (bool, int, str, bytes)):
        return (type(value).__name__, value)
    if isinstance(value, float):
        return ("float", value.hex())
    if isinstance(value, np.generic):
        return content_key(value.item())
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape, np.ascontiguousarray(value).tobytes())
    if isinstance(value, (tuple, list)):
        return (type(value).__name__, tuple(content_key(v) for v in value))
    if isinstance(value, dict):
        return ("dict", tuple(sorted(((content_key(k), content_key(v)) for k, v in value.items()), key=repr)))
    if _value_dataclass(value):
        return (type(value).__qualname__,
                tuple((f.name, content_key(getattr(value, f.name))) for f in dataclasses.fields(value)))
    return _Identity(value)


def _identities(key: Hashable) -> list[_Identity]:
    if isinstance(key, _Identity):
        return [key]
    if isinstance(key, tuple):
        return [i for part in key for i in _identities(part)]
    return []


class Cache(Generic[V]):
    """A bounded LRU cache of values built on demand.

    Parameters
    ----------
    maxsize : int
        Entries kept; the least recently used goes first.

    Examples
    --------
    >>> _PROBLEMS: Cache[Problem] = Cache(16)
    >>> problem = _PROBLEMS.get((model, prescribed_speed), lambda: build(model, prescribed_speed))
    """

    def __init__(self, maxsize: int) -> None:
        if not (isinstance(maxsize, int) and maxsize >= 1):
            raise ParameterError(f"Cache: maxsize must be a whole number >= 1, got {maxsize!r}")
        self.maxsize = maxsize
        self._entries: OrderedDict[Hashable, V] = OrderedDict()

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, args: object) -> bool:
        return content_key(args) in self._entries

    def get(self, args: object, build: Callable[[], V]) -> V:
        """The value for ``args`` (any object :func:`content_key` accepts), built by ``build()`` if absent."""
        key = content_key(args)
        if key in self._entries:
            self._entries.move_to_end(key)
            return self._entries[key]
        value = build()
        self._entries[key] = value
        for ident in _identities(key):
            target = ident.target()
            if target is not None:
                try:
                    weakref.finalize(target, self._entries.pop, key, None)
                except TypeError:   # held strongly: stays until evicted
                    pass
        while len(self._entries) > self.maxsize:
            self._entries.popitem(last=False)
        return value

    def clear(self) -> None:
        self._entries.clear()


# --- compiled CasADi functions, on disk -------------------------------------------------------

#: Environment variable: the private cache folder (the compiled functions in ``codegen/``, the
#: batch runner's turbine copies in ``content/``); default ``wecs-ocp`` in ``$XDG_CACHE_HOME`` or ``~/.cache``.
CACHE_ENV = "WECS_OCP_CACHE"
#: Flags of the C compiler (``$CC``, default ``cc``); part of the key of every entry.
COMPILER_FLAGS = ("-O1", "-fPIC", "-shared")


class CompileFailure(WecsError):
    """CasADi's generated C code could not be compiled or loaded (no compiler, a compiler error)."""


class CompilerWarning(UserWarning):
    """A function runs interpreted because compiling it failed (the message says why)."""


def cache_dir() -> Path:
    """The private cache folder: ``$WECS_OCP_CACHE``, else ``$XDG_CACHE_HOME/wecs-ocp``, else ``~/.cache/wecs-ocp``.

    Created with mode 0700. Never the working directory: a cached file found beside the user's
    files is never loaded.

    Raises
    ------
    ParameterError
        The folder would be the working directory.
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        base = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "wecs-ocp"
    base = base.expanduser().resolve()
    if base == Path.cwd().resolve():
        raise ParameterError(f"cache folder {base} is the working directory; set {CACHE_ENV} to a private folder")
    base.mkdir(mode=0o700, parents=True, exist_ok=True)
    return base


def _compiler() -> str:
    cc = os.environ.get("CC") or "cc"
    path = shutil.which(cc)
    if path is None:
        raise CompileFailure(f"no C compiler: '{cc}' (from $CC or the default 'cc') is not on the PATH")
    return path


def codegen_key(functions: Sequence[ca.Function], compiler: str, flags: Sequence[str]) -> str:
    """The content hash of an entry: the serialized functions, CasADi's version, the compiler and its flags."""
    h = hashlib.sha256()
    for part in (ca.__version__, compiler, *flags):
        h.update(part.encode())
        h.update(b"\0")
    for f in functions:
        h.update(f.serialize().encode())
        h.update(b"\0")
    return h.hexdigest()


def compile_functions(functions: Sequence[ca.Function], differentiate: Collection[str] = ()) -> dict[str, ca.Function]:
    """The ``functions`` compiled into one shared library, by name, each loaded with ``casadi.external``.

    CasADi generates the C code of all of them into one file, with the Jacobian
    (``Function.jacobian``, named ``jac_F``: the one ``casadi.external`` gives ``F``) of those
    named in ``differentiate``; the library is kept in ``codegen/`` of :func:`cache_dir` under the content hash
    of :func:`codegen_key` (the Jacobians follow from the functions and CasADi's version, so they
    are built only on a miss), so a model is compiled once and two models never share an entry.
    The library is written under a temporary name and renamed into place, so processes compiling
    the same entry at once each leave a complete file. An entry that cannot be loaded is compiled
    again.

    Raises
    ------
    CompileFailure
        No C compiler, or it failed (the message holds the end of its output).
    """
    cc = _compiler()
    key = codegen_key(functions, cc, (*COMPILER_FLAGS, "jac:", *sorted(differentiate)))
    folder = cache_dir() / "codegen"
    lib = folder / f"wecs_{key[:32]}.so"
    if lib.exists():
        try:
            return {f.name(): ca.external(f.name(), str(lib)) for f in functions}
        except RuntimeError:   # a truncated or foreign file: built again below
            lib.unlink(missing_ok=True)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder, prefix=".build-") as tmp:
            stem = f"wecs_{key[:12]}"
            gen = ca.CodeGenerator(f"{stem}.c", {"with_header": False})
            for f in functions:
                gen.add(f)
                if f.name() in differentiate:
                    gen.add(f.jacobian())
            gen.generate(f"{tmp}{os.sep}")
            out = Path(tmp) / lib.name
            done = subprocess.run([cc, *COMPILER_FLAGS, str(Path(tmp) / f"{stem}.c"), "-o", str(out), "-lm"],
                                  capture_output=True, text=True)
            if done.returncode != 0:
                tail = " ".join((done.stderr or done.stdout).strip().splitlines()[-3:])[:300]
                raise CompileFailure(f"the C compiler '{cc}' failed (exit {done.returncode}): {tail}")
            os.replace(out, lib)
    except OSError as exc:
        raise CompileFailure(f"cannot compile into {folder}: {exc}") from None
    try:
        return {f.name(): ca.external(f.name(), str(lib)) for f in functions}
    except RuntimeError as exc:
        raise CompileFailure(f"the compiled library {lib} cannot be loaded: {str(exc).splitlines()[-1][:200]}") from None


# --- computed values, on disk -----------------------------------------------------------------

@functools.cache
def source_digest() -> str:
    """SHA-256 of the package's Python sources (each file's path and bytes) and the versions of
    CasADi, NumPy and SciPy: what a stored value was computed with."""
    h = hashlib.sha256()
    for part in (ca.__version__, np.__version__, scipy.__version__):
        h.update(part.encode() + b"\0")
    root = Path(__file__).resolve().parent
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def value_digest(kind: str, args: object) -> str:
    """The name of a stored value: SHA-256 of ``kind``, the :func:`content_key` of ``args`` and
    :func:`source_digest`.

    Raises
    ------
    ParameterError
        ``args`` holds an object keyed by identity (a built model): it has no content to name.
    """
    key = content_key(args)
    if _identities(key):
        raise ParameterError(f"stored {kind}: the arguments hold an object without a value key "
                             "(a built model, say); store values of parameters only")
    h = hashlib.sha256(f"{kind}\0{source_digest()}\0".encode())
    h.update(repr(key).encode())
    return h.hexdigest()


def stored(kind: str, args: object, build: Callable[[], V]) -> V:
    """``build()``'s value for ``args``, computed once per machine and code: pickled in
    ``values/<kind>/`` of :func:`cache_dir` under :func:`value_digest`, written under a temporary
    name and renamed into place. An entry that does not load is computed again; a folder that
    cannot be written leaves the value computed but not kept."""
    folder = cache_dir() / "values" / kind
    path = folder / f"{value_digest(kind, args)[:40]}.pickle"
    try:
        with path.open("rb") as fh:
            return pickle.load(fh)   # only from the private cache folder (mode 0700), written by stored()
    except OSError:   # absent, or a folder that cannot be read: computed (and kept if it can be)
        pass
    except (EOFError, pickle.UnpicklingError, AttributeError, ImportError, TypeError, ValueError):
        path.unlink(missing_ok=True)   # truncated, or from a foreign file: computed again
    value = build()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".value-")
    except OSError:
        return value
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except OSError:
        pass
    finally:
        Path(tmp).unlink(missing_ok=True)   # gone already once renamed into place
    return value
