"""Decoding and COCO-style evaluation of the segmenter (PyTorch or cv2.dnn outputs alike).

decode_image() turns one image's (output0, output1) into detections and masks exactly as
perception/src/onnx_segmenter.cc's Segment() does: best class per anchor, score > conf, NMS per
class, box mapped back to image pixels (its InputTransform), then for each image pixel of the
box (floor/ceil of its edges) the sigmoid of coef . protos sampled bilinearly at the pixel
centre's position on the prototype grid (edge-clamped), kept where >= mask_thr.
Detections whose mask is empty are dropped, as Segment() drops them.

Metrics: coco_eval's greedy matching and 101-point AP, per class and averaged over classes, once
with box IoU and once with mask IoU on the full-resolution image; flagged objects ignored.
"""
import cv2
import numpy as np
import torch

from .coco_eval import IOU_THRS, _class_summary, iou_matrix, match_image
from .preprocess import letterbox, to_tensor
from .seg_data import cpp_input_transform


def postprocess_seg(out0, nc, conf=0.001, iou=0.7, max_det=300):
    """out0 [4 + nc + M, N] -> (dets [K, 6] x1 y1 x2 y2 score cls in input px, anchors [K])."""
    import torchvision
    o = torch.as_tensor(np.asarray(out0, np.float32))
    box, sc = o[:4].t(), o[4:4 + nc].t()
    score, cls = sc.max(1)
    idx = torch.nonzero(score > conf).flatten()
    if len(idx) > 30000:
        idx = idx[score[idx].topk(30000).indices]
    box, score, cls = box[idx], score[idx], cls[idx]
    xyxy = torch.cat([box[:, :2] - box[:, 2:] / 2, box[:, :2] + box[:, 2:] / 2], 1)
    keep = torchvision.ops.batched_nms(xyxy, score, cls, iou)[:max_det]
    dets = torch.cat([xyxy[keep], score[keep, None], cls[keep, None].float()], 1).numpy()
    return dets, idx[keep].numpy()


def sample_mask(sig, box, gain, pad_x, pad_y, size, w, h, thr):
    """Segment()'s mask of one instance: sig [ph, pw] sigmoid map, box in image pixels.
    Returns (x0, y0, bool [rows, cols]) or None for an empty box."""
    ph, pw = sig.shape
    bx0, by0 = max(0, int(np.floor(box[0]))), max(0, int(np.floor(box[1])))
    bx1, by1 = min(w, int(np.ceil(box[2]))), min(h, int(np.ceil(box[3])))
    if bx1 <= bx0 or by1 <= by0:
        return None

    def axis(start, stop, pad, n):
        t = ((np.arange(start, stop) + 0.5) * gain + pad) * (n / size) - 0.5
        t = np.clip(t, 0.0, n - 1.0)
        i0 = np.minimum(t.astype(np.int64), max(n - 2, 0))
        return i0, np.minimum(i0 + 1, n - 1), t - i0
    u0, u1, fu = axis(bx0, bx1, pad_x, pw)
    v0, v1, fv = axis(by0, by1, pad_y, ph)
    s = sig.astype(np.float64)
    top = (1 - fu) * s[v0][:, u0] + fu * s[v0][:, u1]
    bot = (1 - fu) * s[v1][:, u0] + fu * s[v1][:, u1]
    value = (1 - fv)[:, None] * top + fv[:, None] * bot
    return bx0, by0, value >= thr


def decode_image(out0, out1, nc, w, h, size, conf=0.001, iou=0.7, max_det=300, mask_thr=0.5):
    """One image's outputs -> (dets [K, 7] x1 y1 x2 y2 score cls mask-index in image pixels,
    masks [(x0, y0, bool crop)])."""
    dets, anchors = postprocess_seg(out0, nc, conf, iou, max_det)
    gain, pad_x, pad_y = cpp_input_transform(w, h, size)
    b = dets[:, :4].astype(np.float64)
    b[:, [0, 2]] = ((b[:, [0, 2]] - pad_x) / gain).clip(0, w)
    b[:, [1, 3]] = ((b[:, [1, 3]] - pad_y) / gain).clip(0, h)
    o1 = np.asarray(out1, np.float32)
    m, ph, pw = o1.shape
    coef = np.asarray(out0, np.float32)[4 + nc:, anchors].T.astype(np.float64)   # [K, M]
    sig = (1.0 / (1.0 + np.exp(-(coef @ o1.reshape(m, -1).astype(np.float64))))).astype(
        np.float32).reshape(-1, ph, pw)
    rows, masks = [], []
    for k in range(len(dets)):
        if (b[k, 2] - b[k, 0]) * (b[k, 3] - b[k, 1]) <= 0:
            continue
        mk = sample_mask(sig[k], b[k], gain, pad_x, pad_y, size, w, h, mask_thr)
        if mk is None or not mk[2].any():
            continue
        rows.append(list(b[k]) + [dets[k, 4], dets[k, 5], len(masks)])
        masks.append(mk)
    return np.array(rows, np.float64).reshape(-1, 7), masks


