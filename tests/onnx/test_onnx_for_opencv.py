#!/usr/bin/python3
"""Test of tools/onnx_for_opencv.py (and of tools/onnx_numpy_eval.py, its reference).

    test_onnx_for_opencv.py [--work DIR] [--real-models DIR]

Parts:
1. torch heads: make_yolo_heads.TinyYolo exported by torch at every opset
   11..17, statically and with dynamic height/width (converted with
   --input-size at another size than the export's).  OpenCV's verdict on the
   original is reported, the tool must convert it, and the converted graph in
   cv2.dnn must match torch's own output and the numpy evaluator's within
   1e-4; the evaluator must match torch too, also on a graph of the other
   operators it implements.
2. synthetic broadcasts: a constant dividend, a trailing [W] constant (both
   wrong in OpenCV 4.6 as exported) and a per-channel constant, which must
   stay per-channel.
3. real models, if --real-models DIR is given and exists: the Ultralytics
   exports described in that folder's README; the trained one must match
   PyTorch's reference output within 1e-3, the others the evaluator.
4. bad input: a text file named .onnx, a missing file, a truncated ONNX, a
   dynamic input without --input-size, an operator the evaluator lacks: exit
   2, one line on stderr naming the file, OUT not created.
5. check options: a check that fails (--tol 1e-12) exits 1 and writes no
   OUT; --no-check writes OUT without running OpenCV.

Exit status 0 pass, 1 fail, 77 skipped (neither the torch parts nor the real
models could run: torch missing and no real-model folder).
"""

import argparse
import contextlib
import io
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(HERE, "..", "..", "tools")
TOOL = os.path.join(TOOLS, "onnx_for_opencv.py")
sys.dont_write_bytecode = True  # no __pycache__ next to the sources
sys.path.insert(0, TOOLS)
sys.path.insert(0, HERE)

import cv2  # noqa: E402
import onnx_for_opencv  # noqa: E402
from onnx_numpy_eval import Evaluator  # noqa: E402

HEAD_TOL = 1e-4
REAL_TOL = 1e-3
REAL_MODELS = ("yolov8-tiny-tube_op12.onnx", "yolo11-tiny_random_op12.onnx",
               "yolov8-tiny_random_op17.onnx")
TRAINED = "yolov8-tiny-tube_op12.onnx"


class Results:
    """Collects failures; every check prints one line."""

    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        print(f"  {'ok  ' if ok else 'FAIL'} {what}")
        if not ok:
            self.failures.append(what)
        return ok


def run_tool(*args):
    """The tool as a user runs it; returns (exit status, stdout, stderr)."""
    proc = subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True,
                          timeout=120)
    return proc.returncode, proc.stdout, proc.stderr


def run_tool_in_process(*args):
    """onnx_for_opencv.main in this process (no interpreter start-up); same result as run_tool."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = onnx_for_opencv.main(list(args))
    return status, out.getvalue(), err.getvalue()


def opencv_forward(path, x):
    """(output, None) from cv2.dnn, or (None, one-line reason)."""
    try:
        net = cv2.dnn.readNetFromONNX(path)
        net.setInput(x)
        return net.forward(), None
    except cv2.error as error:
        return None, onnx_for_opencv.opencv_reason(error)


def max_diff(a, b):
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return float(np.max(np.abs(a - b))) if a.shape == b.shape else float("inf")


def evaluate(path, x):
    """The numpy evaluator's outputs of a single-input graph."""
    model = onnx.load(path)
    values = Evaluator(model).run({model.graph.input[0].name: x})
    return [values[o.name] for o in model.graph.output]


