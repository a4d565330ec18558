"""The output folder of a sweep: a manifest and one part file per batch.

::

    results.parquet/
      _manifest.json          the sweep's definition, its SHA-256, size, batching
      part-000000.parquet     designs 0 ... batch_size-1 (column ``design``)
      part-000001.parquet     ...
      _summary.json           written when every batch is done

Each part is written atomically (temporary name, then rename), so a part that
exists is complete: after Ctrl-C or ``kill -9`` the batches still to do are the
ones without a part file.  The names starting with ``_`` or ``.`` are skipped by
pyarrow/pandas, so ``pandas.read_parquet("results.parquet")`` reads the results.
``format="csv"`` writes ``part-NNNNNN.csv`` files instead.
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np

from railstab.errors import RailstabInputError
from railstab.io import write_bytes_atomic, write_json_atomic
from railstab.optional import require_pandas

MANIFEST = "_manifest.json"
SUMMARY = "_summary.json"
FORMATS = ("parquet", "csv")
_PART = re.compile(r"^part-(\d{6,})\.(parquet|csv)$")


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.csv
        import pyarrow.parquet
    except ImportError:
        raise RailstabInputError("--out", "parquet", "pyarrow installed: pip install 'railstab[data]'") from None
    return pyarrow


def part_name(batch: int, fmt: str) -> str:
    return f"part-{batch:06d}.{fmt}"


def completed_batches(out: Path, fmt: str) -> set:
    """Batch numbers whose part file exists in ``out``."""
    if not out.is_dir():
        return set()
    done = set()
    for path in out.iterdir():
        match = _PART.match(path.name)
        if match and match.group(2) == fmt:
            done.add(int(match.group(1)))
    return done


def _our_files(out: Path) -> list:
    return [p for p in out.iterdir()
            if _PART.match(p.name) or p.name in (MANIFEST, SUMMARY)
            or (p.name.startswith((".part-", f".{MANIFEST}", f".{SUMMARY}")) and p.name.endswith(".tmp"))]


def _same_sweep(out: Path, manifest: dict, overwrite: bool) -> bool:
    """Whether ``out`` holds the sweep of ``manifest`` (to resume); checks ``out`` can take it.

    With ``overwrite`` a damaged manifest counts as another sweep (its files are replaced).
    """
    if out.exists() and not out.is_dir():
        raise RailstabInputError("--out", str(out), "a folder (it is a file)")
    try:
        old = read_manifest(out) if (out / MANIFEST).exists() else None
    except RailstabInputError:
        if not overwrite:
            raise
        old = None
    same = old is not None and old["definition_sha256"] == manifest["definition_sha256"] and all(
        old[k] == manifest[k] for k in ("batch_size", "format", "designs"))
    if out.is_dir() and any(out.iterdir()) and not same and not overwrite:
        what = (f"holds another sweep (definition {old['definition_sha256'][:12]}, "
                f"batch size {old['batch_size']}, format {old['format']})"
                if old else "is not empty and holds no sweep")
        raise RailstabInputError("--out", str(out), f"an empty folder or the folder of this same sweep "
                                 f"(definition {manifest['definition_sha256'][:12]}); it {what}: "
                                 "use --overwrite to replace it, or another --out")
    if overwrite and out.is_dir() and set(out.iterdir()) - set(_our_files(out)):
        raise RailstabInputError("--out", str(out), "a folder holding only sweep files "
                                 "(--overwrite removes only those; this one holds others)")
    return same and not overwrite


def check_output(out, manifest: dict, overwrite: bool = False) -> set:
    """The batches of the sweep of ``manifest`` already done in ``out`` (none with
    ``overwrite``), after checking that ``out`` can take that sweep; writes nothing."""
    out = Path(out)
    return completed_batches(out, manifest["format"]) if _same_sweep(out, manifest, overwrite) else set()


def prepare_output(out, manifest: dict, overwrite: bool = False) -> set:
    """Make ``out`` ready for the sweep of ``manifest``; return the batches already done.

    A folder holding the same sweep (same definition hash) is resumed; another
    sweep's folder, or a non-empty folder that is not a sweep, is an error.
    ``overwrite`` starts afresh: it removes the sweep files found (only those).
    """
    out = Path(out)
    same = _same_sweep(out, manifest, overwrite)
    if out.is_dir() and not same:
        for path in _our_files(out):
            path.unlink()
    out.mkdir(parents=True, exist_ok=True)
    for stale in out.glob(".part-*.tmp"):
        stale.unlink()
    if not same:
        write_json_atomic(out / MANIFEST, manifest)
    return completed_batches(out, manifest["format"])


#: Keys of a manifest and their types (``definition`` is checked by :func:`_check_definition`).
_MANIFEST_KEYS = {"definition_sha256": str, "designs": int, "batch_size": int, "batches": int, "format": str,
                  "parameters": list, "analysis": str, "definition": dict}
#: Largest manifest read [bytes] (a CSV table of designs is not in it: it holds the definition only).
MANIFEST_LIMIT = 10_000_000


def read_manifest(out) -> dict:
    """The manifest of a sweep folder, checked to be one railstab wrote.

    Raises
    ------
    RailstabInputError
        No readable manifest, or one with missing keys or values of the wrong type.
    """
    path = Path(out) / MANIFEST

    def damaged(what: str):
        return RailstabInputError("sweep folder", str(out), f"a folder with a readable {MANIFEST} ({what}); "
                                  "rerun the sweep with --overwrite")

    try:
        if path.stat().st_size > MANIFEST_LIMIT:
            raise damaged(f"larger than {MANIFEST_LIMIT:,} bytes")
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RailstabInputError("sweep folder", str(out), f"a folder written by railstab sweep "
                                 f"(it has no {MANIFEST})") from None
    except (OSError, ValueError, RecursionError) as exc:
        raise damaged(exc.__class__.__name__) from None
    if not isinstance(manifest, dict):
        raise damaged(f"a {type(manifest).__name__}, not an object")
    for key, kind in _MANIFEST_KEYS.items():
        value = manifest.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise damaged(f"{key} is {value!r:.40}, not {kind.__name__}")
    if manifest["format"] not in FORMATS or manifest["batch_size"] < 1 or manifest["batches"] < 0 \
            or not all(isinstance(name, str) for name in manifest["parameters"]):
        raise damaged("format, batch_size, batches or parameters out of range")
    if not _definition_ok(manifest["definition"]):
        raise damaged("definition.designs.factors is not a list of design factors")
    return manifest


def _definition_ok(definition: dict) -> bool:
    """Whether the design factors are what :func:`railstab.analysis.sweep.plot_roles` reads."""
    factors = (definition.get("designs") or {}).get("factors") if isinstance(definition.get("designs"), dict) \
        else None
    if not isinstance(factors, list):
        return False
    for factor in factors:
        if not isinstance(factor, dict) or not isinstance(factor.get("name", ""), str):
            return False
        kind = factor.get("kind")
        if kind == "grid" and not isinstance(factor.get("size"), int):
            return False
        if kind == "random" and not (isinstance(factor.get("distributions"), list) and all(
                isinstance(d, dict) and isinstance(d.get("name"), str) for d in factor["distributions"])):
            return False
        if kind == "table" and not (isinstance(factor.get("names"), list)
                                    and all(isinstance(n, str) for n in factor["names"])):
            return False
    return True


def table_of(design_index: np.ndarray, columns: dict):
    """A pyarrow Table: ``design`` (int64) then the columns in order."""
    pa = _pyarrow()
    arrays = {"design": pa.array(np.asarray(design_index, dtype=np.int64))}
    for name, values in columns.items():
        values = np.asarray(values)
        arrays[name] = pa.array(values.tolist() if values.dtype == object else values)
    return pa.table(arrays)


def write_part(out, batch: int, fmt: str, table) -> Path:
    """Write one batch's table atomically as ``part-NNNNNN.<fmt>``."""
    pa = _pyarrow()
    buffer = io.BytesIO()
    if fmt == "parquet":
        # Dictionary encoding only for text (status) columns: on floats it costs 6x
        # the write time and saves nothing.
        text = [f.name for f in table.schema if pa.types.is_string(f.type) or pa.types.is_large_string(f.type)]
        pa.parquet.write_table(table, buffer, use_dictionary=text or False)
    else:
        pa.csv.write_csv(table, buffer)
    path = Path(out) / part_name(batch, fmt)
    write_bytes_atomic(path, buffer.getvalue())
    return path


