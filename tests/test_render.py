"""Tests of tether_env.render (off-screen frames, the human window under non-interactive backends, the env)."""

import warnings

import matplotlib
import numpy as np
import pytest

from tether_env.render import EnvRenderer, _nice_ceil

L_FT = 1000.0


def synthetic(n_nodes=102, n_steps=21, shift=0.0, payout_scale=1.0):
    """A bowed line trailing up and back from the lead, and a pay-out/tension history."""
    u = np.linspace(0.0, 1.0, n_nodes)
    pos = np.zeros((n_nodes, 3))
    pos[:, 0] = 5000.0 - (300.0 + shift) * u
    pos[:, 1] = 3.0 * u
    pos[:, 2] = -20000.0 - (600.0 + shift) * u - 60.0 * np.sin(np.pi * u)  # z down: the follower is higher
    t = np.linspace(0.0, 2.0, n_steps)
    s = payout_scale * 700.0 * (1.0 - np.exp(-t))
    f = 250.0 * np.abs(np.sin(2.0 * t))
    return {"node_positions_ft": pos, "time_s": t, "payout_ft": s, "tension_lbf": f, "tether_length_ft": L_FT}


@pytest.fixture
def renderer():
    r = EnvRenderer(human=False, fps=10)
    yield r
    r.close()


# -- off screen -----------------------------------------------------------------------------
def test_frame_is_rgb_uint8_of_fixed_shape(renderer):
    a = renderer.draw(**synthetic())
    b = renderer.draw(**synthetic(shift=200.0, n_steps=35))
    assert a.dtype == np.uint8 and b.dtype == np.uint8
    assert a.ndim == 3 and a.shape[2] == 3
    assert a.shape == b.shape == (renderer.height_px, renderer.width_px, 3)
    assert a.flags.owndata and b.flags.owndata  # copies, not views of the canvas buffer


def test_frames_differ_when_data_differ(renderer):
    a = renderer.draw(**synthetic())
    b = renderer.draw(**synthetic(shift=200.0))
    c = renderer.draw(**synthetic(payout_scale=0.5))
    assert not np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.array_equal(a, renderer.draw(**synthetic()))  # and back


def test_frame_is_not_blank(renderer):
    frame = renderer.draw(**synthetic())
    colours = np.unique(frame.reshape(-1, 3), axis=0)
    assert len(colours) > 10
    assert (frame < 128).any() and (frame > 200).any()  # dark ink on a light background
    # The lead marker (red) and the follower and pay-out (blue) are on the frame.
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    assert ((r > 180) & (g < 90) & (b < 90)).sum() > 50
    assert ((b > 150) & (r < 90)).sum() > 50


def test_blitted_frame_equals_a_fresh_full_draw(renderer):
    renderer.draw(**synthetic(shift=100.0))
    second = renderer.draw(**synthetic())  # same limits: restored background plus moving artists
    fresh = EnvRenderer(human=False, fps=10)
    try:
        assert np.array_equal(second, fresh.draw(**synthetic()))
    finally:
        fresh.close()


def test_shape_panel_limits_are_fixed_and_relative_to_the_lead(renderer):
    renderer.draw(**synthetic())
    lim = renderer._ax_shape.get_xlim(), renderer._ax_shape.get_ylim()
    data = synthetic(shift=500.0)
    data["node_positions_ft"] = data["node_positions_ft"] + np.array([1.0e4, 50.0, -3.0e3])
    renderer.draw(**data)
    assert (renderer._ax_shape.get_xlim(), renderer._ax_shape.get_ylim()) == lim
    assert lim[0] == pytest.approx((-1.1 * L_FT, 1.1 * L_FT))
    x, y = renderer._line.get_data()
    assert x[0] == 0.0 and y[0] == 0.0
    pos = data["node_positions_ft"]
    assert x[-1] == pytest.approx(pos[-1, 0] - pos[0, 0])
    assert y[-1] == pytest.approx(-(pos[-1, 2] - pos[0, 2]))  # altitude offset: up is positive
    assert y[-1] > 0.0
    assert renderer._ax_payout.get_ylim() == pytest.approx((0.0, 1.05 * L_FT))
    assert "t =" in renderer._ax_shape.get_title() and "2.00 s" in renderer._ax_shape.get_title()


def test_strip_chart_axes_cover_the_history(renderer):
    data = synthetic(n_steps=101)
    data["time_s"] = np.linspace(0.0, 37.0, 101)
    data["tension_lbf"] = np.linspace(-20.0, 830.0, 101)
    renderer.draw(**data)
    t_lo, t_hi = renderer._ax_payout.get_xlim()
    f_lo, f_hi = renderer._ax_tension.get_ylim()
    assert t_lo == 0.0 and 37.0 <= t_hi <= 50.0
    assert f_lo <= -20.0 and 830.0 <= f_hi <= 1000.0


def test_single_sample_history_and_nans_do_not_crash(renderer):
    frame = renderer.draw(np.zeros((12, 3)), [0.0], [0.0], [0.0], 1000.0)
    assert frame.shape == (renderer.height_px, renderer.width_px, 3)
    data = synthetic()
    data["node_positions_ft"][5] = np.nan
    data["tension_lbf"][-1] = np.nan
    data["time_s"][-1] = np.nan
    assert renderer.draw(**data).shape == frame.shape
    one = renderer.draw(np.zeros((1, 3)), [np.nan], [np.nan], [np.nan], 500.0)
    assert one.shape == frame.shape


