"""Post-processing (NMS) and a COCO-style evaluation of detections.

COCO's evaluateImg / accumulate, re-implemented for one image list: greedy matching by score,
101-point interpolated AP at IoU 0.50:0.05:0.95, flagged / crowd objects ignored; plus
Ultralytics' P and R (at the score maximising F1 at IoU 0.5) and the share of ground-truth
objects found at a stricter IoU above a score threshold.
"""
import cv2
import numpy as np
import torch

from .data import load_ignore_flags, read_labels
from .preprocess import letterbox, to_tensor, unletterbox

IOU_THRS = np.round(np.linspace(0.5, 0.95, 10), 2)
REC_THRS = np.linspace(0.0, 1.0, 101)


def postprocess(out, conf=0.001, iou=0.7, max_det=300):
    """out: [4 + C, N] (numpy or torch) -> numpy [K, 6] x1 y1 x2 y2 score cls (input pixels).
    Per-class NMS like Ultralytics (single label per anchor)."""
    import torchvision
    o = torch.as_tensor(np.asarray(out, np.float32))
    box, sc = o[:4].t(), o[4:].t()
    score, cls = sc.max(1)
    k = score > conf
    box, score, cls = box[k], score[k], cls[k]
    if len(score) > 30000:
        top = score.topk(30000).indices
        box, score, cls = box[top], score[top], cls[top]
    xyxy = torch.cat([box[:, :2] - box[:, 2:] / 2, box[:, :2] + box[:, 2:] / 2], 1)
    keep = torchvision.ops.batched_nms(xyxy, score, cls, iou)[:max_det]
    return torch.cat([xyxy[keep], score[keep, None], cls[keep, None].float()], 1).numpy()


