#!/usr/bin/env python3
"""Writes the small instance-segmentation graph tests/perception/onnx_segmenter_test.cc decodes, in the
Ultralytics YOLOv8-seg / YOLO11-seg layout (python3-onnx's helper API).

Input `images` [1, 3, 64, 64]. Outputs:
  output0 [1, 4 + 1 + 2, 3]  three anchors: box (cx, cy, w, h, input pixels), one class score,
                             two mask coefficients; the boxes and scores are constants:
                               anchor 0: centre (16, 32), 30 x 60, score 0.9, coefficients (1, 0)
                               anchor 1: centre (48, 32), 30 x 60, score 0.8, coefficients (1, 0)
                               anchor 2: centre (32, 32), 20 x 20, score 0.05 (below conf_thresh)
  output1 [1, 2, 16, 16]     prototypes at a quarter of the input: channel 0 is 20 r - 10, r the
                             red channel averaged over 4 x 4 input pixels; channel 1 is zero.
So an instance's mask is sigmoid(20 r - 10) in its box: the red pixels of its half.

  seg_halves.onnx   the graph above
Usage: make_segmenter_test_model.py OUT_DIR
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def const(name, array):
    return numpy_helper.from_array(np.asarray(array), name)


def seg_halves():
    n = 3
    boxes = np.array([[[16, 48, 32], [32, 32, 32], [30, 30, 20], [60, 60, 20]]], np.float32)
    scores = np.array([[[0.9, 0.8, 0.05]]], np.float32)
    coeffs = np.array([[[1, 1, 1], [0, 0, 0]]], np.float32)
    nodes = [
        # A zero row [1, 1, 3] that depends on the input (OpenCV folds graphs of constants only).
        helper.make_node("Slice", ["images", "row_starts", "row_ends", "row_axes"], ["row4d"]),
        helper.make_node("Reshape", ["row4d", "row_shape"], ["row"]),
        helper.make_node("Mul", ["row", "zero"], ["zeros"]),
        helper.make_node("Add", ["zeros", "scores"], ["score_row"]),
        helper.make_node("Concat", ["boxes", "score_row", "coeffs"], ["output0"], axis=1),
        # The prototypes.
        helper.make_node("Slice", ["images", "red_starts", "red_ends", "red_axes"], ["red"]),
        helper.make_node("AveragePool", ["red"], ["pooled"], kernel_shape=[4, 4], strides=[4, 4]),
        helper.make_node("Mul", ["pooled", "twenty"], ["scaled"]),
        helper.make_node("Sub", ["scaled", "ten"], ["p0"]),
        helper.make_node("Mul", ["pooled", "zero"], ["p1"]),
        helper.make_node("Concat", ["p0", "p1"], ["output1"], axis=1),
    ]
    inits = [
        const("row_starts", np.array([0, 0, 0], np.int64)),
        const("row_ends", np.array([1, 1, n], np.int64)),
        const("row_axes", np.array([1, 2, 3], np.int64)),
        const("row_shape", np.array([1, 1, n], np.int64)),
        const("zero", np.array(0.0, np.float32)),
        const("twenty", np.array(20.0, np.float32)),
        const("ten", np.array(10.0, np.float32)),
        const("scores", scores),
        const("boxes", boxes),
        const("coeffs", coeffs),
        const("red_starts", np.array([0], np.int64)),
        const("red_ends", np.array([1], np.int64)),
        const("red_axes", np.array([1], np.int64)),
    ]
    graph = helper.make_graph(
        nodes, "silbench_seg_test",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 7, n]),
         helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, 2, 16, 16])], inits)
    m = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 12)])
    m.ir_version = 7
    onnx.checker.check_model(m)
    return m


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    os.makedirs(sys.argv[1], exist_ok=True)
    onnx.save(seg_halves(), os.path.join(sys.argv[1], "seg_halves.onnx"))


if __name__ == "__main__":
    main()
