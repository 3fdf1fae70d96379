"""Scenario files (issue 13): every malformed file gives ScenarioError naming the file (and the key), never a
raw traceback; values are range-checked like frames."""

from __future__ import annotations

from pathlib import Path

import pytest

from argus_kernel.sim.scenario import ScenarioError, load_scenario

GOOD = '''name = "x"
skill = "EmgBrake"
speed_limit = 12.0
[road]
lanes = 2
segments = [["straight", 200.0]]
[ego]
lane = 0
s = 10.0
speed = 8.0
'''


def _write(tmp_path: Path, text: str | bytes, name: str = "s.toml") -> Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text, encoding="utf-8")
    return p


def test_the_good_file_loads(tmp_path: Path) -> None:
    assert load_scenario(_write(tmp_path, GOOD)).name == "x"


@pytest.mark.parametrize("text, key", [
    (GOOD.replace("speed_limit = 12.0", "speed_limit = nan"), "speed_limit"),
    (GOOD.replace("speed_limit = 12.0", "speed_limit = 1e400"), "speed_limit"),
    (GOOD.replace("speed_limit = 12.0", 'speed_limit = "fast"'), "speed_limit"),
    (GOOD.replace("lane = 0\ns = 10.0", "lane = -1\ns = 10.0"), "lane"),
    (GOOD.replace("lanes = 2", "lanes = 2.5"), "lanes"),
    (GOOD.replace("speed = 8.0", "speed = -3.0"), "speed"),
    (GOOD + '[[actors]]\nid = "a"\nkind = "vehicle"\nlane = 7\n', "lane"),
    (GOOD + '[[actors]]\nid = "a"\nkind = "vehicle"\nlength = 1e300\n', "length"),
    (GOOD.replace('[road]\nlanes = 2\nsegments = [["straight", 200.0]]', 'road = "wide"'), "road"),
])
def test_wrong_values_and_types_name_the_file_and_the_key(tmp_path: Path, text: str, key: str) -> None:
    p = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    assert str(p) in str(err.value) and key in str(err.value), err.value


def test_non_utf8_deep_nesting_and_huge_numbers_are_scenario_errors(tmp_path: Path) -> None:
    for text, name in ((b"name = \"\xff\xfe\"\n", "bin.toml"), ("[" * 100_000 + "]" * 100_000, "deep.json"),
                       ('{"name": "x", "skill": "EmgBrake", "road": {}, "ego": {"s": ' + "9" * 5000 + "}}",
                        "huge.json"), ("[1, 2]", "list.json")):
        p = _write(tmp_path, text, name)
        with pytest.raises(ScenarioError) as err:
            load_scenario(p)
        assert str(p) in str(err.value)
