"""The teleop window as a real X window: Xvfb on a free display, the screen read back, pixels checked.

Xvfb's ``-fbdir`` keeps the screen in a file in XWD format (a header, a colour map, the pixels),
so the test reads what the X server shows, not what pygame meant to draw; ``-displayfd`` lets
the server pick a free display and tell us which.
"""

from __future__ import annotations

import os
import struct
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from ebn_testing import require_program
from ebn_testing.ros import Nodes, RosProbe, require_workspace

WIDTH, HEIGHT = 400, 400


class Screen:
    """An XWD framebuffer file of 24/32-bit TrueColor (what Xvfb -fbdir writes)."""

    def __init__(self, path: Path) -> None:
        data = path.read_bytes()
        header = struct.unpack(">25I", data[:100])
        header_size, self.width, self.height = header[0], header[4], header[5]
        self.byte_order, self.bits_per_pixel, self.bytes_per_line = header[7], header[11], header[12]
        self.masks = header[13 + 1 : 13 + 4]  # red, green, blue
        colours = header[19]
        self.pixels = data[header_size + 12 * colours :]

    def rgb(self, x: int, y: int) -> tuple[int, int, int]:
        """The colour at (x, y) of the screen."""
        size = self.bits_per_pixel // 8
        offset = y * self.bytes_per_line + x * size
        value = int.from_bytes(
            self.pixels[offset : offset + size], "little" if self.byte_order == 0 else "big"
        )
        out = []
        for mask in self.masks:
            shift = (mask & -mask).bit_length() - 1
            out.append((value & mask) >> shift)
        return out[0], out[1], out[2]


@pytest.fixture
def xvfb(tmp_path: Path) -> Iterator[tuple[str, Path]]:
    """A fresh Xvfb on a display it chose itself; yields (DISPLAY, framebuffer file)."""
    program = require_program("Xvfb", "xvfb")
    read, write = os.pipe()
    server = subprocess.Popen(
        [
            program,
            "-displayfd",
            str(write),
            "-screen",
            "0",
            "640x480x24",
            "-fbdir",
            str(tmp_path),
            "-nolisten",
            "tcp",
        ],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    try:
        with os.fdopen(read) as reply:
            number = reply.readline().strip()  # written once the server accepts clients
        assert number.isdigit(), f"Xvfb did not report a display (exit {server.poll()})"
        yield f":{number}", tmp_path / "Xvfb_screen0"
    finally:
        server.terminate()
        server.wait(timeout=10)


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_teleop_window_is_a_real_x_window_showing_the_robot_and_the_ball(
    xvfb: tuple[str, Path], nodes: Nodes, probe: RosProbe
) -> None:
    require_workspace()
    from geometry_msgs.msg import PointStamped, PoseArray
    from nav_msgs.msg import Odometry

    from ebn_teach_node import field_view
    from ebn_teach_node.field_view import FieldState, FieldView

    display, framebuffer = xvfb
    odom = probe.publisher(Odometry, "/odom")
    ball = probe.publisher(PointStamped, "/ball")
    obstacles = probe.publisher(PoseArray, "/obstacles")
    teleop = nodes.start(
        "ebn_teach_node",
        "teleop",
        params={"width": WIDTH, "height": HEIGHT, "use_gamepad": False},
        env={"DISPLAY": display, "SDL_VIDEODRIVER": "x11", "SDL_VIDEO_WINDOW_POS": "0,0"},
    )
    message = Odometry()
    message.pose.pose.orientation.w = 1.0  # robot at the origin, heading +x
    seen = PointStamped()
    seen.point.x, seen.point.y = 2.0, 1.0  # the ball 2 m ahead, 1 m to the left
    view = FieldView((WIDTH, HEIGHT))
    view.fit(FieldState(robot=(0.0, 0.0, 0.0), ball=(2000.0, 1000.0)))
    robot_pixel = view.to_pixels((-80.0, 0.0))
    ball_pixel = view.to_pixels((2000.0, 1000.0))
    screen = None
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        assert teleop.poll() is None, teleop.output()
        odom.publish(message)
        ball.publish(seen)
        obstacles.publish(PoseArray())
        time.sleep(0.1)
        candidate = Screen(framebuffer)
        if candidate.rgb(*robot_pixel) == field_view.ROBOT and candidate.rgb(*ball_pixel) == field_view.BALL:
            screen = candidate
            break
    assert screen is not None, f"the X screen never showed the robot and the ball\n{teleop.output()}"
    assert (screen.width, screen.height) == (640, 480)
    # outside the 400 x 400 window the X screen is still its black root window
    assert screen.rgb(600, 450) == (0, 0, 0)
    assert teleop.stop() == 0, teleop.output()
