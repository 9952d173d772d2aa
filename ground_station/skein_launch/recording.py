"""Read-only queries on the ground station's SQLite recording. The recording is in WAL mode, so
these work while skein-ground is still writing; before it exists they return None."""
import contextlib
import sqlite3
import urllib.request


def _query_one(db, sql):
    """The first column of the first row, or None if the file or table is not there (yet)."""
    try:
        uri = "file:" + urllib.request.pathname2url(db) + "?mode=ro"
        with contextlib.closing(sqlite3.connect(uri, uri=True, timeout=1.0)) as con:
            row = con.execute(sql).fetchone()
    except sqlite3.Error:
        return None
    return row[0] if row else None


def max_step(db):
    """The highest step with a recorded state, or None."""
    value = _query_one(db, "SELECT MAX(step) FROM states")
    return int(value) if value is not None else None


def mission_start_ns(db):
    """The mission's start time (CLOCK_REALTIME ns) the ground station recorded, or None."""
    value = _query_one(db, "SELECT value FROM meta WHERE key = 'mission_start_time_ns'")
    try:
        return int(value) if value is not None else None
    except ValueError:
        return None
