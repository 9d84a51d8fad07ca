"""A small pure-numpy interpreter for the ONNX operators of YOLO-style graphs.

It is the reference that tools/onnx_for_opencv.py checks OpenCV against, and it
also tells that tool the value of every tensor that depends only on constants
and the static shape of every tensor.  It covers the default ONNX domain at
opsets 11..17 (and the older attribute forms of Slice, Split, Clip,
Squeeze/Unsqueeze and Upsample) for the operators listed in ``OPS``:
convolutions, pooling, nearest resizing, element-wise maths, shape arithmetic,
MatMul/Softmax attention.  Any other operator is an ``UnsupportedOpError``
naming it.

Every operator keeps the element type ONNX gives its output (float32 stays
float32, shape arithmetic stays int64), so the values it computes can be stored
back into a graph as initializers.

Example::

    model = onnx.load("model.onnx")
    outputs = Evaluator(model).run({"images": x})
"""

import numpy as np
import onnx
from onnx import numpy_helper
from numpy.lib.stride_tricks import sliding_window_view


class EvaluationError(Exception):
    """The graph cannot be evaluated (bad attribute, missing tensor, ...)."""


class UnsupportedOpError(EvaluationError):
    """The graph uses an operator this evaluator does not implement."""


def _np_dtype(onnx_type):
    try:
        return np.dtype(onnx.mapping.TENSOR_TYPE_TO_NP_TYPE[onnx_type])
    except KeyError:
        raise EvaluationError(f"unsupported tensor element type {onnx_type}") from None


def _same_type(value, like):
    """``value`` as an array with the element type of ``like``."""
    return np.asarray(value).astype(np.asarray(like).dtype, copy=False)


def _ints(array):
    return [int(v) for v in np.asarray(array).reshape(-1)]


def _axes(axes, rank):
    return [a + rank if a < 0 else a for a in axes]


def _text(attrs, name, default):
    """A string attribute as str."""
    value = attrs.get(name, default)
    return value.decode() if isinstance(value, bytes) else value


def _input(inputs, index):
    """An optional input, None when it is omitted."""
    return inputs[index] if len(inputs) > index else None


def _optional_ints(inputs, index, default):
    """An optional integer-list input, or ``default`` when it is omitted."""
    value = _input(inputs, index)
    return default if value is None else _ints(value)


def _output_count(attrs):
    """How many of the node's outputs are used (optional ones may be unnamed)."""
    return len([name for name in attrs["_outputs"] if name])


def _pad_spatial(x, pads, value=0):
    """x padded on its spatial axes by ONNX pads (b1, b2, ..., e1, e2, ...)."""
    spatial = x.ndim - 2
    widths = [(0, 0), (0, 0)] + list(zip(pads[:spatial], pads[spatial:]))
    return np.pad(x, widths, constant_values=value)


# --- operators ---------------------------------------------------------------
# Each takes (inputs, attrs, opset) and returns a list of outputs; inputs is a
# list with None for an omitted optional input.

def _constant(inputs, attrs, opset):
    if "value" in attrs:
        return [numpy_helper.to_array(attrs["value"])]
    scalars = {"value_float": np.float32, "value_int": np.int64}
    lists = {"value_floats": np.float32, "value_ints": np.int64}
    for name, dtype in scalars.items():
        if name in attrs:
            return [np.array(attrs[name], dtype=dtype)]
    for name, dtype in lists.items():
        if name in attrs:
            return [np.array(list(attrs[name]), dtype=dtype)]
    raise UnsupportedOpError("Constant without a dense value attribute")


