"""Tables, the machine description and the result files."""

from __future__ import annotations

import json

from graspqp.bench import format_rate, format_sci, format_us, machine, machine_markdown, write_results


def test_rates_never_round_a_failure_up_to_100_percent():
    assert format_rate(299, 300) == "299/300 (99.7%)"
    assert format_rate(1999, 2000) == "1999/2000 (99.9%)"
    assert format_rate(300, 300) == "300/300 (100%)"
    assert format_rate(0, 5) == "0/5 (0%)"


def test_numbers_for_tables():
    assert format_us(3.14e-6) == "3.1" and format_us(1.056e-3) == "1,056" and format_us(float("nan")) == "-"
    assert format_sci(0.0) == "0" and format_sci(2.8e-18) == "2.8e-18" and format_sci(float("nan")) == "-"


def test_the_machine_description_and_the_result_files(tmp_path):
    info = machine()
    assert {"cpu", "cores", "load_average", "python", "packages", "date"} <= set(info)
    assert len(info["load_average"]) == 3 and "numpy" in info["packages"]
    assert "Load average" in machine_markdown(info)
    json_path, md_path = write_results("example", {"value": 1}, "# Example", directory=tmp_path)
    data = json.loads(json_path.read_text())
    assert list(data)[:2] == ["command", "machine"] and data["value"] == 1
    text = md_path.read_text()
    assert text.startswith("# Example\n\n## Reproduce\n\n```\npython ") and "- Machine:" in text
