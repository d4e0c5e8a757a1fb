"""The saliency interface: output contract, input checks, factory and plug-ins."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from overt_attention.saliency import (
    REGISTRY,
    SaliencyModel,
    _data_path,
    available_models,
    make_saliency_model,
    register_saliency_model,
)

STATIC_MODELS = ("spectralResidual", "colourSpectralResidual", "fineGrained", "ittiKoch", "aim")


def _scene(rng: np.random.Generator, shape=(120, 160)) -> np.ndarray:
    img = np.full(shape + (3,), 90, np.uint8)
    img[40:60, 100:130] = (230, 40, 40)
    img += rng.integers(0, 8, img.shape, dtype=np.uint8)
    return img


@pytest.fixture(scope="module", params=STATIC_MODELS)
def model(request) -> SaliencyModel:
    return make_saliency_model(request.param)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32, np.float64])
def test_map_shape_range_and_dtype_for_any_input_dtype(model, dtype):
    rng = np.random.default_rng(0)
    img8 = _scene(rng)
    scale = {np.uint8: 1, np.uint16: 257}.get(dtype)
    img = (img8.astype(dtype) * scale) if scale else (img8 / 255.0).astype(dtype)
    out = model.compute(img)
    assert out.dtype == np.float32
    assert out.shape == (48, 64)  # 160 x 120 at the 64-px working width keeps 4:3
    assert out.min() >= 0.0 and out.max() <= 1.0
    assert out.max() == pytest.approx(1.0)


def test_grey_input_gives_same_shape(model):
    grey = _scene(np.random.default_rng(1))[:, :, 1].copy()
    assert model.compute(grey).shape == (48, 64)


def test_input_is_not_modified(model):
    img = _scene(np.random.default_rng(2))
    before = img.copy()
    model.compute(img)
    np.testing.assert_array_equal(img, before)


def test_constant_image_gives_zero_map(model):
    out = model.compute(np.full((96, 128, 3), 128, np.uint8))
    assert out.shape == (48, 64)
    assert float(out.max()) == 0.0


def test_salient_patch_wins(model):
    out = model.compute(_scene(np.random.default_rng(3)))
    row, col = np.unravel_index(np.argmax(out), out.shape)
    # The red patch spans rows 40-60, cols 100-130 of 120 x 160, i.e. map rows 16-24, cols 40-52.
    assert 12 <= row <= 28 and 36 <= col <= 56


@pytest.mark.parametrize("width", [32, 80])
def test_map_width_is_configurable(width):
    m = make_saliency_model("spectralResidual", map_width_px=width)
    assert m.compute(np.zeros((240, 320, 3), np.uint8)).shape == (width * 3 // 4, width)


@pytest.mark.parametrize(
    "bad, exc, match",
    [
        ([[1, 2], [3, 4]], TypeError, "`image` must be a numpy ndarray"),
        (np.zeros((20, 20, 4), np.uint8), ValueError, r"shape \(H, W, 3\).*got shape \(20, 20, 4\).*RGBA"),
        (np.zeros((20, 20), np.int32), TypeError, "dtype of `image`.*got int32"),
        (np.zeros((4, 20), np.uint8), ValueError, "at least 8x8"),
        (np.full((20, 20), 2.0), ValueError, r"values in \[0, 1\]; got range \[2, 2\]"),
        (np.full((20, 20), np.nan), ValueError, "NaN"),
    ],
)
def test_bad_images_are_rejected_with_actionable_errors(bad, exc, match):
    with pytest.raises(exc, match=match):
        make_saliency_model().compute(bad)


def test_bad_stamp_is_rejected():
    with pytest.raises(ValueError, match="`stamp_s` must be a finite time"):
        make_saliency_model().compute(np.zeros((20, 20), np.uint8), stamp_s=float("nan"))


def test_factory_default_is_colour_spectral_residual():
    assert make_saliency_model().name == "colourSpectralResidual"
    assert set(STATIC_MODELS) <= set(available_models())


def test_unknown_model_lists_valid_names():
    with pytest.raises(ValueError, match="unknown saliency model 'spectral'; expected one of: spectralResidual, colourSpectralResidual, fineGrained, ittiKoch, aim"):
        make_saliency_model("spectral")


def test_unknown_parameter_lists_accepted_ones():
    with pytest.raises(ValueError, match="unknown parameter.*blur_sigma for saliency model 'spectralResidual'; accepted: width_px"):
        make_saliency_model("spectralResidual", blur_sigma=3.0)


@pytest.mark.parametrize(
    "name, params, match",
    [
        ("spectralResidual", {"mean_filter_px": 4}, "`mean_filter_px` must be odd"),
        ("spectralResidual", {"blur_border": "wrap"}, "`blur_border` must be one of"),
        ("ittiKoch", {"channel_weights": (0, 0, 0)}, "`channel_weights` must be 3"),
        ("ittiKoch", {"gabor_wavelength_px": 1.0}, "`gabor_wavelength_px` must be >= 2"),
        ("motion", {"full_scale": 0.01}, "`full_scale` must exceed `noise_floor`"),
        ("spectralResidual", {"map_width_px": 0}, "`map_width_px` must be an integer >= 4; got 0"),
    ],
)
def test_bad_parameters_name_themselves(name, params, match):
    with pytest.raises(ValueError, match=match):
        make_saliency_model(name, **params)


class _BrightestPixel(SaliencyModel):
    """A user's model: saliency = brightness."""

    name = "brightest"

    def _saliency(self, image, *, stamp_s, head_moving):
        return image.astype(np.float32).mean(axis=2) if image.ndim == 3 else image.astype(np.float32)


