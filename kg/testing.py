"""Test support: one FalkorDB server per test process, shared by every test module that asks.

pytest would start one server per module for a session-scoped fixture defined in each module; the
process-wide singleton here makes it one per test session. It is stopped at interpreter exit.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

_server = None
_store = None
_data_dir: Path | None = None


def shared_store():
    """A BoltStore on a FalkorDB started for this process, loaded with kg/data."""
    global _server, _store, _data_dir
    if _store is None:
        from kg.server import FalkorDBServer
        from kg.store import BoltStore
        from kg.validate import load_data

        _data_dir = Path(tempfile.mkdtemp(prefix="road-kg-test-"))
        _server = FalkorDBServer(_data_dir).start()
        _store = BoltStore(_server.uri, flavour="falkordb")
        _store.load(load_data())
        atexit.register(_shutdown)
    return _store


def _shutdown() -> None:
    global _server, _store
    if _store is not None:
        _store.close()
        _store = None
    if _server is not None:
        _server.stop()
        _server = None
    if _data_dir is not None:
        shutil.rmtree(_data_dir, ignore_errors=True)
