"""The teach node's recorder: one bag per demonstration, from raw CDR bytes (no rclpy, no decoding).

Every message of a step carries the step's stamp in its header, and /sim/episode says where each
episode lies on those stamps (its start names the stamp of step 0, its end the steps:
:class:`~ebn_core.teaching.episodes.EpisodeTimeline`, the executor's rule), so the recorder sorts
raw messages into demonstrations by the stamp alone: it reads the 8 bytes of ``header.stamp`` at
the start of the CDR payload and nothing else. A demonstration's bag is opened at its /sim/episode
start and closed at its end, once every step before the last has its /cmd_vel (the last step, the
end state, has none). Messages no announced episode holds yet wait in memory for the next start;
messages of an episode already closed and repeated sends of a step are dropped, so every bag holds
each step exactly once.

A teaching session (:mod:`ebn_core.teaching.session`) decides what becomes of each demonstration:
:meth:`DemonstrationRecorder.set_apart` moves a finished bag (or closes the open one and moves it)
into ``<skill>/discarded/`` or ``<skill>/interrupted/``, where ``ebn learn`` never reads from a
folder, so nothing the person threw away is lost or learned from; :meth:`DemonstrationRecorder.drop`
forgets a situation that was set up but never started (its bag holds no step that was acted on);
:meth:`DemonstrationRecorder.mark` adds a custom_data entry to the open bag (a correction's steps).

``close()`` (SIGINT, SIGTERM, the node's end) closes the open bag, so it is a valid rosbag2 bag;
without its end of episode the bag reader rejects it as incomplete, so the learner skips it with a
message. Killed with SIGKILL, the recorder loses only the open bag: every finished one was closed.
A failing disk (OSError) stops the recording with a message and leaves finished bags intact.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

from ebn_core.io.bags import (
    METADATA_PREFIX,
    SCRIPTED_TEACHER,
    BagError,
    DemonstrationBagWriter,
    fresh_bag_path,
)
from ebn_core.io.wire import (
    BALL_TOPIC,
    CMD_VEL_TOPIC,
    EPISODE_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_TOPIC,
    cdr_header_stamp,
)
from ebn_core.teaching.episodes import EpisodeSpan, EpisodeTimeline
from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.teacher import teacher_seed

PERSON: Final = "person"
_CLOSE_GRACE_S: Final = 1.0
_PERCEPT_TOPICS: Final = frozenset((ODOM_TOPIC, BALL_TOPIC, OBSTACLES_TOPIC))
_WAITING_LIMIT: Final = 5000  # messages held for a start that has not come (about 10 s at 100 Hz)


class RecorderError(Exception):
    """Recording had to stop (a full disk, an unwritable folder); the message says why."""


@dataclass
class _Open:
    episode: int
    span: EpisodeSpan
    writer: DemonstrationBagWriter
    percept_stamps: set[int] = field(default_factory=set)
    command_stamps: set[int] = field(default_factory=set)
    written: set[tuple[str, int]] = field(default_factory=set)
    end_raw: bytes | None = None
    final_stamp: int | None = None
    ending_since: float | None = None
    # /cmd_vel answering the newest step before the end came: it may answer the end state (which
    # has no command), so it is written once a later step or the end says it answered a step
    held_commands: dict[int, bytes] = field(default_factory=dict)


def _note_in_metadata(bag: Path, key: str, value: str, log: Callable[[str], None]) -> None:
    """Add ``key: value`` to the custom_data of a closed bag's metadata.yaml (a line inserted,
    the rest left byte for byte; the messages and their digest are untouched)."""
    metadata = bag / "metadata.yaml"
    try:
        lines = metadata.read_text().splitlines(keepends=True)
        at = next(i for i, line in enumerate(lines) if line.rstrip() == "  custom_data:")
        if any(line.strip().startswith(f"{key}:") for line in lines):
            return
        lines.insert(at + 1, f"    {key}: {json.dumps(value)}\n")  # a JSON string is a YAML string
        metadata.write_text("".join(lines))
    except (OSError, StopIteration) as error:
        log(f"{metadata}: cannot note why it was set apart ({error or 'no custom_data'})")


def _open_a_bag_ahead() -> None:
    """Open and close a throwaway bag now, so the first demonstration's bag opens at once.

    The first bag of a process pays for rosbags' import, the typestore and the message
    definitions (about 0.3 s here, against 20-30 ms for every later bag): paid before the teach
    node subscribes, not while the first episode's messages wait. Written to a temporary folder,
    never the bag folder; a failure here is the real bag's to report.
    """
    import tempfile

    with contextlib.suppress(OSError, BagError), tempfile.TemporaryDirectory(prefix="ebn-bag-") as folder:
        DemonstrationBagWriter(Path(folder) / "ahead", skill="ahead", seed=0).close()


class DemonstrationRecorder:
    """Sorts raw messages into one bag per demonstration under ``directory/<skill>/``.

    Args:
        directory: The bag root (``bags``); each skill gets its own folder.
        teacher: ``scripted`` (the scripted teacher; seeds from ``base_seed``) or ``person``.
        base_seed: The scripted teacher's base seed: demonstration of situation i has the seed
            ``teacher_seed(base_seed, i)``, as ``ebn record`` gives it.
        resources: Written into custom_data.
        log: Called with one line per finished bag or problem.
        subfolder: Under each skill's folder (``corrections`` for correction bags).
        topics: The topics every step must have (default: the paper's /odom, /ball, /obstacles; a
            skill file's sources). Other topics that come (/odom beside a skill's) are recorded
            too, without being required.
        types: Topic -> message type of every topic a bag holds (default: the paper's
            demonstration topics; for a skill, its sources, /sim/episode, /odom and /cmd_vel).
        skill: The skill name of every bag and its folder (default: the situation's skill).
        timeline: Where the episodes lie on the stamps (the node's, shared; a new one if None).
    """

    def __init__(
        self,
        directory: Path,
        *,
        teacher: str = SCRIPTED_TEACHER,
        base_seed: int = 0,
        resources: int = 1,
        log: Callable[[str], None] = print,
        subfolder: str = "",
        topics: frozenset[str] | None = None,
        skill: str | None = None,
        types: Mapping[str, str] | None = None,
        timeline: EpisodeTimeline | None = None,
    ) -> None:
        self.directory = Path(directory)
        self.subfolder = subfolder  # "corrections": bags go to <skill>/corrections/
        self.teacher = teacher
        self.base_seed = base_seed
        self.resources = resources
        self.log = log
        self.topics = _PERCEPT_TOPICS if topics is None else topics
        self.skill = skill
        self.types = None if types is None else dict(types)
        self.finished: list[Path] = []
        self.set_apart_bags: list[Path] = []
        self.bags: dict[int, Path] = {}  # episode -> its bag (open or finished)
        self.failed: str | None = None
        self._open: _Open | None = None
        self._closed_episodes: set[int] = set()
        self.timeline = timeline if timeline is not None else EpisodeTimeline()
        self._waiting: list[tuple[str, bytes, int]] = []  # no announced episode holds them yet
        # The start of the next episode, held while the open one has ended but its last messages
        # (other topics, which DDS does not order with /sim/episode) are still on their way.
        self._next_start: tuple[int, Situation, bytes, int] | None = None
        _open_a_bag_ahead()

    @property
    def recording(self) -> bool:
        """True while a demonstration's bag is open."""
        return self._open is not None

    @property
    def open_episode(self) -> int | None:
        """The episode whose bag is open, or None."""
        return self._open.episode if self._open is not None else None

    def seed_of(self, situation: Situation) -> int:
        """The seed recorded for a demonstration of ``situation``."""
        return teacher_seed(self.base_seed, situation.index) if self.teacher == SCRIPTED_TEACHER else 0

    def episode_started(
        self, episode: int, situation: Situation, raw: bytes, first_stamp: int | None = None
    ) -> None:
        """A /sim/episode start of the ROS episode ``episode`` (its raw bytes are recorded).

        ``first_stamp``: the stamp of its step 0, as the start names it (``first_stamp_ns``); a
        start without it places no stamp, so nothing of that episode is recorded.
        """
        if self.failed is not None or episode in self._closed_episodes:
            return
        if first_stamp is None:
            self.log(f"{EPISODE_TOPIC}: episode {episode}'s start names no first stamp: not recorded")
            return
        span = self.timeline.started(episode, first_stamp, situation.step_limit)
        if self._open is not None:
            if self._open.episode == episode:
                return  # the latched start again
            if self._open.end_raw is not None:
                self._next_start = (episode, situation, raw, first_stamp)  # opened once this one is finished
                return
            self.log(f"{self._open.writer.path}: a new episode began before this one ended; closing it")
            self._close_open()
        writer = self._new_writer(situation)
        if writer is None:
            return
        self._open = _Open(episode=episode, span=span, writer=writer)
        self.bags[episode] = writer.path
        self._write(EPISODE_TOPIC, raw, span.first)
        waiting, self._waiting = self._waiting, []
        for topic, payload, stamp in waiting:
            self.message(topic, payload, stamp)  # this episode's are written, later ones wait again

    def episode_ended(self, episode: int, raw: bytes, steps: int, outcome: str) -> None:
        """A /sim/episode end: close the bag once the commands of every step before the last are in."""
        current = self._open
        if current is None or current.episode != episode or current.end_raw is not None:
            return
        self.timeline.ended(episode, steps)
        current.writer.set_outcome(outcome)
        current.end_raw = raw
        current.final_stamp = current.span.final
        current.ending_since = time.monotonic()
        self._write_held_commands(current, current.final_stamp)  # an answer to the end state is dropped
        current.held_commands.clear()
        self._maybe_finish()

    def message(self, topic: str, raw: bytes, stamp: int | None = None) -> None:
        """A raw message of a recorded topic (/odom, /ball, /obstacles, a skill's, /cmd_vel)."""
        if self.failed is not None:
            return
        if stamp is None:
            try:
                stamp = cdr_header_stamp(raw)
            except ValueError as error:
                self.log(f"{topic}: {error}; not recorded")
                return
        episode = self.timeline.episode_of(stamp)
        current = self._open
        if current is None or current.episode != episode:
            stale = (
                episode in self._closed_episodes
                or (episode is not None and current is not None and episode < current.episode)
                or (episode is None and self.timeline.before_any(stamp))
            )
            if not stale:  # its episode's start has not come (or its bag not opened yet): it waits
                self._waiting.append((topic, raw, stamp))
                del self._waiting[:-_WAITING_LIMIT]
            return
        if current.final_stamp is not None and stamp > current.final_stamp:
            return
        if topic == CMD_VEL_TOPIC and current.final_stamp is not None and stamp >= current.final_stamp:
            return  # an answer to the end state: the episode is over
        key = (topic, stamp)
        if key in current.written or (topic == CMD_VEL_TOPIC and stamp in current.held_commands):
            return  # a step sent again
        if (
            topic == CMD_VEL_TOPIC
            and current.final_stamp is None
            and stamp >= max(current.percept_stamps, default=current.span.first)
        ):
            # the answer to the newest step, perhaps the end state (the sim's end may come after):
            # held until a later step (or the end) shows which step it answered
            current.held_commands[stamp] = raw
            return
        if topic in self.topics and not current.percept_stamps and stamp != current.span.first:
            # joined after the episode began (the node was restarted, or discovery finished late):
            # its first steps are gone, so there is no demonstration to keep, only a broken bag
            self._abandon(current, f"joined episode {episode} after it began (step {stamp})")
            return
        current.written.add(key)
        if topic == CMD_VEL_TOPIC:
            current.command_stamps.add(stamp)
        elif topic in self.topics:
            current.percept_stamps.add(stamp)
            self._write_held_commands(current, stamp)  # a later step came: they answered steps
        self._write(topic, raw, stamp)
        self._maybe_finish()

    def _write_held_commands(self, current: _Open, before: int | None) -> None:
        """Write the held commands stamped before ``before`` (every one when None)."""
        for stamp in sorted(current.held_commands):
            if before is not None and stamp >= before:
                break
            raw = current.held_commands.pop(stamp)
            current.written.add((CMD_VEL_TOPIC, stamp))
            current.command_stamps.add(stamp)
            self._write(CMD_VEL_TOPIC, raw, stamp)

    def poll(self) -> None:
        """Close a bag whose last command never came within the grace period (called by a timer)."""
        current = self._open
        if current is None or current.ending_since is None:
            return
        if time.monotonic() - current.ending_since > _CLOSE_GRACE_S:
            missing = self._missing_commands(current)
            self.log(f"{current.writer.path}: {len(missing)} step(s) without /cmd_vel at the end")
            self._finish(current)

    def close(self) -> None:
        """Close the open bag (on shutdown): valid rosbag2, rejected by the reader if unfinished."""
        self._next_start = None  # shutting down: no new bag
        current = self._open
        if current is None:
            return
        if current.end_raw is not None:
            self._finish(current)
            return
        self.log(f"{current.writer.path}: closed before its episode ended (the learner will skip it)")
        self._close_open()

    def mark(self, episode: int, key: str, value: str) -> None:
        """Add ``metadata.<key>: value`` to the custom_data of the open bag of ``episode``."""
        current = self._open
        if current is not None and current.episode == episode:
            current.writer.set_custom_data(METADATA_PREFIX + key, value)

    def set_apart(self, episode: int, folder: str, reason: str) -> Path | None:
        """Move the bag of ``episode`` into ``<skill>/<folder>/`` (closing it first if open).

        Returns where it went, or None when the episode has no bag (nothing was recorded).
        """
        current = self._open
        if current is not None and current.episode == episode:
            if current.end_raw is not None and current.final_stamp is not None:
                self._finish(current)  # its end came: a whole bag, only in another folder
            else:
                current.writer.set_custom_data(METADATA_PREFIX + "set_apart", reason)
                self._close_open()
        path = self.bags.pop(episode, None)
        if path is None or not path.exists():
            return None
        target_folder = path.parent / folder
        try:
            target_folder.mkdir(parents=True, exist_ok=True)
            target = fresh_bag_path(target_folder, path.name)
            path.rename(target)
        except OSError as error:
            self.log(f"{path}: cannot move it to {target_folder}/: {error}; it stays where it is")
            return None
        if path in self.finished:
            self.finished.remove(path)
            _note_in_metadata(target, METADATA_PREFIX + "set_apart", reason, self.log)  # closed: why
        self.set_apart_bags.append(target)
        self.log(f"{folder} {target} ({reason})")
        return target

    def drop(self, episode: int, reason: str = "the situation was never started") -> None:
        """Forget the open bag of ``episode`` (a situation never started, an episode nobody corrected)."""
        current = self._open
        if current is not None and current.episode == episode:
            self.bags.pop(episode, None)
            self._abandon(current, reason)

    def _missing_commands(self, current: _Open) -> list[int]:
        assert current.final_stamp is not None
        return sorted(
            s for s in current.percept_stamps if s < current.final_stamp and s not in current.command_stamps
        )

    def _maybe_finish(self) -> None:
        current = self._open
        if current is None or current.end_raw is None or current.final_stamp is None:
            return
        final = {topic for topic, stamp in current.written if stamp == current.final_stamp}
        if not final >= self.topics or self._missing_commands(current):
            return
        self._finish(current)

    def _finish(self, current: _Open) -> None:
        assert current.end_raw is not None and current.final_stamp is not None
        if not current.percept_stamps:
            # a latched start and end of an episode that ran before this node listened
            self._abandon(current, f"no step of episode {current.episode} arrived")
            return
        incomplete = sorted(
            stamp
            for stamp in current.percept_stamps
            if any((topic, stamp) not in current.written for topic in self.topics)
        )
        if incomplete:
            # a percept message lost (a subscription that matched late, in real time): a bag with
            # a hole would be rejected by the reader anyway; say so now and keep no broken bag
            self._abandon(
                current, f"{len(incomplete)} step(s) miss a percept message (first at {incomplete[0]} ns)"
            )
            return
        self._write(EPISODE_TOPIC, current.end_raw, current.final_stamp)
        path = current.writer.path
        self._close_open()
        if self.failed is None:
            self.finished.append(path)
            self.log(f"recorded {path}")
        self._open_next()

    def _open_next(self) -> None:
        """Open the bag of an episode whose start came while the previous bag was finishing."""
        if self._next_start is not None and self._open is None:
            episode, situation, raw, first = self._next_start
            self._next_start = None
            self.episode_started(episode, situation, raw, first)

    def _close_open(self) -> None:
        current = self._open
        if current is None:
            return
        if current.final_stamp is None:
            self._write_held_commands(current, None)  # cut before its end: they answered steps
        self._open = None
        self._closed_episodes.add(current.episode)
        try:
            current.writer.close()
        except Exception as error:  # a full disk shows up here, when metadata.yaml is written
            self._fail(f"{current.writer.path}: cannot finish the bag: {error}")

    def _new_writer(self, situation: Situation) -> DemonstrationBagWriter | None:
        """A fresh bag for a demonstration of ``situation`` under ``<skill>/<subfolder>/``, or None
        (the recorder then has failed, with one line naming the folder)."""
        seed = self.seed_of(situation)
        skill = self.skill or situation.skill
        try:
            folder = self.directory / skill / self.subfolder
            folder.mkdir(parents=True, exist_ok=True)
            return DemonstrationBagWriter(
                fresh_bag_path(folder, f"{situation.name}-t{seed}"),
                skill=skill,
                seed=seed,
                resources=self.resources,
                teacher=self.teacher,
                topics=self.types,
            )
        except (OSError, BagError) as error:
            self._fail(f"cannot create a bag under {self.directory}: {error}")
            return None

    def _write(self, topic: str, raw: bytes, stamp: int) -> None:
        current = self._open
        if current is None:
            return
        try:
            current.writer.add_raw(topic, raw, stamp)
        except Exception as error:  # OSError (a full disk) or whatever the MCAP writer raises then
            self._fail(f"{current.writer.path}: write failed: {error}")

    def _abandon(self, current: _Open, reason: str) -> None:
        self._open = None
        self._closed_episodes.add(current.episode)
        with contextlib.suppress(Exception):
            current.writer.close()
        shutil.rmtree(current.writer.path, ignore_errors=True)
        self.log(f"not recording {current.writer.path.name}: {reason}")
        self._open_next()

    def _fail(self, reason: str) -> None:
        if self.failed is None:
            self.failed = reason
            self.log(f"recording stopped: {reason}; finished bags are intact")
        current, self._open = self._open, None
        if current is not None:
            self._closed_episodes.add(current.episode)
            with contextlib.suppress(Exception):  # nothing more can be saved of this one
                current.writer.close()


class RobotRecorder(DemonstrationRecorder):
    """The recorder of a teaching session on a robot (no simulator, no /sim/episode).

    The teach node says where each demonstration begins (its step 0's tick) and ends (its end
    state's tick); the bag holds what /sim/episode would have said there
    (:func:`ebn_core.teaching.robot.start_values`: the stamp of step 0 and the tick period;
    :func:`~ebn_core.teaching.robot.end_values`: the steps and the person's outcome), every
    message of the recorded topics at its receive time (as ``ros2 bag record`` logs it; from each
    source's latest message before step 0 on, so step 0 reads as the node read it), and each
    step's /cmd_vel at its tick. ``ebn learn --skill`` reads the percepts of step k from the
    latest messages at tick ``first + k * period``. Setting apart, dropping and closing work as
    for the simulator's recordings.
    """

    def begin(
        self,
        episode: int,
        situation: Situation,
        first_ns: int,
        values: list[tuple[str, str]],
        earlier: list[tuple[str, int, bytes]],
    ) -> None:
        """Open the bag of ``episode`` at its step 0 (``first_ns``) with the start ``values`` and
        the messages received ``earlier`` that its first steps read (topic, receive time, raw)."""
        if self.failed is not None:
            return
        if self._open is not None:
            self.log(f"{self._open.writer.path}: a new demonstration began before this one ended; closing it")
            self._close_open()
        writer = self._new_writer(situation)
        if writer is None:
            return
        self._open = _Open(episode=episode, span=EpisodeSpan(episode, first_ns, 0), writer=writer)
        self.bags[episode] = writer.path
        try:
            writer.add_episode(first_ns, values)
        except Exception as error:  # a full disk
            self._fail(f"{writer.path}: write failed: {error}")
            return
        for topic, time_ns, raw in earlier:
            self._write(topic, raw, time_ns)

    def message(self, topic: str, raw: bytes, stamp: int | None = None) -> None:
        """A message of a recorded topic received at ``stamp`` (ns, the node's clock)."""
        if self._open is not None and stamp is not None:
            self._write(topic, raw, stamp)

    def command(self, raw: bytes, tick_ns: int) -> None:
        """The /cmd_vel answering the step at ``tick_ns`` (stamped with it)."""
        if self._open is not None:
            self._write(CMD_VEL_TOPIC, raw, tick_ns)

    def end(self, episode: int, final_ns: int, values: list[tuple[str, str]]) -> Path | None:
        """Write the end state's episode end at ``final_ns`` and close the bag; its path."""
        current = self._open
        if current is None or current.episode != episode:
            return None
        try:
            current.writer.add_episode(final_ns, values)
        except Exception as error:
            self._fail(f"{current.writer.path}: write failed: {error}")
            return None
        path = current.writer.path
        self._close_open()
        if self.failed is not None:
            return None
        self.finished.append(path)
        self.log(f"recorded {path}")
        return path

    def poll(self) -> None:
        """Nothing waits for a late message here: the node ends each bag at a tick."""
