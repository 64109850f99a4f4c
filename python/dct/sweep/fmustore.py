"""The FMU files of a sweep, carried to the workers by value: no worker opens a client path.

The client reads each FMU file once (FmuShipment.read): its bytes and their SHA-256. A task
carries only the digests (FmuSet: {model: SHA-256}); the bytes reach a Dask worker through a
worker plugin (ShipFmus), which the scheduler keeps and also hands to workers that join later (a
restarted or added worker gets the FMUs before its first task). The plugin writes each file into
the worker's own local directory (Dask's `--local-directory`, node-local scratch on a cluster),
as `dct-fmus/<sha256>.fmu`, checks the hash, and registers it in this process's store; a task
looks its FMUs up there by digest. So a worker never reads the client's file system, results can
only come from the bytes the client hashed, and two sweeps with different FMUs on one cluster do
not mix (each set has its own plugin name and its own cache entries).

Why a worker plugin, not `Client.upload_file` (meant for Python modules; it names files by their
name, not their content) nor scattered bytes as task arguments (a dependency of every task, kept
on the workers as data for the life of the sweep, and a worker that joins later must fetch it
before its first task anyway): the plugin is set up once per worker process, survives worker
restarts through the scheduler, and holds the bytes only until they are on disk.

Serial execution goes the same way without Dask: `install_local` writes the same bytes into a
temporary cache of this process.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import pathlib
import shutil
import tempfile
from dataclasses import dataclass

#: This process's FMU files by SHA-256 (hex): written by ShipFmus.setup or install_local.
_STORE: dict[str, pathlib.Path] = {}
_LOCAL_CACHE: list[pathlib.Path] = []  # the temporary cache of install_local, removed at exit


@dataclass(frozen=True)
class FmuSet:
    """The FMUs a run uses, by content: ((model, sha256 hex), ...) sorted by model."""

    files: tuple

    @property
    def digest(self) -> str:
        """One SHA-256 over the set (model names and file hashes): part of every result's key."""
        h = hashlib.sha256()
        for model, sha in self.files:
            h.update(model.encode() + b"\0" + bytes.fromhex(sha))
        return h.hexdigest()

    def paths(self) -> dict:
        """{model: this process's copy}; raises when a file has not been shipped here."""
        missing = [f"{m}.fmu ({sha[:12]})" for m, sha in self.files if sha not in _STORE]
        if missing:
            raise RuntimeError(
                f"this process has no copy of {', '.join(missing)}: the client did not ship it "
                "(dct.sweep.fmustore.ShipFmus on a Dask worker, install_local in the client)"
            )
        return {m: _STORE[sha] for m, sha in self.files}


@dataclass(frozen=True)
class FmuShipment:
    """An FmuSet and the bytes of its files, read once by the client."""

    fmus: FmuSet
    blobs: dict  # sha256 hex -> bytes

    @classmethod
    def read(cls, files: dict) -> FmuShipment:
        """{model: path} -> the files' bytes and digests."""
        blobs, entries = {}, []
        for model in sorted(files):
            data = pathlib.Path(files[model]).read_bytes()
            sha = hashlib.sha256(data).hexdigest()
            blobs[sha] = data
            entries.append((model, sha))
        return cls(FmuSet(tuple(entries)), blobs)

    def install_local(self):
        """Makes the files available to run_task in this process (serial execution)."""
        if not _LOCAL_CACHE:
            _LOCAL_CACHE.append(pathlib.Path(tempfile.mkdtemp(prefix="dct_fmus_")))
            atexit.register(shutil.rmtree, _LOCAL_CACHE[0], ignore_errors=True)
        _install(_LOCAL_CACHE[0], self.blobs)

    def ship(self, client):
        """Registers the ShipFmus plugin on a Dask client: every worker, also a later one, gets
        the files before its next task."""
        register = getattr(client, "register_plugin", None) or client.register_worker_plugin  # dask < 2023.9.2
        register(ShipFmus(self))


def _install(folder: pathlib.Path, blobs: dict):
    """Writes each blob as folder/<sha256>.fmu (atomically; a file already there with the right
    hash is kept) and registers it in the store."""
    folder.mkdir(parents=True, exist_ok=True)
    for sha, data in blobs.items():
        if hashlib.sha256(data).hexdigest() != sha:  # a corrupted transfer: never run it
            raise ValueError(f"an FMU's bytes do not match their SHA-256 {sha[:12]}")
        path = folder / f"{sha}.fmu"
        if not (path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() == sha):
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        _STORE[sha] = path


def store() -> dict:
    """{sha256: path} of this process (for tests and diagnostics)."""
    return {sha: str(p) for sha, p in _STORE.items()}


try:
    from distributed.diagnostics.plugin import WorkerPlugin
except ImportError:  # the package without its [sweep] extra: serial sweeps only
    WorkerPlugin = object


class ShipFmus(WorkerPlugin):
    """Writes a shipment's FMUs into each worker's local directory (module docstring). The bytes
    are dropped once written: the scheduler keeps its own copy of the plugin for later workers."""

    def __init__(self, shipment: FmuShipment):
        self.name = f"dct-fmus-{shipment.fmus.digest[:16]}"
        self.shipment = shipment

    def setup(self, worker):
        _install(pathlib.Path(worker.local_directory) / "dct-fmus", self.shipment.blobs)
        self.shipment = FmuShipment(self.shipment.fmus, {})
