"""What a run is asked to do: the vocabulary (``methods``: tasks and methods), the config
(``settings``: the parameter sections composed; ``loading``: built from defaults, TOML files,
``--set`` and options), the config as commented TOML (``toml_text``) and what the paper
reports (``paper_reference``). The config's public names are re-exported here."""

from experiments.config.loading import (
    ConfigPaths,
    build_config,
    config_paths,
    load_config,
    parse_assignment,
    read_toml,
)
from experiments.config.settings import (
    MAX_TRIALS,
    SECTIONS,
    Config,
    ExperimentParams,
    config_hash,
    known_keys,
    plain,
    to_dict,
    to_record,
    toml_value,
    with_improve_at,
    with_method,
    with_sample_rows,
    with_task,
)

__all__ = ["MAX_TRIALS", "SECTIONS", "Config", "ConfigPaths", "ExperimentParams",
           "build_config", "config_hash", "config_paths", "known_keys", "load_config",
           "parse_assignment", "plain", "read_toml", "to_dict", "to_record", "toml_value",
           "with_improve_at", "with_method", "with_sample_rows", "with_task"]
