"""The one unsafe module: raw addresses turned into arrays, and MuJoCo's C functions called from compiled code.

Everything else of :mod:`mjfriction.injection.native` works on arrays this module hands out; nothing outside it
converts an integer to a pointer. What it relies on:

* an ``mjModel``/``mjData`` pointer is the ``_address`` of the Python binding's object, and the numpy arrays
  the binding exposes (``data.qvel``, ...) are views of buffers that live as long as that object (their
  ``ctypes.data`` never changes), so their addresses, taken once in Python, stay valid while the plant
  holds the object;
* ``mj_step`` is the very library's the bindings loaded (``mujoco/libmujoco.so.*``), registered with LLVM by
  symbol name, with the C signature of ``mujoco.h``;
* MuJoCo's global function pointer ``mju_user_warning`` is written here and only here
  (:func:`counting_warnings`).

Its one user is the identification's compiled replay (:mod:`mjfriction.identification.replay`: the firmware's
loop around ``mj_step``; the friction is the engine plugin's, inside ``mj_step``). Tests:
``tests/system/test_identification.py`` compares a log replayed by compiled code (:func:`step`) with the Python
loop.
"""

from __future__ import annotations

import ctypes
from contextlib import contextmanager
from pathlib import Path

import llvmlite.binding as llvm
import mujoco
import numpy as np
from llvmlite import ir
from numba import carray, cfunc, njit, types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["as_pointer", "pointer_as_int", "f64_array", "i32_array", "i64_array", "address", "symbol_address",
           "mj_step", "step", "counting_warnings", "WARNINGS"]


@intrinsic
def as_pointer(typingctx, addr):
    """``(void*) addr`` for an integer address (compiled code only)."""
    if not isinstance(addr, types.Integer):
        return None
    sig = types.voidptr(addr)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)
    return sig, codegen


@njit(cache=True, inline="always")
def f64_array(addr, n):
    """``n`` doubles at ``addr`` as a writable 1-D array (no copy)."""
    return carray(as_pointer(addr), (n,), dtype=np.float64)


@njit(cache=True, inline="always")
def i32_array(addr, n):
    """``n`` C ints at ``addr`` (MuJoCo's index arrays)."""
    return carray(as_pointer(addr), (n,), dtype=np.int32)


@njit(cache=True, inline="always")
def i64_array(addr, n):
    """``n`` 64-bit integers at ``addr`` (the callback's own tables)."""
    return carray(as_pointer(addr), (n,), dtype=np.int64)


def address(array: np.ndarray) -> int:
    """Address of a C-contiguous array's first element (checked, so a copy is never addressed)."""
    if not array.flags.c_contiguous:
        raise ValueError("only a C-contiguous array has one address")
    return int(array.ctypes.data)


def _library() -> ctypes.CDLL:
    libs = sorted(Path(mujoco.__file__).parent.glob("libmujoco.so*")) + \
        sorted(Path(mujoco.__file__).parent.glob("libmujoco*.dylib"))
    if not libs:
        raise ImportError("the MuJoCo shared library beside the bindings was not found")
    return ctypes.CDLL(str(libs[0]))


_lib = _library()


def _external(name: str, restype, *argtypes) -> types.ExternalFunction:
    """MuJoCo's C function ``name`` for compiled code, bound by symbol name (so the kernels that call it
    can be cached on disk: the symbol is registered with LLVM in every process before any is loaded)."""
    llvm.add_symbol(name, ctypes.cast(getattr(_lib, name), ctypes.c_void_p).value)
    return types.ExternalFunction(name, restype(*argtypes))


_p = types.voidptr
# void mj_step(const mjModel* m, mjData* d);
mj_step = _external("mj_step", types.void, _p, _p)


@intrinsic
def pointer_as_int(typingctx, ptr):
    """The address held by a ``void*`` (compiled code only)."""
    if not isinstance(ptr, (types.RawPointer, types.CPointer)):
        return None
    sig = types.int64(ptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], cgutils.intp_t)
    return sig, codegen


def symbol_address(name: str, addr: int):
    """An intrinsic returning the address registered as symbol ``name`` (``llvm.add_symbol``): compiled
    code that reads process-specific memory through it can still be cached, since the address is
    resolved when the cached code is loaded, not written into it."""
    llvm.add_symbol(name, addr)

    @intrinsic
    def _address(typingctx):
        sig = types.int64()

        def codegen(context, builder, signature, args):
            gv = cgutils.add_global_variable(builder.module, ir.IntType(8), name)
            gv.linkage = "external"
            return builder.ptrtoint(gv, ir.IntType(64))
        return sig, codegen
    return _address


@njit(cache=True)
def step(model_address, data_address, n):
    """``n`` calls of ``mj_step`` on the model and data at these addresses (an object's ``_address``), from
    compiled code: the callbacks installed run as in ``mujoco.mj_step``, no interpreter in between."""
    m, d = as_pointer(model_address), as_pointer(data_address)
    for _ in range(n):
        mj_step(m, d)


WARNINGS = np.zeros(1, np.int64)
"""MuJoCo warnings counted while :func:`counting_warnings` is active (this process's)."""
_warnings_address = symbol_address("mjfriction_warning_count", address(WARNINGS))


@cfunc(types.void(types.voidptr), cache=True)
def _count_warning(message):
    counter = i64_array(_warnings_address(), 1)
    counter[0] += 1


@contextmanager
def counting_warnings():
    """MuJoCo's warnings counted in :data:`WARNINGS` (reset to 0 on entry) instead of printed, inside the
    block: compiled code that steps a model tests ``WARNINGS[0]`` to see a divergence (MuJoCo warns, then
    resets the data, on a non-finite or huge position, velocity or acceleration). The handler that was
    installed (the bindings' Python one, or none) is put back on exit."""
    slot = ctypes.c_void_p.in_dll(_lib, "mju_user_warning")
    previous = slot.value
    WARNINGS[0] = 0
    slot.value = _count_warning.address
    try:
        yield WARNINGS
    finally:
        slot.value = previous
