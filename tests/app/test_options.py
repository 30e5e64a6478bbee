"""The option types: finite numbers in range, integers, cone edges, output file names."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from graspqp.app.options import cone_edges, nonnegative_float, nonnegative_int, output_path, positive_float, positive_int


@pytest.mark.parametrize(
    "convert, good, bad",
    [
        (positive_float, {"1e-4": 1e-4, "2": 2.0}, {"0": "must be finite and > 0", "nan": "> 0", "inf": "> 0", "x": "is not a number"}),
        (nonnegative_float, {"0": 0.0, "0.5": 0.5}, {"-0.1": ">= 0", "nan": ">= 0", "-inf": ">= 0"}),
        (positive_int, {"1": 1, "20": 20}, {"0": ">= 1", "1.5": "is not an integer", "-3": ">= 1"}),
        (nonnegative_int, {"0": 0, "7": 7}, {"-1": ">= 0", "two": "is not an integer"}),
        (cone_edges, {"3": 3, "8": 8}, {"2": ">= 3", "8.0": "is not an integer"}),
    ],
    ids=["positive float", "nonnegative float", "positive int", "nonnegative int", "cone edges"],
)
def test_each_number_type_takes_its_range_and_names_what_is_wrong(convert, good, bad) -> None:
    for text, value in good.items():
        assert convert(text) == value and type(convert(text)) is type(value)
    for text, fragment in bad.items():
        with pytest.raises(argparse.ArgumentTypeError, match=fragment):
            convert(text)


def test_an_output_path_is_a_file_name_not_a_directory(tmp_path: Path) -> None:
    assert output_path(str(tmp_path / "r.json")) == tmp_path / "r.json"
    with pytest.raises(argparse.ArgumentTypeError, match="is a directory; give a file name"):
        output_path(str(tmp_path))
