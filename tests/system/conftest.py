"""Fixtures of the system-model tests (the builders are in `system_models`)."""
import pytest
from system_models import paper_pair


@pytest.fixture
def pair():
    return paper_pair()