def convert_and_compare(results, label, path, work, x, expected, tol, extra=(), reference=None,
                        tool=run_tool):
    """Convert ``path`` into ``work`` with the tool; compare its OpenCV output with ``expected``.

    reference: the numpy evaluator's output of the original (computed if None).
    Returns a line for the summary table.
    """
    original, reason = opencv_forward(path, x)
    if original is None:
        note = f"original fails in OpenCV: {reason}"
    else:
        note = f"original RUNS in OpenCV (max abs diff {max_diff(original, expected):.2g})"
    stem = os.path.join(work, os.path.basename(path)[:-len(".onnx")])
    out, x_path = f"{stem}.opencv.onnx", f"{stem}.input.npy"
    np.save(x_path, x)
    status, stdout, stderr = tool(path, out, "--input", x_path, *extra)
    print("    " + stdout.strip().replace("\n", "\n    "))
    converted_ok = status == 0 and os.path.exists(out)
    if not results.check(converted_ok, f"{label}: tool exit {status} {stderr.strip()}"):
        return f"{label}: conversion FAILED; {note}"
    converted, reason = opencv_forward(out, x)
    if not results.check(converted is not None,
                         f"{label}: OpenCV runs the converted graph {reason or ''}"):
        return f"{label}: converted graph FAILED in OpenCV; {note}"
    if reference is None:
        reference = evaluate(path, x)[0]
    d_expected = max_diff(converted, expected)
    d_reference = max_diff(converted, reference)
    results.check(d_expected <= tol, f"{label}: OpenCV vs expected {d_expected:.3g} <= {tol:g}")
    results.check(d_reference <= tol,
                  f"{label}: OpenCV vs numpy evaluator {d_reference:.3g} <= {tol:g}")
    return (f"{label}: converted in OpenCV vs expected {d_expected:.2g},"
            f" vs evaluator {d_reference:.2g}; {note}")


def test_heads(results, work, table):
    try:
        import torch
        import make_yolo_heads
    except ImportError as error:
        print(f"torch heads: skipped (cannot import torch: {error})")
        return False
    torch.set_num_threads(1)
    print("torch heads, opsets 11..17")
    model = make_yolo_heads.build()
    rng = np.random.default_rng(1)
    inputs = {"static": rng.random((1, 3, 64, 64), dtype=np.float32),
              "dynamic": rng.random((1, 3, 64, 96), dtype=np.float32)}
    with torch.no_grad():
        expected = {kind: model(torch.from_numpy(x)).numpy() for kind, x in inputs.items()}
    for opset in make_yolo_heads.OPSETS:
        for kind, x in inputs.items():
            path = os.path.join(work, f"tiny_yolo_{kind}_op{opset}.onnx")
            make_yolo_heads.export(model, path, opset, 64, dynamic=kind == "dynamic")
            label = f"opset {opset} {kind}"
            reference = evaluate(path, x)[0]
            d_eval = max_diff(reference, expected[kind])
            results.check(d_eval <= HEAD_TOL, f"{label}: numpy evaluator vs torch {d_eval:.3g}")
            extra = ("--input-size", "64x96") if kind == "dynamic" else ()
            table.append(convert_and_compare(results, label, path, work, x, expected[kind],
                                             HEAD_TOL, extra, reference, run_tool_in_process))
    test_evaluator_ops(results, work, torch)
    return True