def write_summary(out, summary: dict) -> None:
    write_json_atomic(Path(out) / SUMMARY, summary)


def _damaged_part(path: Path, exc: Exception) -> RailstabInputError:
    return RailstabInputError("sweep folder", str(path.parent), f"readable part files; {path.name} is damaged "
                              f"({exc.__class__.__name__}): rerun the sweep with --overwrite")


def _part_schema(path: Path, fmt: str):
    pa = _pyarrow()
    try:
        schema = pa.parquet.read_schema(path) if fmt == "parquet" else _read_csv_part(path).schema
    except (pa.ArrowException, OSError, ValueError) as exc:
        raise _damaged_part(path, exc) from None
    if "design" not in schema.names:
        raise _damaged_part(path, KeyError("design"))
    return schema


def part_columns(out, numeric: bool = False) -> list:
    """The column names of a sweep folder's results (over all its part files: a batch whose
    designs all failed may lack outputs the others have); only numeric ones with ``numeric``."""
    pa = _pyarrow()
    out = Path(out)
    fmt = read_manifest(out)["format"]
    names = {"design": True}
    for batch in sorted(completed_batches(out, fmt)):
        for column in _part_schema(out / part_name(batch, fmt), fmt):
            is_number = pa.types.is_integer(column.type) or pa.types.is_floating(column.type)
            names[column.name] = names.get(column.name, True) and is_number
    return [name for name, is_number in names.items() if is_number or not numeric]


