#!/usr/bin/python3
"""Rewrite an Ultralytics YOLOv8 / YOLO11 ONNX export so that OpenCV 4.6 DNN runs it.

Stock exports (any opset 11..17, torch 1.13, no simplifier) fail in Debian 12's
OpenCV 4.6, and this tool rewrites what makes them fail:

* shape arithmetic (Shape -> Gather -> Add/Div/Mul feeding Slice, Range /
  Expand / ConstantOfShape in dynamic exports) and Identity copies of
  weights: everything that depends only on constants and the static input
  shape is computed once and stored as initializers; Identity nodes are
  bypassed;
* Split with its sizes as a second input (opset >= 13), which OpenCV reads as
  an equal split: replaced by one Slice per output;
* element-wise Mul/Add/Sub/Div with a constant OpenCV cannot broadcast (the
  box decode's strides [1, N] against [1, 4, N]): the constant is expanded to
  the other operand's shape; per-channel constants are left alone.  A Div
  whose constant is the dividend, which OpenCV computes upside down, becomes
  Mul(C, Div(1, x)).

Then dead nodes and initializers are dropped and the result is checked with
onnx.checker.  Unless --no-check is given, the original graph is run in a numpy
reference interpreter (tools/onnx_numpy_eval.py) and the converted one in
cv2.dnn on the same input, and the largest absolute difference of every output
must be within --tol.  OUT is written only when all of that succeeds.

The numpy interpreter also supplies every tensor's static shape and the folded
values, so a graph with an operator it does not implement is refused.

Exit status: 0 success, 1 the OpenCV check failed, 2 the input could not be
converted (missing or invalid file, non-static input, unsupported operator).
"""

import argparse
import os
import re
import sys
import tempfile
import warnings

import numpy as np
import onnx
from google.protobuf.message import DecodeError
from onnx import helper, numpy_helper
from onnx.external_data_helper import load_external_data_for_model

sys.dont_write_bytecode = True  # no __pycache__ next to the sources
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from onnx_numpy_eval import EvaluationError, Evaluator, default_opset  # noqa: E402

ELEMENTWISE = ("Add", "Sub", "Mul", "Div")


class ToolError(Exception):
    """The input cannot be converted; the message is the reason."""


class Summary:
    """What a conversion did, for the report."""

    def __init__(self, nodes_before):
        self.nodes_before = nodes_before
        self.nodes_after = 0
        self.identities = 0
        self.folded_constants = 0
        self.folded_computed = 0
        self.splits = []
        self.expanded = []
        self.reciprocals = []

    def lines(self):
        """The rewrite part of the report."""
        out = [f"nodes: {self.nodes_before} -> {self.nodes_after} (folded"
               f" {self.folded_constants} Constant and {self.folded_computed} computed from"
               f" constants/static shapes; bypassed {self.identities} Identity)"]
        if self.splits:
            out.append(f"Split -> Slice: {len(self.splits)} ({', '.join(self.splits)})")
        for node, before, after in self.expanded:
            out.append(f"expanded constant of {node}: {list(before)} -> {list(after)}")
        for node in self.reciprocals:
            out.append(f"constant dividend: {node} -> Mul(C, Div(1, x))")
        if not (self.splits or self.expanded or self.reciprocals):
            out.append("no Split or broadcast rewrite needed")
        return out


# --- loading -------------------------------------------------------------

def load_model(path):
    """Load and validate an ONNX file; ToolError if it is not one."""
    if not os.path.exists(path):
        raise ToolError("no such file")
    if not os.path.isfile(path):
        raise ToolError("not a regular file")
    try:
        with open(path, "rb") as stream:
            data = stream.read()
    except OSError as error:
        raise ToolError(f"cannot read it ({error.strerror})") from None
    model = onnx.ModelProto()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # protobuf only warns about some garbage
        try:
            model.ParseFromString(data)
        except (DecodeError, ValueError) as error:
            raise ToolError(f"not an ONNX model (protobuf: {error})") from None
    if caught:
        raise ToolError(f"not an ONNX model (protobuf: {caught[0].message})")
    if not model.graph.node or not model.graph.output or not model.opset_import:
        raise ToolError("not an ONNX model (no graph)")
    try:
        load_external_data_for_model(model, os.path.dirname(os.path.abspath(path)))
    except OSError as error:
        raise ToolError(f"cannot read its external data ({error})") from None
    try:
        onnx.checker.check_model(model)
    except onnx.checker.ValidationError as error:
        raise ToolError(f"not a valid ONNX model: {_first_line(str(error))}") from None
    return model


