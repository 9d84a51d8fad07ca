"""The segmenter's training data stream: cached images and object masks, augmentation, crops.

Each item is drawn afresh per epoch from np.random.default_rng([seed, epoch, index]), as in
dataset.py: the image is placed on the S x S grey canvas (scale/translate jitter while
`geometric`, else exactly the inference letterbox), then a crop x crop window is cut from it
(origin on the stride-32 grid, so every conv sees the same pixel phase as at full size), then
h-flip and HSV jitter. Crops are biased towards objects: with probability CROP_BIAS the window is
placed around the centre of a random labelled object, otherwise uniformly.

An object stays in a crop if at least MIN_KEEP (30 %) of its mask area on the canvas lies inside
the window and its clipped box is more than 2 px wide and high; its box is then its canvas box
clipped to the window (as the detector does at the canvas border), its mask the part inside.
Objects cut harder are dropped (they become background there, like a sliver of fruit at an
image border that the dataset writer would not have labelled either). Flagged objects are
returned as ignore boxes (clipped to the window) for the loss.

Mask targets are on the stride-4 grid of the window (what the prototypes predict): each cell
holds the fraction of its 4x4 canvas pixels covered by the object, the canvas pixels being the
object's full-resolution mask warped bilinearly with the same scale and offset as the image.
"""
import math

import cv2
import numpy as np
import torch

from .dataset import hsv_jitter
from .preprocess import PAD_GREY, letterbox, to_tensor
from .seg_data import ImageObjects

CROP_BIAS = 0.8   # share of crops centred (somewhere) around a labelled object
MIN_KEEP = 0.3    # least share of an object's mask area left inside a crop to keep it
ALIGN = 32        # crop origins on the coarsest stride's grid
MASK_STRIDE = 4   # the prototypes' stride


