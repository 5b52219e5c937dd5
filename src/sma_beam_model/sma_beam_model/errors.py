"""Errors raised by the model library."""


class ConfigError(ValueError):
    """A model, scenario or parameter value is invalid; `field` names it (dotted path)."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.problem = problem
