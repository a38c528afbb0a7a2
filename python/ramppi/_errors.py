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

    def __reduce__(self):
        return (type(self), (self.message,))


class PluginError(Error):
    """A plugin that cannot be found or loaded, or that failed while it ran (a Python
    plugin's exception, with its traceback)."""


class BackendError(Error):
    """The backend is unavailable (``backend = "cuda"`` without a GPU, the CUDA backend not
    built, or a Python plugin asked to run on the GPU) or a GPU call failed."""
