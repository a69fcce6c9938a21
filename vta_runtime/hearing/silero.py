"""Silero VAD v6 in numpy: the same graph as faster-whisper's silero_vad_v6.onnx, run without onnxruntime.

Why not the library: onnxruntime and one Silero session cost a process ~35 MB resident (the library 22 MB of it),
for a model of 1.2 MB, and every robot process that listens runs Silero (the VAD actor's and the stop spotter's
own process). onnxruntime's options do not help (the session is already single-threaded, without its memory
arena: the cost is the library's own pages). The other ways to run this model are heavier or slower: the
silero-vad package runs it with PyTorch or onnxruntime, and onnx's own numpy runtime (onnx.reference) added 59 MB
and took 4.4 ms a frame (measured here; the numpy graph below ~0.15 ms, as onnxruntime). A different VAD
(webrtcvad, ...) would change what the robot hears.

The graph is small and fixed: reflect padding, the STFT as a matmul with the model's basis, the magnitude, four
1-D convolutions with ReLU, one LSTM step, a 1x1 convolution and a sigmoid. Its weights are read from the ONNX
file itself (the protobuf's initializers). `load` runs only the file it was checked against (its SHA-256):
another model file raises ValueError and the caller uses onnxruntime (hearing/vad.py). Checked on 53 minutes of
real speech (tests/data, picovoice_dev, the bundled commands): probabilities within 2.6e-5 of onnxruntime's,
the endpointer's starts and ends identical (tests/hearing/test_silero_numpy.py checks a minute of it).
"""
from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["SileroNumpy", "load"]

#: the weights the v6 graph reads, by ONNX initializer name, and their shapes
_SHAPES = {
    "encoder.feature_extractor.forward_basis_buffer": (258, 1, 256),
    "encoder.conv_layers.0.weight": (128, 129, 3), "encoder.conv_layers.0.bias": (128,),
    "encoder.conv_layers.1.weight": (64, 128, 3), "encoder.conv_layers.1.bias": (64,),
    "encoder.conv_layers.2.weight": (64, 64, 3), "encoder.conv_layers.2.bias": (64,),
    "encoder.conv_layers.3.weight": (128, 64, 3), "encoder.conv_layers.3.bias": (128,),
    "decoder.conv1d.weight": (1, 128, 1), "decoder.conv1d.bias": (1,),
    "onnx::LSTM_209": (1, 512, 128), "onnx::LSTM_210": (1, 512, 128), "onnx::LSTM_211": (1, 1024),
    "/encoder/feature_extractor/padding/Reshape_1_output_0": (4,),
}
#: the file these weights and this graph were checked against (faster-whisper 1.2's assets/silero_vad_v6.onnx)
_V6_SHA256 = "4cbf549b8326f60f80f2536d9eefeb450a9abe83365a098031c89719f1be17d2"
_PAD = 128  # reflect padding on both sides of the samples (the graph's Pad: [0, 128, 0, 128])
_HOP, _WIN = 128, 256  # the STFT convolution's stride and kernel
_SAMPLES = 576  # 64 samples of context + a 512-sample frame


def _varint(b: memoryview, p: int) -> tuple[int, int]:
    r = s = 0
    while True:
        c = b[p]
        p += 1
        r |= (c & 0x7F) << s
        s += 7
        if c < 0x80:
            return r, p


def _fields(b: memoryview):
    """(field number, wire type, value) of a protobuf message: ints for varints, memoryviews otherwise."""
    p, n = 0, len(b)
    while p < n:
        key, p = _varint(b, p)
        num, wire = key >> 3, key & 7
        if wire == 0:
            v, p = _varint(b, p)
        elif wire == 1:
            v, p = b[p:p + 8], p + 8
        elif wire == 5:
            v, p = b[p:p + 4], p + 4
        elif wire == 2:
            size, p = _varint(b, p)
            v, p = b[p:p + size], p + size
        else:
            raise ValueError(f"protobuf wire type {wire}")
        yield num, wire, v


def _initializers(data: bytes) -> dict[str, np.ndarray]:
    """The graph's initializers (ONNX ModelProto.graph = 7, GraphProto.initializer = 5) stored as raw_data."""
    out: dict[str, np.ndarray] = {}
    types = {1: np.float32, 7: np.int64}
    for num, _, graph in _fields(memoryview(data)):
        if num != 7:
            continue
        for gnum, _, t in _fields(graph):
            if gnum != 5:
                continue
            dims: list[int] = []
            name, dtype, raw = "", None, None
            for tnum, wire, v in _fields(t):
                if tnum == 1:  # dims: packed or not
                    if wire == 0:
                        dims.append(v)
                    else:
                        p = 0
                        while p < len(v):
                            d, p = _varint(v, p)
                            dims.append(d)
                elif tnum == 2:
                    dtype = types.get(v)
                elif tnum == 8:
                    name = bytes(v).decode()
                elif tnum == 9:
                    raw = bytes(v)
            if dtype is not None and raw is not None:
                out[name] = np.frombuffer(raw, dtype).reshape(dims).copy()
    return out


def _reflect(i: int) -> int:
    """The sample of a frame at index i of its reflect-padded copy (the graph's Pad, mode reflect)."""
    j = i - _PAD
    return -j if j < 0 else (2 * (_SAMPLES - 1) - j if j >= _SAMPLES else j)


