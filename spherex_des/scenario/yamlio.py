"""Safe YAML reading with duplicate-key rejection and a line number for every key path.

Only plain YAML data is accepted (``yaml.safe_load`` semantics): tags such as
``!!python/object`` are refused, and a mapping that repeats a key is an error, not a silent
overwrite.
"""

from __future__ import annotations

from typing import Any

import yaml

from spherex_des.scenario.errors import Issue, ScenarioError

#: Largest scenario or spec file accepted, bytes.
MAX_FILE_BYTES = 1_000_000

Path = tuple[str | int, ...]


def _walk(node: yaml.Node, path: Path, lines: dict[Path, int], issues: list[Issue], source: str,
          depth: int) -> None:
    if depth > 64:
        issues.append(Issue(source, _dotted(path), "nesting deeper than 64 levels", node.start_mark.line + 1))
        return
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                issues.append(Issue(source, _dotted(path), "mapping keys must be plain strings",
                                    key_node.start_mark.line + 1))
                continue
            key = key_node.value
            if key == "<<":
                continue
            line = key_node.start_mark.line + 1
            if key in seen:
                issues.append(Issue(source, _dotted((*path, key)),
                                    f"duplicate key (first defined on line {seen[key]})", line))
                continue
            seen[key] = line
            lines[(*path, key)] = line
            _walk(value_node, (*path, key), lines, issues, source, depth + 1)
            lines[(*path, key)] = line
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            _walk(item, (*path, index), lines, issues, source, depth + 1)


def _dotted(path: Path) -> str:
    return ".".join(str(p) for p in path)


def parse_yaml(text: str | bytes, source: str) -> tuple[Any, dict[Path, int]]:
    """Parse YAML text into plain data and a map from key path to line number.

    Parameters
    ----------
    text : str or bytes
        Document text (bytes must be UTF-8).
    source : str
        Name used in error messages.

    Returns
    -------
    data, lines
        The document as Python data, and the 1-based line of each key path.

    Raises
    ------
    ScenarioError
        On undecodable bytes, YAML syntax errors, unsupported tags, duplicate keys or an
        oversized document.
    """
    if isinstance(text, bytes):
        raw = text
        if len(raw) > MAX_FILE_BYTES:
            raise ScenarioError([Issue(source, "", f"file is {len(text)} bytes; the limit is {MAX_FILE_BYTES}")])
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            line = raw[: exc.start].count(b"\n") + 1
            raise ScenarioError([Issue(source, "", f"not UTF-8 text (bad byte at offset {exc.start})",
                                       line)]) from None
    if len(text) > MAX_FILE_BYTES:
        raise ScenarioError([Issue(source, "", f"text is {len(text)} characters; the limit is {MAX_FILE_BYTES}")])
    try:
        loader = yaml.SafeLoader(text)
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise ScenarioError([Issue(source, "", f"unacceptable character {exc.character!r} in YAML text",
                                   line)]) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None, {}
        issues: list[Issue] = []
        lines: dict[Path, int] = {}
        _walk(node, (), lines, issues, source, 0)
        if issues:
            raise ScenarioError(issues)
        data = loader.construct_document(node)
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark
        problem = exc.problem or str(exc)
        if "constructor for the tag" in problem:
            problem = f"unsupported YAML tag ({problem.split('tag', 1)[1].strip()}); only plain data is accepted"
        raise ScenarioError([Issue(source, "", problem, mark.line + 1 if mark else None)]) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        raise ScenarioError([Issue(source, "", f"YAML syntax error: {exc.problem or exc}",
                                   mark.line + 1 if mark else None)]) from None
    except yaml.YAMLError as exc:
        raise ScenarioError([Issue(source, "", f"YAML error: {exc}")]) from None
    except RecursionError:
        raise ScenarioError([Issue(source, "", "document nested too deeply")]) from None
    finally:
        loader.dispose()
    return data, lines


def parse_scalar(text: str, source: str) -> Any:
    """Parse an override value (``--set key=VALUE``) as a YAML scalar or flow collection."""
    if text.strip() == "":
        return ""
    data, _ = parse_yaml(text, source)
    return data
