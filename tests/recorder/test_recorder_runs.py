"""Part files of one run read as one stream: ordered by sim time, duplicates (same
publisher, same sequence number, same topic) counted once, unknown origins kept."""

from __future__ import annotations

from pathlib import Path

from schemas.clock import CLOCK, Clock
from services.recorder.capture import Origin
from services.recorder.parts import next_part, part_number, run_parts, run_stem
from services.recorder.recovery import Completeness
from services.recorder.runs import open_run
from services.recorder.writer import RunWriter
from services.runtime.codec import encode
from tests.recorder.runs import METADATA

KEY = CLOCK.key("default")
SIM = Origin(source="zid1:7", sequence=0)


def tick(step: int) -> bytes:
    return encode(Clock(stamp_ns=step, step=step, dt_ns=1))


def write_part(path: Path, steps: range, *, finish: bool = True, source: str = "zid1:7") -> None:
    writer = RunWriter.create(path, metadata=METADATA, chunk_size_bytes=256)
    for step in steps:
        writer.write(KEY, tick(step), Origin(source=source, sequence=step))
    writer.flush()
    if finish:
        writer.finish()
    else:
        writer.abandon()  # as a SIGKILL leaves it: no summary


def test_parts_join_in_order_without_duplicates(tmp_path: Path) -> None:
    first = tmp_path / "r.mcap"
    write_part(first, range(1, 31), finish=False)  # killed: no summary
    second = next_part(first)
    write_part(second, range(21, 51))  # history: 21..30 again
    run = open_run(second)
    assert [m.log_time_ns for m in run] == list(range(1, 51))
    assert run.duplicates == 10 and [p.duplicates for p in run.parts] == [0, 10]
    assert [p.completeness for p in run.parts] == [Completeness.RECOVERED, Completeness.FINISHED]
    assert run.completeness is Completeness.RECOVERED
    assert run.metadata == {name: dict(record) for name, record in METADATA.items()}


def test_samples_of_unknown_origin_are_never_taken_for_duplicates(tmp_path: Path) -> None:
    first = tmp_path / "r.mcap"
    with RunWriter.create(first, metadata=METADATA) as writer:
        writer.write(KEY, tick(5))
        writer.write(KEY, tick(5))
    with RunWriter.create(next_part(first), metadata=METADATA) as writer:
        writer.write(KEY, tick(5))
    assert len(open_run(first).messages) == 3


def test_the_same_number_from_another_publisher_is_another_sample(tmp_path: Path) -> None:
    first = tmp_path / "r.mcap"
    write_part(first, range(1, 4), source="zid1:7")
    write_part(next_part(first), range(1, 4), source="zid2:7")  # the publisher restarted
    assert len(open_run(first).messages) == 6


def test_part_names() -> None:
    assert run_stem(Path("a/r.part12.mcap")) == "r" and part_number(Path("r.part12.mcap")) == 12
    assert run_stem(Path("r.mcap")) == "r" and part_number(Path("r.mcap")) == 1
    assert run_stem(Path("my.part.run.mcap")) == "my.part.run"


def test_run_parts_are_ordered_by_number_and_stay_within_the_run(tmp_path: Path) -> None:
    for name in ("r.mcap", "r.part10.mcap", "r.part2.mcap", "rr.mcap", "r.partx.mcap"):
        (tmp_path / name).write_bytes(b"")
    assert [p.name for p in run_parts(tmp_path / "r.part2.mcap")] == [
        "r.mcap",
        "r.part2.mcap",
        "r.part10.mcap",
    ]
    assert next_part(tmp_path / "r.mcap").name == "r.part11.mcap"
