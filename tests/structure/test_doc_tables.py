"""The docs' generated tables (docs/doctables.py) are current: a number the code no longer gives fails here."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "docs"))
import doctables  # noqa: E402 (docs/ is not a package: the mechanism is a script of the docs)

GENERATORS = doctables.load_generators()


def test_every_block_has_a_generator_and_every_generator_a_block():
    assert set(doctables.blocks()) == set(GENERATORS)


def test_a_number_off_by_more_than_its_last_digit_is_stale():
    table = "| a | 2.774 ± 0.02 | 1.1e-05 |"
    assert doctables.stale(table, "| a | 2.7744 ± 0.021 | 1.14e-05 |") == []  # round-off in the last digit
    assert doctables.stale(table, "| a | 2.776 ± 0.02 | 1.1e-05 |") == ["2.774 -> 2.776"]
    assert doctables.stale(table, "| b | 2.774 ± 0.02 | 1.1e-05 |")  # text differs
    assert doctables._unit("12.07") == pytest.approx(0.01) and doctables._unit("3e-4") == pytest.approx(1e-4)
    # a commit's digits are text, not a number (0a3e745 once read as 3e745, which overflowed)
    assert doctables.stale("tree 0a3e745: 1.2 s", "tree 0a3e745: 1.2 s") == []
    assert doctables.stale("tree 0a3e745: 1.2 s", "tree 0a3e746: 1.2 s")


@pytest.mark.parametrize("name", [pytest.param(n, marks=[pytest.mark.slow] if g.slow else [])
                                  for n, g in sorted(GENERATORS.items())])
def test_generated_table_is_current(name):
    assert doctables.check(name) == [], f"stale: python docs/doctables.py --write {name}"
