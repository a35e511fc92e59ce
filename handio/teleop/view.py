"""Seeing what the hand does: MuJoCo's interactive viewer, and trials rendered to MP4.

* :func:`view_trial` (``handio sim SCENE --play FILE --view``) and ``handio teleop --view``
  open MuJoCo's viewer in passive mode: the simulation keeps its own clock and steps itself;
  the viewer is synced after each slice of steps, and the slices are paced to the wall clock
  so the trial plays in real time. It needs a display: without ``DISPLAY`` or
  ``WAYLAND_DISPLAY`` (or when the viewer cannot start) :class:`NoDisplayError` says so in one
  line, and the CLI exits 3 (the machine cannot do it; the command was fine).
* :func:`render_video` (``handio sim ... --video trial.mp4``) renders a trial offscreen with
  ``mujoco.Renderer`` in a child process whose ``MUJOCO_GL`` is ``egl``, then ``osmesa`` (MuJoCo
  picks its GL back end when it is first imported, so the choice must precede the import), and
  writes MP4 through imageio's ffmpeg (``pip install 'handio[video]'``). Where neither context
  can be made it raises :class:`NoOffscreenGLError` (exit 3), and tests skip.

Frames are taken on the simulation's clock (``fps`` per simulated second), by cutting the
simulator's step batches at frame boundaries: the controller's own batching does not change
what is shown.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from handio.errors import ConfigError, HandInitializationError

GL_BACKENDS = ("egl", "osmesa")
"""Offscreen GL contexts tried in turn, as ``MUJOCO_GL`` values."""

_NO_CONTEXT_EXIT = 17
"""The render child's exit status when it cannot make a GL context (the next is tried)."""


class NoDisplayError(HandInitializationError):
    """The interactive viewer needs a display and there is none."""


class NoOffscreenGLError(HandInitializationError):
    """No offscreen GL context (EGL or OSMesa) can be made on this machine."""


def display_problem() -> str | None:
    """Why no window can open here (one line), or None when a display is there."""
    if sys.platform == "darwin":
        return None  # macOS always has one (the viewer needs `mjpython` there)
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "no display (DISPLAY and WAYLAND_DISPLAY are unset)"
    return None


def _require_display() -> None:
    problem = display_problem()
    if problem:
        raise NoDisplayError(
            f"--view: {problem}; the viewer needs a desktop session or X forwarding. "
            "Use --video FILE.mp4 to render offscreen instead"
        )


class PassiveViewer:
    """MuJoCo's passive viewer on a simulated hand, synced and paced to the wall clock.

    Args:
        hand: a :class:`~backends.mujoco.MujocoHand` (anything with ``model``/``data``).

    Raises:
        NoDisplayError: no display, or the viewer could not start (the reason is named).
    """

    def __init__(self, hand: Any) -> None:
        _require_display()
        try:
            import threading

            import mujoco.viewer

            before = set(threading.enumerate())
            self._viewer = mujoco.viewer.launch_passive(hand.model, hand.data)
            # The viewer renders from a thread of its own; close() joins it, since one still
            # rendering while the interpreter exits (glfw.terminate) crashes the process.
            self._threads = [t for t in threading.enumerate() if t not in before]
        except Exception as exc:  # noqa: BLE001 - GLFW and GL failures have no common type
            raise NoDisplayError(f"--view: MuJoCo's viewer could not start ({exc})") from exc
        self.hand = hand

    @property
    def running(self) -> bool:
        """False once the user closed the window."""
        return bool(self._viewer.is_running())

    def sync(self) -> None:
        """Show the simulation's current state."""
        if self._viewer.is_running():
            self._viewer.sync()

    def close(self) -> None:
        """Close the window, and wait until the viewer's thread let go of the model."""
        self._viewer.close()
        for thread in self._threads:
            thread.join(5.0)


@contextmanager
def sliced_steps(clock: Any, slice_s: float, after: Callable[[float], None]) -> Iterator[None]:
    """Cut a :class:`~handio.clock.SimClock`'s step batches at every ``slice_s`` of sim time
    and call ``after(sim_time)`` at each cut (a viewer sync, a video frame).

    The clock's step function is swapped for the duration of the ``with`` block.
    """
    original = clock._advance  # the SimClock's step function (its one extension point)
    per_slice = max(1, round(slice_s / clock.timestep))
    done = [clock.steps]

    def advance(n: int) -> None:
        while n > 0:
            k = min(n, per_slice - done[0] % per_slice)
            original(k)
            done[0] += k
            n -= k
            if done[0] % per_slice == 0:
                after(done[0] * clock.timestep)

    clock._advance = advance
    try:
        yield
    finally:
        clock._advance = original


