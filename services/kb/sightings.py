"""What the cameras did not see: when an object the kb places on a surface counts as
lost, and which skill effects the cameras still owe a confirmation.

Rules (sim time throughout, from the frames' stamps):
- An object is *missed* by a frame when the kb places it on a base whose whole surface
  that camera sees (`ObjectObservations.in_view`), it has been seen on that base since
  it was placed there (so its marker can be seen there: a cup put down with its tag
  facing away from every camera is not lost for it), and the frame does not show it.
  A frame of a surface where a robot stands (`(at ?r base)`), or that the running skill
  takes it to, does not count: the robot is in front of it. Nor does one while a running
  skill involves the object.
- An object missed continuously (no frame of any camera showing it in between) for
  `unseen_after_ns` is lost: the kb moves it to the domain's unknown base (`nowhere`,
  the domain's constant for "lost to the robot"), in a delta that says so. It is never
  deleted: an object fluent always has a value, and planning must see that the cup is
  somewhere the robot cannot handle it, not that the cup stopped existing.
- An object the cameras cannot see at all (out of every view, or carried) is never
  missed: it keeps its facts.
- A skill's effect on an object's position is an *expectation*: once `confirm_frames`
  observations show the object inside that base's region it is confirmed; a placement
  perception makes elsewhere (or the object lost) contradicts it, and the delta names it.
  So do `confirm_frames` consecutive observations of it in no region at all (it fell to
  the floor beside the table): the camera's placement of it is then the unknown base.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Expectation:
    obj: str
    base: str
    skill_id: str
    seen: int = 0  # observations inside the base's region so far
    astray: int = 0  # consecutive observations in no region

    def describe(self) -> str:
        return f"skill {self.skill_id}'s (position {self.obj} {self.base})"


@dataclass
class Sightings:
    unseen_after_ns: int
    missed_since: dict[str, int] = field(default_factory=dict)  # object -> first miss stamp
    seen_on: dict[str, str] = field(default_factory=dict)  # object -> base it was seen on
    expectations: dict[str, Expectation] = field(default_factory=dict)

    def seen(self, obj: str, on: str | None) -> None:
        """A frame showed `obj` (`on` the base the kb places it on, if inside its region)."""
        self.missed_since.pop(obj, None)
        if on is not None:
            self.seen_on[obj] = on

    def forget(self, obj: str) -> None:
        """Its placement changed: misses and sightings of the old place no longer count."""
        self.missed_since.pop(obj, None)
        self.seen_on.pop(obj, None)

    def missed(self, obj: str, base: str, stamp_ns: int) -> bool:
        """Record a frame that should have shown `obj` on `base` and did not (if it was
        seen there since it was placed there); whether the object is now lost."""
        if self.seen_on.get(obj) != base:
            return False
        since = self.missed_since.setdefault(obj, stamp_ns)
        return stamp_ns - since >= self.unseen_after_ns

    def expect(self, obj: str, base: str, skill_id: str) -> None:
        self.expectations[obj] = Expectation(obj=obj, base=base, skill_id=skill_id)

    def confirm(self, obj: str, needed: int) -> Expectation | None:
        """One observation of `obj` inside its expected base; the expectation once it is
        confirmed (`needed` observations), and it is settled."""
        expectation = self.expectations.get(obj)
        if expectation is None:
            return None
        counted = Expectation(
            obj=obj, base=expectation.base, skill_id=expectation.skill_id, seen=expectation.seen + 1
        )  # and no longer astray
        if counted.seen < needed:
            self.expectations[obj] = counted
            return None
        del self.expectations[obj]
        return counted

    def astray(self, obj: str, needed: int) -> Expectation | None:
        """One observation of `obj` in no region; its expectation once `needed` such
        observations in a row contradict it, and it is settled."""
        expectation = self.expectations.get(obj)
        if expectation is None:
            return None
        counted = Expectation(
            obj=obj,
            base=expectation.base,
            skill_id=expectation.skill_id,
            seen=expectation.seen,
            astray=expectation.astray + 1,
        )
        if counted.astray < needed:
            self.expectations[obj] = counted
            return None
        del self.expectations[obj]
        return counted

    def contradicted(self, obj: str) -> Expectation | None:
        """The pending expectation of `obj`, settled as contradicted (None if none)."""
        return self.expectations.pop(obj, None)
