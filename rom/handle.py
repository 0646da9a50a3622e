"""A compiled handle on a frozen model and its state, for calls from Python once a frame.

Passing a NamedTuple of arrays to a compiled function unboxes every array on every call: for the
ground ROMs' model and state that is about 30 us a frame, more than the frame's own work. A handle
(a numba structref holding the two) is unboxed as one object. `new_handle(model, state)` makes one
(compiled and cached, like the functions that take it); `h.model` and `h.state` are the same
objects, so the state's arrays stay shared with Python.
"""

from __future__ import annotations

from numba import njit
from numba.core import types
from numba.experimental import structref


@structref.register
class HandleType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Handle(structref.StructRefProxy):
    """model, state: whatever compiled code takes (NamedTuples, tuples of them, arrays)."""


structref.define_proxy(Handle, HandleType, ["model", "state"])


@njit(cache=True, error_model="numpy")
def new_handle(model, state):
    return Handle(model, state)