def _conv(inputs, attrs, opset):
    x, w, bias = inputs[0], inputs[1], _input(inputs, 2)
    spatial = x.ndim - 2
    kernel = list(w.shape[2:])
    strides = list(attrs.get("strides", [1] * spatial))
    dilations = list(attrs.get("dilations", [1] * spatial))
    group = int(attrs.get("group", 1))
    pads = _pads(attrs, x.shape[2:], kernel, strides, dilations)
    cols = _windows(_pad_spatial(x, pads), kernel, strides, dilations)  # N, C, out..., k...
    n, c = x.shape[:2]
    m = w.shape[0]
    out_sizes = cols.shape[2:2 + spatial]
    positions = int(np.prod(out_sizes))
    k = c // group * int(np.prod(kernel))
    # N, G, Cg, out..., k... -> N, G, out..., Cg, k... -> N, G, L, K
    cols = cols.reshape((n, group, c // group) + cols.shape[2:])
    order = [0, 1] + list(range(3, 3 + spatial)) + [2] + list(range(3 + spatial, 3 + 2 * spatial))
    cols = cols.transpose(order).reshape(n, group, positions, k)
    weights = w.reshape(group, m // group, k).transpose(0, 2, 1)  # G, K, Mg
    out = np.matmul(cols, weights)  # N, G, L, Mg
    out = out.transpose(0, 1, 3, 2).reshape((n, m) + tuple(out_sizes))
    if bias is not None:
        out = out + bias.reshape((1, m) + (1,) * spatial)
    return [_same_type(out, x)]


def _pads(attrs, in_sizes, kernel, strides, dilations, ceil_mode=False):
    """Begin and end padding of every spatial axis, ONNX order (b1, b2, ..., e1, e2, ...)."""
    spatial = len(in_sizes)
    auto_pad = _text(attrs, "auto_pad", "NOTSET")
    pads = [0] * 2 * spatial
    if auto_pad == "NOTSET":
        pads = list(attrs.get("pads", pads))
    elif auto_pad in ("SAME_UPPER", "SAME_LOWER"):
        for i, size in enumerate(in_sizes):
            out = -(-size // strides[i])
            total = max(0, (out - 1) * strides[i] + (kernel[i] - 1) * dilations[i] + 1 - size)
            small, large = total // 2, total - total // 2
            upper = auto_pad == "SAME_UPPER"
            pads[i], pads[i + spatial] = (small, large) if upper else (large, small)
    elif auto_pad != "VALID":
        raise EvaluationError(f"unknown auto_pad {auto_pad!r}")
    if ceil_mode:
        for i, size in enumerate(in_sizes):
            span = size + pads[i] + pads[i + spatial] - (kernel[i] - 1) * dilations[i] - 1
            out = -(-span // strides[i]) + 1
            if (out - 1) * strides[i] >= size + pads[i]:
                out -= 1  # the last window must start inside the input or the left padding
            pads[i + spatial] += max(0, (out - 1) * strides[i] - span)
    return pads


def _windows(xp, kernel, strides, dilations):
    """Sliding windows of a padded N, C, spatial... array: N, C, out..., k..."""
    spatial = len(kernel)
    extents = [(k - 1) * d + 1 for k, d in zip(kernel, dilations)]
    view = sliding_window_view(xp, extents, axis=tuple(range(2, 2 + spatial)))
    index = (slice(None), slice(None))
    index += tuple(slice(None, None, s) for s in strides)
    index += tuple(slice(None, None, d) for d in dilations)
    return view[index]


def _max_pool(inputs, attrs, opset):
    x = inputs[0]
    if _output_count(attrs) > 1:
        raise UnsupportedOpError("MaxPool with an Indices output")
    kernel = list(attrs["kernel_shape"])
    spatial = len(kernel)
    strides = list(attrs.get("strides", [1] * spatial))
    dilations = list(attrs.get("dilations", [1] * spatial))
    pads = _pads(attrs, x.shape[2:], kernel, strides, dilations, bool(attrs.get("ceil_mode", 0)))
    low = np.array(-np.inf, dtype=x.dtype) if x.dtype.kind == "f" else np.iinfo(x.dtype).min
    windows = _windows(_pad_spatial(x, pads, low), kernel, strides, dilations)
    return [windows.max(axis=tuple(range(-spatial, 0)))]


def _upsample(inputs, attrs, opset):
    scales = np.array(attrs["scales"], np.float32) if "scales" in attrs else inputs[1]
    return _nearest_resize(inputs[0], attrs, scales, None, "asymmetric", "floor")


def _resize(inputs, attrs, opset):
    if opset < 11:  # Resize-10: (X, scales), asymmetric floor
        return _nearest_resize(inputs[0], attrs, inputs[1], None, "asymmetric", "floor")
    scales, sizes = _input(inputs, 2), _input(inputs, 3)
    transform = _text(attrs, "coordinate_transformation_mode", "half_pixel")
    nearest = _text(attrs, "nearest_mode", "round_prefer_floor")
    return _nearest_resize(inputs[0], attrs, scales, sizes, transform, nearest)


def _nearest_resize(x, attrs, scales, sizes, transform, nearest):
    mode = _text(attrs, "mode", "nearest")
    if mode != "nearest":
        raise UnsupportedOpError(f"Resize/Upsample mode {mode!r} (only 'nearest' is implemented)")
    if sizes is not None and sizes.size:
        out_sizes = _ints(sizes)
        scales = np.array(out_sizes, dtype=np.float64) / np.array(x.shape, dtype=np.float64)
    elif scales is not None and scales.size:
        scales = np.asarray(scales, dtype=np.float64)
        out_sizes = [int(np.floor(s * f)) for s, f in zip(x.shape, scales)]
    else:
        raise EvaluationError("Resize needs scales or sizes")
    out = x
    for axis, (size, out_size, scale) in enumerate(zip(x.shape, out_sizes, scales)):
        if size == out_size:
            continue
        index = _nearest_index(size, out_size, float(scale), transform, nearest)
        out = np.take(out, index, axis=axis)
    return [out]


def _nearest_index(size, out_size, scale, transform, nearest):
    i = np.arange(out_size, dtype=np.float64)
    if transform == "asymmetric":
        coord = i / scale
    elif transform == "half_pixel":
        coord = (i + 0.5) / scale - 0.5
    elif transform == "pytorch_half_pixel":
        coord = (i + 0.5) / scale - 0.5 if out_size > 1 else np.zeros_like(i)
    elif transform == "align_corners":
        coord = i * (size - 1) / (out_size - 1) if out_size > 1 else np.zeros_like(i)
    elif transform == "tf_half_pixel_for_nn":
        coord = (i + 0.5) / scale
    else:
        raise UnsupportedOpError(f"Resize coordinate_transformation_mode {transform!r}")
    if nearest == "floor":
        index = np.floor(coord)
    elif nearest == "ceil":
        index = np.ceil(coord)
    elif nearest == "round_prefer_floor":
        index = np.ceil(coord - 0.5)
    elif nearest == "round_prefer_ceil":
        index = np.floor(coord + 0.5)
    else:
        raise UnsupportedOpError(f"Resize nearest_mode {nearest!r}")
    return np.clip(index, 0, size - 1).astype(np.int64)


def _concat(inputs, attrs, opset):
    return [np.concatenate(inputs, axis=int(attrs["axis"]))]


def _split(inputs, attrs, opset):
    x = inputs[0]
    axis = int(attrs.get("axis", 0)) % x.ndim
    count = len(attrs["_outputs"])
    if opset >= 13:
        sizes = _optional_ints(inputs, 1, None)
    else:
        sizes = list(attrs["split"]) if "split" in attrs else None
    if sizes is None:
        if x.shape[axis] % count:
            raise EvaluationError(f"Split of {x.shape[axis]} into {count} equal parts")
        sizes = [x.shape[axis] // count] * count
    if sum(sizes) != x.shape[axis] or len(sizes) != count:
        raise EvaluationError(f"Split sizes {sizes} do not fit axis size {x.shape[axis]}")
    return np.split(x, np.cumsum(sizes)[:-1], axis=axis)


def _slice(inputs, attrs, opset):
    x = inputs[0]
    if opset < 10:
        starts, ends = list(attrs["starts"]), list(attrs["ends"])
        axes = list(attrs.get("axes", range(len(starts))))
        steps = [1] * len(starts)
    else:
        starts, ends = _ints(inputs[1]), _ints(inputs[2])
        axes = _optional_ints(inputs, 3, list(range(len(starts))))
        steps = _optional_ints(inputs, 4, [1] * len(starts))
    index = [slice(None)] * x.ndim
    for axis, start, end, step in zip(_axes(axes, x.ndim), starts, ends, steps):
        size = x.shape[axis]
        if step > 0:
            start = min(max(start + size if start < 0 else start, 0), size)
            end = min(max(end + size if end < 0 else end, 0), size)
        else:
            start = min(max(start + size if start < 0 else start, -1), size - 1)
            end = min(max(end + size if end < 0 else end, -1), size - 1)
            end = None if end < 0 else end
        index[axis] = slice(start, end, step)
    return [x[tuple(index)]]


def _reshape(inputs, attrs, opset):
    x, shape = inputs[0], _ints(inputs[1])
    if not attrs.get("allowzero", 0):
        shape = [x.shape[i] if s == 0 else s for i, s in enumerate(shape)]
    return [x.reshape(shape)]


def _flatten(inputs, attrs, opset):
    x = inputs[0]
    axis = int(attrs.get("axis", 1)) % (x.ndim + 1) if x.ndim else 0
    return [x.reshape(int(np.prod(x.shape[:axis])), -1)]


def _transpose(inputs, attrs, opset):
    x = inputs[0]
    perm = list(attrs.get("perm", reversed(range(x.ndim))))
    return [x.transpose(perm)]


def _softmax_like(log):
    def op(inputs, attrs, opset):
        x = inputs[0]
        if opset >= 13:
            axes = (int(attrs.get("axis", -1)) % x.ndim,)
        else:  # softmax over the input coerced to 2-D at axis
            first = int(attrs.get("axis", 1)) % x.ndim
            axes = tuple(range(first, x.ndim))
        shifted = x - x.max(axis=axes, keepdims=True)
        exp = np.exp(shifted)
        total = exp.sum(axis=axes, keepdims=True)
        out = shifted - np.log(total) if log else exp / total
        return [_same_type(out, x)]
    return op


def _gemm(inputs, attrs, opset):
    a, b = inputs[0], inputs[1]
    a = a.T if attrs.get("transA", 0) else a
    b = b.T if attrs.get("transB", 0) else b
    out = float(attrs.get("alpha", 1.0)) * (a @ b)
    if _input(inputs, 2) is not None:
        out = out + float(attrs.get("beta", 1.0)) * inputs[2]
    return [_same_type(out, inputs[0])]


def _batch_norm(inputs, attrs, opset):
    x, scale, bias, mean, var = inputs[:5]
    shape = (1, -1) + (1,) * (x.ndim - 2)
    factor = scale / np.sqrt(var + float(attrs.get("epsilon", 1e-5)))
    out = (x - mean.reshape(shape)) * factor.reshape(shape) + bias.reshape(shape)
    return [_same_type(out, x)]


def _integer_div(a, b):
    """ONNX integer Div: the quotient truncated towards zero."""
    q = a // b
    return q + ((a % b != 0) & ((a < 0) != (b < 0)))


def _binary(fn):
    def op(inputs, attrs, opset):
        a, b = inputs
        return [_same_type(fn(a, b), a)]
    return op


def _div(inputs, attrs, opset):
    a, b = inputs
    if a.dtype.kind in "iu":
        return [_same_type(_integer_div(a, b), a)]
    return [_same_type(a / b, a)]


def _compare(fn):
    def op(inputs, attrs, opset):
        return [np.asarray(fn(*inputs))]
    return op


def _unary(fn):
    def op(inputs, attrs, opset):
        return [_same_type(fn(inputs[0]), inputs[0])]
    return op


def _variadic(fn):
    def op(inputs, attrs, opset):
        out = inputs[0]
        for x in inputs[1:]:
            out = fn(out, x)
        return [_same_type(out, inputs[0])]
    return op


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


def _leaky_relu(inputs, attrs, opset):
    x = inputs[0]
    return [_same_type(np.where(x >= 0, x, x * float(attrs.get("alpha", 0.01))), x)]


def _hard_sigmoid(inputs, attrs, opset):
    x = inputs[0]
    alpha, beta = float(attrs.get("alpha", 0.2)), float(attrs.get("beta", 0.5))
    return [_same_type(np.clip(alpha * x + beta, 0, 1), x)]


def _hard_swish(inputs, attrs, opset):
    x = inputs[0]
    return [_same_type(x * np.clip(x / 6 + 0.5, 0, 1), x)]


def _clip(inputs, attrs, opset):
    x = inputs[0]
    if opset < 11:
        low, high = attrs.get("min"), attrs.get("max")
    else:
        low, high = _input(inputs, 1), _input(inputs, 2)
    out = x
    if low is not None:
        out = np.maximum(out, low)
    if high is not None:
        out = np.minimum(out, high)
    return [_same_type(out, x)]


def _shape(inputs, attrs, opset):
    dims = np.array(inputs[0].shape, dtype=np.int64)
    rank = len(dims)
    start = int(attrs.get("start", 0))
    end = int(attrs.get("end", rank))
    return [dims[slice(start, end)]]


def _size(inputs, attrs, opset):
    return [np.array(inputs[0].size, dtype=np.int64)]


def _gather(inputs, attrs, opset):
    x, indices = inputs
    axis = int(attrs.get("axis", 0)) % x.ndim
    indices = np.where(indices < 0, indices + x.shape[axis], indices)
    return [np.take(x, indices, axis=axis)]


def _axes_arg(inputs, attrs, opset, first_input_opset):
    """The axes of Unsqueeze/Squeeze/Reduce*: an attribute before some opset, an input from it."""
    if opset >= first_input_opset:
        return _optional_ints(inputs, 1, None)
    return list(attrs["axes"]) if "axes" in attrs else None


def _unsqueeze(inputs, attrs, opset):
    x = inputs[0]
    axes = _axes_arg(inputs, attrs, opset, 13)
    return [np.expand_dims(x, tuple(_axes(axes, x.ndim + len(axes))))]


def _squeeze(inputs, attrs, opset):
    x = inputs[0]
    axes = _axes_arg(inputs, attrs, opset, 13)
    if axes is None:
        axes = [i for i, d in enumerate(x.shape) if d == 1]
    return [np.squeeze(x, axis=tuple(_axes(axes, x.ndim)))]


def _reduce(fn, first_input_opset):
    def op(inputs, attrs, opset):
        x = inputs[0]
        axes = _axes_arg(inputs, attrs, opset, first_input_opset)
        keepdims = bool(attrs.get("keepdims", 1))
        if not axes:
            if attrs.get("noop_with_empty_axes", 0):
                return [x]
            axes = list(range(x.ndim))
        out = fn(x, axis=tuple(_axes(axes, x.ndim)), keepdims=keepdims)
        return [_same_type(out, x)]
    return op


def _cast(inputs, attrs, opset):
    return [inputs[0].astype(_np_dtype(int(attrs["to"])))]


def _constant_of_shape(inputs, attrs, opset):
    value = numpy_helper.to_array(attrs["value"]) if "value" in attrs else np.zeros(1, np.float32)
    return [np.full(_ints(inputs[0]), value.reshape(-1)[0], dtype=value.dtype)]


def _range(inputs, attrs, opset):
    start, limit, delta = inputs
    return [np.arange(start, limit, delta).astype(start.dtype)]


def _expand(inputs, attrs, opset):
    x, shape = inputs[0], _ints(inputs[1])
    out_shape = np.broadcast_shapes(x.shape, tuple(shape))
    return [np.broadcast_to(x, out_shape).copy()]


def _tile(inputs, attrs, opset):
    return [np.tile(inputs[0], _ints(inputs[1]))]


def _where(inputs, attrs, opset):
    condition, a, b = inputs
    return [_same_type(np.where(condition, a, b), a)]


def _identity(inputs, attrs, opset):
    return [inputs[0]]


def _dropout(inputs, attrs, opset):
    x = inputs[0]
    outputs = [x]
    if _output_count(attrs) > 1:
        outputs.append(np.ones(x.shape, dtype=bool))
    return outputs


OPS = {
    "Abs": _unary(np.abs),
    "Add": _binary(np.add),
    "And": _compare(np.logical_and),
    "BatchNormalization": _batch_norm,
    "Cast": _cast,
    "Ceil": _unary(np.ceil),
    "Clip": _clip,
    "Concat": _concat,
    "Constant": _constant,
    "ConstantOfShape": _constant_of_shape,
    "Conv": _conv,
    "Div": _div,
    "Dropout": _dropout,
    "Equal": _compare(np.equal),
    "Exp": _unary(np.exp),
    "Expand": _expand,
    "Flatten": _flatten,
    "Floor": _unary(np.floor),
    "Gather": _gather,
    "Gemm": _gemm,
    "Greater": _compare(np.greater),
    "HardSigmoid": _hard_sigmoid,
    "HardSwish": _hard_swish,
    "Identity": _identity,
    "LeakyRelu": _leaky_relu,
    "Less": _compare(np.less),
    "Log": _unary(np.log),
    "LogSoftmax": _softmax_like(log=True),
    "MatMul": _binary(np.matmul),
    "Max": _variadic(np.maximum),
    "MaxPool": _max_pool,
    "Min": _variadic(np.minimum),
    "Mul": _binary(np.multiply),
    "Neg": _unary(np.negative),
    "Not": _compare(np.logical_not),
    "Or": _compare(np.logical_or),
    "Pow": _binary(np.power),
    "Range": _range,
    "Reciprocal": _unary(np.reciprocal),
    "ReduceMax": _reduce(np.max, 18),
    "ReduceMean": _reduce(np.mean, 18),
    "ReduceMin": _reduce(np.min, 18),
    "ReduceSum": _reduce(np.sum, 13),
    "Relu": _unary(lambda x: np.maximum(x, 0)),
    "Reshape": _reshape,
    "Resize": _resize,
    "Shape": _shape,
    "Sigmoid": _unary(_sigmoid),
    "Size": _size,
    "Slice": _slice,
    "Softmax": _softmax_like(log=False),
    "Split": _split,
    "Sqrt": _unary(np.sqrt),
    "Squeeze": _squeeze,
    "Sub": _binary(np.subtract),
    "Tanh": _unary(np.tanh),
    "Tile": _tile,
    "Transpose": _transpose,
    "Unsqueeze": _unsqueeze,
    "Upsample": _upsample,
    "Where": _where,
}


def default_opset(model):
    """The model's opset of the default ONNX domain."""
    for entry in model.opset_import:
        if entry.domain in ("", "ai.onnx"):
            return int(entry.version)
    raise EvaluationError("the model imports no default-domain opset")


def unsupported_ops(model):
    """Names of the operators of ``model`` that this evaluator does not implement."""
    return sorted({_op_label(n) for n in model.graph.node
                   if n.domain not in ("", "ai.onnx") or n.op_type not in OPS})


def _op_label(node):
    return f"{node.domain}.{node.op_type}" if node.domain not in ("", "ai.onnx") else node.op_type


class Evaluator:
    """Runs the main graph of an ONNX model on numpy arrays."""

    def __init__(self, model):
        self.graph = model.graph
        self.opset = default_opset(model)
        missing = unsupported_ops(model)
        if missing:
            raise UnsupportedOpError("operator(s) not supported by the numpy evaluator: "
                                     + ", ".join(missing))
        self._initializers = {t.name: numpy_helper.to_array(t) for t in self.graph.initializer}

    def run(self, feeds, keep=(), shapes=None):
        """Evaluate the graph.

        feeds: {input name: array} for every graph input that is not an initializer.
        keep: names of intermediate tensors to return besides the graph outputs.
        shapes: if a dict, receives the shape of every tensor of the graph.
        Returns {name: array} for the graph outputs and the names in ``keep``.
        """
        wanted = [o.name for o in self.graph.output] + list(keep)
        values = dict(self._initializers)
        for graph_input in self.graph.input:
            if graph_input.name in values and graph_input.name not in feeds:
                continue
            if graph_input.name not in feeds:
                raise EvaluationError(f"no value given for input {graph_input.name!r}")
            values[graph_input.name] = np.asarray(feeds[graph_input.name])
        last_use = self._last_uses(wanted)
        if shapes is not None:
            shapes.update({name: tuple(v.shape) for name, v in values.items()})
        for step, node in enumerate(self.graph.node):
            outputs = self._run_node(node, values)
            for name, value in zip(node.output, outputs):
                if name:
                    values[name] = value
                    if shapes is not None:
                        shapes[name] = tuple(value.shape)
            for name in set(node.input):
                if last_use.get(name) == step:
                    del values[name]
        return {name: values[name] for name in wanted}

    def _last_uses(self, wanted):
        """The index of the last node reading each tensor that need not outlive it."""
        last = {}
        for step, node in enumerate(self.graph.node):
            for name in node.input:
                if name:
                    last[name] = step
        for name in wanted:
            last.pop(name, None)
        return last

    def _run_node(self, node, values):
        try:
            inputs = [values[name] if name else None for name in node.input]
        except KeyError as missing:
            raise EvaluationError(f"node {node.name!r} ({node.op_type}) reads tensor {missing} "
                                  "that no earlier node produces") from None
        while inputs and inputs[-1] is None:
            inputs.pop()
        attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        attrs["_outputs"] = list(node.output)
        try:
            outputs = OPS[node.op_type](inputs, attrs, self.opset)
        except EvaluationError as error:
            raise type(error)(f"node {node.name!r} ({node.op_type}): {error}") from None
        except (ValueError, IndexError, KeyError, TypeError) as error:
            raise EvaluationError(f"node {node.name!r} ({node.op_type}) failed: {error}") from None
        return [np.asarray(out) for out in outputs]