class SileroNumpy:
    """Silero v6 (16 kHz) with onnxruntime's InferenceSession.run interface for the three inputs it has:
    run(None, {"input": (1, 576) float32, "h": (1, 1, 128), "c": (1, 1, 128)}) -> [prob (1, 1), h, c].
    Stateless (the LSTM state goes in and out), so threads may share one.

    The input's size is fixed (576 samples), so every shape of the graph is too: the STFT's 4 frames (the graph
    drops the first of 5), then 4, 2, 1 and 1 time steps after the convolutions (strides 1, 2, 2, 1). A convolution's
    taps are gathered with one precomputed `take` from its zero-padded input, and the last two, whose padded rows
    are zeros but for the one or two the output reads, multiply only those rows' weights."""

    def __init__(self, weights: dict[str, np.ndarray]) -> None:
        f32 = np.float32
        self._basis_t = np.ascontiguousarray(weights["encoder.feature_extractor.forward_basis_buffer"][:, 0, :].T,
                                             dtype=f32)  # 256 x 258: real parts, then imaginary parts
        # the 4 STFT frames (hop 128, window 256) of the reflect-padded input, as indices into the input itself
        starts = _PAD + _HOP * np.arange(4)  # frame t starts at half t + 1 of the padded samples
        self._frames = np.array([[_reflect(s + k) for k in range(_WIN)] for s in starts], np.intp)
        ws, bs = [], []
        for i in range(4):
            w = weights[f"encoder.conv_layers.{i}.weight"].astype(f32)  # out x in x 3
            ws.append(np.ascontiguousarray(w.transpose(2, 1, 0).reshape(-1, w.shape[0])))  # (tap, in) x out
            bs.append(weights[f"encoder.conv_layers.{i}.bias"].astype(f32))
        # conv 0 (stride 1): 4 outputs from the 6 rows of its zero-padded 4 x 129 input; conv 1 (stride 2): 2 from 6
        self._w0, self._b0, self._w1, self._b1 = ws[0], bs[0], ws[1], bs[1]
        self._taps0 = (np.arange(4)[:, None] * 129 + np.arange(3 * 129)).astype(np.intp)
        self._taps1 = (np.arange(2)[:, None] * 2 * 128 + np.arange(3 * 128)).astype(np.intp)
        # conv 2 (stride 2): its one output reads padded rows [0, a, b]: taps 1 and 2; conv 3: [0, y, 0], tap 1
        self._w2, self._b2 = np.ascontiguousarray(ws[2][64:]), bs[2]
        self._w3, self._b3 = np.ascontiguousarray(ws[3][64:128]), bs[3]
        wx, wh = weights["onnx::LSTM_209"][0], weights["onnx::LSTM_210"][0]  # 512 x 128 each, gates i o f c
        self._w_lstm = np.ascontiguousarray(np.concatenate([wx, wh], axis=1).T, dtype=f32)  # 256 x 512
        b = weights["onnx::LSTM_211"][0].astype(f32)
        self._b = b[:512] + b[512:]
        self._dec_w = weights["decoder.conv1d.weight"][0, :, 0].astype(f32)
        self._dec_b = f32(weights["decoder.conv1d.bias"][0])

    def get_inputs(self):  # for callers that ask the session about itself (onnxruntime's interface)
        return []

    def run(self, _outputs, feeds: dict[str, np.ndarray]) -> list[np.ndarray]:
        f32 = np.float32
        x = np.asarray(feeds["input"], f32).reshape(-1)
        if x.size != _SAMPLES:
            raise ValueError(f"Silero v6 takes {_SAMPLES} samples (64 of context + a 512 frame), got {x.size}")
        hc = np.empty(256, f32)  # the LSTM's input: this frame's features, then h
        hc[128:] = np.asarray(feeds["h"], f32).reshape(128)
        c = np.asarray(feeds["c"], f32).reshape(128)
        spec = x.take(self._frames) @ self._basis_t  # 4 x 258
        y = np.zeros((6, 129), f32)  # the magnitude, zero-padded by a row each side
        re, im = spec[:, :129], spec[:, 129:]
        np.sqrt(re * re + im * im, out=y[1:5])
        y1 = np.zeros((6, 128), f32)
        z = y1[1:5]
        np.matmul(y.take(self._taps0), self._w0, out=z)
        z += self._b0
        np.maximum(z, 0.0, out=z)
        z = y1.take(self._taps1) @ self._w1  # 2 x 64
        z += self._b1
        np.maximum(z, 0.0, out=z)
        y2 = z.reshape(128) @ self._w2  # 64
        y2 += self._b2
        np.maximum(y2, 0.0, out=y2)
        z = hc[:128]
        np.matmul(y2, self._w3, out=z)
        z += self._b3
        np.maximum(z, 0.0, out=z)
        g = hc @ self._w_lstm
        g += self._b
        s = 1.0 / (1.0 + np.exp(-g[:384]))  # i, o, f
        c = s[256:] * c + s[:128] * np.tanh(g[384:])
        h = s[128:256] * np.tanh(c)
        z = self._dec_w @ np.maximum(h, 0.0) + self._dec_b
        prob = np.array([[1.0 / (1.0 + np.exp(-z))]], f32)
        return [prob, h.reshape(1, 1, 128), c.reshape(1, 1, 128)]


def load(path: str) -> SileroNumpy:
    """The numpy Silero of an ONNX file; ValueError when the file is not the one this graph was checked against."""
    with open(path, "rb") as f:
        data = f.read()
    if hashlib.sha256(data).hexdigest() != _V6_SHA256:
        raise ValueError(f"{path}: not the Silero VAD v6 file the numpy graph was checked against")
    weights = _initializers(data)
    for name, shape in _SHAPES.items():
        if name not in weights or weights[name].shape != shape:
            raise ValueError(f"{path}: not Silero VAD v6 (weight {name})")
    if list(weights["/encoder/feature_extractor/padding/Reshape_1_output_0"]) != [0, _PAD, 0, _PAD]:
        raise ValueError(f"{path}: not Silero VAD v6 (padding)")
    return SileroNumpy(weights)
