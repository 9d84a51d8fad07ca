#!/usr/bin/python3
"""Evaluate an exported tube-detector ONNX with OpenCV's cv2.dnn on a dataset split.

Runs exactly what a C++ consumer would: letterbox (Ultralytics predict: aspect kept, grey 114,
centred) -> blobFromImage(1/255, swapRB) -> forward -> NMS -> boxes back to the frame. Reports
COCO AP50 / AP50-95 (101-point interpolation, IoU 0.50:0.05:0.95, greedy matching by score,
flagged/crowd objects of annotations/instances_<split>.json ignored as COCO ignores crowds), the
precision/recall at the max-F1 threshold, and the fraction of ground-truth tubes found with
IoU >= --found-iou by a detection with score >= --conf, broken down with the dataset's meta/*.json
(frame augmentations, cut by the image border, visible fraction) when it is there.

    /usr/bin/python3 tools/train/eval_onnx.py --onnx RUN/tubenet_t4_320.onnx \
        --data out/tube_ds/data.yaml --split val --bench 50 --json RUN/eval_val.json
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import cv2

sys.dont_write_bytecode = True  # no __pycache__ inside the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tubenet.coco_eval import (coco_metrics, gt_for_eval, iou_matrix,  # noqa: E402
                               match_image, postprocess)
from tubenet.data import list_images, load_data_yaml, load_meta  # noqa: E402
from tubenet.export import bench_cv2  # noqa: E402
from tubenet.preprocess import dnn_input, unletterbox  # noqa: E402


def onnx_input_size(path):
    """The square input size S of an ONNX with input [1, 3, S, S]."""
    import onnx
    m = onnx.load(str(path))
    dims = [d.dim_value for d in m.graph.input[0].type.tensor_type.shape.dim]
    return dims[2]


def parse_args():
    """The command line."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--onnx', required=True)
    ap.add_argument('--data', required=True, help='DATASET/data.yaml')
    ap.add_argument('--split', default='val')
    ap.add_argument('--conf', type=float, default=0.25,
                    help='score threshold for the found/FP counts')
    ap.add_argument('--found-iou', type=float, default=0.8)
    ap.add_argument('--nms-iou', type=float, default=0.7)
    ap.add_argument('--threads', type=int, default=1, help='cv2 threads')
    ap.add_argument('--bench', type=int, default=0,
                    help='also time N forwards (1 thread) of one frame')
    ap.add_argument('--json', help='write the results here')
    ap.add_argument('--vis', help='folder: draw the frames with missed tubes (GT green, dets red)')
    return ap.parse_args()


def detect_all(onnx_path, gts, imgsz, nms_iou):
    """cv2.dnn forward + NMS of every image; sets each g['det'] (frame pixels). Returns seconds."""
    net = cv2.dnn.readNetFromONNX(onnx_path)
    t0 = time.time()
    for g in gts:
        im = cv2.imread(g['file'], cv2.IMREAD_COLOR)
        blob, _, gain, pad = dnn_input(im, imgsz)
        net.setInput(blob)
        out = net.forward()[0]
        g['det'] = unletterbox(postprocess(out, 0.001, nms_iou), gain, pad, g['w'], g['h'])
    return time.time() - t0


def object_rows(gts, data_root, conf, found_iou):
    """One row per non-ignored GT tube: found at (conf, found_iou) by one-to-one greedy
    matching by score, best IoU, and the meta/*.json facts of its frame and object."""
    rows = []
    for g in gts:
        det = g['det'][g['det'][:, 4] >= conf]
        meta = load_meta(data_root, g['file'])
        augs = [x.get('kind', '?') for x in meta['augmentations']] if meta else []
        kept = [o for o in (meta['objects'] if meta else []) if o.get('status') == 'kept']
        mboxes = np.array([[o['bbox'][0], o['bbox'][1], o['bbox'][0] + o['bbox'][2],
                            o['bbox'][1] + o['bbox'][3]] for o in kept], np.float32).reshape(-1, 4)
        _, _, gm, _ = match_image(det[:, :4], det[:, 4], g['gt'][:, 1:5], g['ignore'], g['crowd'],
                                  [found_iou])
        best = iou_matrix(g['gt'][:, 1:5], det[:, :4])
        mi = iou_matrix(g['gt'][:, 1:5], mboxes)
        for k in range(len(g['gt'])):
            if g['ignore'][k]:
                continue
            o = kept[int(mi[k].argmax())] if mi.shape[1] and mi[k].max() > 0.5 else {}
            x1, y1, x2, y2 = g['gt'][k, 1:5]
            rows.append(dict(file=os.path.basename(g['file']),
                             box=[round(float(v), 1) for v in (x1, y1, x2, y2)],
                             found=bool(gm[0, k]),
                             best_iou=float(best[k].max()) if best.shape[1] else 0.0,
                             augs=augs, cut_by_border=o.get('cut_by_border'),
                             visible_fraction=o.get('visible_fraction'), width=float(x2 - x1)))
    return rows


