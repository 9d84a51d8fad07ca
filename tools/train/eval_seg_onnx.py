#!/usr/bin/python3
"""Evaluate an exported segmenter ONNX through cv2.dnn: box and mask AP per class.

An independent check of train_segmenter.py's numbers: the model runs in OpenCV's DNN (as the
C++ OnnxSegmenter runs it), the outputs are decoded as perception/src/onnx_segmenter.cc's
Segment() does (tubenet/seg_eval.py: best class, score > --conf, NMS per class, masks sampled
at pixel centres inside the box, >= --mask-thr) and scored COCO-style against the dataset's
masks at full image resolution (flagged objects ignored).

    /usr/bin/python3 tools/train/eval_seg_onnx.py --onnx RUN/tubesegnet_n_640.onnx \\
        --data DS1/data.yaml --data DS2/data.yaml --split val --json RUN/eval_val.json
"""
import argparse
import json
import os
import sys
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tubenet  # noqa: E402,F401  (sets OMP_WAIT_POLICY before cv2 / torch load)
import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from tubenet.preprocess import dnn_input  # noqa: E402
from tubenet.seg_data import gt_for_seg_eval, load_datasets  # noqa: E402
from tubenet.seg_eval import decode_image, seg_metrics  # noqa: E402
from tubenet.seg_export import OUTPUTS, bench_seg_cv2  # noqa: E402


def onnx_input_size(path):
    """S of the model's input [1, 3, S, S]."""
    import onnx
    dims = onnx.load(str(path)).graph.input[0].type.tensor_type.shape.dim
    return int(dims[2].dim_value)


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--onnx', required=True)
    p.add_argument('--data', required=True, action='append', help='data.yaml (repeatable)')
    p.add_argument('--split', default='val', choices=['train', 'val', 'test'])
    p.add_argument('--conf', type=float, default=0.001, help='score threshold (AP: low)')
    p.add_argument('--iou', type=float, default=0.7, help='NMS IoU')
    p.add_argument('--mask-thr', type=float, default=0.5)
    p.add_argument('--threads', type=int, default=1)
    p.add_argument('--bench', type=int, default=0, help='cv2.dnn timing runs on the first image')
    p.add_argument('--json', help='write the metrics here')
    args = p.parse_args()
    cv2.setNumThreads(args.threads)
    torch.set_num_threads(args.threads)
    size = onnx_input_size(args.onnx)
    items, nc, names = load_datasets(args.data, args.split)
    net = cv2.dnn.readNetFromONNX(args.onnx)
    gts = gt_for_seg_eval(items)
    t0 = time.time()
    for g in gts:
        blob = dnn_input(cv2.imread(g['file'], cv2.IMREAD_COLOR), size)[0]
        net.setInput(blob, 'images')
        o0, o1 = net.forward(OUTPUTS)
        if o0.shape[1] - 4 - o1.shape[1] != nc:
            sys.exit(f'model has {o0.shape[1] - 4 - o1.shape[1]} classes, the data {nc}')
        g['det'], g['det_masks'] = decode_image(o0[0], o1[0], nc, g['w'], g['h'], size,
                                                args.conf, args.iou, mask_thr=args.mask_thr)
    run_s = time.time() - t0
    m = seg_metrics(gts, nc, names)
    print(f'{args.onnx} on {len(gts)} {args.split} images of {args.data} ({run_s:.1f} s)')
    for kind in ('box', 'mask'):
        r = m[kind]
        print(f'{kind:4s} all                 AP50 {r["AP50"]:.4f}  AP50-95 {r["AP50_95"]:.4f}')
        for name, v in r['per_class'].items():
            print(f'{kind:4s} {name:18s}  AP50 {v["AP50"]:.4f}  AP50-95 {v["AP50_95"]:.4f}  '
                  f'P {v["P"]:.3f} R {v["R"]:.3f}  n={v["npos"]}')
    out = dict(onnx=os.path.abspath(args.onnx), data=args.data, split=args.split,
               images=len(gts), imgsz=size, conf=args.conf, iou=args.iou,
               mask_thr=args.mask_thr, metrics=m)
    if args.bench:
        out['bench'] = bench_seg_cv2(args.onnx, gts[0]['file'], size, args.threads,
                                     runs=args.bench)
        b = out['bench']
        print(f'cv2.dnn {args.threads} thread(s) at {size}: forward median '
              f'{b["forward_median_ms"]:.1f} ms (min {b["forward_min_ms"]:.1f}), letterbox + '
              f'blob {b["preprocess_median_ms"]:.1f} ms, {b["frame"]} frame')
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(out, f, indent=1, default=lambda v: float(v) if np.isscalar(v) else str(v))
            f.write('\n')


if __name__ == '__main__':
    main()
