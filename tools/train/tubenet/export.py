"""ONNX export for OpenCV 4.6's cv2.dnn, the cv2-vs-PyTorch check, timing and digests.

The exported graph keeps to ALLOWED_OPS (BN folded into Conv by the constant folding), with
input 'images' [1, 3, S, S] and output 'output0' [1, 4 + nc, N] in the Ultralytics v8 layout.
"""
import hashlib
import os
import time

import cv2
import numpy as np
import torch

from .preprocess import dnn_input, to_tensor

ALLOWED_OPS = {'Conv', 'Relu', 'BatchNormalization', 'Add', 'Mul', 'Concat', 'Resize', 'Reshape',
               'Exp', 'Sigmoid', 'Constant'}


def _drop_identity_aliases(m):
    """torch de-duplicates equal initializers (e.g. BN-folded biases) through Identity nodes;
    point their consumers at the initializer itself so the graph keeps to the plain op set."""
    inits = {i.name for i in m.graph.initializer}
    alias = {n.output[0]: n.input[0] for n in m.graph.node
             if n.op_type == 'Identity' and n.input[0] in inits}
    if alias:
        keep = [n for n in m.graph.node if not (n.op_type == 'Identity' and n.output[0] in alias)]
        for n in keep:
            for k, name in enumerate(n.input):
                if name in alias:
                    n.input[k] = alias[name]
        del m.graph.node[:]
        m.graph.node.extend(keep)


def export_onnx(model, imgsz, path):
    """Exports the model (opset 12), checks the op set; returns the sorted op types."""
    import onnx
    model = model.eval()
    dummy = torch.zeros(1, 3, imgsz, imgsz)
    torch.onnx.export(model, dummy, str(path), opset_version=12, input_names=['images'],
                      output_names=['output0'], do_constant_folding=True)
    m = onnx.load(str(path))
    _drop_identity_aliases(m)
    onnx.checker.check_model(m)
    ops = sorted({n.op_type for n in m.graph.node})
    bad = [o for o in ops if o not in ALLOWED_OPS]
    if bad:
        raise RuntimeError(f'ONNX graph has ops outside the OpenCV-4.6-safe set: {bad}')
    m.producer_name = 'silbench-tools-train'
    m.doc_string = ('SILBench tube detector (TubeNet). input images [1,3,%d,%d] RGB/255 '
                    'letterboxed (grey 114, centred); output0 [1,4+nc,N]: cx,cy,w,h (input px), '
                    'sigmoid scores; no NMS.' % (imgsz, imgsz))
    onnx.save(m, str(path))
    return ops


def check_onnx_cv2(model, onnx_path, img_path, imgsz):
    """Loads the ONNX in cv2.dnn, runs a real image, compares with PyTorch."""
    net = cv2.dnn.readNetFromONNX(str(onnx_path))
    im = cv2.imread(img_path, cv2.IMREAD_COLOR)
    blob, lb, _, _ = dnn_input(im, imgsz)
    net.setInput(blob, 'images')
    out_cv = net.forward('output0')
    with torch.no_grad():
        out_pt = model.eval()(to_tensor(lb)[None]).numpy()
    # also check that the blob equals the training/eval pre-processing
    blob_diff = float(np.abs(blob - to_tensor(lb)[None].numpy()).max())
    diff = np.abs(out_cv - out_pt)
    rel_boxes = diff[:, :4] / np.maximum(np.abs(out_pt[:, :4]), 1)
    return dict(shape=list(out_cv.shape), max_abs_diff=float(diff.max()),
                max_abs_diff_boxes=float(diff[:, :4].max()),
                max_abs_diff_scores=float(diff[:, 4:].max()),
                max_rel_diff_boxes=float(rel_boxes.max()),
                blob_vs_torch_preprocess=blob_diff, image=img_path)


def bench_cv2(onnx_path, img_path, imgsz, threads=1, warmup=10, runs=50):
    """Median latency (ms) of letterbox + blobFromImage + forward for one frame, cv2.dnn, CPU."""
    cv2.setNumThreads(threads)
    net = cv2.dnn.readNetFromONNX(str(onnx_path))
    net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
    im = cv2.imread(img_path, cv2.IMREAD_COLOR)
    ts, tp = [], []
    for _ in range(warmup + runs):
        t0 = time.perf_counter()
        net.setInput(dnn_input(im, imgsz)[0])
        t1 = time.perf_counter()
        net.forward()
        ts.append((time.perf_counter() - t0) * 1000)
        tp.append((t1 - t0) * 1000)
    ts, tp = np.array(ts[warmup:]), np.array(tp[warmup:])
    # note: in some VMs, fresh >128 KiB allocations (blobFromImage's output) page-fault slowly;
    # MALLOC_MMAP_THRESHOLD_=67108864 MALLOC_TRIM_THRESHOLD_=268435456 shows the steady-state cost
    malloc_env = {k: os.environ[k] for k in ('MALLOC_MMAP_THRESHOLD_', 'MALLOC_TRIM_THRESHOLD_')
                  if k in os.environ}
    return dict(threads=threads, median_ms=float(np.median(ts)),
                p90_ms=float(np.percentile(ts, 90)), min_ms=float(ts.min()),
                preprocess_median_ms=float(np.median(tp)),
                forward_median_ms=float(np.median(ts - tp)), runs=runs,
                frame=f'{im.shape[1]}x{im.shape[0]}', malloc_env=malloc_env)


def sha256(path):
    """Hex SHA-256 of a file."""
    h = hashlib.sha256()
    with open(path, 'rb') as f:
        for chunk in iter(lambda: f.read(1 << 20), b''):
            h.update(chunk)
    return h.hexdigest()


def weights_digest(model):
    """Hex SHA-256 over the state dict's names and raw tensor bytes (in order)."""
    h = hashlib.sha256()
    for k, v in model.state_dict().items():
        h.update(k.encode())
        h.update(v.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()