def test_evaluator_ops(results, work, torch):
    """The evaluator against torch on operators the YOLO graphs do not use."""
    nn, functional = torch.nn, torch.nn.functional

    class Mixed(nn.Module):
        def __init__(self):
            super().__init__()
            self.conv = nn.Conv2d(3, 6, 3, 2, 1, groups=3)
            self.dilated = nn.Conv2d(6, 4, (3, 2), 1, (0, 1), dilation=(2, 1))
            self.fc = nn.Linear(12, 5)

        def forward(self, x):
            y = functional.max_pool2d(self.conv(x), 3, 2, 0, ceil_mode=True)
            y = (functional.leaky_relu(y, 0.1) + functional.hardswish(y)
                 + torch.clamp(y, -0.2, 0.3) + y.pow(2).mean(dim=(2, 3), keepdim=True).sqrt())
            y = self.dilated(functional.interpolate(y, size=(7, 9), mode="nearest"))
            y = torch.where(y > 0.1, y, y * 0.5)
            g = self.fc(torch.flatten(y[:, :, :1, :3], 1))
            scores = g.unsqueeze(1).squeeze(1).softmax(-1) + torch.tanh(g) + torch.exp(-g.abs())
            return scores, y.sum(dim=1), torch.sigmoid(y).max(dim=2, keepdim=True)[0]

    torch.manual_seed(0)
    model = Mixed().eval()
    x = torch.rand(1, 3, 17, 19)
    with torch.no_grad():
        expected = [t.numpy() for t in model(x)]
    for opset in (11, 17):
        path = os.path.join(work, f"mixed_ops_op{opset}.onnx")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            torch.onnx.export(model, x, path, opset_version=opset, input_names=["x"])
        diff = max(max_diff(a, b) for a, b in zip(evaluate(path, x.numpy()), expected))
        results.check(diff <= 1e-5,
                      f"numpy evaluator vs torch on other operators, opset {opset}: {diff:.3g}")


def _synthetic_model(path):
    """x [1,4,5,6] -> Sigmoid -> Div(C, .) -> Mul(., W[6]) -> Add(., P[1,4,1,1]) -> y; and y(x)."""
    rng = np.random.default_rng(2)
    dividend = (rng.random((1, 4, 5, 6)) + 0.5).astype(np.float32)
    row = (rng.random(6) + 0.5).astype(np.float32)
    channel = rng.random((1, 4, 1, 1)).astype(np.float32)
    nodes = [helper.make_node("Sigmoid", ["x"], ["s"], name="sigmoid"),
             helper.make_node("Div", ["dividend", "s"], ["q"], name="div"),
             helper.make_node("Mul", ["q", "row"], ["m"], name="mul"),
             helper.make_node("Add", ["m", "channel"], ["y"], name="add")]
    graph = helper.make_graph(
        nodes, "broadcasts", [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 4, 5, 6])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 4, 5, 6])],
        [numpy_helper.from_array(dividend, "dividend"), numpy_helper.from_array(row, "row"),
         numpy_helper.from_array(channel, "channel")])
    onnx.save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)]), path)
    return lambda x: dividend / (1 / (1 + np.exp(-x))) * row + channel


def test_synthetic(results, work):
    print("synthetic broadcasts")
    path = os.path.join(work, "broadcasts.onnx")
    expected = _synthetic_model(path)
    x = np.random.default_rng(3).random((1, 4, 5, 6), dtype=np.float32)
    convert_and_compare(results, "broadcasts", path, work, x, expected(x), 1e-5)  # a subprocess
    converted = os.path.join(work, "broadcasts.opencv.onnx")
    if os.path.exists(converted):
        shapes = {t.name: list(t.dims) for t in onnx.load(converted).graph.initializer}
        results.check(shapes.get("channel") == [1, 4, 1, 1],
                      f"per-channel constant kept: {shapes}")


def test_real(results, folder, work, table):
    if folder is None:
        print("real models: no --real-models DIR given, skipped")
        return False
    if not os.path.isdir(folder):
        print(f"real models: {folder} does not exist, skipped")
        return False
    print(f"real models in {folder}")
    x = np.load(os.path.join(folder, "ref_input_1x3x320x320.npy"))
    for name in REAL_MODELS:
        path = os.path.join(folder, name)
        if name == TRAINED:
            expected = np.load(os.path.join(folder, "yolov8-tiny-tube_ref_output.npy"))
            label = f"{name} vs PyTorch reference"
        else:
            expected = evaluate(path, x)[0]
            label = f"{name} vs numpy evaluator"
        table.append(convert_and_compare(results, label, path, work, x, expected, REAL_TOL,
                                         tool=run_tool_in_process))
    return True