def found_breakdown(rows):
    """Found counts and fractions over groups of object_rows()."""
    def frac(sel):
        sel = [r for r in rows if sel(r)]
        return dict(n=len(sel), found=sum(r['found'] for r in sel),
                    fraction=(sum(r['found'] for r in sel) / len(sel)) if sel else None)

    def clean(r):
        return not r['augs']

    def full(r):
        return r['cut_by_border'] is False and (r['visible_fraction'] or 0) >= 0.95

    def occluded(r):
        return r['cut_by_border'] is False and (r['visible_fraction'] or 0) < 0.95
    return {
        'all': frac(lambda r: True),
        'clean_frames (no post-render augmentation)': frac(clean),
        'clean_frames, whole tubes (not cut by the border, visible >= 0.95)':
            frac(lambda r: clean(r) and full(r)),
        'cut_by_border': frac(lambda r: r['cut_by_border'] is True),
        'occluded (visible < 0.95, not cut)': frac(occluded),
        'whole tubes': frac(full),
        **{f'frames with {k}': frac(lambda r, k=k: k in r['augs'])
           for k in sorted({x for r in rows for x in r['augs']})},
    }


def print_report(res, a, imgsz):
    """The summary line, the breakdown, the misses and the timing on stdout."""
    print(f'{a.split}: {res["images"]} images, {res["gt_objects"]} tubes | '
          f'P {res["precision"]:.4f} R {res["recall"]:.4f} AP50 {res["AP50"]:.4f} '
          f'AP50-95 {res["AP50_95"]:.4f} | found IoU>={a.found_iou} @conf {a.conf}: '
          f'{res[f"found_iou{a.found_iou}_conf{a.conf}"]:.4f} '
          f'FP(IoU<0.5) {res[f"false_pos_iou0.5_conf{a.conf}"]}')
    for k, v in res['found_breakdown'].items():
        if v['n']:
            print(f'  {k:70s} {v["found"]:4d}/{v["n"]:<4d} {v["fraction"]:.4f}')
    for r in res['misses']:
        vis = r['visible_fraction']
        print(f'  miss {r["file"]} box {r["box"]} best IoU {r["best_iou"]:.3f} '
              f'w {r["width"]:.0f} cut {r["cut_by_border"]} '
              f'vis {vis if vis is None else round(vis, 3)} augs {r["augs"]}')
    if a.bench:
        b = res['bench']
        print(f'cv2.dnn 1 thread letterbox+blob+forward ({b["frame"]} -> {imgsz}): median '
              f'{b["median_ms"]:.2f} ms (preprocess {b["preprocess_median_ms"]:.2f}, forward '
              f'{b["forward_median_ms"]:.2f}), p90 {b["p90_ms"]:.2f}, min {b["min_ms"]:.2f}')


def draw_misses(gts, misses, folder, conf):
    """Writes the frames with missed tubes: GT boxes green, detections >= conf red."""
    os.makedirs(folder, exist_ok=True)
    missed = {r['file'] for r in misses}
    for g in gts:
        if os.path.basename(g['file']) not in missed:
            continue
        im = cv2.imread(g['file'])
        for b in g['gt'][:, 1:5].astype(int):
            cv2.rectangle(im, tuple(b[:2]), tuple(b[2:]), (0, 255, 0), 1)
        for d in g['det'][g['det'][:, 4] >= conf]:
            b = d[:4].astype(int)
            cv2.rectangle(im, tuple(b[:2]), tuple(b[2:]), (0, 0, 255), 1)
            cv2.putText(im, f'{d[4]:.2f}', (b[0], max(b[1] - 3, 8)), cv2.FONT_HERSHEY_SIMPLEX,
                        0.35, (0, 0, 255), 1)
        cv2.imwrite(os.path.join(folder, os.path.basename(g['file'])), im)


def main():
    """Evaluates --onnx on --split; prints the report, optionally writes --json and --vis."""
    a = parse_args()
    cv2.setNumThreads(a.threads)
    imgsz = onnx_input_size(a.onnx)
    splits, nc, names = load_data_yaml(a.data)
    data_root = Path(a.data).resolve().parent
    files = list_images(splits[a.split])
    gts = gt_for_eval(files, a.split, data_root)
    run_s = detect_all(a.onnx, gts, imgsz, a.nms_iou)
    res = coco_metrics(gts, nc, found_iou=a.found_iou, found_conf=a.conf)
    res.update(onnx=str(a.onnx), split=a.split, images=len(gts), imgsz=imgsz, seconds=run_s)
    rows = object_rows(gts, data_root, a.conf, a.found_iou)
    res['found_breakdown'] = found_breakdown(rows)
    res['misses'] = [r for r in rows if not r['found']]
    if a.bench:
        res['bench'] = bench_cv2(a.onnx, files[0], imgsz, 1, runs=a.bench)
    print_report(res, a, imgsz)
    if a.vis:
        draw_misses(gts, res['misses'], a.vis, a.conf)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1) + '\n')


if __name__ == '__main__':
    main()
