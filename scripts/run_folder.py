"""The run folder as the Python tools read it: timeseries.csv and summary.json, in the format
scripts/run_folder.json declares (the one declaration the C++ writer is built from too).

Every reader raises RunFolderError, whose text names the file and what is wrong with it; each
tool decides how to report it.
"""
import csv
import json
import os

_DECLARATION_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "run_folder.json")
with open(_DECLARATION_PATH, encoding="utf-8") as _f:
    DECLARATION = json.load(_f)

VERSION = DECLARATION["version"]
VERSION_KEY = DECLARATION["summary"]["version_key"]
TIMESERIES = DECLARATION["timeseries"]["file"]
SUMMARY = DECLARATION["summary"]["file"]


class RunFolderError(ValueError):
    """A run folder's file is missing, unreadable, or not in the declared format."""


def _expand(name, lists, joints):
    if not lists:
        return [name]
    (placeholder, values), rest = lists[0], lists[1:]
    if values == "joints":
        values = [str(j) for j in range(1, joints + 1)]
    names = []
    for value in values:
        names += _expand(name.replace("{%s}" % placeholder, value), rest, joints)
    return names


def timeseries_columns(agents, joints=3, version=VERSION):
    """timeseries.csv's columns, in order, for `agents` arms of `joints` joints each, as a folder
    of `version` has them."""
    declared = [c for c in DECLARATION["timeseries"]["columns"] if c.get("since", 1) <= version]
    names = []
    for column in (c for c in declared if not c.get("per_agent")):
        names += _expand(column["name"], column.get("lists", []), joints)
    for agent in range(1, agents + 1):
        for column in (c for c in declared if c.get("per_agent")):
            names += _expand(column["name"].replace("{agent}", str(agent)),
                             column.get("lists", []), joints)
    return names


def read_header(path):
    """The column names of a timeseries.csv (its first row, stripped)."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            header = [h.strip() for h in next(csv.reader(f), [])]
    except FileNotFoundError:
        raise RunFolderError(f"{path}: missing") from None
    except OSError as e:
        raise RunFolderError(f"{path}: {e.strerror}") from None
    if not header:
        raise RunFolderError(f"{path}: file is empty (no header row)")
    return header


def check_columns(path, header, wanted):
    """RunFolderError naming the first of `wanted` that `header` lacks."""
    missing = [c for c in wanted if c not in header]
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise RunFolderError(f"{path}: missing column '{missing[0]}'{more}")


def first_bad_row(path, header, wanted):
    """The first line of the file whose field count, or one of whose `wanted` fields, is wrong,
    in words with its line number (line 1 is the header)."""
    wanted = set(wanted)
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        next(reader)
        for line_no, row in enumerate(reader, start=2):
            if len(row) != len(header):
                return (f"malformed row at line {line_no}: {len(row)} fields, header has "
                        f"{len(header)}")
            for name, field in zip(header, row):
                if name in wanted:
                    try:
                        float(field)
                    except ValueError:
                        return (f"malformed row at line {line_no}: column '{name}' is not a "
                                f"number: {field!r}")
    return "malformed row"


def read_columns(path, wanted):
    """{column: numpy array} of the `wanted` columns of a timeseries.csv; RunFolderError when a
    column is missing, a row does not parse (with its line number) or there is no data row."""
    import warnings

    import numpy as np

    header = read_header(path)
    check_columns(path, header, wanted)
    try:
        with warnings.catch_warnings():  # an empty file warns; reported just below instead
            warnings.simplefilter("ignore")
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2,
                              usecols=[header.index(c) for c in wanted])
    except ValueError:
        raise RunFolderError(f"{path}: {first_bad_row(path, header, wanted)}") from None
    if data.shape[0] == 0:
        raise RunFolderError(f"{path}: no data rows")
    return dict(zip(wanted, data.T))


def read_rows(path):
    """Every row of a timeseries.csv as a {column: text} dict; RunFolderError when it has none."""
    read_header(path)  # missing, unreadable or empty: named there
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise RunFolderError(f"{path}: no rows")
    return rows


def read_summary(folder):
    """summary.json of a run folder as a dict; RunFolderError when it is missing, not a JSON
    object, or of a format newer than this reader's (a folder before versions counts as 1)."""
    path = os.path.join(folder, SUMMARY)
    try:
        with open(path, encoding="utf-8") as f:
            summary = json.load(f)
    except FileNotFoundError:
        raise RunFolderError(f"{path}: missing") from None
    except OSError as e:
        raise RunFolderError(f"{path}: {e.strerror}") from None
    except ValueError as e:
        raise RunFolderError(f"{path}: not JSON ({e})") from None
    if not isinstance(summary, dict):
        raise RunFolderError(f"{path}: not a JSON object")
    version = summary.get(VERSION_KEY, 1)
    if not isinstance(version, int) or version > VERSION:
        raise RunFolderError(f"{path}: {VERSION_KEY} {version!r}: this coop-dds reads run folders "
                             f"up to version {VERSION}")
    return summary
