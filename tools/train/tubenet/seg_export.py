"""ONNX export of the segmenter for OpenCV 4.6, the cv2.dnn-vs-PyTorch check and timing.

Same rules as export.py (opset 12, BN folded by constant folding, ALLOWED_OPS only), two
outputs: 'output0' [1, 4 + nc + M, N] and 'output1' [1, M, S/4, S/4].
"""
import time

import cv2
import numpy as np
import torch

from .export import ALLOWED_OPS, _drop_identity_aliases
from .preprocess import dnn_input, to_tensor

OUTPUTS = ['output0', 'output1']


def export_seg_onnx(model, imgsz, path, names):
    """Exports (opset 12), checks the op set and output shapes; returns the sorted op types."""
    import onnx
    model = model.eval()
    dummy = torch.zeros(1, 3, imgsz, imgsz)
    torch.onnx.export(model, dummy, str(path), opset_version=12, input_names=['images'],
                      output_names=OUTPUTS, do_constant_folding=True)
    m = onnx.load(str(path))
    _drop_identity_aliases(m)
    onnx.checker.check_model(m)
    ops = sorted({n.op_type for n in m.graph.node})
    bad = [o for o in ops if o not in ALLOWED_OPS]
    if bad:
        raise RuntimeError(f'ONNX graph has ops outside the OpenCV-4.6-safe set: {bad}')
    m.producer_name = 'silbench-tools-train'
    m.doc_string = (
        'SILBench instance segmenter (TubeSegNet). input images [1,3,%d,%d] RGB/255 letterboxed '
        '(grey 114, centred); output0 [1,4+nc+M,N]: cx,cy,w,h (input px), nc sigmoid scores, '
        'M mask coefficients; output1 [1,M,%d,%d] prototypes; mask = sigmoid(coef.protos) '
        'bilinear, cut to the box, >= 0.5; no NMS. classes: %s'
        % (imgsz, imgsz, imgsz // 4, imgsz // 4, ', '.join(names[k] for k in sorted(names))))
    onnx.save(m, str(path))
    return ops


def _forward_cv2(net, blob):
    net.setInput(blob, 'images')
    return net.forward(OUTPUTS)


def check_seg_onnx_cv2(model, onnx_path, img_path, imgsz):
    """Loads the ONNX in cv2.dnn, runs a real image, compares both outputs with PyTorch."""
    net = cv2.dnn.readNetFromONNX(str(onnx_path))
    im = cv2.imread(img_path, cv2.IMREAD_COLOR)
    blob, lb, _, _ = dnn_input(im, imgsz)
    o0, o1 = _forward_cv2(net, blob)
    with torch.no_grad():
        p0, p1 = model.eval()(to_tensor(lb)[None])
    p0, p1 = p0.numpy(), p1.numpy()
    nc = model.nc
    d0, d1 = np.abs(o0 - p0), np.abs(o1 - p1)
    return dict(shapes=[list(o0.shape), list(o1.shape)], image=img_path,
                max_abs_diff_boxes=float(d0[:, :4].max()),
                max_rel_diff_boxes=float((d0[:, :4] / np.maximum(np.abs(p0[:, :4]), 1)).max()),
                max_abs_diff_scores=float(d0[:, 4:4 + nc].max()),
                max_abs_diff_coefs=float(d0[:, 4 + nc:].max()),
                max_abs_diff_protos=float(d1.max()),
                max_abs_protos=float(np.abs(p1).max()),
                blob_vs_torch_preprocess=float(np.abs(blob - to_tensor(lb)[None].numpy()).max()))


def bench_seg_cv2(onnx_path, img_path, imgsz, threads=1, warmup=5, runs=20):
    """Median ms of letterbox + blobFromImage, and of the forward of both outputs, cv2.dnn CPU."""
    cv2.setNumThreads(threads)
    net = cv2.dnn.readNetFromONNX(str(onnx_path))
    net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
    im = cv2.imread(img_path, cv2.IMREAD_COLOR)
    pre, fwd = [], []
    for _ in range(warmup + runs):
        t0 = time.perf_counter()
        blob = dnn_input(im, imgsz)[0]
        t1 = time.perf_counter()
        _forward_cv2(net, blob)
        pre.append((t1 - t0) * 1000)
        fwd.append((time.perf_counter() - t1) * 1000)
    pre, fwd = np.array(pre[warmup:]), np.array(fwd[warmup:])
    return dict(threads=threads, runs=runs, frame=f'{im.shape[1]}x{im.shape[0]}',
                preprocess_median_ms=float(np.median(pre)),
                forward_median_ms=float(np.median(fwd)), forward_min_ms=float(fwd.min()),
                total_median_ms=float(np.median(pre + fwd)))