def _first_line(text):
    return next((line.strip() for line in text.splitlines() if line.strip()), text)


def real_inputs(graph):
    """The graph inputs that are not initializers."""
    initializers = {t.name for t in graph.initializer}
    return [i for i in graph.input if i.name not in initializers]


def parse_input_size(text):
    """'320' or 'HxW' -> (h, w)."""
    match = re.fullmatch(r"(\d+)(?:[xX](\d+))?", text)
    if not match:
        raise argparse.ArgumentTypeError(f"{text!r} is not SIZE or HEIGHTxWIDTH")
    h = int(match.group(1))
    w = int(match.group(2) or h)
    if h <= 0 or w <= 0:
        raise argparse.ArgumentTypeError("sizes must be positive")
    return h, w


def static_input_shapes(model, input_size=None):
    """{input name: shape}; fills unknown dims from input_size (H, W) and sets them in the graph.

    An unknown dimension of a 4-D (N, C, H, W) input is taken from input_size
    for H and W and is 1 for N; anything else unknown is a ToolError.
    """
    shapes = {}
    for graph_input in real_inputs(model.graph):
        tensor_type = graph_input.type.tensor_type
        if not tensor_type.HasField("shape"):
            raise ToolError(f"input {graph_input.name!r} has no shape; export with a static shape")
        dims = tensor_type.shape.dim
        shape = []
        for axis, dim in enumerate(dims):
            if dim.HasField("dim_value") and dim.dim_value > 0:
                shape.append(dim.dim_value)
                continue
            if input_size is None or len(dims) != 4 or axis == 1:
                text = [d.dim_value if d.HasField("dim_value") else (d.dim_param or "?")
                        for d in dims]
                hint = " or pass --input-size SIZE|HxW" if len(dims) == 4 and axis != 1 else ""
                raise ToolError(f"input {graph_input.name!r} has a non-static shape {text}: export"
                                f" it with a static shape (Ultralytics: dynamic=False){hint}")
            shape.append(1 if axis == 0 else input_size[axis - 2])
            dim.Clear()
            dim.dim_value = shape[-1]
        if input_size is not None and len(shape) == 4 and tuple(shape[2:]) != tuple(input_size):
            raise ToolError(f"input {graph_input.name!r} is static {shape},"
                            " which --input-size contradicts")
        shapes[graph_input.name] = tuple(shape)
    return shapes


def make_feeds(model, shapes, seed, input_file=None):
    """The check input: input_file (a .npy) for a single-input graph, else uniform [0, 1) noise."""
    feeds = {}
    rng = np.random.default_rng(seed)
    for graph_input in real_inputs(model.graph):
        elem_type = graph_input.type.tensor_type.elem_type
        dtype = np.dtype(onnx.mapping.TENSOR_TYPE_TO_NP_TYPE[elem_type])
        shape = shapes[graph_input.name]
        if input_file is None:
            feeds[graph_input.name] = rng.random(shape).astype(dtype)
            continue
        if len(shapes) != 1:
            raise ToolError("--input needs a graph with a single input")
        try:
            value = np.load(input_file)
        except (OSError, ValueError) as error:
            raise ToolError(f"cannot read --input {input_file}: {error}") from None
        if tuple(value.shape) != shape:
            raise ToolError(f"--input {input_file} has shape {list(value.shape)},"
                            f" the graph wants {list(shape)}")
        feeds[graph_input.name] = value.astype(dtype)
    return feeds


# --- the rewrite ---------------------------------------------------------

class _Names:
    """Fresh tensor and node names that clash with none of the graph's."""

    def __init__(self, graph):
        self.taken = {t.name for t in graph.initializer} | {i.name for i in graph.input}
        for node in graph.node:
            self.taken.update(node.output)
            self.taken.add(node.name)

    def fresh(self, base):
        name, count = base, 1
        while name in self.taken:
            name, count = f"{base}_{count}", count + 1
        self.taken.add(name)
        return name


