"""ramppi's exceptions: what the C++ core raises, as Python classes.

ConfigError keeps the CLI's message (``ramppi validate`` prints the same text after
``error:``) and takes the position apart: ``file``, ``line``, ``column`` and ``key``.
"""

import re

__all__ = ["Error", "ConfigError", "PluginError", "BackendError"]


class Error(RuntimeError):
    """Base class of ramppi's errors."""


_WHERE = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<column>\d+): (?P<rest>.*)$", re.S)
_SET = re.compile(r"^--set (?P<key>[^=\s]+)=(?P<value>.*?): (?P<rest>.*)$", re.S)
_KEY_VALUE = re.compile(r"^(?P<key>[A-Za-z0-9_\-\[\].]+) = ")
_UNKNOWN = re.compile(r"^unknown key '(?P<key>[^']+)' in \[(?P<table>[^\]]+)\]")
_TABLE = re.compile(r"^\[(?P<table>[^\]]+)\]")
_CANNOT_OPEN = re.compile(r"^(?P<file>.+?): cannot open")


def _key_of(rest):
    m = _UNKNOWN.match(rest)
    if m:
        table = m.group("table")
        return m.group("key") if table == "top level" else f"{table}.{m.group('key')}"
    m = _KEY_VALUE.match(rest)
    if m:
        return m.group("key")
    m = _TABLE.match(rest)
    if m:
        return m.group("table")
    return None


_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_LINE_KEY = re.compile(r'^\s*("[^"]*"|[A-Za-z0-9_\-]+)\s*=')


def key_at(text, line):
    """The dotted path of the key on line ``line`` (1-based) of TOML text written one key per
    line ([[cost]] entries as cost[0], cost[1], ...); None where that line holds no key."""
    lines = text.splitlines()
    if not 0 < line <= len(lines):
        return None
    table, counts = "", {}
    for i, ln in enumerate(lines[:line], 1):
        m = _HEADER.match(ln)
        if m and not _LINE_KEY.match(ln):
            name = m.group(2).replace('"', "")
            if m.group(1) == "[[":
                counts[name] = counts.get(name, -1) + 1
                table = f"{name}[{counts[name]}]"
            else:
                # A sub-table of an array entry ([cost.sub] after [[cost]]) belongs to it.
                head = name.split(".")[0]
                table = name if head not in counts else f"{head}[{counts[head]}]" + name[len(head):]
            if i == line:
                return table
            continue
        if i == line:
            k = _LINE_KEY.match(ln)
            if not k:
                return None
            key = k.group(1).strip('"')
            return f"{table}.{key}" if table else key
    return None


class ConfigError(Error, ValueError):
    """A config that cannot be used.

    ``str(e)`` is the CLI's message, ``file:line:column: key = value: problem``.

    Attributes:
        message: that message.
        file: the config file (``"<dict>"`` for ``Controller.from_dict``, ``"<text>"`` or the
            source name for ``from_toml``); None where the message names none.
        line, column: the position in that file (1-based), None where there is none (an
            override: its ``key`` says which).
        key: the dotted key the error is about (``"controller.samples"``,
            ``"cost[0].weight"``; for an override, the override's key), or None.
        override: ``"key=value"`` of the override the error is about, or None.
    """

    def __init__(self, message):
        super().__init__(message)
        self.message = message
        self.file = self.line = self.column = self.key = self.override = None
        rest = message
        m = _SET.match(message)
        if m:
            self.key = m.group("key")
            self.override = f"{m.group('key')}={m.group('value')}"
            return
        m = _WHERE.match(message)
        if m:
            self.file = m.group("file")
            self.line = int(m.group("line"))
            self.column = int(m.group("column"))
            rest = m.group("rest")
        else:
            m = _CANNOT_OPEN.match(message)
            if m:
                self.file = m.group("file")
        self.key = _key_of(rest)
        if self.key is not None and self.line is not None and self.file and not self.file.startswith("<"):
            # The key as the config spells it: a plugin's "cvar.alpha" is controller.risk.alpha.
            try:
                with open(self.file, encoding="utf-8", errors="replace") as f:
                    self.key = key_at(f.read(), self.line) or self.key
            except OSError:
                pass

    def locate_in(self, text):
        """Sets ``key`` from the TOML ``text`` the error's line is in (from_toml, from_dict)."""
        if self.key is not None and self.line is not None:
            self.key = key_at(text, self.line) or self.key

    def __reduce__(self):
        return (type(self), (self.message,))


class PluginError(Error):
    """A plugin that cannot be found or loaded, or that failed while it ran (a Python
    plugin's exception, with its traceback)."""


class BackendError(Error):
    """The backend is unavailable (``backend = "cuda"`` without a GPU, the CUDA backend not
    built, or a Python plugin asked to run on the GPU) or a GPU call failed."""