def iou_matrix(a, b, crowd=None):
    """a [D, 4], b [G, 4] numpy xyxy -> [D, G]; for crowd columns, intersection over det area."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    iw = (np.minimum(a[:, None, 2], b[None, :, 2])
          - np.maximum(a[:, None, 0], b[None, :, 0])).clip(0)
    ih = (np.minimum(a[:, None, 3], b[None, :, 3])
          - np.maximum(a[:, None, 1], b[None, :, 1])).clip(0)
    inter = iw * ih
    aa = ((a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1]))[:, None]
    ab = ((b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1]))[None, :]
    union = aa + ab - inter
    if crowd is not None and crowd.any():
        union = np.where(crowd[None, :], aa, union)
    return inter / np.maximum(union, 1e-12)


def match_image(det, det_score, gt, ignore, crowd, thrs, iou_fn=iou_matrix):
    """COCO evaluateImg for one image and one class: greedy by descending score; each det takes
    the best-IoU still-free GT with IoU >= t, preferring non-ignored GTs; crowd GTs can absorb any
    number of dets. Returns det matched [T, D] bool, det ignored [T, D] bool, gt matched [T, G]
    (GT order as given), dets sorted by score (order indices). iou_fn(det rows, gt rows, crowd)
    gives the IoU matrix (boxes by default; the segmenter's evaluation passes mask IoU)."""
    order = np.argsort(-det_score, kind='mergesort')
    det = det[order]
    gorder = np.argsort(ignore, kind='mergesort')   # non-ignored first
    ious = iou_fn(det, gt[gorder], crowd[gorder])
    ig, cr = ignore[gorder], crowd[gorder]
    T, D, G = len(thrs), len(det), len(gt)
    dtm = np.zeros((T, D), bool)
    dtig = np.zeros((T, D), bool)
    gtm = np.full((T, G), -1)
    for ti, t in enumerate(thrs):
        for d in range(D):
            best, m = min(t, 1 - 1e-10), -1
            for g in range(G):
                if gtm[ti, g] >= 0 and not cr[g]:
                    continue
                if m > -1 and not ig[m] and ig[g]:
                    break
                if ious[d, g] < best:
                    continue
                best, m = ious[d, g], g
            if m == -1:
                continue
            dtm[ti, d], dtig[ti, d], gtm[ti, m] = True, ig[m], d
    gt_matched = np.zeros((T, G), bool)
    gt_matched[:, gorder] = gtm >= 0
    return dtm, dtig, gt_matched, order


def _class_matches(images, c, max_dets, found_iou, found_conf):
    """Matches class c's detections image by image (see coco_metrics).

    Returns (scores [D], det matched [T, D], det ignored [T, D] over IOU_THRS, D over all
    images; number of non-ignored GTs; fraction of them found at (found_iou, found_conf);
    false positives at IoU 0.5 among the dets with score >= found_conf)."""
    scores, tps, igs = [], [], []
    npos = 0
    found, nfound_gt, fp_at_conf = 0, 0, 0
    for im in images:
        gsel = im['gt'][:, 0] == c
        g, ig, cr = im['gt'][gsel, 1:5], im['ignore'][gsel], im['crowd'][gsel]
        dsel = im['det'][:, 5] == c
        d = im['det'][dsel]
        d = d[np.argsort(-d[:, 4], kind='mergesort')][:max_dets]
        npos += int((~ig).sum())
        dtm, dtig, _, order = match_image(d[:, :4], d[:, 4], g, ig, cr, IOU_THRS)
        scores.append(d[order, 4])
        tps.append(dtm)
        igs.append(dtig)
        hi = d[d[:, 4] >= found_conf]
        _, _, gm8, _ = match_image(hi[:, :4], hi[:, 4], g, ig, cr, [found_iou])
        found += int((gm8[0] & ~ig).sum())
        nfound_gt += int((~ig).sum())
        m5, ig5, _, _ = match_image(hi[:, :4], hi[:, 4], g, ig, cr, [0.5])
        fp_at_conf += int((~m5[0] & ~ig5[0]).sum())
    s = np.concatenate(scores) if scores else np.zeros(0)
    tp = np.concatenate(tps, 1) if tps else np.zeros((len(IOU_THRS), 0), bool)
    ig = np.concatenate(igs, 1) if igs else np.zeros((len(IOU_THRS), 0), bool)
    return s, tp, ig, npos, found / max(nfound_gt, 1), fp_at_conf


def _ap101(tpc, fpc, npos):
    """101-point interpolated AP from cumulative TP / FP counts in descending score order."""
    rc = tpc / npos
    pr = tpc / np.maximum(tpc + fpc, np.spacing(1))
    q = np.zeros(len(REC_THRS))
    if len(pr):
        pr = np.maximum.accumulate(pr[::-1])[::-1]    # precision envelope
        inds = np.searchsorted(rc, REC_THRS, side='left')
        ok = inds < len(pr)
        q[ok] = pr[inds[ok]]
    return q.mean()


def _class_summary(s, tp, ig, npos):
    """AP per IoU threshold, and P, R and the score threshold at max F1 (IoU 0.5), of a class."""
    o = np.argsort(-s, kind='mergesort')
    s, tp, ig = s[o], tp[:, o], ig[:, o]
    tpc = np.cumsum(tp & ~ig, 1).astype(float)
    fpc = np.cumsum(~tp & ~ig, 1).astype(float)
    aps = [_ap101(tpc[ti], fpc[ti], npos) for ti in range(len(IOU_THRS))]
    # precision / recall at the score threshold maximising F1 at IoU 0.5 (Ultralytics' P, R)
    keep = ~ig[0]
    tp5, sc5 = tpc[0][keep], s[keep]
    n = np.arange(1, len(tp5) + 1)
    if len(tp5):
        p, r = tp5 / n, tp5 / npos
        f1 = 2 * p * r / np.maximum(p + r, 1e-12)
        j = int(np.argmax(f1))
        P, R, conf = float(p[j]), float(r[j]), float(sc5[j])
    else:
        P = R = conf = 0.0
    return aps, P, R, conf


def coco_metrics(images, nc=1, max_dets=100, found_iou=0.8, found_conf=0.25):
    """images: list of dicts with 'gt' [G, 5] (cls, xyxy), 'ignore' [G] bool, 'crowd' [G] bool,
    'det' [D, 6] (xyxy, score, cls), all in original-image pixels.
    Returns a dict: AP50, AP50-95, AP per IoU threshold, precision/recall at the max-F1 score
    threshold (IoU 0.5), and the fraction of GT found with IoU >= found_iou among dets with
    score >= found_conf (one-to-one greedy matching), averaged over classes (COCO style)."""
    per_class = []
    for c in range(nc):
        s, tp, ig, npos, found, fp_at_conf = _class_matches(images, c, max_dets, found_iou,
                                                            found_conf)
        if npos == 0:
            continue
        aps, P, R, conf = _class_summary(s, tp, ig, npos)
        per_class.append(dict(AP=aps, P=P, R=R, conf=conf, npos=npos,
                              found=found, fp_at_conf=fp_at_conf))
    if not per_class:
        return dict(AP50=0.0, AP50_95=0.0, precision=0.0, recall=0.0)
    ap = np.array([pc['AP'] for pc in per_class]).mean(0)
    return {
        'AP50': float(ap[0]), 'AP75': float(ap[5]), 'AP50_95': float(ap.mean()),
        'AP_per_iou': {f'{t:.2f}': float(a) for t, a in zip(IOU_THRS, ap)},
        'precision': float(np.mean([pc['P'] for pc in per_class])),
        'recall': float(np.mean([pc['R'] for pc in per_class])),
        'pr_conf': float(np.mean([pc['conf'] for pc in per_class])),
        f'found_iou{found_iou}_conf{found_conf}':
            float(np.mean([pc['found'] for pc in per_class])),
        f'false_pos_iou0.5_conf{found_conf}': int(sum(pc['fp_at_conf'] for pc in per_class)),
        'gt_objects': int(sum(pc['npos'] for pc in per_class)),
    }


def gt_for_eval(files, split, data_root):
    """Per image: labels + COCO ignore flags (flagged/iscrowd objects from the COCO JSON,
    matched to label rows by IoU > 0.9)."""
    flags = load_ignore_flags(files, split, data_root)
    out = []
    for f in files:
        im = cv2.imread(f, cv2.IMREAD_COLOR)
        h, w = im.shape[:2]
        lab = read_labels(f, w, h)
        ignore = np.zeros(len(lab), bool)
        crowd = np.zeros(len(lab), bool)
        if f in flags and len(lab):
            fb, fc = flags[f]
            m = iou_matrix(lab[:, 1:5], fb)
            for k in range(len(lab)):
                if m.shape[1] and m[k].max() > 0.9:
                    ignore[k], crowd[k] = True, bool(fc[m[k].argmax()])
        out.append(dict(file=f, w=w, h=h, gt=lab, ignore=ignore, crowd=crowd))
    return out


@torch.no_grad()
def evaluate_torch(model, gts, imgsz, batch=16):
    """Runs the PyTorch model over gt_for_eval() images (sets each 'det'); coco_metrics()."""
    model.eval()
    for k in range(0, len(gts), batch):
        chunk = gts[k:k + batch]
        ts, meta = [], []
        for g in chunk:
            im = cv2.imread(g['file'], cv2.IMREAD_COLOR)
            lb, gain, pad = letterbox(im, imgsz)
            ts.append(to_tensor(lb))
            meta.append((gain, pad))
        out = model(torch.stack(ts))
        for g, o, (gain, pad) in zip(chunk, out, meta):
            g['det'] = unletterbox(postprocess(o), gain, pad, g['w'], g['h'])
    return coco_metrics(gts)