@pytest.mark.parametrize(("width", "height", "dpi"), [(320, 160, 50), (113, 201, 50.0), (641, 479, 96.0)])
def test_custom_size(width, height, dpi):
    r = EnvRenderer(human=False, fps=10, width_px=width, height_px=height, dpi=dpi)
    try:
        assert r.draw(**synthetic(n_nodes=3)).shape == (height, width, 3)
    finally:
        r.close()


def test_tether_length_changes_the_limits(renderer):
    renderer.draw(**synthetic())
    data = synthetic()
    data["tether_length_ft"] = 500.0
    renderer.draw(**data)
    assert renderer._ax_shape.get_xlim() == pytest.approx((-550.0, 550.0))
    assert renderer._ax_payout.get_ylim() == pytest.approx((0.0, 525.0))


@pytest.mark.parametrize(
    "change",
    [
        {"node_positions_ft": np.zeros((4, 2))},
        {"node_positions_ft": np.zeros((0, 3))},
        {"node_positions_ft": np.zeros(3)},
        {"time_s": np.zeros(0), "payout_ft": np.zeros(0), "tension_lbf": np.zeros(0)},
        {"payout_ft": np.zeros(3)},
        {"tension_lbf": np.zeros(3)},
        {"tether_length_ft": 0.0},
        {"tether_length_ft": -10.0},
        {"tether_length_ft": float("nan")},
    ],
)
def test_bad_inputs_raise(renderer, change):
    data = synthetic()
    data.update(change)
    with pytest.raises(ValueError):
        renderer.draw(**data)


@pytest.mark.parametrize(
    "kwargs",
    [{"human": 1}, {"fps": 0}, {"fps": True}, {"width_px": 10}, {"height_px": 100.5}, {"dpi": 0.0}],
)
def test_bad_constructor_arguments_raise(kwargs):
    with pytest.raises(ValueError):
        EnvRenderer(**{"human": False, "fps": 10, **kwargs})


def test_close_is_idempotent_and_draw_after_close_makes_a_new_figure(renderer):
    renderer.close()  # before any draw
    a = renderer.draw(**synthetic())
    renderer.close()
    renderer.close()
    b = renderer.draw(**synthetic())
    assert np.array_equal(a, b)


def test_off_screen_mode_does_not_use_pyplot(renderer):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    renderer.draw(**synthetic())
    assert plt.get_fignums() == before


def test_nice_ceil():
    assert _nice_ceil(1.0) == 1.0
    assert _nice_ceil(1.01) == 1.5
    assert _nice_ceil(7.0) == 8.0
    assert _nice_ceil(8.5) == 10.0
    assert _nice_ceil(37.0) == 40.0
    assert _nice_ceil(0.0) == 1.0
    assert _nice_ceil(float("nan")) == 1.0


# -- human mode under non-interactive backends ------------------------------------------------
@pytest.fixture
def pyplot_backend():
    """Switch pyplot to a given non-interactive backend for one test, and back."""
    import matplotlib.pyplot as plt

    old = matplotlib.get_backend()

    def use(name):
        plt.switch_backend(name)
        return plt

    yield use
    plt.close("all")
    plt.switch_backend(old)


@pytest.mark.parametrize("backend", ["agg", "svg"])  # svg: a canvas without an Agg buffer
def test_human_mode_on_a_non_interactive_backend(pyplot_backend, backend):
    plt = pyplot_backend(backend)
    r = EnvRenderer(human=True, fps=10)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "non-interactive, cannot be shown" warnings
        a = r.draw(**synthetic())
        b = r.draw(**synthetic(shift=200.0))
    assert a.dtype == np.uint8 and a.shape == b.shape == (r.height_px, r.width_px, 3)
    assert not np.array_equal(a, b)
    assert len(plt.get_fignums()) == 1
    r.close()
    r.close()
    assert plt.get_fignums() == []


# -- through the env ------------------------------------------------------------------------------
def test_env_rgb_array_render():
    from tether_env.env import TetherReelEnv

    env = TetherReelEnv(n_beads=10, render_mode="rgb_array")
    try:
        env.reset(seed=0)
        env.action_space.seed(0)
        first = env.render()
        assert isinstance(first, np.ndarray) and first.dtype == np.uint8
        assert first.ndim == 3 and first.shape[2] == 3
        frames = [first]
        for _ in range(4):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            frame = env.render()
            assert isinstance(frame, np.ndarray)
            assert frame.dtype == np.uint8 and frame.shape == first.shape
            frames.append(frame)
            if terminated or truncated:
                break
        assert not np.array_equal(frames[0], frames[-1])  # the history and title move on
    finally:
        env.close()
        env.close()


def test_env_without_render_mode_returns_none():
    from tether_env.env import TetherReelEnv

    env = TetherReelEnv(n_beads=10)
    try:
        env.reset(seed=0)
        with pytest.warns(UserWarning, match="render_mode"):
            assert env.render() is None
    finally:
        env.close()


def test_env_human_render_mode_on_agg(pyplot_backend):
    from tether_env.env import TetherReelEnv

    plt = pyplot_backend("agg")
    env = TetherReelEnv(n_beads=10, render_mode="human")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            env.reset(seed=0)  # renders
            env.action_space.seed(0)
            env.step(env.action_space.sample())  # renders
            assert env.render() is None
        assert len(plt.get_fignums()) == 1
    finally:
        env.close()
    assert plt.get_fignums() == []
