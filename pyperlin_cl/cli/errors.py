"""How ``pyperlin-cl`` reports errors: exit statuses, and API messages told in option names.

The library checks its arguments and names the Python parameter at fault (``octaves must
be ...``, ``use overwrite=True``); the command does not check them again. It rewrites the
message instead, by :data:`PARAMETER_OPTIONS`, into the option the user typed
(``--octaves must be ...``, ``use --force``). What only the command line decides (which
options a format reads, how ``--output`` picks the format) raises :class:`UsageError`.
"""

from __future__ import annotations

import re

EXIT_USAGE = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130

EXIT_STATUS_HELP = f"""\
exit status:
  0    done
  {EXIT_FAILURE}    the run failed (device, memory or file-system error such as a full disk)
  {EXIT_USAGE}    bad usage (options, paths, existing outputs); nothing was written
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C, SIGTERM); files under their final names are complete
       (rerun with --resume to finish)"""


class UsageError(Exception):
    """Bad command-line input: reported as one line on stderr, exit status 2."""


#: Python parameter name (of Noise, the grid and the writers) -> the option that sets it.
PARAMETER_OPTIONS = {
    "variant": "--variant", "seed": "--seed", "octaves": "--octaves", "lacunarity": "--lacunarity",
    "gain": "--gain", "fractal": "--fractal", "period": "--period", "dtype": "--dtype", "device": "--device",
    "offset": "--offset", "ridge_gain": "--ridge-gain", "remap": "--remap", "tileable": "--tileable",
    "loop": "--loop", "shape": "--shape", "origin": "--origin", "step": "--step",
    "path": "--output", "pattern": "--output", "store": "--output",
    "overwrite": "--force", "force": "--force", "resume": "--resume",
    "axis": "--axis", "first_frame": "--first-frame", "multipart": "--multipart", "half": "--half",
    "compression": "--compression", "channel": "--channel",
    "chunks": "--chunks", "compressor": "--compressor", "scheduler": "--scheduler",
    "derivatives": "--derivatives", "vector_channels": "--vector-channels",
    "component": "--component", "domain": "--domain",
}

_NAMES = "|".join(sorted(PARAMETER_OPTIONS, key=len, reverse=True))
_NOT_AFTER = r"(?<![\w'\".=-])"
#: ``octaves must ...`` / ``step[1] must ...`` at the start: the subject of the message.
_SUBJECT = re.compile(rf"^({_NAMES})(?:\[(\d+)\])?(?= must\b)")
#: ``overwrite=True``: the flag.
_FLAG = re.compile(rf"{_NOT_AFTER}({_NAMES})=True\b")
#: ``axis='z'``, ``seed=7``: the option and its value.
_VALUE = re.compile(rf"{_NOT_AFTER}({_NAMES})=('[^']*'|\"[^\"]*\"|[\w.+-]+)")


def _subject(found: re.Match) -> str:
    option = PARAMETER_OPTIONS[found.group(1)]
    return option if found.group(2) is None else f"{option} (value {int(found.group(2)) + 1})"


def _value(found: re.Match) -> str:
    value = found.group(2)
    if value[:1] in "'\"":
        value = value[1:-1]
    return f"{PARAMETER_OPTIONS[found.group(1)]} {value}"


def option_message(message: str) -> str:
    """``message`` with the Python parameters it names written as the options that set them."""
    message = _SUBJECT.sub(_subject, message)
    message = _FLAG.sub(lambda found: PARAMETER_OPTIONS[found.group(1)], message)
    return _VALUE.sub(_value, message)