def test_bad_input(results, work):
    print("bad input")
    text = os.path.join(work, "not_a_model.onnx")
    with open(text, "w") as stream:
        stream.write("this is a text file, not an ONNX model\n" * 20)
    valid = os.path.join(work, "relu.onnx")
    _single_op_model(valid, "Relu", [1, 3, 8, 8])
    truncated = os.path.join(work, "truncated.onnx")
    with open(valid, "rb") as src, open(truncated, "wb") as dst:
        data = src.read()
        dst.write(data[:len(data) // 2])
    dynamic = os.path.join(work, "dynamic.onnx")
    _single_op_model(dynamic, "Relu", ["batch", 3, "h", "w"])
    unknown = os.path.join(work, "unknown_op.onnx")
    _single_op_model(unknown, "Hardmax", [1, 3, 8, 8])
    cases = [("text file", text, "not an ONNX model"),
             ("missing file", os.path.join(work, "missing.onnx"), "no such file"),
             ("truncated ONNX", truncated, "ONNX model"),
             ("dynamic input", dynamic, "--input-size"),
             ("unknown operator", unknown, "Hardmax")]
    for label, path, needle in cases:
        out = os.path.join(work, f"out_{label.replace(' ', '_')}.onnx")
        status, _, stderr = run_tool(path, out)
        lines = stderr.strip().splitlines()
        message = lines[0] if lines else ""
        ok = (status == 2 and len(lines) == 1 and path in message and needle in message
              and not os.path.exists(out) and not _temp_files(work))
        results.check(ok, f"{label}: exit {status}, stderr {message!r}")
    status, stdout, _ = run_tool("--help")
    results.check(status == 0 and "--input-size" in stdout, "--help")


def test_check_options(results, work):
    """A failed check writes nothing (exit 1); --no-check writes without running OpenCV."""
    print("check options")
    path = os.path.join(work, "broadcasts.onnx")
    out = os.path.join(work, "tight_tolerance.onnx")
    status, _, stderr = run_tool_in_process(path, out, "--tol", "1e-12")
    results.check(status == 1 and not os.path.exists(out) and "OUT not written" in stderr,
                  f"--tol 1e-12: exit {status}, OUT not written")
    out = os.path.join(work, "unchecked.onnx")
    status, stdout, _ = run_tool_in_process(path, out, "--no-check")
    results.check(status == 0 and os.path.exists(out) and "OpenCV" not in stdout,
                  f"--no-check: exit {status}, OUT written, OpenCV not run")


def _single_op_model(path, op, shape):
    dims = [d if isinstance(d, int) else None for d in shape]
    graph = helper.make_graph(
        [helper.make_node(op, ["x"], ["y"], name=op.lower())], "one_op",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, shape)],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, dims)])
    onnx.save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)]), path)


def _temp_files(folder):
    return [name for name in os.listdir(folder) if name.startswith(".onnx_for_opencv.")]


def main():
    parser = argparse.ArgumentParser(description="Test of tools/onnx_for_opencv.py.")
    parser.add_argument("--work", help="folder for the test's files (default: a temporary one)")
    parser.add_argument("--real-models", metavar="DIR",
                        help="folder with the real Ultralytics exports")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    cv2.setLogLevel(0)
    start = time.time()
    results = Results()
    table = []
    with contextlib.ExitStack() as stack:
        work = args.work or stack.enter_context(tempfile.TemporaryDirectory())
        os.makedirs(work, exist_ok=True)
        ran_torch = test_heads(results, work, table)
        test_synthetic(results, work)
        ran_real = test_real(results, args.real_models, work, table)
        test_bad_input(results, work)
        test_check_options(results, work)
    print("\nsummary")
    for line in table:
        print(f"  {line}")
    print(f"{len(results.failures)} failure(s) in {time.time() - start:.1f} s")
    for failure in results.failures:
        print(f"  FAILED: {failure}")
    if results.failures:
        return 1
    return 0 if ran_torch or ran_real else 77


if __name__ == "__main__":
    sys.exit(main())
