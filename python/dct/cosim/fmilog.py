"""One process-wide FMI 2.0 logger for fmpy instances.

The FMI 2.0 logger is variadic; ctypes cannot receive the arguments, so fmpy formats them in a
small C proxy (`fmpy.logging.addLoggerProxy`). That proxy keeps ONE global pointer: the Python
logger of the callbacks struct registered last, and every proxied instance (fmpy's own default
callbacks included, e.g. inside `fmpy.ssp.simulate_ssp`) calls it. A logger per instance
therefore crashes the process as soon as it has been garbage-collected while any other instance
still logs. So there is exactly one logger here, alive for the life of the process, and it
routes each message by `componentEnvironment` to the sink registered for that instance.
"""

from __future__ import annotations

import ctypes
import itertools
from typing import Callable

from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

# sink(instance_name, status, category, message)
Sink = Callable[[str, int, str, str], None]

_libc = ctypes.CDLL(None)
_calloc = _libc.calloc
_calloc.restype = ctypes.c_void_p
_calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_free = _libc.free
_free.argtypes = [ctypes.c_void_p]
_free.restype = None

_sinks: dict[int, Sink] = {}
_tokens = itertools.count(1)


def _route(env, instance, status, category, message):
    sink = _sinks.get(env or 0)
    if sink is not None:
        sink(
            instance.decode("utf-8", "replace") if instance else "",
            status,
            category.decode("utf-8", "replace") if category else "",
            message.decode("utf-8", "replace") if message else "",
        )


_LOGGER = fmi2CallbackLoggerTYPE(_route)
#: libc's calloc/free as FMI memory callbacks (kept alive here for the life of the process).
ALLOCATE = fmi2CallbackAllocateMemoryTYPE(_calloc)
FREE = fmi2CallbackFreeMemoryTYPE(_free)


class Callbacks:
    """An fmi2CallbackFunctions struct whose messages reach `sink`. Keep the object alive as
    long as the FMU instance; `release()` (or garbage collection) detaches the sink."""

    def __init__(self, sink: Sink):
        self.token = next(_tokens)
        self.struct = fmi2CallbackFunctions()
        self.struct.logger = _LOGGER
        self.struct.allocateMemory = ALLOCATE
        self.struct.freeMemory = FREE
        self.struct.componentEnvironment = self.token
        _sinks[self.token] = sink
        addLoggerProxy(ctypes.byref(self.struct))

    def release(self):
        _sinks.pop(self.token, None)

    def __del__(self):
        self.release()
