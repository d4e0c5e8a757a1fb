"""A user-supplied ONNX network as a saliency model (the file is written by the test itself)."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from overt_attention.saliency import OnnxSaliency, make_saliency_model


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        byte = n & 0x7F
        n >>= 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _field(number: int, payload) -> bytes:
    """One protobuf field: an int (varint) or bytes/str/message (length-delimited)."""
    if isinstance(payload, int):
        return _varint(number << 3) + _varint(payload)
    data = payload.encode() if isinstance(payload, str) else payload
    return _varint((number << 3) | 2) + _varint(len(data)) + data


def _value_info(name: str, dims) -> bytes:
    shape = b"".join(_field(1, _field(1, d)) for d in dims)  # TensorShapeProto.dim.dim_value
    tensor_type = _field(1, 1) + _field(2, shape)  # elem_type FLOAT, shape
    return _field(1, name) + _field(2, _field(1, tensor_type))


def _grey_conv_onnx(height: int, width: int) -> bytes:
    """ONNX model: y = Conv(x, w) with a 1 x 1 kernel averaging R, G, B -> (1, 1, H, W)."""
    weights = struct.pack("<3f", 1 / 3, 1 / 3, 1 / 3)
    init = _field(1, 1) + _field(1, 3) + _field(1, 1) + _field(1, 1) + _field(2, 1) + _field(8, "w") + _field(9, weights)
    node = _field(1, "x") + _field(1, "w") + _field(2, "y") + _field(3, "conv") + _field(4, "Conv")
    graph = (
        _field(1, node) + _field(2, "grey") + _field(5, init)
        + _field(11, _value_info("x", (1, 3, height, width))) + _field(12, _value_info("y", (1, 1, height, width)))
    )
    return _field(1, 7) + _field(2, "overt-attention-test") + _field(7, graph) + _field(8, _field(1, "") + _field(2, 11))


@pytest.fixture
def onnx_file(tmp_path):
    path = tmp_path / "grey.onnx"
    path.write_bytes(_grey_conv_onnx(48, 64))
    return path


def test_onnx_network_runs_and_obeys_the_contract(onnx_file):
    model = make_saliency_model("onnx", model_path=onnx_file, input_size_px=(64, 48), mean=(0, 0, 0), std=(1, 1, 1))
    img = np.zeros((240, 320, 3), np.uint8)
    img[100:140, 200:260] = 255
    out = model.compute(img)
    assert out.shape == (48, 64) and out.dtype == np.float32
    assert out.min() == 0.0 and out.max() == pytest.approx(1.0)
    # The network is a grey-level average, so the map is the bright box: rows 20-28, cols 40-52.
    np.testing.assert_allclose(out[22:26, 42:50], 1.0, atol=1e-5)
    assert out[:15].max() == 0.0


def test_onnx_model_is_an_onnx_saliency(onnx_file):
    assert isinstance(make_saliency_model("onnx", model_path=onnx_file, input_size_px=(64, 48)), OnnxSaliency)


def test_missing_or_bad_onnx_file_is_reported(tmp_path):
    with pytest.raises(FileNotFoundError, match="`model_path` must be an existing .onnx file"):
        make_saliency_model("onnx", model_path=tmp_path / "none.onnx")
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="is not an ONNX model OpenCV can read"):
        make_saliency_model("onnx", model_path=bad)
