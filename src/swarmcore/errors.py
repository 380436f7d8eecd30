"""The errors swarmcore raises for input it cannot serve. A leaf: every module may import it.

Each message names the field, key or file at fault and what is allowed, so that the command
line and the workflow can show it as it is, without a traceback.
"""

from __future__ import annotations


class ParameterError(ValueError):
    """A parameter outside what is allowed; the message names the field."""


class UnknownStrategyError(ValueError):
    """A strategy name, or a strategy parameter, that swarmcore does not know."""


class ConfigError(ValueError):
    """A config value the schema allows but the code cannot serve; the message names the key."""


class DatasetError(ParameterError):
    """A data set file that is missing, unreadable or not what it should be (names the file)."""


class WeightsError(ParameterError):
    """A weights or checkpoint file that is missing, unreadable or not a network of Fig. 4."""


class CodeChangedError(RuntimeError):
    """The code of a rule changed between planning a job and running it."""


def one_line(exc: BaseException, limit: int = 160) -> str:
    """An exception from a library (zipfile, torch, ...) as one short line: its type and its
    message with whitespace collapsed, cut at ``limit`` characters."""
    text = " ".join(str(exc).split())
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
