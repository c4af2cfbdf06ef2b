"""``rgb_array`` and ``human`` rendering of the cfql environments."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import cfql.envs  # noqa: F401  (registers the environments)


@pytest.mark.parametrize("env_id", ["cfql/ObstacleAvoidance-v0", "cfql/Navigation-v0"])
def test_rgb_array_frames_follow_the_robot(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0, options={"start": 0})
    first = env.render()
    assert first.ndim == 3 and first.shape[2] == 3 and first.dtype == np.uint8
    for _ in range(40):
        env.step(1)
    later = env.render()
    assert later.shape == first.shape
    changed = np.any(later != first, axis=2)
    assert changed.sum() > 100  # The robot moved and left a path.
    # The robot body is drawn in green where the env says it is.
    raster = env.unwrapped._view["raster"]
    col, row = raster.to_px(env.unwrapped.world.poses[0][:2]).round().astype(int)
    near = later[row - 6:row + 7, col - 6:col + 7].reshape(-1, 3)
    assert (near == (120, 190, 120)).all(axis=1).sum() > 40


def test_human_mode_shows_frames_in_a_window(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("pygame", reason="human mode needs pygame (test extra)")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # A window without a display.
    import pygame

    env = gym.make("cfql/ObstacleAvoidance-v0", render_mode="human")
    env.reset(seed=0)
    for _ in range(3):
        env.step(1)
    surface = pygame.display.get_surface()
    frame = env.unwrapped._view["raster"].frame(np.array(env.unwrapped._trail),
                                                robot=env.unwrapped.world.poses[0],
                                                title="ObstacleAvoidanceEnv")
    shown = pygame.surfarray.array3d(surface).transpose(1, 0, 2)
    np.testing.assert_array_equal(shown, frame)
    assert env.render() is None
    env.close()
    assert pygame.display.get_surface() is None


def test_render_without_mode_warns_and_returns_none() -> None:
    env = gym.make("cfql/ObstacleAvoidance-v0").unwrapped
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
