"""The table-clearing strategies' configuration (domains/tableclear/tableclear.toml)."""

from __future__ import annotations

from pathlib import Path

import msgspec

from services.runtime.config import load_toml
from services.tableclear.order import PickOrder

DEFAULT_CONFIG = Path(__file__).resolve().parents[2] / "domains" / "tableclear" / "tableclear.toml"


class TableClearConfig(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    pick_order: PickOrder = PickOrder.MIN_EE_DISTANCE  # HPN's ties, the greedy sweep's choice


def load_config(path: Path = DEFAULT_CONFIG) -> TableClearConfig:
    return load_toml(path, TableClearConfig)