def load_sweep(out, allow_incomplete: bool = False, columns=None):
    """The results of a sweep folder as a pandas DataFrame, ordered by design.

    ``columns`` selects the columns to read (``design`` always comes along), which
    keeps a sweep of 10^8 designs summarisable in memory.

    Raises
    ------
    RailstabInputError
        Batches are missing (unless ``allow_incomplete``) or the folder is no sweep.
    """
    pd = require_pandas()
    pa = _pyarrow()
    out = Path(out)
    manifest = read_manifest(out)
    fmt = manifest["format"]
    done = sorted(completed_batches(out, fmt))
    missing = manifest["batches"] - len(done)
    if missing and not allow_incomplete:
        raise RailstabInputError("sweep folder", str(out), f"a complete sweep; {missing} of "
                                 f"{manifest['batches']} batches are missing (rerun the sweep to finish it)")
    if columns is not None:
        columns = ["design", *[c for c in dict.fromkeys(columns) if c != "design"]]
    tables = [_read_part(out / part_name(b, fmt), fmt, columns) for b in done]
    if not tables:
        return pd.DataFrame(columns=["design"])
    try:
        table = pa.concat_tables(tables, promote_options="permissive")
    except pa.ArrowException as exc:  # a column of different types in different parts
        raise RailstabInputError("sweep folder", str(out), f"part files of one sweep ({exc.__class__.__name__}: "
                                 "their columns differ): rerun the sweep with --overwrite") from None
    absent = [c for c in columns or () if c not in table.column_names]
    if absent:
        raise RailstabInputError("sweep folder", str(out), f"part files with the column {absent[0]} of its "
                                 "manifest: rerun the sweep with --overwrite")
    return table.to_pandas().sort_values("design", kind="stable").reset_index(drop=True)


def _read_part(path: Path, fmt: str, columns=None):
    """One part file as a pyarrow Table: ``design`` and those of ``columns`` it has (all without)."""
    pa = _pyarrow()
    if columns is not None:
        present = _part_schema(path, fmt).names
        columns = [c for c in columns if c in present]
    try:
        table = (pa.parquet.read_table(path, columns=columns) if fmt == "parquet"
                 else _read_csv_part(path, columns=columns))
    except (pa.ArrowException, OSError, ValueError) as exc:
        raise _damaged_part(path, exc) from None
    if "design" not in table.column_names:
        raise _damaged_part(path, KeyError("design"))
    return table


def _read_csv_part(path, columns=None):
    """A CSV part with its numbers as float64 (CSV drops the ".0" of 5e5), ``design`` int64."""
    pa = _pyarrow()
    table = pa.csv.read_csv(path, convert_options=pa.csv.ConvertOptions(include_columns=columns))
    fields = [pa.field(f.name, pa.float64()) if f.name != "design" and pa.types.is_integer(f.type) else f
              for f in table.schema]
    return table.cast(pa.schema(fields))