def paced(viewer: PassiveViewer, clock: Any, slice_s: float = 1 / 60) -> Any:
    """A :func:`sliced_steps` context that syncs ``viewer`` and keeps real time."""
    began = time.monotonic()
    origin = clock.now()

    def after(sim_time: float) -> None:
        viewer.sync()
        lag = (sim_time - origin) - (time.monotonic() - began)
        if lag > 0:
            time.sleep(lag)

    return sliced_steps(clock, slice_s, after)


def view_trial(
    url: str, plan_path: str | Path, *, overrides: dict[str, Any] | None = None, adaptive: bool | None = None
) -> Any:
    """Play a trial on a MuJoCo hand (``open_hand(url, **overrides)``) in the viewer, in real time.

    Returns the trial record.

    Raises:
        NoDisplayError: no display.
        ConfigError: a bad scene or plan.
    """
    from handio.controller import load_trial_plan, stream_trial
    from handio.registry import open_hand

    _require_display()
    plan = load_trial_plan(plan_path)
    if adaptive is not None:
        plan = plan.model_copy(update={"adaptive": adaptive})
    with open_hand(url, **(overrides or {})) as hand:
        viewer = PassiveViewer(hand)
        try:
            with paced(viewer, hand.clock):
                record = stream_trial(hand, plan, observer=hand)
            while viewer.running and os.environ.get("HANDIO_VIEW_STAY", "1") == "1":
                time.sleep(0.05)  # the last pose stays on screen until the window is closed
        finally:
            viewer.close()
    return record


class TeleopViewer:
    """The viewer during teleoperation, synced at most ``max_hz`` times a second.

    A simulated hand is shown as it is (teleop steps it to the wall clock); any other hand (the
    virtual hand over CAN, a real Shadow hand) is mirrored: its measured joint positions are
    put into a MuJoCo model of the hand (``mirror_scene``) and shown.

    Raises:
        NoDisplayError: no display, or the viewer could not start.
    """

    def __init__(self, hand: Any, *, mirror_scene: str = "cylinder", max_hz: float = 60.0) -> None:
        self.hand = hand
        self.period = 1.0 / max_hz
        self._next = 0.0
        self.mirror = None
        if not (hasattr(hand, "model") and hasattr(hand, "data")):
            from backends.mujoco import MujocoHand

            self.mirror = MujocoHand(mirror_scene)
        self.viewer = PassiveViewer(self.mirror or hand)

    def step(self) -> None:
        """Called after each command: show the hand now (throttled)."""
        now = time.monotonic()
        if now < self._next:
            return
        self._next = now + self.period
        if self.mirror is not None:
            import mujoco

            state = self.hand.read(timeout=0.1)
            m = self.mirror
            # The mirror's own joint binding (MujocoHand keeps spec order <-> qpos addresses).
            m.data.qpos[m._qadr] = m._joffset + m._jsign * state.positions
            mujoco.mj_forward(m.model, m.data)
        self.viewer.sync()

    def close(self) -> None:
        """Close the window (and the mirror model)."""
        self.viewer.close()
        if self.mirror is not None:
            self.mirror.close()


def teleop_viewer(hand: Any) -> TeleopViewer:
    """The viewer for ``handio teleop --view`` (see :class:`TeleopViewer`)."""
    return TeleopViewer(hand)


