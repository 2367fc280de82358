"""Case files: schema, loading with clear errors, building the model."""
from .build import build_model
from .loading import builtin_cases, load_case, validate_case
from .schema import Case

__all__ = ["Case", "build_model", "builtin_cases", "load_case", "validate_case"]