def convert(model, feeds):
    """Rewrite ``model`` for OpenCV 4.6.

    feeds: a value for every graph input (its static shape matters, and it is
    the input of the reference run).  Returns (converted model, reference
    outputs of the original graph on feeds, Summary).
    """
    graph = model.graph
    summary = Summary(len(graph.node))
    output_names = [o.name for o in graph.output]
    nodes = _bypass_identities(graph, set(output_names), summary)
    constant, folded = _constant_tensors(graph, nodes)
    for name in output_names:
        if name in constant:
            raise ToolError(f"output {name!r} does not depend on the input")
    kept = [n for n in nodes if id(n) not in folded]
    summary.folded_constants = sum(n.op_type == "Constant" for n in nodes if id(n) in folded)
    summary.folded_computed = len(nodes) - len(kept) - summary.folded_constants
    frontier = sorted({name for node in kept for name in node.input if name in constant})

    shapes = {}
    try:
        values = Evaluator(model).run(feeds, keep=frontier, shapes=shapes)
    except EvaluationError as error:
        raise ToolError(str(error)) from None
    reference = {name: values[name] for name in output_names}
    originals = {t.name: t for t in graph.initializer}
    constants = {name: values[name] for name in frontier}

    names = _Names(graph)
    opset = default_opset(model)
    rewritten = []
    for node in kept:
        rewritten.extend(_rewrite_node(node, constants, shapes, names, opset, summary))

    new = onnx.ModelProto()
    new.CopyFrom(model)
    del new.graph.node[:]
    del new.graph.initializer[:]
    del new.graph.value_info[:]
    live_nodes, live = _live(rewritten, output_names)
    new.graph.node.extend(live_nodes)
    order = [t.name for t in graph.initializer]
    order += [name for name in constants if name not in originals]
    for name in order:
        if name in live and name in constants:
            tensor = originals.get(name)
            new.graph.initializer.append(tensor if tensor is not None
                                         else numpy_helper.from_array(constants[name], name))
    inputs = real_inputs(model.graph)
    del new.graph.input[:]
    new.graph.input.extend(inputs)
    for graph_output in new.graph.output:
        _set_static_shape(graph_output, shapes[graph_output.name])
    summary.nodes_after = len(new.graph.node)
    try:
        onnx.checker.check_model(new)
    except onnx.checker.ValidationError as error:
        raise ToolError("the rewritten graph is not valid ONNX:"
                        f" {_first_line(str(error))}") from None
    return new, reference, summary


def _bypass_identities(graph, keep, summary):
    """Copies of the nodes with every Identity whose output is not in ``keep`` bypassed."""
    alias = {}
    nodes = []
    for node in graph.node:
        copy = onnx.NodeProto()
        copy.CopyFrom(node)
        for i, name in enumerate(copy.input):
            copy.input[i] = alias.get(name, name)
        if copy.op_type == "Identity" and copy.output[0] not in keep:
            alias[copy.output[0]] = copy.input[0]
            summary.identities += 1
            continue
        nodes.append(copy)
    return nodes


def _constant_tensors(graph, nodes):
    """Tensors that need no input values (only shapes), and the ids of the nodes computing them."""
    constant = {t.name for t in graph.initializer}
    folded = set()
    for node in nodes:
        inputs = [name for name in node.input if name]
        if node.op_type in ("Shape", "Size") or all(name in constant for name in inputs):
            folded.add(id(node))
            constant.update(name for name in node.output if name)
    return constant, folded


def _rewrite_node(node, constants, shapes, names, opset, summary):
    """The node, or the nodes replacing it, in OpenCV-safe form."""
    sizes_input = node.input[1] if len(node.input) > 1 else ""
    if node.op_type == "Split" and opset >= 13 and sizes_input in constants:
        return _split_to_slices(node, constants, shapes, names, summary)
    if node.op_type in ELEMENTWISE and len(node.input) == 2:
        const = [name in constants for name in node.input]
        if const.count(True) == 1:
            return _fix_broadcast(node, const.index(True), constants, shapes, names, summary)
    return [node]


def _split_to_slices(node, constants, shapes, names, summary):
    axis = _attribute(node, "axis", 0) % len(shapes[node.input[0]])
    sizes = [int(s) for s in constants[node.input[1]].reshape(-1)]
    base = node.name or node.output[0]
    axes_name = names.fresh(f"{base}/axes")
    constants[axes_name] = np.array([axis], np.int64)
    slices = []
    start = 0
    for output, size in zip(node.output, sizes):
        starts, ends = names.fresh(f"{output}/starts"), names.fresh(f"{output}/ends")
        constants[starts] = np.array([start], np.int64)
        constants[ends] = np.array([start + size], np.int64)
        slices.append(helper.make_node("Slice", [node.input[0], starts, ends, axes_name], [output],
                                       name=names.fresh(f"{base}/Slice")))
        start += size
    summary.splits.append(base)
    return slices