# -- offscreen video --------------------------------------------------------------------------
def render_video(
    url: str,
    plan_path: str | Path,
    out: str | Path,
    *,
    overrides: dict[str, Any] | None = None,
    adaptive: bool | None = None,
    fps: int = 30,
    width: int = 640,
    height: int = 480,
    timeout: float = 600.0,
) -> dict[str, Any]:
    """Render a trial on a MuJoCo hand (``open_hand(url, **overrides)``) to an MP4 file offscreen.

    Returns ``{frames, seconds, gl, path}``.

    Raises:
        ConfigError: a bad output path, scene or plan (as the child reported it).
        NoOffscreenGLError: neither EGL nor OSMesa gives a context here.
        HandInitializationError: imageio's ffmpeg is not installed, or the child failed.
    """
    from handio.files import check_output

    path = check_output(out, "--video")
    request = {
        "hand": url,
        "overrides": dict(overrides or {}),
        "plan": str(plan_path),
        "out": str(path),
        "adaptive": adaptive,
        "fps": fps,
        "width": width,
        "height": height,
    }
    reasons = []
    for gl in GL_BACKENDS:
        env = {**os.environ, "MUJOCO_GL": gl, "PYOPENGL_PLATFORM": gl}
        proc = subprocess.run(
            # -I: not the current folder on sys.path (a source checkout there would shadow the
            # installed package and its configs)
            [sys.executable, "-I", "-m", "handio.teleop.view", json.dumps(request)],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
        last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        if proc.returncode == 0:
            return {**json.loads(proc.stdout.strip().splitlines()[-1]), "gl": gl}
        if proc.returncode == _NO_CONTEXT_EXIT:
            reasons.append(f"{gl}: {last}")
            continue
        if proc.returncode == 2:
            raise ConfigError(last)
        raise HandInitializationError(f"--video: rendering failed ({gl}): {last}")
    raise NoOffscreenGLError(
        "--video: no offscreen GL context (" + "; ".join(reasons) + "); install EGL (libegl1) or OSMesa (libosmesa6)"
    )


def _close_camera(hand: Any) -> Any:
    """A free camera close on the object (the hand around it), not MuJoCo's whole-scene view."""
    import mujoco

    camera = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(hand.model, camera)
    body = mujoco.mj_name2id(hand.model, mujoco.mjtObj.mjOBJ_BODY, "object")
    if body >= 0:
        camera.lookat[:] = hand.data.xpos[body]
    camera.distance, camera.azimuth, camera.elevation = 0.35, 135.0, -25.0
    return camera


def _render_child(request: dict[str, Any]) -> int:
    """In a process whose ``MUJOCO_GL`` is set: run the trial and write the video."""
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401 - imageio needs it for MP4
    except ImportError as exc:
        sys.stderr.write(f"--video needs imageio and imageio-ffmpeg: pip install 'handio[video]' ({exc})\n")
        return 3
    import mujoco

    from handio.controller import load_trial_plan, stream_trial
    from handio.errors import HandIOError
    from handio.registry import open_hand

    try:
        plan = load_trial_plan(request["plan"])
        if request["adaptive"] is not None:
            plan = plan.model_copy(update={"adaptive": request["adaptive"]})
        hand: Any = open_hand(request["hand"], **request["overrides"])  # a MujocoHand
    except HandIOError as exc:
        sys.stderr.write(f"{exc}\n")
        return 2
    with hand:
        try:
            renderer = mujoco.Renderer(hand.model, request["height"], request["width"])
        except Exception as exc:  # noqa: BLE001 - each GL back end fails in its own way
            sys.stderr.write(f"cannot make a GL context: {type(exc).__name__}: {exc}\n")
            return _NO_CONTEXT_EXIT
        camera = _close_camera(hand)
        fps = int(request["fps"])
        writer = imageio.get_writer(request["out"], fps=fps, codec="libx264", macro_block_size=8)
        count = [0]

        def frame(_sim_time: float) -> None:
            renderer.update_scene(hand.data, camera=camera)
            writer.append_data(renderer.render())
            count[0] += 1

        try:
            frame(0.0)
            with sliced_steps(hand.clock, 1.0 / fps, frame):
                stream_trial(hand, plan, observer=hand)
        finally:
            writer.close()
            renderer.close()
        seconds = hand.clock.now()
    sys.stdout.write(json.dumps({"frames": count[0], "seconds": seconds, "path": request["out"]}) + "\n")
    return 0


# -- CLI hooks --------------------------------------------------------------------------------
def add_view_options(parser: argparse.ArgumentParser, *, video: bool = True) -> None:
    """Add ``--view`` (and ``--video FILE``) to a subcommand's parser."""
    parser.add_argument(
        "--view",
        action="store_true",
        help="open MuJoCo's interactive viewer (needs a display; exits 3 without one)",
    )
    if video:
        parser.add_argument(
            "--video",
            metavar="MP4",
            help="render the trial offscreen to an MP4 (EGL or OSMesa; needs handio[video])",
        )


def sim_view_or_video(args: argparse.Namespace, url: str, overrides: dict[str, Any]) -> int | None:
    """``handio sim``'s hook, before its plain run: write ``--video``, then play ``--view``.

    ``url`` and ``overrides`` open the hand (:func:`handio.cli.sim.sim_hand`).

    The plain run (its summary, ``--save``, ``--plot``) follows as without the options; the
    simulation is deterministic, so every run shows the same trial.

    Returns:
        None to go on with the plain run; an exit status to stop with (3: no display for
        ``--view`` or no offscreen GL for ``--video``, checked before anything runs; the one-line
        reason is on stderr).
    """
    view, video = getattr(args, "view", False), getattr(args, "video", None)
    try:
        if view:
            _require_display()
        if video:
            info = render_video(url, args.play, video, overrides=overrides, adaptive=args.adaptive)
            sys.stdout.write(
                f"video: {info['path']} ({info['frames']} frames, {info['seconds']:.2f} s simulated, {info['gl']})\n"
            )
        if view:
            view_trial(url, args.play, overrides=overrides, adaptive=args.adaptive)
    except (NoDisplayError, NoOffscreenGLError) as exc:
        sys.stderr.write(f"handio sim: {exc}\n")
        return 3
    return None


if __name__ == "__main__":
    sys.exit(_render_child(json.loads(sys.argv[1])))
