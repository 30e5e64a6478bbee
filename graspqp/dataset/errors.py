"""The dataset package's exceptions (all :class:`~graspqp.errors.GraspQPError`)."""

from __future__ import annotations

from ..errors import GraspQPError


class DatasetError(GraspQPError):
    """A dataset run cannot start or continue: bad inputs, an output directory that holds
    another run, a Parquet file that does not match the schema.

    Attributes:
        path: the file or directory concerned, if any.
    """

    def __init__(self, message: str, path: str | None = None) -> None:
        super().__init__(message)
        self.path = path


class ExtraNotInstalled(DatasetError, ImportError):
    """An optional dependency of the dataset package is missing.

    Attributes:
        package: the module that could not be imported ("pyarrow", "ray").
        extra: the graspqp extra that installs it ("dataset", "ray").
    """

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs {package}, which is not installed: pip install 'graspqp[{extra}]' "
            f"(or pip install {package})"
        )
        self.package = package
        self.extra = extra
