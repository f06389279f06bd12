"""Reading model and scenario files strictly: one clear error that names the file and the key.

Every vehicle class and the harness read their YAML through :func:`read_yaml` and
:class:`Reader`:

* the file must be UTF-8 text of at most :data:`MAX_FILE_BYTES`;
* a key that appears twice in one mapping is an error (plain YAML keeps the last value
  silently);
* anchors and aliases are allowed, but a document whose aliases expand past
  :data:`MAX_EXPANDED_NODES` nodes is refused before it is built (a "billion laughs" file of a
  few kilobytes otherwise takes minutes and gigabytes to walk);
* a :class:`Reader` records every key it is asked for; :meth:`Reader.finish` then names any key
  of the file that nobody read, so a typo (``x_z`` for ``xz``, ``tyre_modle``) is an error and
  not a silently dropped value.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import yaml

__all__ = ["ModelError", "read_yaml", "parse_yaml", "Reader", "declares_schema", "scenario_list",
           "MAX_FILE_BYTES",
           "MAX_EXPANDED_NODES"]

#: Largest model or scenario file accepted [bytes].
MAX_FILE_BYTES = 4_000_000
#: Largest number of YAML nodes a document may expand to, aliases counted at every use.
MAX_EXPANDED_NODES = 200_000


class ModelError(ValueError):
    """A model or scenario file is malformed or physically impossible; names file and key."""

    def __init__(self, source, key: str, message: str):
        self.source = str(source)
        self.key = key
        super().__init__(f"{source}: {key}: {message}" if key else f"{source}: {message}")


#: libyaml's parser when PyYAML has it (about ten times faster), else the pure-Python one.
_BASE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _StrictLoader(_BASE_LOADER):
    """A safe loader that refuses duplicate keys and alias expansions past a node budget."""

    def get_single_node(self):
        node = super().get_single_node()
        _check_expansion(node)
        return node

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue        # the base class reports unhashable keys
                if key in seen:
                    raise _DuplicateKey(key, key_node.start_mark.line + 1,
                                        seen[key])
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


class _DuplicateKey(Exception):
    def __init__(self, key, line, first_line):
        self.key, self.line, self.first_line = key, line, first_line


class _TooLarge(Exception):
    pass


def _check_expansion(root) -> None:
    """Count the nodes of ``root`` as if every alias were expanded; raise past the budget.

    Shared sub-trees are counted once per use, with their sizes memoised, so the count itself
    costs one pass over the distinct nodes.
    """
    if root is None:
        return
    sizes: dict[int, int] = {}

    def size(node, depth=0) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if depth > 200:
            raise _TooLarge()
        sizes[key] = 1           # a cycle counts once; PyYAML refuses recursive structures
        total = 1
        if isinstance(node, yaml.SequenceNode):
            for child in node.value:
                total += size(child, depth + 1)
        elif isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                total += size(k, depth + 1) + size(v, depth + 1)
        if total > MAX_EXPANDED_NODES:
            raise _TooLarge()
        sizes[key] = total
        return total

    size(root)


def parse_yaml(text: str, source) -> object:
    """Parse YAML ``text`` strictly (see the module docstring); errors name ``source``."""
    try:
        return yaml.load(text, Loader=_StrictLoader)   # noqa: S506 (a SafeLoader subclass)
    except _DuplicateKey as exc:
        raise ModelError(source, str(exc.key), f"duplicate key (line {exc.line}; first given "
                         f"on line {exc.first_line})") from None
    except _TooLarge:
        raise ModelError(source, "", f"its anchors and aliases expand to more than "
                         f"{MAX_EXPANDED_NODES} nodes (or nest deeper than 200 levels); "
                         "refused") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        problem = getattr(exc, "problem", None)
        raise ModelError(source, "", f"is not valid YAML{where}"
                         + (f" ({problem})" if problem else "")) from None
    except RecursionError:
        raise ModelError(source, "", "nests too deeply to be read") from None


def read_yaml(path, *, mapping: bool = True):
    """Read one YAML file strictly; a :class:`ModelError` naming the file on any problem."""
    path = Path(path)
    try:
        if path.is_dir():
            raise ModelError(path, "", "is a folder, not a YAML file")
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ModelError(path, "", f"is {size} bytes; files over {MAX_FILE_BYTES} bytes "
                             "are refused")
        raw = path.read_bytes()
    except OSError as exc:
        raise ModelError(path, "", f"cannot read the file ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ModelError(path, "", f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at line "
                         f"{line})") from None
    data = _parsed(raw, text, path)
    if mapping and not isinstance(data, dict):
        raise ModelError(path, "", "must be a YAML mapping")
    return data


#: Parsed files by their bytes (:func:`read_yaml`): a registry lookup parses every model file,
#: and a sweep loads the same files for every scenario.
_PARSED: dict = {}
_PARSED_MAX = 256


def _parsed(raw: bytes, text: str, path):
    """:func:`parse_yaml` of ``text``, from the cache when these bytes were parsed before.

    Keyed by the file's content, so an edited file is parsed again; each caller gets its own
    copy. Only successful parses are kept (an error is raised, naming ``path``, every time).
    """
    data = _PARSED.get(raw)
    if data is None:
        data = parse_yaml(text, path)
        if len(_PARSED) >= _PARSED_MAX:
            _PARSED.pop(next(iter(_PARSED)))
        _PARSED[raw] = data
    return _copy(data)


def _copy(x):
    """A deep copy of parsed YAML (mappings, sequences, sets and immutable scalars)."""
    if isinstance(x, dict):
        return {k: _copy(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_copy(v) for v in x]
    if isinstance(x, (set, tuple)):
        return copy.deepcopy(x)
    return x


class Reader:
    """Typed access to a nested mapping that names the file and dotted key on every error.

    Every key asked for (by any accessor, :meth:`has` included) is recorded;
    :meth:`finish` raises for the keys of the mapping, and of every sub-reader, that were never
    asked for: unknown keys, typos among them.
    """

    def __init__(self, source, data: dict, prefix: str = ""):
        self.source, self.data, self.prefix = source, data, prefix
        self.used: set = set()
        self.children: dict[str, Reader] = {}

    def key(self, k: str) -> str:
        """The dotted key of ``k`` for messages."""
        return f"{self.prefix}{k}"

    def fail(self, k: str, msg: str):
        """Raise a :class:`ModelError` for key ``k``."""
        raise ModelError(self.source, self.key(k), msg)

    def has(self, k: str) -> bool:
        """Whether ``k`` is given (and not null)."""
        self.used.add(k)
        return k in self.data and self.data[k] is not None

    def mark(self, *keys: str) -> None:
        """Record keys as known without reading them (free text, comments, provenance)."""
        self.used.update(keys)

    def raw(self, k: str, default=None):
        """The value of ``k`` as it is, recorded as read."""
        self.used.add(k)
        return self.data.get(k, default)

    def sub(self, k: str, optional: bool = False) -> "Reader | None":
        """The mapping under ``k`` as a reader of its own."""
        if not self.has(k):
            if optional:
                return None
            self.fail(k, "missing key")
        v = self.data[k]
        if not isinstance(v, dict):
            self.fail(k, f"must be a mapping, got {type(v).__name__}")
        if k not in self.children:      # one reader per key, so its record of use adds up
            self.children[k] = Reader(self.source, v, self.key(k) + ".")
        return self.children[k]

    def num(self, k: str, default=None, *, positive=False, nonneg=False, lo=None, hi=None,
            lo_incl=None, hi_incl=None) -> float:
        """A finite number; ``lo``/``hi`` exclusive bounds, ``lo_incl``/``hi_incl`` inclusive."""
        if not self.has(k):
            if default is None:
                self.fail(k, "missing key")
            return float(default)
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(k, f"must be a number, got {type(v).__name__} {v!r}")
        v = float(v)
        if not math.isfinite(v):
            self.fail(k, f"must be finite, got {v}")
        if positive and v <= 0:
            self.fail(k, f"must be positive, got {v:g}")
        if nonneg and v < 0:
            self.fail(k, f"must not be negative, got {v:g}")
        if lo is not None and v <= lo:
            self.fail(k, f"must be greater than {lo:g}, got {v:g}")
        if hi is not None and v >= hi:
            self.fail(k, f"must be less than {hi:g}, got {v:g}")
        if lo_incl is not None and v < lo_incl:
            self.fail(k, f"must be at least {lo_incl:g}, got {v:g}")
        if hi_incl is not None and v > hi_incl:
            self.fail(k, f"must be at most {hi_incl:g}, got {v:g}")
        return v

    def text(self, k: str, default=None, choices=None) -> str:
        """A string, optionally one of ``choices``."""
        if not self.has(k):
            if default is None:
                self.fail(k, "missing key")
            return default
        v = self.data[k]
        if not isinstance(v, str):
            self.fail(k, f"must be a string, got {type(v).__name__}")
        if choices is not None and v not in choices:
            self.fail(k, f"must be one of {', '.join(choices)}, got {v!r}")
        return v

    def flag(self, k: str, default: bool) -> bool:
        """True or false."""
        if not self.has(k):
            return default
        v = self.data[k]
        if not isinstance(v, bool):
            self.fail(k, f"must be true or false, got {v!r}")
        return v

    def strings(self, k: str) -> list:
        """A list of strings (empty when not given)."""
        if not self.has(k):
            return []
        v = self.data[k]
        if not isinstance(v, list) or not all(isinstance(a, str) for a in v):
            self.fail(k, "must be a list of strings")
        return list(v)

    def unknown(self) -> list:
        """Dotted keys of this mapping and its sub-readers that were never asked for."""
        out = [self.key(str(k)) for k in self.data if k not in self.used]
        for child in self.children.values():
            out += child.unknown()
        return out

    def finish(self, known: str = "") -> None:
        """Raise for the first unknown key (see :meth:`unknown`); ``known`` lists the valid ones."""
        bad = self.unknown()
        if bad:
            more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
            raise ModelError(self.source, bad[0], "unknown key" + more +
                             (f"; known keys here: {known}" if known else ""))


def declares_schema(path, schema: str) -> bool:
    """Whether a YAML file's top-level ``schema`` is ``schema`` (False for anything unreadable)."""
    try:
        data = read_yaml(path)
    except (ModelError, OSError):
        return False
    return isinstance(data, dict) and data.get("schema") == schema


def scenario_list(path, schema: str, keys, free=()) -> tuple[dict, list]:
    """The top level of a scenario file: ``(defaults, items)``, strictly checked.

    The file holds ``schema`` (which must be ``schema``), ``defaults`` (a mapping whose keys
    are among ``keys``), ``scenarios`` (a non-empty list) and the free-text keys ``free``;
    anything else, or a wrong type, is a :class:`ModelError` naming the file and the key.
    """
    data = read_yaml(path)
    top = Reader(path, data)
    got = top.text("schema")
    if got != schema:
        top.fail("schema", f"must be {schema!r}, got {got!r}")
    defaults = data.get("defaults") or {}
    top.mark("defaults", *free)
    if not isinstance(defaults, dict):
        top.fail("defaults", "must be a mapping")
    bad = sorted(set(defaults) - set(keys))
    if bad:
        top.fail(f"defaults.{bad[0]}", f"unknown key; known keys: {', '.join(keys)}")
    items = top.raw("scenarios")
    top.finish(", ".join(("schema", "defaults", "scenarios") + tuple(free)))   # a typo first
    if not isinstance(items, list) or not items:
        top.fail("scenarios", "must be a non-empty list")
    return defaults, items
