"""Parameter sets (frozen dataclasses), TOML load/save, validation and presets."""

from railstab.params.analysis import ANALYSIS_FIELDS, AnalysisSettings
from railstab.params.base import ParameterSet
from railstab.params.config import (
    DEFAULT_PRESET,
    Config,
    list_presets,
    load_config,
    preset_summary,
    preset_text,
)
from railstab.params.fields import FieldSpec
from railstab.params.wheelset import WHEELSET_FIELDS, WheelsetParams

__all__ = [
    "ANALYSIS_FIELDS",
    "AnalysisSettings",
    "Config",
    "DEFAULT_PRESET",
    "FieldSpec",
    "ParameterSet",
    "WHEELSET_FIELDS",
    "WheelsetParams",
    "list_presets",
    "load_config",
    "preset_summary",
    "preset_text",
]
