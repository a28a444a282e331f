from __future__ import annotations

from tests.kb.tiny_disk import tiny_disk  # noqa: F401  (a fixture for the tests here)
