"""Dataset files: the Ultralytics conventions, re-implemented, plus SILBench's extras.

data.yaml -> image folders or list files -> labels found by replacing the last /images/ with
/labels/ and the extension with .txt (YOLO rows: class cx cy w h normalised, or polygons).
SILBench also writes annotations/instances_<split>.json (COCO, with 'flagged' objects) and
meta/<image>.json (frame augmentations, per-object visibility).
"""
import json
import os
from pathlib import Path

import numpy as np

IMG_EXTS = ('.bmp', '.dng', '.jpeg', '.jpg', '.mpo', '.png', '.tif', '.tiff', '.webp', '.pfm')


def _parse_simple_yaml(text):
    """Minimal parser for the few data.yaml keys SILBench writes (when PyYAML is missing)."""
    cfg, key = {}, None
    for raw in text.splitlines():
        line = raw.split('#', 1)[0].rstrip()
        if not line.strip():
            continue
        if line.startswith((' ', '\t')) and key == 'names':
            k, v = line.strip().split(':', 1)
            cfg['names'][int(k)] = v.strip().strip('"\'')
            continue
        k, v = line.split(':', 1)
        key, v = k.strip(), v.strip()
        cfg[key] = {} if (key == 'names' and not v) else v
    if 'nc' in cfg:
        cfg['nc'] = int(cfg['nc'])
    return cfg


def load_data_yaml(path):
    """Returns (dict with absolute 'train'/'val'/'test' entries, nc, names)."""
    path = Path(path).resolve()
    text = path.read_text()
    try:
        import yaml
        cfg = yaml.safe_load(text)
    except ImportError:
        cfg = _parse_simple_yaml(text)
    root = Path(cfg.get('path') or path.parent)
    if not root.is_absolute():
        root = (path.parent / root).resolve()
    names = cfg.get('names', {})
    if isinstance(names, (list, tuple)):
        names = dict(enumerate(names))
    nc = int(cfg.get('nc', len(names)))
    splits = {}
    for s in ('train', 'val', 'test'):
        v = cfg.get(s)
        if v is None:
            continue
        vs = v if isinstance(v, (list, tuple)) else [v]
        splits[s] = [str(p if Path(p).is_absolute() else root / p) for p in vs]
    return splits, nc, {int(k): str(v) for k, v in names.items()}


def list_images(entries):
    """Sorted image paths of data.yaml split entries (folders, list files or single images)."""
    files = []
    for e in entries:
        p = Path(e)
        if p.is_dir():
            files += [str(f) for f in p.rglob('*') if f.suffix.lower() in IMG_EXTS]
        elif p.is_file() and p.suffix == '.txt':  # list file, paths relative to its folder
            for line in p.read_text().splitlines():
                line = line.strip()
                if line:
                    q = Path(line)
                    files.append(str(q if q.is_absolute() else (p.parent / q).resolve()))
        elif p.is_file():
            files.append(str(p))
        else:
            raise FileNotFoundError(f'dataset entry not found: {e}')
    return sorted(files)


def label_path(img_path):
    """/x/images/split/a.png -> /x/labels/split/a.txt (last /images/ only, like Ultralytics)."""
    sa, sb = f'{os.sep}images{os.sep}', f'{os.sep}labels{os.sep}'
    head, sep, tail = img_path.rpartition(sa)
    p = head + sb + tail if sep else img_path
    return os.path.splitext(p)[0] + '.txt'


def read_labels(img_path, w, h):
    """Returns float32 [M, 5]: class, x1, y1, x2, y2 in pixels of the original image."""
    lp = label_path(img_path)
    rows = []
    if os.path.isfile(lp):
        with open(lp) as f:
            lines = f.readlines()
        for line in lines:
            v = line.split()
            if not v:
                continue
            c, vals = int(float(v[0])), [float(x) for x in v[1:]]
            if len(vals) > 4:  # polygon -> its bounding box
                xs, ys = vals[0::2], vals[1::2]
                x1, x2, y1, y2 = min(xs), max(xs), min(ys), max(ys)
            else:
                cx, cy, bw, bh = vals
                x1, y1, x2, y2 = cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2
            rows.append((c, x1 * w, y1 * h, x2 * w, y2 * h))
    a = np.array(rows, np.float32).reshape(-1, 5)
    if len(a):
        a[:, [1, 3]] = a[:, [1, 3]].clip(0, w)
        a[:, [2, 4]] = a[:, [2, 4]].clip(0, h)
        a = np.unique(a, axis=0)  # Ultralytics drops duplicate rows too
    return a


def load_ignore_flags(img_files, split, data_root):
    """COCO-style ignore flags per label row, from annotations/instances_<split>.json if present.

    SILBench's COCO JSON marks objects kept below the visibility thresholds with
    'flagged': true (and never uses iscrowd, but it is honoured too). Such objects are ignored
    by the evaluation (neither rewarded nor punished), as COCO ignores crowd regions.
    Returns {img_path: (boxes xyxy [K,4], iscrowd [K])} for the ignored objects only."""
    jp = Path(data_root) / 'annotations' / f'instances_{split}.json'
    out = {}
    if not jp.is_file():
        return out
    with open(jp) as f:
        d = json.load(f)
    by_name = {Path(f).name: f for f in img_files}
    id2f = {im['id']: by_name.get(im['file_name']) for im in d['images']}
    for a in d['annotations']:
        if a.get('flagged') or a.get('iscrowd'):
            f = id2f.get(a['image_id'])
            if f is None:
                continue
            x, y, w, h = a['bbox']
            out.setdefault(f, []).append((x, y, x + w, y + h, int(bool(a.get('iscrowd')))))
    return {k: (np.array([r[:4] for r in v], np.float32), np.array([r[4] for r in v], bool))
            for k, v in out.items()}


def load_meta(data_root, img_file):
    """SILBench's meta/<image stem>.json for an image (augmentations, objects), or None."""
    p = Path(data_root) / 'meta' / (Path(img_file).stem + '.json')
    if not p.is_file():
        return None
    with open(p) as f:
        return json.load(f)
