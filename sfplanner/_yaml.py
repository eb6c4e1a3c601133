"""Bounded YAML reading for every YAML file sfplanner reads (mechanism files, ``--start`` files).

``yaml.safe_load`` builds no objects beyond plain data, but it still accepts inputs
whose *expanded* size is unbounded (an alias "bomb": a 500-byte file whose aliases
expand to 10^9 nodes as soon as anything walks it, e.g. an error message printing it),
nesting deep enough to exhaust the interpreter's stack, and duplicate mapping keys
(the last silently wins).  :func:`load_yaml` refuses all of these before any value
reaches the caller:

* at most :data:`MAX_BYTES` bytes of text;
* nesting at most :data:`MAX_DEPTH` collections deep (checked while composing, so a
  deep file never recurses further);
* at most :data:`MAX_ALIASES` alias uses (``*name``), no recursive alias, and at most
  :data:`MAX_NODES` nodes once every alias is expanded: so a document is as large as
  its expansion, and whatever walks it (validation, messages) does bounded work.
  Aliases are allowed within these bounds (``bounds: {a: &lim [-1, 1], b: *lim}``);
* no mapping key twice (the error names the key and both lines).

Every refusal is a :class:`YamlLimitError` (a ``ValueError``) whose message names the
line; callers prefix the file name.  :func:`preview` is the bounded ``repr`` every
error message uses to show a user value.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import PREVIEW_CHARS, preview  # noqa: F401 - the bounded repr lives with the errors (no YAML)

#: Largest YAML text read (bytes); a mechanism file is a few kB.
MAX_BYTES = 1_000_000
#: Deepest nesting of collections (a mechanism file needs 4).
MAX_DEPTH = 32
#: Most alias uses (``*name``) in one document.
MAX_ALIASES = 100
#: Most nodes (scalars and collections) in a document once its aliases are expanded.
MAX_NODES = 100_000


class YamlLimitError(ValueError):
    """A YAML text that is malformed or exceeds a limit; ``line`` is 1-based (0: unknown)."""

    def __init__(self, message: str, line: int = 0) -> None:
        super().__init__(message)
        self.line = line




def _line(mark) -> int:
    return mark.line + 1 if mark is not None else 0


try:  # libyaml's parser makes the events (10x faster than PyYAML's); the Python composer below
    from yaml._yaml import CParser as _Parser  # makes the nodes, so that it can bound them

    class _Base(_Parser, yaml.composer.Composer, yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        def __init__(self, stream) -> None:
            _Parser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)

        # the Python composer, not libyaml's recursive one (which crashes on deep nesting)
        get_single_node = yaml.composer.Composer.get_single_node
        compose_document = yaml.composer.Composer.compose_document
except ImportError:  # PyYAML without libyaml
    _Base = yaml.SafeLoader  # type: ignore[misc, assignment]


class _BoundedLoader(_Base):  # type: ignore[valid-type, misc]
    """A safe loader that bounds depth and aliases while composing and refuses duplicate keys."""

    def __init__(self, stream) -> None:
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent, index):  # noqa: D102 - the Composer's hook, bounded
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise YamlLimitError(f"line {_line(mark)}: more than {MAX_ALIASES} aliases (*name); "
                                     "write the values out", _line(mark))
            return yaml.composer.Composer.compose_node(self, parent, index)
        if self.check_event(yaml.SequenceStartEvent, yaml.MappingStartEvent):
            self._depth += 1
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise YamlLimitError(f"line {_line(mark)}: nested more than {MAX_DEPTH} levels deep", _line(mark))
            try:
                return yaml.composer.Composer.compose_node(self, parent, index)
            finally:
                self._depth -= 1
        return yaml.composer.Composer.compose_node(self, parent, index)

    def construct_mapping(self, node, deep=False):  # noqa: D102 - duplicate keys refused
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: SafeConstructor says so below
                    continue
                line = _line(key_node.start_mark)
                if first is not None:
                    raise YamlLimitError(f"line {line}: duplicate key {preview(key)} (first at line {first}); "
                                         "give each key once", line)
                seen[key] = line
        return super().construct_mapping(node, deep=deep)


def _expanded_size(root) -> int:
    """Nodes in the tree of ``root`` with every alias expanded (memoised: linear time); raises
    YamlLimitError beyond MAX_NODES or on a recursive alias."""
    size: dict[int, int] = {}
    active: set[int] = set()

    def visit(node) -> int:
        key = id(node)
        if key in size:
            return size[key]
        if key in active:
            raise YamlLimitError(f"line {_line(node.start_mark)}: a recursive alias (a collection contains itself)",
                                 _line(node.start_mark))
        total = 1
        if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
            active.add(key)
            children = node.value if isinstance(node, yaml.SequenceNode) else [n for kv in node.value for n in kv]
            for child in children:
                total += visit(child)  # depth <= MAX_DEPTH: the composer checked it
                if total > MAX_NODES:
                    break
            active.discard(key)
        if total > MAX_NODES:
            raise YamlLimitError(f"line {_line(node.start_mark)}: more than {MAX_NODES} values once its aliases "
                                 "are expanded", _line(node.start_mark))
        size[key] = total
        return total

    visit(root)
    return size[id(root)]


def load_yaml(text: str | bytes) -> Any:
    """Parse one YAML document within the limits of this module (plain data, as ``yaml.safe_load``).

    Raises :class:`YamlLimitError` for malformed YAML (with the line and the parser's
    problem) and for every limit exceeded.
    """
    if isinstance(text, bytes):
        if len(text) > MAX_BYTES:
            raise YamlLimitError(f"larger than {MAX_BYTES} bytes (a mechanism or configuration file is a few kB)")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise YamlLimitError(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        raise YamlLimitError(f"larger than {MAX_BYTES} bytes (a mechanism or configuration file is a few kB)")
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_size(node)
        return loader.construct_document(node)
    except YamlLimitError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise YamlLimitError(f"malformed YAML: {where}{problem}", _line(mark)) from None
    except ValueError as exc:  # a value the constructor refuses (e.g. an integer of 5000 digits)
        raise YamlLimitError(f"a value cannot be read: {preview(str(exc), 120)}") from None
    except RecursionError:  # a limit above should have caught it; never a raw RecursionError
        raise YamlLimitError(f"nested too deeply (more than {MAX_DEPTH} levels)") from None
    finally:
        loader.dispose()


def read_yaml(path: str | Path) -> Any:
    """:func:`load_yaml` of a file, reading at most MAX_BYTES + 1 bytes of it (OSError passes through)."""
    with open(path, "rb") as fh:
        data = fh.read(MAX_BYTES + 1)
    return load_yaml(data)