class SegDataset(torch.utils.data.Dataset):
    """items: [(image path, dataset root)]; size S; crop (0: the whole canvas)."""

    def __init__(self, items, size, crop, augment, seed, aug):
        self.size, self.crop = size, (crop or size)
        self.augment, self.seed, self.aug = augment, seed, aug
        self.epoch = 0
        self.geometric = True
        self.exact, self.big, self.objects, self.shapes = [], [], [], []
        for f, root in items:
            im = cv2.imread(f, cv2.IMREAD_COLOR)
            if im is None:
                raise IOError(f'cannot read {f}')
            h, w = im.shape[:2]
            lb, r, (px, py) = letterbox(im, size)
            # the exact inference letterbox content, and a copy at the largest jittered scale
            # (the originals would need ~6 MB each at 1600x1200)
            self.exact.append(lb[py:py + int(round(h * r)), px:px + int(round(w * r))].copy())
            rb = min(1.0, r * (1 + aug['scale']))
            self.big.append(cv2.resize(im, (int(round(w * rb)), int(round(h * rb))),
                                       interpolation=cv2.INTER_AREA) if rb < 1 else im)
            self.objects.append(ImageObjects(f, root))
            self.shapes.append((w, h))

    def __len__(self):
        return len(self.exact)

    def _place(self, i, sc, tr):
        """The canvas and the image-to-canvas map: (canvas, sx, sy, ox, oy), canvas x = x*sx+ox
        for pixel-edge coordinates x of the original image."""
        S, a = self.size, self.aug
        w, h = self.shapes[i]
        if self.geometric and self.augment:
            r = min(S / h, S / w) * (1 + a['scale'] * sc)
            nw, nh = int(round(w * r)), int(round(h * r))
            im = cv2.resize(self.big[i], (nw, nh), interpolation=cv2.INTER_LINEAR)
            ox = int(round((S - nw) / 2 + a['translate'] * tr[0] * S))
            oy = int(round((S - nh) / 2 + a['translate'] * tr[1] * S))
        else:
            im = self.exact[i]
            nh, nw = im.shape[:2]
            r = min(S / h, S / w)
            ox, oy = int(round((S - nw) / 2 - 0.1)), int(round((S - nh) / 2 - 0.1))
        canvas = np.full((S, S, 3), PAD_GREY, np.uint8)
        x0, y0, x1, y1 = max(ox, 0), max(oy, 0), min(ox + nw, S), min(oy + nh, S)
        canvas[y0:y1, x0:x1] = im[y0 - oy:y1 - oy, x0 - ox:x1 - ox]
        return canvas, nw / w, nh / h, ox, oy

    def _window(self, rng, boxes, labelled):
        """Crop origin (X0, Y0) on the ALIGN grid, biased towards labelled objects."""
        S, c = self.size, self.crop
        pos = np.arange(0, S - c + 1, ALIGN)
        if c >= S:
            return 0, 0
        u = rng.random()
        k = rng.integers(max(len(labelled), 1))
        if len(labelled) and u < CROP_BIAS:
            cx, cy = (boxes[labelled[k], :2] + boxes[labelled[k], 2:]) / 2
            vx = pos[(pos <= cx) & (pos + c > cx)]
            vy = pos[(pos <= cy) & (pos + c > cy)]
            vx, vy = (vx if len(vx) else pos), (vy if len(vy) else pos)
            return int(vx[rng.integers(len(vx))]), int(vy[rng.integers(len(vy))])
        return int(pos[rng.integers(len(pos))]), int(pos[rng.integers(len(pos))])

    def _object_grid(self, crop, x0, y0, sx, sy, ox, oy):
        """An object's mask on the canvas's stride-4 grid: (gx0, gy0, float32 [gh, gw])."""
        q = MASK_STRIDE
        ch, cw = crop.shape
        bx0, by0 = x0 * sx + ox, y0 * sy + oy
        wx0, wy0 = int(math.floor(bx0 / q)) * q, int(math.floor(by0 / q)) * q
        wx1 = int(math.ceil(((x0 + cw) * sx + ox) / q)) * q
        wy1 = int(math.ceil(((y0 + ch) * sy + oy) / q)) * q
        # pixel-centre convention (as cv2.resize): dst + 0.5 = (src + 0.5) * s + offset
        m = np.array([[sx, 0, 0.5 * sx - 0.5 + bx0 - wx0],
                      [0, sy, 0.5 * sy - 0.5 + by0 - wy0]], np.float64)
        px = cv2.warpAffine(crop.astype(np.float32), m, (wx1 - wx0, wy1 - wy0),
                            flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        g = px.reshape((wy1 - wy0) // q, q, (wx1 - wx0) // q, q).mean((1, 3))
        return wx0 // q, wy0 // q, g

    def __getitem__(self, i):
        S, c, a, q = self.size, self.crop, self.aug, MASK_STRIDE
        rng = np.random.default_rng([self.seed, self.epoch, i])
        sc, tr = rng.uniform(-1, 1), rng.uniform(-1, 1, 2)
        canvas, sx, sy, ox, oy = self._place(i, sc, tr)
        ob = self.objects[i]
        boxes = ob.boxes * np.array([sx, sy, sx, sy], np.float32) + \
            np.array([ox, oy, ox, oy], np.float32)
        labelled = np.nonzero(~ob.ignore)[0]
        X0, Y0 = self._window(rng, boxes, labelled)
        win = np.array([X0, Y0, X0, Y0], np.float32)
        clipped = np.clip(boxes - win, 0, c)
        g, gx0, gy0 = c // q, X0 // q, Y0 // q
        cls, keep_boxes, masks, ign = [], [], [], []
        for k in range(len(ob.cls)):
            bw, bh = clipped[k, 2] - clipped[k, 0], clipped[k, 3] - clipped[k, 1]
            if bw <= 2 or bh <= 2:
                continue
            if ob.ignore[k]:
                ign.append(clipped[k])
                continue
            x0, y0, crop = ob.crops[k]
            ux, uy, om = self._object_grid(crop, x0, y0, sx, sy, ox, oy)
            tgt = np.zeros((g, g), np.float32)
            a0, b0 = max(ux, gx0), max(uy, gy0)
            a1, b1 = min(ux + om.shape[1], gx0 + g), min(uy + om.shape[0], gy0 + g)
            if a1 > a0 and b1 > b0:
                tgt[b0 - gy0:b1 - gy0, a0 - gx0:a1 - gx0] = om[b0 - uy:b1 - uy, a0 - ux:a1 - ux]
            total = float(om.sum())
            if total > 1e-6 and tgt.sum() < MIN_KEEP * total:
                continue
            cls.append(ob.cls[k])
            keep_boxes.append(clipped[k])
            masks.append(tgt)
        img = canvas[Y0:Y0 + c, X0:X0 + c]
        boxes = np.array(keep_boxes, np.float32).reshape(-1, 4)
        ign = np.array(ign, np.float32).reshape(-1, 4)
        masks = np.array(masks, np.float32).reshape(-1, g, g)
        if self.augment and rng.random() < a['fliplr']:
            img, masks = img[:, ::-1], masks[:, :, ::-1]
            boxes = np.stack([c - boxes[:, 2], boxes[:, 1], c - boxes[:, 0], boxes[:, 3]], 1)
            ign = np.stack([c - ign[:, 2], ign[:, 1], c - ign[:, 0], ign[:, 3]], 1)
        img = np.ascontiguousarray(img)
        if self.augment:
            img = hsv_jitter(img, rng, a['hsv_h'], a['hsv_s'], a['hsv_v'])
        target = np.concatenate([np.array(cls, np.float32).reshape(-1, 1), boxes], 1)
        return to_tensor(img), target, np.ascontiguousarray(masks), ign, i


def seg_collate(batch):
    """Images [B,3,c,c]; targets padded to [B, K, 5] with a validity mask [B, K]; mask targets
    [B, K, c/4, c/4]; flagged boxes padded to [B, J, 4] with their mask [B, J]; indices."""
    imgs = torch.stack([b[0] for b in batch])
    B, g = len(batch), batch[0][2].shape[-1]
    k = max([len(b[1]) for b in batch] + [1])
    j = max([len(b[3]) for b in batch] + [1])
    t, tm = torch.zeros(B, k, 5), torch.zeros(B, k, dtype=torch.bool)
    masks = torch.zeros(B, k, g, g)
    ign, im = torch.zeros(B, j, 4), torch.zeros(B, j, dtype=torch.bool)
    for n, b in enumerate(batch):
        if len(b[1]):
            t[n, :len(b[1])] = torch.from_numpy(b[1])
            tm[n, :len(b[1])] = True
            masks[n, :len(b[1])] = torch.from_numpy(b[2])
        if len(b[3]):
            ign[n, :len(b[3])] = torch.from_numpy(b[3])
            im[n, :len(b[3])] = True
    return imgs, t, tm, masks, ign, im, [b[4] for b in batch]
