"""Instance-segmentation dataset files: several SILBench exports, their objects and masks.

SILBench's `silbench dataset` writes, beside the Ultralytics layout, masks/<split>/<name>.png (a
uint16 instance-id image) and meta/<name>.json whose "objects" list gives, per object, class_id,
bbox [x, y, w, h] (the tight box of its mask, pixel edges), instance_ids (its mask = the pixels
whose id is one of them; a cluster lists all its fruits) and status:

    kept       a labelled object
    flagged    labelled but ignored by the evaluation (as COCO iscrowd / ignore regions)
    dropped_*  not labelled (too little visible): ignored entirely, its pixels are background

The label rows of labels/<split>/<name>.txt are exactly the kept + flagged objects, in meta
order; this module reads meta + mask directly, so boxes, classes and masks come from one place.
"""
from pathlib import Path

import cv2
import numpy as np

from .data import list_images, load_data_yaml, load_meta

LABELLED = ('kept', 'flagged')


def load_datasets(data_paths, split):
    """Images of `split` over several data.yaml files (all must name the same classes).

    Returns ([(image path, dataset root)], nc, names)."""
    items, ref = [], None
    for dp in data_paths:
        splits, nc, names = load_data_yaml(dp)
        if ref is None:
            ref = (nc, names)
        elif (nc, names) != ref:
            raise SystemExit(f'{dp}: classes {names} differ from the first dataset\'s {ref[1]}')
        root = Path(dp).resolve().parent
        if split not in splits:
            raise SystemExit(f'{dp}: no {split} split')
        items += [(f, root) for f in list_images(splits[split])]
    return items, ref[0], ref[1]


def mask_path(data_root, meta):
    """The instance-id PNG of a meta record (its 'mask' entry, relative to the dataset root)."""
    return Path(data_root) / meta['mask']


class ImageObjects:
    """The labelled objects of one image, in original-image pixels.

    cls [K] int, boxes [K, 4] float32 x1 y1 x2 y2 (pixel edges), ignore [K] bool (flagged),
    crops: per object (x0, y0, uint8 [h, w] 0/1 mask inside its box); only the box-sized crops
    are kept so a few hundred 1600x1200 images stay small in RAM."""

    def __init__(self, img_file, data_root):
        meta = load_meta(data_root, img_file)
        if meta is None:
            raise SystemExit(f'{img_file}: no meta/<name>.json (needed for the masks)')
        ids = cv2.imread(str(mask_path(data_root, meta)), cv2.IMREAD_UNCHANGED)
        if ids is None:
            raise SystemExit(f'{img_file}: cannot read its mask {meta["mask"]}')
        self.h, self.w = ids.shape[:2]
        cls, boxes, ignore, crops = [], [], [], []
        for o in meta['objects']:
            if o['status'] not in LABELLED:
                continue
            x, y, bw, bh = o['bbox']
            crop = np.isin(ids[y:y + bh, x:x + bw], o['instance_ids']).astype(np.uint8)
            cls.append(int(o['class_id']))
            boxes.append((x, y, x + bw, y + bh))
            ignore.append(o['status'] == 'flagged')
            crops.append((x, y, crop))
        self.cls = np.array(cls, np.int64)
        self.boxes = np.array(boxes, np.float32).reshape(-1, 4)
        self.ignore = np.array(ignore, bool)
        self.crops = crops


def gt_for_seg_eval(items):
    """Per image the evaluation ground truth: a dict with file, w, h, gt [G, 6] (cls, x1 y1 x2
    y2, mask index), ignore [G] (flagged), crowd [G] (never set by SILBench) and gt_masks (the
    full-resolution masks as (x0, y0, bool crop) of their boxes)."""
    out = []
    for f, root in items:
        ob = ImageObjects(f, root)
        g = len(ob.cls)
        gt = np.concatenate([ob.cls[:, None].astype(np.float32), ob.boxes,
                             np.arange(g, dtype=np.float32)[:, None]], 1).reshape(-1, 6)
        out.append(dict(file=f, w=ob.w, h=ob.h, gt=gt, ignore=ob.ignore.copy(),
                        crowd=np.zeros(g, bool),
                        gt_masks=[(x, y, c.astype(bool)) for x, y, c in ob.crops]))
    return out


def cpp_input_transform(w, h, size):
    """perception's InputTransformFor (letterbox): (gain, pad_x, pad_y) as onnx_segmenter.cc maps
    input pixels back to image pixels. pad_x/pad_y come from the unrounded resized size there,
    which can differ by a pixel from the letterbox's own left/top border; mirrored exactly."""
    gain = min(size / h, size / w)
    pad_x = round(0.5 * (size - w * gain) - 0.1)
    pad_y = round(0.5 * (size - h * gain) - 0.1)
    return gain, float(pad_x), float(pad_y)
