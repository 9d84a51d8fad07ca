#!/usr/bin/env python3
"""Writes the small ONNX graphs tests/perception/onnx_detector_test.cc decodes (python3-onnx's helper API).

Each graph has the input `images` [1, 3, 64, 64] and emits boxes the test knows: anchor j's box
is centred at (j + 0.5, 32.5) with w = h = 8 input pixels; class 0's score of anchor j is the red
value of input pixel (x = j, y = 32), so the test's image says which anchors fire and where the
letterbox put the image. Class 1's scores are constants.

  v8_pixels.onnx   [1, 4 + 2, 64]   Ultralytics YOLOv8/YOLO11 layout
  v5_pixels.onnx   [1, 64, 5 + 2]   YOLOv5 layout (objectness = the pixel, class probabilities)
  bad_layout.onnx  [1, 3, 64]       no known layout
  unknown_op.onnx  an op OpenCV cannot import

Usage: make_detector_test_models.py OUT_DIR
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

N = 64  # anchors = input width


def const(name, array):
    return numpy_helper.from_array(np.asarray(array), name)


def pixel_row_nodes(out):
    """Nodes turning input row y = 32 of the red channel into `out` [1, 1, N]."""
    return [
        helper.make_node("Slice", ["images", "starts", "ends", "axes"], ["row4d"]),
        helper.make_node("Reshape", ["row4d", "row_shape"], [out]),
    ], [
        const("starts", np.array([0, 32], np.int64)),
        const("ends", np.array([1, 33], np.int64)),
        const("axes", np.array([1, 2], np.int64)),
        const("row_shape", np.array([1, 1, N], np.int64)),
    ]


def boxes():
    b = np.zeros((1, 4, N), np.float32)
    b[0, 0] = np.arange(N) + 0.5
    b[0, 1] = 32.5
    b[0, 2] = 8.0
    b[0, 3] = 8.0
    return b


def class1_scores():
    s = np.zeros((1, 1, N), np.float32)
    s[0, 0, 5] = 0.8    # kept
    s[0, 0, 6] = 0.75   # IoU 7/9 with anchor 5's box: suppressed by NMS
    s[0, 0, 21] = 0.9   # overlaps anchor 20 (class 0): another class, kept
    s[0, 0, 50] = 0.05  # below any sensible conf_thresh
    return s


def model(nodes, inits, out_shape, opset=12):
    graph = helper.make_graph(
        nodes, "silbench_test",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, out_shape)], inits)
    m = helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)])
    m.ir_version = 7
    return m


def v8():
    nodes, inits = pixel_row_nodes("cls0")
    nodes.append(helper.make_node("Concat", ["boxes", "cls0", "cls1"], ["output0"], axis=1))
    inits += [const("boxes", boxes()), const("cls1", class1_scores())]
    return model(nodes, inits, [1, 6, N])


def v5():
    nodes, inits = pixel_row_nodes("objectness")
    probs = np.zeros((1, 2, N), np.float32)
    probs[0, 0] = 0.9
    probs[0, 1] = 0.1
    nodes += [
        helper.make_node("Concat", ["boxes", "objectness", "probs"], ["rows"], axis=1),
        helper.make_node("Transpose", ["rows"], ["output0"], perm=[0, 2, 1]),
    ]
    inits += [const("boxes", boxes()), const("probs", probs)]
    return model(nodes, inits, [1, N, 7])


def bad_layout():
    nodes, inits = pixel_row_nodes("row")
    nodes.append(helper.make_node("Concat", ["row", "row", "row"], ["output0"], axis=1))
    return model(nodes, inits, [1, 3, N])


def unknown_op():
    nodes = [helper.make_node("SilbenchNoSuchOp", ["images"], ["output0"])]
    return model(nodes, [], [1, 6, N])


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for name, build, check in [("v8_pixels", v8, True), ("v5_pixels", v5, True),
                               ("bad_layout", bad_layout, True),
                               ("unknown_op", unknown_op, False)]:
        m = build()
        if check:
            onnx.checker.check_model(m)
        onnx.save(m, os.path.join(out, name + ".onnx"))
    with open(os.path.join(out, "not_onnx.onnx"), "w") as f:
        f.write("this is not an ONNX model\n")


if __name__ == "__main__":
    main()
