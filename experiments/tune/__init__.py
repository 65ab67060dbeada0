"""``pursuit-bn tune``'s parts, one module per concept: the search space (``space``), the
objectives (``objectives``), a point and its runs (``points``), the ask-and-tell loop
(``loop``), the Optuna study in its folder (``study``), and the outputs (``output``,
``figures``). The command itself is ``experiments.commands.tune``, its options
``experiments.cli.tune_parser``."""