def _fix_broadcast(node, const_index, constants, shapes, names, summary):
    """Mul/Add/Sub/Div of a variable and a constant, the constant in a form OpenCV handles."""
    const_name = node.input[const_index]
    value = constants[const_name]
    var_shape = tuple(shapes[node.input[1 - const_index]])
    if value.size == 1:
        return [node]
    out_nodes = []
    if node.op_type == "Div" and const_index == 0:
        # OpenCV 4.6 computes x / C for C / x with a non-scalar C.
        base = node.name or node.output[0]
        one = names.fresh(f"{base}/one")
        constants[one] = np.ones((), value.dtype)
        inverse = names.fresh(f"{base}/reciprocal")
        out_nodes.append(helper.make_node("Div", [one, node.input[1]], [inverse],
                                          name=names.fresh(f"{base}/Reciprocal")))
        node.op_type = "Mul"
        node.input[1] = inverse
        summary.reciprocals.append(base)
    if not _opencv_broadcasts(value.shape, var_shape):
        if np.broadcast_shapes(value.shape, var_shape) == var_shape:
            expanded = names.fresh(f"{const_name}/expanded")
            constants[expanded] = np.ascontiguousarray(np.broadcast_to(value, var_shape))
            node.input[const_index] = expanded
            summary.expanded.append((node.name or node.output[0], value.shape, var_shape))
    out_nodes.append(node)
    return out_nodes


def _opencv_broadcasts(const_shape, var_shape):
    """Whether OpenCV 4.6 gets a constant of const_shape against a variable of var_shape right.

    It applies a non-scalar constant from axis 1 of the variable on, so it must
    be [1, d1, ..., dk, 1, ..., 1] (right-aligned to the variable's rank), with
    d1..dk the variable's own sizes: a per-channel [1, C, 1, 1] is fine,
    [1, N] against [1, 4, N] is not.
    """
    if len(const_shape) > len(var_shape):
        return False
    aligned = (1,) * (len(var_shape) - len(const_shape)) + tuple(const_shape)
    if aligned[0] != 1:
        return False
    k = len(aligned)
    while k > 1 and aligned[k - 1] == 1:
        k -= 1
    return aligned[1:k] == tuple(var_shape[1:k])


def _attribute(node, name, default):
    for attribute in node.attribute:
        if attribute.name == name:
            return helper.get_attribute_value(attribute)
    return default


def _live(nodes, output_names):
    """The nodes the outputs depend on, in order, and every tensor name they read or write."""
    needed = set(output_names)
    live = []
    for node in reversed(nodes):
        if needed.intersection(node.output):
            live.append(node)
            needed.update(name for name in node.input if name)
    live.reverse()
    tensors = set(needed)
    for node in live:
        tensors.update(node.output)
    return live, tensors


def _set_static_shape(value_info, shape):
    dims = value_info.type.tensor_type.shape.dim
    if len(dims) == len(shape) and all(d.HasField("dim_value") for d in dims):
        return
    del dims[:]
    for size in shape:
        dims.add().dim_value = size


# --- the OpenCV check ----------------------------------------------------

class OpenCVError(Exception):
    """OpenCV could not load or run a graph; the message is one line."""


def _opencv():
    """cv2, imported on first use (it is slow to import), with its log lines off stderr."""
    import cv2
    cv2.setLogLevel(0)  # a cv2.error carries the reason
    cv2.setNumThreads(1)
    return cv2


def opencv_forward(path, feeds, output_names):
    """Outputs of cv2.dnn on ``path``, in output_names order."""
    cv2 = _opencv()
    try:
        net = cv2.dnn.readNetFromONNX(path)
    except cv2.error as error:
        raise OpenCVError(f"load failed: {opencv_reason(error)}") from None
    try:
        for name, value in feeds.items():
            net.setInput(value, name)
        return [np.asarray(out) for out in net.forward(output_names)]
    except cv2.error as error:
        raise OpenCVError(f"forward failed: {opencv_reason(error)}") from None


def opencv_reason(error):
    """A cv2.error as one line: 'Node [...] parse error: file.cpp:N: (-215:...) ...'."""
    text = re.sub(r"OpenCV\([^)]*\) ", "", str(error))
    text = re.sub(r"\S*/([\w.]+:\d+): error: ", r"\1: ", text)
    lines = [line.lstrip("> ").strip() for line in text.splitlines()]
    lines = [line for line in lines if line]
    if len(lines) > 1 and "in function 'handleNode'" in lines[0]:
        lines = lines[1:]
    return " ".join(lines)


