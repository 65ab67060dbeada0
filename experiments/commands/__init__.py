"""One module per ``pursuit-bn`` command, each a function with typed arguments that
``experiments.cli.parser`` calls after parsing."""