def mask_iou(dm, gm, crowd):
    """IoU matrix of (x0, y0, bool crop) masks; crowd columns: intersection over det area."""
    out = np.zeros((len(dm), len(gm)))
    da = [int(m[2].sum()) for m in dm]
    ga = [int(m[2].sum()) for m in gm]
    for i, (dx, dy, d) in enumerate(dm):
        for j, (gx, gy, g) in enumerate(gm):
            x0, y0 = max(dx, gx), max(dy, gy)
            x1 = min(dx + d.shape[1], gx + g.shape[1])
            y1 = min(dy + d.shape[0], gy + g.shape[0])
            if x1 <= x0 or y1 <= y0:
                continue
            inter = int((d[y0 - dy:y1 - dy, x0 - dx:x1 - dx] &
                         g[y0 - gy:y1 - gy, x0 - gx:x1 - gx]).sum())
            union = da[i] if crowd[j] else da[i] + ga[j] - inter
            out[i, j] = inter / max(union, 1)
    return out


def class_metrics(images, nc, names, kind='box', max_dets=100):
    """COCO AP per class and averaged over classes (those with ground truth).

    images: dicts as gt_for_seg_eval() plus 'det' [D, 7] and 'det_masks' (decode_image)."""
    per = {}
    for c in range(nc):
        scores, tps, igs, npos = [], [], [], 0
        for im in images:
            gsel = im['gt'][:, 0] == c
            g, ig, cr = im['gt'][gsel, 1:], im['ignore'][gsel], im['crowd'][gsel]
            d = im['det'][im['det'][:, 5] == c]
            d = d[np.argsort(-d[:, 4], kind='mergesort')][:max_dets]
            npos += int((~ig).sum())
            if kind == 'mask':
                def fn(a, b, crw, im=im):
                    return mask_iou([im['det_masks'][int(k)] for k in a[:, 6]],
                                    [im['gt_masks'][int(k)] for k in b[:, 4]], crw)
            else:
                fn = iou_matrix
            dtm, dtig, _, order = match_image(d, d[:, 4], g, ig, cr, IOU_THRS, iou_fn=fn)
            scores.append(d[order, 4])
            tps.append(dtm)
            igs.append(dtig)
        if npos == 0:
            continue
        aps, P, R, conf = _class_summary(np.concatenate(scores), np.concatenate(tps, 1),
                                         np.concatenate(igs, 1), npos)
        per[names[c]] = dict(AP50=float(aps[0]), AP75=float(aps[5]),
                             AP50_95=float(np.mean(aps)), P=P, R=R, conf=conf, npos=npos)
    if not per:
        return dict(AP50=0.0, AP50_95=0.0, per_class={})
    return dict(AP50=float(np.mean([v['AP50'] for v in per.values()])),
                AP75=float(np.mean([v['AP75'] for v in per.values()])),
                AP50_95=float(np.mean([v['AP50_95'] for v in per.values()])),
                precision=float(np.mean([v['P'] for v in per.values()])),
                recall=float(np.mean([v['R'] for v in per.values()])), per_class=per)


def seg_metrics(images, nc, names):
    """{'box': class_metrics(box IoU), 'mask': class_metrics(mask IoU)}."""
    return dict(box=class_metrics(images, nc, names, 'box'),
                mask=class_metrics(images, nc, names, 'mask'))


@torch.no_grad()
def evaluate_seg_torch(model, gts, imgsz, nc, names, batch=8):
    """Runs the PyTorch model over gt_for_seg_eval() images (sets 'det', 'det_masks')."""
    model.eval()
    for k in range(0, len(gts), batch):
        chunk = gts[k:k + batch]
        ts = [to_tensor(letterbox(cv2.imread(g['file'], cv2.IMREAD_COLOR), imgsz)[0])
              for g in chunk]
        out0, out1 = model(torch.stack(ts))
        for g, o0, o1 in zip(chunk, out0.numpy(), out1.numpy()):
            g['det'], g['det_masks'] = decode_image(o0, o1, nc, g['w'], g['h'], imgsz)
    return seg_metrics(gts, nc, names)