def test_plugin_model_registers_and_obeys_the_contract():
    register_saliency_model("brightestTest", _BrightestPixel)
    try:
        m = make_saliency_model("brightestTest", map_width_px=32)
        img = np.zeros((60, 80, 3), np.uint8)
        img[30, 60] = 255
        out = m.compute(img)
        assert out.shape == (24, 32) and out.dtype == np.float32
        assert np.unravel_index(np.argmax(out), out.shape) == (12, 24)
        with pytest.raises(ValueError, match="already registered"):
            register_saliency_model("brightestTest", _BrightestPixel)
    finally:
        REGISTRY._factories.pop("brightestTest", None)


def test_plugin_must_return_a_saliency_model():
    register_saliency_model("notAModel", lambda: object())
    try:
        with pytest.raises(TypeError, match="returned object, not a SaliencyModel"):
            make_saliency_model("notAModel")
    finally:
        REGISTRY._factories.pop("notAModel", None)


def test_data_path_finds_repository_data_and_can_be_overridden(tmp_path):
    assert _data_path("aim_basis.npz").is_file()
    (tmp_path / "aim_basis.npz").write_bytes(b"")
    assert _data_path("aim_basis.npz", data_dir=tmp_path) == tmp_path / "aim_basis.npz"
    with pytest.raises(FileNotFoundError, match="looked in"):
        _data_path("missing.npz", data_dir=tmp_path)


def test_aim_basis_is_small_and_aim_loads_another_basis(tmp_path):
    path = _data_path("aim_basis.npz")
    assert path.stat().st_size < 500_000
    rng = np.random.default_rng(4)
    filters = rng.normal(size=(5, 5, 5, 3)).astype(np.float32)
    np.savez(tmp_path / "b.npz", filters=filters, patch_px=5, width_px=64)
    m = make_saliency_model("aim", basis_path=tmp_path / "b.npz")
    assert m.n_components == 5 and m.width_px == 64
    assert m.compute(_scene(rng)).shape == (48, 64)
    with pytest.raises(FileNotFoundError):
        make_saliency_model("aim", basis_path=tmp_path / "none.npz")


@pytest.mark.parametrize("level", [4, 5, 6])
def test_itti_koch_surround_stays_registered_with_the_image(level):
    # A coarse level brought back to the output level keeps a blob where it is in the image
    # (cv2.resize's pixel-centre convention shifts it towards the bottom right: 4 px from level 4,
    # 18 px from level 6).
    from overt_attention.saliency._itti import _pyramid, _rescale

    image = np.zeros((240, 320), np.float32)
    cv2.circle(image, (250, 100), 20, 1.0, -1)
    pyr = _pyramid(image, 7)
    shapes = [p.shape for p in pyr]
    back = _rescale(pyr[level], level, 3, shapes)
    rows, cols = np.mgrid[: back.shape[0], : back.shape[1]]
    weight = np.maximum(back - back.min(), 0)
    row_px = 8 * float((rows * weight).sum() / weight.sum())
    col_px = 8 * float((cols * weight).sum() / weight.sum())
    assert abs(row_px - 100) < 3.0 and abs(col_px - 250) < 3.0