def compare(reference, outputs, names):
    """[(name, shape, max abs diff)]; shapes must agree up to unit dimensions."""
    rows = []
    for name, out in zip(names, outputs):
        ref = reference[name]
        if [d for d in out.shape if d != 1] != [d for d in ref.shape if d != 1]:
            raise OpenCVError(f"output {name!r} has shape {list(out.shape)},"
                              f" expected {list(ref.shape)}")
        diff = np.abs(out.reshape(ref.shape).astype(np.float64) - ref)
        rows.append((name, ref.shape, float(diff.max()) if diff.size else 0.0))
    return rows


# --- command line --------------------------------------------------------

def build_parser():
    parser = argparse.ArgumentParser(
        prog="onnx_for_opencv.py",
        description="Rewrite an Ultralytics YOLOv8/YOLO11 ONNX export (opset 11..17) into a "
                    "graph Debian 12's OpenCV 4.6 DNN can load and run with the same outputs: "
                    "fold shape arithmetic into constants, replace Split-with-sizes by Slices, "
                    "expand constants OpenCV cannot broadcast. Then check it: the original graph "
                    "in a numpy reference interpreter against the converted one in cv2.dnn.",
        epilog="Exit status: 0 converted (and checked), 1 the OpenCV check failed, 2 the input "
               "cannot be converted. OUT is written only on success.")
    parser.add_argument("input", metavar="IN.onnx", help="the ONNX export to convert")
    parser.add_argument("output", metavar="OUT.onnx", help="where to write the converted graph")
    parser.add_argument("--check", action=argparse.BooleanOptionalAction, default=True,
                        help="compare the converted graph in cv2.dnn with the original in the "
                             "numpy reference interpreter (default: on)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the uniform [0, 1) check input (default: 0)")
    parser.add_argument("--input", dest="input_file", metavar="X.npy",
                        help="check on this array instead of random input (single-input graphs)")
    parser.add_argument("--tol", type=float, default=1e-3,
                        help="largest allowed absolute difference of any output (default: 1e-3)")
    parser.add_argument("--input-size", type=parse_input_size, metavar="SIZE|HxW",
                        help="fix the unknown height/width (and batch 1) of a dynamic export")
    return parser


def run(args):
    """Convert and check as the command line asks; returns the exit status."""
    model = load_model(args.input)
    shapes = static_input_shapes(model, args.input_size)
    feeds = make_feeds(model, shapes, args.seed, args.input_file)
    inputs = ", ".join(f"{name} {list(shape)}" for name, shape in shapes.items())
    print(f"{args.input}: opset {default_opset(model)}, input {inputs}")
    converted, reference, summary = convert(model, feeds)
    for line in summary.lines():
        print(f"  {line}")

    out_dir = os.path.dirname(os.path.abspath(args.output))
    try:
        handle, temp = tempfile.mkstemp(prefix=".onnx_for_opencv.", suffix=".onnx", dir=out_dir)
        os.close(handle)
    except OSError as error:
        raise ToolError(f"cannot write to {out_dir}: {error.strerror}") from None
    try:
        onnx.save(converted, temp)
        status = _check(args, feeds, reference, temp) if args.check else 0
        if status == 0:
            os.replace(temp, args.output)
            print(f"  wrote {args.output}")
        return status
    finally:
        if os.path.exists(temp):
            os.remove(temp)


def _check(args, feeds, reference, converted_path):
    names = list(reference)
    try:
        rows = compare(reference, opencv_forward(args.input, feeds, names), names)
        worst = max(diff for _, _, diff in rows)
        print(f"  original in OpenCV: loads and runs (max abs diff {worst:.3g})")
    except OpenCVError as error:
        print(f"  original in OpenCV: {error}")
    try:
        rows = compare(reference, opencv_forward(converted_path, feeds, names), names)
    except OpenCVError as error:
        print(f"  converted in OpenCV: {error}")
        print(f"{args.input}: OpenCV cannot run the converted graph: {error}", file=sys.stderr)
        return 1
    print("  converted in OpenCV: load + forward OK")
    failed = False
    for name, shape, diff in rows:
        ok = diff <= args.tol  # False for NaN too
        failed |= not ok
        print(f"  {name} {list(shape)}: max abs diff vs numpy reference {diff:.3g}"
              f" ({'ok' if ok else 'FAILED'}, tol {args.tol:g})")
    if failed:
        print(f"{args.input}: converted graph differs from the original by more than {args.tol:g};"
              " OUT not written (rerun with --no-check to write it anyway)", file=sys.stderr)
        return 1
    return 0


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except ToolError as error:
        print(f"{args.input}: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
