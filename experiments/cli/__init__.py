"""The ``pursuit-bn`` command line: argument parsing only (``parser``: the command's parser
and ``main``; ``options``: the options commands share; ``inspect_parsers`` and
``tune_parser``: the parsers of the commands that read files and of ``tune``), calling the
functions of ``experiments.commands``. The top layer: nothing imports it."""

from experiments.cli.parser import main

__all__ = ["main"]
